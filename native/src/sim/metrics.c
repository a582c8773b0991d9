/* metrics.c - streaming metrics: updated one sample at a time, so batch runs need no trajectory.
 * The updates are lanes/metrics_lane.h at one lane (the batch kernel runs the same code over W
 * flights); here the lane states are these very structs. */
#include "sim_internal.h"
#include "../lanes/metrics_lane.h"

void qs_axis_metrics_init(qs_axis_metrics *m, qs_real reference, qs_real initial_value)
{
    m->reference = reference;
    m->step = reference - initial_value;
    m->band_2 = QS_R(0.02) * QS_FABS(m->step);
    m->band_5 = QS_R(0.05) * QS_FABS(m->step);
    m->step_sign = qs_sgn(m->step);
    m->t_first = m->t_prev = 0;
    m->abs_prev = m->e_last = 0;
    m->iae = m->ise = m->itae = 0;
    m->settled_since_2 = m->settled_since_5 = -1;
    m->peak_beyond = 0;
    m->max_abs = 0;
    m->n = 0;
}

/* IAE, ISE, ITAE by the trapezoidal rule on the samples; the settling bands, the overshoot, the
 * largest error (qs_axis_lanes_update) */
void qs_axis_metrics_update(qs_axis_metrics *m, qs_real t, qs_real value, qs_real reference)
{
    qs_axis_lanes_update(m, t, value, reference);
}

void qs_axis_metrics_finish(const qs_axis_metrics *m, qs_axis_result *out)
{
    const qs_real duration = m->t_prev - m->t_first;
    const qs_real abs_step = QS_FABS(m->step);
    out->iae = m->iae;
    out->ise = m->ise;
    out->itae = m->itae;
    out->rmse = duration > 0 ? QS_SQRT(m->ise / duration) : QS_FABS(m->e_last);
    out->settling_time_2pct = m->settled_since_2;
    out->settling_time_5pct = m->settled_since_5;
    out->overshoot_pct = abs_step > 0 ? 100 * m->peak_beyond / abs_step : 0;
    out->final_error = m->e_last;
    out->max_abs_error = m->max_abs;
}

void qs_control_metrics_init(qs_control_metrics *m, qs_real offset)
{
    m->offset = offset;
    m->t_prev = m->v_prev = m->t_first = 0;
    m->effort = m->total_variation = 0;
    m->sign_changes = 0;
    m->last_sign = 0;
    m->n = 0;
}

/* effort under the zero-order hold, total variation, sign changes (qs_control_lanes_update) */
void qs_control_metrics_update(qs_control_metrics *m, qs_real t, qs_real value)
{
    qs_control_lanes_update(m, t, value);
}

void qs_control_metrics_finish(const qs_control_metrics *m, qs_control_result *out)
{
    const qs_real duration = m->t_prev - m->t_first;
    out->effort = m->effort;
    out->total_variation = m->total_variation;
    out->sign_changes_per_s = duration > 0 ? (qs_real)m->sign_changes / duration : 0;
}

void qs_tracking_metrics_init(qs_tracking_metrics *m)
{
    m->max_position2 = m->yaw_ise = m->yaw_e_prev = m->yaw_max = 0;
    m->t_first = m->t_prev = 0;
    m->n = m->ticks = m->saturated_ticks = 0;
}

/* One sample of the position error e (m) and the yaw error (rad, wrapped there)
 * (qs_tracking_lanes_update) */
void qs_tracking_metrics_update(qs_tracking_metrics *m, qs_real t, const qs_real e[3],
                                qs_real yaw_error)
{
    qs_tracking_lanes_update(m, t, e, yaw_error);
}

/* The tracking block; the 3-D RMS comes from the three axes' ISE (same samples, same rule). */
void qs_tracking_metrics_finish(const qs_tracking_metrics *m, const qs_axis_metrics *x,
                                const qs_axis_metrics *y, const qs_axis_metrics *z,
                                qs_tracking_result *out)
{
    const qs_real duration = m->t_prev - m->t_first;
    const qs_real ise = x->ise + y->ise + z->ise;
    out->rms_position = duration > 0 ? QS_SQRT(ise / duration) : QS_SQRT(m->max_position2);
    out->max_position = QS_SQRT(m->max_position2);
    out->rms_yaw = duration > 0 ? QS_SQRT(m->yaw_ise / duration) : QS_FABS(m->yaw_e_prev);
    out->max_yaw = m->yaw_max;
    out->saturated_fraction = m->ticks > 0 ? (qs_real)m->saturated_ticks / (qs_real)m->ticks : 0;
}
