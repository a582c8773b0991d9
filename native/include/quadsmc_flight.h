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
 * and rates: M = J (W(eta) eta_ddot + W_dot(eta, eta_dot) eta_dot) + w x J w, with eta and eta_dot
 * the measurement's euler and euler_rate and w = W(eta) eta_dot computed from them (body_rate is
 * not read; on a consistent measurement it is the same w). */
void qs_moment_from_euler_accel(const qs_real inertia[9], const qs_measurement *m,
                                const qs_real eta_ddot[3], qs_real moment[3]);
/* Its inverse: the Euler-angle accelerations a body moment produces (NaN when J is singular). */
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
                                        up first (PX4's sequential desaturation; the exact rule
                                        is stated in mixer.c) */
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
 * a direction other than +1 or -1, a non-finite position, a non-positive coefficient,
 * speed_min < 0, speed_max <= speed_min, an unknown rule, or A without a right inverse: a pivot
 * below 1000 epsilon after equilibrating its rows). */
int qs_mixer_init(qs_mixer *mixer, const qs_rotor_layout *layout, qs_real k_eta, qs_real k_m,
                  qs_real speed_min, qs_real speed_max, int saturation);
/* Rotor-speed commands (rad/s, within [speed_min, speed_max]; entries from n_rotors on are 0) for
 * a collective thrust (N) and a body moment (N m). Returns 1 when the command could not be
 * reproduced (saturated), else 0. */
int qs_mixer_allocate(const qs_mixer *mixer, qs_real thrust, const qs_real moment[3],
                      qs_real speed_command[8]);

/* --- chattering remedies: how a sliding-mode law's switching term sgn(s) is taken --- */
enum qs_switching {
    QS_SWITCH_SGN = 0,    /* sgn(s): the discontinuous law as printed */
    QS_SWITCH_SAT = 1,    /* boundary layer sat(s / width) */
    QS_SWITCH_TANH = 2    /* tanh(s / width) */
};

typedef struct {
    int kind;             /* enum qs_switching */
    qs_real width;        /* phi > 0 of sat and tanh, in the units of s */
} qs_switch_params;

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

/* --- the PX4 multicopter cascade (pid.c, pid_attitude.c; docs/controllers.md "pid"). Gains in
 *     physical units (the scenario layer converts PX4's normalised rate gains per vehicle).
 *     Axes: position and velocity (x, y, z) in the world frame; attitude and rates about the
 *     body axes (x, y, z) ---
 *   v_sp = v_d + K_pos (p_d - p)
 *   a_sp = a_d + K_vp (v_sp - v) + i_v - K_vd LPF(d/dt (v - v_d))
 *   direction b = tilt-limited normalise(a_x, a_y, g [+ a_z]),  T = m (g + a_z) / b_z >= T_min,
 *   F = T b, then vertical priority within T_max; R_d from b3 = F / |F| and the yaw
 *   rate_sp = K_att e(q, q_d; tilt first, yaw weighted) + R^T e_z yaw_rate_d, clamped
 *   alpha = K_rp (rate_sp - w) + i_w - K_rd LPF(w_dot),  M = J alpha + w x J w */
typedef struct {
    qs_real position_p[3];       /* 1/s: MPC_XY_P, MPC_XY_P, MPC_Z_P */
    qs_real velocity_p[3];       /* 1/s (m/s^2 per m/s): MPC_XY_VEL_P_ACC, .., MPC_Z_VEL_P_ACC; > 0 */
    qs_real velocity_i[3];       /* 1/s^2: MPC_*_VEL_I_ACC */
    qs_real velocity_d[3];       /* s^0 (m/s^2 per m/s^2): MPC_*_VEL_D_ACC */
    qs_real velocity_i_limit[3]; /* m/s^2 bound on |i_v|; <= 0: none */
    qs_real velocity_d_cutoff_hz;/* first-order low pass on the velocity derivative (MPC_VELD_LP);
                                    0: none */
    int acceleration_decouple;   /* 1: the tilt ignores a_z (MPC_ACC_DECOUPLE); 0: F ~ a + g e_z */
    int anti_windup;             /* 1: PX4's (conditional vertical, tracking horizontal);
                                    0: plain integration (for comparison) */
    qs_real tilt_max;            /* rad, in (0, pi/2): MPC_TILTMAX_AIR */
    qs_real thrust_min;          /* T_min / (m g) (MPC_THR_MIN / MPC_THR_HOVER) */
    qs_real thrust_max;          /* T_max / the rotors' full thrust (MPC_THR_MAX); no limit
                                    without a mixer (the paper's plant) */
    qs_real thrust_xy_margin;    /* horizontal margin / the rotors' full thrust (MPC_THR_XY_MARG) */
    qs_real attitude_p[3];       /* 1/s: MC_ROLL_P, MC_PITCH_P, MC_YAW_P */
    qs_real yaw_weight;          /* [0, 1]: MC_YAW_WEIGHT */
    qs_real rate_max[3];         /* rad/s: MC_ROLLRATE_MAX, MC_PITCHRATE_MAX, MC_YAWRATE_MAX */
    qs_real rate_p[3];           /* 1/s (rad/s^2 per rad/s) */
    qs_real rate_i[3];           /* 1/s^2 */
    qs_real rate_d[3];           /* s^0 (rad/s^2 per rad/s^2) */
    qs_real rate_i_limit[3];     /* rad/s^2 bound on |i_w|; <= 0: none */
    qs_real rate_d_cutoff_hz;    /* first-order low pass on the angular acceleration
                                    (IMU_DGYRO_CUTOFF); 0: none */
} qs_pid_params;

/* Its memory between ticks: the integrators and the derivative filters. */
typedef struct {
    qs_real velocity_integral[3];       /* i_v, m/s^2 */
    qs_real velocity_error[3];          /* v - v_d at the last tick, m/s */
    qs_real velocity_error_rate[3];     /* its filtered derivative, m/s^2 */
    qs_real rate_integral[3];           /* i_w, rad/s^2 */
    qs_real rate[3];                    /* w at the last tick, rad/s */
    qs_real angular_acceleration[3];    /* its filtered derivative, rad/s^2 */
} qs_pid_memory;

/* --- the super-twisting sliding mode controller (sta.c), Levant (1993), on the sliding variables
 *     of position and attitude (docs/controllers.md) ---
 *   one loop:  u = -k1 |s|^(1/2) psi(s) + v,  v_dot = -k2 psi(s),  psi = sgn (or sat, tanh(s/phi))
 *   position (per world axis):  s_p = e_v + lambda_p e_p,  e_p = p - p_d,  e_v = v - v_d
 *     a_des = a_d - lambda_p e_v + u_p,  F = m (a_des + g e_z),  thrust = F . b3
 *   attitude (per body axis):  R_des from F and yaw_d (as SE(3)),  e_w = w - (0, 0, yaw_rate_d)
 *     s_R = e_w + lambda_R e_R,  alpha = -lambda_R C e_w + u_R,  C = 1/2 (tr(P) I - P^T),
 *     P = R_des^T R (so that e_R_dot = C e_w for a constant R_des),  M = J alpha + w x J w */
typedef struct {
    qs_real k1;                  /* gain of |s|^(1/2) psi(s): (unit of s_dot) / (unit of s)^(1/2) */
    qs_real k2;                  /* gain of the integral term, units of s_ddot */
    qs_real lambda;              /* slope of the sliding variable, 1/s */
    qs_switch_params switching;  /* psi: sgn(s) as printed, or a boundary layer */
} qs_sta_loop;

typedef struct {
    qs_sta_loop position;        /* the three world axes; s in m/s, u in m/s^2 */
    qs_sta_loop attitude;        /* the three body axes; s in rad/s, u in rad/s^2 */
} qs_sta_params;

/* One tick of the super-twisting algorithm on a sliding variable s: returns
 * u = -k1 |s|^(1/2) psi(s) + v with the integrator state v before the tick, then advances it by
 * forward Euler over dt, v <- v - k2 psi(s) dt. */
qs_real qs_super_twisting(const qs_sta_loop *loop, qs_real s, qs_real dt, qs_real *v);
/* The controller: thrust and body moment (QS_COMMAND_MOMENT); v_position and v_attitude are its
 * integrator states (qs_controller_memory), advanced over dt. diag (may be NULL) gets the sliding
 * variables s_x, s_y (position) and s_psi (attitude, body z), the position errors e_x, e_y, the
 * desired pitch and roll of R_des in the paper's angles, and r = the vertical a_des. */
void qs_sta_update(const qs_sta_params *p, const qs_vehicle_model *model, qs_real dt,
                   const qs_measurement *m, const qs_setpoint *sp, qs_real v_position[3],
                   qs_real v_attitude[3], qs_command *out, qs_real diag[12]);

/* CFFI-END */

#ifdef __cplusplus
}
#endif

#endif /* QUADSMC_FLIGHT_H */
