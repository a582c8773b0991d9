/* se3_lane.h - the SE(3) geometric controller (Lee, Leok and McClamroch 2010, in the form of
 * RotorPy 3.0.0's SE3Control) over lanes (lane.h), one flight per lane with its own gains and
 * vehicle model: flight/se3.c's qs_se3_update and geometric.c's qs_desired_rotation and
 * qs_attitude_error are this at one lane, operation for operation (native/tests/lanes checks the
 * bits).
 *   F_des = m (-kp e_x - kd e_v + x_ddot_d + g e_z),  e_x = x - x_d, e_v = v - v_d
 *   thrust = F_des . b3 (b3 = R e_z),  b3_des = F_des / |F_des|,  c1 = (cos yaw_d, sin yaw_d, 0)
 *   b2_des = b3_des x c1 / |.|,  b1_des = b2_des x b3_des,  R_des = [b1_des b2_des b3_des]
 *   e_R = 1/2 (P - P^T)^vee,  P = R_des^T R,  e_w = w - (0, 0, yaw_rate_d)
 *   M = J (-kp_att e_R - kd_att e_w) + w x J w
 * geometric.c's two fallbacks (F = 0: b3_des = b3; b3_des parallel to c1: b2_des from
 * c2 = (-sin yaw_d, cos yaw_d, 0)) are computed in every lane and selected lane by lane. */
#ifndef QUADSMC_SE3_LANE_H
#define QUADSMC_SE3_LANE_H

#include "euler_lane.h"

/* --- the gains and the vehicle model: at one lane the scalar structs, at W lanes structs of the
 *     same field names whose reals are lanes --- */
#if QS_W == 1
typedef qs_se3_params qs_lane_se3_params;
typedef qs_vehicle_model qs_lane_vehicle_model;
#else
typedef struct {
    qs_lane kp_position[3], kd_position[3], kp_attitude, kd_attitude;
} qs_lane_se3_params;

typedef struct {
    qs_lane mass, g, inertia[9];
} qs_lane_vehicle_model;
#endif

/* Lane k from the scalar structs (at one lane copies). */
static inline void qs_lane_se3_params_put(qs_lane_se3_params *d, int k, const qs_se3_params *s)
{
#if QS_W == 1
    (void)k;
    *d = *s;
#else
    int i;
    for (i = 0; i < 3; ++i) {
        qs_lane_set(&d->kp_position[i], k, s->kp_position[i]);
        qs_lane_set(&d->kd_position[i], k, s->kd_position[i]);
    }
    qs_lane_set(&d->kp_attitude, k, s->kp_attitude);
    qs_lane_set(&d->kd_attitude, k, s->kd_attitude);
#endif
}

static inline void qs_lane_vehicle_model_put(qs_lane_vehicle_model *d, int k,
                                             const qs_vehicle_model *s)
{
#if QS_W == 1
    (void)k;
    *d = *s;
#else
    int i;
    qs_lane_set(&d->mass, k, s->mass);
    qs_lane_set(&d->g, k, s->g);
    for (i = 0; i < 9; ++i)
        qs_lane_set(&d->inertia[i], k, s->inertia[i]);
#endif
}

/* --- the attitude (geometric.c) --- */

/* R_des (row-major, columns b1_des, b2_des, b3_des) that points b3 along force and heads along
 * yaw: b3_des = F / |F| (the current b3 of R where |F|^2 > 0 fails: F = 0 or NaN), b2_des =
 * b3_des x c1 / |.| (where |.| <= sqrt(epsilon), normalise(c2 - (c2 . b3_des) b3_des)). */
static inline void qs_lane_desired_rotation(const qs_lane force[3], qs_lane yaw,
                                            const qs_lane R[9], qs_lane R_des[9])
{
    const qs_lane b3[3] = {R[2], R[5], R[8]};
    qs_lane cy, sy, c1[3], c2[3], b3_des[3], b2_des[3], b2_side[3], b1_des[3], norm2, norm,
        norm_side, along, length;
    qs_lane_mask thrust, crossed;
    int i;
    qs_lane_sincos(yaw, &sy, &cy);
    c1[0] = cy;
    c1[1] = sy;
    c1[2] = qs_lane_splat(0);
    norm2 = force[0] * force[0] + force[1] * force[1] + force[2] * force[2];
    thrust = norm2 > 0;
    length = qs_lane_sqrt(qs_lane_select(thrust, norm2, qs_lane_splat(1)));
    for (i = 0; i < 3; ++i)
        b3_des[i] = qs_lane_select(thrust, force[i] / length, b3[i]);
    qs_lane_cross3(b3_des, c1, b2_des);
    norm = qs_lane_sqrt(b2_des[0] * b2_des[0] + b2_des[1] * b2_des[1] + b2_des[2] * b2_des[2]);
    crossed = norm > QS_SQRT(QS_EPSILON);
    /* the fallback, in every lane: c2 made orthogonal to b3_des */
    c2[0] = -sy;
    c2[1] = cy;
    c2[2] = qs_lane_splat(0);
    along = c2[0] * b3_des[0] + c2[1] * b3_des[1] + c2[2] * b3_des[2];
    for (i = 0; i < 3; ++i)
        b2_side[i] = c2[i] - along * b3_des[i];
    norm_side = qs_lane_sqrt(b2_side[0] * b2_side[0] + b2_side[1] * b2_side[1]
                             + b2_side[2] * b2_side[2]);
    for (i = 0; i < 3; ++i)
        b2_des[i] = qs_lane_select(crossed, b2_des[i], b2_side[i])
                    / qs_lane_select(crossed, norm, norm_side);
    qs_lane_cross3(b2_des, b3_des, b1_des);
    for (i = 0; i < 3; ++i) {
        R_des[3 * i + 0] = b1_des[i];
        R_des[3 * i + 1] = b2_des[i];
        R_des[3 * i + 2] = b3_des[i];
    }
}

/* e_R = 1/2 (P - P^T)^vee with P = R_des^T R (also returned) */
static inline void qs_lane_attitude_error(const qs_lane R_des[9], const qs_lane R[9],
                                          qs_lane e_R[3], qs_lane P[9])
{
    int i, j;
    /* P_ij = b_i_des . (column j of R) */
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            P[i * 3 + j] = R_des[i] * R[j] + R_des[3 + i] * R[3 + j] + R_des[6 + i] * R[6 + j];
    /* vee of S = (P - P^T) / 2: (-S12, S02, -S01) */
    e_R[0] = QS_R(0.5) * (P[7] - P[5]);
    e_R[1] = QS_R(0.5) * (P[2] - P[6]);
    e_R[2] = QS_R(0.5) * (P[3] - P[1]);
}

/* --- the controller (se3.c): the force, the thrust along b3, R_des, e_R, e_w and M --- */
static inline void qs_lane_se3_update(const qs_lane_se3_params *p,
                                      const qs_lane_vehicle_model *model,
                                      const qs_lane_measurement *m, const qs_lane_setpoint *sp,
                                      qs_lane_command *out)
{
    const qs_lane *R = m->rotation, *w = m->body_rate;
    qs_lane F[3], R_des[9], P[9], e_R[3], wanted[3];
    int i;
    for (i = 0; i < 3; ++i) {
        const qs_lane e_x = m->position[i] - sp->position[i];
        const qs_lane e_v = m->velocity[i] - sp->velocity[i];
        F[i] = model->mass * (-p->kp_position[i] * e_x - p->kd_position[i] * e_v
                              + sp->acceleration[i] + (i == 2 ? model->g : qs_lane_splat(0)));
    }
    out->kind = QS_COMMAND_MOMENT;
    out->thrust = F[0] * R[2] + F[1] * R[5] + F[2] * R[8];
    qs_lane_desired_rotation(F, sp->yaw, R, R_des);
    qs_lane_attitude_error(R_des, R, e_R, P);
    for (i = 0; i < 3; ++i) {
        const qs_lane e_w = w[i] - (i == 2 ? sp->yaw_rate : qs_lane_splat(0));
        wanted[i] = -p->kp_attitude * e_R[i] - p->kd_attitude * e_w;
    }
    qs_lane_euler_moment(model->inertia, w, wanted, out->torque);
}

#endif /* QUADSMC_SE3_LANE_H */
