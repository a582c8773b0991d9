/* quadsmc_rigid_body.h - the rigid-body multirotor plant (simulation code), the physics of RotorPy
 * 3.0.0's Multirotor (docs/vehicles.md):
 *     x_dot = v
 *     m v_dot = m g_vec + R F_B (+ m Gamma_xyz, the paper's translational disturbances)
 *     q_dot = 1/2 G(q)^T w                       (q = (i, j, k, w), renormalised after each step)
 *     J w_dot = M_B - w x J w (+ J Gamma_w, the paper's rotational disturbances as body rates)
 *     w_i_dot = (w_cmd_i - w_i) / tau_m           (w_cmd clipped to [rotor_speed_min, max])
 * with, for each rotor i at r_i, its airspeed v_i = R^T (v - W) + w x r_i and
 *     T_i = (0, 0, k_eta w_i^2 + k_h (v_ix^2 + v_iy^2))      thrust and translational lift
 *     H_i = -w_i diag(k_d, k_d, k_z) v_i                     rotor drag
 *     M_flap_i = -k_flap w_i (v_i x e_z)                     flapping moment
 *     D = -|v_B| diag(c_Dx, c_Dy, c_Dz) v_B, v_B = R^T (v - W) parasitic drag at the centre of mass
 *     F_B = sum_i (T_i + H_i) + D
 *     M_B = sum_i (r_i x (T_i + H_i) + dir_i k_m w_i^2 e_z + M_flap_i)
 * The aerodynamic terms (lift, H, flapping, D) are on when aero = 1, as in RotorPy.
 *
 * State vector (QS_RB_* indices): position (3), velocity (3), quaternion (4), body rate (3), rotor
 * speeds (n_rotors): 13 + n_rotors reals. The declarations between CFFI-BEGIN and CFFI-END are
 * read verbatim by the Python bridge. */
#ifndef QUADSMC_RIGID_BODY_H
#define QUADSMC_RIGID_BODY_H

#include "quadsmc_flight.h"

#ifdef __cplusplus
extern "C" {
#endif

/* CFFI-BEGIN */

enum qs_rigid_body_index {
    QS_RB_X = 0,          /* position x, y, z: 0..2 */
    QS_RB_V = 3,          /* velocity: 3..5 */
    QS_RB_Q = 6,          /* quaternion i, j, k, w: 6..9 */
    QS_RB_W = 10,         /* body rate: 10..12 */
    QS_RB_ROTOR = 13,     /* rotor speeds: 13 .. 13 + n_rotors - 1 */
    QS_RB_MAX_STATE = 21  /* 13 + QS_MAX_ROTORS */
};

typedef struct {
    qs_real mass;                 /* kg */
    qs_real g;                    /* m/s^2 */
    qs_real inertia[9];           /* J about the centre of mass, body frame, row-major, kg m^2 */
    qs_real inertia_inverse[9];   /* J^-1, filled by qs_rigid_body_init */
    qs_rotor_layout rotors;
    qs_real k_eta;                /* thrust coefficient, N/(rad/s)^2 */
    qs_real k_m;                  /* yaw moment coefficient, N m/(rad/s)^2 */
    qs_real k_d;                  /* rotor drag, N/(rad m/s^2) */
    qs_real k_z;                  /* induced inflow, N/(rad m/s^2) */
    qs_real k_h;                  /* translational lift, N/(m/s)^2 */
    qs_real k_flap;               /* flapping moment, N m/(rad m/s^2) */
    qs_real c_d[3];               /* parasitic drag c_Dx, c_Dy, c_Dz, N/(m/s)^2 */
    qs_real tau_m;                /* motor time constant, s */
    qs_real rotor_speed_min;      /* rad/s */
    qs_real rotor_speed_max;      /* rad/s */
    int aero;                     /* 1: lift, rotor drag, flapping and parasitic drag on */
} qs_rigid_body_params;

/* Checks the parameters and fills inertia_inverse. Returns 0, or -1 when they describe no
 * vehicle (mass, k_eta, k_m, tau_m not positive, g or a drag coefficient negative, a value not
 * finite, J not symmetric positive definite, speeds not 0 <= min < max, aero not 0 or 1, or a
 * rotor layout that qs_mixer_init rejects: a vehicle the mixer cannot command is no vehicle). */
int qs_rigid_body_init(qs_rigid_body_params *p);

/* The state derivative (13 + n_rotors reals) at a state, for rotor-speed commands speed_command
 * (clipped here to [rotor_speed_min, rotor_speed_max]), the world wind W (m/s) and the paper's
 * disturbances Gamma (x, y, z in m/s^2 added to v_dot; theta, phi, psi in rad/s^2 added to w_dot
 * as (-Gamma_phi, -Gamma_theta, Gamma_psi), their small-angle images in the body frame). wind and
 * gamma may be NULL (no wind, no disturbance), here and below. The quaternion is used as it is in
 * q_dot and normalised (as SciPy's from_quat) for R; the caller renormalises after each step. */
void qs_rigid_body_derivative(const qs_rigid_body_params *p, const qs_real *state,
                              const qs_real speed_command[8], const qs_real wind[3],
                              const qs_real gamma[6], qs_real *state_dot);

/* The body force F_B and moment M_B of the rotors and the airframe (the wrench above). */
void qs_rigid_body_wrench(const qs_rigid_body_params *p, const qs_real *state,
                          const qs_real wind[3], qs_real force[3], qs_real moment[3]);

/* The rotor speed at which the vehicle hovers in still air (sqrt(m g / (n k_eta)) when every rotor
 * carries the same share; in general the speeds A^+ (m g, 0, 0, 0) gives, as RotorPy's
 * sgn(f) sqrt(|f| / k_eta), unclipped; entries from n_rotors on are 0). */
void qs_rigid_body_hover_speeds(const qs_rigid_body_params *p, qs_real speeds[8]);

/* The measurement of the true state: position, velocity, R (from the quaternion, normalised as
 * SciPy does), the paper's Euler angles from R, the body rate, and the Euler rates
 * W(eta)^-1 w. specific_force is left as it is: it needs the wind and the disturbances, and is
 * filled by qs_rigid_body_specific_force. */
void qs_rigid_body_measure(const qs_rigid_body_params *p, const qs_real *state,
                           qs_measurement *out);

/* What an accelerometer at the centre of mass reads, body frame (m/s^2):
 * f = R^T (v_dot + g e_z) = F_B / m + R^T Gamma_xyz. */
void qs_rigid_body_specific_force(const qs_rigid_body_params *p, const qs_real *state,
                                  const qs_real wind[3], const qs_real gamma[6], qs_real f[3]);

/* CFFI-END */

#ifdef __cplusplus
}
#endif

#endif /* QUADSMC_RIGID_BODY_H */
