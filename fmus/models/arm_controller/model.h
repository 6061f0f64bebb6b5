/* arm_controller: model state (copied with the FMU state). */
#ifndef ARM_CONTROLLER_MODEL_H
#define ARM_CONTROLLER_MODEL_H

#include "armdyn.h"
#include "riccati.h"

typedef struct {
    ArmModel arm;             /* from the (fixed) parameters at initialization */
    int m, np;                /* actuated joints, leading passive joints */
    int act[ARM_MAX];         /* indices of the actuated joints */
    double a[ARM_MAX];        /* torque states of icmar / task_icmar (du/dt = -G z) */
    double G[ARM_MAX * LA_MAX]; /* held LQR gain (m x dim z) */
    int has_G;
    double q_g[ARM_MAX];      /* task_icmar: nearest goal of the actuated joints */
    double G_new[ARM_MAX * LA_MAX]; /* the gain (and goal) of the update due at the present */
    double qg_new[ARM_MAX];         /* communication point, from the inputs there; taken */
    int gain_ok;                    /* by the step that starts there */
    double u_prev[ARM_MAX];   /* idmar: u_{k-1} of the actuated joints */
    double u_cand[ARM_MAX];   /* idmar: u_k at the current sample (from the inputs) */
    int cand_ok;
    long long n_upd;          /* gain updates done; the next is due at n_upd * update_period */
    int iters;
    double h_try;
} ModelState;

typedef struct {
    int unused;
} ModelStatic;

#endif
