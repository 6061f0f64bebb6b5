/* Test harness for fmus/arm/riccati.c: reads "care|dare|kleinman n m" then A (n x n),
 * B (n x m), Q (n x n), R (m x m) [and G0 (m x n) for kleinman] from stdin, row-major,
 * and prints the status, the iteration count and P with 17 digits. */
#include <stdio.h>
#include <string.h>

#include "riccati.h"

static int read_matrix(int r, int c, double *X) {
    int i;
    for (i = 0; i < r * c; i++)
        if (scanf("%lf", &X[i]) != 1) return -1;
    return 0;
}

int main(void) {
    static double A[LA_MAX * LA_MAX], B[LA_MAX * LA_MAX], Q[LA_MAX * LA_MAX], R[LA_MAX * LA_MAX],
        G[LA_MAX * LA_MAX], P[LA_MAX * LA_MAX];
    char what[16];
    int n, m, i, st, it = 0;
    while (scanf("%15s %d %d", what, &n, &m) == 3) {
        if (n < 1 || n > LA_MAX || m < 1 || m > n) return 2;
        if (read_matrix(n, n, A) || read_matrix(n, m, B) || read_matrix(n, n, Q) || read_matrix(m, m, R)) return 2;
        if (strcmp(what, "kleinman") == 0 && read_matrix(m, n, G)) return 2;
        if (strcmp(what, "dare") == 0)
            st = la_dare(n, m, A, B, Q, R, P, &it);
        else
            st = la_care(n, m, A, B, Q, R, strcmp(what, "kleinman") == 0 ? G : NULL, P, &it);
        printf("%d %d\n", st, it);
        for (i = 0; i < n * n; i++) printf("%.17g%c", st == LA_OK ? P[i] : 0.0, i + 1 == n * n ? '\n' : ' ');
    }
    return 0;
}
