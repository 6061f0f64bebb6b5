/* load: model state (copied with the FMU state) and the table (fixed). */
#ifndef LOAD_MODEL_H
#define LOAD_MODEL_H

typedef struct {
    int phase;     /* ul1034: 0 before the impact, 1 on the buffer, 2 after it */
    double y[2];   /* delta, ddelta/dt */
    double h_try;
} ModelState;

typedef struct {
    int n;         /* table rows */
    double *t, *F;
} ModelStatic;

#endif
