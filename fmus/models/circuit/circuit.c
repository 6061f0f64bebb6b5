/* circuit FMU callbacks: modes and Thevenin drive, equations in README.md. */
#include <math.h>

#include "runtime.h"

/* ---- the high-voltage converter (README.md, "High-voltage source") ---------------- */

/* the mechanism draws on the high-voltage converter (direct, capacitor) */
static int hv_used(const Instance *c) {
    return IV(activation) == VR_activation_DIRECT || IV(activation) == VR_activation_CAPACITOR;
}

/* the converter has an input power limit (else it is the ideal V_up source) */
static int hv_limited(const Instance *c) { return RV(P_in_max) > 0.0; }

/* the converter's output current at output voltage v for the coil current i: it
   delivers its full power P = eta_up P_in_max while below V_up, and regulates at V_up */
static double hv_current(const Instance *c, double v, double i) {
    double ic = RV(eta_up) * RV(P_in_max) / v;
    if (v >= RV(V_up) && i < ic) ic = i;
    return ic;
}

/* voltage of the converter's output for the coil current i (V) */
static double hv_voltage(const Instance *c, double i) {
    double P = RV(eta_up) * RV(P_in_max);
    if (!hv_limited(c)) return RV(V_up);
    if (RV(C_up) > 0.0) return c->d.m.v_up;
    return i * RV(V_up) > P ? P / i : RV(V_up); /* no capacitor: folds back along P / i */
}

/* power the limited converter draws from the supply for the coil current i (W) */
static double hv_power(const Instance *c, double i) {
    double v = hv_voltage(c, i);
    if (RV(C_up) > 0.0) return v * hv_current(c, v, i) / RV(eta_up);
    return v * i / RV(eta_up);
}

/* dv_up/dt of the output capacitor with the coil current i held */
static double hv_dv(const Instance *c, double v, double i) { return (hv_current(c, v, i) - i) / RV(C_up); }

/* Advance the limited converter over [t, t + h] with the coil current held: supply
   energy (rectangle rule on each of HV_SUB sub-steps) and, with C_up > 0, the
   capacitor voltage (classical Runge-Kutta, capped at V_up where it regulates). */
#define HV_SUB 8
static void hv_advance(Instance *c, double h) {
    ModelState *s = &c->d.m;
    double i = RV(i), dt = h / HV_SUB;
    int k;
    for (k = 0; k < HV_SUB; k++) {
        s->E_hv += hv_power(c, i) * dt;
        if (RV(C_up) > 0.0) {
            double v = s->v_up, k1 = hv_dv(c, v, i), k2 = hv_dv(c, v + 0.5 * dt * k1, i);
            double k3 = hv_dv(c, v + 0.5 * dt * k2, i), k4 = hv_dv(c, v + dt * k3, i);
            v += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            s->v_up = v > RV(V_up) ? RV(V_up) : v;
        }
    }
}

/* supply voltage drawn in a mode (P_supply = V i; the converter's input, V_up / eta_up) */
static double supply_voltage(const Instance *c, int mode) {
    if (mode == 1 && hv_used(c)) return RV(V_up) / RV(eta_up);
    return RV(V_sup);
}

/* supply voltage of an energy segment: 0 where the limited converter books its energy
   itself (E_hv) */
static double segment_voltage(const Instance *c, int mode) {
    if (mode == 1 && hv_used(c) && hv_limited(c)) return 0.0;
    return supply_voltage(c, mode);
}

/* Close the energy segment at the communication point (input q is the charge there). */
static void commit(Instance *c) {
    ModelState *s = &c->d.m;
    if (!s->pending) return;
    s->E_mark += s->V_seg * (RV(q) - s->q_mark);
    s->q_mark = RV(q);
    s->V_seg = segment_voltage(c, s->mode);
    if (s->mode == 1) s->q_act = RV(q);
    if (s->mode == 2 && IV(activation) == VR_activation_CAPACITOR)
        s->v_C = RV(V_C0) + (RV(q) - s->q_act) / RV(C);
    s->pending = 0;
}

static void switch_mode(Instance *c, int mode, double t) {
    ModelState *s = &c->d.m;
    s->mode = mode;
    s->pending = 1;
    if (mode == 1) s->t_act = t, s->v_up = RV(V_up);
    if (mode == 2) s->t_restore = t;
    FMU_EVENT(c, "mode %d at t = %.9g s", mode, t);
}

fmi2Status model_check(Instance *c) {
    (void)c;
    return fmi2OK;
}

fmi2Status model_init(Instance *c) {
    ModelState *s = &c->d.m;
    s->mode = 0;
    s->cause = 0;
    s->t_act = s->t_restore = s->t_seen = -1.0;
    s->q_mark = RV(q);
    s->E_mark = 0.0;
    s->V_seg = RV(V_sup);
    s->v_C = RV(V_C0);
    s->v_up = RV(V_up);
    s->E_hv = 0.0;
    return fmi2OK;
}

fmi2Status model_step(Instance *c, double t, double h) {
    ModelState *s = &c->d.m;
    double t_end = t + h, tol = 1e-9 * h;
    commit(c);
    if (s->mode == 1 && hv_used(c) && hv_limited(c)) hv_advance(c, h);
    if (s->mode == 0 && IV(activation) != VR_activation_NONE) {
        double t_go = RV(t_trigger) >= 0.0 ? RV(t_trigger) : -1.0;
        if (BV(alarm)) {
            double ta;
            if (s->t_seen < 0.0) s->t_seen = t;
            ta = RV(t_alarm) >= 0.0 ? RV(t_alarm) : s->t_seen;
            if (t_go < 0.0 || ta + RV(t_switch) + RV(t_relay) < t_go)
                t_go = ta + RV(t_switch) + RV(t_relay);
        }
        /* activation at t_go, at the first communication point not before it */
        if (t_go >= 0.0 && t_go <= t_end + tol) switch_mode(c, 1, t_end);
    } else if (s->mode == 1) {
        double margin = IV(restore) == VR_restore_FLUX ? RV(psi) - RV(L_0) * RV(i_safe) : RV(i) - RV(i_safe);
        if (margin >= 0.0) {
            s->cause = 1;
            switch_mode(c, 2, t_end);
        } else if (t_end >= s->t_act + RV(t_act_max) - tol) { /* fallback: maximum activation time */
            s->cause = 2;
            FMU_EVENT(c, "activation ended by t_act_max = %g s (margin %g not reached)", RV(t_act_max), margin);
            switch_mode(c, 2, t_end);
        }
    }
    return fmi2OK;
}

/* ---- the suppression element across the coil (README.md, "Suppression element") ---- */

/* its voltage: the diode's forward drop, the clamp's voltage, or 0 (none) */
static double supp_voltage(const Instance *c) {
    if (IV(suppression) == VR_suppression_DIODE) return RV(V_f);
    if (IV(suppression) == VR_suppression_CLAMP) return RV(V_clamp);
    return 0.0;
}

/* current drawn from the drive for the coil current i with the outputs set: i, or
   (V_th + V_s)/R_th when the element conducts (V_th - R_th i < -V_s) with a resistive
   drive, the coil's rule (its output i_s) */
static double drive_current(const Instance *c, double i) {
    double Vs = supp_voltage(c), i_max;
    if (!(Vs > 0.0 && RV(R_th) > 0.0 && RV(L_th) == 0.0 && RV(S_th) == 0.0)) return i;
    i_max = (RV(V_th) + Vs) / RV(R_th);
    return i > i_max ? i_max : i;
}

void model_outputs(Instance *c) {
    ModelState *s = &c->d.m;
    int mech = IV(activation), act = s->mode == 1;
    RV(V_th) = RV(V_sup);
    RV(R_th) = RV(R_on);
    RV(L_th) = RV(S_th) = RV(i_join) = 0.0;
    if (s->mode == 0) {
        RV(R_th) = RV(Z_x);
    } else if (act && mech == VR_activation_DIRECT) {
        RV(V_th) = hv_voltage(c, RV(i));
        RV(R_th) = RV(R_on) + RV(R_up);
    } else if (act && mech == VR_activation_CAPACITOR) {
        RV(V_th) = hv_voltage(c, RV(i)) - RV(V_C0);
        RV(R_th) = RV(R_on) + RV(R_up);
        RV(S_th) = 1.0 / RV(C);
    } else if (act && mech == VR_activation_INDUCTOR) {
        RV(R_th) = RV(R_on) + RV(R_s);
        RV(L_th) = RV(L_s);
    }
    if (mech == VR_activation_INDUCTOR) RV(i_join) = RV(i_2);
    IV(mode) = s->mode;
    IV(restore_cause) = s->cause;
    RV(t_act) = s->t_act;
    RV(t_restore) = s->t_restore;
    if (mech == VR_activation_CAPACITOR && ((act && !s->pending) || (s->mode == 2 && s->pending)))
        RV(v_C) = RV(V_C0) + (RV(q) - s->q_act) / RV(C); /* charge since the capacitor entered */
    else
        RV(v_C) = s->v_C;
    RV(V_s) = supp_voltage(c);
    RV(P_supply) = supply_voltage(c, s->mode) * drive_current(c, RV(i));
    if (act && hv_used(c) && hv_limited(c)) RV(P_supply) = hv_power(c, RV(i));
    RV(E_supply) = s->E_mark + s->V_seg * (RV(q) - s->q_mark);
    if (s->E_hv != 0.0) RV(E_supply) += s->E_hv;
    RV(v_up) = hv_used(c) ? hv_voltage(c, RV(i)) : RV(V_up);
}

fmi2Status model_static(Instance *c) {
    (void)c;
    return fmi2OK; /* no fixed data */
}

void model_free(Instance *c) { (void)c; }

fmi2Status model_output_derivative(Instance *c, int vr, int order, double *value) {
    (void)vr, (void)order, (void)value;
    return FMU_ERROR(c, "circuit: output derivatives are not provided");
}
