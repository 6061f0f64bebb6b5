/* Small dense linear algebra for the arm controllers: LU solves, matrix exponential,
 * Lyapunov equations, and the continuous and discrete algebraic Riccati equations.
 * Row-major square matrices of dimension <= LA_MAX, no allocation.
 *
 * CARE  A^T P + P A - P B R^-1 B^T P + Q = 0: Newton-Kleinman iterations from a
 *       stabilising gain (each a Lyapunov equation), or, without one, the matrix sign
 *       function of the Hamiltonian (Newton iteration with determinant scaling) followed
 *       by Newton refinement steps on the residual.
 * DARE  P = A^T P A - A^T P B (R + B^T P B)^-1 B^T P A + Q: structure-preserving doubling
 *       (SDA).
 * Lyapunov A^T X + X A + C = 0 (A stable): the sign-function iteration
 *       A <- (A/g + g A^-1)/2, C <- (C/g + g A^-T C A^-1)/2, X = lim C / 2; it converges
 *       to A = -I only if A is stable, which certifies a stabilising gain. */
#ifndef SELFSENSE_RICCATI_H
#define SELFSENSE_RICCATI_H

#define LA_MAX 24

enum { LA_OK = 0, LA_SINGULAR = -1, LA_NO_CONVERGENCE = -2, LA_NOT_STABILISING = -3 };

/* X = inv(A) (n x n); A unchanged. */
int la_inverse(int n, const double *A, double *X);
/* Solve A X = B for X (n x n, m right-hand sides in the columns of B, n x m); in place of B. */
int la_solve(int n, int m, const double *A, double *B);
/* E = expm(A) (scaling and squaring of the Taylor series). */
void la_expm(int n, const double *A, double *E);
/* Solve A^T X + X A + C = 0 (C symmetric); LA_NOT_STABILISING if A is not stable. */
int la_lyapunov(int n, const double *A, const double *C, double *X, int *iters);
/* CARE with B (n x m), R (m x m, symmetric positive definite), Q (n x n): the
 * stabilising P. With G0 (m x n, may be NULL) a stabilising gain, Newton-Kleinman. */
int la_care(int n, int m, const double *A, const double *B, const double *Q, const double *R, const double *G0,
            double *P, int *iters);
/* DARE, stabilising P. */
int la_dare(int n, int m, const double *A, const double *B, const double *Q, const double *R, double *P, int *iters);

#endif
