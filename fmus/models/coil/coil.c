/* coil FMU callbacks: equations in README.md (docs/lumped-model.md). */
#include <math.h>
#include <string.h>

#include "ode.h"
#include "runtime.h"

#define MU0 (4e-7 * 3.141592653589793) /* permeability of free space, H/m (the thesis's value) */

typedef struct {
    Instance *c;
    double t0; /* communication point of the current step (input polynomial origin) */
} Ctx;

static double reluctance(const Instance *c, double x) { return (RV(l) + RV(x0) + x) / (MU0 * RV(A_eq)); }

/* MMF of the eddy cells and the coil current for state y */
static double current(const Instance *c, const double *y, double *sum_theta) {
    double s = 0.0;
    int k;
    for (k = 0; k < IV(n_e); k++) s += c->d.R[VR_R_e_1 + k] * (y[Y_PHI] - y[Y_PK + k]);
    if (sum_theta) *sum_theta = s;
    return (reluctance(c, y[Y_X]) * y[Y_PHI] + s) / RV(N);
}

static double force(const Instance *c, double phi) { return phi * phi / (2.0 * MU0 * RV(A_eq)); }

static void deriv(void *ctx, double t, const double *y, double *dy) {
    const Ctx *x = (const Ctx *)ctx;
    const Instance *c = x->c;
    double tau = t - x->t0, N = RV(N);
    double i = current(c, y, NULL);
    double V = fmu_input(c, VR_V_th, tau) - RV(S_th) * (y[Y_Q] - c->d.m.q_ref);
    double R = RV(R_th) + RV(R_c), L = RV(L_th);
    double sum_R = 0.0, sum_Rd = 0.0, p_eddy = 0.0;
    int k;
    memset(dy, 0, sizeof(double) * NY);
    for (k = 0; k < IV(n_e); k++) {
        double Rk = c->d.R[VR_R_e_1 + k], theta = Rk * (y[Y_PHI] - y[Y_PK + k]);
        dy[Y_PK + k] = theta / c->d.R[VR_G_e_1 + k];
        sum_R += Rk;
        sum_Rd += Rk * dy[Y_PK + k];
        p_eddy += theta * dy[Y_PK + k];
    }
    if (L == 0.0) {
        dy[Y_PHI] = (V - R * i) / N;
    } else { /* N dphi/dt + L di/dt = V - R i, with di/dt from the MMF balance */
        double Rm = reluctance(c, y[Y_X]), vv = c->d.m.contact ? 0.0 : y[Y_V];
        dy[Y_PHI] = (V - R * i - L / N * (y[Y_PHI] * vv / (MU0 * RV(A_eq)) - sum_Rd)) / (N + L * (Rm + sum_R) / N);
    }
    if (!c->d.m.contact) {
        dy[Y_X] = y[Y_V];
        dy[Y_V] = (fmu_input(c, VR_F_ex, tau) - force(c, y[Y_PHI])) / RV(m);
    }
    dy[Y_Q] = i;
    dy[Y_EE] = p_eddy;
}

/* free: impact when x < 0; contact: release when F_ex > f_m */
static double event(void *ctx, double t, const double *y) {
    const Ctx *x = (const Ctx *)ctx;
    const Instance *c = x->c;
    if (c->d.m.contact) return force(c, y[Y_PHI]) - fmu_input(c, VR_F_ex, t - x->t0);
    return y[Y_X];
}

/* Contact logic at time tau after the communication point */
static void settle(Instance *c, double tau) {
    ModelState *s = &c->d.m;
    double F = fmu_input(c, VR_F_ex, tau), fm = force(c, s->y[Y_PHI]);
    if (s->contact && F > fm) {
        s->contact = 0;
        FMU_EVENT(c, "release at t = %.9g s: F_ex = %g N > f_m = %g N", c->d.time + tau, F, fm);
    } else if (!s->contact && s->y[Y_X] <= 0.0) {
        s->y[Y_X] = 0.0;
        if (s->y[Y_V] < 0.0) {
            s->impacts += 1;
            FMU_EVENT(c, "impact at t = %.9g s with v = %g m/s", c->d.time + tau, s->y[Y_V]);
            s->y[Y_V] = 0.0;
        }
        if (s->y[Y_V] == 0.0 && F <= fm) s->contact = 1;
    }
}

static double magnetic_energy(const Instance *c, const double *y, double phi) {
    double W = 0.5 * reluctance(c, y[Y_X]) * phi * phi;
    int k;
    for (k = 0; k < IV(n_e); k++) {
        double d = phi - y[Y_PK + k];
        W += 0.5 * c->d.R[VR_R_e_1 + k] * d * d;
    }
    return W;
}

/* The supplementary inductor (current i_join) joins the coil: new main flux phi. */
static void join(Instance *c) {
    ModelState *s = &c->d.m;
    double N = RV(N), L = RV(L_th), i2 = RV(i_join);
    double sum_R = 0.0, sum_Rp = 0.0, sum_Rpp = 0.0, a, b, phi = s->y[Y_PHI], phi_new, W0, W1, i_a;
    int k;
    for (k = 0; k < IV(n_e); k++) {
        double Rk = c->d.R[VR_R_e_1 + k], pk = s->y[Y_PK + k];
        sum_R += Rk;
        sum_Rp += Rk * pk;
        sum_Rpp += Rk * pk * pk;
    }
    a = (reluctance(c, s->y[Y_X]) + sum_R) / N; /* N i = (R_m + sum R_e) phi - sum R_e phi_k */
    b = sum_Rp / N;
    W0 = magnetic_energy(c, s->y, phi) + 0.5 * L * i2 * i2;
    if (IV(junction) == VR_junction_FLUX) {
        phi_new = (N * phi + L * i2 + L * b) / (N + L * a);
    } else { /* W_mag(phi') + L i_a^2/2 = W0, root with the larger i_a */
        double A = 0.5 * a * N + 0.5 * L * a * a, B = -sum_Rp - L * a * b, C = 0.5 * sum_Rpp + 0.5 * L * b * b - W0;
        double disc = B * B - 4.0 * A * C;
        phi_new = (-B + sqrt(disc > 0.0 ? disc : 0.0)) / (2.0 * A);
    }
    i_a = a * phi_new - b;
    W1 = magnetic_energy(c, s->y, phi_new) + 0.5 * L * i_a * i_a;
    s->y[Y_PHI] = phi_new;
    s->E_join += W0 - W1;
    FMU_EVENT(c, "inductor joined at t = %.9g s: i %g -> %g A, energy lost %g J", c->d.time, a * phi - b, i_a,
              W0 - W1);
}

/* Drive changes at the communication point */
static void input_events(Instance *c) {
    ModelState *s = &c->d.m;
    if (RV(S_th) != s->S_prev) {
        if (s->S_prev == 0.0 && RV(S_th) > 0.0) s->q_ref = s->y[Y_Q];
        s->S_prev = RV(S_th);
    }
    if (RV(L_th) != s->L_prev) {
        if (s->L_prev == 0.0 && RV(L_th) > 0.0) join(c);
        s->L_prev = RV(L_th);
    }
    settle(c, 0.0);
}

fmi2Status model_check(Instance *c) {
    (void)c;
    return fmi2OK; /* every constraint is a single-variable range, checked by the runtime */
}

fmi2Status model_init(Instance *c) {
    ModelState *s = &c->d.m;
    int k;
    s->y[Y_X] = RV(x_start);
    s->y[Y_V] = RV(v_start);
    if (IV(initial) == VR_initial_STANDBY) {
        double i0 = RV(S_th) > 0.0 ? 0.0 : RV(V_th) / (RV(R_th) + RV(R_c));
        s->y[Y_PHI] = RV(N) * i0 / reluctance(c, s->y[Y_X]);
    }
    for (k = 0; k < COIL_CELLS; k++) s->y[Y_PK + k] = s->y[Y_PHI]; /* relaxed eddy cells */
    s->L_prev = RV(L_th);
    s->S_prev = RV(S_th);
    s->q_ref = 0.0;
    s->h_try = 0.0;
    return fmi2OK;
}

fmi2Status model_step(Instance *c, double t, double h) {
    static const double scale[NY] = {1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-4, 1e-3, 1e-4, 1e-3};
    double atol[NY], tt = t, t_end = t + h;
    OdeProblem p;
    Ctx ctx;
    int k, events = 0;
    for (k = 0; k < NY; k++) atol[k] = RV(rtol) * scale[k];
    p.n = NY;
    p.rtol = RV(rtol);
    p.atol = atol;
    p.max_steps = 200000;
    ctx.c = c;
    ctx.t0 = t;
    input_events(c);
    while (tt < t_end) {
        int r;
        settle(c, tt - t);
        r = ode_advance(&p, deriv, event, &ctx, &tt, t_end, c->d.m.y, &c->d.m.h_try);
        if (r == ODE_FAIL)
            return FMU_ERROR(c, "coil: internal solver failed at t = %.9g s (too stiff or too many steps; check "
                                "R_e/G_e, rtol)", tt);
        if (r == ODE_EVENT && ++events > 1000)
            return FMU_ERROR(c, "coil: more than 1000 contact events in one step at t = %.9g s", tt);
    }
    ctx.t0 = t_end;
    settle(c, h);
    return fmi2OK;
}

void model_outputs(Instance *c) {
    ModelState *s = &c->d.m;
    double dy[NY], st, i, phi, Rm;
    Ctx ctx;
    int k;
    input_events(c); /* may change the state (junction): read it afterwards */
    phi = s->y[Y_PHI];
    ctx.c = c;
    ctx.t0 = c->d.time;
    deriv(&ctx, c->d.time, s->y, dy);
    i = current(c, s->y, &st);
    Rm = reluctance(c, s->y[Y_X]);
    RV(i) = i;
    RV(V_sens) = RV(R_c) * i + RV(N) * dy[Y_PHI];
    RV(x) = s->y[Y_X];
    RV(v) = s->contact ? 0.0 : s->y[Y_V];
    RV(f_m) = force(c, phi);
    RV(phi) = phi;
    RV(psi) = RV(N) * phi;
    RV(phi_fl) = RV(N) * i / Rm;
    RV(x_eddy) = phi != 0.0 ? MU0 * RV(A_eq) * st / phi : 0.0;
    RV(W_mag) = magnetic_energy(c, s->y, phi);
    RV(P_eddy) = 0.0;
    for (k = 0; k < IV(n_e); k++) RV(P_eddy) += c->d.R[VR_R_e_1 + k] * (phi - s->y[Y_PK + k]) * dy[Y_PK + k];
    RV(E_eddy) = s->y[Y_EE];
    RV(q) = s->y[Y_Q];
    RV(E_join) = s->E_join;
    IV(impacts) = s->impacts;
    BV(contact) = s->contact;
}

fmi2Status model_static(Instance *c) {
    (void)c;
    return fmi2OK; /* no fixed data */
}

void model_free(Instance *c) { (void)c; }

fmi2Status model_output_derivative(Instance *c, int vr, int order, double *value) {
    (void)vr, (void)order, (void)value;
    return FMU_ERROR(c, "coil: output derivatives are not provided");
}
