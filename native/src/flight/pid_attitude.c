/* pid_attitude.c - the attitude and body-rate loops of the PX4 cascade (quadsmc_flight.h;
 * docs/controllers.md, section "pid"), after PX4's ControlMath::bodyzToAttitude,
 * AttitudeControl (src/modules/mc_att_control/AttitudeControl) and RateControl
 * (src/lib/rate_control), in this project's frames (world z up, body x forward, y left, z up).
 *
 * Attitude setpoint: b3 = F / |F|, y_C = (-sin psi_d, cos psi_d, 0), b1 = y_C x b3 / |.|
 * (negated when b3 points down, so that the nose stays forward), b2 = b3 x b1, R_d = [b1 b2 b3].
 *
 * Attitude P on the reduced attitude (Brescianini, Hehn and D'Andrea 2013, as PX4): with q, q_d
 * the unit quaternions of R and R_d (Hamilton, body to world; computed from R and R_d without
 * forming q and q_d, see attitude_error),
 *   q_red = the shortest rotation taking e_z = R e_3 to e_z,d = R_d e_3 (world frame),
 *   q_d,red = q_red q                         (the tilt corrected, the yaw kept)
 *   q_mix = q_d,red^-1 q_d = (cos h, 0, 0, sin h)   (the remaining yaw, w >= 0)
 *   q_d' = q_d,red (cos(w_yaw h), 0, 0, sin(w_yaw h))   (only the fraction w_yaw of the yaw)
 *   q_e = q^-1 q_d',  e = 2 sgn(q_e,w) vec(q_e)
 *   rate_sp = K_att e, with K_att,z = MC_YAW_P / w_yaw (PX4 rescales so that MC_YAW_P stays the
 *   yaw gain), + R^T e_z yaw_rate_d (the reference's yaw rate about the world z, in body axes),
 *   each axis clamped to +-rate_max.
 * When e_z and e_z,d are opposite (a rotation by pi, q_red undefined) q_d,red = q_d, as PX4.
 *
 * Rate PID (RateControl::update): alpha = K_rp (rate_sp - w) + i_w - K_rd LPF(w_dot), with
 * i_w += f K_ri (rate_sp - w) dt, f = max(0, 1 - (e / 400 deg/s)^2) (PX4's I-term factor), |i_w|
 * bounded per axis; then the moment M = J alpha + w x J w (the gyroscopic term makes the loop the
 * exact inverse of Euler's equation; PX4's normalised torque has no such term). */
#include "flight_internal.h"

void qs_pid_attitude_setpoint(const qs_real b3[3], qs_real yaw, qs_real R_d[9])
{
    const qs_real y_c[3] = {-QS_SIN(yaw), QS_COS(yaw), 0};
    qs_real b1[3], b2[3], norm;
    int i;
    qs_cross3(y_c, b3, b1);
    if (b3[2] < 0)
        for (i = 0; i < 3; ++i)
            b1[i] = -b1[i];
    norm = QS_SQRT(b1[0] * b1[0] + b1[1] * b1[1] + b1[2] * b1[2]);
    if (!(norm > QS_R(1e-6))) {   /* b3 horizontal along y_c: x down, as PX4 (yaw unused) */
        b1[0] = b1[1] = 0;
        b1[2] = -1;
        norm = 1;
    }
    for (i = 0; i < 3; ++i)
        b1[i] /= norm;
    qs_cross3(b3, b1, b2);
    for (i = 0; i < 3; ++i) {
        R_d[i * 3 + 0] = b1[i];
        R_d[i * 3 + 1] = b2[i];
        R_d[i * 3 + 2] = b3[i];
    }
}

/* The error quaternion q_e = q^-1 q_d' of the reduced-attitude law without converting R or R_d
 * to quaternions: q^-1 q_red q = (w_r, R^T v_r) is q_red, the shortest arc (w_r, v_r), in body
 * axes, and the yaw left after it, q_mix, is the rotation R_mix = R^T R_red^T R_d about the
 * body z axis by 2 h = atan2(R_mix[1][0], R_mix[0][0]), with R_mix e_1 = R^T (R_red^T b1_d). So
 * q_e = (w_r, R^T v_r) (cos(w_yaw h), 0, 0, sin(w_yaw h)). In the corner case (e_z opposite
 * e_z,d) PX4 takes q_d whole: q_e is the quaternion of R^T R_d. e = 2 sgn(q_e,w) vec(q_e). */
static void attitude_error(const qs_real R[9], const qs_real R_d[9], qs_real weight,
                           qs_real e[3])
{
    const qs_real e_z[3] = {R[2], R[5], R[8]};
    const qs_real e_zd[3] = {R_d[2], R_d[5], R_d[8]};
    qs_real v[3], w, norm, q[4];   /* q = (x, y, z, w) of q_e */
    int i;
    qs_cross3(e_z, e_zd, v);
    w = 1 + e_z[0] * e_zd[0] + e_z[1] * e_zd[1] + e_z[2] * e_zd[2];
    norm = QS_SQRT(w * w + v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (norm > 0) {
        w /= norm;
        for (i = 0; i < 3; ++i)
            v[i] /= norm;
    }
    if (!(norm > 0) || QS_FABS(v[0]) > 1 - QS_R(1e-5) || QS_FABS(v[1]) > 1 - QS_R(1e-5)) {
        qs_real P[9];
        int j;
        for (i = 0; i < 3; ++i)       /* P = R^T R_d */
            for (j = 0; j < 3; ++j)
                P[i * 3 + j] = R[i] * R_d[j] + R[3 + i] * R_d[3 + j] + R[6 + i] * R_d[6 + j];
        qs_quaternion_from_rotation(P, q);
    } else {
        const qs_real b1[3] = {R_d[0], R_d[3], R_d[6]};
        const qs_real u[3] = {-v[0], -v[1], -v[2]};   /* R_red^T is the arc (w, -v) */
        qs_real t[3], ut[3], x[3], r[3], half, cy, sy;
        qs_cross3(u, b1, t);
        for (i = 0; i < 3; ++i)
            t[i] *= 2;
        qs_cross3(u, t, ut);
        for (i = 0; i < 3; ++i)
            x[i] = b1[i] + w * t[i] + ut[i];   /* R_red^T b1_d */
        half = QS_R(0.5) * QS_ATAN2(R[1] * x[0] + R[4] * x[1] + R[7] * x[2],
                                    R[0] * x[0] + R[3] * x[1] + R[6] * x[2]);
        qs_sincos(weight * half, &sy, &cy);
        qs_mat3_transpose_vec(R, v, r);
        q[0] = r[0] * cy + r[1] * sy;
        q[1] = r[1] * cy - r[0] * sy;
        q[2] = w * sy + r[2] * cy;
        q[3] = w * cy - r[2] * sy;
    }
    for (i = 0; i < 3; ++i)
        e[i] = 2 * (q[3] < 0 ? -q[i] : q[i]);
}

void qs_pid_rate_setpoint(const qs_pid_params *p, const qs_real R[9], const qs_real R_d[9],
                          qs_real yaw_rate, qs_real rate_sp[3])
{
    const qs_real weight = p->yaw_weight;
    qs_real e[3], gain[3];
    int i;
    attitude_error(R, R_d, weight, e);
    gain[0] = p->attitude_p[0];
    gain[1] = p->attitude_p[1];
    gain[2] = weight > QS_R(1e-4) ? p->attitude_p[2] / weight : p->attitude_p[2];
    for (i = 0; i < 3; ++i) {
        const qs_real limit = p->rate_max[i];
        /* + R^T e_z yaw_rate_d: R^T e_z is the third row of R */
        const qs_real r = gain[i] * e[i] + R[6 + i] * yaw_rate;
        rate_sp[i] = r > limit ? limit : (r < -limit ? -limit : r);
    }
}

void qs_pid_rate_control(const qs_pid_params *p, const qs_vehicle_model *model,
                         qs_pid_memory *memory, int first, qs_real dt, const qs_real rate_sp[3],
                         const qs_real w[3], qs_real moment[3])
{
    const qs_real gain = qs_lowpass_gain(p->rate_d_cutoff_hz, dt);
    const qs_real i_scale = QS_R(180.0) / (QS_R(400.0) * QS_PI);   /* 1 / (400 deg/s) */
    qs_real alpha[3];
    int i;
    for (i = 0; i < 3; ++i) {
        const qs_real e = rate_sp[i] - w[i];
        const qs_real limit = p->rate_i_limit[i];
        qs_real factor, next;
        qs_filtered_derivative(w[i], dt, gain, first, &memory->rate[i],
                               &memory->angular_acceleration[i]);
        alpha[i] = p->rate_p[i] * e + memory->rate_integral[i]
                   - p->rate_d[i] * memory->angular_acceleration[i];
        factor = e * i_scale;
        factor = 1 - factor * factor;
        if (factor < 0)
            factor = 0;
        next = memory->rate_integral[i] + factor * p->rate_i[i] * e * dt;
        if (limit > 0)
            next = next > limit ? limit : (next < -limit ? -limit : next);
        memory->rate_integral[i] = next;
    }
    qs_euler_moment(model->inertia, w, alpha, moment);
}
