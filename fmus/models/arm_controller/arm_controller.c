/* arm_controller FMU callbacks: the controllers of arm/controllers.py, equations in
 * README.md. Gains are indexed by joint (K[k], C[k], R[k]); the torque outputs are 0 on
 * passive joints. The regulators (icmar, idmar, task_icmar) refresh their gains every
 * update_period at the first communication point not before k * update_period. */
#include <math.h>
#include <string.h>

#include "ode.h"
#include "runtime.h"

#define PAR(base, k) (c->d.R[VR_##base##_1 + (k)])
#define PASSIVE(k) (c->d.B[VR_passive_1 + (k)])
#define MAX_SCHEDULE_RATIO 1e10

static int kind(const Instance *c) { return IV(controller); }
static int is_regulator(int k) {
    return k == VR_controller_ICMAR || k == VR_controller_IDMAR || k == VR_controller_TASK_ICMAR;
}
static int task_space(int k) { return k != VR_controller_JOINT_PD && k != VR_controller_ICMAR && k != VR_controller_IDMAR; }

static void inputs(const Instance *c, double *q, double *qd) {
    int k;
    for (k = 0; k < ARM_MAX; k++) {
        q[k] = c->d.R[VR_q1 + k];
        qd[k] = c->d.R[VR_qd1 + k];
    }
}

static double schedule_time(double t, double alpha) {
    return alpha > 0.0 ? fmin(t, log(MAX_SCHEDULE_RATIO) / (2.0 * alpha)) : t;
}

/* R*_j exp(beta dq_j) e^{-2 alpha ts}: the weights scaled by e^{-alpha ts} (only the
 * ratio of Q to R matters), Q then keeps its t = 0 value. */
static double r_weight(const Instance *c, int joint, double dq, double t) {
    double ts = schedule_time(t, RV(alpha));
    double w = IV(attention) == VR_attention_ABS ? fabs(dq) : dq;
    return exp(-2.0 * RV(alpha) * ts) * exp(RV(beta) * w) * PAR(R, joint);
}

/* ---------------------------------------------------------------- task-space torques */
static void jt_rest(const Instance *c, const double *q, double *u) {
    const ArmModel *a = &c->d.m.arm;
    double x[2], J[2 * ARM_MAX], f[2];
    int n = a->n, j;
    arm_fk(a, q, x);
    arm_jacobian(a, q, J);
    if (kind(c) == VR_controller_MODIFIED_JT) {
        double e[2] = {RV(x_d) - RV(x_0), RV(y_d) - RV(y_0)}, L = hypot(e[0], e[1]), r[2], d2[2], w2 = RV(w2);
        e[0] /= L, e[1] /= L;
        r[0] = x[0] - RV(x_0), r[1] = x[1] - RV(y_0);
        d2[0] = r[0] - (r[0] * e[0] + r[1] * e[1]) * e[0];
        d2[1] = r[1] - (r[0] * e[0] + r[1] * e[1]) * e[1];
        f[0] = -RV(k) * ((1.0 - w2) * (x[0] - RV(x_d)) + w2 * d2[0]);
        f[1] = -RV(k) * ((1.0 - w2) * (x[1] - RV(y_d)) + w2 * d2[1]);
    } else {
        f[0] = -PAR(K, 0) * (x[0] - RV(x_d));
        f[1] = -PAR(K, 1) * (x[1] - RV(y_d));
    }
    for (j = 0; j < n; j++) u[j] = J[j] * f[0] + J[n + j] * f[1];
}

/* Active Jacobian transpose (3.1-3.8) with the first n0 joints passive, without damping. */
static void active_rest(const Instance *c, const double *q, int n0, double *u) {
    const ArmModel *a = &c->d.m.arm;
    double th = 0.0, rel = 0.0, p[2] = {0.0, 0.0}, xs[2] = {0.0, 0.0}, xds[2], dx[2], cs, sn, Jx[ARM_MAX],
           Jy[ARM_MAX], sx = 0.0, sy = 0.0;
    int n = a->n, j;
    for (j = 0; j < n0; j++) {
        th += q[j];
        p[0] += a->l[j] * cos(th);
        p[1] += a->l[j] * sin(th);
    }
    for (j = n0; j < n; j++) {
        rel += q[j];
        xs[0] += a->l[j] * cos(rel);
        xs[1] += a->l[j] * sin(rel);
        Jx[j] = -a->l[j] * sin(rel);
        Jy[j] = a->l[j] * cos(rel);
    }
    cs = cos(th), sn = sin(th);
    xds[0] = cs * (RV(x_d) - p[0]) + sn * (RV(y_d) - p[1]);
    xds[1] = -sn * (RV(x_d) - p[0]) + cs * (RV(y_d) - p[1]);
    dx[0] = PAR(K, 0) * (xs[0] - xds[0]);
    dx[1] = PAR(K, 1) * (xs[1] - xds[1]);
    for (j = 0; j < n0; j++) u[j] = 0.0;
    for (j = n - 1; j >= n0; j--) { /* J* = Jt T of the sub-chain: suffix sums */
        sx += Jx[j];
        sy += Jy[j];
        u[j] = -(sx * dx[0] + sy * dx[1]);
    }
}

static double smoothstep(double s) {
    s = s < 0.0 ? 0.0 : s > 1.0 ? 1.0 : s;
    return s * s * (3.0 - 2.0 * s);
}

static double recruit_share(const Instance *c, const double *q) {
    double x[2], d, L0 = hypot(RV(x_0) - RV(x_d), RV(y_0) - RV(y_d));
    arm_fk(&c->d.m.arm, q, x);
    d = hypot(x[0] - RV(x_d), x[1] - RV(y_d)) / L0;
    return smoothstep((RV(d_on) - d) / (RV(d_on) - RV(d_full)));
}

/* --------------------------------------------------------------- regulator models */
/* Frozen-coefficient model of the chosen joints idx[0..m-1] (all n joints for icmar/idmar):
 * A2 = [0 I; 0 -H^-1 (C + D)], B2 = [0; H^-1 Bsel], dimension nx = 2 nj; returns -1 if
 * the mass matrix is singular. */
static int frozen_model(const Instance *c, const double *q, const double *qd, const int *idx, int nj,
                        const int *act, int m, double *A2, double *B2) {
    const ArmModel *a = &c->d.m.arm;
    double H[ARM_MAX * ARM_MAX], Cm[ARM_MAX * ARM_MAX], Hs[ARM_MAX * ARM_MAX], Ms[ARM_MAX * 2 * ARM_MAX];
    int n = a->n, nx = 2 * nj, i, j;
    arm_mass(a, q, H);
    arm_coriolis(a, q, qd, Cm);
    for (i = 0; i < nj; i++) {
        for (j = 0; j < nj; j++) {
            Hs[i * nj + j] = H[idx[i] * n + idx[j]];
            Ms[i * (nj + m) + j] = Cm[idx[i] * n + idx[j]] + (i == j ? PAR(C, idx[i]) : 0.0);
        }
        for (j = 0; j < m; j++) Ms[i * (nj + m) + nj + j] = (idx[i] == act[j]) ? 1.0 : 0.0; /* Bsel */
    }
    if (la_solve(nj, nj + m, Hs, Ms) != LA_OK) return -1; /* H^-1 [C + D, Bsel] */
    memset(A2, 0, sizeof(double) * nx * nx);
    memset(B2, 0, sizeof(double) * nx * m);
    for (i = 0; i < nj; i++) {
        A2[i * nx + nj + i] = 1.0;
        for (j = 0; j < nj; j++) A2[(nj + i) * nx + nj + j] = -Ms[i * (nj + m) + j];
        for (j = 0; j < m; j++) B2[(nj + i) * m + j] = Ms[i * (nj + m) + nj + j];
    }
    return 0;
}

/* Augmented continuous model (4.11-4.13): z = [x, u], v = du/dt. */
static void augment(int nx, int m, const double *A2, const double *B2, double *A, double *B) {
    int N = nx + m, i, j;
    memset(A, 0, sizeof(double) * N * N);
    memset(B, 0, sizeof(double) * N * m);
    for (i = 0; i < nx; i++) {
        for (j = 0; j < nx; j++) A[i * N + j] = A2[i * nx + j];
        for (j = 0; j < m; j++) A[i * N + nx + j] = B2[i * m + j];
    }
    for (j = 0; j < m; j++) B[(nx + j) * m + j] = 1.0;
}

static const char *la_word(int r) {
    return r == LA_NOT_STABILISING ? "no stabilising solution"
           : r == LA_NO_CONVERGENCE ? "the iteration did not converge"
                                    : "a singular matrix";
}

static fmi2Status solve_care(Instance *c, int N, int m, const double *A, const double *B, const double *Q,
                             const double *R, double t) {
    ModelState *s = &c->d.m;
    double P[LA_MAX * LA_MAX], BT[LA_MAX * LA_MAX];
    int r = la_care(N, m, A, B, Q, R, s->has_G ? s->G : NULL, P, &s->iters), i, j, k;
    if (r != LA_OK)
        return FMU_ERROR(c, "arm_controller: the Riccati equation at t = %g s has %s (check K, R, C and the "
                            "posture)", t, la_word(r));
    for (i = 0; i < m; i++) /* G = R^-1 B^T P */
        for (j = 0; j < N; j++) {
            double acc = 0.0;
            for (k = 0; k < N; k++) acc += B[k * m + i] * P[k * N + j];
            BT[i * N + j] = acc;
        }
    if (la_solve(m, N, R, BT) != LA_OK) return FMU_ERROR(c, "arm_controller: R is singular at t = %g s", t);
    for (i = 0; i < m * N; i++)
        if (!isfinite(BT[i])) return FMU_ERROR(c, "arm_controller: non-finite LQR gain at t = %g s", t);
    memcpy(s->G_new, BT, sizeof(double) * m * N);
    return fmi2OK;
}

static fmi2Status update_icmar(Instance *c, double t, const double *q, const double *qd) {
    ModelState *s = &c->d.m;
    int n = s->arm.n, m = s->m, nx = 2 * n, N = nx + m, all[ARM_MAX], j;
    double A2[4 * ARM_MAX * ARM_MAX], B2[2 * ARM_MAX * ARM_MAX], A[LA_MAX * LA_MAX], B[LA_MAX * ARM_MAX],
        Q[LA_MAX * LA_MAX], R[ARM_MAX * ARM_MAX];
    for (j = 0; j < ARM_MAX; j++) all[j] = j;
    if (frozen_model(c, q, qd, all, n, s->act, m, A2, B2) != 0)
        return FMU_ERROR(c, "arm_controller: singular mass matrix at t = %g s", t);
    augment(nx, m, A2, B2, A, B);
    memset(Q, 0, sizeof Q);
    memset(R, 0, sizeof R);
    for (j = 0; j < n; j++) Q[j * N + j] = PAR(K, j);
    for (j = 0; j < m; j++) R[j * m + j] = r_weight(c, s->act[j], q[s->act[j]] - PAR(q_d, s->act[j]), t);
    return solve_care(c, N, m, A, B, Q, R, t);
}

/* Pseudo-inverse step of task_icmar: q_g = q_a - J*^+ dx*; -1 at a singular posture. */
static int nearest_goal(Instance *c, const double *q, const double *Js, double *qg) {
    ModelState *s = &c->d.m;
    double x[2], Rt[4], phi = 0.0, dxs[2], dx[2], M[4], det, y[2];
    int m = s->m, j;
    for (j = 0; j < s->np; j++) phi += q[j];
    Rt[0] = cos(phi), Rt[1] = sin(phi), Rt[2] = -sin(phi), Rt[3] = cos(phi);
    arm_fk(&s->arm, q, x);
    dx[0] = x[0] - RV(x_d), dx[1] = x[1] - RV(y_d);
    dxs[0] = Rt[0] * dx[0] + Rt[1] * dx[1];
    dxs[1] = Rt[2] * dx[0] + Rt[3] * dx[1];
    if (m == 1) { /* least squares: (J^T J)^-1 J^T dx */
        double jj = Js[0] * Js[0] + Js[1] * Js[1];
        if (!(jj > 1e-12 * s->arm.l[0] * s->arm.l[0])) return -1;
        qg[0] = q[s->act[0]] - (Js[0] * dxs[0] + Js[1] * dxs[1]) / jj;
        return 0;
    }
    M[0] = M[1] = M[3] = 0.0; /* J J^T (2 x 2), J* row-major 2 x m */
    for (j = 0; j < m; j++) {
        M[0] += Js[j] * Js[j];
        M[1] += Js[j] * Js[m + j];
        M[3] += Js[m + j] * Js[m + j];
    }
    det = M[0] * M[3] - M[1] * M[1];
    if (!(det > 1e-12 * (M[0] + M[3]) * (M[0] + M[3]))) return -1;
    y[0] = (M[3] * dxs[0] - M[1] * dxs[1]) / det;
    y[1] = (-M[1] * dxs[0] + M[0] * dxs[1]) / det;
    for (j = 0; j < m; j++) qg[j] = q[s->act[j]] - (Js[j] * y[0] + Js[m + j] * y[1]);
    return 0;
}

static fmi2Status update_task(Instance *c, double t, const double *q, const double *qd) {
    ModelState *s = &c->d.m;
    int n = s->arm.n, m = s->m, nx = 2 * m, N = 3 * m, i, j;
    double J[2 * ARM_MAX], Js[2 * ARM_MAX], phi = 0.0, cs, sn, Qq[ARM_MAX * ARM_MAX], tr = 0.0,
        A2[4 * ARM_MAX * ARM_MAX], B2[2 * ARM_MAX * ARM_MAX], A[LA_MAX * LA_MAX], B[LA_MAX * ARM_MAX],
        Q[LA_MAX * LA_MAX], R[ARM_MAX * ARM_MAX];
    for (j = 0; j < s->np; j++) phi += q[j];
    cs = cos(phi), sn = sin(phi);
    arm_jacobian(&s->arm, q, J);
    for (j = 0; j < m; j++) { /* J* = Rot J[:, act] */
        double jx = J[s->act[j]], jy = J[n + s->act[j]];
        Js[j] = cs * jx + sn * jy;
        Js[m + j] = -sn * jx + cs * jy;
    }
    if (nearest_goal(c, q, Js, s->qg_new) != 0)
        return FMU_ERROR(c, "arm_controller: task_icmar: the actuated joints are at a singular configuration at "
                            "t = %g s (J* J*^T is singular)", t);
    for (i = 0; i < m; i++)
        for (j = 0; j < m; j++) Qq[i * m + j] = PAR(K, 0) * Js[i] * Js[j] + PAR(K, 1) * Js[m + i] * Js[m + j];
    for (j = 0; j < m; j++) tr += Qq[j * m + j];
    for (j = 0; j < m; j++) Qq[j * m + j] += RV(eps) * tr;
    if (frozen_model(c, q, qd, s->act, m, s->act, m, A2, B2) != 0)
        return FMU_ERROR(c, "arm_controller: singular mass matrix at t = %g s", t);
    augment(nx, m, A2, B2, A, B);
    memset(Q, 0, sizeof Q);
    memset(R, 0, sizeof R);
    for (i = 0; i < m; i++)
        for (j = 0; j < m; j++) Q[i * N + j] = Qq[i * m + j];
    for (j = 0; j < m; j++) R[j * m + j] = r_weight(c, s->act[j], q[s->act[j]] - s->qg_new[j], t);
    return solve_care(c, N, m, A, B, Q, R, t);
}

/* IDMAR at a sample: u_k = u_{k-1} - G zeta_k (4.20-4.24), into s->u_cand. */
static fmi2Status sample_idmar(Instance *c, double t, const double *q, const double *qd) {
    ModelState *s = &c->d.m;
    int n = s->arm.n, m = s->m, nx = 2 * n, N = nx + m, all[ARM_MAX], i, j, k, r;
    double A2[4 * ARM_MAX * ARM_MAX], B2[2 * ARM_MAX * ARM_MAX], E[LA_MAX * LA_MAX], Phi[LA_MAX * LA_MAX],
        Az[LA_MAX * LA_MAX], Bz[LA_MAX * ARM_MAX], Q[LA_MAX * LA_MAX], R[ARM_MAX * ARM_MAX], P[LA_MAX * LA_MAX],
        PB[LA_MAX * ARM_MAX], S[ARM_MAX * ARM_MAX], T[ARM_MAX * LA_MAX], zeta[LA_MAX], h = RV(update_period);
    for (j = 0; j < ARM_MAX; j++) all[j] = j;
    if (frozen_model(c, q, qd, all, n, s->act, m, A2, B2) != 0)
        return FMU_ERROR(c, "arm_controller: singular mass matrix at t = %g s", t);
    augment(nx, m, A2, B2, E, Bz); /* E = [A2 B2; 0 0] */
    for (i = 0; i < N * N; i++) E[i] *= h;
    la_expm(N, E, Phi);
    memset(Az, 0, sizeof Az);
    memset(Bz, 0, sizeof Bz);
    for (i = 0; i < nx; i++) {
        for (j = 0; j < nx; j++) Az[i * N + j] = Phi[i * N + j];
        for (j = 0; j < m; j++) Az[i * N + nx + j] = Bz[i * m + j] = Phi[i * N + nx + j];
    }
    for (j = 0; j < m; j++) Az[(nx + j) * N + nx + j] = Bz[(nx + j) * m + j] = 1.0;
    memset(Q, 0, sizeof Q);
    memset(R, 0, sizeof R);
    for (j = 0; j < n; j++) Q[j * N + j] = PAR(K, j) * h; /* rectangle rule of the integral cost */
    for (j = 0; j < m; j++) R[j * m + j] = r_weight(c, s->act[j], q[s->act[j]] - PAR(q_d, s->act[j]), t) / h;
    if ((r = la_dare(N, m, Az, Bz, Q, R, P, &s->iters)) != LA_OK)
        return FMU_ERROR(c, "arm_controller: the discrete Riccati equation at t = %g s has %s (check K, R, C, "
                            "update_period)", t, la_word(r));
    for (i = 0; i < N; i++) /* PB = P Bz */
        for (j = 0; j < m; j++) {
            double acc = 0.0;
            for (k = 0; k < N; k++) acc += P[i * N + k] * Bz[k * m + j];
            PB[i * m + j] = acc;
        }
    for (i = 0; i < m; i++) { /* S = R + Bz^T P Bz, T = Bz^T P Az */
        for (j = 0; j < m; j++) {
            double acc = R[i * m + j];
            for (k = 0; k < N; k++) acc += Bz[k * m + i] * PB[k * m + j];
            S[i * m + j] = acc;
        }
        for (j = 0; j < N; j++) {
            double acc = 0.0;
            for (k = 0; k < N; k++) acc += PB[k * m + i] * Az[k * N + j];
            T[i * N + j] = acc;
        }
    }
    if (la_solve(m, N, S, T) != LA_OK) return FMU_ERROR(c, "arm_controller: R + B^T P B is singular at t = %g s", t);
    for (j = 0; j < n; j++) {
        zeta[j] = q[j] - PAR(q_d, j);
        zeta[n + j] = qd[j];
    }
    for (j = 0; j < m; j++) zeta[nx + j] = s->u_prev[j];
    for (i = 0; i < m; i++) {
        double acc = 0.0;
        for (k = 0; k < N; k++) acc += T[i * N + k] * zeta[k];
        s->u_cand[i] = s->u_prev[i] - acc;
        if (!isfinite(s->u_cand[i])) return FMU_ERROR(c, "arm_controller: non-finite IDMAR torque at t = %g s", t);
    }
    return fmi2OK;
}

/* ------------------------------------------------------------------- FMU callbacks */
/* A restored FMU state (fmi2DeSerializeFMUstate takes any bytes of the right size)
 * must be consistent before it indexes anything. */
static int state_valid(const Instance *c) {
    const ModelState *s = &c->d.m;
    int n = IV(n), k;
    if (n < 1 || n > ARM_MAX || s->arm.n != n || kind(c) < 0 || kind(c) > 7 || IV(attention) < 0 ||
        IV(attention) > 1 || s->m < 1 || s->m > n || s->np < 0 || s->np >= n || s->n_upd < 0)
        return 0;
    for (k = 0; k < s->m; k++)
        if (s->act[k] < 0 || s->act[k] >= n) return 0;
    return 1;
}

static int due(const Instance *c) {
    double tk = (double)c->d.m.n_upd * RV(update_period);
    return c->d.time >= tk - 1e-9 * RV(update_period);
}

fmi2Status model_check(Instance *c) {
    int n = IV(n), k, np = 0, lead = 0, kd = kind(c);
    double reach = 0.0, lmax = 0.0, r;
    for (k = 0; k < n; k++) {
        if (PAR(c, k) > PAR(l, k))
            return FMU_ERROR(c, "arm_controller: c[%d] = %g must lie on the link (<= l[%d] = %g)", k + 1, PAR(c, k),
                             k + 1, PAR(l, k));
        reach += PAR(l, k);
        lmax = fmax(lmax, PAR(l, k));
        if (PASSIVE(k)) {
            np++;
            if (lead == k) lead++;
        }
    }
    if (np == n) return FMU_ERROR(c, "arm_controller: every joint is passive; at least one must be actuated");
    if ((kd == VR_controller_ACTIVE_JT || kd == VR_controller_TASK_ICMAR) && np != lead)
        return FMU_ERROR(c, "arm_controller: controller %d needs the passive joints to be the first ones", kd);
    if (kd == VR_controller_ACTIVE_JT && np == 0)
        return FMU_ERROR(c, "arm_controller: active_jt needs passive first joints (passive[1] = true)");
    if (kd == VR_controller_RECRUITING && (np != 0 || n < 2))
        return FMU_ERROR(c, "arm_controller: recruiting needs the fully actuated arm (no passive joints, n >= 2)");
    if (task_space(kd)) {
        r = hypot(RV(x_d), RV(y_d));
        if (r > reach || r < fmax(0.0, 2.0 * lmax - reach))
            return FMU_ERROR(c, "arm_controller: target (x_d, y_d) = (%g, %g) m is %g m from the base; the arm "
                                "reaches from %g to %g m", RV(x_d), RV(y_d), r, fmax(0.0, 2.0 * lmax - reach), reach);
    }
    if ((kd == VR_controller_MODIFIED_JT || kd == VR_controller_RECRUITING) &&
        !(hypot(RV(x_0) - RV(x_d), RV(y_0) - RV(y_d)) > 0.0))
        return FMU_ERROR(c, "arm_controller: the start (x_0, y_0) and the target (x_d, y_d) coincide");
    if (kd == VR_controller_RECRUITING && !(RV(d_full) < RV(d_on)))
        return FMU_ERROR(c, "arm_controller: need d_full < d_on, got d_full = %g, d_on = %g", RV(d_full), RV(d_on));
    return fmi2OK;
}

fmi2Status model_init(Instance *c) {
    ModelState *s = &c->d.m;
    double l[ARM_MAX], m[ARM_MAX], I[ARM_MAX], cc[ARM_MAX];
    int n = IV(n), k;
    for (k = 0; k < n; k++) {
        l[k] = PAR(l, k), m[k] = PAR(m, k), I[k] = PAR(I, k), cc[k] = PAR(c, k);
        if (!PASSIVE(k)) s->act[s->m++] = k;
    }
    for (k = 0; k < n && PASSIVE(k); k++) s->np++;
    arm_setup(&s->arm, n, l, m, I, cc, RV(gravity));
    s->n_upd = 0;
    s->h_try = 0.0;
    return fmi2OK;
}

typedef struct {
    Instance *c;
    double q[ARM_MAX], qd[ARM_MAX];
    double t0;               /* communication point the step starts from */
    const double *G, *qg;    /* the held gain and goal */
} Ctx;

/* da/dt = -G z, z = [q - q_ref, qd, a] (icmar, task_icmar) with the inputs held, or
 * following their derivatives if the master sets them (q' = qd, q'' = qdd of the plant). */
static void aux_rate(void *ctx, double t, const double *a, double *da) {
    Ctx *x = (Ctx *)ctx;
    const Instance *c = x->c;
    const ModelState *s = &c->d.m;
    int task = kind(c) == VR_controller_TASK_ICMAR, n = s->arm.n, m = s->m, nj = task ? m : n, N = 2 * nj + m, i, j;
    double z[LA_MAX], tau = t - x->t0;
    for (j = 0; j < nj; j++) {
        int jj = task ? s->act[j] : j;
        z[j] = fmu_input(c, VR_q1 + jj, tau) - (task ? x->qg[j] : PAR(q_d, j));
        z[nj + j] = fmu_input(c, VR_qd1 + jj, tau);
    }
    for (j = 0; j < m; j++) z[2 * nj + j] = a[j];
    for (i = 0; i < m; i++) {
        double acc = 0.0;
        for (j = 0; j < N; j++) acc += x->G[i * N + j] * z[j];
        da[i] = -acc;
    }
}

fmi2Status model_step(Instance *c, double t, double h) {
    ModelState *s = &c->d.m;
    int kd = kind(c);
    Ctx x;
    if (!state_valid(c)) return FMU_ERROR(c, "arm_controller: the model state is inconsistent (a corrupted FMU state?)");
    if (!is_regulator(kd)) return fmi2OK;
    x.c = c;
    x.t0 = t;
    inputs(c, x.q, x.qd);
    if (kd == VR_controller_IDMAR) {
        if (due(c)) { /* the sample's torque, computed from the inputs at t, is now held */
            if (!s->cand_ok) return FMU_ERROR(c, "arm_controller: no IDMAR torque at t = %g s", t);
            memcpy(s->u_prev, s->u_cand, sizeof s->u_prev);
            s->n_upd++;
        }
        return fmi2OK;
    }
    if (due(c)) { /* the gain computed from the inputs at t (model_outputs) is now held */
        if (!s->gain_ok) return FMU_ERROR(c, "arm_controller: no gain at t = %g s", t);
        memcpy(s->G, s->G_new, sizeof s->G);
        memcpy(s->q_g, s->qg_new, sizeof s->q_g);
        s->has_G = 1;
        s->n_upd++;
    }
    x.G = s->G;
    x.qg = s->q_g;
    {
        double atol[ARM_MAX], tt = t;
        OdeProblem p;
        int k;
        for (k = 0; k < s->m; k++) atol[k] = 1e-12;
        p.n = s->m;
        p.rtol = 1e-10;
        p.atol = atol;
        p.max_steps = 200000;
        if (ode_advance(&p, aux_rate, NULL, &x, &tt, t + h, s->a, &s->h_try) != ODE_DONE)
            return FMU_ERROR(c, "arm_controller: the torque states could not be integrated at t = %g s", tt);
    }
    return fmi2OK;
}

/* Torques at (q, qd) with the torque states (icmar, task_icmar) or the held sample
 * (idmar) in `held` (one per actuated joint); the recruitment share into *share. */
static void torques(const Instance *c, const double *q, const double *qd, const double *held, double *out,
                    double *share) {
    const ModelState *s = &c->d.m;
    int n = s->arm.n, kd = kind(c), k, damp = !BV(plant_damping);
    double u[ARM_MAX], g[ARM_MAX], sh = 0.0;
    arm_gravity(&s->arm, q, g);
    memset(u, 0, sizeof u);
    switch (kd) {
    case VR_controller_JOINT_PD:
        for (k = 0; k < n; k++) u[k] = -PAR(K, k) * (q[k] - PAR(q_d, k)), g[k] = 0.0;
        break;
    case VR_controller_JT:
    case VR_controller_MODIFIED_JT:
        jt_rest(c, q, u);
        break;
    case VR_controller_ACTIVE_JT:
        active_rest(c, q, s->np, u);
        break;
    case VR_controller_RECRUITING: {
        double ua[ARM_MAX], uj[ARM_MAX];
        sh = recruit_share(c, q);
        active_rest(c, q, 1, ua);
        jt_rest(c, q, uj);
        for (k = 0; k < n; k++) u[k] = (1.0 - sh) * ua[k] + sh * uj[k];
        g[0] *= sh; /* joint 1 is compensated only as far as it is recruited */
        break;
    }
    default: /* the regulators */
        for (k = 0; k < s->m; k++) u[s->act[k]] = held[k];
    }
    for (k = 0; k < ARM_MAX; k++) out[k] = 0.0;
    for (k = 0; k < n; k++)
        if (!PASSIVE(k)) out[k] = u[k] + g[k] - (damp ? PAR(C, k) * qd[k] : 0.0);
    if (share) *share = sh;
}

/* The regulators' torque states or held sample at the present communication point. */
static const double *held_now(const Instance *c) {
    const ModelState *s = &c->d.m;
    if (kind(c) == VR_controller_IDMAR) return due(c) ? s->u_cand : s->u_prev;
    return s->a;
}

void model_outputs(Instance *c) {
    ModelState *s = &c->d.m;
    int k;
    double q[ARM_MAX], qd[ARM_MAX], u[ARM_MAX], sh = 0.0;
    if (!state_valid(c)) {
        FMU_ERROR(c, "arm_controller: the model state is inconsistent (a corrupted FMU state?)");
        for (k = 0; k < ARM_MAX; k++) c->d.R[VR_u1 + k] = NAN; /* the runtime refuses the outputs */
        return;
    }
    inputs(c, q, qd);
    s->cand_ok = s->gain_ok = 0;
    if (is_regulator(kind(c)) && due(c)) { /* the update due now, from the inputs now */
        int kd = kind(c);
        fmi2Status st = kd == VR_controller_IDMAR  ? sample_idmar(c, c->d.time, q, qd)
                        : kd == VR_controller_ICMAR ? update_icmar(c, c->d.time, q, qd)
                                                    : update_task(c, c->d.time, q, qd);
        if (st != fmi2OK) {
            for (k = 0; k < ARM_MAX; k++) c->d.R[VR_u1 + k] = NAN; /* logged; the runtime refuses the outputs */
            return;
        }
        s->cand_ok = s->gain_ok = 1;
    }
    torques(c, q, qd, held_now(c), u, &sh);
    for (k = 0; k < ARM_MAX; k++) c->d.R[VR_u1 + k] = u[k];
    RV(share) = sh;
    IV(n_updates) = (int)s->n_upd;
    IV(riccati_iterations) = s->iters;
}

/* No fixed data: the arm model lives in ModelState (copied with the FMU state). */
fmi2Status model_static(Instance *c) {
    (void)c;
    return fmi2OK;
}

void model_free(Instance *c) { (void)c; }

/* du/dt (order 1) along the inputs' derivatives q' and qd' (fmi2SetRealInputDerivatives;
 * zero if the master gave none) and the torque states' rate da/dt = -G z (icmar,
 * task_icmar; an IDMAR sample is held): a central difference of the torque function over
 * +-1e-6 s, accurate to ~1e-10 of the torque's scale; at an update point the new gain. */
fmi2Status model_output_derivative(Instance *c, int vr, int order, double *value) {
    const ModelState *s = &c->d.m;
    int k, m = s->m, kd = kind(c);
    double qp[ARM_MAX], qdp[ARM_MAX], qm[ARM_MAX], qdm[ARM_MAX], hp[ARM_MAX], hm[ARM_MAX], up[ARM_MAX],
        um[ARM_MAX], rate[ARM_MAX], eps = 1e-6;
    const double *held = held_now(c);
    if (order != 1 || vr < VR_u1 || vr >= VR_u1 + ARM_MAX)
        return FMU_ERROR(c, "arm_controller: output derivatives are provided for u1..u8, order 1 only");
    if (!state_valid(c)) return FMU_ERROR(c, "arm_controller: the model state is inconsistent");
    for (k = 0; k < m; k++) rate[k] = 0.0;
    if ((kd == VR_controller_ICMAR || kd == VR_controller_TASK_ICMAR) && (s->gain_ok || s->has_G)) {
        Ctx x;
        x.c = (Instance *)c;
        x.t0 = c->d.time;
        x.G = s->gain_ok ? s->G_new : s->G; /* the gain the next step holds */
        x.qg = s->gain_ok ? s->qg_new : s->q_g;
        aux_rate(&x, c->d.time, s->a, rate);
    }
    for (k = 0; k < ARM_MAX; k++) {
        qp[k] = c->d.R[VR_q1 + k] + eps * c->d.dR1[VR_q1 + k];
        qm[k] = c->d.R[VR_q1 + k] - eps * c->d.dR1[VR_q1 + k];
        qdp[k] = c->d.R[VR_qd1 + k] + eps * c->d.dR1[VR_qd1 + k];
        qdm[k] = c->d.R[VR_qd1 + k] - eps * c->d.dR1[VR_qd1 + k];
    }
    for (k = 0; k < m; k++) {
        hp[k] = held[k] + eps * rate[k];
        hm[k] = held[k] - eps * rate[k];
    }
    torques(c, qp, qdp, hp, up, NULL);
    torques(c, qm, qdm, hm, um, NULL);
    *value = (up[vr - VR_u1] - um[vr - VR_u1]) / (2.0 * eps);
    return fmi2OK;
}
