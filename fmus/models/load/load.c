/* load FMU callbacks: step, pulse, table, UL 1034 ram; equations in README.md. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ode.h"
#include "runtime.h"

#define G_N 9.80665          /* standard gravity, m/s^2 */
#define PI_D 3.141592653589793
#define MAX_TABLE_BYTES (16L << 20)

static double t_tol(double t) { return 1e-12 * (fabs(t) > 1.0 ? fabs(t) : 1.0); }

/* ------------------------------------------------------------------ table */

/* Parse "time,F_ex" rows (newline or ';' separated, optional header) into ms. */
static fmi2Status parse_table(Instance *c, const char *text, const char *where) {
    ModelStatic *ms = &c->ms;
    size_t cap = 16, len = strlen(text);
    const char *p = text, *end = text + len;
    int row = 0;
    ms->t = (double *)fmu_calloc(c, cap, sizeof(double));
    ms->F = (double *)fmu_calloc(c, cap, sizeof(double));
    ms->n = 0;
    if (!ms->t || !ms->F) return FMU_ERROR(c, "load: out of memory for the table");
    while (p < end) {
        const char *eol = p;
        char line[256], *q, *r;
        double a, b;
        size_t n;
        while (eol < end && *eol != '\n' && *eol != ';') eol++;
        n = (size_t)(eol - p);
        row++;
        if (n >= sizeof line) return FMU_ERROR(c, "load: %s row %d is longer than 255 characters", where, row);
        memcpy(line, p, n);
        line[n] = '\0';
        p = eol < end ? eol + 1 : end;
        for (q = line; *q == ' ' || *q == '\t' || *q == '\r'; q++) {}
        if (*q == '\0' || *q == '#') continue;
        a = strtod(q, &r);
        if (r == q) {
            if (ms->n == 0 && row == 1) continue; /* header */
            return FMU_ERROR(c, "load: %s row %d: \"%s\" is not 'time,F_ex'", where, row, line);
        }
        while (*r == ' ' || *r == '\t' || *r == ',') r++;
        q = r;
        b = strtod(q, &r);
        while (*r == ' ' || *r == '\t' || *r == '\r') r++;
        if (r == q || *r != '\0') return FMU_ERROR(c, "load: %s row %d: \"%s\" is not 'time,F_ex'", where, row, line);
        if (!isfinite(a) || !isfinite(b)) return FMU_ERROR(c, "load: %s row %d: non-finite number", where, row);
        if (ms->n > 0 && !(a > ms->t[ms->n - 1]))
            return FMU_ERROR(c, "load: %s row %d: time %g must be greater than the previous %g", where, row, a,
                             ms->t[ms->n - 1]);
        if ((size_t)ms->n == cap) {
            double *t2 = (double *)fmu_calloc(c, 2 * cap, sizeof(double));
            double *F2 = (double *)fmu_calloc(c, 2 * cap, sizeof(double));
            if (!t2 || !F2) {
                fmu_free(c, t2);
                fmu_free(c, F2);
                return FMU_ERROR(c, "load: out of memory for the table");
            }
            memcpy(t2, ms->t, cap * sizeof(double));
            memcpy(F2, ms->F, cap * sizeof(double));
            fmu_free(c, ms->t);
            fmu_free(c, ms->F);
            ms->t = t2;
            ms->F = F2;
            cap *= 2;
        }
        ms->t[ms->n] = a;
        ms->F[ms->n] = b;
        ms->n++;
    }
    if (ms->n < 1) return FMU_ERROR(c, "load: %s has no rows 'time,F_ex'", where);
    return fmi2OK;
}

static fmi2Status load_table(Instance *c) {
    const char *file = SV(file);
    char path[8192];
    FILE *fh;
    long size;
    char *text;
    fmi2Status st;
    if (SV(table)[0]) return parse_table(c, SV(table), "parameter table");
    if (!file[0]) return FMU_ERROR(c, "load: kind = table needs the parameter table or file");
    if (fmu_resource_path(c, "load: file", file, path, sizeof path) != fmi2OK) return fmi2Error;
    fh = fopen(path, "rb");
    if (!fh) return FMU_ERROR(c, "load: cannot open table file \"%s\"", path);
    if (fseek(fh, 0, SEEK_END) != 0 || (size = ftell(fh)) < 0 || size > MAX_TABLE_BYTES || fseek(fh, 0, SEEK_SET) != 0) {
        fclose(fh);
        return FMU_ERROR(c, "load: cannot read table file \"%s\" (or larger than 16 MB)", path);
    }
    text = (char *)fmu_calloc(c, (size_t)size + 1, 1);
    if (!text) {
        fclose(fh);
        return FMU_ERROR(c, "load: out of memory reading \"%s\"", path);
    }
    if (fread(text, 1, (size_t)size, fh) != (size_t)size) {
        fclose(fh);
        fmu_free(c, text);
        return FMU_ERROR(c, "load: cannot read table file \"%s\"", path);
    }
    fclose(fh);
    text[size] = '\0';
    st = parse_table(c, text, path);
    fmu_free(c, text);
    return st;
}

/* table value and slope at t (end values held, right-hand slope) */
static double table_at(const Instance *c, double t, double *slope) {
    const ModelStatic *ms = &c->ms;
    int lo = 0, hi = ms->n - 1;
    *slope = 0.0;
    if (ms->n == 0) return 0.0;
    if (t <= ms->t[0]) return ms->F[0];
    if (t >= ms->t[hi]) return ms->F[hi];
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (ms->t[mid] <= t) lo = mid;
        else hi = mid;
    }
    *slope = (ms->F[hi] - ms->F[lo]) / (ms->t[hi] - ms->t[lo]);
    return ms->F[lo] + *slope * (t - ms->t[lo]);
}

/* ------------------------------------------------------------------ analytic loads */

/* F_ex and its first two time derivatives at t for step, pulse, table */
static void analytic(const Instance *c, double t, double d[3]) {
    d[0] = d[1] = d[2] = 0.0;
    if (IV(kind) == VR_kind_STEP) {
        if (t >= RV(t_start) - t_tol(RV(t_start))) d[0] = RV(F);
    } else if (IV(kind) == VR_kind_PULSE) {
        double s = t - RV(t_start), w = PI_D / RV(duration);
        if (s >= -t_tol(RV(t_start)) && s <= RV(duration)) {
            double sn = sin(w * s);
            d[0] = RV(F_peak) * sn * sn;
            d[1] = RV(F_peak) * w * sin(2.0 * w * s);
            d[2] = 2.0 * RV(F_peak) * w * w * cos(2.0 * w * s);
        }
    } else if (IV(kind) == VR_kind_TABLE) {
        d[0] = table_at(c, t, &d[1]);
    }
}

/* ------------------------------------------------------------------ UL 1034 ram */

static double buffer_force(const Instance *c, const double *y) {
    double F;
    if (!(y[0] > 0.0)) return 0.0;
    F = RV(buffer_k) * pow(y[0], RV(buffer_n)) * (1.0 + RV(buffer_c) * y[1]);
    return F > 0.0 ? F : 0.0;
}

static void ram_deriv(void *ctx, double t, const double *y, double *dy) {
    const Instance *c = (const Instance *)ctx;
    (void)t;
    dy[0] = y[1];
    dy[1] = -buffer_force(c, y) / RV(ram_mass);
}

static double ram_event(void *ctx, double t, const double *y) {
    (void)ctx, (void)t;
    return y[0]; /* the ram leaves the buffer when delta < 0 */
}

static double arrival_speed(const Instance *c) {
    double L = RV(cable_length), d = RV(pullback);
    return sqrt(2.0 * G_N * (L - sqrt(L * L - d * d)));
}

/* dF_b/dt and d2F_b/dt2 on the buffer */
static void ram_derivatives(const Instance *c, double d[3]) {
    const double *y = c->d.m.y;
    double k = RV(buffer_k), n = RV(buffer_n), cb = RV(buffer_c), M = RV(ram_mass);
    double del = y[0], w = y[1], Fb = buffer_force(c, y), a, dF, ap, pn1, pn2;
    d[0] = Fb;
    d[1] = d[2] = 0.0;
    if (c->d.m.phase != 1 || !(del > 0.0) || !(Fb > 0.0)) return;
    a = -Fb / M;
    pn1 = pow(del, n - 1.0);
    pn2 = del > 1e-12 ? pow(del, n - 2.0) : 0.0;
    dF = k * n * pn1 * w * (1.0 + cb * w) + k * pow(del, n) * cb * a;
    ap = -dF / M;
    d[1] = dF;
    d[2] = k * n * (n - 1.0) * pn2 * w * w * (1.0 + cb * w) + k * n * pn1 * a * (1.0 + cb * w) +
           2.0 * k * n * pn1 * w * cb * a + k * pow(del, n) * cb * ap;
}

/* ------------------------------------------------------------------ armature mount */

/* With mount_k > 0 the load pulls the door side (mass mount_m, opening y[2], speed
   y[3]); the rubber washer between it and the armature (opening x_a, speed v_a, inputs
   held over the step) carries F_w = k (x_d - x_a) + c (v_d - v_a), which is F_ex. */
static int mounted(const Instance *c) { return RV(mount_k) > 0.0; }

static double mount_force(const Instance *c, const double *door) {
    return RV(mount_k) * (door[0] - RV(x_a)) + RV(mount_c) * (door[1] - RV(v_a));
}

/* force of the load on the door side at t (the ram's share, or the analytic load) */
static double load_force(const Instance *c, double t, const double *ram) {
    double d[3];
    if (IV(kind) == VR_kind_UL1034) return c->d.m.phase == 1 ? RV(transfer) * buffer_force(c, ram) : 0.0;
    analytic(c, t, d);
    return d[0];
}

/* the door side alone (off the buffer): y = (x_d, v_d) */
static void door_deriv(void *ctx, double t, const double *y, double *dy) {
    const Instance *c = (const Instance *)ctx;
    dy[0] = y[1];
    dy[1] = (load_force(c, t, c->d.m.y) - mount_force(c, y)) / RV(mount_m);
}

/* the ram on the buffer and the door side together: y = (delta, w, x_d, v_d) */
static void ram_door_deriv(void *ctx, double t, const double *y, double *dy) {
    const Instance *c = (const Instance *)ctx;
    ram_deriv(ctx, t, y, dy);
    dy[2] = y[3];
    dy[3] = (RV(transfer) * buffer_force(c, y) - mount_force(c, y + 2)) / RV(mount_m);
}

static fmi2Status door_advance(Instance *c, double t, double t_end) {
    static const double atol[2] = {1e-13, 1e-11};
    OdeProblem p;
    double tt = t;
    p.n = 2;
    p.rtol = 1e-10;
    p.atol = atol;
    p.max_steps = 100000;
    if (ode_advance(&p, door_deriv, NULL, c, &tt, t_end, c->d.m.y + 2, &c->d.m.h_door) == ODE_FAIL)
        return FMU_ERROR(c, "load: mount solver failed at t = %.9g s", tt);
    return fmi2OK;
}

/* ------------------------------------------------------------------ callbacks */

fmi2Status model_check(Instance *c) {
    if (IV(kind) == VR_kind_UL1034 && !(RV(pullback) < RV(cable_length)))
        return FMU_ERROR(c, "load: pullback = %g m must be < cable_length = %g m", RV(pullback), RV(cable_length));
    if (mounted(c) && !(RV(mount_m) > 0.0))
        return FMU_ERROR(c, "load: mount_m = %g kg must be > 0 with mount_k = %g N/m", RV(mount_m), RV(mount_k));
    return fmi2OK;
}

fmi2Status model_init(Instance *c) {
    ModelState *s = &c->d.m;
    s->phase = 0;
    s->y[0] = s->y[1] = s->y[2] = s->y[3] = 0.0;
    s->h_try = s->h_door = 0.0;
    return fmi2OK;
}

fmi2Status model_static(Instance *c) {
    if (IV(kind) == VR_kind_TABLE) return load_table(c);
    return fmi2OK;
}

fmi2Status model_step(Instance *c, double t, double h) {
    static const double atol[4] = {1e-12, 1e-9, 1e-13, 1e-11};
    ModelState *s = &c->d.m;
    double tt = t, t_end = t + h;
    OdeProblem p;
    if (IV(kind) != VR_kind_UL1034) return mounted(c) ? door_advance(c, t, t_end) : fmi2OK;
    p.n = mounted(c) ? 4 : 2;
    p.rtol = 1e-10;
    p.atol = atol;
    p.max_steps = 100000;
    if (s->phase == 0) {
        if (RV(t_start) >= t_end - t_tol(t_end)) return mounted(c) ? door_advance(c, t, t_end) : fmi2OK;
        if (RV(t_start) > tt) {
            if (mounted(c) && door_advance(c, tt, RV(t_start)) != fmi2OK) return fmi2Error;
            tt = RV(t_start);
        }
        s->phase = 1;
        s->y[0] = 0.0;
        s->y[1] = arrival_speed(c);
        FMU_EVENT(c, "ram hits the buffer at t = %.9g s with %g m/s", tt, s->y[1]);
    }
    if (s->phase == 1) {
        int r = ode_advance(&p, mounted(c) ? ram_door_deriv : ram_deriv, ram_event, c, &tt, t_end, s->y, &s->h_try);
        if (r == ODE_FAIL) return FMU_ERROR(c, "load: ram solver failed at t = %.9g s", tt);
        if (r == ODE_EVENT) {
            s->phase = 2;
            s->y[0] = 0.0;
            FMU_EVENT(c, "ram leaves the buffer at t = %.9g s with %g m/s", tt, s->y[1]);
            if (mounted(c)) return door_advance(c, tt, t_end);
        }
    } else if (mounted(c)) {
        return door_advance(c, tt, t_end);
    }
    return fmi2OK;
}

void model_outputs(Instance *c) {
    ModelState *s = &c->d.m;
    double d[3];
    RV(delta) = RV(ddelta) = RV(F_buffer) = RV(E_ram) = 0.0;
    if (IV(kind) == VR_kind_UL1034) {
        double Fb = s->phase == 1 ? buffer_force(c, s->y) : 0.0, w = s->phase == 0 ? arrival_speed(c) : s->y[1];
        RV(delta) = s->phase == 1 ? s->y[0] : 0.0;
        RV(ddelta) = s->phase == 0 ? 0.0 : s->y[1];
        RV(F_buffer) = Fb;
        RV(E_ram) = 0.5 * RV(ram_mass) * w * w;
        if (s->phase == 1 && s->y[0] > 0.0)
            RV(E_ram) += RV(buffer_k) * pow(s->y[0], RV(buffer_n) + 1.0) / (RV(buffer_n) + 1.0);
        RV(F_ex) = RV(transfer) * Fb;
    } else {
        analytic(c, c->d.time, d);
        RV(F_ex) = d[0];
    }
    RV(F_load) = RV(F_ex);
    RV(x_door) = 0.0;
    if (mounted(c)) {
        RV(F_ex) = mount_force(c, s->y + 2);
        RV(x_door) = s->y[2];
    }
}

void model_free(Instance *c) {
    fmu_free(c, c->ms.t);
    fmu_free(c, c->ms.F);
    c->ms.t = c->ms.F = NULL;
    c->ms.n = 0;
}

fmi2Status model_output_derivative(Instance *c, int vr, int order, double *value) {
    double d[3];
    if (vr != VR_F_ex) return FMU_ERROR(c, "load: derivatives only of F_ex");
    if (mounted(c)) { /* F_w: its rate with the armature's speed held, no curvature */
        const double *door = c->d.m.y + 2;
        double a = (load_force(c, c->d.time, c->d.m.y) - mount_force(c, door)) / RV(mount_m);
        *value = order == 1 ? RV(mount_k) * (door[1] - RV(v_a)) + RV(mount_c) * a : 0.0;
        return fmi2OK;
    }
    if (IV(kind) == VR_kind_UL1034) {
        ram_derivatives(c, d);
        d[1] *= RV(transfer);
        d[2] *= RV(transfer);
    } else {
        analytic(c, c->d.time, d);
    }
    *value = d[order];
    return fmi2OK;
}
