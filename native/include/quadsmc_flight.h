/* quadsmc_flight.h - the interfaces of the flight code: what a controller is given (the setpoint
 * of a reference trajectory and the measurement), what it returns (the command), and how a command
 * becomes rotor-speed commands (attitude kinematics and the mixer). This is the code a flight
 * computer runs; nothing here depends on the simulation code (plants, wind, RNG, batch, metrics).
 * The setpoint and the references are in quadsmc_reference.h.
 *
 * Frames (docs/conventions.md): world frame z up, gravity -g e_z; body frame x forward, y left,
 * z up (RotorPy's). R rotates body vectors into the world frame. Quaternions are stored as
 * (i, j, k, w), RotorPy's and SciPy's order.
 *
 * The paper's Euler angles (theta pitch, phi roll, psi yaw) are those for which the thrust
 * direction of eq. (1), b3 = (-sin theta, cos theta sin phi, cos theta cos phi) at psi = 0, is
 * exact on the rigid body:
 *     R = Rz(psi) Rx(-phi) Ry(-theta)                 (a z-x-y sequence with roll and pitch negated)
 *     theta = atan2(R20, R22),  phi = asin(-R21),  psi = atan2(-R01, R11)
 * so that a positive pitch accelerates the vehicle toward -x and a positive roll toward +y, as
 * eq. (1) says. Body rates and Euler rates are related by w = W(eta) eta_dot:
 *     w_x = -cos(theta) phi_dot + sin(theta) cos(phi) psi_dot
 *     w_y = -theta_dot - sin(phi) psi_dot
 *     w_z =  sin(theta) phi_dot + cos(theta) cos(phi) psi_dot
 * (singular at |phi| = pi/2), at small angles w ~ (-phi_dot, -theta_dot, psi_dot).
 *
 * Same rules as quadsmc.h: no heap, no global state, no I/O, reentrant, qs_real throughout. The
 * declarations between CFFI-BEGIN and CFFI-END are read verbatim by the Python bridge. */
#ifndef QUADSMC_FLIGHT_H
#define QUADSMC_FLIGHT_H

#include "quadsmc_reference.h"

#ifdef __cplusplus
extern "C" {
#endif

/* CFFI-BEGIN */

enum qs_flight_sizes {
    QS_MAX_ROTORS = 8          /* rotors of a layout (quad, hexa, octo) */
};

/* --- measurement: everything a controller may read, built from the plant state in one place
 *     (the sensor model of the simulation, or a flight computer's estimator) --- */
typedef struct {
    qs_real position[3];         /* world, m */
    qs_real velocity[3];         /* world, m/s */
    qs_real euler[3];            /* the paper's theta (pitch), phi (roll), psi (yaw), rad */
    qs_real euler_rate[3];       /* their rates, rad/s */
    qs_real rotation[9];         /* R, body to world, row-major */
    qs_real body_rate[3];        /* w, body frame, rad/s */
    qs_real specific_force[3];   /* accelerometer, body frame: R^T (v_dot + g e_z), m/s^2 */
} qs_measurement;

/* --- command: what a controller returns --- */
enum qs_command_kind {
    QS_COMMAND_EULER = 0,   /* torque = the wanted theta_ddot, phi_ddot, psi_ddot (rad/s^2): the
                               paper's laws, whose torques are the angular accelerations of eq. (1) */
    QS_COMMAND_MOMENT = 1   /* torque = the body moment M_x, M_y, M_z (N m): SE(3), PID, STA */
};

typedef struct {
    int kind;                /* enum qs_command_kind */
    qs_real thrust;          /* collective thrust along the body z axis, N */
    qs_real torque[3];       /* see kind */
} qs_command;

/* --- attitude kinematics (attitude.c) --- */
void qs_rotation_from_quaternion(const qs_real q[4], qs_real R[9]);
void qs_quaternion_from_rotation(const qs_real R[9], qs_real q[4]);
void qs_rotation_from_euler(const qs_real euler[3], qs_real R[9]);
void qs_euler_from_rotation(const qs_real R[9], qs_real euler[3]);
void qs_body_rate_from_euler_rate(const qs_real euler[3], const qs_real euler_rate[3],
                                  qs_real body_rate[3]);
void qs_euler_rate_from_body_rate(const qs_real euler[3], const qs_real body_rate[3],
                                  qs_real euler_rate[3]);
/* The body moment that produces the Euler-angle accelerations eta_ddot at the measured attitude
 * and rates: M = J (W(eta) eta_ddot + W_dot(eta, eta_dot) eta_dot) + w x J w. */
void qs_moment_from_euler_accel(const qs_real inertia[9], const qs_measurement *m,
                                const qs_real eta_ddot[3], qs_real moment[3]);
/* Its inverse: the Euler-angle accelerations a body moment produces. */
void qs_euler_accel_from_moment(const qs_real inertia[9], const qs_measurement *m,
                                const qs_real moment[3], qs_real eta_ddot[3]);

/* --- rotors and the mixer (mixer.c) --- */
typedef struct {
    int n_rotors;                        /* 4 .. QS_MAX_ROTORS */
    qs_real position[8][3];              /* r_i, body frame, m (rotors in the body x-y plane,
                                            thrust along body z) */
    qs_real direction[8];                /* +1 or -1: the yaw moment dir_i k_m w_i^2 */
} qs_rotor_layout;

enum qs_saturation_rule {
    QS_SATURATION_PRIORITIZED = 0,   /* roll and pitch first, then collective thrust; yaw is given
                                        up first (PX4's sequential desaturation) */
    QS_SATURATION_CLIP = 1           /* each rotor speed clipped on its own (RotorPy) */
};

typedef struct {
    int n_rotors;
    qs_real allocation[4][8];    /* A: (T, M_x, M_y, M_z) = A f, f the rotor thrusts (N); column i
                                    = (1, y_i, -x_i, dir_i k_m / k_eta) */
    qs_real inverse[8][4];       /* A^+ = A^T (A A^T)^-1 (A^-1 for four rotors) */
    qs_real k_eta;               /* N/(rad/s)^2 */
    qs_real speed_min, speed_max;/* rad/s */
    int saturation;              /* enum qs_saturation_rule */
} qs_mixer;

/* Fills the mixer of a layout; returns 0, or -1 when the layout is invalid (n_rotors out of range,
 * a non-positive coefficient, speed_max <= speed_min or A without a right inverse). */
int qs_mixer_init(qs_mixer *mixer, const qs_rotor_layout *layout, qs_real k_eta, qs_real k_m,
                  qs_real speed_min, qs_real speed_max, int saturation);
/* Rotor-speed commands (rad/s, within [speed_min, speed_max]) for a collective thrust (N) and a
 * body moment (N m). Returns 1 when the command could not be reproduced (saturated), else 0. */
int qs_mixer_allocate(const qs_mixer *mixer, qs_real thrust, const qs_real moment[3],
                      qs_real speed_command[8]);

/* --- the model a controller holds of its vehicle --- */
typedef struct {
    qs_real mass;                /* kg */
    qs_real g;                   /* m/s^2 */
    qs_real inertia[9];          /* J, body frame, row-major, kg m^2 (the identity for the paper's
                                    plant, whose torques are angular accelerations) */
} qs_vehicle_model;

/* --- the SE(3) geometric controller (se3.c), Lee, Leok and McClamroch (2010) in the form of
 *     RotorPy 3.0.0's SE3Control ---
 *   F_des = m (-kp e_x - kd e_v + x_ddot_d + g e_z),  e_x = x - x_d, e_v = v - v_d
 *   thrust = F_des . b3,  b3_des = F_des / |F_des|,  c1 = (cos yaw_d, sin yaw_d, 0)
 *   b2_des = b3_des x c1 / |.|,  b1_des = b2_des x b3_des,  R_des = [b1_des b2_des b3_des]
 *   e_R = 1/2 (R_des^T R - R^T R_des)^vee,  e_w = w - (0, 0, yaw_rate_d)
 *   M = J (-kp_att e_R - kd_att e_w) + w x J w */
typedef struct {
    qs_real kp_position[3];      /* 1/s^2 (RotorPy: 6.5, 6.5, 15) */
    qs_real kd_position[3];      /* 1/s (RotorPy: 4, 4, 9) */
    qs_real kp_attitude;         /* 1/s^2 (RotorPy: per vehicle) */
    qs_real kd_attitude;         /* 1/s */
} qs_se3_params;

void qs_se3_update(const qs_se3_params *p, const qs_vehicle_model *model,
                   const qs_measurement *m, const qs_setpoint *sp, qs_command *out);

/* CFFI-END */

#ifdef __cplusplus
}
#endif

#endif /* QUADSMC_FLIGHT_H */
