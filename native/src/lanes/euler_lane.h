/* euler_lane.h - the paper's Euler angles on the rigid body over lanes (lane.h): flight/attitude.c
 * (whose header gives the conventions) at one lane, the rigid body's lane measurement
 * (rigid_body_lane.h) and SE(3) (se3_lane.h) at W lanes, operation for operation:
 *     theta = atan2(R20, R22),  phi = atan2(-R21, sqrt(R20^2 + R22^2)),  psi = atan2(-R01, R11)
 *     w = W(eta) eta_dot,  eta_dot = W^-1 w
 *     M = J (W eta_ddot + W_dot eta_dot) + w x J w  and its inverse
 *     eta_ddot = W^-1 (J^-1 (M - w x J w) - W_dot eta_dot)  (NaN where det J = 0)
 * and Euler's equation M = J w_dot + w x J w (flight_internal.h's qs_euler_moment at one lane).
 * Euler angles and rates are ordered (theta, phi, psi). */
#ifndef QUADSMC_EULER_LANE_H
#define QUADSMC_EULER_LANE_H

#include "attitude_lane.h"
#include "flight_lane.h"

/* theta, phi, psi of R (attitude.c's qs_euler_from_rotation says why phi is an atan2) */
static inline void qs_lane_euler_from_rotation(const qs_lane R[9], qs_lane euler[3])
{
    euler[0] = qs_lane_atan2(R[6], R[8]);
    euler[1] = qs_lane_atan2(-R[7], qs_lane_sqrt(R[6] * R[6] + R[8] * R[8]));
    euler[2] = qs_lane_atan2(-R[1], R[4]);
}

/* The diagnostics of a geometric controller (PID, STA): zeros but the Euler angles theta, phi of
 * its desired rotation (flight_internal.h's qs_diag_desired_attitude, lane by lane). */
static inline void qs_lane_diag_desired_attitude(const qs_lane R_des[9], qs_lane diag[12])
{
    qs_lane euler_des[3];
    int i;
    for (i = 0; i < 12; ++i)
        diag[i] = qs_lane_splat(0);
    qs_lane_euler_from_rotation(R_des, euler_des);
    diag[QS_DIAG_THETA_D] = euler_des[0];
    diag[QS_DIAG_PHI_D] = euler_des[1];
}

/* The sines and cosines of theta and phi that W needs. */
typedef struct {
    qs_lane st, ct, sph, cph;
} qs_lane_tilt_trig;

static inline qs_lane_tilt_trig qs_lane_tilt_trig_of(const qs_lane euler[3])
{
    qs_lane_tilt_trig t;
    qs_lane_sincos(euler[0], &t.st, &t.ct);
    qs_lane_sincos(euler[1], &t.sph, &t.cph);
    return t;
}

/* w = W(eta) eta_dot; the columns of W (for theta_dot, phi_dot, psi_dot) are
 * (0, -1, 0), (-ct, 0, st) and (st cph, -sph, ct cph). */
static inline void qs_lane_apply_W(const qs_lane_tilt_trig *t, const qs_lane rate[3], qs_lane w[3])
{
    w[0] = -t->ct * rate[1] + t->st * t->cph * rate[2];
    w[1] = -rate[0] - t->sph * rate[2];
    w[2] = t->st * rate[1] + t->ct * t->cph * rate[2];
}

/* eta_dot = W^-1 w: st w_x + ct w_z = cph psi_dot, ct w_x - st w_z = -phi_dot, and
 * theta_dot = -w_y - sph psi_dot. */
static inline void qs_lane_apply_W_inverse(const qs_lane_tilt_trig *t, const qs_lane w[3],
                                           qs_lane rate[3])
{
    const qs_lane psi_dot = (t->st * w[0] + t->ct * w[2]) / t->cph;
    rate[0] = -w[1] - t->sph * psi_dot;
    rate[1] = t->st * w[2] - t->ct * w[0];
    rate[2] = psi_dot;
}

/* W_dot(eta, eta_dot) eta_dot, with a = theta_dot, b = phi_dot, c = psi_dot (attitude.c derives it)
 *     = ( a b st + a c ct cph - b c st sph,  -b c cph,  a b ct - a c st cph - b c ct sph ). */
static inline void qs_lane_euler_rate_coupling(const qs_lane_tilt_trig *t, const qs_lane rate[3],
                                               qs_lane out[3])
{
    const qs_lane a = rate[0], b = rate[1], c = rate[2];
    out[0] = a * b * t->st + a * c * t->ct * t->cph - b * c * t->st * t->sph;
    out[1] = -b * c * t->cph;
    out[2] = a * b * t->ct - a * c * t->st * t->cph - b * c * t->ct * t->sph;
}

static inline void qs_lane_body_rate_from_euler_rate(const qs_lane euler[3],
                                                     const qs_lane euler_rate[3],
                                                     qs_lane body_rate[3])
{
    const qs_lane_tilt_trig t = qs_lane_tilt_trig_of(euler);
    qs_lane_apply_W(&t, euler_rate, body_rate);
}

static inline void qs_lane_euler_rate_from_body_rate(const qs_lane euler[3], const qs_lane w[3],
                                                     qs_lane rate[3])
{
    const qs_lane_tilt_trig t = qs_lane_tilt_trig_of(euler);
    qs_lane_apply_W_inverse(&t, w, rate);
}

/* Euler's equation for the moment that gives the body the angular acceleration w_dot at the rate
 * w: M = J w_dot + w x J w. */
static inline void qs_lane_euler_moment(const qs_lane inertia[9], const qs_lane w[3],
                                        const qs_lane w_dot[3], qs_lane moment[3])
{
    qs_lane Jw_dot[3], Jw[3], gyro[3];
    int i;
    qs_lane_mat3_vec(inertia, w_dot, Jw_dot);
    qs_lane_mat3_vec(inertia, w, Jw);
    qs_lane_cross3(w, Jw, gyro);
    for (i = 0; i < 3; ++i)
        moment[i] = Jw_dot[i] + gyro[i];
}

/* M = J (W(eta) eta_ddot + W_dot eta_dot) + w x J w, w = W(eta) eta_dot (attitude.c's
 * qs_moment_from_euler_accel on the measurement's euler and euler_rate). */
static inline void qs_lane_moment_from_euler_accel(const qs_lane inertia[9], const qs_lane euler[3],
                                                   const qs_lane euler_rate[3],
                                                   const qs_lane eta_ddot[3], qs_lane moment[3])
{
    const qs_lane_tilt_trig t = qs_lane_tilt_trig_of(euler);
    qs_lane w[3], w_dot[3], coupling[3];
    int i;
    qs_lane_apply_W(&t, euler_rate, w);
    qs_lane_apply_W(&t, eta_ddot, w_dot);
    qs_lane_euler_rate_coupling(&t, euler_rate, coupling);
    for (i = 0; i < 3; ++i)
        w_dot[i] += coupling[i];
    qs_lane_euler_moment(inertia, w, w_dot, moment);
}

/* eta_ddot = W^-1 (J^-1 (M - w x J w) - W_dot eta_dot), the same w; J^-1 by its adjugate, and
 * NaN accelerations in a lane whose J is singular (det J = 0: no inertia to invert). */
static inline void qs_lane_euler_accel_from_moment(const qs_lane inertia[9], const qs_lane euler[3],
                                                   const qs_lane euler_rate[3],
                                                   const qs_lane moment[3], qs_lane eta_ddot[3])
{
    const qs_lane_tilt_trig t = qs_lane_tilt_trig_of(euler);
    qs_lane w[3], Jw[3], gyro[3], net[3], w_dot[3], coupling[3], inverse[9], det;
    qs_lane_mask singular;
    int i;
    qs_lane_apply_W(&t, euler_rate, w);
    qs_lane_mat3_vec(inertia, w, Jw);
    qs_lane_cross3(w, Jw, gyro);
    for (i = 0; i < 3; ++i)
        net[i] = moment[i] - gyro[i];
    det = qs_lane_mat3_inverse(inertia, inverse);
    singular = det == 0;
    qs_lane_mat3_vec(inverse, net, w_dot);
    qs_lane_euler_rate_coupling(&t, euler_rate, coupling);
    for (i = 0; i < 3; ++i)
        w_dot[i] -= coupling[i];
    qs_lane_apply_W_inverse(&t, w_dot, eta_ddot);
    for (i = 0; i < 3; ++i)
        eta_ddot[i] = qs_lane_select(singular, qs_lane_splat((qs_real)NAN), eta_ddot[i]);
}

#endif /* QUADSMC_EULER_LANE_H */
