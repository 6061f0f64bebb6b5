/* coil: model state (copied with the FMU state). */
#ifndef COIL_MODEL_H
#define COIL_MODEL_H

#define COIL_CELLS 8
/* layout of the ODE state */
enum { Y_PHI = 0, Y_PK = 1, Y_X = 1 + COIL_CELLS, Y_V, Y_Q, Y_EE, NY };

typedef struct {
    double y[NY];
    int contact;
    int impacts;
    double h_try;   /* next internal step size */
    double q_ref;   /* charge when the series capacitor entered */
    double L_prev;  /* last seen L_th, S_th (input events) */
    double S_prev;
    double E_join;
    double dphi;    /* dphi/dt at the communication point */
} ModelState;

typedef struct {
    int unused;
} ModelStatic;

#endif
