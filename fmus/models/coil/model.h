/* coil: model state (copied with the FMU state). */
#ifndef COIL_MODEL_H
#define COIL_MODEL_H

#include <stddef.h>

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

/* Table coil law (coil.c, docs/lumped-model.md "Table coil"): fixed after initialisation. */
typedef struct {
    int J, K;        /* openings, currents */
    double x_ref;    /* u = ln(x + x_ref) */
    double *u;       /* J knots in u */
    double *cur;     /* K currents, cur[0] = 0 */
    double *p;       /* J*K flux linkage, row j = opening j */
    double *d;       /* J*K monotone-cubic slopes dpsi/di */
    double *w;       /* J*K co-energy at the current knots */
    double *S;       /* J*J not-a-knot operator: second derivatives M = S y */
    double *c, *dc;  /* J work: weights of the rows at the last x */
    double *rp, *rd, *rw; /* J work: row values at the last i */
} TableLaw;

typedef struct {
    int has_table;   /* 1: static law from table_file; 0: analytic reluctance */
    TableLaw law;
    double *mem[10]; /* allocations of the table, freed by model_free */
    int n_mem;
} ModelStatic;

#endif
