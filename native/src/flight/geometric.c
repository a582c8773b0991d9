/* geometric.c - the attitude of the geometric controllers (Lee, Leok and McClamroch 2010, in the
 * form of RotorPy 3.0.0's SE3Control), shared by SE(3) (se3.c) and the super-twisting controller
 * (sta.c): the rotation that points the body z axis along a wanted force and heads along a yaw,
 * and the attitude error on SO(3).
 *   b3_des = F / |F|,  c1 = (cos yaw_d, sin yaw_d, 0)
 *   b2_des = b3_des x c1 / |.|,  b1_des = b2_des x b3_des,  R_des = [b1_des b2_des b3_des]
 *   e_R = 1/2 (P - P^T)^vee,  P = R_des^T R
 * Two fallbacks where RotorPy divides by zero (and returns NaN):
 *   - F = 0 (no wanted thrust direction): b3_des = b3, the current thrust axis, so the
 *     attitude error comes from yaw alone;
 *   - b3_des parallel to c1 (|b3_des x c1| <= sqrt(epsilon)): b2_des is the heading's
 *     horizontal y axis c2 = (-sin yaw_d, cos yaw_d, 0) made orthogonal to b3_des,
 *     normalise(c2 - (c2 . b3_des) b3_des), which is c2 itself when b3_des = c1 exactly. */
#include "flight_internal.h"
#include "../lanes/se3_lane.h"

/* lanes/se3_lane.h at one lane (both fallbacks computed and selected, the same bits as the
 * branches) */
void qs_desired_rotation(const qs_real force[3], qs_real yaw, const qs_real R[9],
                         qs_real R_des[9])
{
    qs_lane_desired_rotation(force, yaw, R, R_des);
}

void qs_attitude_error(const qs_real R_des[9], const qs_real R[9], qs_real e_R[3], qs_real P[9])
{
    qs_lane_attitude_error(R_des, R, e_R, P);
}
