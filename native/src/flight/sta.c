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
 *     alpha = -lambda_R C e_w + u_R makes s_R_dot = u_R + d_R, and M = J alpha + w x J w. */
#include "flight_internal.h"

qs_real qs_super_twisting(const qs_sta_loop *loop, qs_real s, qs_real dt, qs_real *v)
{
    const qs_real psi = qs_switch(&loop->switching, s);
    const qs_real u = -loop->k1 * QS_SQRT(QS_FABS(s)) * psi + *v;
    *v -= loop->k2 * psi * dt;
    return u;
}

void qs_sta_update(const qs_sta_params *p, const qs_vehicle_model *model, qs_real dt,
                   const qs_measurement *m, const qs_setpoint *sp, qs_real v_position[3],
                   qs_real v_attitude[3], qs_command *out, qs_real diag[12])
{
    const qs_real *R = m->rotation, *w = m->body_rate;
    const qs_real lambda_p = p->position.lambda, lambda_R = p->attitude.lambda;
    qs_real s_p[3], a_des[3], F[3], R_des[9], P[9], e_R[3], e_w[3], s_R[3], alpha[3];
    qs_real half_trace;
    int i;
    for (i = 0; i < 3; ++i) {
        const qs_real e_p = m->position[i] - sp->position[i];
        const qs_real e_v = m->velocity[i] - sp->velocity[i];
        s_p[i] = e_v + lambda_p * e_p;
        a_des[i] = sp->acceleration[i] - lambda_p * e_v
                   + qs_super_twisting(&p->position, s_p[i], dt, &v_position[i]);
        F[i] = model->mass * (a_des[i] + (i == 2 ? model->g : 0));
    }
    out->kind = QS_COMMAND_MOMENT;
    out->thrust = F[0] * R[2] + F[1] * R[5] + F[2] * R[8];

    qs_desired_rotation(F, sp->yaw, R, R_des);
    qs_attitude_error(R_des, R, e_R, P);
    for (i = 0; i < 3; ++i)
        e_w[i] = w[i] - (i == 2 ? sp->yaw_rate : 0);
    /* C = 1/2 (tr(P) I - P^T), P = R_des^T R: alpha = -lambda_R C e_w + u_R */
    half_trace = QS_R(0.5) * (P[0] + P[4] + P[8]);
    for (i = 0; i < 3; ++i) {
        const qs_real C_e_w = half_trace * e_w[i] - QS_R(0.5) * (P[i] * e_w[0] + P[3 + i] * e_w[1]
                                                                 + P[6 + i] * e_w[2]);
        s_R[i] = e_w[i] + lambda_R * e_R[i];
        alpha[i] = -lambda_R * C_e_w
                   + qs_super_twisting(&p->attitude, s_R[i], dt, &v_attitude[i]);
    }
    qs_euler_moment(model->inertia, w, alpha, out->torque);

    if (diag) {
        qs_diag_desired_attitude(R_des, diag);
        diag[QS_DIAG_S_X] = s_p[0];
        diag[QS_DIAG_S_Y] = s_p[1];
        diag[QS_DIAG_S_PSI] = s_R[2];
        diag[QS_DIAG_E_X] = m->position[0] - sp->position[0];
        diag[QS_DIAG_E_Y] = m->position[1] - sp->position[1];
        diag[QS_DIAG_R] = a_des[2];
    }
}
