/* metrics.c - streaming metrics: updated one sample at a time, so batch runs need no trajectory. */
#include "sim_internal.h"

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

/* A sample is outside a band when |e| >= fraction |step| (the rule of python-control's
 * step_info); the settling time is the first sample after the last one outside. */
static void update_band(qs_real *settled_since, qs_real abs_e, qs_real band, qs_real t)
{
    if (abs_e >= band)
        *settled_since = -1;
    else if (*settled_since < 0)
        *settled_since = t;
}

/* IAE, ISE, ITAE by the trapezoidal rule on the samples; e = value - reference, the reference
 * at the sample's time. */
void qs_axis_metrics_update(qs_axis_metrics *m, qs_real t, qs_real value, qs_real reference)
{
    const qs_real e = value - reference;
    const qs_real abs_e = QS_FABS(e);
    const qs_real beyond = e * m->step_sign;

    if (m->n == 0) {
        m->t_first = t;
    } else {
        const qs_real half_h = QS_R(0.5) * (t - m->t_prev);
        m->iae += half_h * (abs_e + m->abs_prev);
        m->ise += half_h * (e * e + m->e_last * m->e_last);
        m->itae += half_h * (t * abs_e + m->t_prev * m->abs_prev);
    }
    update_band(&m->settled_since_2, abs_e, m->band_2, t);
    update_band(&m->settled_since_5, abs_e, m->band_5, t);
    if (beyond > m->peak_beyond)
        m->peak_beyond = beyond;
    if (abs_e > m->max_abs)
        m->max_abs = abs_e;
    m->t_prev = t;
    m->abs_prev = abs_e;
    m->e_last = e;
    m->n += 1;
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

/* Effort integrates (v - offset)^2 exactly under the zero-order hold: each value holds until the
 * next sample. Sign changes count flips of sgn(v - offset), zeros skipped. */
void qs_control_metrics_update(qs_control_metrics *m, qs_real t, qs_real value)
{
    const qs_real w = value - m->offset;
    const int sign = (w > 0) - (w < 0);
    if (m->n == 0) {
        m->t_first = t;
    } else {
        const qs_real held = m->v_prev - m->offset;
        m->effort += (t - m->t_prev) * held * held;
        m->total_variation += QS_FABS(value - m->v_prev);
    }
    if (sign != 0) {
        if (m->last_sign != 0 && sign != m->last_sign)
            m->sign_changes += 1;
        m->last_sign = sign;
    }
    m->t_prev = t;
    m->v_prev = value;
    m->n += 1;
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

/* One sample of the position error e (m) and the yaw error (rad, wrapped here). */
void qs_tracking_metrics_update(qs_tracking_metrics *m, qs_real t, const qs_real e[3],
                                qs_real yaw_error)
{
    const qs_real e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    const qs_real y = qs_wrap_pi(yaw_error);
    if (m->n == 0)
        m->t_first = t;
    else
        m->yaw_ise += QS_R(0.5) * (t - m->t_prev) * (y * y + m->yaw_e_prev * m->yaw_e_prev);
    if (e2 > m->max_position2)
        m->max_position2 = e2;
    if (QS_FABS(y) > m->yaw_max)
        m->yaw_max = QS_FABS(y);
    m->yaw_e_prev = y;
    m->t_prev = t;
    m->n += 1;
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
