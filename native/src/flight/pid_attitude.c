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
 * exact inverse of Euler's equation; PX4's normalised torque has no such term).
 * Written once over the lane type (lanes/pid_lane.h) and run here at one lane. */
#include "flight_internal.h"
#include "../lanes/pid_lane.h"

/* lanes/pid_lane.h at one lane */
void qs_pid_attitude_setpoint(const qs_real b3[3], qs_real yaw, qs_real R_d[9])
{
    qs_lane_pid_attitude_setpoint(b3, yaw, R_d);
}

/* The error quaternion q_e = q^-1 q_d' of the reduced-attitude law without converting R or R_d
 * to quaternions: q^-1 q_red q = (w_r, R^T v_r) is q_red, the shortest arc (w_r, v_r), in body
 * axes, and the yaw left after it, q_mix, is the rotation R_mix = R^T R_red^T R_d about the
 * body z axis by 2 h = atan2(R_mix[1][0], R_mix[0][0]), with R_mix e_1 = R^T (R_red^T b1_d). So
 * q_e = (w_r, R^T v_r) (cos(w_yaw h), 0, 0, sin(w_yaw h)). In the corner case (e_z opposite
 * e_z,d) PX4 takes q_d whole: q_e is the quaternion of R^T R_d. e = 2 sgn(q_e,w) vec(q_e).
 * (lanes/pid_lane.h's qs_lane_pid_attitude_error, the rate setpoint's first step.) */
void qs_pid_rate_setpoint(const qs_pid_params *p, const qs_real R[9], const qs_real R_d[9],
                          qs_real yaw_rate, qs_real rate_sp[3])
{
    qs_lane_pid_rate_setpoint(p, R, R_d, yaw_rate, rate_sp);
}

void qs_pid_rate_control(const qs_pid_params *p, const qs_vehicle_model *model,
                         qs_pid_memory *memory, int first, qs_real dt, const qs_real rate_sp[3],
                         const qs_real w[3], qs_real moment[3])
{
    qs_lane_pid_rate_control(p, model, memory, first, dt, rate_sp, w, moment);
}
