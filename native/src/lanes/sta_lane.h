/* sta_lane.h - the super-twisting sliding mode controller (Levant 1993; flight/sta.c, whose header
 * states the law) over lanes (lane.h), one flight per lane with its own gains, model and integral
 * states: sta.c's qs_super_twisting and qs_sta_update are this at one lane, operation for
 * operation (native/tests/lanes checks the bits). The switching function's kind is the group's
 * (qs_lanes_group_fits); the desired rotation, e_R and Euler's equation are SE(3)'s (se3_lane.h,
 * euler_lane.h).
 *   u = -k1 |s|^(1/2) psi(s) + v,  v_dot = -k2 psi(s)
 *   position: s_p = e_v + lambda_p e_p,  a_des = a_d - lambda_p e_v + u_p,  F = m (a_des + g e_z)
 *   attitude: s_R = e_w + lambda_R e_R,  alpha = -lambda_R C e_w + u_R,  C = 1/2 (tr(P) I - P^T),
 *             M = J alpha + w x J w */
#ifndef QUADSMC_STA_LANE_H
#define QUADSMC_STA_LANE_H

#include "paper_laws_lane.h"   /* the switching functions (qs_lane_switch) */
#include "se3_lane.h"

#if QS_W == 1
typedef qs_sta_loop qs_lane_sta_loop;
typedef qs_sta_params qs_lane_sta_params;
#else
typedef struct {
    qs_lane k1, k2, lambda;
    qs_lane_switch_params switching;
} qs_lane_sta_loop;

typedef struct {
    qs_lane_sta_loop position, attitude;
} qs_lane_sta_params;
#endif

/* Lane k from the scalar gains (at one lane a copy). */
static inline void qs_lane_sta_params_put(qs_lane_sta_params *d, int k, const qs_sta_params *s)
{
#if QS_W == 1
    (void)k;
    *d = *s;
#else
    qs_lane_sta_loop *dl[2] = {&d->position, &d->attitude};
    const qs_sta_loop *sl[2] = {&s->position, &s->attitude};
    int i;
    for (i = 0; i < 2; ++i) {
        qs_lane_set(&dl[i]->k1, k, sl[i]->k1);
        qs_lane_set(&dl[i]->k2, k, sl[i]->k2);
        qs_lane_set(&dl[i]->lambda, k, sl[i]->lambda);
        qs_lane_switch_put(&dl[i]->switching, k, &sl[i]->switching);
    }
#endif
}

/* One super-twisting step: u = -k1 |s|^(1/2) psi(s) + v, then v advances by -k2 psi(s) dt. */
static inline qs_lane qs_lane_super_twisting(const qs_lane_sta_loop *loop, qs_lane s, qs_real dt,
                                             qs_lane *v)
{
    const qs_lane psi = qs_lane_switch(&loop->switching, s);
    const qs_lane u = -loop->k1 * qs_lane_sqrt(qs_lane_abs(s)) * psi + *v;
    *v -= loop->k2 * psi * dt;
    return u;
}

/* The tick of sta.c's qs_sta_update; diag (when not NULL) as flight_internal.h's
 * qs_diag_desired_attitude and the sliding variables. */
static inline void qs_lane_sta_update(const qs_lane_sta_params *p,
                                      const qs_lane_vehicle_model *model, qs_real dt,
                                      const qs_lane_measurement *m, const qs_lane_setpoint *sp,
                                      qs_lane v_position[3], qs_lane v_attitude[3],
                                      qs_lane_command *out, qs_lane diag[12])
{
    const qs_lane *R = m->rotation, *w = m->body_rate;
    const qs_lane lambda_p = p->position.lambda, lambda_R = p->attitude.lambda;
    qs_lane s_p[3], a_des[3], F[3], R_des[9], P[9], e_R[3], e_w[3], s_R[3], alpha[3];
    qs_lane half_trace;
    int i;
    for (i = 0; i < 3; ++i) {
        const qs_lane e_p = m->position[i] - sp->position[i];
        const qs_lane e_v = m->velocity[i] - sp->velocity[i];
        s_p[i] = e_v + lambda_p * e_p;
        a_des[i] = sp->acceleration[i] - lambda_p * e_v
                   + qs_lane_super_twisting(&p->position, s_p[i], dt, &v_position[i]);
        F[i] = model->mass * (a_des[i] + (i == 2 ? model->g : qs_lane_splat(0)));
    }
    out->kind = QS_COMMAND_MOMENT;
    out->thrust = F[0] * R[2] + F[1] * R[5] + F[2] * R[8];

    qs_lane_desired_rotation(F, sp->yaw, R, R_des);
    qs_lane_attitude_error(R_des, R, e_R, P);
    for (i = 0; i < 3; ++i)
        e_w[i] = w[i] - (i == 2 ? sp->yaw_rate : qs_lane_splat(0));
    /* C = 1/2 (tr(P) I - P^T), P = R_des^T R: alpha = -lambda_R C e_w + u_R */
    half_trace = QS_R(0.5) * (P[0] + P[4] + P[8]);
    for (i = 0; i < 3; ++i) {
        const qs_lane C_e_w = half_trace * e_w[i] - QS_R(0.5) * (P[i] * e_w[0] + P[3 + i] * e_w[1]
                                                                 + P[6 + i] * e_w[2]);
        s_R[i] = e_w[i] + lambda_R * e_R[i];
        alpha[i] = -lambda_R * C_e_w
                   + qs_lane_super_twisting(&p->attitude, s_R[i], dt, &v_attitude[i]);
    }
    qs_lane_euler_moment(model->inertia, w, alpha, out->torque);

    if (diag) {   /* qs_diag_desired_attitude, then the sliding variables */
        qs_lane_diag_desired_attitude(R_des, diag);
        diag[QS_DIAG_S_X] = s_p[0];
        diag[QS_DIAG_S_Y] = s_p[1];
        diag[QS_DIAG_S_PSI] = s_R[2];
        diag[QS_DIAG_E_X] = m->position[0] - sp->position[0];
        diag[QS_DIAG_E_Y] = m->position[1] - sp->position[1];
        diag[QS_DIAG_R] = a_des[2];
    }
}

#endif /* QUADSMC_STA_LANE_H */
