/* coil FMU callbacks: equations in README.md (docs/lumped-model.md). */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ode.h"
#include "runtime.h"

#define MU0 (4e-7 * 3.141592653589793) /* permeability of free space, H/m (the thesis's value) */

typedef struct {
    Instance *c;
    double t0; /* communication point of the current step (input polynomial origin) */
} Ctx;

/* ------------------------------------------------------------------ table law
 * The formulas of cosim/lumped/coil_table.py: monotone cubic (Fritsch-Carlson) along i
 * at each opening, integrated exactly for the co-energy W'; not-a-knot cubic spline along
 * u = ln(x + x_ref) through the rows, continued linearly beyond both ends. */
static double sgn(double v) { return (v > 0.0) - (v < 0.0); }

static double end_slope(double h0, double h1, double m0, double m1) {
    double e = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
    if (sgn(e) != sgn(m0)) return 0.0;
    if (sgn(m0) != sgn(m1) && fabs(e) > fabs(3.0 * m0)) return 3.0 * m0;
    return e;
}

/* slopes d[0..K-1] of the monotone cubic through (t, y) */
static void pchip(int K, const double *t, const double *y, double *d) {
    int k;
    if (K == 2) {
        d[0] = d[1] = (y[1] - y[0]) / (t[1] - t[0]);
        return;
    }
    for (k = 1; k < K - 1; k++) {
        double h0 = t[k] - t[k - 1], h1 = t[k + 1] - t[k];
        double a = (y[k] - y[k - 1]) / h0, b = (y[k + 1] - y[k]) / h1;
        double w1 = 2.0 * h1 + h0, w2 = h1 + 2.0 * h0;
        d[k] = a * b > 0.0 ? (w1 + w2) / (w1 / a + w2 / b) : 0.0;
    }
    d[0] = end_slope(t[1] - t[0], t[2] - t[1], (y[1] - y[0]) / (t[1] - t[0]), (y[2] - y[1]) / (t[2] - t[1]));
    d[K - 1] = end_slope(t[K - 1] - t[K - 2], t[K - 2] - t[K - 3], (y[K - 1] - y[K - 2]) / (t[K - 1] - t[K - 2]),
                         (y[K - 2] - y[K - 3]) / (t[K - 2] - t[K - 3]));
}

/* S (J*J) with M = S y for the not-a-knot spline on knots u; A is J*J work. */
static int spline_operator(int J, const double *u, double *S, double *A) {
    int r, q, col;
    for (r = 0; r < J * J; r++) S[r] = A[r] = 0.0;
    if (J < 3) return 0;
    for (r = 1; r < J - 1; r++) {
        double h0 = u[r] - u[r - 1], h1 = u[r + 1] - u[r];
        A[r * J + r - 1] = h0 / 6.0;
        A[r * J + r] = (h0 + h1) / 3.0;
        A[r * J + r + 1] = h1 / 6.0;
        S[r * J + r - 1] = 1.0 / h0;
        S[r * J + r] = -1.0 / h0 - 1.0 / h1;
        S[r * J + r + 1] = 1.0 / h1;
    }
    if (J == 3) {
        A[0] = 1.0, A[1] = -1.0;
        A[8] = 1.0, A[7] = -1.0;
    } else {
        double h0 = u[1] - u[0], h1 = u[2] - u[1], g0 = u[J - 1] - u[J - 2], g1 = u[J - 2] - u[J - 3];
        A[0] = -1.0 / h0, A[1] = 1.0 / h0 + 1.0 / h1, A[2] = -1.0 / h1;
        A[(J - 1) * J + J - 1] = -1.0 / g0;
        A[(J - 1) * J + J - 2] = 1.0 / g0 + 1.0 / g1;
        A[(J - 1) * J + J - 3] = -1.0 / g1;
    }
    /* Gaussian elimination with partial pivoting, A S = R (R held in S) */
    for (col = 0; col < J; col++) {
        int piv = col;
        for (r = col + 1; r < J; r++)
            if (fabs(A[r * J + col]) > fabs(A[piv * J + col])) piv = r;
        if (A[piv * J + col] == 0.0) return -2;
        if (piv != col)
            for (q = 0; q < J; q++) {
                double t = A[col * J + q];
                A[col * J + q] = A[piv * J + q], A[piv * J + q] = t;
                t = S[col * J + q];
                S[col * J + q] = S[piv * J + q], S[piv * J + q] = t;
            }
        for (r = 0; r < J; r++) {
            double f;
            if (r == col || A[r * J + col] == 0.0) continue;
            f = A[r * J + col] / A[col * J + col];
            for (q = 0; q < J; q++) {
                A[r * J + q] -= f * A[col * J + q];
                S[r * J + q] -= f * S[col * J + q];
            }
        }
    }
    for (r = 0; r < J; r++) {
        double f = A[r * J + r];
        for (q = 0; q < J; q++) S[r * J + q] /= f;
    }
    return 0;
}

static int table_law_init(TableLaw *law, int J, int K, const double *x, const double *i, const double *psi,
                   double x_ref, void *(*alloc)(void *ctx, size_t n, size_t size), void *ctx) {
    int j, k;
    double *A;
    if (J < 2 || K < 2 || !(x_ref > 0.0) || x[0] != 0.0 || i[0] != 0.0) return -2;
    for (j = 1; j < J; j++)
        if (!(x[j] > x[j - 1])) return -2;
    for (k = 1; k < K; k++)
        if (!(i[k] > i[k - 1])) return -2;
    for (j = 0; j < J; j++) {
        if (psi[j * K] != 0.0) return -2;
        for (k = 1; k < K; k++)
            if (!(psi[j * K + k] > psi[j * K + k - 1])) return -2;
    }
    law->J = J, law->K = K, law->x_ref = x_ref;
    law->u = (double *)alloc(ctx, (size_t)J, sizeof(double));
    law->cur = (double *)alloc(ctx, (size_t)K, sizeof(double));
    law->p = (double *)alloc(ctx, (size_t)(J * K), sizeof(double));
    law->d = (double *)alloc(ctx, (size_t)(J * K), sizeof(double));
    law->w = (double *)alloc(ctx, (size_t)(J * K), sizeof(double));
    law->S = (double *)alloc(ctx, (size_t)(J * J), sizeof(double));
    law->Sp = (double *)alloc(ctx, (size_t)(3 * J * K), sizeof(double));
    A = (double *)alloc(ctx, (size_t)(J * J), sizeof(double));
    if (!law->u || !law->cur || !law->p || !law->d || !law->w || !law->S || !law->Sp || !A) return -1;
    law->Sd = law->Sp + J * K, law->Sw = law->Sp + 2 * J * K;
    for (j = 0; j < J; j++) law->u[j] = log(x[j] + x_ref);
    for (k = 0; k < K; k++) law->cur[k] = i[k];
    for (j = 0; j < J * K; j++) law->p[j] = psi[j];
    for (j = 0; j < J; j++) {
        const double *pj = law->p + j * K;
        double *dj = law->d + j * K, *wj = law->w + j * K;
        pchip(K, law->cur, pj, dj);
        wj[0] = 0.0;
        for (k = 0; k < K - 1; k++) {
            double h = law->cur[k + 1] - law->cur[k];
            wj[k + 1] = wj[k] + (h * (pj[k] + pj[k + 1]) / 2.0 + h * h * (dj[k] - dj[k + 1]) / 12.0);
        }
    }
    if (spline_operator(J, law->u, law->S, A) != 0) return -2;
    for (j = 0; j < J; j++) /* second derivatives along u of p, d, w at every current knot */
        for (k = 0; k < K; k++) {
            double sp = 0.0, sd = 0.0, sw = 0.0;
            int q;
            for (q = 0; q < J; q++) {
                double Sjq = law->S[j * J + q];
                sp += Sjq * law->p[q * K + k], sd += Sjq * law->d[q * K + k], sw += Sjq * law->w[q * K + k];
            }
            law->Sp[j * K + k] = sp, law->Sd[j * K + k] = sd, law->Sw[j * K + k] = sw;
        }
    return 0;
}

/* The law of the difference of two laws on the same grid (psi_l = psi - psi_a): the
 * interpolant is a Hermite cubic in i with the rows' values and pchip slopes, splined in u,
 * linear in (values, slopes), so the difference of the data (values, slopes, co-energies
 * and their spline second derivatives) is the difference of the interpolants, in one
 * evaluation. The knots and the spline operator are shared with a. */
static int table_law_difference(TableLaw *out, const TableLaw *a, const TableLaw *b,
                                void *(*alloc)(void *ctx, size_t n, size_t size), void *ctx) {
    int n = a->J * a->K, r;
    *out = *a;
    out->has_w = out->has_i = 0;
    out->p = (double *)alloc(ctx, (size_t)n, sizeof(double));
    out->d = (double *)alloc(ctx, (size_t)n, sizeof(double));
    out->w = (double *)alloc(ctx, (size_t)n, sizeof(double));
    out->Sp = (double *)alloc(ctx, (size_t)(3 * n), sizeof(double));
    if (!out->p || !out->d || !out->w || !out->Sp) return -1;
    out->Sd = out->Sp + n, out->Sw = out->Sp + 2 * n;
    for (r = 0; r < n; r++) {
        out->p[r] = a->p[r] - b->p[r], out->d[r] = a->d[r] - b->d[r], out->w[r] = a->w[r] - b->w[r];
        out->Sp[r] = a->Sp[r] - b->Sp[r], out->Sd[r] = a->Sd[r] - b->Sd[r], out->Sw[r] = a->Sw[r] - b->Sw[r];
    }
    return 0;
}

/* The spline weights over the rows at opening x, in local form: for any tabulated
 * quantity X (J*K) with SX = S X, c . X[:, k] = a0 X[j,k] + a1 X[j+1,k] + b0 SX[j,k] + b1 SX[j+1,k]
 * and dc/du . X[:, k] the same with (g0, g1, e0, e1): O(1) per evaluation. */
static Weights weights_at(const TableLaw *law, double x);

/* weights at x, remembered for the last x (a held armature keeps x = 0) */
static Weights weights(const TableLaw *law, double x) {
    TableLaw *memo = (TableLaw *)law; /* a cache of a pure function, not model state */
    if (!memo->has_w || memo->w_x != x) {
        memo->w_last = weights_at(law, x);
        memo->w_x = x;
        memo->has_w = 1;
    }
    return memo->w_last;
}

static Weights weights_at(const TableLaw *law, double x) {
    int J = law->J, lo = 0, hi = J - 1;
    const double *U = law->u;
    double u = log(fmax(x + law->x_ref, 1e-300)), h, a, b;
    Weights w;
    while (hi - lo > 1) { /* U[lo] < u <= U[hi] (searchsorted) */
        int m = (lo + hi) / 2;
        if (U[m] < u) lo = m;
        else hi = m;
    }
    w.j = lo;
    h = U[lo + 1] - U[lo];
    if (u < U[0] || u > U[J - 1]) { /* linear continuation with the end slope */
        int e = u < U[0] ? 0 : J - 1;
        double s = u - U[e];
        a = e == 0 ? 1.0 : 0.0;
        b = 1.0 - a;
        w.g0 = -1.0 / h, w.g1 = 1.0 / h;
        w.e0 = (1.0 - 3.0 * a * a) * h / 6.0, w.e1 = (3.0 * b * b - 1.0) * h / 6.0;
        w.a0 = s * w.g0 + (e == 0), w.a1 = s * w.g1 + (e == J - 1);
        w.b0 = s * w.e0, w.b1 = s * w.e1;
        return w;
    }
    a = (U[lo + 1] - u) / h;
    b = 1.0 - a;
    w.a0 = a, w.a1 = b;
    w.b0 = (a * a * a - a) * h * h / 6.0, w.b1 = (b * b * b - b) * h * h / 6.0;
    w.g0 = -1.0 / h, w.g1 = 1.0 / h;
    w.e0 = (1.0 - 3.0 * a * a) * h / 6.0, w.e1 = (3.0 * b * b - 1.0) * h / 6.0;
    return w;
}

/* c . X[:, k] (deriv = 0) or dc/du . X[:, k] (deriv = 1) */
static double comb(const TableLaw *law, const Weights *w, const double *X, const double *SX, int k, int deriv) {
    int K = law->K, r0 = w->j * K + k, r1 = r0 + K;
    if (deriv) return w->g0 * X[r0] + w->g1 * X[r1] + w->e0 * SX[r0] + w->e1 * SX[r1];
    return w->a0 * X[r0] + w->a1 * X[r1] + w->b0 * SX[r0] + w->b1 * SX[r1];
}

/* value, d/di and integral of the combined rows (deriv: with dc/du) at |i|; D and W may be
 * NULL (not computed) */
static void combined(const TableLaw *law, const Weights *w, double i, int deriv, double *P, double *D, double *W) {
    int K = law->K, k, lo = 0, hi = K - 1;
    const double *I = law->cur;
    double a = fabs(i), h, t, t2, t3, t4, p0, p1, d0, d1;
    if (a >= I[K - 1]) {
        double s = a - I[K - 1];
        p0 = comb(law, w, law->p, law->Sp, K - 1, deriv);
        d0 = comb(law, w, law->d, law->Sd, K - 1, deriv);
        *P = p0 + d0 * s;
        if (D) *D = d0;
        if (W) *W = comb(law, w, law->w, law->Sw, K - 1, deriv) + p0 * s + d0 * s * s / 2.0;
        return;
    }
    while (hi - lo > 1) { /* I[lo] <= a < I[hi] */
        int m = (lo + hi) / 2;
        if (I[m] <= a) lo = m;
        else hi = m;
    }
    k = lo;
    h = I[k + 1] - I[k];
    t = (a - I[k]) / h, t2 = t * t, t3 = t2 * t, t4 = t2 * t2;
    p0 = comb(law, w, law->p, law->Sp, k, deriv), p1 = comb(law, w, law->p, law->Sp, k + 1, deriv);
    d0 = h * comb(law, w, law->d, law->Sd, k, deriv), d1 = h * comb(law, w, law->d, law->Sd, k + 1, deriv);
    *P = (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * d0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * d1;
    if (D) *D = ((6 * t2 - 6 * t) * p0 + (3 * t2 - 4 * t + 1) * d0 + (-6 * t2 + 6 * t) * p1 + (3 * t2 - 2 * t) * d1) / h;
    if (W)
        *W = comb(law, w, law->w, law->Sw, k, deriv) +
             h * ((t - t3 + t4 / 2) * p0 + (t2 / 2 - 2 * t3 / 3 + t4 / 4) * d0 + (t3 - t4 / 2) * p1 + (-t3 / 3 + t4 / 4) * d1);
}

static void table_law_eval(const TableLaw *law, double x, double i, double *psi, double *dpsi_di, double *dpsi_dx,
                           double *W, double *f_m) {
    Weights w = weights(law, x);
    double sign = i > 0.0 ? 1.0 : -1.0, r = x + law->x_ref, P, D, Wc, Px, Wx;
    if (psi || dpsi_di || W) {
        combined(law, &w, i, 0, &P, dpsi_di ? &D : NULL, W ? &Wc : NULL);
        if (psi) *psi = i != 0.0 ? sign * P : 0.0;
        if (dpsi_di) *dpsi_di = D;
        if (W) *W = Wc;
    }
    if (dpsi_dx || f_m) {
        combined(law, &w, i, 1, &Px, NULL, f_m ? &Wx : NULL);
        if (dpsi_dx) *dpsi_dx = i != 0.0 ? sign * Px / r : 0.0;
        if (f_m) *f_m = -Wx / r;
    }
}

static double table_law_invert_slope(const TableLaw *law, double x, double psi, double *slope);
static double table_law_invert(const TableLaw *law, double x, double psi) {
    return table_law_invert_slope(law, x, psi, NULL);
}

/* i(psi, x), remembered for the last (x, psi): the derivatives, the contact event and
 * the outputs ask for the same state several times */
static double table_law_current(const TableLaw *law, double x, double psi) {
    TableLaw *memo = (TableLaw *)law;
    if (!memo->has_i || memo->i_x != x || memo->i_psi != psi) {
        memo->i_last = table_law_invert(law, x, psi);
        memo->i_x = x, memo->i_psi = psi, memo->has_i = 1;
    }
    return memo->i_last;
}

/* i(psi, x) of the table law; slope (if not NULL): dpsi/di there, from the last Newton
 * iterate (to the iteration's accuracy) */
static double table_law_invert_slope(const TableLaw *law, double x, double psi, double *slope) {
    int K = law->K, k, it;
    const double *I = law->cur;
    Weights w;
    double target = fabs(psi), sign = psi > 0.0 ? 1.0 : -1.0, PK, DK, p0, p1, d0, d1, h, lo = 0.0, hi = 1.0, t;
    w = weights(law, x);
    if (psi == 0.0) {
        if (slope) *slope = comb(law, &w, law->d, law->Sd, 0, 0);
        return 0.0;
    }
    PK = comb(law, &w, law->p, law->Sp, K - 1, 0);
    if (target >= PK) {
        DK = comb(law, &w, law->d, law->Sd, K - 1, 0);
        if (slope) *slope = DK;
        return sign * (I[K - 1] + (target - PK) / DK);
    }
    { /* bisect the knots: c . p[:, k] increases with k */
        int a = 0, b = K - 1;
        while (b - a > 1) {
            int m = (a + b) / 2;
            if (comb(law, &w, law->p, law->Sp, m, 0) <= target) a = m;
            else b = m;
        }
        k = a;
    }
    h = I[k + 1] - I[k];
    p0 = comb(law, &w, law->p, law->Sp, k, 0), p1 = comb(law, &w, law->p, law->Sp, k + 1, 0);
    d0 = h * comb(law, &w, law->d, law->Sd, k, 0), d1 = h * comb(law, &w, law->d, law->Sd, k + 1, 0);
    t = (target - p0) / (p1 - p0);
    for (it = 0; it < 100; it++) {
        double t2 = t * t, t3 = t2 * t, tn;
        double f = (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * d0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * d1 - target;
        double df = (6 * t2 - 6 * t) * p0 + (3 * t2 - 4 * t + 1) * d0 + (-6 * t2 + 6 * t) * p1 + (3 * t2 - 2 * t) * d1;
        if (f > 0.0) hi = t;
        else lo = t;
        if (slope) *slope = df / h;
        tn = df > 0.0 ? t - f / df : 0.5 * (lo + hi);
        if (!(lo <= tn && tn <= hi)) tn = 0.5 * (lo + hi);
        if (fabs(tn - t) <= 1e-14 || hi - lo <= 1e-16) { /* quadratic: t is exact to rounding */
            t = tn;
            break;
        }
        t = tn;
    }
    return sign * (I[k] + h * t);
}

/* ------------------------------------------------------------------ table file */
#define MAX_TABLE_BYTES (16L << 20)
#define MAX_TABLE_ROWS 65536

static void *law_alloc(void *ctx, size_t n, size_t size) {
    Instance *c = (Instance *)ctx;
    double *p = c->ms.n_mem < 24 ? (double *)fmu_calloc(c, n, size) : NULL;
    if (p) c->ms.mem[c->ms.n_mem++] = p;
    return p;
}

static char *read_file(Instance *c, const char *path) {
    FILE *fh = fopen(path, "rb");
    long size;
    char *text;
    if (!fh) return NULL;
    if (fseek(fh, 0, SEEK_END) != 0 || (size = ftell(fh)) < 0 || size > MAX_TABLE_BYTES || fseek(fh, 0, SEEK_SET) != 0) {
        fclose(fh);
        return NULL;
    }
    text = (char *)fmu_calloc(c, (size_t)size + 1, 1);
    if (text && fread(text, 1, (size_t)size, fh) != (size_t)size) {
        fmu_free(c, text);
        text = NULL;
    }
    fclose(fh);
    if (text) text[size] = '\0';
    return text;
}

static int header_column(const char *line, const char *name);
static int csv_field(const char *line, int col, double *v);

/* The most negative leakage share (psi - psi_a) / psi a table may hold (cell_flux =
 * armature): the shipped B-H table reaches -0.086 % at contact and 1.83 A (the mid-line
 * cut's linkage against the coil's at saturation), the linear one 0; beyond 1 % the
 * armature would link more than the coil (swapped or wrong columns). cosim.lumped.coil_table
 * refuses the same tables (LEAKAGE_FLOOR). */
#define LEAKAGE_FLOOR 0.01

/* rows "x,i,psi[,...]" (header skipped) in x-major order on a full grid; with arm, also
 * the column psi_a the header names (the linkage of the armature's flux) */
static fmi2Status parse_coil_table(Instance *c, char *text, const char *path, int arm) {
    double *x = (double *)fmu_calloc(c, MAX_TABLE_ROWS, sizeof(double));
    double *i = (double *)fmu_calloc(c, MAX_TABLE_ROWS, sizeof(double));
    double *p = (double *)fmu_calloc(c, MAX_TABLE_ROWS, sizeof(double));
    double *pa = arm ? (double *)fmu_calloc(c, MAX_TABLE_ROWS, sizeof(double)) : NULL;
    char *line = text, *next;
    int n = 0, K = 0, J, r, row = 0, st, col_a = -1;
    fmi2Status out = fmi2OK;
    if (!x || !i || !p || (arm && !pa)) {
        out = FMU_ERROR(c, "coil: out of memory for the table");
        goto done;
    }
    for (; line && *line; line = next) {
        char *q, *e;
        double v[3];
        int f;
        next = strchr(line, '\n');
        if (next) *next++ = '\0';
        row++;
        for (q = line; *q == ' ' || *q == '\t' || *q == '\r'; q++) {}
        if (*q == '\0' || *q == '#') continue;
        for (f = 0; f < 3; f++) {
            v[f] = strtod(q, &e);
            if (e == q) break;
            for (q = e; *q == ' ' || *q == '\t' || *q == ','; q++) {}
        }
        if (f < 3) {
            if (row == 1) { /* header */
                col_a = header_column(line, "psi_a");
                continue;
            }
            out = FMU_ERROR(c, "coil: %s row %d is not 'x,i,psi,...'", path, row);
            goto done;
        }
        if (n == MAX_TABLE_ROWS) {
            out = FMU_ERROR(c, "coil: %s has more than %d rows", path, MAX_TABLE_ROWS);
            goto done;
        }
        if (arm && col_a < 0) {
            out = FMU_ERROR(c, "coil: cell_flux = armature needs the column 'psi_a' in table_file %s (its header "
                               "names no such column; selfsense fem tables writes it)", path);
            goto done;
        }
        if (arm && !csv_field(line, col_a, &pa[n])) {
            out = FMU_ERROR(c, "coil: %s row %d has no finite number in the column 'psi_a'", path, row);
            goto done;
        }
        x[n] = v[0], i[n] = v[1], p[n] = v[2];
        n++;
    }
    if (arm && col_a < 0) {
        out = FMU_ERROR(c, "coil: cell_flux = armature needs the column 'psi_a' in table_file %s", path);
        goto done;
    }
    while (K < n && x[K] == x[0]) K++;
    J = K > 0 ? n / K : 0;
    for (r = 0; r < n && J * K == n; r++)
        if (x[r] != x[(r / K) * K] || i[r] != i[r % K]) J = 0;
    if (J * K != n || J < 2 || K < 2) {
        out = FMU_ERROR(c, "coil: %s: %d rows are not a full grid of openings x currents in x-major order", path, n);
        goto done;
    }
    for (r = 0; arm && r < n; r++)
        if (p[r] > 0.0 && p[r] - pa[r] < -LEAKAGE_FLOOR * p[r]) {
            out = FMU_ERROR(c, "coil: %s: at x = %g m, i = %g A the leakage share (psi - psi_a) / psi is %.3g; "
                               "allowed: >= -%g at every grid point (cell_flux = armature; psi_a above psi means a "
                               "wrong psi or psi_a column)", path, x[r], i[r], (p[r] - pa[r]) / p[r], LEAKAGE_FLOOR);
            goto done;
        }
    for (r = 0; r < J; r++) x[r] = x[r * K];
    st = table_law_init(&c->ms.law, J, K, x, i, p, RV(table_x_ref), law_alloc, c);
    if (st == -1) out = FMU_ERROR(c, "coil: out of memory for the table");
    else if (st != 0)
        out = FMU_ERROR(c, "coil: %s: openings and currents must increase from 0, psi = 0 at i = 0 and increase "
                           "with i", path);
    else c->ms.has_table = 1;
    if (out == fmi2OK && arm) {
        st = table_law_init(&c->ms.arm, J, K, x, i, pa, RV(table_x_ref), law_alloc, c);
        if (st == -1) out = FMU_ERROR(c, "coil: out of memory for the table");
        else if (st != 0)
            out = FMU_ERROR(c, "coil: %s: psi_a must be 0 at i = 0 and increase with i (cell_flux = armature)", path);
        else if (table_law_difference(&c->ms.leak, &c->ms.law, &c->ms.arm, law_alloc, c) != 0)
            out = FMU_ERROR(c, "coil: out of memory for the table");
        else c->ms.has_arm = 1;
    }
done:
    fmu_free(c, x);
    fmu_free(c, i);
    fmu_free(c, p);
    if (pa) fmu_free(c, pa);
    return out;
}

static fmi2Status load_coil_table(Instance *c) {
    const char *file = SV(table_file);
    char path[8192];
    char *text;
    fmi2Status st;
    if (fmu_resource_path(c, "coil: table_file", file, path, sizeof path) != fmi2OK) return fmi2Error;
    text = read_file(c, path);
    if (!text) return FMU_ERROR(c, "coil: cannot read table_file \"%s\" (or larger than 16 MB)", path);
    st = parse_coil_table(c, text, path, IV(cell_flux) == VR_cell_flux_ARMATURE);
    fmu_free(c, text);
    return st;
}

/* ------------------------------------------------------------------ eddy-displacement curve
 * x_eddy(t) of eddy_curve_file (cosim/lumped/eddy_curve.py): CSV with a header naming the
 * columns 'time' and 'x_eddy' (others ignored), linear between the samples, held at the
 * ends; time from the start of the simulation. */

/* column index of name in a comma-separated header line, -1 if absent */
static int header_column(const char *line, const char *name) {
    int col = 0;
    size_t n = strlen(name);
    const char *q = line;
    for (;;) {
        const char *e;
        while (*q == ' ' || *q == '\t') q++;
        e = q;
        while (*e && *e != ',' && *e != ' ' && *e != '\t' && *e != '\r') e++;
        if ((size_t)(e - q) == n && strncmp(q, name, n) == 0) return col;
        while (*e && *e != ',') e++;
        if (*e != ',') return -1;
        q = e + 1;
        col++;
    }
}

/* field col of a comma-separated line as a number; 0 if absent or not a number */
static int csv_field(const char *line, int col, double *v) {
    const char *q = line;
    char *e;
    int k;
    for (k = 0; k < col; k++) {
        q = strchr(q, ',');
        if (!q) return 0;
        q++;
    }
    *v = strtod(q, &e);
    if (e == q) return 0;
    while (*e == ' ' || *e == '\t' || *e == '\r') e++;
    return (*e == ',' || *e == '\0') && isfinite(*v);
}

static fmi2Status parse_eddy_curve(Instance *c, char *text, const char *path) {
    char *line = text, *next;
    int jt = -1, jx = -1, n = 0, row = 0, rows = 1;
    double *buf;
    for (next = text; (next = strchr(next, '\n')) != NULL; next++) rows++;
    if (rows > MAX_TABLE_ROWS) rows = MAX_TABLE_ROWS;
    buf = (double *)law_alloc(c, 2 * (size_t)rows, sizeof(double));
    if (!buf) return FMU_ERROR(c, "coil: out of memory for the eddy curve");
    c->ms.curve_t = buf, c->ms.curve_x = buf + rows;
    for (; line && *line; line = next) {
        char *q;
        double t, xe;
        next = strchr(line, '\n');
        if (next) *next++ = '\0';
        row++;
        for (q = line; *q == ' ' || *q == '\t' || *q == '\r'; q++) {}
        if (*q == '\0' || *q == '#') continue;
        if (jt < 0) { /* the header */
            jt = header_column(q, "time"), jx = header_column(q, "x_eddy");
            if (jt < 0 || jx < 0)
                return FMU_ERROR(c, "coil: eddy_curve_file %s: row %d is not a header with the columns 'time' and "
                                    "'x_eddy'", path, row);
            continue;
        }
        if (!csv_field(q, jt, &t) || !csv_field(q, jx, &xe))
            return FMU_ERROR(c, "coil: eddy_curve_file %s: row %d has no finite numbers in the time and x_eddy "
                                "columns", path, row);
        if (n == rows) return FMU_ERROR(c, "coil: eddy_curve_file %s has more than %d rows", path, n);
        if (n > 0 && !(t > c->ms.curve_t[n - 1]))
            return FMU_ERROR(c, "coil: eddy_curve_file %s: row %d: time %g after %g (must increase)", path, row, t,
                             c->ms.curve_t[n - 1]);
        c->ms.curve_t[n] = t, c->ms.curve_x[n] = xe;
        n++;
    }
    if (n < 2) return FMU_ERROR(c, "coil: eddy_curve_file %s: %d data rows (at least 2)", path, n);
    c->ms.n_curve = n;
    return fmi2OK;
}

static fmi2Status load_eddy_curve(Instance *c) {
    const char *file = SV(eddy_curve_file);
    char path[8192];
    char *text;
    fmi2Status st;
    if (fmu_resource_path(c, "coil: eddy_curve_file", file, path, sizeof path) != fmi2OK) return fmi2Error;
    text = read_file(c, path);
    if (!text) return FMU_ERROR(c, "coil: cannot read eddy_curve_file \"%s\" (or larger than 16 MB)", path);
    st = parse_eddy_curve(c, text, path);
    fmu_free(c, text);
    return st;
}

/* the curve at simulation time t: value (m) and slope of the interval holding t (m/s, the
 * right one at a sample, 0 outside), as EddyCurve.value and EddyCurve.slope */
static void eddy_curve_at(const Instance *c, double t, double *xe, double *dxe) {
    const double *T = c->ms.curve_t, *X = c->ms.curve_x;
    int n = c->ms.n_curve, lo = 0, hi = n - 1;
    double s = t - c->start_time;
    *xe = *dxe = 0.0;
    if (n == 0) return;
    if (s <= T[0] || s >= T[n - 1]) {
        *xe = s <= T[0] ? X[0] : X[n - 1];
        if (s == T[0]) *dxe = (X[1] - X[0]) / (T[1] - T[0]);
        return;
    }
    while (hi - lo > 1) { /* T[lo] <= s < T[hi] */
        int m = (lo + hi) / 2;
        if (T[m] <= s) lo = m;
        else hi = m;
    }
    *dxe = (X[lo + 1] - X[lo]) / (T[lo + 1] - T[lo]);
    *xe = X[lo] + *dxe * (s - T[lo]);
}

/* series reluctance x_eddy(t)/(mu0 A_eq) of the curve (A/Wb) and its rate (A/(Wb s)) */
static double eddy_reluctance(const Instance *c, double t, double *rate) {
    double xe, dxe;
    eddy_curve_at(c, t, &xe, &dxe);
    if (rate) *rate = dxe / (MU0 * RV(A_eq));
    return xe / (MU0 * RV(A_eq));
}

/* ------------------------------------------------------------------ the coil */
static double reluctance(const Instance *c, double x) { return (RV(l) + RV(x0) + x) / (MU0 * RV(A_eq)); }

/* MMF N i_s of the static law for the flux phi at gap x */
static double static_mmf(const Instance *c, double phi, double x) {
    if (!c->ms.has_table) return reluctance(c, x) * phi;
    return RV(N) * table_law_current(&c->ms.law, x, RV(N) * phi);
}

/* ---- eddy cells on the armature's flux (cell_flux = armature; README.md "Armature cells")
 * psi = psi_l(x, i) + N phi_a, with psi_l = psi - psi_a of the two tables' interpolants, and
 * N i = N i_a(N phi_a, x) + sum_k R_e[k] (phi_a - phi_k): a root in (i, i_a) (arm_newton;
 * arm_root, a bracketed scalar root in i, the fallback). */
static int armature(const Instance *c) { return c->ms.has_arm; }

/* psi_l(x, i) and its derivatives along i and (if dl_dx) x */
static void leakage(const Instance *c, double x, double i, double *pl, double *dl_di, double *dl_dx) {
    table_law_eval(&c->ms.leak, x, i, pl, dl_di, dl_dx, NULL, NULL);
}

/* h(i) = i_a + sum_k R_e[k] (phi_a - phi_k) / N - i for the coil current i, with
 * N phi_a = psi - psi_l(x, i) and i_a its inverse of psi_a (decreasing in i while
 * dpsi_l/di >= 0); dh/di and the slopes di_a/di, dphi_a/di */
static double arm_residual(const Instance *c, const double *y, double i, double *dh, double *ia, double *pa,
                           double *dia, double *dpa) {
    double N = RV(N), x = y[Y_X], s = 0.0, sR = 0.0, pl, dl, a;
    int k;
    leakage(c, x, i, &pl, &dl, NULL);
    *pa = y[Y_PHI] - pl / N; /* (not (psi - psi_l) / N: exact where psi_l = 0) */
    *ia = table_law_invert_slope(&c->ms.arm, x, N * *pa, &a);
    for (k = 0; k < IV(n_e); k++) {
        double Rk = c->d.R[VR_R_e_1 + k];
        s += Rk * (*pa - y[Y_PK + k]);
        sR += Rk;
    }
    *dia = -dl / a, *dpa = -dl / N;
    *dh = *dia + sR * *dpa / N - 1.0;
    return *ia + s / N - i;
}

/* The fallback of arm_newton: a root of h by bracketing, whatever the sign of dh/di (h
 * decreases while dpsi_l/di >= 0): from the current of the total flux alone, steps
 * doubled both ways until h changes sign, then Newton kept inside the bracket (bisection
 * where it leaves it) down to a step below 1e-9 of i (then exact to rounding: quadratic;
 * i_a and phi_a follow it to first order) or a bracket of rounding width. */
static double arm_root(const Instance *c, const double *y, double *ia, double *pa) {
    double i = table_law_current(&c->ms.law, y[Y_X], RV(N) * y[Y_PHI]), step = fmax(fabs(i), 1e-9);
    double a, b, ha, hb, h, dh, dia, dpa;
    int it;
    ha = hb = h = arm_residual(c, y, i, &dh, ia, pa, &dia, &dpa);
    a = b = i;
    for (it = 0; it < 200 && h != 0.0 && (ha > 0.0) == (hb > 0.0); it++, step *= 2.0) {
        a = i - step, b = i + step;
        ha = arm_residual(c, y, a, &dh, ia, pa, &dia, &dpa);
        hb = arm_residual(c, y, b, &dh, ia, pa, &dia, &dpa);
        if ((ha > 0.0) != (h > 0.0)) b = i, hb = h; /* [a, i] */
        else if ((hb > 0.0) != (h > 0.0)) a = i, ha = h; /* [i, b] */
    }
    if (h == 0.0) { /* i_a, phi_a of i */
        arm_residual(c, y, i, &dh, ia, pa, &dia, &dpa);
        return i;
    }
    for (it = 0; it < 400; it++) {
        double in;
        h = arm_residual(c, y, i, &dh, ia, pa, &dia, &dpa);
        if (h == 0.0) break;
        if ((h > 0.0) == (ha > 0.0)) a = i, ha = h;
        else b = i, hb = h;
        in = dh != 0.0 && isfinite(dh) ? i - h / dh : NAN;
        if (fabs(in - i) <= 1e-9 * fabs(in) + 1e-300 && in >= fmin(a, b) && in <= fmax(a, b)) {
            *ia += dia * (in - i), *pa += dpa * (in - i);
            return in;
        }
        if (fabs(b - a) <= 4e-16 * fmax(fabs(a), fabs(b))) break; /* i is the root to rounding */
        if (!(in > fmin(a, b) && in < fmax(a, b))) in = 0.5 * (a + b);
        i = in;
    }
    return i;
}

/* (i, i_a) by Newton on the two equations from (i0, ia0):
 *     F1 = psi_l(x, i) + psi_a(x, i_a) - psi = 0
 *     F2 = i - i_a - sum_k R_e[k] (phi_a - phi_k) / N = 0,   phi_a = phi - psi_l(x, i) / N
 * forward evaluations of the tables only (no inverse per iterate). 0 when it converged
 * (both steps below 1e-9 of their iterates, then exact to rounding: quadratic), -1 when
 * the Jacobian is not regular (det >= 0) or it did not converge in 30 iterates. */
static int arm_newton(const Instance *c, const double *y, double i0, double ia0, double *i, double *ia, double *pa) {
    double N = RV(N), x = y[Y_X], sR = 0.0;
    int k, it;
    for (k = 0; k < IV(n_e); k++) sR += c->d.R[VR_R_e_1 + k];
    *i = i0, *ia = ia0;
    for (it = 0; it < 30; it++) {
        double pl, l, psa, a, F1, F2, J21, det, di, dia, th = 0.0;
        table_law_eval(&c->ms.leak, x, *i, &pl, &l, NULL, NULL, NULL);
        table_law_eval(&c->ms.arm, x, *ia, &psa, &a, NULL, NULL, NULL);
        *pa = y[Y_PHI] - pl / N; /* (not (psi - psi_l) / N: exact where psi_l = 0) */
        for (k = 0; k < IV(n_e); k++) th += c->d.R[VR_R_e_1 + k] * (*pa - y[Y_PK + k]); /* (no cancellation) */
        F1 = pl + psa - N * y[Y_PHI];
        F2 = *i - *ia - th / N;
        /* a residual within its own rounding: a step on it would be noise */
        if (fabs(F1) <= 4.0 * DBL_EPSILON * fabs(N * y[Y_PHI])) F1 = 0.0;
        if (fabs(F2) <= 4.0 * DBL_EPSILON * (fabs(*i) + fabs(*ia) + fabs(th / N))) F2 = 0.0;
        J21 = 1.0 + sR * l / (N * N);
        det = -l - a * J21; /* J = [[l, a], [J21, -1]] */
        if (!(det < 0.0) || !isfinite(det)) return -1;
        di = -(-F1 - a * F2) / det;
        dia = -(-J21 * F1 + l * F2) / det;
        *i += di, *ia += dia;
        if (fabs(di) <= 1e-9 * fabs(*i) + 1e-300 && fabs(dia) <= 1e-9 * fabs(*ia) + 1e-300) {
            *pa -= l * di / N; /* to first order, the second is below rounding */
            return 0;
        }
    }
    return -1;
}

/* phi_a, i_a and i of the state y, remembered for the last state. The root starts from the
 * last one (the states asked for in turn are close: 2 Newton iterates, none of them an
 * inverse), else, or if that fails, from the current i_s of the total flux alone (the
 * root without cells, i = i_a = i_s); the bracketed root in i is the last resort. The
 * last root is model state (ModelState.am, copied with the FMU state): the roots, equal
 * to rounding whatever their start, are then the same bits again after a restored state. */
static void arm_solve(const Instance *c, const double *y, double *phi_a, double *i_a, double *i) {
    ArmatureMemo *m = (ArmatureMemo *)&c->d.m.am; /* the start of the next root, not an input of the law */
    int n = IV(n_e), k, same = m->has;
    double key[COIL_CELLS + 2];
    key[0] = y[Y_X], key[1] = y[Y_PHI];
    for (k = 0; k < n; k++) key[2 + k] = y[Y_PK + k];
    for (k = 0; k < n + 2 && same; k++) same = m->key[k] == key[k];
    if (!same) {
        int st = m->has ? arm_newton(c, y, m->i, m->i_a, &m->i, &m->i_a, &m->phi_a) : -1;
        if (st != 0) {
            double i_s = table_law_current(&c->ms.law, y[Y_X], RV(N) * y[Y_PHI]);
            st = arm_newton(c, y, i_s, i_s, &m->i, &m->i_a, &m->phi_a);
        }
        if (st != 0) m->i = arm_root(c, y, &m->i_a, &m->phi_a);
        memcpy(m->key, key, sizeof(double) * (size_t)(n + 2));
        m->has = 1;
    }
    if (phi_a) *phi_a = m->phi_a;
    if (i_a) *i_a = m->i_a;
    if (i) *i = m->i;
}

/* the flux that drives the cells: phi_a (cell_flux = armature) or phi */
static double cell_drive(const Instance *c, const double *y) {
    double pa;
    if (!armature(c)) return y[Y_PHI];
    arm_solve(c, y, &pa, NULL, NULL);
    return pa;
}

/* f_m = -dW'_l/dx (x, i) - dW'_a/dx (x, i_a) */
static double arm_force(const Instance *c, const double *y) {
    double i, ia, fl, fa;
    arm_solve(c, y, NULL, &ia, &i);
    table_law_eval(&c->ms.leak, y[Y_X], i, NULL, NULL, NULL, NULL, &fl);
    table_law_eval(&c->ms.arm, y[Y_X], ia, NULL, NULL, NULL, NULL, &fa);
    return fl + fa;
}

/* W_mag = [i psi_l - W'_l](x, i) + [i_a N phi_a - W'_a(x, i_a)] + sum R_e (phi_a - phi_k)^2 / 2
 * for the main flux phi, other states as in y */
static double arm_energy(const Instance *c, const double *y, double phi) {
    double yy[NY], pa, ia, i, pl, Wl, Wa, E;
    int k;
    memcpy(yy, y, sizeof yy);
    yy[Y_PHI] = phi;
    arm_solve(c, yy, &pa, &ia, &i);
    table_law_eval(&c->ms.leak, y[Y_X], i, &pl, NULL, NULL, &Wl, NULL);
    table_law_eval(&c->ms.arm, y[Y_X], ia, NULL, NULL, NULL, &Wa, NULL);
    E = i * pl - Wl + ia * RV(N) * pa - Wa;
    for (k = 0; k < IV(n_e); k++) {
        double d = pa - y[Y_PK + k];
        E += 0.5 * c->d.R[VR_R_e_1 + k] * d * d;
    }
    return E;
}

/* dphi/dt with the series inductor L: N dphi/dt + L di/dt = V - R i, di/dt from the
 * derivatives of the root (m = N^2/(dpsi_a/di) + sum R_e, the MMF's stiffness in phi_a) */
static double arm_dphi_inductor(const Instance *c, const double *y, double V, double R, double vv, double sum_Rd) {
    double N = RV(N), L = RV(L_th), x = y[Y_X], sR = 0.0, ia, i, a, ax, pl, li, lx, m, den;
    int k;
    for (k = 0; k < IV(n_e); k++) sR += c->d.R[VR_R_e_1 + k];
    arm_solve(c, y, NULL, &ia, &i);
    table_law_eval(&c->ms.arm, x, ia, NULL, &a, &ax, NULL, NULL);
    leakage(c, x, i, &pl, &li, &lx);
    m = N * N / a + sR;
    den = N + m * li / N;
    return (V - R * i + L * ((m * lx / N + N * ax / a) * vv + sum_Rd) / den) / (N + L * m / den);
}

/* MMF of the eddy cells and the coil current for state y at time t (the curve's MMF
 * R_eddy(t) phi is in the current, not in sum_theta) */
static double current(const Instance *c, double t, const double *y, double *sum_theta) {
    double s = 0.0;
    int k;
    if (armature(c)) { /* no curve with these cells */
        double pa, i;
        arm_solve(c, y, &pa, NULL, &i);
        for (k = 0; k < IV(n_e); k++) s += c->d.R[VR_R_e_1 + k] * (pa - y[Y_PK + k]);
        if (sum_theta) *sum_theta = s;
        return i;
    }
    for (k = 0; k < IV(n_e); k++) s += c->d.R[VR_R_e_1 + k] * (y[Y_PHI] - y[Y_PK + k]);
    if (sum_theta) *sum_theta = s;
    return (static_mmf(c, y[Y_PHI], y[Y_X]) + s + eddy_reluctance(c, t, NULL) * y[Y_PHI]) / RV(N);
}

static double force(const Instance *c, const double *y) {
    double f, phi = y[Y_PHI], x = y[Y_X];
    if (armature(c)) return arm_force(c, y);
    if (!c->ms.has_table) return phi * phi / (2.0 * MU0 * RV(A_eq));
    table_law_eval(&c->ms.law, x, table_law_current(&c->ms.law, x, RV(N) * phi), NULL, NULL, NULL, NULL, &f);
    return f;
}

/* static magnetic energy of the law at flux phi, gap x */
static double static_energy(const Instance *c, double phi, double x) {
    double i, W;
    if (!c->ms.has_table) return 0.5 * reluctance(c, x) * phi * phi;
    i = table_law_current(&c->ms.law, x, RV(N) * phi);
    table_law_eval(&c->ms.law, x, i, NULL, NULL, NULL, &W, NULL);
    return RV(N) * phi * i - W;
}

/* ---- suppression element across the coil (README.md, "Suppression element")
 * A freewheel diode or clamp of voltage V_s (input) holds the terminal voltage at
 * V_term = max(V_src - R_th i, -V_s); while it conducts the drive delivers
 * i_s = (V_src + V_s) / R_th and the element carries i - i_s. It acts with a resistive
 * drive only (V_s > 0, R_th > 0, L_th = 0, S_th = 0). */
static int supp_active(const Instance *c) {
    return RV(V_s) > 0.0 && RV(R_th) > 0.0 && RV(L_th) == 0.0 && RV(S_th) == 0.0;
}

/* drive source voltage V_th - S_th (q - q_ref) at tau after the communication point */
static double source_voltage(const Instance *c, const double *y, double tau) {
    return fmu_input(c, VR_V_th, tau) - RV(S_th) * (y[Y_Q] - c->d.m.q_ref);
}

/* V_src - R_th i + V_s: > 0 the element blocks; its current is -margin / R_th while on */
static double supp_margin(const Instance *c, const double *y, double tau) {
    return source_voltage(c, y, tau) - RV(R_th) * current(c, c->d.time + tau, y, NULL) + RV(V_s);
}

/* the switching function of the element (>= 0 in the present state, falls through 0 at
   the switch); 1 when it cannot conduct */
static double supp_event(const Instance *c, const double *y, double tau) {
    if (!supp_active(c)) return 1.0;
    return c->d.m.clamp ? -supp_margin(c, y, tau) : supp_margin(c, y, tau);
}

/* the element's state consistent with the state at tau */
static void supp_settle(Instance *c, double tau) {
    ModelState *s = &c->d.m;
    double g = supp_active(c) ? supp_margin(c, s->y, tau) : 1.0;
    if (!s->clamp && g < 0.0) {
        s->clamp = 1;
        FMU_EVENT(c, "suppression element on at t = %.9g s: V_sens held at -%g V", c->d.time + tau, RV(V_s));
    } else if (s->clamp && g > 0.0) {
        s->clamp = 0;
        FMU_EVENT(c, "suppression element off at t = %.9g s", c->d.time + tau);
    }
}

static void deriv(void *ctx, double t, const double *y, double *dy) {
    const Ctx *x = (const Ctx *)ctx;
    const Instance *c = x->c;
    double tau = t - x->t0, N = RV(N);
    double i = current(c, t, y, NULL);
    double V = source_voltage(c, y, tau);
    double R = RV(R_th) + RV(R_c), L = RV(L_th), i_s = i, f = 0.0;
    double sum_R = 0.0, sum_Rd = 0.0, p_eddy = 0.0, dR_ed, R_ed = eddy_reluctance(c, t, &dR_ed);
    double drive = cell_drive(c, y);
    int k;
    memset(dy, 0, sizeof(double) * NY);
    for (k = 0; k < IV(n_e); k++) {
        double Rk = c->d.R[VR_R_e_1 + k], theta = Rk * (drive - y[Y_PK + k]);
        dy[Y_PK + k] = theta / c->d.R[VR_G_e_1 + k];
        sum_R += Rk;
        sum_Rd += Rk * dy[Y_PK + k];
        p_eddy += theta * dy[Y_PK + k];
    }
    if (L == 0.0 && c->d.m.clamp) { /* the element holds V_term = -V_s */
        i_s = (V + RV(V_s)) / RV(R_th);
        dy[Y_PHI] = (-RV(V_s) - RV(R_c) * i) / N;
        dy[Y_ES] = RV(V_s) * (i - i_s);
    } else if (L == 0.0) {
        dy[Y_PHI] = (V - R * i) / N;
    } else { /* N dphi/dt + L di/dt = V - R i, with di/dt from the MMF balance */
        double vv = c->d.m.contact ? 0.0 : y[Y_V];
        if (!c->ms.has_table) {
            double Rm = reluctance(c, y[Y_X]);
            dy[Y_PHI] = (V - R * i - L / N * (y[Y_PHI] * (vv / (MU0 * RV(A_eq)) + dR_ed) - sum_Rd)) /
                        (N + L * (Rm + sum_R + R_ed) / N);
        } else if (armature(c)) {
            dy[Y_PHI] = arm_dphi_inductor(c, y, V, R, vv, sum_Rd);
        } else { /* the table's gradients: d(N i_s)/dphi = N^2/(dpsi/di), d(N i_s)/dx = -N (dpsi/dx)/(dpsi/di) */
            double is = table_law_current(&c->ms.law, y[Y_X], N * y[Y_PHI]), pi, px;
            table_law_eval(&c->ms.law, y[Y_X], is, NULL, &pi, &px, NULL, NULL);
            dy[Y_PHI] = (V - R * i - L / N * (-N * px / pi * vv + y[Y_PHI] * dR_ed - sum_Rd)) /
                        (N + L * (N * N / pi + sum_R + R_ed) / N);
        }
    }
    if (!c->d.m.contact) {
        dy[Y_X] = y[Y_V];
        f = force(c, y);
        dy[Y_V] = (fmu_input(c, VR_F_ex, tau) - f) / RV(m);
    }
    dy[Y_Q] = i;
    dy[Y_EE] = p_eddy - 0.5 * y[Y_PHI] * y[Y_PHI] * dR_ed; /* the curve's work -f_e dx_eddy/dt */
    dy[Y_QS] = i_s;
    dy[Y_EO] = RV(R_c) * i * i + RV(R_th) * i_s * i_s;
    dy[Y_WM] = c->d.m.contact ? 0.0 : -f * y[Y_V];
}

/* free: impact when x < 0; contact: release when F_ex > f_m; the suppression switch */
static double event(void *ctx, double t, const double *y) {
    const Ctx *x = (const Ctx *)ctx;
    const Instance *c = x->c;
    double g = c->d.m.contact ? force(c, y) - fmu_input(c, VR_F_ex, t - x->t0) : y[Y_X];
    if (!supp_active(c)) return g;
    return fmin(g, supp_event(c, y, t - x->t0)); /* either event stops the integration */
}

/* Contact logic at time tau after the communication point */
static void settle(Instance *c, double tau) {
    ModelState *s = &c->d.m;
    double F = fmu_input(c, VR_F_ex, tau), fm = force(c, s->y);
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

static double magnetic_energy(const Instance *c, double t, const double *y, double phi) {
    double W;
    if (armature(c)) return arm_energy(c, y, phi);
    W = static_energy(c, phi, y[Y_X]) + 0.5 * eddy_reluctance(c, t, NULL) * phi * phi;
    int k;
    for (k = 0; k < IV(n_e); k++) {
        double d = phi - y[Y_PK + k];
        W += 0.5 * c->d.R[VR_R_e_1 + k] * d * d;
    }
    return W;
}

/* coil current for the main flux p, other states as in y */
static double current_at(const Instance *c, const double *y, double p) {
    double yy[NY];
    memcpy(yy, y, sizeof yy);
    yy[Y_PHI] = p;
    return current(c, c->d.time, yy, NULL);
}

/* junction residual: flux rule N p + L i(p) - (N phi + L i2), or the energy rule */
static double join_residual(const Instance *c, const double *y, double p, double target) {
    double L = RV(L_th), i = current_at(c, y, p);
    if (IV(junction) == VR_junction_FLUX) return RV(N) * p + L * i - target;
    return magnetic_energy(c, c->d.time, y, p) + 0.5 * L * i * i - target;
}

static double bisect_root(const Instance *c, const double *y, double lo, double hi, double target, int zero_current) {
    int it;
    for (it = 0; it < 400 && hi - lo > 1e-18 + 1e-16 * fabs(hi); it++) {
        double mid = 0.5 * (lo + hi);
        double g = zero_current ? current_at(c, y, mid) : join_residual(c, y, mid, target);
        if (g < 0.0) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}

/* the join for a table law: the current is monotone, not affine, in the flux */
static void join_table(Instance *c) {
    ModelState *s = &c->d.m;
    double N = RV(N), L = RV(L_th), i2 = RV(i_join), phi = s->y[Y_PHI], i1 = current(c, c->d.time, s->y, NULL);
    double W0 = magnetic_energy(c, c->d.time, s->y, phi) + 0.5 * L * i2 * i2;
    double target = IV(junction) == VR_junction_FLUX ? N * phi + L * i2 : W0, lo, hi, p, i_a, W1;
    lo = bisect_root(c, s->y, -fabs(phi) - 1.0, fabs(phi) + 1.0, 0.0, 1); /* zero coil current */
    hi = fmax(fabs(phi), fabs(lo)) + 1e-9;
    while (join_residual(c, s->y, hi, target) < 0.0) hi *= 2.0;
    p = bisect_root(c, s->y, lo, hi, target, 0);
    i_a = current_at(c, s->y, p);
    W1 = magnetic_energy(c, c->d.time, s->y, p) + 0.5 * L * i_a * i_a;
    s->y[Y_PHI] = p;
    s->E_join += W0 - W1;
    FMU_EVENT(c, "inductor joined at t = %.9g s: i %g -> %g A, energy lost %g J", c->d.time, i1, i_a, W0 - W1);
}

/* The supplementary inductor (current i_join) joins the coil: new main flux phi. */
static void join(Instance *c) {
    ModelState *s = &c->d.m;
    double N = RV(N), L = RV(L_th), i2 = RV(i_join);
    double sum_R = 0.0, sum_Rp = 0.0, sum_Rpp = 0.0, a, b, phi = s->y[Y_PHI], phi_new, W0, W1, i_a;
    int k;
    if (c->ms.has_table) {
        join_table(c);
        return;
    }
    for (k = 0; k < IV(n_e); k++) {
        double Rk = c->d.R[VR_R_e_1 + k], pk = s->y[Y_PK + k];
        sum_R += Rk;
        sum_Rp += Rk * pk;
        sum_Rpp += Rk * pk * pk;
    }
    /* N i = (R_m + R_eddy(t) + sum R_e) phi - sum R_e phi_k */
    a = (reluctance(c, s->y[Y_X]) + eddy_reluctance(c, c->d.time, NULL) + sum_R) / N;
    b = sum_Rp / N;
    W0 = magnetic_energy(c, c->d.time, s->y, phi) + 0.5 * L * i2 * i2;
    if (IV(junction) == VR_junction_FLUX) {
        phi_new = (N * phi + L * i2 + L * b) / (N + L * a);
    } else { /* W_mag(phi') + L i_a^2/2 = W0, root with the larger i_a */
        double A = 0.5 * a * N + 0.5 * L * a * a, B = -sum_Rp - L * a * b, C = 0.5 * sum_Rpp + 0.5 * L * b * b - W0;
        double disc = B * B - 4.0 * A * C;
        phi_new = (-B + sqrt(disc > 0.0 ? disc : 0.0)) / (2.0 * A);
    }
    i_a = a * phi_new - b;
    W1 = magnetic_energy(c, c->d.time, s->y, phi_new) + 0.5 * L * i_a * i_a;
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
    supp_settle(c, 0.0);
}

fmi2Status model_check(Instance *c) {
    (void)c;
    return fmi2OK; /* every constraint is a single-variable range, checked by the runtime */
}

/* table law with a curve: the flux p with N i0 = N i_s(N p, x) + R_ed p (increasing in p),
 * by bisection from the static flux p_st (between 0 and p_st for R_ed > 0, beyond else) */
static double curve_flux(const Instance *c, double x, double i0, double R_ed, double p_st) {
    double lo = R_ed > 0.0 ? 0.0 : p_st, hi = R_ed > 0.0 ? p_st : 2.0 * p_st, sg = i0 > 0.0 ? 1.0 : -1.0;
    int it;
    while (sg * (static_mmf(c, hi, x) + R_ed * hi - RV(N) * i0) < 0.0) hi *= 2.0;
    for (it = 0; it < 400 && fabs(hi - lo) > 1e-18 + 1e-16 * fabs(hi); it++) {
        double mid = 0.5 * (lo + hi);
        if (sg * (static_mmf(c, mid, x) + R_ed * mid - RV(N) * i0) < 0.0) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}

fmi2Status model_init(Instance *c) {
    ModelState *s = &c->d.m;
    int k;
    s->y[Y_X] = RV(x_start);
    s->y[Y_V] = RV(v_start);
    if (IV(initial) == VR_initial_STANDBY) {
        double i0 = RV(S_th) > 0.0 ? 0.0 : RV(V_th) / (RV(R_th) + RV(R_c));
        double R_ed = eddy_reluctance(c, c->d.time, NULL);
        if (c->ms.has_table) {
            table_law_eval(&c->ms.law, s->y[Y_X], i0, &s->y[Y_PHI], NULL, NULL, NULL, NULL);
            s->y[Y_PHI] /= RV(N);
            if (R_ed != 0.0 && i0 != 0.0) s->y[Y_PHI] = curve_flux(c, s->y[Y_X], i0, R_ed, s->y[Y_PHI]);
        } else {
            s->y[Y_PHI] = RV(N) * i0 / (reluctance(c, s->y[Y_X]) + R_ed);
        }
    }
    for (k = 0; k < COIL_CELLS; k++) s->y[Y_PK + k] = s->y[Y_PHI]; /* relaxed eddy cells */
    if (armature(c) && IV(initial) == VR_initial_STANDBY) { /* relaxed on phi_a = psi_a(x, i0) / N */
        double pa, i0 = RV(S_th) > 0.0 ? 0.0 : RV(V_th) / (RV(R_th) + RV(R_c));
        table_law_eval(&c->ms.arm, s->y[Y_X], i0, &pa, NULL, NULL, NULL, NULL);
        for (k = 0; k < COIL_CELLS; k++) s->y[Y_PK + k] = pa / RV(N);
    }
    s->L_prev = RV(L_th);
    s->S_prev = RV(S_th);
    s->q_ref = 0.0;
    s->h_try = 0.0;
    return fmi2OK;
}

fmi2Status model_step(Instance *c, double t, double h) {
    static const double scale[NY] = {1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-4, 1e-3, 1e-4, 1e-3,
                                         1e-4, 1e-3, 1e-3, 1e-3};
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
        supp_settle(c, tt - t);
        /* the suppression's books (Y_QS..) are quadratures: the error norm is the one of the
           states before them */
        r = ode_advance_quad(&p, Y_QS, deriv, event, &ctx, &tt, t_end, c->d.m.y, &c->d.m.h_try);
        if (r == ODE_FAIL)
            return FMU_ERROR(c, "coil: internal solver failed at t = %.9g s (too stiff or too many steps; check "
                                "R_e/G_e, rtol)", tt);
        if (r == ODE_EVENT && ++events > 1000)
            return FMU_ERROR(c, "coil: more than 1000 contact or suppression events in one step at t = %.9g s", tt);
    }
    ctx.t0 = t_end;
    settle(c, h);
    supp_settle(c, h);
    return fmi2OK;
}

void model_outputs(Instance *c) {
    ModelState *s = &c->d.m;
    double dy[NY], st, i, phi, Rm, dR_ed, R_ed, drive;
    Ctx ctx;
    int k;
    input_events(c); /* may change the state (junction): read it afterwards */
    phi = s->y[Y_PHI];
    drive = cell_drive(c, s->y);
    ctx.c = c;
    ctx.t0 = c->d.time;
    deriv(&ctx, c->d.time, s->y, dy);
    i = current(c, c->d.time, s->y, &st);
    Rm = reluctance(c, s->y[Y_X]);
    R_ed = eddy_reluctance(c, c->d.time, &dR_ed);
    RV(i) = i;
    RV(V_sens) = RV(R_c) * i + RV(N) * dy[Y_PHI];
    RV(x) = s->y[Y_X];
    RV(v) = s->contact ? 0.0 : s->y[Y_V];
    RV(f_m) = force(c, s->y);
    RV(phi) = phi;
    RV(psi) = RV(N) * phi;
    if (c->ms.has_table) table_law_eval(&c->ms.law, s->y[Y_X], i, &RV(phi_fl), NULL, NULL, NULL, NULL);
    RV(phi_fl) = c->ms.has_table ? RV(phi_fl) / RV(N) : RV(N) * i / Rm;
    RV(x_eddy) = (drive != 0.0 ? MU0 * RV(A_eq) * st / drive : 0.0) + MU0 * RV(A_eq) * R_ed;
    RV(W_mag) = magnetic_energy(c, c->d.time, s->y, phi);
    RV(P_eddy) = -0.5 * phi * phi * dR_ed;
    for (k = 0; k < IV(n_e); k++) RV(P_eddy) += c->d.R[VR_R_e_1 + k] * (drive - s->y[Y_PK + k]) * dy[Y_PK + k];
    RV(E_eddy) = s->y[Y_EE];
    RV(q) = s->y[Y_Q];
    RV(E_join) = s->E_join;
    IV(impacts) = s->impacts;
    BV(contact) = s->contact;
    RV(i_s) = s->clamp ? (source_voltage(c, s->y, 0.0) + RV(V_s)) / RV(R_th) : i;
    RV(q_s) = s->y[Y_QS];
    RV(E_suppression) = s->y[Y_ES];
    RV(E_ohm) = s->y[Y_EO];
    RV(W_mech) = s->y[Y_WM];
    BV(clamp) = s->clamp;
}

fmi2Status model_static(Instance *c) {
    /* the table law's data: built from the parameters at initialization and again when a
       state of other parameters is restored (fmi2SetFMUstate) */
    if (IV(cell_flux) == VR_cell_flux_ARMATURE && !SV(table_file)[0])
        return FMU_ERROR(c, "coil: cell_flux = armature needs a table_file with the column 'psi_a' (the analytic "
                            "law has no armature flux)");
    if (IV(cell_flux) == VR_cell_flux_ARMATURE && SV(eddy_curve_file)[0])
        return FMU_ERROR(c, "coil: cell_flux = armature puts eddy cells on the armature's flux: not with an "
                            "eddy_curve_file");
    if (SV(table_file)[0] && load_coil_table(c) != fmi2OK) return fmi2Error;
    if (SV(eddy_curve_file)[0]) return load_eddy_curve(c);
    return fmi2OK;
}

void model_free(Instance *c) {
    int k;
    for (k = 0; k < c->ms.n_mem; k++) fmu_free(c, c->ms.mem[k]);
    memset(&c->ms, 0, sizeof c->ms);
}

fmi2Status model_output_derivative(Instance *c, int vr, int order, double *value) {
    (void)vr, (void)order, (void)value;
    return FMU_ERROR(c, "coil: output derivatives are not provided");
}
