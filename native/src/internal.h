/* internal.h - small numeric helpers shared by the flight and simulation code of the core (not part
 * of the public API). Flight code: it includes the flight headers only. */
#ifndef QUADSMC_INTERNAL_H
#define QUADSMC_INTERNAL_H

#include "quadsmc_controller.h"

/* sgn(v) in {-1, 0, 1} */
static inline qs_real qs_sgn(qs_real v)
{
    return (qs_real)((v > 0) - (v < 0));
}

/* exp, expm1, tanh, log and x^e (x >= 0) that never write errno, and sin and cos, the same bits at
 * every lane width and ISA level (flight/elementary.c, lanes/lane_sincos.h). */
qs_real qs_exp(qs_real x);
qs_real qs_expm1(qs_real x);
qs_real qs_tanh(qs_real x);
qs_real qs_log(qs_real x);
qs_real qs_pow_positive(qs_real x, qs_real e);
qs_real qs_sin(qs_real x);
qs_real qs_cos(qs_real x);
void qs_sincos(qs_real x, qs_real *s, qs_real *c);

/* cbrt in double: glibc's method over lanes (lanes/lane_cbrt.h) at one lane, glibc's bits on every
 * platform and the batch kernels' at every level; in float libm's cbrtf (newlib's writes no
 * errno) */
#ifndef QS_USE_FLOAT
qs_real qs_cbrt(qs_real x);
#undef QS_CBRT
#define QS_CBRT qs_cbrt
#endif

/* atan2 in double: the core's own (lanes/lane_atan2.h) at one lane, the batch kernels' bits at
 * every level and on every platform; in float libm's atan2f */
#ifndef QS_USE_FLOAT
qs_real qs_atan2(qs_real y, qs_real x);
#undef QS_ATAN2
#define QS_ATAN2 qs_atan2
#endif

/* sin and cos on every path, both builds: the core's own (lanes/lane_sincos.h), not libm's, so
 * that a flight gives the same bits alone, in any group of lanes and at any ISA level (docs/lanes.md),
 * and whatever the platform's libm. */
#undef QS_SIN
#undef QS_COS
#define QS_SIN qs_sin
#define QS_COS qs_cos

/* The core's math in float, the build for a flight computer: these instead of libm's, whose exp,
 * expm1, tanh, log and pow may write errno (newlib's do: its global reentrancy structure)
 * (docs/embedded.md). Double, the host simulator's precision, keeps libm's for these. */
#ifdef QS_USE_FLOAT
#undef QS_EXP
#undef QS_EXPM1
#undef QS_TANH
#undef QS_LOG
#undef QS_POW
#define QS_EXP qs_exp
#define QS_EXPM1 qs_expm1
#define QS_TANH qs_tanh
#define QS_LOG qs_log
#define QS_POW qs_pow_positive
#endif

/* x^e for x >= 0, with the exponents of the paper's laws (1/2, 3/2 of Table 1; the thirds of
 * p/q = 5/3) by sqrt and cbrt, several times cheaper than pow. */
static inline qs_real qs_pow_nonneg(qs_real x, qs_real e)
{
    const qs_real third = QS_R(1.0) / 3;
    if (e == QS_R(0.5))
        return QS_SQRT(x);
    if (e == QS_R(1.5))
        return x * QS_SQRT(x);
    if (e == 1)
        return x;
    if (e == 2)
        return x * x;
    if (QS_FABS(e - third) < QS_R(1e-12))
        return QS_CBRT(x);
    if (QS_FABS(e - 5 * third) < QS_R(1e-12)) {
        const qs_real c = QS_CBRT(x);
        return x * c * c;
    }
    return QS_POW(x, e);
}

/* sign-preserving power sig^a(v) = |v|^a sgn(v); sig^0 is sgn */
static inline qs_real qs_sig(qs_real v, qs_real a)
{
    if (v == 0)
        return 0;
    if (a == 0)
        return qs_sgn(v);
    return qs_pow_nonneg(QS_FABS(v), a) * qs_sgn(v);
}

/* saturation sat(v) = clamp(v, -1, 1) */
static inline qs_real qs_sat(qs_real v)
{
    return v > 1 ? 1 : (v < -1 ? -1 : v);
}

/* floor(x), exactly, without a library call (the phase reductions below run at every tick; on a
 * Cortex-M4 floorf is a function of some 30 instructions, this a conversion and a compare). A
 * value of magnitude 2^(mantissa bits) or more is whole already; whole values, signed zeros,
 * infinities and NaN come back as they are. */
static inline qs_real qs_floor(qs_real x)
{
    qs_real whole;
    if (!(QS_FABS(x) < 1 / QS_EPSILON))
        return x;
#ifdef QS_USE_FLOAT
    whole = (qs_real)(long)x;        /* |x| < 2^23 fits a long */
#else
    whole = (qs_real)(long long)x;   /* |x| < 2^52 fits a long long */
#endif
    if (whole == x)
        return x;
    return whole > x ? whole - 1 : whole;
}

/* An angle (difference) wrapped to (-pi, pi]; angles already in it are returned unchanged. */
static inline qs_real qs_wrap_pi(qs_real a)
{
    const qs_real two_pi = 2 * QS_PI;
    if (a > QS_PI || a <= -QS_PI) {
        a -= two_pi * qs_floor((a + QS_PI) / two_pi);   /* [-pi, pi) up to rounding */
        if (a <= -QS_PI)
            a += two_pi;
        else if (a > QS_PI)
            a -= two_pi;
    }
    return a;
}

/* --- 3-vectors and 3x3 matrices (row-major), for the attitude kinematics and the rigid body --- */

/* A^-1 by the adjugate, A^-1 = adj(A) / det(A); returns det(A) (the inverse is not written when
 * it is 0). The vector products are attitude_lane.h's (qs_lane_cross3, qs_lane_mat3_vec, ...),
 * which scalar code calls at one lane. */
static inline qs_real qs_mat3_inverse(const qs_real A[9], qs_real inverse[9])
{
    const qs_real c00 = A[4] * A[8] - A[5] * A[7];
    const qs_real c01 = A[5] * A[6] - A[3] * A[8];
    const qs_real c02 = A[3] * A[7] - A[4] * A[6];
    const qs_real det = A[0] * c00 + A[1] * c01 + A[2] * c02;
    qs_real r;
    if (det == 0)
        return det;
    r = 1 / det;
    inverse[0] = c00 * r;
    inverse[1] = (A[2] * A[7] - A[1] * A[8]) * r;
    inverse[2] = (A[1] * A[5] - A[2] * A[4]) * r;
    inverse[3] = c01 * r;
    inverse[4] = (A[0] * A[8] - A[2] * A[6]) * r;
    inverse[5] = (A[2] * A[3] - A[0] * A[5]) * r;
    inverse[6] = c02 * r;
    inverse[7] = (A[1] * A[6] - A[0] * A[7]) * r;
    inverse[8] = (A[0] * A[4] - A[1] * A[3]) * r;
    return det;
}

/* 1 / (2 pi) as the sum of two qs_reals (Cody and Waite): the first rounded, the second the rest. */
#ifdef QS_USE_FLOAT
#define QS_INV_TWO_PI_HI QS_R(0.15915493667125702)
#define QS_INV_TWO_PI_LO QS_R(6.4206382432985265e-09)
#else
#define QS_INV_TWO_PI_HI QS_R(0.15915494309189535)
#define QS_INV_TWO_PI_LO QS_R(-9.839338337591243e-18)
#endif

/* The phase of a sinusoid at the time t = t_whole + t_fraction, reduced to whole turns before it is
 * scaled to radians, so that it keeps the precision of qs_real however long the flight (issue 12: in
 * float, 2 pi f t computed directly is off by 1e-3 rad at t = 10,000 s). The product rate t_whole is
 * split exactly into p + e by a fused multiply-add (Dekker's two-product), the whole turns are
 * dropped from the large part exactly (floor) and the small parts are added after; the result lies
 * in [0, 2 pi] up to rounding. fma writes no errno (fmod may), and qs_floor calls nothing. */

/* 2 pi f t for a frequency f in Hz: 2 pi frac(f t). */
static inline qs_real qs_phase_hz(qs_real f, qs_real t_whole, qs_real t_fraction)
{
    const qs_real p = f * t_whole;
    const qs_real e = QS_FMA(f, t_whole, -p);           /* f t_whole = p + e */
    return 2 * QS_PI * ((p - qs_floor(p)) + (e + f * t_fraction));
}

/* w t in turns for an angular rate w in rad/s: frac(w t / (2 pi)) (in [0, 1] up to rounding), with
 * 1 / (2 pi) = hi + lo. */
static inline qs_real qs_turns_rad(qs_real w, qs_real t_whole, qs_real t_fraction)
{
    const qs_real p = w * t_whole;
    const qs_real e = QS_FMA(w, t_whole, -p);           /* w t_whole = p + e */
    const qs_real q = p * QS_INV_TWO_PI_HI;
    const qs_real g = QS_FMA(p, QS_INV_TWO_PI_HI, -q);  /* p hi = q + g */
    const qs_real rest = g + (e * QS_INV_TWO_PI_HI + p * QS_INV_TWO_PI_LO)
                         + w * t_fraction * QS_INV_TWO_PI_HI;
    return (q - qs_floor(q)) + rest;
}

/* w t for an angular rate w in rad/s: 2 pi frac(w t / (2 pi)). */
static inline qs_real qs_phase_rad(qs_real w, qs_real t_whole, qs_real t_fraction)
{
    return 2 * QS_PI * qs_turns_rad(w, t_whole, t_fraction);
}

#endif /* QUADSMC_INTERNAL_H */
