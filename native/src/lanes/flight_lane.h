/* flight_lane.h - what every controller over lanes reads and returns (lane.h): the measurement,
 * the set-point and the command, at one lane the scalar structs themselves (quadsmc_flight.h,
 * quadsmc_reference.h), at W lanes structs of the same field names whose reals are lanes (the
 * command's kind is the group's); and the functions libm computes for the scalar core (tanh,
 * atan, exp; cbrt and atan2 in float), called lane by lane on the same arguments, which keeps their
 * bits (the cube root and atan2 in double: lane_cbrt.h, lane_atan2.h).
 * Shared by the paper's laws (paper_laws_lane.h), the attitude kinematics (euler_lane.h), the
 * rigid body's measurement (rigid_body_lane.h) and SE(3) (se3_lane.h). */
#ifndef QUADSMC_FLIGHT_LANE_H
#define QUADSMC_FLIGHT_LANE_H

#include "../internal.h"
#include "lane.h"
#include "lane_atan2.h"
#include "lane_cbrt.h"

#if QS_W == 1
typedef qs_measurement qs_lane_measurement;
typedef qs_setpoint qs_lane_setpoint;
typedef qs_command qs_lane_command;
#else
typedef struct {
    qs_lane position[3], velocity[3], euler[3], euler_rate[3], rotation[9], body_rate[3],
        specific_force[3];
} qs_lane_measurement;

typedef struct {
    qs_lane position[3], velocity[3], acceleration[3], jerk[3], snap[3];
    qs_lane yaw, yaw_rate, yaw_acceleration;
} qs_lane_setpoint;

typedef struct {
    int kind;                    /* enum qs_command_kind, the group's */
    qs_lane thrust, torque[3];   /* see qs_command */
} qs_lane_command;
#endif

/* Lane k of a measurement and a set-point from the scalar structs, and lane k of a command back
 * (at one lane copies). */
static inline void qs_lane_measurement_put(qs_lane_measurement *d, int k, const qs_measurement *s)
{
#if QS_W == 1
    (void)k;
    *d = *s;
#else
    int i;
    for (i = 0; i < 3; ++i) {
        qs_lane_set(&d->position[i], k, s->position[i]);
        qs_lane_set(&d->velocity[i], k, s->velocity[i]);
        qs_lane_set(&d->euler[i], k, s->euler[i]);
        qs_lane_set(&d->euler_rate[i], k, s->euler_rate[i]);
        qs_lane_set(&d->body_rate[i], k, s->body_rate[i]);
        qs_lane_set(&d->specific_force[i], k, s->specific_force[i]);
    }
    for (i = 0; i < 9; ++i)
        qs_lane_set(&d->rotation[i], k, s->rotation[i]);
#endif
}

/* lane k of a measurement as the scalar struct */
static inline void qs_lane_measurement_get(const qs_lane_measurement *m, int k, qs_measurement *out)
{
#if QS_W == 1
    (void)k;
    *out = *m;
#else
    int i;
    for (i = 0; i < 3; ++i) {
        out->position[i] = qs_lane_get(m->position[i], k);
        out->velocity[i] = qs_lane_get(m->velocity[i], k);
        out->euler[i] = qs_lane_get(m->euler[i], k);
        out->euler_rate[i] = qs_lane_get(m->euler_rate[i], k);
        out->body_rate[i] = qs_lane_get(m->body_rate[i], k);
        out->specific_force[i] = qs_lane_get(m->specific_force[i], k);
    }
    for (i = 0; i < 9; ++i)
        out->rotation[i] = qs_lane_get(m->rotation[i], k);
#endif
}

static inline void qs_lane_setpoint_put(qs_lane_setpoint *d, int k, const qs_setpoint *s)
{
#if QS_W == 1
    (void)k;
    *d = *s;
#else
    int i;
    for (i = 0; i < 3; ++i) {
        qs_lane_set(&d->position[i], k, s->position[i]);
        qs_lane_set(&d->velocity[i], k, s->velocity[i]);
        qs_lane_set(&d->acceleration[i], k, s->acceleration[i]);
        qs_lane_set(&d->jerk[i], k, s->jerk[i]);
        qs_lane_set(&d->snap[i], k, s->snap[i]);
    }
    qs_lane_set(&d->yaw, k, s->yaw);
    qs_lane_set(&d->yaw_rate, k, s->yaw_rate);
    qs_lane_set(&d->yaw_acceleration, k, s->yaw_acceleration);
#endif
}

/* lane k of a set-point as the scalar struct */
static inline void qs_lane_setpoint_get(const qs_lane_setpoint *d, int k, qs_setpoint *out)
{
#if QS_W == 1
    (void)k;
    *out = *d;
#else
    int i;
    for (i = 0; i < 3; ++i) {
        out->position[i] = qs_lane_get(d->position[i], k);
        out->velocity[i] = qs_lane_get(d->velocity[i], k);
        out->acceleration[i] = qs_lane_get(d->acceleration[i], k);
        out->jerk[i] = qs_lane_get(d->jerk[i], k);
        out->snap[i] = qs_lane_get(d->snap[i], k);
    }
    out->yaw = qs_lane_get(d->yaw, k);
    out->yaw_rate = qs_lane_get(d->yaw_rate, k);
    out->yaw_acceleration = qs_lane_get(d->yaw_acceleration, k);
#endif
}

static inline void qs_lane_command_get(const qs_lane_command *c, int k, qs_command *out)
{
#if QS_W == 1
    (void)k;
    *out = *c;
#else
    int i;
    out->kind = c->kind;
    out->thrust = qs_lane_get(c->thrust, k);
    for (i = 0; i < 3; ++i)
        out->torque[i] = qs_lane_get(c->torque[i], k);
#endif
}

/* f applied to each lane: the scalar function's own bits */
#define QS_LANE_MAP1(f, x, out)                                                                  \
    do {                                                                                         \
        int qs_map_k_;                                                                           \
        for (qs_map_k_ = 0; qs_map_k_ < QS_W; ++qs_map_k_)                                       \
            qs_lane_set(&(out), qs_map_k_, f(qs_lane_get((x), qs_map_k_)));                     \
    } while (0)

/* f(x, y) lane by lane */
#define QS_LANE_MAP2(f, x, y, out)                                                               \
    do {                                                                                         \
        int qs_map_k_;                                                                           \
        for (qs_map_k_ = 0; qs_map_k_ < QS_W; ++qs_map_k_)                                       \
            qs_lane_set(&(out), qs_map_k_,                                                       \
                        f(qs_lane_get((x), qs_map_k_), qs_lane_get((y), qs_map_k_)));           \
    } while (0)

/* sgn(v) = (v > 0) - (v < 0), 0 for 0 and NaN: internal.h's qs_sgn, lane by lane */
#if QS_W == 1
#define qs_lane_sgn qs_sgn
#else
static inline qs_lane qs_lane_sgn(qs_lane v)
{
    return qs_lane_select(v > 0, qs_lane_splat(1),
                          qs_lane_select(v < 0, qs_lane_splat(-1), qs_lane_splat(0)));
}
#endif

/* in float (one lane) libm's cbrtf; in double lane_cbrt.h's, glibc's method over lanes */
#ifdef QS_USE_FLOAT
static inline qs_lane qs_lane_cbrt(qs_lane x) { qs_lane y = x; QS_LANE_MAP1(QS_CBRT, x, y); return y; }
#endif
static inline qs_lane qs_lane_tanh(qs_lane x) { qs_lane y = x; QS_LANE_MAP1(QS_TANH, x, y); return y; }
static inline qs_lane qs_lane_atan(qs_lane x) { qs_lane y = x; QS_LANE_MAP1(QS_ATAN, x, y); return y; }
static inline qs_lane qs_lane_exp(qs_lane x) { qs_lane y = x; QS_LANE_MAP1(QS_EXP, x, y); return y; }
/* atan2(y, x): in float (one lane) libm's atan2f; in double lane_atan2.h's */
#ifdef QS_USE_FLOAT
static inline qs_lane qs_lane_atan2(qs_lane y, qs_lane x) { qs_lane a = y; QS_LANE_MAP2(QS_ATAN2, y, x, a); return a; }
#endif

#endif /* QUADSMC_FLIGHT_LANE_H */
