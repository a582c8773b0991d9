/* reference_lane.h - the periodic references (flight/reference.c: the constant set-point, RotorPy
 * 3.0.0's ThreeDCircularTraj and TwoDLissajous, a sinusoid per axis) written once over qs_lane
 * (lane.h), one flight per lane with its own parameters, the time the same for every lane:
 * reference.c's qs_reference_eval_split is this at one lane for those kinds, operation for
 * operation (native/tests/lanes checks the bits). The piecewise polynomials stay per flight
 * (reference.c): their piece search is data-dependent.
 *   circle:    x = cx + rx cos(2 pi fx t), y = cy + ry sin(2 pi fy t), z = cz + rz sin(2 pi fz t)
 *   Lissajous: x = x_offset + A sin(a t + delta), y = y_offset + B sin(b t), z = height
 *   sinusoids: p_i = center_i + amplitude_i sin(omega_i t + phase_i)
 * An axis with no radius, amplitude or frequency stands at its t = 0 value: both sides are
 * computed and selected lane by lane (the moving side skipped when every lane of the group
 * stands, which at one lane is the scalar branch). The phases are reduced in whole turns before
 * they are scaled to radians (qs_lane_phase_hz, qs_lane_phase_rad: internal.h's qs_phase_hz and
 * qs_phase_rad over lanes). */
#ifndef QUADSMC_REFERENCE_LANE_H
#define QUADSMC_REFERENCE_LANE_H

#include "flight_lane.h"
#include "lane_sincos.h"

#if QS_W > 1 && (defined(__FMA__) || defined(__AVX512F__))
#include <immintrin.h>
#endif

/* --- the phase reductions over lanes ---
 * internal.h's qs_floor, qs_phase_hz, qs_turns_rad and qs_phase_rad stay scalar functions of
 * their own and are not these at one lane: internal.h is compiled into the lane kernels too, where
 * qs_lane is a vector (as qs_mat3_inverse beside qs_lane_mat3_inverse, attitude_lane.h). These are
 * theirs in the same operations; at one lane qs_lane_floor is qs_floor and qs_lane_fma QS_FMA. */

/* a b + c rounded once. fma is exactly rounded, so the instructions and libm's fma (the lanes
 * where the ISA level has no FMA) give the same bits. */
#if QS_W == 1
static inline qs_lane qs_lane_fma(qs_lane a, qs_lane b, qs_lane c)
{
    return QS_FMA(a, b, c);
}
#elif defined(__AVX512F__) && QS_W == 8 && !defined(QS_USE_FLOAT)
static inline qs_lane qs_lane_fma(qs_lane a, qs_lane b, qs_lane c)
{
    return (qs_lane)_mm512_fmadd_pd((__m512d)a, (__m512d)b, (__m512d)c);
}
#elif defined(__FMA__) && QS_W == 4 && !defined(QS_USE_FLOAT)
static inline qs_lane qs_lane_fma(qs_lane a, qs_lane b, qs_lane c)
{
    return (qs_lane)_mm256_fmadd_pd((__m256d)a, (__m256d)b, (__m256d)c);
}
#elif defined(__FMA__) && QS_W == 2 && !defined(QS_USE_FLOAT)
static inline qs_lane qs_lane_fma(qs_lane a, qs_lane b, qs_lane c)
{
    return (qs_lane)_mm_fmadd_pd((__m128d)a, (__m128d)b, (__m128d)c);
}
#else
static inline qs_lane qs_lane_fma(qs_lane a, qs_lane b, qs_lane c)   /* lane by lane */
{
    qs_lane r = a;
    int k;
    for (k = 0; k < QS_W; ++k)
        qs_lane_set(&r, k, QS_FMA(qs_lane_get(a, k), qs_lane_get(b, k), qs_lane_get(c, k)));
    return r;
}
#endif

/* floor(x), exactly, internal.h's qs_floor lane by lane (signed zeros, whole values, values of
 * magnitude 2^(mantissa bits) or more, infinities and NaN come back as they are). At W lanes
 * without a conversion: r = (x + c) - c with c = 2^(mantissa bits) of the sign of x is x rounded
 * to a whole number (|x + c| lies where the spacing is 1), one above floor(x) where it exceeds x. */
#if QS_W == 1
static inline qs_lane qs_lane_floor(qs_lane x)
{
    return qs_floor(x);
}
#else
static inline qs_lane qs_lane_floor(qs_lane x)
{
    const qs_real big = 1 / QS_EPSILON;
    const qs_real_bits sign = (qs_real_bits)1 << QS_REAL_SIGN_SHIFT;
    const qs_lane_mask small = qs_lane_abs(x) < big;
    const qs_lane c = qs_lane_from_bits(qs_lane_as_bits(qs_lane_splat(big))
                                        | (qs_lane_as_bits(x) & sign));
    const qs_lane r = (x + c) - c;
    return qs_lane_select(small & (r != x), qs_lane_select(r > x, r - 1, r), x);
}
#endif

/* 2 pi f t for a frequency f in Hz at t = t_whole + t_fraction: 2 pi frac(f t) (qs_phase_hz) */
static inline qs_lane qs_lane_phase_hz(qs_lane f, qs_real t_whole, qs_real t_fraction)
{
    const qs_lane p = f * t_whole;
    const qs_lane e = qs_lane_fma(f, qs_lane_splat(t_whole), -p);   /* f t_whole = p + e */
    return 2 * QS_PI * ((p - qs_lane_floor(p)) + (e + f * t_fraction));
}

/* w t in turns for an angular rate w in rad/s: frac(w t / (2 pi)) (qs_turns_rad) */
static inline qs_lane qs_lane_turns_rad(qs_lane w, qs_real t_whole, qs_real t_fraction)
{
    const qs_lane p = w * t_whole;
    const qs_lane e = qs_lane_fma(w, qs_lane_splat(t_whole), -p);   /* w t_whole = p + e */
    const qs_lane q = p * QS_INV_TWO_PI_HI;
    const qs_lane g = qs_lane_fma(p, qs_lane_splat(QS_INV_TWO_PI_HI), -q);   /* p hi = q + g */
    const qs_lane rest = g + (e * QS_INV_TWO_PI_HI + p * QS_INV_TWO_PI_LO)
                         + w * t_fraction * QS_INV_TWO_PI_HI;
    return (q - qs_lane_floor(q)) + rest;
}

/* w t for an angular rate w in rad/s: 2 pi frac(w t / (2 pi)) (qs_phase_rad) */
static inline qs_lane qs_lane_phase_rad(qs_lane w, qs_real t_whole, qs_real t_fraction)
{
    return 2 * QS_PI * qs_lane_turns_rad(w, t_whole, t_fraction);
}

/* --- the reference: at one lane the scalar struct, at W lanes the fields of the covered kinds as
 *     lanes (the kind the group's) --- */
#if QS_W == 1
typedef qs_reference qs_lane_reference;
#else
typedef struct {
    int kind;   /* enum qs_reference_kind, the group's */
    qs_lane position[3], yaw;
    qs_lane center[3], radius[3], frequency[3];
    qs_lane amplitude[3], omega[3], phase[3];
    qs_lane A, B, a, b, delta, x_offset, y_offset, height;
} qs_lane_reference;
#endif

/* 1 for the kinds evaluated over lanes (the piecewise polynomials stay per flight) */
static inline int qs_lane_reference_covers(int kind)
{
    return kind == QS_REFERENCE_SETPOINT || kind == QS_REFERENCE_CIRCLE
           || kind == QS_REFERENCE_LISSAJOUS || kind == QS_REFERENCE_SINUSOIDS;
}

/* Lane k from the scalar struct (at one lane a copy); the kind is the group's: the last put. */
static inline void qs_lane_reference_put(qs_lane_reference *d, int k, const qs_reference *s)
{
#if QS_W == 1
    (void)k;
    *d = *s;
#else
    int i;
    d->kind = s->kind;
    for (i = 0; i < 3; ++i) {
        qs_lane_set(&d->position[i], k, s->position[i]);
        qs_lane_set(&d->center[i], k, s->center[i]);
        qs_lane_set(&d->radius[i], k, s->radius[i]);
        qs_lane_set(&d->frequency[i], k, s->frequency[i]);
        qs_lane_set(&d->amplitude[i], k, s->amplitude[i]);
        qs_lane_set(&d->omega[i], k, s->omega[i]);
        qs_lane_set(&d->phase[i], k, s->phase[i]);
    }
    qs_lane_set(&d->yaw, k, s->yaw);
    qs_lane_set(&d->A, k, s->A);
    qs_lane_set(&d->B, k, s->B);
    qs_lane_set(&d->a, k, s->a);
    qs_lane_set(&d->b, k, s->b);
    qs_lane_set(&d->delta, k, s->delta);
    qs_lane_set(&d->x_offset, k, s->x_offset);
    qs_lane_set(&d->y_offset, k, s->y_offset);
    qs_lane_set(&d->height, k, s->height);
#endif
}

/* 1 if every lane of the mask is set */
static inline int qs_lane_reference_all(qs_lane_mask mask)
{
    return !qs_lane_any(qs_lane_mask_not(mask));
}

/* The derivatives of one axis of a sinusoid offset + amplitude sin(phase) (cos(phase) when
 * use_cos), phase advancing at omega rad/s, from s = sin(phase), c = cos(phase): they cycle
 * sin -> cos -> -sin -> -cos with a factor omega each; 0 in the lanes that stand. */
static inline void qs_lane_reference_axis(qs_lane_setpoint *out, int axis, qs_lane_mask stand,
                                          qs_lane amplitude, qs_lane omega, qs_lane s, qs_lane c,
                                          int use_cos)
{
    const qs_lane zero = qs_lane_splat(0);
    const qs_lane a1 = amplitude * omega, a2 = a1 * omega, a3 = a2 * omega, a4 = a3 * omega;
    if (use_cos) {   /* offset + A cos(phase) */
        out->velocity[axis] = qs_lane_select(stand, zero, -a1 * s);
        out->acceleration[axis] = qs_lane_select(stand, zero, -a2 * c);
        out->jerk[axis] = qs_lane_select(stand, zero, a3 * s);
        out->snap[axis] = qs_lane_select(stand, zero, a4 * c);
    } else {         /* offset + A sin(phase) */
        out->velocity[axis] = qs_lane_select(stand, zero, a1 * c);
        out->acceleration[axis] = qs_lane_select(stand, zero, -a2 * s);
        out->jerk[axis] = qs_lane_select(stand, zero, -a3 * c);
        out->snap[axis] = qs_lane_select(stand, zero, a4 * s);
    }
}

/* An axis offset + amplitude sin(omega t + phase), standing at offset + amplitude sin(phase)
 * where amplitude or omega is 0 (the Lissajous' x and the sinusoids): one sine of the argument
 * selected. */
static inline void qs_lane_reference_sin_axis(qs_lane_setpoint *out, int axis, qs_lane offset,
                                              qs_lane amplitude, qs_lane omega, qs_lane phase,
                                              qs_real t_whole, qs_real t_fraction)
{
    const qs_lane_mask stand = (amplitude == 0) | (omega == 0);
    const int moving = !qs_lane_reference_all(stand);
    qs_lane arg = phase, s, c;
    if (moving)
        arg = qs_lane_select(stand, phase, qs_lane_phase_rad(omega, t_whole, t_fraction) + phase);
    qs_lane_sincos(arg, &s, &c);
    out->position[axis] = offset + amplitude * s;
    if (moving)
        qs_lane_reference_axis(out, axis, stand, amplitude, omega, s, c, 0);
}

/* RotorPy ThreeDCircularTraj: an axis with no radius or no frequency stands at its t = 0 value. */
static inline void qs_lane_reference_circle(const qs_lane_reference *r, qs_real t_whole,
                                            qs_real t_fraction, qs_lane_setpoint *out)
{
    int i;
    for (i = 0; i < 3; ++i) {
        const qs_lane f = r->frequency[i];
        const qs_lane_mask stand = (r->radius[i] == 0) | (f == 0);
        const qs_lane rest = r->center[i] + (i == 0 ? r->radius[i] : qs_lane_splat(0));
        qs_lane s, c;
        if (qs_lane_reference_all(stand)) {
            out->position[i] = rest;
            continue;
        }
        qs_lane_sincos(qs_lane_phase_hz(f, t_whole, t_fraction), &s, &c);
        out->position[i] = qs_lane_select(stand, rest, r->center[i] + r->radius[i] * (i == 0 ? c : s));
        qs_lane_reference_axis(out, i, stand, r->radius[i], 2 * QS_PI * f, s, c, i == 0);
    }
    out->yaw = r->yaw;
}

/* RotorPy TwoDLissajous: x stands at x_offset + A sin(delta) where A or a is 0, y at y_offset
 * where B or b is 0. */
static inline void qs_lane_reference_lissajous(const qs_lane_reference *r, qs_real t_whole,
                                               qs_real t_fraction, qs_lane_setpoint *out)
{
    const qs_lane_mask stand = (r->B == 0) | (r->b == 0);
    qs_lane_reference_sin_axis(out, 0, r->x_offset, r->A, r->a, r->delta, t_whole, t_fraction);
    if (qs_lane_reference_all(stand)) {
        out->position[1] = r->y_offset;
    } else {
        qs_lane s, c;
        qs_lane_sincos(qs_lane_phase_rad(r->b, t_whole, t_fraction), &s, &c);
        out->position[1] = qs_lane_select(stand, r->y_offset, r->y_offset + r->B * s);
        qs_lane_reference_axis(out, 1, stand, r->B, r->b, s, c, 0);
    }
    out->position[2] = r->height;
    out->yaw = r->yaw;
}

/* The setpoint of a reference of a covered kind at t = t_whole + t_fraction (the same for every
 * lane), every derivative the kind does not set 0; NaN throughout for a kind not covered. */
static inline void qs_lane_reference_eval_split(const qs_lane_reference *r, qs_real t_whole,
                                                qs_real t_fraction, qs_lane_setpoint *out)
{
    const qs_lane zero = qs_lane_splat(0), nan = qs_lane_splat((qs_real)NAN);
    const int covered = qs_lane_reference_covers(r->kind);
    const qs_lane fill = covered ? zero : nan;
    int i;
    for (i = 0; i < 3; ++i)
        out->position[i] = out->velocity[i] = out->acceleration[i] = out->jerk[i] = out->snap[i]
            = fill;
    out->yaw = out->yaw_rate = out->yaw_acceleration = fill;
    switch (r->kind) {
    case QS_REFERENCE_SETPOINT:
        for (i = 0; i < 3; ++i)
            out->position[i] = r->position[i];
        out->yaw = r->yaw;
        break;
    case QS_REFERENCE_CIRCLE:
        qs_lane_reference_circle(r, t_whole, t_fraction, out);
        break;
    case QS_REFERENCE_LISSAJOUS:
        qs_lane_reference_lissajous(r, t_whole, t_fraction, out);
        break;
    case QS_REFERENCE_SINUSOIDS:
        for (i = 0; i < 3; ++i)
            qs_lane_reference_sin_axis(out, i, r->center[i], r->amplitude[i], r->omega[i],
                                       r->phase[i], t_whole, t_fraction);
        out->yaw = r->yaw;
        break;
    default:
        break;
    }
}

/* the same at the time t */
static inline void qs_lane_reference_eval(const qs_lane_reference *r, qs_real t,
                                          qs_lane_setpoint *out)
{
    qs_lane_reference_eval_split(r, t, 0, out);
}

#endif /* QUADSMC_REFERENCE_LANE_H */
