/* Planar arm kinematics and dynamics (see armdyn.h). */
#include <math.h>

#include "armdyn.h"

void arm_setup(ArmModel *a, int n, const double *l, const double *m, const double *I, const double *c, double g) {
    double r[ARM_MAX][ARM_MAX];
    int i, j, k;
    a->n = n;
    a->gravity = g;
    for (i = 0; i < ARM_MAX; i++)
        for (k = 0; k < ARM_MAX; k++) r[i][k] = (i < n && k < i) ? l[k] : (i < n && k == i) ? c[i] : 0.0;
    for (i = 0; i < ARM_MAX; i++) a->l[i] = i < n ? l[i] : 0.0;
    for (j = 0; j < ARM_MAX; j++)
        for (k = 0; k < ARM_MAX; k++) {
            double s = (j == k && j < n) ? I[j] : 0.0;
            for (i = 0; i < n; i++) s += m[i] * r[i][j] * r[i][k];
            a->M[j][k] = s;
        }
    for (k = 0; k < ARM_MAX; k++) {
        double s = 0.0;
        for (i = 0; i < n; i++) s += m[i] * r[i][k];
        a->gcoef[k] = s;
    }
}

static void cumsum(int n, const double *q, double *th) {
    double s = 0.0;
    int i;
    for (i = 0; i < n; i++) {
        s += q[i];
        th[i] = s;
    }
}

void arm_fk(const ArmModel *a, const double *q, double *x) {
    double th[ARM_MAX];
    int i;
    cumsum(a->n, q, th);
    x[0] = x[1] = 0.0;
    for (i = 0; i < a->n; i++) {
        x[0] += a->l[i] * cos(th[i]);
        x[1] += a->l[i] * sin(th[i]);
    }
}

void arm_jacobian(const ArmModel *a, const double *q, double *J) {
    double th[ARM_MAX], sx = 0.0, sy = 0.0;
    int n = a->n, j;
    cumsum(n, q, th);
    for (j = n - 1; j >= 0; j--) { /* column j sums the absolute-angle columns a >= j */
        sx += -a->l[j] * sin(th[j]);
        sy += a->l[j] * cos(th[j]);
        J[j] = sx;
        J[n + j] = sy;
    }
}

/* out = T^T X T for X (n x n): out_ij = sum_{a >= i, b >= j} X_ab (suffix sums). */
static void congruence(int n, double X[ARM_MAX][ARM_MAX], double *out) {
    double S[ARM_MAX + 1][ARM_MAX + 1];
    int i, j;
    for (i = 0; i <= n; i++) S[i][n] = S[n][i] = 0.0;
    for (i = n - 1; i >= 0; i--)
        for (j = n - 1; j >= 0; j--) S[i][j] = X[i][j] + S[i + 1][j] + S[i][j + 1] - S[i + 1][j + 1];
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) out[i * n + j] = S[i][j];
}

void arm_mass(const ArmModel *a, const double *q, double *H) {
    double th[ARM_MAX], X[ARM_MAX][ARM_MAX];
    int n = a->n, i, j;
    cumsum(n, q, th);
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) X[i][j] = a->M[i][j] * cos(th[i] - th[j]);
    congruence(n, X, H);
}

void arm_coriolis(const ArmModel *a, const double *q, const double *qd, double *C) {
    double th[ARM_MAX], thd[ARM_MAX], X[ARM_MAX][ARM_MAX];
    int n = a->n, i, j;
    cumsum(n, q, th);
    cumsum(n, qd, thd);
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) X[i][j] = a->M[i][j] * sin(th[i] - th[j]) * thd[j];
    congruence(n, X, C);
}

void arm_gravity(const ArmModel *a, const double *q, double *g) {
    double th[ARM_MAX], s = 0.0;
    int n = a->n, i;
    if (a->gravity == 0.0) {
        for (i = 0; i < n; i++) g[i] = 0.0;
        return;
    }
    cumsum(n, q, th);
    for (i = n - 1; i >= 0; i--) {
        s += a->gravity * a->gcoef[i] * cos(th[i]);
        g[i] = s;
    }
}

void arm_bias(const ArmModel *a, const double *q, const double *qd, double *b) {
    double th[ARM_MAX], thd[ARM_MAX], g[ARM_MAX], s = 0.0;
    int n = a->n, i, j;
    cumsum(n, q, th);
    cumsum(n, qd, thd);
    arm_gravity(a, q, g);
    for (i = n - 1; i >= 0; i--) {
        double bi = 0.0;
        for (j = 0; j < n; j++) bi += a->M[i][j] * sin(th[i] - th[j]) * thd[j] * thd[j];
        s += bi;
        b[i] = s + g[i];
    }
}

int arm_spd_solve(int n, double *H, double *b) {
    double scale = 0.0;
    int i, j, k;
    for (i = 0; i < n; i++) scale = fabs(H[i * n + i]) > scale ? fabs(H[i * n + i]) : scale;
    if (!(scale > 0.0) || !isfinite(scale)) return -1;
    for (j = 0; j < n; j++) { /* Cholesky H = L L^T, L in the lower triangle */
        double d = H[j * n + j];
        for (k = 0; k < j; k++) d -= H[j * n + k] * H[j * n + k];
        if (!(d > 1e-14 * scale)) return -1;
        d = sqrt(d);
        H[j * n + j] = d;
        for (i = j + 1; i < n; i++) {
            double s = H[i * n + j];
            for (k = 0; k < j; k++) s -= H[i * n + k] * H[j * n + k];
            H[i * n + j] = s / d;
        }
    }
    for (i = 0; i < n; i++) { /* L y = b */
        double s = b[i];
        for (k = 0; k < i; k++) s -= H[i * n + k] * b[k];
        b[i] = s / H[i * n + i];
    }
    for (i = n - 1; i >= 0; i--) { /* L^T x = y */
        double s = b[i];
        for (k = i + 1; k < n; k++) s -= H[k * n + i] * b[k];
        b[i] = s / H[i * n + i];
    }
    return 0;
}
