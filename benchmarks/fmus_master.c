/* A plain C FMI 2.0 co-simulation master (dlopen, no FMPy) timing fmi2DoStep.
 *
 *   fmus_master LIB.so GUID RESOURCE_URI N_STEPS H [R:vr=value | I:vr=value | S:vr=text ...]
 *
 * Prints: ns per doStep, ns per get+set FMU state pair (wall), CPU ns per doStep (process). */
#define _POSIX_C_SOURCE 199309L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2.h"

static void logger(fmi2ComponentEnvironment e, fmi2String n, fmi2Status s, fmi2String c, fmi2String m, ...) {
    (void)e, (void)c;
    fprintf(stderr, "[%s %d] %s\n", n, (int)s, m);
}

static double clock_s(clockid_t id) {
    struct timespec ts;
    clock_gettime(id, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static double now(void) { return clock_s(CLOCK_MONOTONIC); }

#define LOAD(name) name##_t name = (name##_t)dlsym(lib, #name); if (!name) { fprintf(stderr, "missing " #name "\n"); return 1; }
typedef fmi2Component (*fmi2Instantiate_t)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean);
typedef fmi2Status (*fmi2SetupExperiment_t)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
typedef fmi2Status (*fmi2EnterInitializationMode_t)(fmi2Component);
typedef fmi2Status (*fmi2ExitInitializationMode_t)(fmi2Component);
typedef fmi2Status (*fmi2SetReal_t)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Real *);
typedef fmi2Status (*fmi2SetInteger_t)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2Integer *);
typedef fmi2Status (*fmi2SetString_t)(fmi2Component, const fmi2ValueReference *, size_t, const fmi2String *);
typedef fmi2Status (*fmi2DoStep_t)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
typedef fmi2Status (*fmi2GetFMUstate_t)(fmi2Component, fmi2FMUstate *);
typedef fmi2Status (*fmi2SetFMUstate_t)(fmi2Component, fmi2FMUstate);
typedef fmi2Status (*fmi2FreeFMUstate_t)(fmi2Component, fmi2FMUstate *);
typedef void (*fmi2FreeInstance_t)(fmi2Component);

int main(int argc, char **argv) {
    void *lib;
    fmi2Component c;
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    long n, k;
    double h, t0, t1, t2, c0, c1;
    fmi2FMUstate st = NULL;
    int a;
    if (argc < 6) return 2;
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "%s\n", dlerror());
        return 1;
    }
    {
        LOAD(fmi2Instantiate) LOAD(fmi2SetupExperiment) LOAD(fmi2EnterInitializationMode)
        LOAD(fmi2ExitInitializationMode) LOAD(fmi2SetReal) LOAD(fmi2SetInteger) LOAD(fmi2SetString) LOAD(fmi2DoStep)
        LOAD(fmi2GetFMUstate) LOAD(fmi2SetFMUstate) LOAD(fmi2FreeFMUstate) LOAD(fmi2FreeInstance)
        n = atol(argv[4]);
        h = atof(argv[5]);
        c = fmi2Instantiate("bench", fmi2CoSimulation, argv[2], argv[3], &cb, 0, 0);
        if (!c) return 1;
        if (fmi2SetupExperiment(c, 0, 0, 0, 0, 0) != fmi2OK || fmi2EnterInitializationMode(c) != fmi2OK) return 1;
        for (a = 6; a < argc; a++) {
            char kind = argv[a][0];
            fmi2ValueReference vr = (fmi2ValueReference)atoi(argv[a] + 2);
            const char *eq = strchr(argv[a], '=');
            if (!eq) return 2;
            if (kind == 'R') {
                fmi2Real v = atof(eq + 1);
                if (fmi2SetReal(c, &vr, 1, &v) != fmi2OK) return 1;
            } else if (kind == 'S') {
                fmi2String v = eq + 1;
                if (fmi2SetString(c, &vr, 1, &v) != fmi2OK) return 1;
            } else {
                fmi2Integer v = atoi(eq + 1);
                if (fmi2SetInteger(c, &vr, 1, &v) != fmi2OK) return 1;
            }
        }
        if (fmi2ExitInitializationMode(c) != fmi2OK) return 1;
        t0 = now();
        c0 = clock_s(CLOCK_PROCESS_CPUTIME_ID);
        for (k = 0; k < n; k++)
            if (fmi2DoStep(c, k * h, h, fmi2True) != fmi2OK) return 1;
        c1 = clock_s(CLOCK_PROCESS_CPUTIME_ID);
        t1 = now();
        for (k = 0; k < 10000; k++) {
            if (fmi2GetFMUstate(c, &st) != fmi2OK || fmi2SetFMUstate(c, st) != fmi2OK) return 1;
        }
        t2 = now();
        fmi2FreeFMUstate(c, &st);
        fmi2FreeInstance(c);
        printf("%.1f %.1f %.1f\n", 1e9 * (t1 - t0) / n, 1e9 * (t2 - t1) / 10000, 1e9 * (c1 - c0) / n);
    }
    return 0;
}
