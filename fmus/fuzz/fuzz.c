/* Random FMI call sequences against one model, linked directly with the runtime and
 * meant to be built with -fsanitize=address,undefined (fmus.build.build_fuzzer).
 *
 *   fuzz_<model> SEED NCALLS
 *
 * Exits 0 when every call returned a valid status, no fmi2OK getter returned a
 * non-finite Real, every logged message was a non-empty string without '%', and no
 * memory was left allocated after freeing everything; any sanitizer finding aborts. */
#define RUNTIME_TABLES
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "runtime.h"

#define SLOTS 2
#define STATES 3

static uint64_t rng;
static long outstanding = 0, n_messages = 0, n_errors = 0, n_ok = 0, n_steps = 0, n_inits = 0;

static uint64_t next(void) {
    uint64_t z = (rng += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
static int rnd(int n) { return (int)(next() % (uint64_t)n); }
static double unif(void) { return (double)(next() >> 11) * 1.1102230246251565e-16; }

static void fail(const char *what) {
    fprintf(stderr, "fuzz " MODEL_NAME ": %s\n", what);
    exit(3);
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    if (!name || !category || !message || !message[0]) fail("logger called with an empty string");
    if (strchr(message, '%')) fail("logged message contains '%'");
    if ((int)status < 0 || (int)status > 5) fail("logged status out of range");
    n_messages++;
}

static void *alloc(size_t n, size_t s) {
    void *p = calloc(n, s);
    if (p) outstanding++;
    return p;
}
static void release(void *p) {
    if (p) outstanding--;
    free(p);
}

static const fmi2CallbackFunctions callbacks = {logger, alloc, release, NULL, NULL};

static double real_value(int vr) {
    static const double special[] = {0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300, 1e300, -1e300, 1e-9, 1e9,
                                     NAN, INFINITY, -INFINITY, 0.5, 2.0, 1e-3};
    if (vr >= 0 && vr < NR && rnd(3) > 0) { /* plausible: start value scaled */
        double s = REAL_INFO[vr].start;
        if (s == 0.0) s = unif() * 2.0 - 0.5;
        return s * (0.5 + 1.5 * unif());
    }
    return special[rnd((int)(sizeof special / sizeof special[0]))];
}

static int int_value(int vr) {
    static const int special[] = {0, 1, -1, 2, 3, 4, 8, 9, 2147483647, -2147483647 - 1, 100, 8192, 8193};
    if (vr >= 0 && vr < NI && rnd(2)) return INT_INFO[vr].lo + rnd(5);
    return special[rnd((int)(sizeof special / sizeof special[0]))];
}

static const char *string_value(void) {
    static const char *s[] = {"", "0,1;1,2", "time,F_ex\n0,0\n0.01,10\n", "nonsense", "0,1;0,2", "1e999,1",
                              "example_table.csv", "/nonexistent/file.csv", "time,F_ex", "0 5\n1 6\n2 7"};
    return s[rnd((int)(sizeof s / sizeof s[0]))];
}

static void check_status(fmi2Status s) {
    if ((int)s < 0 || (int)s > 5) fail("status out of range");
    if (s == fmi2OK) n_ok++;
    else n_errors++;
}

int main(int argc, char **argv) {
    fmi2Component inst[SLOTS] = {0};
    int phase[SLOTS] = {0}; /* 0 instantiated, 1 set up, 2 initializing, 3 stepping (as far as known) */
    fmi2FMUstate states[SLOTS][STATES];
    long calls, k;
    int j;
    if (argc != 3) {
        fprintf(stderr, "usage: %s SEED NCALLS\n", argv[0]);
        return 2;
    }
    memset(states, 0, sizeof states);
    rng = strtoull(argv[1], NULL, 10);
    calls = strtol(argv[2], NULL, 10);
    for (k = 0; k < calls; k++) {
        int slot = rnd(SLOTS), op;
        fmi2Component c = inst[slot];
        fmi2ValueReference vr[5];
        fmi2Real rv[5];
        fmi2Integer iv[5], order[5];
        fmi2Boolean bv[5];
        fmi2String sv[5];
        size_t nvr = (size_t)rnd(5);
        int base = rnd(4), null_arrays = rnd(40) == 0;
        for (j = 0; j < 5; j++) {
            int n = base == 0 ? NR : base == 1 ? NI : base == 2 ? NB : NS;
            vr[j] = (fmi2ValueReference)(rnd(12) == 0 ? (unsigned)rnd(1 << 30) : (unsigned)rnd(n + 2));
            rv[j] = real_value((int)vr[j]);
            iv[j] = int_value((int)vr[j]);
            bv[j] = rnd(3) - (rnd(5) == 0 ? 5 : 0);
            sv[j] = string_value();
            order[j] = rnd(4);
        }
        if (!c) {
            const char *guid = rnd(20) ? MODEL_GUID : "{wrong}";
            phase[slot] = 0;
            inst[slot] = fmi2Instantiate(rnd(30) ? "fuzz" : "", rnd(30) ? fmi2CoSimulation : fmi2ModelExchange,
                                         guid, rnd(2) ? "file:///tmp/fuzz%20resources" : NULL, &callbacks, 0,
                                         rnd(2));
            continue;
        }
        if (rnd(10) < 4) { /* make progress: set up, initialize, then step on the expected time */
            fmi2Status s;
            if (phase[slot] == 1 || phase[slot] == 2) { /* perturb a few parameters and inputs first */
                int q;
                for (q = 0; q < 3; q++) {
                    fmi2ValueReference r1 = (fmi2ValueReference)rnd(NR), i1 = (fmi2ValueReference)rnd(NI_ALLOC);
                    fmi2Real x = real_value((int)r1);
                    fmi2Integer y = int_value((int)i1);
                    check_status(fmi2SetReal(c, &r1, 1, &x));
                    if (NI > 0) check_status(fmi2SetInteger(c, &i1, 1, &y));
                }
            }
            if (phase[slot] == 0) s = fmi2SetupExperiment(c, 0, 0.0, 0.0, rnd(4) == 0, 0.05);
            else if (phase[slot] == 1) s = fmi2EnterInitializationMode(c);
            else if (phase[slot] == 2) {
                s = fmi2ExitInitializationMode(c);
                n_inits += s == fmi2OK;
            }
            else {
                double t = 0.0;
                if (fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &t) != fmi2OK) t = 0.0;
                s = fmi2DoStep(c, t, rnd(4) ? 1e-4 : 1e-3, fmi2True);
                n_steps += s == fmi2OK;
            }
            check_status(s);
            if (s == fmi2OK && phase[slot] < 3) phase[slot]++;
            else if (s != fmi2OK && phase[slot] < 3) phase[slot] = rnd(4);
            continue;
        }
        op = rnd(30);
        switch (op) {
        case 0:
            if (rnd(3)) break; /* free less often than reset */
            for (j = 0; j < STATES; j++)
                if (states[slot][j]) check_status(fmi2FreeFMUstate(c, &states[slot][j]));
            fmi2FreeInstance(c);
            inst[slot] = NULL;
            break;
        case 1: check_status(fmi2SetupExperiment(c, rnd(2), 1e-6, rnd(8) ? 0.0 : real_value(-1), rnd(2),
                                                 rnd(2) ? 10.0 : real_value(-1))); break;
        case 2: check_status(fmi2EnterInitializationMode(c)); break;
        case 3: {
            fmi2Status s = fmi2ExitInitializationMode(c);
            check_status(s);
            n_inits += s == fmi2OK;
            break;
        }
        case 4: if (rnd(8) == 0) check_status(fmi2Terminate(c)); break;
        case 5:
            if (rnd(2) == 0) {
                check_status(fmi2Reset(c));
                phase[slot] = 0;
            }
            break;
        case 6: case 7: {
            fmi2Status s = fmi2GetReal(c, null_arrays ? NULL : vr, nvr, null_arrays ? NULL : rv);
            size_t q;
            check_status(s);
            if (s == fmi2OK)
                for (q = 0; q < nvr; q++)
                    if (!isfinite(rv[q])) fail("fmi2GetReal returned a non-finite value with fmi2OK");
            break;
        }
        case 8: check_status(fmi2GetInteger(c, vr, nvr, iv)); break;
        case 9: check_status(fmi2GetBoolean(c, vr, nvr, bv)); break;
        case 10: {
            fmi2Status s = fmi2GetString(c, vr, nvr, sv);
            size_t q;
            check_status(s);
            if (s == fmi2OK)
                for (q = 0; q < nvr; q++)
                    if (!sv[q]) fail("fmi2GetString returned NULL with fmi2OK");
            break;
        }
        case 11: case 12: case 13:
            check_status(fmi2SetReal(c, null_arrays ? NULL : vr, nvr, rv)); break;
        case 14: check_status(fmi2SetInteger(c, vr, nvr, iv)); break;
        case 15: check_status(fmi2SetBoolean(c, vr, nvr, bv)); break;
        case 16: if (rnd(5) == 0) sv[0] = NULL; check_status(fmi2SetString(c, vr, nvr, sv)); break;
        case 17: case 18: case 19: case 20: {
            static const double hs[] = {1e-4, 1e-4, 1e-3, 1e-5, 2.5e-4, 0.0, -1e-4, NAN, INFINITY, 1e-2, 1e-300};
            double t = 0.0, h = hs[rnd((int)(sizeof hs / sizeof hs[0]))];
            if (fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &t) != fmi2OK) t = 0.0;
            if (rnd(15) == 0) t += 1.0;
            {
                fmi2Status s = fmi2DoStep(c, t, h, fmi2True);
                check_status(s);
                n_steps += s == fmi2OK;
            }
            break;
        }
        case 21: j = rnd(STATES); check_status(fmi2GetFMUstate(c, &states[slot][j])); break;
        case 22: j = rnd(STATES); check_status(fmi2SetFMUstate(c, states[slot][j])); break;
        case 23: j = rnd(STATES); check_status(fmi2FreeFMUstate(c, &states[slot][j])); break;
        case 24: {
            size_t size = 0;
            j = rnd(STATES);
            if (states[slot][j] && fmi2SerializedFMUstateSize(c, states[slot][j], &size) == fmi2OK) {
                fmi2Byte *buf = (fmi2Byte *)malloc(size);
                fmi2FMUstate copy = NULL;
                if (!buf) fail("malloc");
                if (fmi2SerializeFMUstate(c, states[slot][j], buf, size) == fmi2OK) {
                    if (rnd(3) == 0) buf[rnd((int)size)] ^= (fmi2Byte)(1 + rnd(255)); /* corrupt */
                    check_status(fmi2DeSerializeFMUstate(c, buf, rnd(10) ? size : size - 1, &copy));
                    if (copy) {
                        if (rnd(2)) check_status(fmi2SetFMUstate(c, copy));
                        check_status(fmi2FreeFMUstate(c, &copy));
                    }
                }
                free(buf);
            } else {
                check_status(fmi2SerializedFMUstateSize(c, states[slot][j], rnd(2) ? &size : NULL));
            }
            break;
        }
        case 25: {
            const char *cats[2] = {rnd(2) ? "logEvents" : "bogus", "logStatusError"};
            check_status(fmi2SetDebugLogging(c, rnd(2), (size_t)rnd(3), rnd(10) ? cats : NULL));
            break;
        }
        case 26: check_status(fmi2SetRealInputDerivatives(c, vr, nvr, order, rv)); break;
        case 27: check_status(fmi2GetRealOutputDerivatives(c, vr, nvr, order, rv)); break;
        case 28: {
            fmi2Status st;
            fmi2Real r;
            fmi2Integer i;
            fmi2Boolean b;
            fmi2String s;
            check_status(fmi2GetStatus(c, fmi2DoStepStatus, &st));
            check_status(fmi2GetRealStatus(c, (fmi2StatusKind)rnd(4), &r));
            check_status(fmi2GetIntegerStatus(c, fmi2DoStepStatus, &i));
            check_status(fmi2GetBooleanStatus(c, (fmi2StatusKind)rnd(4), &b));
            check_status(fmi2GetStringStatus(c, fmi2PendingStatus, &s));
            check_status(fmi2CancelStep(c));
            break;
        }
        default:
            check_status(fmi2GetDirectionalDerivative(c, vr, nvr, vr, nvr, rv, rv));
            break;
        }
    }
    for (j = 0; j < SLOTS; j++) {
        int q;
        if (!inst[j]) continue;
        for (q = 0; q < STATES; q++)
            if (states[j][q]) check_status(fmi2FreeFMUstate(inst[j], &states[j][q]));
        fmi2FreeInstance(inst[j]);
    }
    if (outstanding != 0) {
        fprintf(stderr, "fuzz " MODEL_NAME ": %ld allocations not freed\n", outstanding);
        return 4;
    }
    printf("fuzz %s: %ld calls, %ld OK, %ld errors, %ld messages, %ld initializations, %ld steps\n", MODEL_NAME,
           calls, n_ok, n_errors, n_messages, n_inits, n_steps);
    return 0;
}
