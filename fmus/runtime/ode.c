/* Dormand-Prince 5(4) (Hairer, Norsett, Wanner, Solving ODE I, table 5.2). */
#include "ode.h"

#include <math.h>
#include <string.h>

static const double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
static const double a21 = 1.0 / 5;
static const double a31 = 3.0 / 40, a32 = 9.0 / 40;
static const double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
static const double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
static const double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                    a65 = -5103.0 / 18656;
static const double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
/* b - b_hat (error estimate) */
static const double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                    e6 = 22.0 / 525, e7 = -1.0 / 40;

/* One step of size h from (t, y0): y1 and the scaled error norm. Returns 0 if non-finite. */
static int dp_step(const OdeProblem *p, int n_err, OdeDeriv f, void *ctx, double t, const double *y0, double h,
                   double *y1, double *err) {
    double k1[ODE_MAX], k2[ODE_MAX], k3[ODE_MAX], k4[ODE_MAX], k5[ODE_MAX], k6[ODE_MAX], k7[ODE_MAX];
    double yt[ODE_MAX];
    double s = 0.0;
    int i, n = p->n;
    f(ctx, t, y0, k1);
    for (i = 0; i < n; i++) yt[i] = y0[i] + h * a21 * k1[i];
    f(ctx, t + c2 * h, yt, k2);
    for (i = 0; i < n; i++) yt[i] = y0[i] + h * (a31 * k1[i] + a32 * k2[i]);
    f(ctx, t + c3 * h, yt, k3);
    for (i = 0; i < n; i++) yt[i] = y0[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
    f(ctx, t + c4 * h, yt, k4);
    for (i = 0; i < n; i++) yt[i] = y0[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
    f(ctx, t + c5 * h, yt, k5);
    for (i = 0; i < n; i++)
        yt[i] = y0[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
    f(ctx, t + h, yt, k6);
    for (i = 0; i < n; i++) y1[i] = y0[i] + h * (b1 * k1[i] + b3 * k3[i] + b4 * k4[i] + b5 * k5[i] + b6 * k6[i]);
    f(ctx, t + h, y1, k7);
    for (i = 0; i < n; i++) {
        double e = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
        double sc = p->atol[i] + p->rtol * fmax(fabs(y0[i]), fabs(y1[i]));
        if (!isfinite(y1[i]) || !isfinite(e)) return 0;
        if (i < n_err) s += (e / sc) * (e / sc);
    }
    *err = sqrt(s / n_err);
    return 1;
}

int ode_advance(const OdeProblem *p, OdeDeriv f, OdeEvent g, void *ctx, double *t, double t_end, double *y,
                double *h) {
    return ode_advance_quad(p, p->n, f, g, ctx, t, t_end, y, h);
}

int ode_advance_quad(const OdeProblem *p, int n_err, OdeDeriv f, OdeEvent g, void *ctx, double *t, double t_end,
                     double *y, double *h) {
    double y1[ODE_MAX], ylo[ODE_MAX];
    double hh = *h, err, g0 = 0.0;
    int steps = 0;
    if (p->n < 1 || p->n > ODE_MAX || n_err < 1 || n_err > p->n) return ODE_FAIL;
    if (!(hh > 0.0) || !isfinite(hh)) hh = (t_end - *t) * 0.1;
    if (g) g0 = g(ctx, *t, y);
    while (*t < t_end) {
        double rest = t_end - *t, hs = hh;
        int last = 0;
        if (rest <= 1e-14 * fmax(fabs(*t), 1e-300)) { /* rounding leftovers */
            *t = t_end;
            break;
        }
        if (hs >= rest) {
            hs = rest;
            last = 1;
        }
        if (++steps > p->max_steps) return ODE_FAIL;
        if (!dp_step(p, n_err, f, ctx, *t, y, hs, y1, &err)) err = 1e10; /* reject and shrink */
        if (err > 1.0) {
            hh = hs * fmax(0.1, 0.9 * pow(err, -0.2));
            if (hh < 1e-15 * fmax(fabs(*t), 1e-12)) return ODE_FAIL;
            continue;
        }
        if (g && g0 >= 0.0 && g(ctx, *t + hs, y1) < 0.0) {
            /* locate the event by the Illinois method on s in (0, hs] */
            double slo = 0.0, shi = hs, glo = g0, ghi = g(ctx, *t + hs, y1), e2;
            int side = 0, it;
            for (it = 0; it < 60 && shi - slo > 1e-13 * hs; it++) {
                double s = (slo * ghi - shi * glo) / (ghi - glo), gs;
                if (!(s > slo && s < shi)) s = 0.5 * (slo + shi);
                if (!dp_step(p, n_err, f, ctx, *t, y, s, ylo, &e2)) return ODE_FAIL;
                gs = g(ctx, *t + s, ylo);
                if (gs < 0.0) {
                    shi = s;
                    ghi = gs;
                    if (side == -1) glo *= 0.5;
                    side = -1;
                } else {
                    slo = s;
                    glo = gs;
                    if (side == 1) ghi *= 0.5;
                    side = 1;
                }
            }
            if (shi < hs) {
                if (!dp_step(p, n_err, f, ctx, *t, y, shi, y1, &e2)) return ODE_FAIL;
            }
            memcpy(y, y1, sizeof(double) * (size_t)p->n);
            *t = (shi == hs && last) ? t_end : *t + shi;
            if (*t > t_end) *t = t_end;
            return ODE_EVENT;
        }
        memcpy(y, y1, sizeof(double) * (size_t)p->n);
        *t = last ? t_end : *t + hs;
        if (g) g0 = g(ctx, *t, y);
        {
            double hn = hs * fmin(5.0, fmax(0.2, 0.9 * pow(fmax(err, 1e-30), -0.2)));
            if (!last || hn < hh) hh = hn; /* a step cut short at t_end keeps the controller's size */
        }
    }
    *h = hh;
    return ODE_DONE;
}
