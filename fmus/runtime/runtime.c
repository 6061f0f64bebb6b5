/* selfsense FMI 2.0 co-simulation runtime (see runtime.h). */
#define RUNTIME_TABLES
#include "runtime.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAGIC 0x5e15e5e5u
#define STATE_MAGIC 0x5e5a7e00u

#define ANY_STATE (ST_INSTANTIATED | ST_INIT | ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED | ST_ERROR)
#define GET_STATES (ST_INIT | ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED | ST_ERROR)
#define SET_STATES (ST_INSTANTIATED | ST_INIT | ST_STEP_COMPLETE)

/* ------------------------------------------------------------------ logging, memory */

void fmu_log(Instance *c, fmi2Status status, const char *category, const char *fmt, ...) {
    char msg[1024];
    va_list ap;
    size_t k;
    if (!c || !c->logger) return;
    if (status == fmi2OK && !c->log_events) return;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    for (k = 0; msg[k]; k++) /* the message is a format string for the master: no '%' */
        if (msg[k] == '%') msg[k] = '?';
    c->logger(c->env, c->name ? c->name : "?", status, category, msg);
}

fmi2Status fmu_error(Instance *c, const char *fmt, ...) {
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    fmu_log(c, fmi2Error, "logStatusError", "%s", msg);
    return fmi2Error;
}

fmi2Status fmu_resource_path(Instance *c, const char *what, const char *file, char *path, size_t size) {
    if (file[0] == '/' || (file[0] && file[1] == ':')) {
        snprintf(path, size, "%s", file);
    } else {
        if (!c->resources[0]) return FMU_ERROR(c, "%s \"%s\" is relative but the resources folder is unknown", what, file);
        snprintf(path, size, "%s/%s", c->resources, file);
    }
    return fmi2OK;
}

void *fmu_calloc(Instance *c, size_t n, size_t size) {
    void *p;
    if (n == 0 || size == 0) n = size = 1;
    p = c && c->alloc ? c->alloc(n, size) : calloc(n, size);
    if (p) memset(p, 0, n * size);
    return p;
}

void fmu_free(Instance *c, void *p) {
    if (!p) return;
    if (c && c->free) c->free(p);
    else free(p);
}

double fmu_input(const Instance *c, int vr, double tau) {
    return c->d.R[vr] + c->d.dR1[vr] * tau + 0.5 * c->d.dR2[vr] * tau * tau;
}

/* ------------------------------------------------------------------ helpers */

static int vr_ok(fmi2ValueReference vr, int n) { return (long long)vr < (long long)n; }

static const char *state_name(int s) {
    switch (s) {
    case ST_INSTANTIATED: return "instantiated";
    case ST_INIT: return "initializationMode";
    case ST_STEP_COMPLETE: return "stepComplete";
    case ST_STEP_FAILED: return "stepFailed";
    case ST_TERMINATED: return "terminated";
    case ST_ERROR: return "error";
    case ST_FATAL: return "fatal";
    default: return "unknown";
    }
}

/* Validate the component pointer and that `fn` is allowed in the current state. */
static Instance *enter(fmi2Component comp, const char *fn, int allowed) {
    Instance *c = (Instance *)comp;
    if (!c || c->magic != MAGIC) return NULL;
    if (!(c->fsm & allowed)) {
        FMU_ERROR(c, "%s: not allowed in state %s", fn, state_name(c->fsm));
        return NULL;
    }
    return c;
}

static void set_starts(Instance *c) {
    int k;
    memset(&c->d, 0, sizeof c->d);
    for (k = 0; k < NR; k++) c->d.R[k] = REAL_INFO[k].start;
    for (k = 0; k < NI; k++) c->d.I[k] = INT_INFO[k].start;
    for (k = 0; k < NB; k++) c->d.B[k] = BOOL_INFO[k].start;
    c->d.dirty = 1;
}

static int set_string(Instance *c, int k, const char *value) {
    size_t n = strlen(value);
    char *copy = (char *)fmu_calloc(c, n + 1, 1);
    if (!copy) return 0;
    memcpy(copy, value, n + 1);
    fmu_free(c, c->S[k]);
    c->S[k] = copy;
    return 1;
}

static void free_strings(Instance *c) {
    int k;
    for (k = 0; k < NS; k++) {
        fmu_free(c, c->S[k]);
        c->S[k] = NULL;
    }
}

static int reset_strings(Instance *c) {
    int k;
    for (k = 0; k < NS; k++)
        if (!set_string(c, k, STR_INFO[k].start)) return 0;
    return 1;
}

/* Decode a file:// URI of the resources folder into a path (percent-decoding). */
static void resource_path(Instance *c, const char *uri) {
    const char *p = uri;
    size_t n = 0;
    c->resources[0] = '\0';
    if (!uri) return;
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (strncmp(p, "localhost/", 10) == 0) p += 9;
    } else if (strncmp(p, "file:", 5) == 0) {
        p += 5;
    } else {
        return;
    }
    while (*p && n + 1 < sizeof c->resources) {
        if (p[0] == '%' && p[1] && p[2]) {
            char hex[3] = {p[1], p[2], 0};
            char *end;
            long v = strtol(hex, &end, 16);
            if (*end == '\0' && v > 0) {
                c->resources[n++] = (char)v;
                p += 3;
                continue;
            }
        }
        c->resources[n++] = *p++;
    }
    c->resources[n] = '\0';
#if defined(_WIN32)
    if (c->resources[0] == '/' && c->resources[2] == ':') memmove(c->resources, c->resources + 1, n);
#endif
}

static fmi2Status check_real_range(Instance *c, int k, double v) {
    const RealInfo *vi = &REAL_INFO[k];
    if (!isfinite(v)) return FMU_ERROR(c, "%s: value %g is not finite", vi->name, v);
    if (vi->has_lo && (vi->lo_open ? !(v > vi->lo) : !(v >= vi->lo)))
        return FMU_ERROR(c, "%s = %g out of range: must be %s %g", vi->name, v, vi->lo_open ? ">" : ">=",
                         vi->lo);
    if (vi->has_hi && (vi->hi_open ? !(v < vi->hi) : !(v <= vi->hi)))
        return FMU_ERROR(c, "%s = %g out of range: must be %s %g", vi->name, v, vi->hi_open ? "<" : "<=",
                         vi->hi);
    return fmi2OK;
}

/* May variable of this causality be set now? */
static fmi2Status settable(Instance *c, const char *name, int causality) {
    if (causality == CAUS_OUTPUT) return FMU_ERROR(c, "%s is an output and cannot be set", name);
    if (causality == CAUS_PARAMETER && !(c->fsm & (ST_INSTANTIATED | ST_INIT)))
        return FMU_ERROR(c, "%s is a fixed parameter: set it before fmi2ExitInitializationMode", name);
    return fmi2OK;
}

/* Outputs must be finite: a non-finite value is a model failure, never passed on. */
static fmi2Status check_outputs(Instance *c, const char *where) {
    int k;
    for (k = 0; k < NR; k++)
        if (REAL_INFO[k].causality == CAUS_OUTPUT && !isfinite(c->d.R[k]))
            return FMU_ERROR(c, "%s: output %s became non-finite (%g)", where, REAL_INFO[k].name, c->d.R[k]);
    return fmi2OK;
}

static fmi2Status initialize(Instance *c);

/* FNV-1a hashes: of the String parameters, and of every parameter value (what ModelStatic is built from) */
static unsigned long long fnv(unsigned long long h, const void *p, size_t n) {
    const unsigned char *b = (const unsigned char *)p;
    size_t k;
    for (k = 0; k < n; k++) h = (h ^ b[k]) * 1099511628211ull;
    return h;
}

static unsigned long long string_key(const Instance *c) {
    unsigned long long h = 14695981039346656037ull;
    int k;
    for (k = 0; k < NS; k++) h = fnv(h, c->S[k] ? c->S[k] : "", strlen(c->S[k] ? c->S[k] : "") + 1);
    return h;
}

static unsigned long long param_key(const Instance *c) {
    unsigned long long h = string_key(c);
    int k;
    for (k = 0; k < NR; k++)
        if (REAL_INFO[k].causality == CAUS_PARAMETER) h = fnv(h, &c->d.R[k], sizeof c->d.R[k]);
    for (k = 0; k < NI; k++)
        if (INT_INFO[k].causality == CAUS_PARAMETER) h = fnv(h, &c->d.I[k], sizeof c->d.I[k]);
    for (k = 0; k < NB; k++)
        if (BOOL_INFO[k].causality == CAUS_PARAMETER) h = fnv(h, &c->d.B[k], sizeof c->d.B[k]);
    return h | 1ull; /* never 0 ("no ModelStatic") */
}

/* Bring the outputs up to date with the inputs (in initializationMode: compute the
 * initial unknowns from the current parameters and inputs). */
static fmi2Status refresh(Instance *c) {
    if (c->d.dirty && c->fsm == ST_INIT) return initialize(c);
    if (c->d.dirty && c->fsm == ST_STEP_COMPLETE) {
        model_outputs(c);
        c->d.dirty = 0;
        if (check_outputs(c, "outputs") != fmi2OK) {
            c->fsm = ST_ERROR;
            return fmi2Error;
        }
    }
    return fmi2OK;
}

/* ------------------------------------------------------------------ common functions */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Instance *c = enter(comp, "fmi2SetDebugLogging", ANY_STATE);
    size_t k;
    int events = 0;
    if (!c) return fmi2Error;
    if (nCategories > 0 && !categories) return FMU_ERROR(c, "fmi2SetDebugLogging: categories is NULL");
    for (k = 0; k < nCategories; k++) {
        if (!categories[k]) return FMU_ERROR(c, "fmi2SetDebugLogging: category %zu is NULL", k);
        if (strcmp(categories[k], "logEvents") == 0) events = 1;
        else if (strcmp(categories[k], "logStatusError") != 0 && strcmp(categories[k], "logStatusDiscard") != 0)
            return FMU_ERROR(c, "fmi2SetDebugLogging: unknown category \"%s\" (logEvents, logStatusDiscard, "
                                "logStatusError)",
                             categories[k]);
    }
    c->log_events = loggingOn ? (nCategories == 0 ? 1 : events) : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance tmp, *c;
    size_t n;
    (void)visible;
    if (!functions) return NULL;
    memset(&tmp, 0, sizeof tmp);
    tmp.magic = MAGIC;
    tmp.logger = functions->logger;
    tmp.alloc = functions->allocateMemory;
    tmp.free = functions->freeMemory;
    tmp.env = functions->componentEnvironment;
    tmp.name = (char *)(instanceName ? instanceName : "?");
    if (!instanceName || !instanceName[0]) {
        FMU_ERROR(&tmp, "fmi2Instantiate: instanceName is empty");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        FMU_ERROR(&tmp, "fmi2Instantiate: " MODEL_NAME " supports co-simulation only");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        FMU_ERROR(&tmp, "fmi2Instantiate: GUID \"%s\" does not match " MODEL_GUID, fmuGUID ? fmuGUID : "(null)");
        return NULL;
    }
    if ((tmp.alloc == NULL) != (tmp.free == NULL)) {
        FMU_ERROR(&tmp, "fmi2Instantiate: allocateMemory and freeMemory must both be given or both NULL");
        return NULL;
    }
    c = (Instance *)fmu_calloc(&tmp, 1, sizeof(Instance));
    if (!c) {
        FMU_ERROR(&tmp, "fmi2Instantiate: out of memory");
        return NULL;
    }
    *c = tmp;
    c->name = NULL;
    n = strlen(instanceName);
    c->name = (char *)fmu_calloc(c, n + 1, 1);
    if (!c->name) {
        fmu_free(c, c);
        return NULL;
    }
    memcpy(c->name, instanceName, n + 1);
    c->log_events = loggingOn ? 1 : 0;
    resource_path(c, fmuResourceLocation);
    set_starts(c);
    if (!reset_strings(c)) {
        free_strings(c);
        fmu_free(c, c->name);
        fmu_free(c, c);
        return NULL;
    }
    c->fsm = ST_INSTANTIATED;
    return c;
}

void fmi2FreeInstance(fmi2Component comp) {
    Instance *c = (Instance *)comp;
    if (!c || c->magic != MAGIC) return;
    model_free(c);
    free_strings(c);
    c->magic = 0;
    fmu_free(c, c->name);
    c->name = NULL;
    fmu_free(c, c);
}

fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Instance *c = enter(comp, "fmi2SetupExperiment", ST_INSTANTIATED);
    (void)toleranceDefined;
    (void)tolerance;
    if (!c) return fmi2Error;
    if (!isfinite(startTime)) return FMU_ERROR(c, "fmi2SetupExperiment: startTime %g is not finite", startTime);
    if (stopTimeDefined && !(isfinite(stopTime) && stopTime >= startTime))
        return FMU_ERROR(c, "fmi2SetupExperiment: stopTime %g must be finite and >= startTime %g", stopTime,
                         startTime);
    c->start_time = startTime;
    c->stop_defined = stopTimeDefined ? 1 : 0;
    c->stop_time = stopTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component comp) {
    Instance *c = enter(comp, "fmi2EnterInitializationMode", ST_INSTANTIATED);
    if (!c) return fmi2Error;
    c->d.time = c->d.t_base = c->start_time;
    c->d.n_steps = 0;
    c->d.h_fixed = 0.0;
    c->fsm = ST_INIT;
    return fmi2OK;
}

/* Every Real and Integer of d within its declared range (and finite). */
static fmi2Status check_ranges(Instance *c, const Dyn *d) {
    int k;
    for (k = 0; k < NR; k++)
        if (check_real_range(c, k, d->R[k]) != fmi2OK) return fmi2Error;
    for (k = 0; k < NI; k++)
        if (d->I[k] < INT_INFO[k].lo || d->I[k] > INT_INFO[k].hi)
            return FMU_ERROR(c, "%s = %d out of range [%d, %d]", INT_INFO[k].name, d->I[k], INT_INFO[k].lo,
                             INT_INFO[k].hi);
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component comp) {
    Instance *c = enter(comp, "fmi2ExitInitializationMode", ST_INIT);
    if (!c) return fmi2Error;
    /* inputs and parameters passed the checks when set; starts are checked here */
    if (check_ranges(c, &c->d) != fmi2OK) return fmi2Error;
    if (initialize(c) != fmi2OK) return fmi2Error;
    c->fsm = ST_STEP_COMPLETE;
    c->last_successful_time = c->d.time;
    return fmi2OK;
}

static fmi2Status initialize(Instance *c) {
    if (model_check(c) != fmi2OK) return fmi2Error;
    model_free(c); /* a repeated initialization starts clean */
    c->static_key = 0;
    c->d.time = c->d.t_base = c->start_time;
    c->d.n_steps = 0;
    c->d.h_fixed = 0.0;
    memset(&c->d.m, 0, sizeof c->d.m);
    if (model_static(c) != fmi2OK) return fmi2Error;
    c->static_key = param_key(c);
    if (model_init(c) != fmi2OK) return fmi2Error;
    model_outputs(c);
    c->d.dirty = 0;
    return check_outputs(c, "initialization");
}

fmi2Status fmi2Terminate(fmi2Component comp) {
    Instance *c = enter(comp, "fmi2Terminate", ST_STEP_COMPLETE | ST_STEP_FAILED);
    if (!c) return fmi2Error;
    c->fsm = ST_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component comp) {
    Instance *c = enter(comp, "fmi2Reset", ANY_STATE);
    if (!c) return fmi2Error;
    model_free(c);
    c->static_key = 0;
    set_starts(c);
    if (!reset_strings(c)) {
        c->fsm = ST_FATAL;
        return FMU_ERROR(c, "fmi2Reset: out of memory");
    }
    c->start_time = 0.0;
    c->stop_defined = 0;
    c->fsm = ST_INSTANTIATED;
    return fmi2OK;
}

/* ------------------------------------------------------------------ get / set */

#define CHECK_ARRAYS(fn)                                                                  \
    if (nvr > 0 && (!vr || !value)) return FMU_ERROR(c, fn ": vr or value is NULL");

fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Instance *c = enter(comp, "fmi2GetReal", GET_STATES);
    size_t k;
    if (!c) return fmi2Error;
    CHECK_ARRAYS("fmi2GetReal")
    if (refresh(c) != fmi2OK) return fmi2Error;
    for (k = 0; k < nvr; k++) {
        if (!vr_ok(vr[k], NR)) return FMU_ERROR(c, "fmi2GetReal: invalid value reference %u", vr[k]);
        value[k] = c->d.R[vr[k]];
        if (!isfinite(value[k])) return FMU_ERROR(c, "fmi2GetReal: %s is not finite", REAL_INFO[vr[k]].name);
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
    Instance *c = enter(comp, "fmi2GetInteger", GET_STATES);
    size_t k;
    if (!c) return fmi2Error;
    CHECK_ARRAYS("fmi2GetInteger")
    if (refresh(c) != fmi2OK) return fmi2Error;
    for (k = 0; k < nvr; k++) {
        if (!vr_ok(vr[k], NI))
            return FMU_ERROR(c, "fmi2GetInteger: invalid value reference %u", vr[k]);
        value[k] = c->d.I[vr[k]];
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
    Instance *c = enter(comp, "fmi2GetBoolean", GET_STATES);
    size_t k;
    if (!c) return fmi2Error;
    CHECK_ARRAYS("fmi2GetBoolean")
    if (refresh(c) != fmi2OK) return fmi2Error;
    for (k = 0; k < nvr; k++) {
        if (!vr_ok(vr[k], NB))
            return FMU_ERROR(c, "fmi2GetBoolean: invalid value reference %u", vr[k]);
        value[k] = c->d.B[vr[k]];
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    Instance *c = enter(comp, "fmi2GetString", GET_STATES);
    size_t k;
    if (!c) return fmi2Error;
    CHECK_ARRAYS("fmi2GetString")
    for (k = 0; k < nvr; k++) {
        if (!vr_ok(vr[k], NS))
            return FMU_ERROR(c, "fmi2GetString: invalid value reference %u", vr[k]);
        value[k] = c->S[vr[k]];
    }
    return fmi2OK;
}

/* Setters check every element before changing anything: a rejected call has no effect. */
fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Instance *c = enter(comp, "fmi2SetReal", SET_STATES);
    size_t k;
    if (!c) return fmi2Error;
    CHECK_ARRAYS("fmi2SetReal")
    for (k = 0; k < nvr; k++) {
        if (!vr_ok(vr[k], NR)) return FMU_ERROR(c, "fmi2SetReal: invalid value reference %u", vr[k]);
        if (settable(c, REAL_INFO[vr[k]].name, REAL_INFO[vr[k]].causality) != fmi2OK) return fmi2Error;
        if (check_real_range(c, (int)vr[k], value[k]) != fmi2OK) return fmi2Error;
    }
    for (k = 0; k < nvr; k++) {
        c->d.R[vr[k]] = value[k];
        c->d.dR1[vr[k]] = c->d.dR2[vr[k]] = 0.0;
    }
    if (nvr) c->d.dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    Instance *c = enter(comp, "fmi2SetInteger", SET_STATES);
    size_t k;
    if (!c) return fmi2Error;
    CHECK_ARRAYS("fmi2SetInteger")
    for (k = 0; k < nvr; k++) {
        const IntInfo *vi;
        if (!vr_ok(vr[k], NI))
            return FMU_ERROR(c, "fmi2SetInteger: invalid value reference %u", vr[k]);
        vi = &INT_INFO[vr[k]];
        if (settable(c, vi->name, vi->causality) != fmi2OK) return fmi2Error;
        if (value[k] < vi->lo || value[k] > vi->hi)
            return FMU_ERROR(c, "%s = %d out of range [%d, %d]", vi->name, value[k], vi->lo, vi->hi);
    }
    for (k = 0; k < nvr; k++) c->d.I[vr[k]] = value[k];
    if (nvr) c->d.dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    Instance *c = enter(comp, "fmi2SetBoolean", SET_STATES);
    size_t k;
    if (!c) return fmi2Error;
    CHECK_ARRAYS("fmi2SetBoolean")
    for (k = 0; k < nvr; k++) {
        if (!vr_ok(vr[k], NB))
            return FMU_ERROR(c, "fmi2SetBoolean: invalid value reference %u", vr[k]);
        if (settable(c, BOOL_INFO[vr[k]].name, BOOL_INFO[vr[k]].causality) != fmi2OK) return fmi2Error;
    }
    for (k = 0; k < nvr; k++) c->d.B[vr[k]] = value[k] ? fmi2True : fmi2False;
    if (nvr) c->d.dirty = 1;
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    Instance *c = enter(comp, "fmi2SetString", SET_STATES);
    size_t k;
    if (!c) return fmi2Error;
    CHECK_ARRAYS("fmi2SetString")
    for (k = 0; k < nvr; k++) {
        if (!vr_ok(vr[k], NS))
            return FMU_ERROR(c, "fmi2SetString: invalid value reference %u", vr[k]);
        if (settable(c, STR_INFO[vr[k]].name, STR_INFO[vr[k]].causality) != fmi2OK) return fmi2Error;
        if (!value[k]) return FMU_ERROR(c, "fmi2SetString: value of %s is NULL", STR_INFO[vr[k]].name);
    }
    for (k = 0; k < nvr; k++)
        if (!set_string(c, (int)vr[k], value[k])) return FMU_ERROR(c, "fmi2SetString: out of memory");
    return fmi2OK;
}

/* ------------------------------------------------------------------ FMU state */

typedef struct {
    unsigned magic;
    int fsm;
    unsigned long long static_key, string_key; /* parameters of the saving instance's ModelStatic, its strings */
    int stop_defined;
    double last_successful_time;
    double start_time, stop_time;
    Dyn d;
} Snapshot;

fmi2Status fmi2GetFMUstate(fmi2Component comp, fmi2FMUstate *FMUstate) {
    Instance *c = enter(comp, "fmi2GetFMUstate", ANY_STATE);
    Snapshot *s;
    if (!c) return fmi2Error;
    if (!FMUstate) return FMU_ERROR(c, "fmi2GetFMUstate: FMUstate is NULL");
    s = (Snapshot *)*FMUstate;
    if (s && s->magic != STATE_MAGIC) return FMU_ERROR(c, "fmi2GetFMUstate: *FMUstate is not a state of this FMU");
    if (!s) s = (Snapshot *)fmu_calloc(c, 1, sizeof(Snapshot));
    if (!s) return FMU_ERROR(c, "fmi2GetFMUstate: out of memory");
    s->magic = STATE_MAGIC;
    s->fsm = c->fsm;
    s->static_key = c->static_key;
    s->string_key = string_key(c);
    s->last_successful_time = c->last_successful_time;
    s->start_time = c->start_time;
    s->stop_defined = c->stop_defined;
    s->stop_time = c->stop_time;
    s->d = c->d;
    *FMUstate = s;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component comp, fmi2FMUstate FMUstate) {
    Instance *c = enter(comp, "fmi2SetFMUstate", ANY_STATE);
    const Snapshot *s = (const Snapshot *)FMUstate;
    int post;
    if (!c) return fmi2Error;
    if (!s || s->magic != STATE_MAGIC) return FMU_ERROR(c, "fmi2SetFMUstate: not a state of this FMU");
    /* FMI 2.0 allows the call in every state but fatal: the instance takes the saved state
     * whole, including the state machine (a state saved in stepComplete restored into a fresh
     * instance continues with fmi2DoStep, as fmusim --initial-fmu-state-file does). Strings
     * are not in the state: after initialization they must be those it was saved with. */
    post = (s->fsm & (ST_INSTANTIATED | ST_INIT)) == 0;
    if (post && s->string_key != string_key(c))
        return FMU_ERROR(c, "fmi2SetFMUstate: the state was saved with other String parameter values; set "
                            "them to those values first");
    c->d = s->d;
    c->fsm = s->fsm;
    c->last_successful_time = s->last_successful_time;
    c->start_time = s->start_time;
    c->stop_defined = s->stop_defined;
    c->stop_time = s->stop_time;
    if (post && s->static_key != c->static_key) { /* fixed data of other parameters, or none yet */
        model_free(c);
        c->static_key = 0;
        if (model_static(c) != fmi2OK) {
            c->fsm = ST_ERROR;
            return FMU_ERROR(c, "fmi2SetFMUstate: rebuilding the fixed data of the state failed");
        }
        c->static_key = s->static_key;
    }
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component comp, fmi2FMUstate *FMUstate) {
    Instance *c = enter(comp, "fmi2FreeFMUstate", ANY_STATE);
    Snapshot *s;
    if (!c) return fmi2Error;
    if (!FMUstate) return FMU_ERROR(c, "fmi2FreeFMUstate: FMUstate is NULL");
    s = (Snapshot *)*FMUstate;
    if (!s) return fmi2OK;
    if (s->magic != STATE_MAGIC) return FMU_ERROR(c, "fmi2FreeFMUstate: not a state of this FMU");
    s->magic = 0;
    fmu_free(c, s);
    *FMUstate = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component comp, fmi2FMUstate FMUstate, size_t *size) {
    Instance *c = enter(comp, "fmi2SerializedFMUstateSize", ANY_STATE);
    if (!c) return fmi2Error;
    if (!size) return FMU_ERROR(c, "fmi2SerializedFMUstateSize: size is NULL");
    if (!FMUstate || ((Snapshot *)FMUstate)->magic != STATE_MAGIC)
        return FMU_ERROR(c, "fmi2SerializedFMUstateSize: not a state of this FMU");
    *size = sizeof(Snapshot);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component comp, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    Instance *c = enter(comp, "fmi2SerializeFMUstate", ANY_STATE);
    if (!c) return fmi2Error;
    if (!FMUstate || ((Snapshot *)FMUstate)->magic != STATE_MAGIC)
        return FMU_ERROR(c, "fmi2SerializeFMUstate: not a state of this FMU");
    if (!serializedState || size < sizeof(Snapshot))
        return FMU_ERROR(c, "fmi2SerializeFMUstate: buffer of %zu bytes, %zu needed", size, sizeof(Snapshot));
    memcpy(serializedState, FMUstate, sizeof(Snapshot));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component comp, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    Instance *c = enter(comp, "fmi2DeSerializeFMUstate", ANY_STATE);
    Snapshot tmp, *s;
    if (!c) return fmi2Error;
    if (!serializedState || !FMUstate || size != sizeof(Snapshot))
        return FMU_ERROR(c, "fmi2DeSerializeFMUstate: expected %zu bytes, got %zu", sizeof(Snapshot), size);
    memcpy(&tmp, serializedState, sizeof tmp);
    if (tmp.magic != STATE_MAGIC || (tmp.fsm & ANY_STATE) == 0 || (tmp.fsm & (tmp.fsm - 1)) != 0)
        return FMU_ERROR(c, "fmi2DeSerializeFMUstate: bytes are not a state of this FMU");
    /* any bytes of the right size may arrive: a state whose parameters are out of their
       ranges (an array length, say) would be used as an index later */
    if (check_ranges(c, &tmp.d) != fmi2OK)
        return FMU_ERROR(c, "fmi2DeSerializeFMUstate: the bytes hold values out of range (a corrupted state?)");
    s = (Snapshot *)*FMUstate;
    if (s && s->magic != STATE_MAGIC) return FMU_ERROR(c, "fmi2DeSerializeFMUstate: *FMUstate is invalid");
    if (!s) s = (Snapshot *)fmu_calloc(c, 1, sizeof(Snapshot));
    if (!s) return FMU_ERROR(c, "fmi2DeSerializeFMUstate: out of memory");
    *s = tmp;
    *FMUstate = s;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component comp, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    Instance *c = enter(comp, "fmi2GetDirectionalDerivative", ANY_STATE);
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown, (void)dvUnknown;
    if (!c) return fmi2Error;
    return FMU_ERROR(c, "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative=false)");
}

/* ------------------------------------------------------------------ co-simulation */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    Instance *c = enter(comp, "fmi2SetRealInputDerivatives", SET_STATES);
    size_t k;
    if (!c) return fmi2Error;
    if (nvr > 0 && (!vr || !order || !value)) return FMU_ERROR(c, "fmi2SetRealInputDerivatives: NULL argument");
    for (k = 0; k < nvr; k++) {
        if (!vr_ok(vr[k], NR) || REAL_INFO[vr[k]].causality != CAUS_INPUT)
            return FMU_ERROR(c, "fmi2SetRealInputDerivatives: %u is not a Real input", vr[k]);
        if (order[k] < 1 || order[k] > 2)
            return FMU_ERROR(c, "fmi2SetRealInputDerivatives: order %d of %s not in 1..2", order[k],
                             REAL_INFO[vr[k]].name);
        if (!isfinite(value[k]))
            return FMU_ERROR(c, "fmi2SetRealInputDerivatives: derivative of %s is not finite",
                             REAL_INFO[vr[k]].name);
    }
    for (k = 0; k < nvr; k++) {
        if (order[k] == 1) c->d.dR1[vr[k]] = value[k];
        else c->d.dR2[vr[k]] = value[k];
    }
    return fmi2OK;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    Instance *c = enter(comp, "fmi2GetRealOutputDerivatives",
                        ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED | ST_ERROR);
    size_t k;
    if (!c) return fmi2Error;
    if (nvr > 0 && (!vr || !order || !value)) return FMU_ERROR(c, "fmi2GetRealOutputDerivatives: NULL argument");
    if (refresh(c) != fmi2OK) return fmi2Error;
    for (k = 0; k < nvr; k++) {
        if (!vr_ok(vr[k], NR) || REAL_INFO[vr[k]].causality != CAUS_OUTPUT)
            return FMU_ERROR(c, "fmi2GetRealOutputDerivatives: %u is not a Real output", vr[k]);
        if (order[k] < 1 || order[k] > 2)
            return FMU_ERROR(c, "fmi2GetRealOutputDerivatives: order %d not in 1..2", order[k]);
        if (model_output_derivative(c, (int)vr[k], order[k], &value[k]) != fmi2OK) return fmi2Error;
        if (!isfinite(value[k]))
            return FMU_ERROR(c, "fmi2GetRealOutputDerivatives: derivative of %s is not finite",
                             REAL_INFO[vr[k]].name);
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *c = enter(comp, "fmi2DoStep", ST_STEP_COMPLETE);
    double t, h, t_new, tol;
    fmi2Status status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!c) return fmi2Error;
    t = c->d.time;
    h = communicationStepSize;
    if (!isfinite(currentCommunicationPoint) || !isfinite(h) || !(h > 0.0))
        return FMU_ERROR(c, "fmi2DoStep: need a finite time and a step size > 0 (got t = %g, h = %g)",
                         currentCommunicationPoint, h);
    tol = 1e-9 * (fabs(t) > h ? fabs(t) : h);
    if (fabs(currentCommunicationPoint - t) > tol)
        return FMU_ERROR(c, "fmi2DoStep: communication point %.17g does not match the FMU time %.17g",
                         currentCommunicationPoint, t);
    if (h == c->d.h_fixed) {
        t_new = c->d.t_base + (double)(c->d.n_steps + 1) * h;
    } else {
        t_new = t + h;
    }
    if (!(t_new > t)) return FMU_ERROR(c, "fmi2DoStep: step size %g too small at t = %g", h, t);
    if (c->stop_defined && t_new > c->stop_time + 1e-9 * (fabs(c->stop_time) > h ? fabs(c->stop_time) : h))
        return FMU_ERROR(c, "fmi2DoStep: t + h = %.17g is past the stop time %.17g", t_new, c->stop_time);
    if (refresh(c) != fmi2OK) return fmi2Error; /* input events are applied at the communication point */
    status = model_step(c, t, t_new - t);
    if (status == fmi2OK) status = check_outputs(c, "fmi2DoStep");
    if (status != fmi2OK) {
        c->fsm = ST_ERROR;
        return FMU_ERROR(c, "fmi2DoStep: step from t = %g failed", t);
    }
    if (h == c->d.h_fixed) {
        c->d.n_steps += 1;
    } else {
        c->d.t_base = t;
        c->d.h_fixed = h;
        c->d.n_steps = 1;
    }
    c->d.time = t_new;
    memset(c->d.dR1, 0, sizeof c->d.dR1); /* input derivatives hold for one step */
    memset(c->d.dR2, 0, sizeof c->d.dR2);
    model_outputs(c);
    c->d.dirty = 0;
    if (check_outputs(c, "fmi2DoStep") != fmi2OK) {
        c->fsm = ST_ERROR;
        return fmi2Error;
    }
    c->last_successful_time = t_new;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component comp) {
    Instance *c = enter(comp, "fmi2CancelStep", ANY_STATE);
    if (!c) return fmi2Error;
    return FMU_ERROR(c, "fmi2CancelStep: doStep is synchronous; there is nothing to cancel");
}

/* Status kinds the FMU cannot provide (doStep is synchronous, never pending) give fmi2Discard,
 * as FMI 2.0 prescribes; a NULL value pointer is an error. */
static fmi2Status no_status(Instance *c, const char *fn, fmi2StatusKind s) {
    fmu_log(c, fmi2Discard, "logStatusDiscard", "%s: status kind %d not available (doStep is synchronous)", fn,
            (int)s);
    return fmi2Discard;
}

#define STATUS_STATES (ST_STEP_COMPLETE | ST_STEP_FAILED | ST_TERMINATED)

fmi2Status fmi2GetStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Status *value) {
    Instance *c = enter(comp, "fmi2GetStatus", STATUS_STATES);
    if (!c) return fmi2Error;
    if (!value) return FMU_ERROR(c, "fmi2GetStatus: value is NULL");
    return no_status(c, "fmi2GetStatus", s);
}

fmi2Status fmi2GetRealStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Real *value) {
    Instance *c = enter(comp, "fmi2GetRealStatus", STATUS_STATES);
    if (!c) return fmi2Error;
    if (!value) return FMU_ERROR(c, "fmi2GetRealStatus: value is NULL");
    if (s != fmi2LastSuccessfulTime) return no_status(c, "fmi2GetRealStatus", s);
    *value = c->last_successful_time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Integer *value) {
    Instance *c = enter(comp, "fmi2GetIntegerStatus", STATUS_STATES);
    if (!c) return fmi2Error;
    if (!value) return FMU_ERROR(c, "fmi2GetIntegerStatus: value is NULL");
    return no_status(c, "fmi2GetIntegerStatus", s);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Boolean *value) {
    Instance *c = enter(comp, "fmi2GetBooleanStatus", STATUS_STATES);
    if (!c) return fmi2Error;
    if (!value) return FMU_ERROR(c, "fmi2GetBooleanStatus: value is NULL");
    if (s != fmi2Terminated) return no_status(c, "fmi2GetBooleanStatus", s);
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component comp, const fmi2StatusKind s, fmi2String *value) {
    Instance *c = enter(comp, "fmi2GetStringStatus", STATUS_STATES);
    if (!c) return fmi2Error;
    if (!value) return FMU_ERROR(c, "fmi2GetStringStatus: value is NULL");
    return no_status(c, "fmi2GetStringStatus", s);
}
