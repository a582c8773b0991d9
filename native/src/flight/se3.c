/* se3.c - the SE(3) geometric controller of Lee, Leok and McClamroch (2010) in the form of RotorPy
 * 3.0.0's SE3Control.update (quadsmc_flight.h):
 *   F_des = m (-kp e_x - kd e_v + x_ddot_d + g e_z),  e_x = x - x_d, e_v = v - v_d
 *   thrust = F_des . b3 (b3 = R e_z),  b3_des = F_des / |F_des|,  c1 = (cos yaw_d, sin yaw_d, 0)
 *   b2_des = b3_des x c1 / |.|,  b1_des = b2_des x b3_des,  R_des = [b1_des b2_des b3_des]
 *   e_R = 1/2 (R_des^T R - R^T R_des)^vee,  e_w = w - (0, 0, yaw_rate_d)
 *   M = J (-kp_att e_R - kd_att e_w) + w x J w
 * The desired rotation and e_R are geometric.c's (shared with the super-twisting controller). */
#include "flight_internal.h"

void qs_se3_update(const qs_se3_params *p, const qs_vehicle_model *model,
                   const qs_measurement *m, const qs_setpoint *sp, qs_command *out)
{
    const qs_real *R = m->rotation, *w = m->body_rate;
    qs_real F[3], R_des[9], P[9], e_R[3], wanted[3];
    int i;
    for (i = 0; i < 3; ++i) {
        const qs_real e_x = m->position[i] - sp->position[i];
        const qs_real e_v = m->velocity[i] - sp->velocity[i];
        F[i] = model->mass * (-p->kp_position[i] * e_x - p->kd_position[i] * e_v
                              + sp->acceleration[i] + (i == 2 ? model->g : 0));
    }
    out->kind = QS_COMMAND_MOMENT;
    out->thrust = F[0] * R[2] + F[1] * R[5] + F[2] * R[8];
    qs_desired_rotation(F, sp->yaw, R, R_des);
    qs_attitude_error(R_des, R, e_R, P);
    for (i = 0; i < 3; ++i) {
        const qs_real e_w = w[i] - (i == 2 ? sp->yaw_rate : 0);
        wanted[i] = -p->kp_attitude * e_R[i] - p->kd_attitude * e_w;
    }
    qs_euler_moment(model->inertia, w, wanted, out->torque);
}
