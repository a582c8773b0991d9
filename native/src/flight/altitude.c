/* altitude.c - the altitude law (eqs. 2, 3, 20) and the yaw law (eq. 4). */
#include "flight_internal.h"

/* eq. (3) with the two gains of Table 1, and eq. (20) in its consistent form: with the nominal
 * z_ddot = r (eq. 5c), r_dot = -k_z1 r - k_z2 z_dot and r_ddot = -k_z1 r_dot - k_z2 r. */
void qs_altitude_law(const qs_altitude_params *a, qs_real z_d, qs_real z, qs_real z_dot,
                     qs_real r_derivatives[3])
{
    const qs_real r = -a->k_z1 * z_dot - a->k_z2 * (z - z_d);
    const qs_real r_dot = -a->k_z1 * r - a->k_z2 * z_dot;
    r_derivatives[0] = r;
    r_derivatives[1] = r_dot;
    r_derivatives[2] = -a->k_z1 * r_dot - a->k_z2 * r;
}

/* eq. (2): u = m (g + r) / (cos(theta) cos(phi)). */
qs_real qs_thrust(const qs_plant_params *plant, qs_real r, qs_real theta, qs_real phi)
{
    return qs_thrust_from_cosines(plant, r, QS_COS(theta), QS_COS(phi));
}

static qs_real sgn(qs_real v)
{
    return (v > 0) - (v < 0);
}

/* eq. (4) on the surface s = psi_dot + beta (psi - psi_d). Printed (literal):
 * tau = psi_dot - k_psi sgn(s); corrected: tau = -beta psi_dot - k_psi sgn(s), which gives
 * s_dot = -k_psi sgn(s) + Gamma_psi. */
qs_real qs_yaw_torque(const qs_yaw_params *y, qs_real psi_d, qs_real psi, qs_real psi_dot,
                      qs_real *surface)
{
    const qs_real s = psi_dot + y->beta_psi * (psi - psi_d);
    const qs_real damping = y->literal ? psi_dot : -y->beta_psi * psi_dot;
    if (surface)
        *surface = s;
    return damping - y->k_psi * sgn(s);
}
