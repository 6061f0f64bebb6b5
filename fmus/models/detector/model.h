/* detector: model state (copied with the FMU state). */
#ifndef DETECTOR_MODEL_H
#define DETECTOR_MODEL_H

#define DET_BUF 8192 /* max(M, n_learn) */

typedef struct {
    long long k_next;   /* index of the next sample, t_k = k T_s */
    int taken;          /* samples taken */
    int post;           /* samples after learning (in the GLR ring) */
    int alarm;
    double g, t_alarm, y, theta0, sigma;
    double buf[DET_BUF]; /* learning samples, then the GLR ring of the last M samples */
} ModelState;

typedef struct {
    int unused;
} ModelStatic;

#endif
