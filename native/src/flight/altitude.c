/* altitude.c - the altitude law (eqs. 2, 3, 20) and the yaw law (eq. 4), for a reference. */
#include "flight_internal.h"

/* eq. (3) with the two gains of Table 1, for a reference z_d(t), and eq. (20) in its consistent
 * form (docs/paper-notes.md): with the nominal z_ddot = r (eq. 5c) and the reference's jerk and
 * snap,
 *   r      = z_d_ddot - k_z1 (z_dot - z_d_dot) - k_z2 (z - z_d)
 *   r_dot  = z_d^(3) - k_z1 (r - z_d_ddot) - k_z2 (z_dot - z_d_dot)
 *   r_ddot = z_d^(4) - k_z1 (r_dot - z_d^(3)) - k_z2 (r - z_d_ddot).
 * For a constant set-point these are today's r = -k_z1 z_dot - k_z2 (z - z_d),
 * r_dot = -k_z1 r - k_z2 z_dot, r_ddot = -k_z1 r_dot - k_z2 r, operation for operation (the
 * reference's terms are zeros). */
void qs_altitude_law(const qs_altitude_params *a, const qs_setpoint *sp, qs_real z, qs_real z_dot,
                     qs_real r_derivatives[3])
{
    r_derivatives[0] = sp->acceleration[2] - a->k_z1 * (z_dot - sp->velocity[2])
                       - a->k_z2 * (z - sp->position[2]);
    qs_altitude_rates(a, sp, z_dot, r_derivatives[0], 0, r_derivatives);
}

/* eq. (20) with a vertical acceleration z_ddot known otherwise than as the nominal r (measured,
 * or r plus an observer's disturbance estimate), and a correction to the nominal z^(3) = r_dot:
 *   r_dot  = z_d^(3) - k_z1 (z_ddot - z_d_ddot) - k_z2 (z_dot - z_d_dot)
 *   r_ddot = z_d^(4) - k_z1 (r_dot + jerk_correction - z_d^(3)) - k_z2 (z_ddot - z_d_ddot).
 * r_derivatives[0] (r) is read only through z_ddot; [1] and [2] are written. */
void qs_altitude_rates(const qs_altitude_params *a, const qs_setpoint *sp, qs_real z_dot,
                       qs_real z_ddot, qs_real jerk_correction, qs_real r_derivatives[3])
{
    const qs_real accel_error = z_ddot - sp->acceleration[2];
    const qs_real r_dot = sp->jerk[2] - a->k_z1 * accel_error
                          - a->k_z2 * (z_dot - sp->velocity[2]);
    r_derivatives[1] = r_dot;
    r_derivatives[2] = sp->snap[2] - a->k_z1 * (r_dot + jerk_correction - sp->jerk[2])
                       - a->k_z2 * accel_error;
}

/* eq. (2): u = m (g + r) / (cos(theta) cos(phi)). */
qs_real qs_thrust(const qs_vehicle_model *model, qs_real r, qs_real theta, qs_real phi)
{
    return qs_thrust_from_cosines(model, r, QS_COS(theta), QS_COS(phi));
}

/* eq. (4) for a reference psi_d(t), on s = e_psi_dot + beta_psi e_psi with
 * e_psi = psi - psi_d wrapped to (-pi, pi] (a path through +-pi turns the short way) and
 * e_psi_dot = psi_dot - psi_d_dot. Corrected: tau = psi_d_ddot - beta e_psi_dot - k_psi sw(s),
 * which gives s_dot = -k_psi sw(s) + Gamma_psi; printed (literal): tau = psi_d_ddot + e_psi_dot
 * - k_psi sw(s) (eq. 4 prints +psi_dot). sw is sgn as printed, or the chattering remedy. */
qs_real qs_yaw_torque(const qs_yaw_params *y, const qs_setpoint *sp, qs_real psi,
                      qs_real psi_dot, qs_real *surface)
{
    const qs_real rate_error = psi_dot - sp->yaw_rate;
    const qs_real s = rate_error + y->beta_psi * qs_wrap_pi(psi - sp->yaw);
    const qs_real damping = y->literal ? rate_error : -y->beta_psi * rate_error;
    if (surface)
        *surface = s;
    return damping - y->k_psi * qs_switch(&y->switching, s) + sp->yaw_acceleration;
}
