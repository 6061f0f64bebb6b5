/* arm_plant: model state (copied with the FMU state). */
#ifndef ARM_PLANT_MODEL_H
#define ARM_PLANT_MODEL_H

#include "armdyn.h"

typedef struct {
    double y[2 * ARM_MAX]; /* q (rad), qd (rad/s) of the n joints: y[0..n-1], y[n..2n-1] */
    double h_try;          /* next internal step size, s */
    ArmModel arm;          /* from the (fixed) parameters at initialization */
    int fail;              /* the mass matrix was not positive definite in a derivative */
} ModelState;

typedef struct {
    int unused;
} ModelStatic;

#endif
