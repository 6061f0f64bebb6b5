/* Scripted FMI call sequences against one model, linked directly with the runtime and
 * built like fuzz.c (fmus.build.build_fuzzer(name, out, driver="script"), with
 * -fsanitize=address,undefined). It replays a call sequence read from stdin, one
 * command a line, and prints one line a command: the fmi2Status, then any values.
 *
 *   new K | setup K | enter K | exit K | terminate K | reset K | free K
 *   setr K VR X | seti K VR N | setb K VR 0/1 | step K T H
 *   outs K          all output values (Real, Integer, Boolean, in value-reference order)
 *   save K S | load K S | serial K S | freestate K S   (FMU state slot S)
 *   status K        GetStatus(DoStep), GetRealStatus(LastSuccessfulTime), GetRealStatus(DoStep),
 *                   GetIntegerStatus(DoStep), GetBooleanStatus(Terminated),
 *                   GetBooleanStatus(DoStep), GetStringStatus(Pending)
 *
 * tests/fmus/fmi_script.py runs the same commands through FMPy; the tests compare the two.
 * Exits 0 when every command was understood and nothing stayed allocated at the end. */
#define RUNTIME_TABLES
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "runtime.h"

#define SLOTS 4

static long outstanding = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env, (void)name, (void)status, (void)category, (void)message;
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

static fmi2Component inst[SLOTS];
static fmi2FMUstate states[SLOTS];
static const char *resources = NULL;

static void print_outputs(fmi2Component c) {
    fmi2ValueReference vr;
    int ok = 1, k;
    char line[8192];
    size_t n = 0;
    line[0] = '\0';
    for (k = 0; k < NR; k++)
        if (REAL_INFO[k].causality == CAUS_OUTPUT) {
            fmi2Real x;
            vr = (fmi2ValueReference)k;
            ok &= fmi2GetReal(c, &vr, 1, &x) == fmi2OK;
            n += (size_t)snprintf(line + n, sizeof line - n, " %.17g", x);
        }
    for (k = 0; k < NI; k++)
        if (INT_INFO[k].causality == CAUS_OUTPUT) {
            fmi2Integer x;
            vr = (fmi2ValueReference)k;
            ok &= fmi2GetInteger(c, &vr, 1, &x) == fmi2OK;
            n += (size_t)snprintf(line + n, sizeof line - n, " %d", x);
        }
    for (k = 0; k < NB; k++)
        if (BOOL_INFO[k].causality == CAUS_OUTPUT) {
            fmi2Boolean x;
            vr = (fmi2ValueReference)k;
            ok &= fmi2GetBoolean(c, &vr, 1, &x) == fmi2OK;
            n += (size_t)snprintf(line + n, sizeof line - n, " %d", x ? 1 : 0);
        }
    printf("%d%s\n", ok ? 0 : 3, ok ? line : "");
}

static void print_status(fmi2Component c) {
    fmi2Status st;
    fmi2Real r;
    fmi2Integer i;
    fmi2Boolean b;
    fmi2String s;
    printf("0 %d %d %d %d %d %d %d\n", fmi2GetStatus(c, fmi2DoStepStatus, &st),
           fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &r), fmi2GetRealStatus(c, fmi2DoStepStatus, &r),
           fmi2GetIntegerStatus(c, fmi2DoStepStatus, &i), fmi2GetBooleanStatus(c, fmi2Terminated, &b),
           fmi2GetBooleanStatus(c, fmi2DoStepStatus, &b), fmi2GetStringStatus(c, fmi2PendingStatus, &s));
}

static int serial(fmi2Component c, int s) {
    size_t size = 0;
    fmi2Byte *buf;
    fmi2FMUstate copy = NULL;
    int st = fmi2SerializedFMUstateSize(c, states[s], &size);
    if (st != fmi2OK) return st;
    buf = (fmi2Byte *)malloc(size);
    if (!buf) return fmi2Fatal;
    st = fmi2SerializeFMUstate(c, states[s], buf, size);
    if (st == fmi2OK) st = fmi2DeSerializeFMUstate(c, buf, size, &copy);
    free(buf);
    if (st != fmi2OK) return st;
    st = fmi2FreeFMUstate(c, &states[s]);
    states[s] = copy;
    return st;
}

/* One command; returns 0 if it was not understood. */
static int command(const char *cmd, int k, int s, double a, double b) {
    fmi2Component c = inst[k];
    fmi2ValueReference vr = (fmi2ValueReference)s;
    if (strcmp(cmd, "new") == 0) {
        inst[k] = fmi2Instantiate("script", fmi2CoSimulation, MODEL_GUID, resources, &callbacks, 0, 0);
        printf("%d\n", inst[k] ? 0 : 3);
        return 1;
    }
    if (!c) return 0;
    if (strcmp(cmd, "setup") == 0) printf("%d\n", fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0));
    else if (strcmp(cmd, "enter") == 0) printf("%d\n", fmi2EnterInitializationMode(c));
    else if (strcmp(cmd, "exit") == 0) printf("%d\n", fmi2ExitInitializationMode(c));
    else if (strcmp(cmd, "terminate") == 0) printf("%d\n", fmi2Terminate(c));
    else if (strcmp(cmd, "reset") == 0) printf("%d\n", fmi2Reset(c));
    else if (strcmp(cmd, "free") == 0) {
        fmi2FreeInstance(c);
        inst[k] = NULL;
        printf("0\n");
    } else if (strcmp(cmd, "setr") == 0) printf("%d\n", fmi2SetReal(c, &vr, 1, &a));
    else if (strcmp(cmd, "seti") == 0) {
        fmi2Integer x = (fmi2Integer)a;
        printf("%d\n", fmi2SetInteger(c, &vr, 1, &x));
    } else if (strcmp(cmd, "setb") == 0) {
        fmi2Boolean x = a != 0.0;
        printf("%d\n", fmi2SetBoolean(c, &vr, 1, &x));
    } else if (strcmp(cmd, "step") == 0) printf("%d\n", fmi2DoStep(c, a, b, fmi2True));
    else if (strcmp(cmd, "outs") == 0) print_outputs(c);
    else if (strcmp(cmd, "status") == 0) print_status(c);
    else if (s < 0 || s >= SLOTS) return 0;
    else if (strcmp(cmd, "save") == 0) printf("%d\n", fmi2GetFMUstate(c, &states[s]));
    else if (strcmp(cmd, "load") == 0) printf("%d\n", fmi2SetFMUstate(c, states[s]));
    else if (strcmp(cmd, "serial") == 0) printf("%d\n", serial(c, s));
    else if (strcmp(cmd, "freestate") == 0) printf("%d\n", fmi2FreeFMUstate(c, &states[s]));
    else return 0;
    return 1;
}

int main(int argc, char **argv) {
    char line[512];
    int k;
    resources = argc > 1 ? argv[1] : NULL;
    while (fgets(line, sizeof line, stdin)) {
        char cmd[32];
        int slot = 0, s = 0, n;
        double a = 0.0, b = 0.0;
        n = sscanf(line, "%31s %d %d %lf %lf", cmd, &slot, &s, &a, &b);
        if (n < 1) continue;
        if (strcmp(cmd, "step") == 0) { /* step K T H: no value reference */
            n = sscanf(line, "%31s %d %lf %lf", cmd, &slot, &a, &b);
            s = 0;
        }
        if (n < 2 || slot < 0 || slot >= SLOTS || !command(cmd, slot, s, a, b)) {
            fprintf(stderr, "script " MODEL_NAME ": cannot run \"%s\"\n", line);
            return 2;
        }
        fflush(stdout);
    }
    for (k = 0; k < SLOTS; k++) {
        if (!inst[k]) continue;
        /* states were allocated through the same callbacks: free them with any instance */
        {
            int q;
            for (q = 0; q < SLOTS; q++)
                if (states[q]) fmi2FreeFMUstate(inst[k], &states[q]);
        }
        fmi2FreeInstance(inst[k]);
    }
    if (outstanding != 0) {
        fprintf(stderr, "script " MODEL_NAME ": %ld allocations not freed\n", outstanding);
        return 4;
    }
    return 0;
}
