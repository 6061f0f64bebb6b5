/* coil: model state (copied with the FMU state). */
#ifndef COIL_MODEL_H
#define COIL_MODEL_H

#include <stddef.h>

#define COIL_CELLS 8
/* layout of the ODE state */
enum { Y_PHI = 0, Y_PK = 1, Y_X = 1 + COIL_CELLS, Y_V, Y_Q, Y_EE,
       Y_QS, Y_ES, Y_EO, Y_WM, /* suppression: drive charge, element energy, ohmic loss, work on the armature */
       NY };

/* Cells on the armature's flux (cell_flux = armature): the root phi_a, i_a, i of the last
 * state (x, phi, phi_k) asked for, the start of the next root (coil.c, arm_solve). */
typedef struct {
    int has;
    double key[COIL_CELLS + 2]; /* x, phi, phi_1..phi_n_e */
    double phi_a, i_a, i;
} ArmatureMemo;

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
    int clamp;      /* the suppression element across the coil conducts (V_s input) */
    ArmatureMemo am; /* cell_flux = armature: the last root */
} ModelState;

/* spline weights over the table rows at one opening (coil.c, weights) */
typedef struct {
    int j;
    double a0, a1, b0, b1, g0, g1, e0, e1;
} Weights;

/* Table coil law (coil.c, docs/lumped-model.md "Table coil"): fixed after initialisation
 * but for the memo of its last weights and inverse (pure functions of their arguments). */
typedef struct {
    int J, K;        /* openings, currents */
    double x_ref;    /* u = ln(x + x_ref) */
    double *u;       /* J knots in u */
    double *cur;     /* K currents, cur[0] = 0 */
    double *p;       /* J*K flux linkage, row j = opening j */
    double *d;       /* J*K monotone-cubic slopes dpsi/di */
    double *w;       /* J*K co-energy at the current knots */
    double *S;       /* J*J not-a-knot operator: second derivatives M = S y */
    double *Sp, *Sd, *Sw; /* J*K: S p, S d, S w (second derivatives along u) */
    int has_w, has_i;
    double w_x, i_x, i_psi, i_last;
    Weights w_last;
} TableLaw;

typedef struct {
    int has_table;   /* 1: static law from table_file; 0: analytic reluctance */
    TableLaw law;
    int has_arm;     /* 1: the table's psi_a column (cell_flux = armature) */
    TableLaw arm;    /* psi_a(x, i), the same interpolant as law */
    TableLaw leak;   /* psi_l = psi - psi_a: law minus arm (knots and spline operator of law) */
    double *mem[24]; /* allocations of the tables and the curve, freed by model_free */
    int n_mem;
    int n_curve;      /* eddy-displacement curve (eddy_curve_file): samples, 0 = none */
    double *curve_t;  /* n_curve times from the start, s (increasing) */
    double *curve_x;  /* n_curve eddy-displacements, m */
} ModelStatic;

#endif
