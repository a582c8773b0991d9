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
#include "lane_sincos.h"

/* --- what the laws read, one lane per flight (the scalar structs' fields of the same names) --- */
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
    int kind;
    struct { qs_lane mass, g; } model;
    struct { qs_lane k_z1, k_z2; } altitude;
    struct {
        qs_lane k_psi, beta_psi;
        int literal;
        qs_lane_switch_params switching;
    } yaw;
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
    qs_lane position[3], velocity[3], euler[3], euler_rate[3], specific_force[3];
} qs_lane_measurement;

typedef struct {
    qs_lane position[3], velocity[3], acceleration[3], jerk[3], snap[3];
    qs_lane yaw, yaw_rate, yaw_acceleration;
} qs_lane_setpoint;

typedef struct {
    qs_lane thrust, torque[3];   /* Euler-angle accelerations: the paper's laws' command */
} qs_lane_command;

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

/* --- elementary operations lane by lane (internal.h's scalar ones) --- */

/* f applied to each lane: the scalar function's own bits */
#define QS_LANE_MAP1(f, x, out)                                                                  \
    do {                                                                                         \
        int qs_map_k_;                                                                           \
        for (qs_map_k_ = 0; qs_map_k_ < QS_W; ++qs_map_k_)                                       \
            qs_lane_set(&(out), qs_map_k_, f(qs_lane_get((x), qs_map_k_)));                     \
    } while (0)

static inline qs_lane qs_lane_cbrt(qs_lane x) { qs_lane y = x; QS_LANE_MAP1(QS_CBRT, x, y); return y; }
static inline qs_lane qs_lane_tanh(qs_lane x) { qs_lane y = x; QS_LANE_MAP1(QS_TANH, x, y); return y; }
static inline qs_lane qs_lane_atan(qs_lane x) { qs_lane y = x; QS_LANE_MAP1(QS_ATAN, x, y); return y; }
static inline qs_lane qs_lane_exp(qs_lane x) { qs_lane y = x; QS_LANE_MAP1(QS_EXP, x, y); return y; }

static inline qs_lane qs_lane_sgn(qs_lane v)   /* qs_sgn: (v > 0) - (v < 0), 0 for NaN */
{
    return qs_lane_select(v > 0, qs_lane_splat(1),
                          qs_lane_select(v < 0, qs_lane_splat(-1), qs_lane_splat(0)));
}

static inline qs_lane qs_lane_sat(qs_lane v)   /* qs_sat */
{
    return qs_lane_select(v > 1, qs_lane_splat(1),
                          qs_lane_select(v < -1, qs_lane_splat(-1), v));
}

/* qs_pow_nonneg: the exponents of Table 1 by the square root when every lane has the same one;
 * otherwise the scalar function lane by lane */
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

/* qs_sig: |v|^a sgn v, sgn v at a = 0, 0 at v = 0 */
static inline qs_lane qs_lane_sig(qs_lane v, qs_lane a)
{
    const qs_lane sign = qs_lane_sgn(v);
    const qs_lane power = qs_lane_pow_nonneg(qs_lane_abs(v), a) * sign;
    return qs_lane_select(v == 0, qs_lane_splat(0), qs_lane_select(a == 0, sign, power));
}

/* qs_switch: sgn(s), sat(s / phi) or tanh(s / phi) */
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

/* qs_wrap_pi, its reduction lane by lane only where some lane is outside (-pi, pi] */
static inline qs_lane qs_lane_wrap_pi(qs_lane a)
{
    qs_lane y = a;
    if (!qs_lane_any((a > QS_PI) | (a <= -QS_PI)))
        return a;
    QS_LANE_MAP1(qs_wrap_pi, a, y);
    return y;
}

/* --- the laws --- */

/* What both horizontal channels share at one tick (paper_laws.c's paper_tick). */
typedef struct {
    const qs_lane_law_params *p;
    const qs_lane_measurement *m;
    const qs_lane_setpoint *sp;
    qs_lane trig[4];
    qs_lane r[3];
    int rotated;
    qs_lane cos_psi, sin_psi;
    qs_lane position[2], error[2], velocity_error[2];
    qs_lane reference[3][2];
    qs_lane gamma[3][6];
    qs_lane lg_gamma[6];
    qs_lane measured[3], estimate[3], estimate_rate[3];
} qs_lane_tick;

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

/* qs_sinusoid_channel (double): Gamma_i and its derivatives at t = t_whole + t_fraction */
static inline void qs_lane_sinusoid_channel(const qs_lane_law_params *p, int i, qs_real t_whole,
                                            qs_real t_fraction, int n_orders, qs_lane out[3])
{
    const qs_lane a = p->disturbance.amplitude[i], w = p->disturbance.omega[i];
    const qs_lane_mask off = a == 0;
    const qs_lane zero = qs_lane_splat(0);
    const qs_lane arg = w * t_whole + w * t_fraction + p->disturbance.phase[i];
    qs_lane s, c;
    if (!qs_lane_any(~off)) {
        int order;
        for (order = 0; order < n_orders; ++order)
            out[order] = zero;
        return;
    }
    qs_lane_sincos(arg, &s, &c);
    out[0] = qs_lane_select(off, zero, a * s);
    if (n_orders > 1)
        out[1] = qs_lane_select(off, zero, a * w * c);
    if (n_orders > 2)
        out[2] = qs_lane_select(off, zero, -a * w * w * s);
}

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

static inline void qs_lane_tick_init(qs_lane_tick *k, const qs_lane_law_params *p,
                                     const qs_lane_measurement *m, const qs_lane_setpoint *sp,
                                     qs_real t_whole, qs_real t_fraction, int frame,
                                     int gamma_orders)
{
    const qs_lane *ref[3] = {sp->acceleration, sp->jerk, sp->snap};
    int i;
    k->p = p;
    k->m = m;
    k->sp = sp;
    qs_lane_sincos(m->euler[0], &k->trig[0], &k->trig[1]);
    qs_lane_sincos(m->euler[1], &k->trig[2], &k->trig[3]);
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

/* altitude.c: eq. (3) and eq. (20) */
static inline void qs_lane_altitude_rates(const qs_lane_law_params *p, const qs_lane_setpoint *sp,
                                          qs_lane z_dot, qs_lane z_ddot, qs_lane jerk_correction,
                                          qs_lane r_derivatives[3])
{
    const qs_lane accel_error = z_ddot - sp->acceleration[2];
    const qs_lane r_dot = sp->jerk[2] - p->altitude.k_z1 * accel_error
                          - p->altitude.k_z2 * (z_dot - sp->velocity[2]);
    r_derivatives[1] = r_dot;
    r_derivatives[2] = sp->snap[2] - p->altitude.k_z1 * (r_dot + jerk_correction - sp->jerk[2])
                       - p->altitude.k_z2 * accel_error;
}

static inline void qs_lane_altitude_law(const qs_lane_law_params *p, const qs_lane_setpoint *sp,
                                        qs_lane z, qs_lane z_dot, qs_lane r_derivatives[3])
{
    r_derivatives[0] = sp->acceleration[2] - p->altitude.k_z1 * (z_dot - sp->velocity[2])
                       - p->altitude.k_z2 * (z - sp->position[2]);
    qs_lane_altitude_rates(p, sp, z_dot, r_derivatives[0], qs_lane_splat(0), r_derivatives);
}

/* altitude.c: eq. (4) */
static inline qs_lane qs_lane_yaw_torque(const qs_lane_law_params *p, const qs_lane_setpoint *sp,
                                         qs_lane psi, qs_lane psi_dot, qs_lane *surface)
{
    const qs_lane rate_error = psi_dot - sp->yaw_rate;
    const qs_lane s = rate_error + p->yaw.beta_psi * qs_lane_wrap_pi(psi - sp->yaw);
    const qs_lane damping = p->yaw.literal ? rate_error : -p->yaw.beta_psi * rate_error;
    *surface = s;
    return damping - p->yaw.k_psi * qs_lane_switch(&p->yaw.switching, s) + sp->yaw_acceleration;
}

/* paper_laws.c: the measured acceleration R f - g e_z in the design frame */
static inline void qs_lane_measured_acceleration(qs_lane_tick *k)
{
    const qs_lane *e = k->m->euler, *f = k->m->specific_force;
    qs_lane st, ct, sph, cph, sps, cps, m10, m12, R[9], a[3];
    qs_lane_sincos(e[0], &st, &ct);   /* attitude.c: qs_rotation_from_euler */
    qs_lane_sincos(e[1], &sph, &cph);
    qs_lane_sincos(e[2], &sps, &cps);
    m10 = sph * st;
    m12 = sph * ct;
    R[0] = cps * ct - sps * m10;
    R[1] = -sps * cph;
    R[2] = -cps * st - sps * m12;
    R[3] = sps * ct + cps * m10;
    R[4] = cps * cph;
    R[5] = -sps * st + cps * m12;
    R[6] = cph * st;
    R[7] = -sph;
    R[8] = cph * ct;
    a[0] = R[0] * f[0] + R[1] * f[1] + R[2] * f[2];   /* internal.h: qs_mat3_vec */
    a[1] = R[3] * f[0] + R[4] * f[1] + R[5] * f[2];
    a[2] = R[6] * f[0] + R[7] * f[1] + R[8] * f[2];
    qs_lane_to_frame(k, a[0], a[1], k->measured);
    k->measured[2] = a[2] - k->p->model.g;
    qs_lane_altitude_rates(k->p, k->sp, k->m->velocity[2], k->measured[2], qs_lane_splat(0),
                           k->r);
}

/* ftsmc.c: eq. (26)/(41) */
static inline qs_lane qs_lane_ftsmc_reaching_law(const qs_lane_ftsmc_channel *c, qs_lane s,
                                                 qs_lane k4_argument)
{
    return -c->k1 * qs_lane_switch(&c->switching, s) - c->k2 * qs_lane_sig(s, c->alpha)
           - c->k3 * qs_lane_sig(s, c->gamma) - c->k4 * k4_argument;
}

/* ftsmc.c: qs_ftsmc_channel_update for channel `axis` (QS_X or QS_Y), eqs. (10)-(28). Returns the
 * torque; surface, error, angle_d (when want_angle_d) and the nominal acceleration out. */
static inline qs_lane qs_lane_ftsmc_channel_torque(const qs_lane_tick *k, int axis, int want_angle_d,
                                            qs_lane *surface, qs_lane *error, qs_lane *angle_d,
                                            qs_lane *nominal_acceleration)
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
    case QS_DISTURBANCE_FEEDFORWARD:
        accel += k->gamma[0][axis];
        jerk += k->gamma[1][axis];
        snap_free += k->gamma[2][axis] + b * k->gamma[0][angle_index];
        break;
    case QS_DISTURBANCE_PRINTED:
        accel += k->gamma[0][axis];
        jerk += k->gamma[1][axis];
        snap_free += k->gamma[2][axis] + k->gamma[0][angle_index];
        break;
    default:
        break;
    }
    *nominal_acceleration = accel;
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
    *surface = s;
    *error = e;
    *angle_d = qs_lane_splat(0);
    if (want_angle_d)
        *angle_d = qs_lane_atan((-nu - kk * ev + k->reference[0][axis]) / (sign * gr));
    return (reaching - beta_damping * e_dot - e_ddot_free) / b;
}

/* ntsmc.c: eqs. (44), (46), the bracket of the law */
static inline qs_lane qs_lane_ntsmc_virtual_input(const qs_lane_ntsmc_loop *loop, qs_lane e,
                                                  qs_lane e_dot, qs_lane l_g, qs_lane *surface)
{
    const qs_lane ratio = loop->p / loop->q;
    const qs_lane magnitude = qs_lane_abs(e_dot);
    const qs_lane_mask thirds = qs_lane_abs(ratio - QS_R(5.0) / 3) < QS_R(1e-12);
    const qs_lane zero = qs_lane_splat(0);
    qs_lane power = zero, complement = zero, s;
    if (qs_lane_any(thirds)) {   /* one cbrt for both powers */
        const qs_lane c = qs_lane_cbrt(magnitude);
        power = magnitude * c * c;
        complement = c;
    }
    if (qs_lane_any(~thirds)) {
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

static inline qs_lane qs_lane_ntsmc_lg(const qs_lane_tick *k, const qs_lane_ntsmc_loop *loop,
                                       int channel)
{
    return k->p->ntsmc.lg_mode == QS_LG_DISTURBANCE ? k->lg_gamma[channel] : loop->l_g;
}

/* paper_laws.c: the NTSMC channel, outer loop eq. (51), command filter, inner loop eq. (56) */
static inline qs_lane qs_lane_ntsmc_channel(const qs_lane_tick *k, qs_lane_law_memory *memory,
                                            qs_real dt, int axis, qs_lane diag[12])
{
    const qs_lane_law_params *p = k->p;
    const int is_y = axis == QS_Y;
    const qs_lane_ntsmc_loop *outer = is_y ? &p->ntsmc.y : &p->ntsmc.x;
    const qs_lane_ntsmc_loop *inner = is_y ? &p->ntsmc.phi : &p->ntsmc.theta;
    const int angle_index = is_y ? QS_PHI : QS_THETA;
    const int angle = angle_index - QS_THETA;
    const qs_real sign = is_y ? 1 : -1;
    const qs_lane g = p->model.g;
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
    angle_d = accel_d / (sign * g);
    command[0] = angle_d;
    command[1] = command[2] = qs_lane_splat(0);
    if (qs_lane_any(filtered)) {
        qs_lane start = filter[0], d0, v0, bb, next0, next1;
        const qs_lane_mask stale = filtered & ((memory->filter_omega != omega)
                                               | (memory->filter_dt != dt));
        if (!memory->initialised)
            start = qs_lane_select(filtered, angle_d, filter[0]);
        if (qs_lane_any(stale)) {
            memory->filter_decay = qs_lane_select(stale, qs_lane_exp(-omega * dt),
                                                  memory->filter_decay);
            memory->filter_omega = qs_lane_select(stale, omega, memory->filter_omega);
            memory->filter_dt = qs_lane_select(stale, qs_lane_splat(dt), memory->filter_dt);
        }
        /* paper_laws.c: command_filter */
        d0 = start - angle_d;
        v0 = filter[1];
        bb = v0 + omega * d0;
        command[0] = qs_lane_select(filtered, start, command[0]);
        command[1] = qs_lane_select(filtered, filter[1], command[1]);
        command[2] = qs_lane_select(filtered, -omega * omega * d0 - 2 * omega * v0, command[2]);
        next0 = angle_d + (d0 + bb * dt) * memory->filter_decay;
        next1 = (bb - omega * (d0 + bb * dt)) * memory->filter_decay;
        filter[0] = qs_lane_select(filtered, next0, filter[0]);
        filter[1] = qs_lane_select(filtered, next1, filter[1]);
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

/* paper_laws.c: observer_estimate (the observer's coefficients computed lane by lane where a
 * lane's bandwidth or step changed) and observer_advance */
static inline void qs_lane_observer_estimate(qs_lane_tick *k, qs_lane_law_memory *memory,
                                             qs_real dt)
{
    const qs_lane omega = k->p->ftsmc.observer_bandwidth;
    const qs_lane_mask stale = (memory->observer_omega != omega) | (memory->observer_dt != dt);
    int i, j, lane;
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
            for (j = 0; j < 15; ++j)
                qs_lane_set(&memory->observer_step[j], lane, c[j]);
            qs_lane_set(&memory->observer_omega, lane, qs_lane_get(omega, lane));
            qs_lane_set(&memory->observer_dt, lane, dt);
        }
    qs_lane_to_frame(k, memory->observer[0][1], memory->observer[1][1], k->estimate);
    qs_lane_to_frame(k, memory->observer[0][2], memory->observer[1][2], k->estimate_rate);
    k->estimate[2] = memory->observer[2][1];
    k->estimate_rate[2] = memory->observer[2][2];
    qs_lane_altitude_rates(k->p, k->sp, k->m->velocity[2], k->r[0] + memory->observer[2][1],
                           memory->observer[2][2], k->r);
}

static inline void qs_lane_observer_advance(const qs_lane_tick *k, qs_lane_law_memory *memory,
                                            const qs_lane nominal[2], qs_lane r)
{
    const qs_lane *c = memory->observer_step;
    qs_lane world[2];
    int i, j;
    qs_lane_to_world(k, nominal, world);
    for (i = 0; i < 3; ++i) {   /* ftsmc.c: qs_ftsmc_observer_update */
        qs_lane *state = memory->observer[i];
        const qs_lane acceleration = i < 2 ? world[i] : r;
        const qs_lane velocity = k->m->velocity[i];
        qs_lane next[3];
        for (j = 0; j < 3; ++j)
            next[j] = c[3 * j] * state[0] + c[3 * j + 1] * state[1] + c[3 * j + 2] * state[2]
                      + c[9 + j] * acceleration + c[12 + j] * velocity;
        for (j = 0; j < 3; ++j)
            state[j] = next[j];
    }
}

/* One tick of the paper's controller (qs_ftsmc_update / qs_ntsmc_update after the domain check
 * of qs_controller_update_split): the command, the diagnostics (all 12 written, as the scalar
 * laws write them) and the status lane by lane (QS_OK, or QS_DOMAIN_THRUST where g + r <= 0:
 * there the horizontal torques are 0 and the diagnostics those written before the channels). */
static inline void qs_lane_paper_update(const qs_lane_law_params *p, qs_lane_law_memory *memory,
                                        qs_real t, qs_real dt, const qs_lane_measurement *m,
                                        const qs_lane_setpoint *sp, int want_diag,
                                        qs_lane_command *command, qs_lane diag[12],
                                        int status[QS_W])
{
    const int ftsmc = p->kind == QS_CONTROLLER_FTSMC;
    const int frame = ftsmc ? p->ftsmc.frame : p->ntsmc.frame;
    const int orders = ftsmc ? (p->ftsmc.disturbance_model == QS_DISTURBANCE_UNKNOWN ? 0 : 3)
                             : (p->ntsmc.disturbance_model == QS_DISTURBANCE_FEEDFORWARD ? 1 : 0);
    const qs_lane zero = qs_lane_splat(0);
    qs_lane_tick k;
    qs_lane_mask no_thrust;
    qs_lane early[12];
    int i, lane;

    for (i = 0; i < 12; ++i)
        diag[i] = zero;
    qs_lane_tick_init(&k, p, m, sp, t, 0, frame, orders);
    qs_lane_altitude_law(p, sp, m->position[2], m->velocity[2], k.r);
    diag[QS_DIAG_R] = k.r[0];
    diag[QS_DIAG_R_DOT] = k.r[1];
    diag[QS_DIAG_R_DDOT] = k.r[2];
    command->thrust = p->model.mass * (p->model.g + k.r[0]) / (k.trig[1] * k.trig[3]);
    command->torque[2] = qs_lane_yaw_torque(p, sp, m->euler[2], m->euler_rate[2],
                                            &diag[QS_DIAG_S_PSI]);
    no_thrust = p->model.g + k.r[0] <= 0;
    for (i = 0; i < 12; ++i)
        early[i] = diag[i];
    if (ftsmc) {
        qs_lane nominal[2], angle_d;
        if (p->ftsmc.acceleration == QS_ACCELERATION_MEASURED)
            qs_lane_measured_acceleration(&k);
        else if (p->ftsmc.acceleration == QS_ACCELERATION_OBSERVER)
            qs_lane_observer_estimate(&k, memory, dt);
        command->torque[1] = qs_lane_ftsmc_channel_torque(&k, QS_Y, want_diag, &diag[QS_DIAG_S_Y],
                                                   &diag[QS_DIAG_E_Y], &angle_d, &nominal[1]);
        diag[QS_DIAG_PHI_D] = angle_d;
        command->torque[0] = qs_lane_ftsmc_channel_torque(&k, QS_X, want_diag, &diag[QS_DIAG_S_X],
                                                   &diag[QS_DIAG_E_X], &angle_d, &nominal[0]);
        diag[QS_DIAG_THETA_D] = angle_d;
        if (p->ftsmc.acceleration == QS_ACCELERATION_OBSERVER)
            qs_lane_observer_advance(&k, memory, nominal, k.r[0]);
        diag[QS_DIAG_R_DOT] = k.r[1];
        diag[QS_DIAG_R_DDOT] = k.r[2];
    } else {
        command->torque[1] = qs_lane_ntsmc_channel(&k, memory, dt, QS_Y, diag);
        command->torque[0] = qs_lane_ntsmc_channel(&k, memory, dt, QS_X, diag);
    }
    memory->initialised = 1;
    for (i = 0; i < 2; ++i)
        command->torque[i] = qs_lane_select(no_thrust, zero, command->torque[i]);
    for (i = 0; i < 12; ++i)
        diag[i] = qs_lane_select(no_thrust, early[i], diag[i]);
    for (lane = 0; lane < QS_W; ++lane)
        status[lane] = qs_lane_mask_get(no_thrust, lane) ? QS_DOMAIN_THRUST : QS_OK;
}

#endif /* QUADSMC_PAPER_LAWS_LANE_H */
