/* selfsense FMI 2.0 co-simulation runtime: the part every model shares.
 *
 * A model folder provides
 *   - model.toml  the single spec; fmus/generate.py turns it into modelDescription.xml and
 *                 vars.h (value-reference enums, NR/NI/NB/NS and the variable tables);
 *   - model.h     the model's ModelState (copied with the FMU state) and ModelStatic
 *                 (fixed data, e.g. a load table) structs;
 *   - <name>.c    the callbacks declared at the end of this header.
 * The runtime (runtime.c) owns instantiation, the state machine of the FMI calls,
 * get/set of Real/Integer/Boolean/String with validation, doStep timing
 * (t = t_base + n h), FMU state get/set/serialize for rollback, input derivatives and
 * logging through the callback. */
#ifndef SELFSENSE_RUNTIME_H
#define SELFSENSE_RUNTIME_H

#include "fmi2.h"

enum { CAUS_PARAMETER = 0, CAUS_INPUT = 1, CAUS_OUTPUT = 2 };

typedef struct {
    const char *name;
    int causality;
    double start, lo, hi;
    int has_lo, has_hi, lo_open, hi_open;
} RealInfo;

typedef struct {
    const char *name;
    int causality;
    int start, lo, hi;
} IntInfo;

typedef struct {
    const char *name;
    int causality;
    int start;
} BoolInfo;

typedef struct {
    const char *name;
    int causality;
    const char *start;
} StrInfo;

#include "vars.h"   /* generated */
#include "model.h"  /* the model's ModelState and ModelStatic */

/* Bits of the FMI 2.0 co-simulation state machine */
enum {
    ST_INSTANTIATED = 1,
    ST_INIT = 2,
    ST_STEP_COMPLETE = 4,
    ST_STEP_FAILED = 8,
    ST_TERMINATED = 16,
    ST_ERROR = 32,
    ST_FATAL = 64
};

/* Everything that changes during a simulation: copied whole by fmi2GetFMUstate. */
typedef struct {
    double time;     /* current communication point, s */
    double t_base;   /* time = t_base + n_steps * h_fixed */
    double h_fixed;
    long long n_steps;
    double R[NR_ALLOC];
    int I[NI_ALLOC];
    int B[NB_ALLOC];
    double dR1[NR_ALLOC]; /* input derivatives d/dt, d2/dt2 (fmi2SetRealInputDerivatives) */
    double dR2[NR_ALLOC];
    int dirty;            /* inputs changed since the outputs were computed */
    ModelState m;
} Dyn;

typedef struct Instance {
    unsigned magic;
    char *name;
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory alloc;
    fmi2CallbackFreeMemory free;
    fmi2ComponentEnvironment env;
    int log_events;
    int fsm;
    int stop_defined;
    double stop_time;
    double start_time;
    double last_successful_time;
    char *S[NS_ALLOC];
    char resources[4096]; /* resources/ folder as a file-system path ("" if unknown) */
    unsigned long long static_key; /* hash of the parameters ModelStatic was built from (0: none) */
    Dyn d;
    ModelStatic ms;
} Instance;

/* Logging: errors always reach the callback; events only with debug logging on. */
void fmu_log(Instance *c, fmi2Status status, const char *category, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
fmi2Status fmu_error(Instance *c, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
#define FMU_ERROR fmu_error
#define FMU_EVENT(c, ...) fmu_log((c), fmi2OK, "logEvents", __VA_ARGS__)

void *fmu_calloc(Instance *c, size_t n, size_t size);
void fmu_free(Instance *c, void *p);

/* The file-system path of a model's data file: `file` itself when absolute, else inside
 * the FMU's resources/ folder; fmi2Error (logged, "<what> \"file\" is relative but the
 * resources folder is unknown") when it is relative and that folder is unknown. */
fmi2Status fmu_resource_path(Instance *c, const char *what, const char *file, char *path, size_t size);

/* Value of Real input vr at time tau after the current communication point
 * (polynomial of the input derivatives, if the master gave any). */
double fmu_input(const Instance *c, int vr, double tau);

/* Model callbacks */
fmi2Status model_check(Instance *c);          /* cross-parameter checks, at exitInitializationMode */
fmi2Status model_static(Instance *c);         /* build ModelStatic from the parameters (at initialization,
                                                 and when a state saved with other parameters is restored) */
fmi2Status model_init(Instance *c);           /* initial states and outputs */
fmi2Status model_step(Instance *c, double t, double h);
void model_outputs(Instance *c);              /* outputs that depend directly on inputs */
void model_free(Instance *c);                 /* release ModelStatic resources */
/* d^order output / dt^order at the current communication point; fmi2Error if not provided */
fmi2Status model_output_derivative(Instance *c, int vr, int order, double *value);

#define RV(name) (c->d.R[VR_##name])
#define IV(name) (c->d.I[VR_##name])
#define BV(name) (c->d.B[VR_##name])
#define SV(name) (c->S[VR_##name])

#endif
