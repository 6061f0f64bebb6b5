/* Planar serial arm of up to ARM_MAX links: kinematics and dynamics in relative joint
 * angles, the C twin of arm/dynamics.py (same formulas; see its docstring).
 *
 * theta = T q (T lower-triangular ones); M_ab = sum_{i >= max(a,b)} m_i r_ia r_ib
 * + delta_ab I_a with r_ik = l_k (k < i), c_i (k = i); H = T^T [M_ab cos(th_a - th_b)] T;
 * bias = T^T [sum_b M_ab sin(th_a - th_b) thd_b^2] + g(q); C = T^T [M_ab sin(th_a - th_b)
 * thd_b] T. Shared by the arm_plant and arm_controller FMUs. No allocation. */
#ifndef SELFSENSE_ARMDYN_H
#define SELFSENSE_ARMDYN_H

#define ARM_MAX 8

typedef struct {
    int n;                      /* number of links, 1..ARM_MAX */
    double l[ARM_MAX];          /* link lengths, m */
    double M[ARM_MAX][ARM_MAX]; /* constant coefficients of the absolute-angle kinetic energy, kg m^2 */
    double gcoef[ARM_MAX];      /* sum_i m_i r_ik, kg m */
    double gravity;             /* along -y, m/s^2 */
} ArmModel;

/* Fill the model from lengths l (m), masses m (kg), inertias I (kg m^2) about the centres
 * of mass, centre-of-mass distances c (m) and gravity g (m/s^2). */
void arm_setup(ArmModel *a, int n, const double *l, const double *m, const double *I, const double *c, double g);
/* End-effector position x (2), m. */
void arm_fk(const ArmModel *a, const double *q, double *x);
/* End-effector Jacobian J (2 x n, row-major J[r * n + j]), m/rad. */
void arm_jacobian(const ArmModel *a, const double *q, double *J);
/* Mass matrix H (n x n, row-major), kg m^2. */
void arm_mass(const ArmModel *a, const double *q, double *H);
/* Coriolis matrix C (n x n) with C qd the velocity bias, N m s/rad. */
void arm_coriolis(const ArmModel *a, const double *q, const double *qd, double *C);
/* Gravity torques g(q), N m. */
void arm_gravity(const ArmModel *a, const double *q, double *g);
/* Bias (C qd + g), N m. */
void arm_bias(const ArmModel *a, const double *q, const double *qd, double *b);
/* Solve the symmetric positive definite system H x = b in place of b (H is destroyed);
 * returns 0, or -1 if H is not positive definite (pivot <= tiny * scale). */
int arm_spd_solve(int n, double *H, double *b);

#endif
