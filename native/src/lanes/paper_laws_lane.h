/* paper_laws_lane.h - the paper's controllers over lanes (lane.h): altitude (eqs. 2, 3, 20), yaw
 * (eq. 4) and the FTSMC (eqs. 7-42) or the NTSMC cascade (eqs. 43-56), one flight per lane, each
 * with its own gains, as flight/paper_laws.c, ftsmc.c, ntsmc.c and altitude.c compute them for one
 * flight, operation for operation (docs/lanes.md; native/tests/lanes and tests/test_lanes.py check
 * the bits). The options that choose a law's form (the controller kind, the remedies' kinds, the
 * frame, the disturbance model, the acceleration mode, the printed forms) are the same for every
 * flight of a group (qs_lanes_group_fits), so they stay branches; where flights differ by their
 * data (signs, zero tests, the thrust's domain, a filter switched off by a zero bandwidth) both
 * sides are computed and selected lane by lane. The functions libm computes for the scalar core
 * (cbrt, pow, tanh, atan, exp) are called lane by lane on the same arguments, which keeps their
 * bits; the exponents of Table 1 (1/2, 3/2) take the vector square root. */
#ifndef QUADSMC_PAPER_LAWS_LANE_H
#define QUADSMC_PAPER_LAWS_LANE_H

#include "../flight/flight_internal.h"
#include "flight_lane.h"
#include "lane_sincos.h"
#include "attitude_lane.h"
#include "wrap_pi_lane.h"

/* --- what the laws read, one lane per flight: at one lane the scalar structs themselves (so
 *     flight/paper_laws.c, ftsmc.c, ntsmc.c and altitude.c are this code at QS_W = 1), at W lanes
 *     structs of the same field names whose reals are lanes and whose options are the group's
 *     (the measurement, the set-point and the command: flight_lane.h) --- */
#if QS_W == 1
typedef qs_switch_params qs_lane_switch_params;
typedef qs_ftsmc_channel qs_lane_ftsmc_channel;
typedef qs_ntsmc_loop qs_lane_ntsmc_loop;
typedef qs_altitude_params qs_lane_altitude_params;
typedef qs_yaw_params qs_lane_yaw_params;
typedef qs_controller_params qs_lane_law_params;
typedef qs_controller_memory qs_lane_law_memory;
typedef qs_ftsmc_outputs qs_lane_ftsmc_outputs;
#else
typedef struct {
    int kind;
    qs_lane width;
} qs_lane_switch_params;

typedef struct {
    qs_lane k, beta, k1, k2, k3, k4, alpha, gamma;
    qs_lane_switch_params switching;
} qs_lane_ftsmc_channel;

typedef struct {
    qs_lane p, q, beta, eta, l_g;
    qs_lane_switch_params switching;
} qs_lane_ntsmc_loop;

typedef struct {
    qs_lane k_z1, k_z2;
} qs_lane_altitude_params;

typedef struct {
    qs_lane k_psi, beta_psi;
    int literal;
    qs_lane_switch_params switching;
} qs_lane_yaw_params;

typedef struct {
    int kind;
    struct { qs_lane mass, g; } model;
    qs_lane_altitude_params altitude;
    qs_lane_yaw_params yaw;
    struct {
        qs_lane_ftsmc_channel x, y;
        int k4_on_position, disturbance_model, pitch_printed_form, x_sign_printed, frame,
            acceleration;
        qs_lane observer_bandwidth;
    } ftsmc;
    struct {
        qs_lane_ntsmc_loop x, y, theta, phi;
        int lg_mode, disturbance_model, frame;
        qs_lane command_filter_omega;
    } ntsmc;
    struct { qs_lane amplitude[6], omega[6], phase[6]; } disturbance;
} qs_lane_law_params;

typedef struct {
    int initialised;
    qs_lane theta_filter[2], phi_filter[2];
    qs_lane filter_decay, filter_omega, filter_dt;
    qs_lane observer[3][3], observer_step[15];
    qs_lane observer_omega, observer_dt;
} qs_lane_law_memory;

typedef struct {
    qs_lane torque, surface, error, error_dot, error_ddot_free, torque_gain, angle_d,
        nominal_acceleration;
} qs_lane_ftsmc_outputs;
#endif

#if QS_W > 1
/* --- gathering lane k from the scalar structs --- */
#define QS_LANE_PUT(dst, k, src, field) qs_lane_set(&(dst)->field, (k), (src)->field)

static inline void qs_lane_switch_put(qs_lane_switch_params *d, int k, const qs_switch_params *s)
{
    d->kind = s->kind;
    qs_lane_set(&d->width, k, s->width);
}

static inline void qs_lane_law_params_put(qs_lane_law_params *d, int k,
                                          const qs_controller_params *s)
{
    const qs_ftsmc_channel *fs[2] = {&s->ftsmc.x, &s->ftsmc.y};
    qs_lane_ftsmc_channel *fd[2] = {&d->ftsmc.x, &d->ftsmc.y};
    const qs_ntsmc_loop *ns[4] = {&s->ntsmc.x, &s->ntsmc.y, &s->ntsmc.theta, &s->ntsmc.phi};
    qs_lane_ntsmc_loop *nd[4] = {&d->ntsmc.x, &d->ntsmc.y, &d->ntsmc.theta, &d->ntsmc.phi};
    int i;
    d->kind = s->kind;
    QS_LANE_PUT(d, k, s, model.mass);
    QS_LANE_PUT(d, k, s, model.g);
    QS_LANE_PUT(d, k, s, altitude.k_z1);
    QS_LANE_PUT(d, k, s, altitude.k_z2);
    QS_LANE_PUT(d, k, s, yaw.k_psi);
    QS_LANE_PUT(d, k, s, yaw.beta_psi);
    d->yaw.literal = s->yaw.literal;
    qs_lane_switch_put(&d->yaw.switching, k, &s->yaw.switching);
    for (i = 0; i < 2; ++i) {
        QS_LANE_PUT(fd[i], k, fs[i], k);
        QS_LANE_PUT(fd[i], k, fs[i], beta);
        QS_LANE_PUT(fd[i], k, fs[i], k1);
        QS_LANE_PUT(fd[i], k, fs[i], k2);
        QS_LANE_PUT(fd[i], k, fs[i], k3);
        QS_LANE_PUT(fd[i], k, fs[i], k4);
        QS_LANE_PUT(fd[i], k, fs[i], alpha);
        QS_LANE_PUT(fd[i], k, fs[i], gamma);
        qs_lane_switch_put(&fd[i]->switching, k, &fs[i]->switching);
    }
    d->ftsmc.k4_on_position = s->ftsmc.k4_on_position;
    d->ftsmc.disturbance_model = s->ftsmc.disturbance_model;
    d->ftsmc.pitch_printed_form = s->ftsmc.pitch_printed_form;
    d->ftsmc.x_sign_printed = s->ftsmc.x_sign_printed;
    d->ftsmc.frame = s->ftsmc.frame;
    d->ftsmc.acceleration = s->ftsmc.acceleration;
    QS_LANE_PUT(d, k, s, ftsmc.observer_bandwidth);
    for (i = 0; i < 4; ++i) {
        QS_LANE_PUT(nd[i], k, ns[i], p);
        QS_LANE_PUT(nd[i], k, ns[i], q);
        QS_LANE_PUT(nd[i], k, ns[i], beta);
        QS_LANE_PUT(nd[i], k, ns[i], eta);
        QS_LANE_PUT(nd[i], k, ns[i], l_g);
        qs_lane_switch_put(&nd[i]->switching, k, &ns[i]->switching);
    }
    d->ntsmc.lg_mode = s->ntsmc.lg_mode;
    d->ntsmc.disturbance_model = s->ntsmc.disturbance_model;
    d->ntsmc.frame = s->ntsmc.frame;
    QS_LANE_PUT(d, k, s, ntsmc.command_filter_omega);
    for (i = 0; i < 6; ++i) {
        QS_LANE_PUT(d, k, s, disturbance.amplitude[i]);
        QS_LANE_PUT(d, k, s, disturbance.omega[i]);
        QS_LANE_PUT(d, k, s, disturbance.phase[i]);
    }
}

#else
static inline void qs_lane_law_params_put(qs_lane_law_params *d, int k,
                                          const qs_controller_params *s)
{
    (void)k;
    *d = *s;
}
#endif /* QS_W > 1 */

/* Whether two flights' laws have the same form (the options the lanes keep as branches). */
static inline int qs_lane_switch_same(const qs_switch_params *a, const qs_switch_params *b)
{
    return a->kind == b->kind;
}

static inline int qs_lane_laws_same_form(const qs_controller_params *a,
                                         const qs_controller_params *b)
{
    return a->kind == b->kind && a->wants_specific_force == b->wants_specific_force
           && a->yaw.literal == b->yaw.literal
           && qs_lane_switch_same(&a->yaw.switching, &b->yaw.switching)
           && qs_lane_switch_same(&a->ftsmc.x.switching, &b->ftsmc.x.switching)
           && qs_lane_switch_same(&a->ftsmc.y.switching, &b->ftsmc.y.switching)
           && a->ftsmc.k4_on_position == b->ftsmc.k4_on_position
           && a->ftsmc.disturbance_model == b->ftsmc.disturbance_model
           && a->ftsmc.pitch_printed_form == b->ftsmc.pitch_printed_form
           && a->ftsmc.x_sign_printed == b->ftsmc.x_sign_printed
           && a->ftsmc.frame == b->ftsmc.frame && a->ftsmc.acceleration == b->ftsmc.acceleration
           && qs_lane_switch_same(&a->ntsmc.x.switching, &b->ntsmc.x.switching)
           && qs_lane_switch_same(&a->ntsmc.y.switching, &b->ntsmc.y.switching)
           && qs_lane_switch_same(&a->ntsmc.theta.switching, &b->ntsmc.theta.switching)
           && qs_lane_switch_same(&a->ntsmc.phi.switching, &b->ntsmc.phi.switching)
           && a->ntsmc.lg_mode == b->ntsmc.lg_mode
           && a->ntsmc.disturbance_model == b->ntsmc.disturbance_model
           && a->ntsmc.frame == b->ntsmc.frame;
}

/* --- elementary operations lane by lane: at one lane the scalar ones themselves (internal.h,
 *     flight_internal.h); over lanes the same results by selects, and the functions libm computes
 *     for the scalar core (cbrt, pow, tanh, atan, exp) called lane by lane on the same arguments,
 *     which keeps their bits --- */

/* (qs_lane_sgn, QS_LANE_MAP1 and qs_lane_cbrt, tanh, atan, exp: flight_lane.h) */

#if QS_W == 1
#define qs_lane_sig qs_sig
#define qs_lane_pow_nonneg qs_pow_nonneg
#define qs_lane_switch qs_switch
#else
static inline qs_lane qs_lane_sat(qs_lane v)   /* clamp(v, -1, 1) */
{
    return qs_lane_select(v > 1, qs_lane_splat(1),
                          qs_lane_select(v < -1, qs_lane_splat(-1), v));
}

/* x^e, x >= 0: the exponents of Table 1 (1/2, 3/2) by the square root when every lane has the
 * same one; otherwise the scalar function lane by lane */
static inline qs_lane qs_lane_pow_nonneg(qs_lane x, qs_lane e)
{
    const qs_real e0 = qs_lane_get(e, 0);
    qs_lane y = x;
    int k;
    if (!qs_lane_any(e != e0)) {
        if (e0 == QS_R(0.5))
            return qs_lane_sqrt(x);
        if (e0 == QS_R(1.5))
            return x * qs_lane_sqrt(x);
    }
    for (k = 0; k < QS_W; ++k)
        qs_lane_set(&y, k, qs_pow_nonneg(qs_lane_get(x, k), qs_lane_get(e, k)));
    return y;
}

/* sig^a(v) = |v|^a sgn v, sgn v at a = 0, 0 at v = 0 */
static inline qs_lane qs_lane_sig(qs_lane v, qs_lane a)
{
    const qs_lane sign = qs_lane_sgn(v);
    const qs_lane power = qs_lane_pow_nonneg(qs_lane_abs(v), a) * sign;
    return qs_lane_select(v == 0, qs_lane_splat(0), qs_lane_select(a == 0, sign, power));
}

/* sgn(s), sat(s / phi) or tanh(s / phi) */
static inline qs_lane qs_lane_switch(const qs_lane_switch_params *p, qs_lane s)
{
    switch (p->kind) {
    case QS_SWITCH_SAT:
        return qs_lane_sat(s / p->width);
    case QS_SWITCH_TANH:
        return qs_lane_tanh(s / p->width);
    default:
        return qs_lane_sgn(s);
    }
}
#endif

/* --- the laws --- */

/* What both horizontal channels share at one tick. The channels are designed in a frame: the
 * world's (the paper's plant, whose translational equations ignore yaw) or the yaw-aligned one
 * (world vectors rotated by -psi: on the rigid body the thrust tilts there exactly as eq. (1)
 * says). Index 0 is x, 1 is y of that frame. */
typedef struct {
    const qs_lane_law_params *p;
    const qs_lane_measurement *m;
    const qs_lane_setpoint *sp;
    qs_lane trig[4];              /* sin, cos of the measured theta and phi */
    qs_lane r[3];                 /* r, r_dot, r_ddot (eqs. 3, 20) */
    int rotated;                  /* 1: the yaw-aligned frame */
    qs_lane cos_psi, sin_psi;     /* of the frame's yaw (rotated only) */
    qs_lane position[2];          /* measured position */
    qs_lane error[2];             /* eps = p - p_d */
    qs_lane velocity_error[2];    /* eps_dot = v - v_d */
    qs_lane reference[3][2];      /* the reference's acceleration, jerk and snap */
    qs_lane gamma[3][6];          /* known disturbances, 2 derivatives (x, y in the frame; theta
                                     and phi without derivatives) */
    qs_lane lg_gamma[6];          /* NTSMC, l_g = Gamma(t): the disturbances in the world */
    qs_lane measured[3];          /* FTSMC, measured acceleration R f - g e_z (x, y in the frame) */
    qs_lane estimate[3];          /* FTSMC, observer: d_hat (x, y in the frame) */
    qs_lane estimate_rate[3];     /*   and its estimate of the disturbance's rate */
} qs_lane_tick;

/* A world vector's horizontal part in the design frame: Rz(-psi) (w_x, w_y). */
static inline void qs_lane_to_frame(const qs_lane_tick *k, qs_lane wx, qs_lane wy, qs_lane out[2])
{
    if (!k->rotated) {
        out[0] = wx;
        out[1] = wy;
        return;
    }
    out[0] = k->cos_psi * wx + k->sin_psi * wy;
    out[1] = -k->sin_psi * wx + k->cos_psi * wy;
}

/* A design-frame vector in the world: Rz(psi) (f_x, f_y). */
static inline void qs_lane_to_world(const qs_lane_tick *k, const qs_lane f[2], qs_lane out[2])
{
    if (!k->rotated) {
        out[0] = f[0];
        out[1] = f[1];
        return;
    }
    out[0] = k->cos_psi * f[0] - k->sin_psi * f[1];
    out[1] = k->sin_psi * f[0] + k->cos_psi * f[1];
}

/* Gamma_i and its first n_orders - 1 derivatives at t = t_whole + t_fraction (sinusoids.c); over
 * lanes (double only) its double formula, Gamma_i = A sin(w t + phase) and A w cos(.),
 * -A w^2 sin(.), zero where A = 0. */
static inline void qs_lane_sinusoid_channel(const qs_lane_law_params *p, int i, qs_real t_whole,
                                            qs_real t_fraction, int n_orders, qs_lane out[3])
{
#if QS_W == 1
    qs_sinusoid_channel(&p->disturbance, i, t_whole, t_fraction, n_orders, out);
#else
    const qs_lane a = p->disturbance.amplitude[i], w = p->disturbance.omega[i];
    const qs_lane_mask off = a == 0;
    const qs_lane zero = qs_lane_splat(0);
    qs_lane s, c;
    int order;
    for (order = 0; order < n_orders; ++order)
        out[order] = zero;
    if (!qs_lane_any(qs_lane_mask_not(off)))
        return;
    qs_lane_sincos(w * t_whole + w * t_fraction + p->disturbance.phase[i], &s, &c);
    out[0] = qs_lane_select(off, zero, a * s);
    if (n_orders > 1)
        out[1] = qs_lane_select(off, zero, a * w * c);
    if (n_orders > 2)
        out[2] = qs_lane_select(off, zero, -a * w * w * s);
#endif
}

/* The known disturbances at t = t_whole + t_fraction in the design frame: Gamma and its first
 * n_orders - 1 derivatives on x and y, Gamma on theta and phi (what the laws read; the rest 0). */
static inline void qs_lane_known_disturbances(qs_lane_tick *k, qs_real t_whole,
                                              qs_real t_fraction, int n_orders)
{
    static const int angles[2] = {QS_THETA, QS_PHI};
    qs_lane value[3], horizontal[2];
    int i, order;
    for (order = 0; order < 3; ++order)
        for (i = 0; i < 6; ++i)
            k->gamma[order][i] = qs_lane_splat(0);
    if (n_orders == 0)
        return;
    for (i = 0; i < 2; ++i) {
        qs_lane_sinusoid_channel(k->p, i, t_whole, t_fraction, n_orders, value);
        for (order = 0; order < n_orders; ++order)
            k->gamma[order][i] = value[order];
        qs_lane_sinusoid_channel(k->p, angles[i], t_whole, t_fraction, 1, value);
        k->gamma[0][angles[i]] = value[0];
    }
    for (order = 0; order < n_orders; ++order) {
        qs_lane_to_frame(k, k->gamma[order][0], k->gamma[order][1], horizontal);
        k->gamma[order][0] = horizontal[0];
        k->gamma[order][1] = horizontal[1];
    }
}

/* The tick's frame, tracking errors, reference derivatives and known disturbances (gamma_orders
 * of them; and l_g = Gamma(t) for an NTSMC that reads it). euler_trig: sin, cos of the measured
 * theta and phi (k->trig's order) where the caller has them (the batch kernel: the plant's own,
 * when the tick measures its state), else NULL. */
QS_LANE_STEP void qs_lane_tick_init(qs_lane_tick *k, const qs_lane_law_params *p,
                                    const qs_lane_measurement *m, const qs_lane *euler_trig,
                                    const qs_lane_setpoint *sp, qs_real t_whole,
                                    qs_real t_fraction, int frame, int gamma_orders)
{
    const qs_lane *ref[3] = {sp->acceleration, sp->jerk, sp->snap};
    int i;
    k->p = p;
    k->m = m;
    k->sp = sp;
    if (euler_trig) {
        for (i = 0; i < 4; ++i)
            k->trig[i] = euler_trig[i];
    } else {
        qs_lane_sincos(m->euler[0], &k->trig[0], &k->trig[1]);
        qs_lane_sincos(m->euler[1], &k->trig[2], &k->trig[3]);
    }
    k->rotated = frame == QS_FRAME_YAW;
    if (k->rotated)
        qs_lane_sincos(m->euler[2], &k->sin_psi, &k->cos_psi);
    else
        k->cos_psi = qs_lane_splat(1), k->sin_psi = qs_lane_splat(0);
    qs_lane_to_frame(k, m->position[0], m->position[1], k->position);
    if (k->rotated)
        qs_lane_to_frame(k, m->position[0] - sp->position[0], m->position[1] - sp->position[1],
                         k->error);
    else
        for (i = 0; i < 2; ++i)
            k->error[i] = m->position[i] - sp->position[i];
    qs_lane_to_frame(k, m->velocity[0] - sp->velocity[0], m->velocity[1] - sp->velocity[1],
                     k->velocity_error);
    for (i = 0; i < 3; ++i)
        qs_lane_to_frame(k, ref[i][0], ref[i][1], k->reference[i]);
    qs_lane_known_disturbances(k, t_whole, t_fraction, gamma_orders);
    for (i = 0; i < 6; ++i)
        k->lg_gamma[i] = qs_lane_splat(0);
    if (p->kind == QS_CONTROLLER_NTSMC && p->ntsmc.lg_mode == QS_LG_DISTURBANCE) {
        static const int channels[4] = {QS_X, QS_Y, QS_THETA, QS_PHI};
        qs_lane value[3];
        for (i = 0; i < 4; ++i) {
            qs_lane_sinusoid_channel(p, channels[i], t_whole, t_fraction, 1, value);
            k->lg_gamma[channels[i]] = value[0];
        }
    }
    for (i = 0; i < 3; ++i)
        k->measured[i] = k->estimate[i] = k->estimate_rate[i] = qs_lane_splat(0);
}

/* eq. (20) with a vertical acceleration z_ddot known otherwise than as the nominal r (measured,
 * or r plus an observer's disturbance estimate), and a correction to the nominal z^(3) = r_dot:
 *   r_dot  = z_d^(3) - k_z1 (z_ddot - z_d_ddot) - k_z2 (z_dot - z_d_dot)
 *   r_ddot = z_d^(4) - k_z1 (r_dot + jerk_correction - z_d^(3)) - k_z2 (z_ddot - z_d_ddot).
 * r_derivatives[0] (r) is read only through z_ddot; [1] and [2] are written. */
static inline void qs_lane_altitude_rates(const qs_lane_altitude_params *a,
                                          const qs_lane_setpoint *sp, qs_lane z_dot,
                                          qs_lane z_ddot, qs_lane jerk_correction,
                                          qs_lane r_derivatives[3])
{
    const qs_lane accel_error = z_ddot - sp->acceleration[2];
    const qs_lane r_dot = sp->jerk[2] - a->k_z1 * accel_error - a->k_z2 * (z_dot - sp->velocity[2]);
    r_derivatives[1] = r_dot;
    r_derivatives[2] = sp->snap[2] - a->k_z1 * (r_dot + jerk_correction - sp->jerk[2])
                       - a->k_z2 * accel_error;
}

/* eq. (3) with the two gains of Table 1, for a reference z_d(t), and eq. (20) in its consistent
 * form (docs/paper-notes.md): with the nominal z_ddot = r (eq. 5c) and the reference's jerk and
 * snap,
 *   r      = z_d_ddot - k_z1 (z_dot - z_d_dot) - k_z2 (z - z_d)
 *   r_dot  = z_d^(3) - k_z1 (r - z_d_ddot) - k_z2 (z_dot - z_d_dot)
 *   r_ddot = z_d^(4) - k_z1 (r_dot - z_d^(3)) - k_z2 (r - z_d_ddot).
 * For a constant set-point these are r = -k_z1 z_dot - k_z2 (z - z_d), r_dot = -k_z1 r - k_z2 z_dot,
 * r_ddot = -k_z1 r_dot - k_z2 r, operation for operation (the reference's terms are zeros). */
static inline void qs_lane_altitude_law(const qs_lane_altitude_params *a,
                                        const qs_lane_setpoint *sp, qs_lane z, qs_lane z_dot,
                                        qs_lane r_derivatives[3])
{
    r_derivatives[0] = sp->acceleration[2] - a->k_z1 * (z_dot - sp->velocity[2])
                       - a->k_z2 * (z - sp->position[2]);
    qs_lane_altitude_rates(a, sp, z_dot, r_derivatives[0], qs_lane_splat(0), r_derivatives);
}

/* eq. (4) for a reference psi_d(t), on s = e_psi_dot + beta_psi e_psi with
 * e_psi = psi - psi_d wrapped to (-pi, pi] (a path through +-pi turns the short way) and
 * e_psi_dot = psi_dot - psi_d_dot. Corrected: tau = psi_d_ddot - beta e_psi_dot - k_psi sw(s),
 * which gives s_dot = -k_psi sw(s) + Gamma_psi; printed (literal): tau = psi_d_ddot + e_psi_dot
 * - k_psi sw(s) (eq. 4 prints +psi_dot). sw is sgn as printed, or the chattering remedy. */
static inline qs_lane qs_lane_yaw_torque(const qs_lane_yaw_params *y, const qs_lane_setpoint *sp,
                                         qs_lane psi, qs_lane psi_dot, qs_lane *surface)
{
    const qs_lane rate_error = psi_dot - sp->yaw_rate;
    const qs_lane s = rate_error + y->beta_psi * qs_lane_wrap_pi(psi - sp->yaw);
    const qs_lane damping = y->literal ? rate_error : -y->beta_psi * rate_error;
    *surface = s;
    return damping - y->k_psi * qs_lane_switch(&y->switching, s) + sp->yaw_acceleration;
}

/* The measured acceleration: the accelerometer's specific force rotated to the world,
 * R f - g e_z (R from the measured Euler angles), its horizontal part in the design frame. The
 * FTSMC's r_dot and r_ddot then take the measured z_ddot in place of the nominal r. */
static inline void qs_lane_measured_acceleration(qs_lane_tick *k)
{
    const qs_lane *f = k->m->specific_force;
    qs_lane R[9], a[3];
    qs_lane_rotation_from_euler(k->m->euler, R);
    qs_lane_mat3_vec(R, f, a);   /* R f */
    qs_lane_to_frame(k, a[0], a[1], k->measured);
    k->measured[2] = a[2] - k->p->model.g;
    qs_lane_altitude_rates(&k->p->altitude, k->sp, k->m->velocity[2], k->measured[2],
                           qs_lane_splat(0), k->r);
}

/* eq. (26)/(41): s_dot = -k1 sw(s) - k2 |s|^alpha sgn s - k3 |s|^gamma sgn s - k4 (s or y), with
 * sw = sgn as printed or the channel's chattering remedy (the |s|^alpha, |s|^gamma terms are
 * continuous and keep their sgn). */
static inline qs_lane qs_lane_ftsmc_reaching_law(const qs_lane_ftsmc_channel *c, qs_lane s,
                                                 qs_lane k4_argument)
{
    return -c->k1 * qs_lane_switch(&c->switching, s) - c->k2 * qs_lane_sig(s, c->alpha)
           - c->k3 * qs_lane_sig(s, c->gamma) - c->k4 * k4_argument;
}

/* One FTSMC channel at one tick, written for y/roll (axis QS_Y); x/pitch (QS_X) is the same with
 * sign = -1 (eq. 1) and theta. With the tracking error eps = y - y_d and the reference's
 * derivatives y_d^(i):
 *   a      = sign (g+r) tan(phi)                          nominal y_ddot, eq. (5b)
 *   nu     = eps_dot + k eps                              eq. (10)
 *   E      = (a - y_d_ddot) + nu + k eps_dot  (= nu_dot + nu)            eq. (17)
 *   E_dot  = (a_dot - y_d^(3)) + (1 + k)(a - y_d_ddot) + k eps_dot      eq. (18)
 *   E_ddot = b tau + (F - y_d^(4)) + (1 + k)(a_dot - y_d^(3)) + k (a - y_d_ddot)   eq. (19)
 *   s      = E_dot + beta E                               eq. (23)
 *   tau    = (reaching law - beta E_dot - [E_ddot - b tau]) / b          eq. (28)
 * with a_dot = sign (r_dot tan(phi) + (g+r) sec^2(phi) phi_dot) (y^(3), eq. 21),
 * F = sign (r_ddot tan(phi) + 2 r_dot sec^2(phi) phi_dot + 2 (g+r) sec^2(phi) tan(phi) phi_dot^2)
 * and b = sign (g+r) sec^2(phi). For a constant set-point the y_d^(i) are zeros and this is the
 * set-point law operation for operation. Where the acceleration is measured or observed, a is
 * replaced by the measurement, or has the observer's d_hat added, in E, E_dot and E_ddot, and the
 * observer's estimate of the disturbance's rate is added to a_dot; otherwise a_dot and F stay the
 * model's (the disturbance is taken as slow). The printed pitch form is eq. (42) as printed:
 * cos^2(phi) and -e_dot_x. The desired angle of eq. (16), a diagnostic, only when want_angle_d. */
QS_LANE_STEP void qs_lane_ftsmc_channel_update(const qs_lane_tick *k, int axis,
                                               int want_angle_d, qs_lane_ftsmc_outputs *out)
{
    const qs_lane_law_params *p = k->p;
    const int is_y = axis == QS_Y;
    const int angle_index = is_y ? QS_PHI : QS_THETA;
    const qs_lane_ftsmc_channel *c = is_y ? &p->ftsmc.y : &p->ftsmc.x;
    const int printed_pitch = !is_y && p->ftsmc.pitch_printed_form;
    const qs_real sign = (is_y || p->ftsmc.x_sign_printed) ? 1 : -1;
    const qs_lane sin_a = is_y ? k->trig[2] : k->trig[0];
    const qs_lane cos_a = is_y ? k->trig[3] : k->trig[1];
    const qs_lane tan_a = sin_a / cos_a;
    const qs_lane sec2 = 1 / (cos_a * cos_a);
    const qs_lane rate = k->m->euler_rate[angle_index - QS_THETA];
    const qs_lane gr = p->model.g + k->r[0];
    const qs_lane r_dot = k->r[1], r_ddot = k->r[2];
    const qs_lane kk = c->k;
    const qs_lane ev = k->velocity_error[axis];
    qs_lane accel = sign * gr * tan_a;
    qs_lane jerk = sign * (r_dot * tan_a + gr * sec2 * rate);
    qs_lane snap_free = sign * (r_ddot * tan_a + 2 * r_dot * sec2 * rate
                                + 2 * gr * sec2 * tan_a * rate * rate);
    qs_lane b = sign * gr * sec2;
    qs_lane beta_damping = c->beta;
    qs_lane nu, e, e_dot, s, e_ddot_free, reaching, accel_error, jerk_error;

    switch (p->ftsmc.disturbance_model) {
    case QS_DISTURBANCE_FEEDFORWARD: /* exact: y_ddot = a + Gamma, y_dddd gains b Gamma_phi */
        accel += k->gamma[0][axis];
        jerk += k->gamma[1][axis];
        snap_free += k->gamma[2][axis] + b * k->gamma[0][angle_index];
        break;
    case QS_DISTURBANCE_PRINTED: /* eqs. (17)-(19) and the bracket of (28) as printed */
        accel += k->gamma[0][axis];
        jerk += k->gamma[1][axis];
        snap_free += k->gamma[2][axis] + k->gamma[0][angle_index];
        break;
    default:
        break;
    }
    out->nominal_acceleration = accel;
    if (p->ftsmc.acceleration == QS_ACCELERATION_MEASURED)
        accel = k->measured[axis];
    else if (p->ftsmc.acceleration == QS_ACCELERATION_OBSERVER) {
        accel += k->estimate[axis];
        jerk += k->estimate_rate[axis];
    }
    if (printed_pitch) {
        const qs_lane cos_o = k->trig[3];
        b = sign * gr / (cos_o * cos_o);
        beta_damping = qs_lane_splat(1);
    }
    accel_error = accel - k->reference[0][axis];
    jerk_error = jerk - k->reference[1][axis];
    nu = ev + kk * k->error[axis];
    e = accel_error + nu + kk * ev;
    e_dot = jerk_error + (1 + kk) * accel_error + kk * ev;
    s = e_dot + c->beta * e;
    e_ddot_free = (snap_free - k->reference[2][axis]) + (1 + kk) * jerk_error + kk * accel_error;
    reaching = qs_lane_ftsmc_reaching_law(c, s, p->ftsmc.k4_on_position ? k->position[axis] : s);
    out->torque = (reaching - beta_damping * e_dot - e_ddot_free) / b;
    out->surface = s;
    out->error = e;
    out->error_dot = e_dot;
    out->error_ddot_free = e_ddot_free;
    out->torque_gain = b;
    out->angle_d = qs_lane_splat(0);
    if (want_angle_d)   /* eq. (16) */
        out->angle_d = qs_lane_atan((-nu - kk * ev + k->reference[0][axis]) / (sign * gr));
}

/* eqs. (44), (46): for e_ddot = f + b v + disturbance, the law
 *   v = -(1/b) (f + beta (q/p) sig^(2-p/q)(e_dot) + (l_g + eta) sgn(s)),
 *   s = e + sig^(p/q)(e_dot) / beta.
 * This returns the bracket beta (q/p) sig^(2-p/q)(e_dot) + (l_g + eta) sw(s) without f and b,
 * sw = sgn as printed, or the loop's chattering remedy sat(s / phi) or tanh(s / phi).
 * Powers are sign-preserving; p/q = 5/3 takes one cube root for both. */
static inline qs_lane qs_lane_ntsmc_virtual_input(const qs_lane_ntsmc_loop *loop, qs_lane e,
                                                  qs_lane e_dot, qs_lane l_g, qs_lane *surface)
{
    const qs_lane ratio = loop->p / loop->q;
    const qs_lane magnitude = qs_lane_abs(e_dot);
    const qs_lane_mask thirds = qs_lane_abs(ratio - QS_R(5.0) / 3) < QS_R(1e-12);
    const qs_lane zero = qs_lane_splat(0);
    qs_lane power = zero, complement = zero, s;
    if (qs_lane_any(thirds)) {
        const qs_lane c = qs_lane_cbrt(magnitude);
        power = magnitude * c * c;
        complement = c;
    }
    if (qs_lane_any(qs_lane_mask_not(thirds))) {
        power = qs_lane_select(thirds, power, qs_lane_pow_nonneg(magnitude, ratio));
        complement = qs_lane_select(thirds, complement, qs_lane_pow_nonneg(magnitude, 2 - ratio));
    }
    power = qs_lane_select(e_dot == 0, zero, qs_lane_select(e_dot < 0, -power, power));
    complement = qs_lane_select(e_dot == 0, zero,
                                qs_lane_select(e_dot < 0, -complement, complement));
    s = e + power / loop->beta;
    *surface = s;
    return loop->beta * (loop->q / loop->p) * complement
           + (l_g + loop->eta) * qs_lane_switch(&loop->switching, s);
}

/* l_g of an NTSMC loop: its bound, or the channel's disturbance at t (literal Table 1). */
static inline qs_lane qs_lane_ntsmc_lg(const qs_lane_tick *k, const qs_lane_ntsmc_loop *loop,
                                       int channel)
{
    return k->p->ntsmc.lg_mode == QS_LG_DISTURBANCE ? k->lg_gamma[channel] : loop->l_g;
}

/* One NTSMC horizontal channel: outer loop eq. (51) on e = p_d - p (Feng's sign) under the
 * small-angle model p_ddot ~ sign g angle with the reference's acceleration as feed-forward,
 *   p_ddot wanted = p_d_ddot + beta (q/p) sig^(2-p/q)(e_dot) + (l_g + eta) sw(s) - Gamma,
 * then the inner loop eq. (56) on e_angle = angle_c - angle. Between them, where its bandwidth
 * omega > 0, the critically damped command filter c_ddot = w^2 (command - c) - 2 w c_dot gives
 * the inner loop the command, its rate and its acceleration, then advances exactly over dt with
 * the command held (with d = c - command: d(t) = (d0 + (d0_dot + w d0) t) exp(-w t)). */
static inline qs_lane qs_lane_ntsmc_channel(const qs_lane_tick *k, qs_lane_law_memory *memory,
                                            qs_real dt, int axis, qs_lane diag[12])
{
    const qs_lane_law_params *p = k->p;
    const int is_y = axis == QS_Y;
    const qs_lane_ntsmc_loop *outer = is_y ? &p->ntsmc.y : &p->ntsmc.x;
    const qs_lane_ntsmc_loop *inner = is_y ? &p->ntsmc.phi : &p->ntsmc.theta;
    const int angle_index = is_y ? QS_PHI : QS_THETA;
    const int angle = angle_index - QS_THETA;     /* index into euler[] */
    const qs_real sign = is_y ? 1 : -1;           /* y_ddot ~ +g phi, x_ddot ~ -g theta */
    const qs_lane_measurement *m = k->m;
    qs_lane *filter = is_y ? memory->phi_filter : memory->theta_filter;
    const qs_lane e = -k->error[axis];
    const qs_lane e_dot = -k->velocity_error[axis];
    const qs_lane omega = p->ntsmc.command_filter_omega;
    const qs_lane_mask filtered = omega > 0;
    qs_lane command[3], s_outer, s_inner, bracket, accel_d, angle_d, torque;

    bracket = qs_lane_ntsmc_virtual_input(outer, e, e_dot, qs_lane_ntsmc_lg(k, outer, axis),
                                          &s_outer);
    accel_d = bracket - k->gamma[0][axis] + k->reference[0][axis];
    angle_d = accel_d / (sign * p->model.g);
    command[0] = angle_d;
    command[1] = command[2] = qs_lane_splat(0);
    if (qs_lane_any(filtered)) {
        const qs_lane_mask stale = filtered & ((memory->filter_omega != omega)
                                               | (memory->filter_dt != dt));
        const qs_lane start = memory->initialised ? filter[0]
                                                  : qs_lane_select(filtered, angle_d, filter[0]);
        const qs_lane d0 = start - angle_d;
        const qs_lane v0 = filter[1];
        qs_lane bb;
        if (qs_lane_any(stale)) {
            memory->filter_decay = qs_lane_select(stale, qs_lane_exp(-omega * dt),
                                                  memory->filter_decay);
            memory->filter_omega = qs_lane_select(stale, omega, memory->filter_omega);
            memory->filter_dt = qs_lane_select(stale, qs_lane_splat(dt), memory->filter_dt);
        }
        bb = v0 + omega * d0;
        command[0] = qs_lane_select(filtered, start, command[0]);
        command[1] = qs_lane_select(filtered, v0, command[1]);
        command[2] = qs_lane_select(filtered, -omega * omega * d0 - 2 * omega * v0, command[2]);
        filter[0] = qs_lane_select(filtered, angle_d + (d0 + bb * dt) * memory->filter_decay,
                                   filter[0]);
        filter[1] = qs_lane_select(filtered, (bb - omega * (d0 + bb * dt)) * memory->filter_decay,
                                   filter[1]);
    }
    bracket = qs_lane_ntsmc_virtual_input(inner, command[0] - m->euler[angle],
                                          command[1] - m->euler_rate[angle],
                                          qs_lane_ntsmc_lg(k, inner, angle_index), &s_inner);
    torque = command[2] + bracket - k->gamma[0][angle_index];
    diag[is_y ? QS_DIAG_S_Y : QS_DIAG_S_X] = s_outer;
    diag[is_y ? QS_DIAG_S_PHI : QS_DIAG_S_THETA] = s_inner;
    diag[is_y ? QS_DIAG_E_Y : QS_DIAG_E_X] = -e;
    diag[is_y ? QS_DIAG_PHI_D : QS_DIAG_THETA_D] = angle_d;
    return torque;
}

/* One step of the FTSMC's observer x' = Phi x + (Psi e1) a + (Psi L) v over its exact
 * discretisation `coefficients` (Phi row-major, Psi e1, Psi L: qs_ftsmc_observer_coefficients). */
static inline void qs_lane_observer_update(const qs_lane coefficients[15], qs_lane state[3],
                                           qs_lane acceleration, qs_lane velocity)
{
    const qs_lane *c = coefficients;
    qs_lane next[3];
    int i;
    for (i = 0; i < 3; ++i)
        next[i] = c[3 * i] * state[0] + c[3 * i + 1] * state[1] + c[3 * i + 2] * state[2]
                  + c[9 + i] * acceleration + c[12 + i] * velocity;
    for (i = 0; i < 3; ++i)
        state[i] = next[i];
}

/* The FTSMC's observer before the channels: (re)start it (v_hat = v, no disturbance), its
 * coefficients for the lanes whose bandwidth or step changed, hand the channels its estimates of
 * the disturbance and of its rate, and give r_dot and r_ddot the observed z_ddot = r + d_hat_z and
 * z^(3) = r_dot + delta_hat_z. */
static inline void qs_lane_observer_estimate(qs_lane_tick *k, qs_lane_law_memory *memory,
                                             qs_real dt)
{
    const qs_lane omega = k->p->ftsmc.observer_bandwidth;
    const qs_lane_mask stale = (memory->observer_omega != omega) | (memory->observer_dt != dt);
    int i, lane;
    if (!memory->initialised)
        for (i = 0; i < 3; ++i) {
            memory->observer[i][0] = k->m->velocity[i];
            memory->observer[i][1] = memory->observer[i][2] = qs_lane_splat(0);
        }
    if (qs_lane_any(stale))
        for (lane = 0; lane < QS_W; ++lane) {
            qs_real c[15];
            if (!qs_lane_mask_get(stale, lane))
                continue;
            qs_ftsmc_observer_coefficients(qs_lane_get(omega, lane), dt, c);
            for (i = 0; i < 15; ++i)
                qs_lane_set(&memory->observer_step[i], lane, c[i]);
            qs_lane_set(&memory->observer_omega, lane, qs_lane_get(omega, lane));
            qs_lane_set(&memory->observer_dt, lane, dt);
        }
    qs_lane_to_frame(k, memory->observer[0][1], memory->observer[1][1], k->estimate);
    qs_lane_to_frame(k, memory->observer[0][2], memory->observer[1][2], k->estimate_rate);
    k->estimate[2] = memory->observer[2][1];
    k->estimate_rate[2] = memory->observer[2][2];
    qs_lane_altitude_rates(&k->p->altitude, k->sp, k->m->velocity[2],
                           k->r[0] + memory->observer[2][1], memory->observer[2][2], k->r);
}

/* ... and after them: advance it over the tick with the nominal acceleration in the world
 * (horizontal: the channels' model; vertical: r, eq. 5c). */
static inline void qs_lane_observer_advance(const qs_lane_tick *k, qs_lane_law_memory *memory,
                                            const qs_lane nominal[2], qs_lane r)
{
    qs_lane world[2];
    int i;
    qs_lane_to_world(k, nominal, world);
    for (i = 0; i < 3; ++i)
        qs_lane_observer_update(memory->observer_step, memory->observer[i],
                                i < 2 ? world[i] : r, k->m->velocity[i]);
}

/* How many derivatives of the known disturbances a law reads (0: none). */
static inline int qs_lane_gamma_orders(const qs_lane_law_params *p)
{
    if (p->kind == QS_CONTROLLER_NTSMC)
        return p->ntsmc.disturbance_model == QS_DISTURBANCE_FEEDFORWARD ? 1 : 0;
    return p->ftsmc.disturbance_model == QS_DISTURBANCE_UNKNOWN ? 0 : 3;
}

/* What both of the paper's laws share at a tick, for measurements inside the laws' domain
 * |theta|, |phi| < pi/2 (qs_controller_update_split checks it): the frame, errors and known
 * disturbances (qs_lane_tick_init), the thrust of eq. (2) with the altitude law (3), the yaw
 * torque of eq. (4), the diagnostics zeroed then r, r_dot, r_ddot and s_psi, and the status lane
 * by lane: QS_OK, or QS_DOMAIN_THRUST where g + r <= 0, which eq. (2) cannot hold. Returns 0 when
 * every lane is there (the horizontal torques are then 0 and the channels are not to run). */
typedef struct {
    qs_lane_mask no_thrust;
    int some_fail;
    qs_lane early[12];   /* the diagnostics before the channels, where some lane fails */
} qs_lane_thrust_domain;

static inline int qs_lane_paper_prefix(qs_lane_tick *k, const qs_lane_law_params *p,
                                       qs_real t_whole, qs_real t_fraction,
                                       const qs_lane_measurement *m, const qs_lane *euler_trig,
                                       const qs_lane_setpoint *sp, int frame,
                                       qs_lane_command *command, qs_lane diag[12],
                                       int status[QS_W], qs_lane_thrust_domain *domain)
{
    const qs_lane zero = qs_lane_splat(0);
    unsigned no_thrust;
    int i, lane;
    command->kind = QS_COMMAND_EULER;
    for (i = 0; i < 12; ++i)
        diag[i] = zero;
    qs_lane_tick_init(k, p, m, euler_trig, sp, t_whole, t_fraction, frame,
                      qs_lane_gamma_orders(p));
    qs_lane_altitude_law(&p->altitude, sp, m->position[2], m->velocity[2], k->r);
    diag[QS_DIAG_R] = k->r[0];
    diag[QS_DIAG_R_DOT] = k->r[1];
    diag[QS_DIAG_R_DDOT] = k->r[2];
    command->thrust = p->model.mass * (p->model.g + k->r[0]) / (k->trig[1] * k->trig[3]);
    command->torque[2] = qs_lane_yaw_torque(&p->yaw, sp, m->euler[2], m->euler_rate[2],
                                            &diag[QS_DIAG_S_PSI]);
    domain->no_thrust = p->model.g + k->r[0] <= 0;
    no_thrust = qs_lane_mask_bits(domain->no_thrust);
    for (lane = 0; lane < QS_W; ++lane)
        status[lane] = no_thrust >> lane & 1 ? QS_DOMAIN_THRUST : QS_OK;
    if (!qs_lane_any(qs_lane_mask_not(domain->no_thrust))) {
        command->torque[0] = command->torque[1] = zero;
        return 0;
    }
    domain->some_fail = qs_lane_any(domain->no_thrust);
    if (domain->some_fail)
        for (i = 0; i < 12; ++i)
            domain->early[i] = diag[i];
    return 1;
}

/* ... and after the channels: zero torques and the early diagnostics where g + r <= 0. */
static inline void qs_lane_paper_suffix(const qs_lane_thrust_domain *domain,
                                        qs_lane_command *command, qs_lane diag[12])
{
    int i;
    if (!domain->some_fail)
        return;
    for (i = 0; i < 2; ++i)
        command->torque[i] = qs_lane_select(domain->no_thrust, qs_lane_splat(0),
                                            command->torque[i]);
    for (i = 0; i < 12; ++i)
        diag[i] = qs_lane_select(domain->no_thrust, domain->early[i], diag[i]);
}

/* The paper's FTSMC controller: altitude, yaw and the FTSMC on both horizontal channels, with the
 * nominal, measured or observed acceleration; the desired angles of eq. (16) only when
 * want_diag; euler_trig as qs_lane_tick_init's. Returns the lanes outside the thrust's domain
 * (status QS_DOMAIN_THRUST) as bits. */
static inline unsigned qs_lane_ftsmc_update(const qs_lane_law_params *p, qs_lane_law_memory *memory,
                                            qs_real t_whole, qs_real t_fraction, qs_real dt,
                                            const qs_lane_measurement *m,
                                            const qs_lane *euler_trig,
                                            const qs_lane_setpoint *sp, int want_diag,
                                            qs_lane_command *command, qs_lane diag[12],
                                            int status[QS_W])
{
    qs_lane_tick k;
    qs_lane_thrust_domain domain;
    qs_lane_ftsmc_outputs out;
    qs_lane nominal[2];
    if (!qs_lane_paper_prefix(&k, p, t_whole, t_fraction, m, euler_trig, sp, p->ftsmc.frame,
                              command, diag, status, &domain))
        return qs_lane_mask_bits(domain.no_thrust);
    if (p->ftsmc.acceleration == QS_ACCELERATION_MEASURED)
        qs_lane_measured_acceleration(&k);
    else if (p->ftsmc.acceleration == QS_ACCELERATION_OBSERVER)
        qs_lane_observer_estimate(&k, memory, dt);
    qs_lane_ftsmc_channel_update(&k, QS_Y, want_diag, &out);
    command->torque[1] = out.torque;
    nominal[1] = out.nominal_acceleration;
    diag[QS_DIAG_S_Y] = out.surface;
    diag[QS_DIAG_E_Y] = out.error;
    diag[QS_DIAG_PHI_D] = out.angle_d;
    qs_lane_ftsmc_channel_update(&k, QS_X, want_diag, &out);
    command->torque[0] = out.torque;
    nominal[0] = out.nominal_acceleration;
    diag[QS_DIAG_S_X] = out.surface;
    diag[QS_DIAG_E_X] = out.error;
    diag[QS_DIAG_THETA_D] = out.angle_d;
    if (p->ftsmc.acceleration == QS_ACCELERATION_OBSERVER)
        qs_lane_observer_advance(&k, memory, nominal, k.r[0]);
    diag[QS_DIAG_R_DOT] = k.r[1];   /* as the FTSMC used them */
    diag[QS_DIAG_R_DDOT] = k.r[2];
    memory->initialised = 1;
    qs_lane_paper_suffix(&domain, command, diag);
    return qs_lane_mask_bits(domain.no_thrust);
}

/* The paper's NTSMC controller: altitude, yaw and the NTSMC cascade on both horizontal channels.
 * Returns the lanes outside the thrust's domain as bits (qs_lane_ftsmc_update, and its
 * euler_trig). */
static inline unsigned qs_lane_ntsmc_update(const qs_lane_law_params *p, qs_lane_law_memory *memory,
                                            qs_real t_whole, qs_real t_fraction, qs_real dt,
                                            const qs_lane_measurement *m,
                                            const qs_lane *euler_trig,
                                            const qs_lane_setpoint *sp, qs_lane_command *command,
                                            qs_lane diag[12], int status[QS_W])
{
    qs_lane_tick k;
    qs_lane_thrust_domain domain;
    if (!qs_lane_paper_prefix(&k, p, t_whole, t_fraction, m, euler_trig, sp, p->ntsmc.frame,
                              command, diag, status, &domain))
        return qs_lane_mask_bits(domain.no_thrust);
    command->torque[1] = qs_lane_ntsmc_channel(&k, memory, dt, QS_Y, diag);
    command->torque[0] = qs_lane_ntsmc_channel(&k, memory, dt, QS_X, diag);
    memory->initialised = 1;
    qs_lane_paper_suffix(&domain, command, diag);
    return qs_lane_mask_bits(domain.no_thrust);
}

#endif /* QUADSMC_PAPER_LAWS_LANE_H */
