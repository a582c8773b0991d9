/* metrics_lane.h - the streaming metrics (sim/metrics.c, sim.c's qs_sim_metrics_update) written
 * once over lanes: one update per step for QS_W flights side by side (docs/lanes.md).
 *
 * At QS_W = 1 the lane states ARE the public scalar structs (qs_axis_metrics ...,
 * quadsmc.h), so that metrics.c and sim.c call this code on their own structs at no extra cost
 * and give the bits they always gave. At QS_W > 1 the lane states have the same field names,
 * each a qs_lane, except what is the same for every flight of a group: the sample times (t_first,
 * t_prev) and the sample count n, since all of a group's flights are sampled at the same times
 * and a flight that leaves the domain is taken out (qs_run_metrics_lanes_get) before its lane
 * stops meaning anything. The integer counters that differ per flight (sign_changes, last_sign)
 * are lanes of exact small integers in double. Every branch on the data of the scalar code is a
 * select on the same comparison, so a lane takes the scalar path's values bit for bit; the
 * control ticks (tracking.ticks, saturated_ticks) are not here: the kernel's ticks count them
 * over lanes (fly_lanes_ticks.h's tick_close) and give them to a flight at its end.
 */
#ifndef QUADSMC_METRICS_LANE_H
#define QUADSMC_METRICS_LANE_H

#include "../internal.h"
#include "../sim/sim_internal.h"
#include "lane.h"
#include "wrap_pi_lane.h"

#if QS_W == 1

typedef qs_axis_metrics qs_axis_lanes;
typedef qs_control_metrics qs_control_lanes;
typedef qs_tracking_metrics qs_tracking_lanes;
typedef qs_run_metrics qs_run_metrics_lanes;

/* one more where the mask is set */
static inline void qs_lane_count(long *counter, qs_lane_mask mask)
{
    *counter += mask != 0;
}

/* the sign of a command, -1, 0 or 1: an int at one lane (qs_control_metrics.last_sign) */
typedef int qs_lane_sign;

/* w's sign where w is not zero (nor NaN), else the last one */
static inline qs_lane_sign qs_lane_sign_next(qs_lane w, qs_lane_sign last)
{
    return w > 0 ? 1 : (w < 0 ? -1 : last);
}

/* w of the other sign than a last sign of -1 or 1 (false for a last sign of 0, w = 0 or NaN) */
static inline qs_lane_mask qs_lane_sign_flips(qs_lane w, qs_lane_sign last)
{
    return w * (qs_real)last < 0;
}

#else /* QS_W > 1 */

/* qs_axis_metrics, lane by lane (field for field; the times and n are the group's) */
typedef struct {
    qs_lane reference, step, band_2, band_5, step_sign;
    qs_real t_first, t_prev;
    qs_lane abs_prev, iae, ise, itae, settled_since_2, settled_since_5, peak_beyond, max_abs,
        e_last;
    long n;
} qs_axis_lanes;

/* qs_control_metrics, lane by lane */
typedef struct {
    qs_lane offset;
    qs_real t_prev;
    qs_lane v_prev;
    qs_real t_first;
    qs_lane effort, total_variation;
    qs_lane sign_changes;   /* a count, exact in double */
    qs_lane last_sign;      /* -1, 0 or 1 */
    long n;
} qs_control_lanes;

/* qs_tracking_metrics, lane by lane, without the control ticks */
typedef struct {
    qs_lane max_position2, yaw_ise, yaw_e_prev, yaw_max;
    qs_real t_first, t_prev;
    long n;
} qs_tracking_lanes;

typedef struct {
    qs_axis_lanes x, y, z, psi;
    qs_control_lanes u, tau_theta, tau_phi, tau_psi;
    qs_tracking_lanes tracking;
} qs_run_metrics_lanes;

static inline void qs_lane_count(qs_lane *counter, qs_lane_mask mask)
{
    *counter += qs_lane_select(mask, qs_lane_splat(1), qs_lane_splat(0));
}

/* the sign of a command, -1, 0 or 1, lane by lane (sgn; 0 for NaN) */
typedef qs_lane qs_lane_sign;

static inline qs_lane_sign qs_lane_sign_next(qs_lane w, qs_lane_sign last)
{
    return qs_lane_select(w > 0, qs_lane_splat(1), qs_lane_select(w < 0, qs_lane_splat(-1), last));
}

static inline qs_lane_mask qs_lane_sign_flips(qs_lane w, qs_lane_sign last)
{
    return w * last < 0;
}

#endif /* QS_W */

/* A sample is outside a band when |e| >= fraction |step| (the rule of python-control's
 * step_info); the settling time is the first sample after the last one outside. */
static inline qs_lane qs_lane_metrics_band(qs_lane settled_since, qs_lane abs_e, qs_lane band,
                                           qs_real t)
{
    return qs_lane_select(abs_e >= band, qs_lane_splat(-1),
                          qs_lane_select(settled_since < 0, qs_lane_splat(t), settled_since));
}

/* A sample's time t and its interval from the one before (h = t - t_prev, and h / 2), or that
 * it is the first (n = 0): every part of a flight's metrics is sampled at the same times, so a
 * flight's update takes them once (qs_run_metrics_lanes_update), with the same bits as each
 * part from its own t_prev. */
typedef struct {
    qs_real t, h, half_h;
    int first;
} qs_metrics_sample;

static inline qs_metrics_sample qs_metrics_sample_at(qs_real t, qs_real t_prev, long n)
{
    qs_metrics_sample s;
    s.t = t;
    s.first = n == 0;
    s.h = t - t_prev;
    s.half_h = QS_R(0.5) * s.h;
    return s;
}

/* One sample of a regulated axis (metrics.c's qs_axis_metrics_update): IAE, ISE, ITAE by the
 * trapezoidal rule on the samples; e = value - reference, the reference at the sample's time. */
QS_LANE_STEP void qs_axis_lanes_sample(qs_axis_lanes *m, qs_metrics_sample s, qs_lane value,
                                       qs_lane reference)
{
    const qs_real t = s.t;
    const qs_lane e = value - reference;
    const qs_lane abs_e = qs_lane_abs(e);
    const qs_lane beyond = e * m->step_sign;

    if (s.first) {
        m->t_first = t;
    } else {
        m->iae += s.half_h * (abs_e + m->abs_prev);
        m->ise += s.half_h * (e * e + m->e_last * m->e_last);
        m->itae += s.half_h * (t * abs_e + m->t_prev * m->abs_prev);
    }
    m->settled_since_2 = qs_lane_metrics_band(m->settled_since_2, abs_e, m->band_2, t);
    m->settled_since_5 = qs_lane_metrics_band(m->settled_since_5, abs_e, m->band_5, t);
    m->peak_beyond = qs_lane_select(beyond > m->peak_beyond, beyond, m->peak_beyond);
    m->max_abs = qs_lane_select(abs_e > m->max_abs, abs_e, m->max_abs);
    m->t_prev = t;
    m->abs_prev = abs_e;
    m->e_last = e;
    m->n += 1;
}

static inline void qs_axis_lanes_update(qs_axis_lanes *m, qs_real t, qs_lane value,
                                        qs_lane reference)
{
    qs_axis_lanes_sample(m, qs_metrics_sample_at(t, m->t_prev, m->n), value, reference);
}

/* One sample of an input (metrics.c's qs_control_metrics_update): the effort integrates
 * (v - offset)^2 exactly under the zero-order hold (each value holds until the next sample); the
 * sign changes count flips of sgn(v - offset), zeros skipped. */
static inline void qs_control_lanes_sample(qs_control_lanes *m, qs_metrics_sample s,
                                           qs_lane value)
{
    const qs_lane w = value - m->offset;

    if (s.first) {
        m->t_first = s.t;
    } else {
        const qs_lane held = m->v_prev - m->offset;
        m->effort += s.h * held * held;
        m->total_variation += qs_lane_abs(value - m->v_prev);
    }
    qs_lane_count(&m->sign_changes, qs_lane_sign_flips(w, m->last_sign));
    m->last_sign = qs_lane_sign_next(w, m->last_sign);
    m->t_prev = s.t;
    m->v_prev = value;
    m->n += 1;
}

static inline void qs_control_lanes_update(qs_control_lanes *m, qs_real t, qs_lane value)
{
    qs_control_lanes_sample(m, qs_metrics_sample_at(t, m->t_prev, m->n), value);
}

/* One sample of the position error e (m) and the yaw error (rad, wrapped here)
 * (metrics.c's qs_tracking_metrics_update). */
static inline void qs_tracking_lanes_sample(qs_tracking_lanes *m, qs_metrics_sample s,
                                            const qs_lane e[3], qs_lane yaw_error)
{
    const qs_lane e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    const qs_lane y = qs_lane_wrap_pi(yaw_error);
    const qs_lane abs_y = qs_lane_abs(y);

    if (s.first)
        m->t_first = s.t;
    else
        m->yaw_ise += s.half_h * (y * y + m->yaw_e_prev * m->yaw_e_prev);
    m->max_position2 = qs_lane_select(e2 > m->max_position2, e2, m->max_position2);
    m->yaw_max = qs_lane_select(abs_y > m->yaw_max, abs_y, m->yaw_max);
    m->yaw_e_prev = y;
    m->t_prev = s.t;
    m->n += 1;
}

static inline void qs_tracking_lanes_update(qs_tracking_lanes *m, qs_real t, const qs_lane e[3],
                                            qs_lane yaw_error)
{
    qs_tracking_lanes_sample(m, qs_metrics_sample_at(t, m->t_prev, m->n), e, yaw_error);
}

/* One sample of a flight (sim.c's qs_sim_metrics_update): the state x (paper's 12-state), the
 * set-point's position and yaw, the command in the paper's units; the sample's interval from x's
 * metrics (every part's t_prev and n are the same). */
static inline void qs_run_metrics_lanes_update(qs_run_metrics_lanes *m, qs_real t,
                                               const qs_lane x[12], const qs_lane position[3],
                                               qs_lane yaw, const qs_lane in[4])
{
    const qs_metrics_sample s = qs_metrics_sample_at(t, m->x.t_prev, m->x.n);
    qs_lane e[3];

    e[0] = x[QS_X] - position[0];
    e[1] = x[QS_Y] - position[1];
    e[2] = x[QS_Z] - position[2];
    qs_axis_lanes_sample(&m->x, s, x[QS_X], position[0]);
    qs_axis_lanes_sample(&m->y, s, x[QS_Y], position[1]);
    qs_axis_lanes_sample(&m->z, s, x[QS_Z], position[2]);
    qs_axis_lanes_sample(&m->psi, s, x[QS_PSI], yaw);
    qs_tracking_lanes_sample(&m->tracking, s, e, x[QS_PSI] - yaw);
    qs_control_lanes_sample(&m->u, s, in[QS_U]);
    qs_control_lanes_sample(&m->tau_theta, s, in[QS_TAU_THETA]);
    qs_control_lanes_sample(&m->tau_phi, s, in[QS_TAU_PHI]);
    qs_control_lanes_sample(&m->tau_psi, s, in[QS_TAU_PSI]);
}

/* --- a flight in and out of its lane: lane k of m from / to the scalar qs_run_metrics; the
 * group-wide fields (times, n) are written by put and taken by get; the control ticks are left
 * alone both ways (the kernel's ticks keep them: ticks_of_lane). --- */

#if QS_W == 1

/* (the lane state's own control ticks are never read: get leaves the flight's alone) */
static inline void qs_run_metrics_lanes_put(qs_run_metrics_lanes *m, int k,
                                            const qs_run_metrics *in)
{
    (void)k;
    *m = *in;
}

static inline void qs_run_metrics_lanes_get(const qs_run_metrics_lanes *m, int k,
                                            qs_run_metrics *out)
{
    const long ticks = out->tracking.ticks, saturated = out->tracking.saturated_ticks;
    (void)k;
    *out = *m;
    out->tracking.ticks = ticks;
    out->tracking.saturated_ticks = saturated;
}

#else /* QS_W > 1 */

static inline void qs_axis_lanes_put(qs_axis_lanes *m, int k, const qs_axis_metrics *in)
{
    qs_lane_set(&m->reference, k, in->reference);
    qs_lane_set(&m->step, k, in->step);
    qs_lane_set(&m->band_2, k, in->band_2);
    qs_lane_set(&m->band_5, k, in->band_5);
    qs_lane_set(&m->step_sign, k, in->step_sign);
    m->t_first = in->t_first;
    m->t_prev = in->t_prev;
    qs_lane_set(&m->abs_prev, k, in->abs_prev);
    qs_lane_set(&m->iae, k, in->iae);
    qs_lane_set(&m->ise, k, in->ise);
    qs_lane_set(&m->itae, k, in->itae);
    qs_lane_set(&m->settled_since_2, k, in->settled_since_2);
    qs_lane_set(&m->settled_since_5, k, in->settled_since_5);
    qs_lane_set(&m->peak_beyond, k, in->peak_beyond);
    qs_lane_set(&m->max_abs, k, in->max_abs);
    qs_lane_set(&m->e_last, k, in->e_last);
    m->n = in->n;
}

static inline void qs_axis_lanes_get(const qs_axis_lanes *m, int k, qs_axis_metrics *out)
{
    out->reference = qs_lane_get(m->reference, k);
    out->step = qs_lane_get(m->step, k);
    out->band_2 = qs_lane_get(m->band_2, k);
    out->band_5 = qs_lane_get(m->band_5, k);
    out->step_sign = qs_lane_get(m->step_sign, k);
    out->t_first = m->t_first;
    out->t_prev = m->t_prev;
    out->abs_prev = qs_lane_get(m->abs_prev, k);
    out->iae = qs_lane_get(m->iae, k);
    out->ise = qs_lane_get(m->ise, k);
    out->itae = qs_lane_get(m->itae, k);
    out->settled_since_2 = qs_lane_get(m->settled_since_2, k);
    out->settled_since_5 = qs_lane_get(m->settled_since_5, k);
    out->peak_beyond = qs_lane_get(m->peak_beyond, k);
    out->max_abs = qs_lane_get(m->max_abs, k);
    out->e_last = qs_lane_get(m->e_last, k);
    out->n = m->n;
}

static inline void qs_control_lanes_put(qs_control_lanes *m, int k, const qs_control_metrics *in)
{
    qs_lane_set(&m->offset, k, in->offset);
    m->t_prev = in->t_prev;
    qs_lane_set(&m->v_prev, k, in->v_prev);
    m->t_first = in->t_first;
    qs_lane_set(&m->effort, k, in->effort);
    qs_lane_set(&m->total_variation, k, in->total_variation);
    qs_lane_set(&m->sign_changes, k, (qs_real)in->sign_changes);
    qs_lane_set(&m->last_sign, k, (qs_real)in->last_sign);
    m->n = in->n;
}

static inline void qs_control_lanes_get(const qs_control_lanes *m, int k, qs_control_metrics *out)
{
    out->offset = qs_lane_get(m->offset, k);
    out->t_prev = m->t_prev;
    out->v_prev = qs_lane_get(m->v_prev, k);
    out->t_first = m->t_first;
    out->effort = qs_lane_get(m->effort, k);
    out->total_variation = qs_lane_get(m->total_variation, k);
    out->sign_changes = (long)qs_lane_get(m->sign_changes, k);
    out->last_sign = (int)qs_lane_get(m->last_sign, k);
    out->n = m->n;
}

static inline void qs_tracking_lanes_put(qs_tracking_lanes *m, int k,
                                         const qs_tracking_metrics *in)
{
    qs_lane_set(&m->max_position2, k, in->max_position2);
    qs_lane_set(&m->yaw_ise, k, in->yaw_ise);
    qs_lane_set(&m->yaw_e_prev, k, in->yaw_e_prev);
    qs_lane_set(&m->yaw_max, k, in->yaw_max);
    m->t_first = in->t_first;
    m->t_prev = in->t_prev;
    m->n = in->n;
}

static inline void qs_tracking_lanes_get(const qs_tracking_lanes *m, int k,
                                         qs_tracking_metrics *out)
{
    out->max_position2 = qs_lane_get(m->max_position2, k);
    out->yaw_ise = qs_lane_get(m->yaw_ise, k);
    out->yaw_e_prev = qs_lane_get(m->yaw_e_prev, k);
    out->yaw_max = qs_lane_get(m->yaw_max, k);
    out->t_first = m->t_first;
    out->t_prev = m->t_prev;
    out->n = m->n;
}

static inline void qs_run_metrics_lanes_put(qs_run_metrics_lanes *m, int k,
                                            const qs_run_metrics *in)
{
    qs_axis_lanes_put(&m->x, k, &in->x);
    qs_axis_lanes_put(&m->y, k, &in->y);
    qs_axis_lanes_put(&m->z, k, &in->z);
    qs_axis_lanes_put(&m->psi, k, &in->psi);
    qs_control_lanes_put(&m->u, k, &in->u);
    qs_control_lanes_put(&m->tau_theta, k, &in->tau_theta);
    qs_control_lanes_put(&m->tau_phi, k, &in->tau_phi);
    qs_control_lanes_put(&m->tau_psi, k, &in->tau_psi);
    qs_tracking_lanes_put(&m->tracking, k, &in->tracking);
}

/* The metrics of the flight in lane k as the scalar core holds them (then qs_sim_metrics_finish):
 * at its exit from the domain, or at the end. */
static inline void qs_run_metrics_lanes_get(const qs_run_metrics_lanes *m, int k,
                                            qs_run_metrics *out)
{
    qs_axis_lanes_get(&m->x, k, &out->x);
    qs_axis_lanes_get(&m->y, k, &out->y);
    qs_axis_lanes_get(&m->z, k, &out->z);
    qs_axis_lanes_get(&m->psi, k, &out->psi);
    qs_control_lanes_get(&m->u, k, &out->u);
    qs_control_lanes_get(&m->tau_theta, k, &out->tau_theta);
    qs_control_lanes_get(&m->tau_phi, k, &out->tau_phi);
    qs_control_lanes_get(&m->tau_psi, k, &out->tau_psi);
    qs_tracking_lanes_get(&m->tracking, k, &out->tracking);
}

#endif /* QS_W */

#endif /* QUADSMC_METRICS_LANE_H */
