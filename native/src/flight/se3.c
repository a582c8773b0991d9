/* se3.c - the SE(3) geometric controller of Lee, Leok and McClamroch (2010) in the form of RotorPy
 * 3.0.0's SE3Control.update (quadsmc_flight.h):
 *   F_des = m (-kp e_x - kd e_v + x_ddot_d + g e_z),  e_x = x - x_d, e_v = v - v_d
 *   thrust = F_des . b3 (b3 = R e_z),  b3_des = F_des / |F_des|,  c1 = (cos yaw_d, sin yaw_d, 0)
 *   b2_des = b3_des x c1 / |.|,  b1_des = b2_des x b3_des,  R_des = [b1_des b2_des b3_des]
 *   e_R = 1/2 (R_des^T R - R^T R_des)^vee,  e_w = w - (0, 0, yaw_rate_d)
 *   M = J (-kp_att e_R - kd_att e_w) + w x J w
 * The desired rotation and e_R are geometric.c's (shared with the super-twisting controller); all
 * of it is written once over the lane type (lanes/se3_lane.h) and run here at one lane. */
#include "flight_internal.h"
#include "../lanes/se3_lane.h"

/* lanes/se3_lane.h at one lane */
void qs_se3_update(const qs_se3_params *p, const qs_vehicle_model *model,
                   const qs_measurement *m, const qs_setpoint *sp, qs_command *out)
{
    qs_lane_se3_update(p, model, m, sp, out);
}
