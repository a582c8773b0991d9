/* altitude.c - the altitude law (eqs. 2, 3, 20) and the yaw law (eq. 4), for a reference:
 * lanes/paper_laws_lane.h at one lane. */
#include "flight_internal.h"
#include "../lanes/paper_laws_lane.h"

/* eq. (3) and eq. (20): r, r_dot, r_ddot for the reference */
void qs_altitude_law(const qs_altitude_params *a, const qs_setpoint *sp, qs_real z, qs_real z_dot,
                     qs_real r_derivatives[3])
{
    qs_lane_altitude_law(a, sp, z, z_dot, r_derivatives);
}

/* eq. (2): u = m (g + r) / (cos(theta) cos(phi)). */
qs_real qs_thrust(const qs_vehicle_model *model, qs_real r, qs_real theta, qs_real phi)
{
    return qs_thrust_from_cosines(model, r, QS_COS(theta), QS_COS(phi));
}

/* eq. (4); surface may be NULL */
qs_real qs_yaw_torque(const qs_yaw_params *y, const qs_setpoint *sp, qs_real psi,
                      qs_real psi_dot, qs_real *surface)
{
    qs_real s;
    const qs_real torque = qs_lane_yaw_torque(y, sp, psi, psi_dot, &s);
    if (surface)
        *surface = s;
    return torque;
}
