/* Dense linear algebra and Riccati solvers for the arm controllers (see riccati.h). */
#include <math.h>
#include <string.h>

#include "riccati.h"

#define N2 (2 * LA_MAX)

static double norm1(int r, int c, const double *A) {
    double best = 0.0;
    int i, j;
    for (j = 0; j < c; j++) {
        double s = 0.0;
        for (i = 0; i < r; i++) s += fabs(A[i * c + j]);
        if (s > best) best = s;
    }
    return best;
}

/* C = A B (A r x k, B k x c); C must not alias. */
static void mul(int r, int k, int c, const double *A, const double *B, double *C) {
    int i, j, l;
    for (i = 0; i < r; i++)
        for (j = 0; j < c; j++) {
            double s = 0.0;
            for (l = 0; l < k; l++) s += A[i * k + l] * B[l * c + j];
            C[i * c + j] = s;
        }
}

static void transpose(int r, int c, const double *A, double *T) {
    int i, j;
    for (i = 0; i < r; i++)
        for (j = 0; j < c; j++) T[j * r + i] = A[i * c + j];
}

static void symmetrize(int n, double *A) {
    int i, j;
    for (i = 0; i < n; i++)
        for (j = i + 1; j < n; j++) A[i * n + j] = A[j * n + i] = 0.5 * (A[i * n + j] + A[j * n + i]);
}

/* LU with partial pivoting of the n x n matrix LU (in place), pivots in piv; log|det| in *logdet. */
static int lu(int n, double *LU, int *piv, double *logdet) {
    double scale = norm1(n, n, LU), ld = 0.0;
    int i, j, k;
    if (!(scale > 0.0) || !isfinite(scale)) return LA_SINGULAR;
    for (k = 0; k < n; k++) {
        int p = k;
        for (i = k + 1; i < n; i++)
            if (fabs(LU[i * n + k]) > fabs(LU[p * n + k])) p = i;
        if (!(fabs(LU[p * n + k]) > 1e-300) || fabs(LU[p * n + k]) < 1e-15 * scale) return LA_SINGULAR;
        piv[k] = p;
        if (p != k)
            for (j = 0; j < n; j++) {
                double t = LU[k * n + j];
                LU[k * n + j] = LU[p * n + j];
                LU[p * n + j] = t;
            }
        ld += log(fabs(LU[k * n + k]));
        for (i = k + 1; i < n; i++) {
            double f = LU[i * n + k] /= LU[k * n + k];
            for (j = k + 1; j < n; j++) LU[i * n + j] -= f * LU[k * n + j];
        }
    }
    if (logdet) *logdet = ld;
    return LA_OK;
}

static void lu_solve(int n, int m, const double *LU, const int *piv, double *B) {
    int i, j, k;
    for (k = 0; k < n; k++)
        if (piv[k] != k)
            for (j = 0; j < m; j++) {
                double t = B[k * m + j];
                B[k * m + j] = B[piv[k] * m + j];
                B[piv[k] * m + j] = t;
            }
    for (j = 0; j < m; j++) {
        for (i = 0; i < n; i++) {
            double s = B[i * m + j];
            for (k = 0; k < i; k++) s -= LU[i * n + k] * B[k * m + j];
            B[i * m + j] = s;
        }
        for (i = n - 1; i >= 0; i--) {
            double s = B[i * m + j];
            for (k = i + 1; k < n; k++) s -= LU[i * n + k] * B[k * m + j];
            B[i * m + j] = s / LU[i * n + i];
        }
    }
}

int la_solve(int n, int m, const double *A, double *B) {
    double LU[N2 * N2];
    int piv[N2];
    if (n > N2) return LA_SINGULAR;
    memcpy(LU, A, sizeof(double) * n * n);
    if (lu(n, LU, piv, NULL) != LA_OK) return LA_SINGULAR;
    lu_solve(n, m, LU, piv, B);
    return LA_OK;
}

static int inverse_det(int n, const double *A, double *X, double *logdet) {
    double LU[N2 * N2];
    int piv[N2], i;
    if (n > N2) return LA_SINGULAR;
    memcpy(LU, A, sizeof(double) * n * n);
    if (lu(n, LU, piv, logdet) != LA_OK) return LA_SINGULAR;
    memset(X, 0, sizeof(double) * n * n);
    for (i = 0; i < n; i++) X[i * n + i] = 1.0;
    lu_solve(n, n, LU, piv, X);
    return LA_OK;
}

int la_inverse(int n, const double *A, double *X) { return inverse_det(n, A, X, NULL); }

void la_expm(int n, const double *A, double *E) {
    double S[LA_MAX * LA_MAX], T[LA_MAX * LA_MAX], U[LA_MAX * LA_MAX], nrm = norm1(n, n, A), f;
    int s = 0, i, k;
    while (nrm > 0.25 && s < 60) {
        nrm *= 0.5;
        s++;
    }
    f = ldexp(1.0, -s);
    for (i = 0; i < n * n; i++) S[i] = A[i] * f;
    memset(E, 0, sizeof(double) * n * n);
    memset(T, 0, sizeof(double) * n * n);
    for (i = 0; i < n; i++) E[i * n + i] = T[i * n + i] = 1.0;
    for (k = 1; k <= 30; k++) { /* |S| <= 1/4: 1/4^k / k! < 1e-17 well before k = 30 */
        double tn;
        mul(n, n, n, T, S, U);
        for (i = 0; i < n * n; i++) {
            T[i] = U[i] / k;
            E[i] += T[i];
        }
        tn = norm1(n, n, T);
        if (tn <= 1e-18 * norm1(n, n, E)) break;
    }
    for (k = 0; k < s; k++) {
        mul(n, n, n, E, E, U);
        memcpy(E, U, sizeof(double) * n * n);
    }
}

int la_lyapunov(int n, const double *A, const double *C, double *X, int *iters) {
    double Ak[LA_MAX * LA_MAX], Ck[LA_MAX * LA_MAX], Ai[LA_MAX * LA_MAX], T[LA_MAX * LA_MAX],
        U[LA_MAX * LA_MAX], AiT[LA_MAX * LA_MAX];
    int it, i;
    memcpy(Ak, A, sizeof(double) * n * n);
    memcpy(Ck, C, sizeof(double) * n * n);
    for (it = 1; it <= 100; it++) {
        double logdet, g, diff = 0.0, an;
        if (inverse_det(n, Ak, Ai, &logdet) != LA_OK) return LA_NOT_STABILISING; /* eigenvalue on the axis */
        g = it <= 8 ? exp(logdet / n) : 1.0; /* determinant scaling while far from converged */
        mul(n, n, n, Ck, Ai, T);
        transpose(n, n, Ai, AiT);
        mul(n, n, n, AiT, T, U);
        for (i = 0; i < n * n; i++) {
            double a_new = 0.5 * (Ak[i] / g + g * Ai[i]);
            diff += fabs(a_new - Ak[i]);
            Ak[i] = a_new;
            Ck[i] = 0.5 * (Ck[i] / g + g * U[i]);
        }
        symmetrize(n, Ck);
        an = norm1(n, n, Ak);
        if (!isfinite(an) || !isfinite(norm1(n, n, Ck))) return LA_NO_CONVERGENCE;
        if (diff <= 1e-13 * n * an && g == 1.0) {
            /* converged to sign(A): it must be -I for a stable A */
            for (i = 0; i < n * n; i++)
                if (fabs(Ak[i] + (i % (n + 1) == 0 ? 1.0 : 0.0)) > 1e-8) return LA_NOT_STABILISING;
            for (i = 0; i < n * n; i++) X[i] = 0.5 * Ck[i];
            if (iters) *iters = it;
            return LA_OK;
        }
    }
    return LA_NO_CONVERGENCE;
}

/* res = A^T P + P A - P B R^-1 B^T P + Q, and the gain G = R^-1 B^T P (m x n). */
static int care_residual(int n, int m, const double *A, const double *B, const double *Q, const double *R,
                         const double *P, double *res, double *G) {
    double BT[LA_MAX * LA_MAX], T[LA_MAX * LA_MAX];
    int i, j;
    transpose(n, m, B, BT);
    mul(m, n, n, BT, P, G); /* B^T P */
    if (la_solve(m, n, R, G) != LA_OK) return LA_SINGULAR;
    mul(n, n, n, P, A, T); /* P A */
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) res[i * n + j] = T[i * n + j] + T[j * n + i] + Q[i * n + j];
    /* - P B G = - (B^T P)^T G: (B^T P) is R G */
    mul(m, n, n, BT, P, T); /* T = B^T P (m x n) */
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            double s = 0.0;
            int k;
            for (k = 0; k < m; k++) s += T[k * n + i] * G[k * n + j];
            res[i * n + j] -= s;
        }
    symmetrize(n, res);
    return LA_OK;
}

/* Newton-Kleinman from the gain G (m x n): P and G updated in place. */
static int kleinman(int n, int m, const double *A, const double *B, const double *Q, const double *R, double *G,
                    double *P, int *iters) {
    double Acl[LA_MAX * LA_MAX], W[LA_MAX * LA_MAX], RG[LA_MAX * LA_MAX], BT[LA_MAX * LA_MAX];
    int it, i, j, k, r;
    transpose(n, m, B, BT);
    for (it = 1; it <= 60; it++) {
        double change = 0.0, size = 0.0;
        mul(n, m, n, B, G, Acl);
        for (i = 0; i < n * n; i++) Acl[i] = A[i] - Acl[i];
        mul(m, m, n, R, G, RG);
        for (i = 0; i < n; i++) /* W = Q + G^T R G */
            for (j = 0; j < n; j++) {
                double s = Q[i * n + j];
                for (k = 0; k < m; k++) s += G[k * n + i] * RG[k * n + j];
                W[i * n + j] = s;
            }
        if ((r = la_lyapunov(n, Acl, W, P, NULL)) != LA_OK) return r;
        mul(m, n, n, BT, P, RG);
        if (la_solve(m, n, R, RG) != LA_OK) return LA_SINGULAR;
        for (i = 0; i < m * n; i++) {
            change = fmax(change, fabs(RG[i] - G[i]));
            size = fmax(size, fabs(RG[i]));
            G[i] = RG[i];
        }
        if (!isfinite(size)) return LA_NO_CONVERGENCE;
        if (change <= 1e-12 * fmax(1.0, size)) {
            if (iters) *iters = it;
            return LA_OK;
        }
    }
    return LA_NO_CONVERGENCE;
}

/* The matrix sign function of the Hamiltonian, then P from its invariant subspace. */
static int care_sign(int n, int m, const double *A, const double *B, const double *Q, const double *R, double *P,
                     int *iters) {
    {
        double H[N2 * N2], Hi[N2 * N2], BRB[LA_MAX * LA_MAX], BT[LA_MAX * LA_MAX], RB[LA_MAX * LA_MAX];
        double Mn[LA_MAX * LA_MAX], rhs[LA_MAX * LA_MAX];
        int N = 2 * n, it, i, j, k, done = 0;
        transpose(n, m, B, BT);
        memcpy(RB, BT, sizeof(double) * m * n);
        if (la_solve(m, n, R, RB) != LA_OK) return LA_SINGULAR; /* R^-1 B^T */
        mul(n, m, n, B, RB, BRB);
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                H[i * N + j] = A[i * n + j];
                H[i * N + n + j] = -BRB[i * n + j];
                H[(n + i) * N + j] = -Q[i * n + j];
                H[(n + i) * N + n + j] = -A[j * n + i];
            }
        for (it = 1; it <= 100 && !done; it++) {
            double logdet, g, diff = 0.0, hn;
            if (inverse_det(N, H, Hi, &logdet) != LA_OK) return LA_NOT_STABILISING;
            g = it <= 10 ? exp(logdet / N) : 1.0;
            for (i = 0; i < N * N; i++) {
                double h_new = 0.5 * (H[i] / g + g * Hi[i]);
                diff += fabs(h_new - H[i]);
                H[i] = h_new;
            }
            hn = norm1(N, N, H);
            if (!isfinite(hn)) return LA_NO_CONVERGENCE;
            if (g == 1.0 && diff <= 1e-12 * N * hn) done = 1;
            if (iters) *iters = it;
        }
        if (!done) return LA_NO_CONVERGENCE;
        /* [W12; W22 + I] P = -[W11 + I; W21], least squares via the normal equations */
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                double s = 0.0, t = 0.0;
                for (k = 0; k < n; k++) {
                    double w12 = H[k * N + n + i], w22 = H[(n + k) * N + n + i] + (k == i);
                    double w12j = H[k * N + n + j], w22j = H[(n + k) * N + n + j] + (k == j);
                    double w11j = H[k * N + j] + (k == j), w21j = H[(n + k) * N + j];
                    s += w12 * w12j + w22 * w22j;
                    t -= w12 * w11j + w22 * w21j;
                }
                Mn[i * n + j] = s;
                rhs[i * n + j] = t;
            }
        if (la_solve(n, n, Mn, rhs) != LA_OK) return LA_NOT_STABILISING;
        memcpy(P, rhs, sizeof(double) * n * n);
        symmetrize(n, P);
    }
    return LA_OK;
}

int la_care(int n, int m, const double *A, const double *B, const double *Q, const double *R, const double *G0,
            double *P, int *iters) {
    double G[LA_MAX * LA_MAX], res[LA_MAX * LA_MAX], X[LA_MAX * LA_MAX], Acl[LA_MAX * LA_MAX];
    int r, it, i;
    if (n < 1 || n > LA_MAX || m < 1 || m > n) return LA_SINGULAR;
    if (G0) {
        memcpy(G, G0, sizeof(double) * m * n);
        if (kleinman(n, m, A, B, Q, R, G, P, iters) == LA_OK) return LA_OK;
    }
    if ((r = care_sign(n, m, A, B, Q, R, P, iters)) != LA_OK) return r;
    for (it = 0; it < 8; it++) { /* Newton refinement: Acl^T X + X Acl + res = 0, P += X */
        double rn, pn;
        if (care_residual(n, m, A, B, Q, R, P, res, G) != LA_OK) return LA_SINGULAR;
        rn = norm1(n, n, res);
        pn = norm1(n, n, P);
        if (!isfinite(rn)) return LA_NO_CONVERGENCE;
        mul(n, m, n, B, G, Acl);
        for (i = 0; i < n * n; i++) Acl[i] = A[i] - Acl[i];
        if ((r = la_lyapunov(n, Acl, res, X, NULL)) != LA_OK) return r; /* also: Acl must be stable */
        for (i = 0; i < n * n; i++) P[i] += X[i];
        symmetrize(n, P);
        if (norm1(n, n, X) <= 1e-14 * pn) break;
    }
    return LA_OK;
}

int la_dare(int n, int m, const double *A, const double *B, const double *Q, const double *R, double *P, int *iters) {
    double Ak[LA_MAX * LA_MAX], Gk[LA_MAX * LA_MAX], Hk[LA_MAX * LA_MAX], W[LA_MAX * LA_MAX], T[LA_MAX * LA_MAX],
        U[LA_MAX * LA_MAX], V[LA_MAX * LA_MAX], BT[LA_MAX * LA_MAX], RB[LA_MAX * LA_MAX], AT[LA_MAX * LA_MAX];
    int it, i;
    if (n < 1 || n > LA_MAX || m < 1 || m > n) return LA_SINGULAR;
    transpose(n, m, B, BT);
    memcpy(RB, BT, sizeof(double) * m * n);
    if (la_solve(m, n, R, RB) != LA_OK) return LA_SINGULAR;
    mul(n, m, n, B, RB, Gk); /* G0 = B R^-1 B^T */
    memcpy(Ak, A, sizeof(double) * n * n);
    memcpy(Hk, Q, sizeof(double) * n * n);
    for (it = 1; it <= 100; it++) {
        double diff = 0.0, hn;
        mul(n, n, n, Gk, Hk, W); /* W = I + G H */
        for (i = 0; i < n; i++) W[i * n + i] += 1.0;
        memcpy(T, Ak, sizeof(double) * n * n); /* T = W^-1 A */
        if (la_solve(n, n, W, T) != LA_OK) return LA_NOT_STABILISING;
        memcpy(U, Gk, sizeof(double) * n * n); /* U = W^-1 G */
        if (la_solve(n, n, W, U) != LA_OK) return LA_NOT_STABILISING;
        transpose(n, n, Ak, AT);
        mul(n, n, n, Hk, T, V); /* H_{k+1} = H + A^T H W^-1 A */
        mul(n, n, n, AT, V, W);
        for (i = 0; i < n * n; i++) {
            diff += fabs(W[i]);
            Hk[i] += W[i];
        }
        mul(n, n, n, U, AT, V); /* G_{k+1} = G + A W^-1 G A^T */
        mul(n, n, n, Ak, V, W);
        for (i = 0; i < n * n; i++) Gk[i] += W[i];
        mul(n, n, n, Ak, T, V); /* A_{k+1} = A W^-1 A */
        memcpy(Ak, V, sizeof(double) * n * n);
        symmetrize(n, Hk);
        symmetrize(n, Gk);
        hn = norm1(n, n, Hk);
        if (!isfinite(hn) || !isfinite(norm1(n, n, Ak))) return LA_NO_CONVERGENCE;
        if (diff <= 1e-15 * hn) {
            /* the doubled closed loop A_k = (A - B K)^(2^k) must have died out */
            if (norm1(n, n, Ak) > 1e-6 * (1.0 + norm1(n, n, A))) return LA_NOT_STABILISING;
            memcpy(P, Hk, sizeof(double) * n * n);
            if (iters) *iters = it;
            return LA_OK;
        }
    }
    return LA_NO_CONVERGENCE;
}
