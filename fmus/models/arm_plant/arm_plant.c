/* arm_plant FMU callbacks: planar n-link arm, equations in README.md.
 *
 *   H(q) qdd + C(q, qd) qd + g(q) = u_act - mu qd_passive - d qd
 *
 * integrated over each communication step with the inputs held (or following their
 * derivatives, if the master sets them), by the adaptive
 * Dormand-Prince 5(4) of the runtime (ode.c) at rtol = RV(rtol), atol = 1e-2 rtol. */
#include <math.h>

#include "ode.h"
#include "runtime.h"

#define PAR(base, k) (c->d.R[VR_##base##_1 + (k)])

static int n_links(const Instance *c) { return IV(n); }

/* Torque of joint k at tau after the communication point: held, or the polynomial of
 * the input derivatives when the master gives them (fmi2SetRealInputDerivatives). */
static double torque_in(const Instance *c, int k, double tau) {
    return c->d.B[VR_passive_1 + k] ? 0.0 : fmu_input(c, VR_u1 + k, tau);
}

/* Forward dynamics qdd at state y (q, qd) with the torques at tau; -1 if H is not SPD. */
static int accel(const Instance *c, const ArmModel *a, const double *y, double tau, double *qdd) {
    int n = a->n, k;
    const double *q = y, *qd = y + n;
    double H[ARM_MAX * ARM_MAX], b[ARM_MAX];
    arm_mass(a, q, H);
    arm_bias(a, q, qd, b);
    for (k = 0; k < n; k++) {
        double f = c->d.B[VR_passive_1 + k] ? PAR(mu, k) * qd[k] : 0.0;
        qdd[k] = torque_in(c, k, tau) - f - PAR(d, k) * qd[k] - b[k];
    }
    return arm_spd_solve(n, H, qdd);
}

static void deriv(void *ctx, double t, const double *y, double *dy) {
    Instance *c = (Instance *)ctx;
    int n = c->d.m.arm.n, k;
    for (k = 0; k < n; k++) dy[k] = y[n + k];
    if (accel(c, &c->d.m.arm, y, t - c->d.time, dy + n) != 0) {
        c->d.m.fail = 1;
        for (k = 0; k < n; k++) dy[n + k] = NAN; /* stops the solver */
    }
}

fmi2Status model_check(Instance *c) {
    int n = n_links(c), k, active = 0;
    for (k = 0; k < n; k++) {
        if (PAR(c, k) > PAR(l, k))
            return FMU_ERROR(c, "arm_plant: c[%d] = %g must lie on the link (0 <= c <= l[%d] = %g)", k + 1, PAR(c, k),
                             k + 1, PAR(l, k));
        active += !c->d.B[VR_passive_1 + k];
    }
    if (active == 0) return FMU_ERROR(c, "arm_plant: every one of the n = %d joints is passive; at least one must be actuated", n);
    return fmi2OK;
}

fmi2Status model_init(Instance *c) {
    ModelState *s = &c->d.m;
    double l[ARM_MAX], m[ARM_MAX], I[ARM_MAX], cc[ARM_MAX];
    int n = n_links(c), k;
    for (k = 0; k < n; k++) {
        l[k] = PAR(l, k);
        m[k] = PAR(m, k);
        I[k] = PAR(I, k);
        cc[k] = PAR(c, k);
        s->y[k] = PAR(q0, k);
        s->y[n + k] = PAR(qd0, k);
    }
    arm_setup(&s->arm, n, l, m, I, cc, RV(gravity));
    s->h_try = 0.0;
    s->fail = 0;
    return fmi2OK;
}

/* A restored FMU state (fmi2DeSerializeFMUstate takes any bytes of the right size)
 * must be consistent before it indexes anything. */
static int state_valid(const Instance *c) { return IV(n) >= 1 && IV(n) <= ARM_MAX && c->d.m.arm.n == IV(n); }

fmi2Status model_step(Instance *c, double t, double h) {
    ModelState *s = &c->d.m;
    int n = s->arm.n, k;
    if (!state_valid(c)) return FMU_ERROR(c, "arm_plant: the model state is inconsistent (a corrupted FMU state?)");
    double atol[2 * ARM_MAX], tt = t;
    OdeProblem p;
    for (k = 0; k < 2 * n; k++) atol[k] = 1e-2 * RV(rtol);
    p.n = 2 * n;
    p.rtol = RV(rtol);
    p.atol = atol;
    p.max_steps = 200000;
    s->fail = 0;
    if (ode_advance(&p, deriv, NULL, c, &tt, t + h, s->y, &s->h_try) != ODE_DONE)
        return FMU_ERROR(c, "arm_plant: internal solver failed at t = %.9g s (%s)", tt,
                         s->fail ? "mass matrix not positive definite" : "too many steps or a non-finite state");
    return fmi2OK;
}

void model_outputs(Instance *c) {
    ModelState *s = &c->d.m;
    const ArmModel *a = &s->arm;
    int n = a->n, k;
    double qdd[ARM_MAX], x[2], J[2 * ARM_MAX];
    if (!state_valid(c)) {
        FMU_ERROR(c, "arm_plant: the model state is inconsistent (a corrupted FMU state?)");
        RV(x_e) = NAN; /* the runtime refuses the outputs */
        return;
    }
    for (k = 0; k < ARM_MAX; k++)
        c->d.R[VR_q1 + k] = c->d.R[VR_qd1 + k] = c->d.R[VR_qdd1 + k] = 0.0;
    if (accel(c, a, s->y, 0.0, qdd) != 0) {
        FMU_ERROR(c, "arm_plant: the mass matrix is not positive definite at t = %g s", c->d.time);
        for (k = 0; k < n; k++) qdd[k] = NAN; /* the runtime refuses the non-finite output */
    }
    arm_fk(a, s->y, x);
    arm_jacobian(a, s->y, J);
    RV(x_e) = x[0];
    RV(y_e) = x[1];
    RV(vx_e) = RV(vy_e) = 0.0;
    for (k = 0; k < n; k++) {
        c->d.R[VR_q1 + k] = s->y[k];
        c->d.R[VR_qd1 + k] = s->y[n + k];
        c->d.R[VR_qdd1 + k] = qdd[k];
        RV(vx_e) += J[k] * s->y[n + k];
        RV(vy_e) += J[n + k] * s->y[n + k];
    }
}

/* No fixed data: the arm model lives in ModelState (copied with the FMU state). */
fmi2Status model_static(Instance *c) {
    (void)c;
    return fmi2OK;
}

void model_free(Instance *c) { (void)c; }

/* dq/dt = qd, d2q/dt2 = qdd, dqd/dt = qdd at the communication point (exact: states and
 * the forward dynamics with the present torques). */
fmi2Status model_output_derivative(Instance *c, int vr, int order, double *value) {
    int n = c->d.m.arm.n, k;
    for (k = 0; k < ARM_MAX; k++) {
        if (vr == VR_q1 + k) {
            *value = k >= n ? 0.0 : order == 1 ? c->d.R[VR_qd1 + k] : c->d.R[VR_qdd1 + k];
            return fmi2OK;
        }
        if (vr == VR_qd1 + k && order == 1) {
            *value = k >= n ? 0.0 : c->d.R[VR_qdd1 + k];
            return fmi2OK;
        }
    }
    return FMU_ERROR(c, "arm_plant: output derivatives are provided for q1..q8 (orders 1, 2) and qd1..qd8 "
                        "(order 1) only");
}
