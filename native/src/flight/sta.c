/* sta.c - the super-twisting sliding mode controller (Levant 1993; quadsmc_flight.h,
 * docs/controllers.md). Each loop drives its sliding variables to zero with
 *   u = -k1 |s|^(1/2) psi(s) + v,  v_dot = -k2 psi(s)
 * (psi = sgn, or the boundary layer sat(s/phi), tanh(s/phi) of qs_switch), which, for
 * s_dot = u + d with |d_dot| <= L, reaches s = s_dot = 0 in finite time when k2 > L and
 * k1^2 >= 4 L (k2 + L) / (k2 - L) (the condition quadsmc.scenario checks on load); v converges to
 * -d, the lumped disturbance.
 *   position, per world axis: s_p = e_v + lambda_p e_p (e_p = p - p_d, e_v = v - v_d), and
 *     a_des = a_d - lambda_p e_v + u_p makes s_p_dot = u_p + d_p;
 *     F = m (a_des + g e_z), thrust = F . b3 (the current body z axis, as SE(3));
 *   attitude, per body axis: R_des from F and yaw_d (geometric.c, as SE(3)), e_R its SO(3) error,
 *     e_w = w - (0, 0, yaw_rate_d), s_R = e_w + lambda_R e_R; with e_R_dot = C e_w,
 *     C = 1/2 (tr(P) I - P^T), P = R_des^T R (Lee et al. 2010, for a constant R_des),
 *     alpha = -lambda_R C e_w + u_R makes s_R_dot = u_R + d_R, and M = J alpha + w x J w.
 * Written once over the lane type (lanes/sta_lane.h) and run here at one lane. */
#include "flight_internal.h"
#include "../lanes/sta_lane.h"

/* lanes/sta_lane.h at one lane */
qs_real qs_super_twisting(const qs_sta_loop *loop, qs_real s, qs_real dt, qs_real *v)
{
    return qs_lane_super_twisting(loop, s, dt, v);
}

void qs_sta_update(const qs_sta_params *p, const qs_vehicle_model *model, qs_real dt,
                   const qs_measurement *m, const qs_setpoint *sp, qs_real v_position[3],
                   qs_real v_attitude[3], qs_command *out, qs_real diag[12])
{
    qs_lane_sta_update(p, model, dt, m, sp, v_position, v_attitude, out, diag);
}
