/* Adaptive Dormand-Prince 5(4) integrator with event location, shared by the models.
 * No allocation: the state dimension is at most ODE_MAX. */
#ifndef SELFSENSE_ODE_H
#define SELFSENSE_ODE_H

#define ODE_MAX 24

typedef void (*OdeDeriv)(void *ctx, double t, const double *y, double *dy);
/* Event function: the integration stops where it changes from >= 0 to < 0. */
typedef double (*OdeEvent)(void *ctx, double t, const double *y);

typedef struct {
    int n;               /* dimension, <= ODE_MAX */
    double rtol;         /* relative tolerance */
    const double *atol;  /* absolute tolerance per component */
    int max_steps;       /* attempted steps per call */
} OdeProblem;

enum { ODE_DONE = 0, ODE_EVENT = 1, ODE_FAIL = -1 };

/* Advance (t, y) towards t_end. *h is the step size to try (kept between calls; <= 0
 * picks one). Returns ODE_DONE at t_end, ODE_EVENT at the first event (t, y just past
 * it: g < 0, time located to ~1e-13 of the step) or ODE_FAIL (too many steps, step
 * size underflow or a non-finite derivative). */
int ode_advance(const OdeProblem *p, OdeDeriv f, OdeEvent g, void *ctx, double *t, double t_end, double *y,
                double *h);

/* ode_advance with only the first n_err components in the error norm: the others are
 * quadratures (integrals of the state that do not feed back, e.g. energy books), taken
 * on the steps the state's accuracy sets. ode_advance is n_err = n. */
int ode_advance_quad(const OdeProblem *p, int n_err, OdeDeriv f, OdeEvent g, void *ctx, double *t, double t_end,
                     double *y, double *h);

#endif
