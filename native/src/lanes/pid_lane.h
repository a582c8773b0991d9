/* pid_lane.h - the PX4 multicopter cascade over lanes (lane.h), one flight per lane with its own
 * gains, vehicle model, mixer and memory: flight/pid.c's qs_pid_update and pid_attitude.c's
 * qs_pid_attitude_setpoint, qs_pid_rate_setpoint and qs_pid_rate_control are this at one lane,
 * operation for operation (native/tests/lanes checks the bits). The equations are in those files'
 * header comments, in brief:
 *   v_sp = v_d + K_pos (p_d - p),  a_sp = a_d + K_vp e_v + i_v - K_vd LPF(d/dt (v - v_d)),
 *   b = normalise(a_x, a_y, g [+ a_z]) tilted to at most tilt_max,  T = max(m (g + a_z) / b_z,
 *   T_min),  F = T b, vertical priority under T_max, anti-windup, i_v += K_vi e dt;
 *   R_d = [b1 b2 b3] from b3 = F / |F| and the yaw (bodyzToAttitude), the reduced-attitude P law
 *   rate_sp = K_att e (+ R^T e_z yaw_rate_d, clamped), the rate PID alpha = K_rp (rate_sp - w)
 *   + i_w - K_rd LPF(w_dot), and M = J alpha + w x J w.
 * Every branch of the scalar code on a flight's data is both sides computed and selected lane by
 * lane (a divisor selected before the division, a square root's argument before the root); what
 * is one for a group stays a branch: first, acceleration_decouple, anti_windup and whether there
 * are rotors (the mixer's n_rotors). The attitude error's corner case (e_z opposite e_z,d, where
 * the error is the quaternion of R^T R_d), rare, goes lane by lane through attitude.c's
 * qs_quaternion_from_rotation, as the mixer's slow path (mixer_lane.h). */
#ifndef QUADSMC_PID_LANE_H
#define QUADSMC_PID_LANE_H

#include "mixer_lane.h"
#include "se3_lane.h"   /* qs_lane_vehicle_model */

/* --- the gains and the memory: at one lane the scalar structs, at W lanes structs of the same
 *     field names whose reals are lanes (the ints are the group's options) --- */
#if QS_W == 1
typedef qs_pid_params qs_lane_pid_params;
typedef qs_pid_memory qs_lane_pid_memory;
#else
typedef struct {
    qs_lane position_p[3], velocity_p[3], velocity_i[3], velocity_d[3], velocity_i_limit[3];
    qs_lane velocity_d_cutoff_hz;
    int acceleration_decouple, anti_windup;   /* the same in every lane */
    qs_lane tilt_max, thrust_min, thrust_max, thrust_xy_margin;
    qs_lane attitude_p[3], yaw_weight, rate_max[3], rate_p[3], rate_i[3], rate_d[3],
        rate_i_limit[3];
    qs_lane rate_d_cutoff_hz;
} qs_lane_pid_params;

typedef struct {
    qs_lane velocity_integral[3], velocity_error[3], velocity_error_rate[3];
    qs_lane rate_integral[3], rate[3], angular_acceleration[3];
} qs_lane_pid_memory;
#endif

/* Lane k from the scalar gains (acceleration_decouple and anti_windup are s's: the same for every
 * lane); at one lane a copy. */
static inline void qs_lane_pid_params_put(qs_lane_pid_params *d, int k, const qs_pid_params *s)
{
#if QS_W == 1
    (void)k;
    *d = *s;
#else
    int i;
    for (i = 0; i < 3; ++i) {
        qs_lane_set(&d->position_p[i], k, s->position_p[i]);
        qs_lane_set(&d->velocity_p[i], k, s->velocity_p[i]);
        qs_lane_set(&d->velocity_i[i], k, s->velocity_i[i]);
        qs_lane_set(&d->velocity_d[i], k, s->velocity_d[i]);
        qs_lane_set(&d->velocity_i_limit[i], k, s->velocity_i_limit[i]);
        qs_lane_set(&d->attitude_p[i], k, s->attitude_p[i]);
        qs_lane_set(&d->rate_max[i], k, s->rate_max[i]);
        qs_lane_set(&d->rate_p[i], k, s->rate_p[i]);
        qs_lane_set(&d->rate_i[i], k, s->rate_i[i]);
        qs_lane_set(&d->rate_d[i], k, s->rate_d[i]);
        qs_lane_set(&d->rate_i_limit[i], k, s->rate_i_limit[i]);
    }
    qs_lane_set(&d->velocity_d_cutoff_hz, k, s->velocity_d_cutoff_hz);
    d->acceleration_decouple = s->acceleration_decouple;
    d->anti_windup = s->anti_windup;
    qs_lane_set(&d->tilt_max, k, s->tilt_max);
    qs_lane_set(&d->thrust_min, k, s->thrust_min);
    qs_lane_set(&d->thrust_max, k, s->thrust_max);
    qs_lane_set(&d->thrust_xy_margin, k, s->thrust_xy_margin);
    qs_lane_set(&d->yaw_weight, k, s->yaw_weight);
    qs_lane_set(&d->rate_d_cutoff_hz, k, s->rate_d_cutoff_hz);
#endif
}

/* Lane k of the memory from the scalar memory, and back (at one lane copies). */
static inline void qs_lane_pid_memory_put(qs_lane_pid_memory *d, int k, const qs_pid_memory *s)
{
#if QS_W == 1
    (void)k;
    *d = *s;
#else
    int i;
    for (i = 0; i < 3; ++i) {
        qs_lane_set(&d->velocity_integral[i], k, s->velocity_integral[i]);
        qs_lane_set(&d->velocity_error[i], k, s->velocity_error[i]);
        qs_lane_set(&d->velocity_error_rate[i], k, s->velocity_error_rate[i]);
        qs_lane_set(&d->rate_integral[i], k, s->rate_integral[i]);
        qs_lane_set(&d->rate[i], k, s->rate[i]);
        qs_lane_set(&d->angular_acceleration[i], k, s->angular_acceleration[i]);
    }
#endif
}

static inline void qs_lane_pid_memory_get(const qs_lane_pid_memory *m, int k, qs_pid_memory *out)
{
#if QS_W == 1
    (void)k;
    *out = *m;
#else
    int i;
    for (i = 0; i < 3; ++i) {
        out->velocity_integral[i] = qs_lane_get(m->velocity_integral[i], k);
        out->velocity_error[i] = qs_lane_get(m->velocity_error[i], k);
        out->velocity_error_rate[i] = qs_lane_get(m->velocity_error_rate[i], k);
        out->rate_integral[i] = qs_lane_get(m->rate_integral[i], k);
        out->rate[i] = qs_lane_get(m->rate[i], k);
        out->angular_acceleration[i] = qs_lane_get(m->angular_acceleration[i], k);
    }
#endif
}

/* --- the filters --- */

/* The gain a of the first-order low pass y += a (x - y) at cutoff_hz and step dt (backward
 * Euler: a = w dt / (1 + w dt), w = 2 pi cutoff_hz); 1 (no filter) for cutoff_hz <= 0. */
static inline qs_lane qs_lane_lowpass_gain(qs_lane cutoff_hz, qs_real dt)
{
    const qs_lane wdt = 2 * QS_PI * cutoff_hz * dt;
    const qs_lane_mask on = cutoff_hz > 0;
    return qs_lane_select(on, wdt / qs_lane_select(on, 1 + wdt, qs_lane_splat(1)),
                          qs_lane_splat(1));
}

/* The low-passed derivative of a signal x over one tick of dt: the stored previous value and
 * derivative advance (they start at x and 0 on the first tick, the group's). */
static inline void qs_lane_filtered_derivative(qs_lane x, qs_real dt, qs_lane gain, int first,
                                               qs_lane *previous, qs_lane *rate)
{
    if (first)
        *rate = qs_lane_splat(0);
    else
        *rate += gain * ((x - *previous) / dt - *rate);
    *previous = x;
}

/* x clamped to [-limit, limit] (x > limit ? limit : (x < -limit ? -limit : x)) */
static inline qs_lane qs_lane_pid_clamp(qs_lane x, qs_lane limit)
{
    return qs_lane_select(x > limit, limit, qs_lane_select(x < -limit, -limit, x));
}

/* --- the attitude setpoint and the attitude and rate loops (pid_attitude.c) --- */

/* R_d = [b1 b2 b3] of the thrust direction b3 and the yaw: b1 = y_C x b3 / |.| (negated when b3
 * points down), x down where b3 is horizontal along y_C, b2 = b3 x b1. */
static inline void qs_lane_pid_attitude_setpoint(const qs_lane b3[3], qs_lane yaw, qs_lane R_d[9])
{
    qs_lane y_c[3], b1[3], b2[3], norm, sy, cy;
    qs_lane_mask down, crossed;
    int i;
    qs_lane_sincos(yaw, &sy, &cy);
    y_c[0] = -sy;
    y_c[1] = cy;
    y_c[2] = qs_lane_splat(0);
    qs_lane_cross3(y_c, b3, b1);
    down = b3[2] < 0;
    for (i = 0; i < 3; ++i)
        b1[i] = qs_lane_select(down, -b1[i], b1[i]);
    norm = qs_lane_sqrt(b1[0] * b1[0] + b1[1] * b1[1] + b1[2] * b1[2]);
    crossed = norm > QS_R(1e-6);
    for (i = 0; i < 3; ++i)
        b1[i] = qs_lane_select(crossed, b1[i], qs_lane_splat(i == 2 ? -1 : 0));
    norm = qs_lane_select(crossed, norm, qs_lane_splat(1));
    for (i = 0; i < 3; ++i)
        b1[i] /= norm;
    qs_lane_cross3(b3, b1, b2);
    for (i = 0; i < 3; ++i) {
        R_d[i * 3 + 0] = b1[i];
        R_d[i * 3 + 1] = b2[i];
        R_d[i * 3 + 2] = b3[i];
    }
}

/* The reduced-attitude error e = 2 sgn(q_e,w) vec(q_e) (pid_attitude.c's attitude_error says how
 * q_e comes from R and R_d); the corner case lane by lane through qs_quaternion_from_rotation. */
static inline void qs_lane_pid_attitude_error(const qs_lane R[9], const qs_lane R_d[9],
                                              qs_lane weight, qs_lane e[3])
{
    const qs_lane e_z[3] = {R[2], R[5], R[8]};
    const qs_lane e_zd[3] = {R_d[2], R_d[5], R_d[8]};
    const qs_lane b1[3] = {R_d[0], R_d[3], R_d[6]};
    qs_lane v[3], w, norm, den, q[4], u[3], t[3], ut[3], x[3], r[3], half, cy, sy;
    qs_lane_mask unit, corner;
    int i;
    qs_lane_cross3(e_z, e_zd, v);
    w = 1 + e_z[0] * e_zd[0] + e_z[1] * e_zd[1] + e_z[2] * e_zd[2];
    norm = qs_lane_sqrt(w * w + v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    unit = norm > 0;
    den = qs_lane_select(unit, norm, qs_lane_splat(1));
    w = qs_lane_select(unit, w / den, w);
    for (i = 0; i < 3; ++i)
        v[i] = qs_lane_select(unit, v[i] / den, v[i]);
    corner = qs_lane_mask_not(unit) | (qs_lane_abs(v[0]) > 1 - QS_R(1e-5))
             | (qs_lane_abs(v[1]) > 1 - QS_R(1e-5));
    /* the shortest arc and the weighted yaw, in every lane */
    for (i = 0; i < 3; ++i)
        u[i] = -v[i];   /* R_red^T is the arc (w, -v) */
    qs_lane_cross3(u, b1, t);
    for (i = 0; i < 3; ++i)
        t[i] *= 2;
    qs_lane_cross3(u, t, ut);
    for (i = 0; i < 3; ++i)
        x[i] = b1[i] + w * t[i] + ut[i];   /* R_red^T b1_d */
    half = QS_R(0.5) * qs_lane_atan2(R[1] * x[0] + R[4] * x[1] + R[7] * x[2],
                                     R[0] * x[0] + R[3] * x[1] + R[6] * x[2]);
    qs_lane_sincos(weight * half, &sy, &cy);
    qs_lane_mat3_transpose_vec(R, v, r);
    q[0] = r[0] * cy + r[1] * sy;
    q[1] = r[1] * cy - r[0] * sy;
    q[2] = w * sy + r[2] * cy;
    q[3] = w * cy - r[2] * sy;
    if (qs_lane_any(corner)) {   /* the quaternion of P = R^T R_d, lane by lane */
        int k, j;
        for (k = 0; k < QS_W; ++k) {
            qs_real P[9], q_k[4];
            if (!qs_lane_mask_get(corner, k))
                continue;
            for (i = 0; i < 3; ++i)
                for (j = 0; j < 3; ++j)
                    P[i * 3 + j] = qs_lane_get(R[i], k) * qs_lane_get(R_d[j], k)
                                   + qs_lane_get(R[3 + i], k) * qs_lane_get(R_d[3 + j], k)
                                   + qs_lane_get(R[6 + i], k) * qs_lane_get(R_d[6 + j], k);
            qs_quaternion_from_rotation(P, q_k);
            for (i = 0; i < 4; ++i)
                qs_lane_set(&q[i], k, q_k[i]);
        }
    }
    for (i = 0; i < 3; ++i)
        e[i] = 2 * qs_lane_select(q[3] < 0, -q[i], q[i]);
}

/* rate_sp = K_att e + R^T e_z yaw_rate_d, each axis clamped to +-rate_max (K_att,z = MC_YAW_P /
 * w_yaw for w_yaw > 1e-4) */
static inline void qs_lane_pid_rate_setpoint(const qs_lane_pid_params *p, const qs_lane R[9],
                                             const qs_lane R_d[9], qs_lane yaw_rate,
                                             qs_lane rate_sp[3])
{
    const qs_lane weight = p->yaw_weight;
    const qs_lane_mask weighted = weight > QS_R(1e-4);
    qs_lane e[3], gain[3];
    int i;
    qs_lane_pid_attitude_error(R, R_d, weight, e);
    gain[0] = p->attitude_p[0];
    gain[1] = p->attitude_p[1];
    gain[2] = qs_lane_select(weighted,
                             p->attitude_p[2] / qs_lane_select(weighted, weight, qs_lane_splat(1)),
                             p->attitude_p[2]);
    for (i = 0; i < 3; ++i) {
        /* + R^T e_z yaw_rate_d: R^T e_z is the third row of R */
        const qs_lane r = gain[i] * e[i] + R[6 + i] * yaw_rate;
        rate_sp[i] = qs_lane_pid_clamp(r, p->rate_max[i]);
    }
}

/* The rate PID with PX4's I-term factor, then M = J alpha + w x J w */
static inline void qs_lane_pid_rate_control(const qs_lane_pid_params *p,
                                            const qs_lane_vehicle_model *model,
                                            qs_lane_pid_memory *memory, int first, qs_real dt,
                                            const qs_lane rate_sp[3], const qs_lane w[3],
                                            qs_lane moment[3])
{
    const qs_lane gain = qs_lane_lowpass_gain(p->rate_d_cutoff_hz, dt);
    const qs_real i_scale = QS_R(180.0) / (QS_R(400.0) * QS_PI);   /* 1 / (400 deg/s) */
    qs_lane alpha[3];
    int i;
    for (i = 0; i < 3; ++i) {
        const qs_lane e = rate_sp[i] - w[i];
        const qs_lane limit = p->rate_i_limit[i];
        qs_lane factor, next;
        qs_lane_filtered_derivative(w[i], dt, gain, first, &memory->rate[i],
                                    &memory->angular_acceleration[i]);
        alpha[i] = p->rate_p[i] * e + memory->rate_integral[i]
                   - p->rate_d[i] * memory->angular_acceleration[i];
        factor = e * i_scale;
        factor = 1 - factor * factor;
        factor = qs_lane_select(factor < 0, qs_lane_splat(0), factor);
        next = memory->rate_integral[i] + factor * p->rate_i[i] * e * dt;
        memory->rate_integral[i] = qs_lane_select(limit > 0, qs_lane_pid_clamp(next, limit), next);
    }
    qs_lane_euler_moment(model->inertia, w, alpha, moment);
}

/* The update's calls of the three above: at one lane pid_attitude.c's functions, which are them
 * at one lane (one copy in the flight code, not a second one inlined into pid.c). */
#if QS_W == 1
#define QS_PID_ATTITUDE_SETPOINT qs_pid_attitude_setpoint
#define QS_PID_RATE_SETPOINT qs_pid_rate_setpoint
#define QS_PID_RATE_CONTROL qs_pid_rate_control
#else
#define QS_PID_ATTITUDE_SETPOINT qs_lane_pid_attitude_setpoint
#define QS_PID_RATE_SETPOINT qs_lane_pid_rate_setpoint
#define QS_PID_RATE_CONTROL qs_lane_pid_rate_control
#endif

/* --- the position and velocity loops and the thrust vector (pid.c) --- */

/* The thrust bounds: T_min always, T_max and the horizontal margin only with rotors (bounded, the
 * group's). */
typedef struct {
    qs_lane min, max, margin;
    int bounded;        /* 1: T_max and the margin apply */
} qs_lane_thrust_bounds;

static inline qs_lane_thrust_bounds qs_lane_thrust_bounds_of(const qs_lane_pid_params *p,
                                                             const qs_lane_vehicle_model *model,
                                                             const qs_lane_mixer *mixer)
{
    qs_lane_thrust_bounds b;
    b.min = p->thrust_min * model->mass * model->g;
    b.bounded = mixer->n_rotors > 0;
    b.max = b.margin = qs_lane_splat(0);
    if (b.bounded) {
        const qs_lane per_speed2 = (qs_real)mixer->n_rotors * mixer->k_eta;
        const qs_lane full = per_speed2 * mixer->speed_max * mixer->speed_max;
        const qs_lane least = per_speed2 * mixer->speed_min * mixer->speed_min;
        b.max = p->thrust_max * full;
        b.margin = p->thrust_xy_margin * full;
        b.min = qs_lane_select(b.min < least, least, b.min);
    }
    return b;
}

/* PX4's ControlMath::limitTilt: the unit vector b turned toward e_z until its angle from e_z is
 * at most tilt_max, in the plane of b and e_z (toward +x when b is e_z or -e_z). */
static inline void qs_lane_pid_limit_tilt(qs_lane b[3], qs_lane tilt_max)
{
    qs_lane sin_max, cos_max, rx, ry, norm, s;
    qs_lane_mask within, apart;
    qs_lane_sincos(tilt_max, &sin_max, &cos_max);
    within = b[2] >= cos_max;
    norm = qs_lane_sqrt(b[0] * b[0] + b[1] * b[1]);
    apart = norm > QS_EPSILON;
    rx = qs_lane_select(apart, b[0], qs_lane_splat(1));
    ry = qs_lane_select(apart, b[1], qs_lane_splat(0));
    norm = qs_lane_select(apart, norm, qs_lane_splat(1));
    s = sin_max / norm;
    b[0] = qs_lane_select(within, b[0], s * rx);
    b[1] = qs_lane_select(within, b[1], s * ry);
    b[2] = qs_lane_select(within, b[2], cos_max);
}

/* The cut of PX4's _velocityControl: keep the vertical thrust, shorten the horizontal. */
static inline void qs_lane_pid_vertical_priority(const qs_lane_thrust_bounds *tb, qs_lane F[3])
{
    const qs_lane xy = qs_lane_sqrt(F[0] * F[0] + F[1] * F[1]);
    const qs_lane allocated = qs_lane_select(xy < tb->margin, xy, tb->margin);
    const qs_lane z_max = qs_lane_sqrt(tb->max * tb->max - allocated * allocated);
    qs_lane rest, xy_cut;
    qs_lane_mask cut;
    F[2] = qs_lane_select(F[2] > z_max, z_max, F[2]);
    rest = tb->max * tb->max - F[2] * F[2];
    rest = qs_lane_sqrt(qs_lane_select(rest > 0, rest, qs_lane_splat(0)));   /* sqrt(0) = 0 */
    cut = xy > rest;
    xy_cut = qs_lane_select(cut, xy, qs_lane_splat(1));
    F[0] = qs_lane_select(cut, F[0] * (rest / xy_cut), F[0]);
    F[1] = qs_lane_select(cut, F[1] * (rest / xy_cut), F[1]);
}

/* One tick of the cascade (pid.c's qs_pid_update): first is the group's (every flight of a group
 * starts together); diag (when not NULL) as flight_internal.h's qs_diag_desired_attitude. */
static inline void qs_lane_pid_update(const qs_lane_pid_params *p,
                                      const qs_lane_vehicle_model *model,
                                      const qs_lane_mixer *mixer, qs_lane_pid_memory *memory,
                                      int first, qs_real dt, const qs_lane_measurement *m,
                                      const qs_lane_setpoint *sp, qs_lane_command *out,
                                      qs_lane diag[12])
{
    const qs_lane_thrust_bounds tb = qs_lane_thrust_bounds_of(p, model, mixer);
    const qs_lane gain = qs_lane_lowpass_gain(p->velocity_d_cutoff_hz, dt);
    const qs_lane mass = model->mass, g = model->g;
    qs_lane e_v[3], a[3], b[3], F[3], b3[3], R_d[9], rate_sp[3], norm, den, thrust;
    qs_lane_mask positive;
    int i;

    for (i = 0; i < 3; ++i) {
        const qs_lane v_sp = sp->velocity[i]
                             + p->position_p[i] * (sp->position[i] - m->position[i]);
        e_v[i] = v_sp - m->velocity[i];
        qs_lane_filtered_derivative(m->velocity[i] - sp->velocity[i], dt, gain, first,
                                    &memory->velocity_error[i], &memory->velocity_error_rate[i]);
        a[i] = sp->acceleration[i] + p->velocity_p[i] * e_v[i] + memory->velocity_integral[i]
               - p->velocity_d[i] * memory->velocity_error_rate[i];
    }

    /* the thrust direction and the collective thrust (PX4's _accelerationControl) */
    b[0] = a[0];
    b[1] = a[1];
    b[2] = g + (p->acceleration_decouple ? qs_lane_splat(0) : a[2]);
    norm = qs_lane_sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    positive = norm > 0;
    den = qs_lane_select(positive, norm, qs_lane_splat(1));
    for (i = 0; i < 3; ++i)
        b[i] = qs_lane_select(positive, b[i] / den, qs_lane_splat(i == 2 ? 1 : 0));
    qs_lane_pid_limit_tilt(b, p->tilt_max);
    thrust = mass * (g + a[2]) / b[2];   /* b[2] >= cos(tilt_max) > 0 */
    thrust = qs_lane_select(thrust < tb.min, tb.min, thrust);
    for (i = 0; i < 3; ++i)
        F[i] = thrust * b[i];

    if (p->anti_windup) {
        qs_lane_mask hold = (F[2] <= tb.min) & (e_v[2] <= 0);
        if (tb.bounded)
            hold |= (F[2] >= tb.max) & (e_v[2] >= 0);
        e_v[2] = qs_lane_select(hold, qs_lane_splat(0), e_v[2]);
    }
    if (tb.bounded)
        qs_lane_pid_vertical_priority(&tb, F);
    if (p->anti_windup)
        for (i = 0; i < 2; ++i) {
            const qs_lane k_p = p->velocity_p[i];
            const qs_lane_mask on = k_p > 0;
            e_v[i] = qs_lane_select(on, e_v[i] - 2 / qs_lane_select(on, k_p, qs_lane_splat(1))
                                                     * (a[i] - F[i] / mass),
                                    e_v[i]);
        }
    for (i = 0; i < 3; ++i) {
        const qs_lane limit = p->velocity_i_limit[i];
        const qs_lane next = memory->velocity_integral[i] + p->velocity_i[i] * e_v[i] * dt;
        memory->velocity_integral[i] = qs_lane_select(limit > 0, qs_lane_pid_clamp(next, limit),
                                                      next);
    }

    thrust = qs_lane_sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]);
    positive = thrust > 0;
    den = qs_lane_select(positive, thrust, qs_lane_splat(1));
    for (i = 0; i < 3; ++i)
        b3[i] = qs_lane_select(positive, F[i] / den, b[i]);
    QS_PID_ATTITUDE_SETPOINT(b3, sp->yaw, R_d);
    QS_PID_RATE_SETPOINT(p, m->rotation, R_d, sp->yaw_rate, rate_sp);
    out->kind = QS_COMMAND_MOMENT;
    out->thrust = thrust;
    QS_PID_RATE_CONTROL(p, model, memory, first, dt, rate_sp, m->body_rate, out->torque);

    if (diag)
        qs_lane_diag_desired_attitude(R_d, diag);
}

#endif /* QUADSMC_PID_LANE_H */
