/* reference.c - reference trajectories and their flat outputs (quadsmc_reference.h): the constant
 * set-point, RotorPy 3.0.0's ThreeDCircularTraj and TwoDLissajous, a sinusoid per axis, and
 * piecewise polynomials, with
 * exact derivatives up to snap (yaw up to its acceleration). The phases of the sinusoids are wrapped
 * in whole turns (internal.h) so that a float build keeps its accuracy on long flights. */
#include "flight_internal.h"
#include "../lanes/reference_lane.h"

#define QS_PIECEWISE_MAX_DEGREE 15

static void clear_setpoint(qs_setpoint *out)
{
    int i;
    for (i = 0; i < 3; ++i)
        out->position[i] = out->velocity[i] = out->acceleration[i] = out->jerk[i] = out->snap[i] = 0;
    out->yaw = out->yaw_rate = out->yaw_acceleration = 0;
}

static void fill_nan(qs_setpoint *out)
{
    const qs_real nan = (qs_real)NAN;
    int i;
    for (i = 0; i < 3; ++i)
        out->position[i] = out->velocity[i] = out->acceleration[i] = out->jerk[i] = out->snap[i] = nan;
    out->yaw = out->yaw_rate = out->yaw_acceleration = nan;
}

/* The set-point, the circle, the Lissajous and the sinusoids (RotorPy ThreeDCircularTraj:
 * x = cx + rx cos(2 pi fx t), y = cy + ry sin(2 pi fy t), z = cz + rz sin(2 pi fz t); RotorPy
 * TwoDLissajous: x = x_offset + A sin(a t + delta), y = y_offset + B sin(b t), z = height;
 * sinusoids: p_i = center_i + amplitude_i sin(omega_i t + phase_i); an axis with no radius,
 * amplitude or frequency stands at its t = 0 value; the derivatives of a sinusoid cycle
 * sin -> cos -> -sin -> -cos with a factor omega each) are written once over the lane type
 * (lanes/reference_lane.h) and run here at one lane. */

/* p(tau) = sum_k c_k tau^k and its first four derivatives by Horner's scheme carried to the
 * derivatives: d_j accumulates p^(j)(tau) / j!. */
static void horner4(const qs_real *c, int degree, qs_real tau, qs_real value[5])
{
    qs_real d0 = c[degree], d1 = 0, d2 = 0, d3 = 0, d4 = 0;
    int k;
    for (k = degree - 1; k >= 0; --k) {
        d4 = d4 * tau + d3;
        d3 = d3 * tau + d2;
        d2 = d2 * tau + d1;
        d1 = d1 * tau + d0;
        d0 = d0 * tau + c[k];
    }
    value[0] = d0;
    value[1] = d1;
    value[2] = 2 * d2;
    value[3] = 6 * d3;
    value[4] = 24 * d4;
}

/* The same to the second derivative (yaw). */
static void horner2(const qs_real *c, int degree, qs_real tau, qs_real value[3])
{
    qs_real d0 = c[degree], d1 = 0, d2 = 0;
    int k;
    for (k = degree - 1; k >= 0; --k) {
        d2 = d2 * tau + d1;
        d1 = d1 * tau + d0;
        d0 = d0 * tau + c[k];
    }
    value[0] = d0;
    value[1] = d1;
    value[2] = 2 * d2;
}

/* p(tau) alone (the held end points). */
static qs_real horner0(const qs_real *c, int degree, qs_real tau)
{
    qs_real d0 = c[degree];
    int k;
    for (k = degree - 1; k >= 0; --k)
        d0 = d0 * tau + c[k];
    return d0;
}

/* The piece i with breaks[i] <= t < breaks[i + 1] (the last piece for t = breaks[n]), by bisection;
 * t within [breaks[0], breaks[n]]. */
static size_t find_piece(const qs_real *breaks, size_t n, qs_real t)
{
    size_t lo = 0, hi = n;
    while (hi - lo > 1) {
        const size_t mid = lo + (hi - lo) / 2;
        if (t >= breaks[mid])
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

/* Piecewise polynomial of the header: piece i, axis a is sum_k c_k (t - t_i)^k; before t_0 and after
 * t_n the nearer end point is held with zero derivatives. */
static void eval_piecewise(const qs_reference *r, qs_real t_whole, qs_real t_fraction,
                           qs_setpoint *out)
{
    const size_t n = r->n_segments;
    const int degree = r->degree;
    const size_t stride = (size_t)degree + 1;
    const qs_real t = t_whole + t_fraction;
    const qs_real *c;
    size_t i;
    qs_real tau;
    int axis, hold;
    if (n == 0 || r->breaks == NULL || r->coefficients == NULL || degree < 0
        || degree > QS_PIECEWISE_MAX_DEGREE) {
        fill_nan(out);
        return;
    }
    if (t < r->breaks[0]) {
        i = 0;
        tau = 0;
        hold = 1;
    } else if (t > r->breaks[n]) {
        i = n - 1;
        tau = r->breaks[n] - r->breaks[n - 1];
        hold = 1;
    } else {
        i = find_piece(r->breaks, n, t);
        tau = (t_whole - r->breaks[i]) + t_fraction;
        hold = 0;
    }
    c = r->coefficients + i * 4 * stride;
    if (hold) {   /* the setpoint was cleared: derivatives stay zero */
        for (axis = 0; axis < 3; ++axis)
            out->position[axis] = horner0(c + (size_t)axis * stride, degree, tau);
        out->yaw = horner0(c + 3 * stride, degree, tau);
        return;
    }
    for (axis = 0; axis < 3; ++axis) {
        qs_real value[5];
        horner4(c + (size_t)axis * stride, degree, tau, value);
        out->position[axis] = value[0];
        out->velocity[axis] = value[1];
        out->acceleration[axis] = value[2];
        out->jerk[axis] = value[3];
        out->snap[axis] = value[4];
    }
    {
        qs_real value[3];
        horner2(c + 3 * stride, degree, tau, value);
        out->yaw = value[0];
        out->yaw_rate = value[1];
        out->yaw_acceleration = value[2];
    }
}

void qs_reference_eval_split(const qs_reference *reference, qs_real t_whole, qs_real t_fraction,
                             qs_setpoint *out)
{
    if (qs_lane_reference_covers(reference->kind)) {   /* lanes/reference_lane.h at one lane */
        qs_lane_reference_eval_split(reference, t_whole, t_fraction, out);
        return;
    }
    clear_setpoint(out);
    if (reference->kind == QS_REFERENCE_PIECEWISE)
        eval_piecewise(reference, t_whole, t_fraction, out);
    else
        fill_nan(out);
}

void qs_reference_eval(const qs_reference *reference, qs_real t, qs_setpoint *out)
{
    qs_reference_eval_split(reference, t, 0, out);
}

static int all_finite(const qs_real *v, size_t n)
{
    size_t i;
    for (i = 0; i < n; ++i)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

const char *qs_reference_check(const qs_reference *r)
{
    switch (r->kind) {
    case QS_REFERENCE_SETPOINT:
        if (!all_finite(r->position, 3) || !isfinite(r->yaw))
            return "setpoint: position and yaw must be finite";
        return NULL;
    case QS_REFERENCE_CIRCLE:
        if (!all_finite(r->center, 3) || !all_finite(r->radius, 3) || !all_finite(r->frequency, 3)
            || !isfinite(r->yaw))
            return "circle: center, radius, frequency and yaw must be finite";
        return NULL;
    case QS_REFERENCE_SINUSOIDS:
        if (!all_finite(r->center, 3) || !all_finite(r->amplitude, 3) || !all_finite(r->omega, 3)
            || !all_finite(r->phase, 3) || !isfinite(r->yaw))
            return "sinusoids: center, amplitude, omega, phase and yaw must be finite";
        return NULL;
    case QS_REFERENCE_LISSAJOUS: {
        const qs_real p[9] = {r->A, r->B, r->a, r->b, r->delta, r->x_offset, r->y_offset,
                              r->height, r->yaw};
        if (!all_finite(p, 9))
            return "lissajous: A, B, a, b, delta, x_offset, y_offset, height and yaw must be finite";
        return NULL;
    }
    case QS_REFERENCE_PIECEWISE: {
        size_t i;
        if (r->n_segments == 0)
            return "piecewise: no segments";
        if (r->degree < 0 || r->degree > QS_PIECEWISE_MAX_DEGREE)
            return "piecewise: degree must be 0 .. 15";
        if (r->breaks == NULL || r->coefficients == NULL)
            return "piecewise: breaks and coefficients must be given";
        if (!all_finite(r->breaks, r->n_segments + 1))
            return "piecewise: breaks must be finite";
        for (i = 0; i < r->n_segments; ++i)
            if (!(r->breaks[i + 1] > r->breaks[i]))
                return "piecewise: breaks must increase strictly";
        if (!all_finite(r->coefficients, r->n_segments * 4 * ((size_t)r->degree + 1)))
            return "piecewise: coefficients must be finite";
        return NULL;
    }
    default:
        return "unknown reference kind";
    }
}
