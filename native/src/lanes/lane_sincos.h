/* lane_sincos.h - sin and cos of qs_lane, branch-free, the same bits at every width (lane.h), so
 * that a flight gives the same result alone, in any group of lanes and at any ISA level; in double
 * the host simulator's, in float the flight computer's (native/tests/test_elementary.c measures
 * both against long double; docs/lanes.md).
 *
 * Method (fdlibm, Sun Microsystems 1993, as in FreeBSD's msun; Cody and Waite 1980):
 *  1. x = n pi/2 + r: n = round(x 2/pi) by adding and removing 1.5 2^(mantissa bits - 1), whose
 *     low bits are then n itself (the quadrant n mod 4, read from the bits); pi/2 split in three
 *     parts P1 + P2 + P3 of QS_SINCOS_PART_BITS each, whose products with n are exact for
 *     |n| < 2^(mantissa bits - part bits), and a fourth P4 rounded: x - n P1 is exact (Sterbenz),
 *     the next two are subtracted by two-sum (errors kept), so r = y0 + y1 carries about
 *     3 part bits + a mantissa of pi/2: valid for |x| <= QS_SINCOS_MAX (2^27 rad in double,
 *     2^12 in float). Beyond it, and for infinities and NaN, the result is NaN (a flight's phases
 *     are reduced in turns, its angles are small; a duration of 1e5 s at 1,000 rad/s stays inside).
 *  2. The minimax kernels of fdlibm's k_sin.c and k_cos.c on |r| <= pi/4 (double: sin to r^13,
 *     cos to r^14, the tail y1 added to first order; cos as w + ((1 - w) - z/2 + ...), w = 1 - z/2
 *     rounded, its rounding recovered exactly); in float the minimax polynomials of Cephes' sinf
 *     and cosf (to r^7 and r^8) in the same arrangement.
 *  3. Both kernels always; the quadrant swaps them (n odd) and flips their signs (bit 1 of n for
 *     sin, of n + 1 for cos) by integer operations on the bits. */
#ifndef QUADSMC_LANE_SINCOS_H
#define QUADSMC_LANE_SINCOS_H

#include "lane.h"

#ifdef QS_USE_FLOAT
#define QS_SINCOS_ROUNDER QS_R(12582912.0)              /* 1.5 2^23 */
#define QS_SINCOS_MAX QS_R(4096.0)                      /* 2^12: |n| < 2^12 */
#define QS_SINCOS_P1 QS_R(1.5703125)                    /* pi/2 in 12-bit parts: 0x1.92p0 */
#define QS_SINCOS_P2 QS_R(4.837512969970703e-04)        /* 0x1.fb4p-12 */
#define QS_SINCOS_P3 QS_R(7.549533620476723e-08)        /* 0x1.444p-24 */
#define QS_SINCOS_P4 QS_R(2.5633440682570896e-12)       /* the rest, rounded: 0x1.68c234p-39 */
#else
#define QS_SINCOS_ROUNDER QS_R(6755399441055744.0)      /* 1.5 2^52 */
#define QS_SINCOS_MAX QS_R(134217728.0)                 /* 2^27: |n| < 2^27 */
#define QS_SINCOS_P1 QS_R(1.5707963109016418)             /* pi/2 in 26-bit parts: 0x1.921fb5p0 */
#define QS_SINCOS_P2 QS_R(1.5893254712295857e-08)          /* 0x1.110b46p-26 */
#define QS_SINCOS_P3 QS_R(6.123233932053594e-17)           /* 0x1.1a6263p-54 */
#define QS_SINCOS_P4 QS_R(6.36831716351095e-25)            /* the rest, rounded */
#endif
#define QS_SINCOS_TWO_OVER_PI QS_R(0.636619772367581343075535053490057448)

/* a + b = s + e exactly (Knuth's two-sum: no condition on the magnitudes) */
static inline void qs_lane_two_sum(qs_lane a, qs_lane b, qs_lane *s, qs_lane *e)
{
    const qs_lane sum = a + b, b_virtual = sum - a, a_virtual = sum - b_virtual;
    *e = (a - a_virtual) + (b - b_virtual);
    *s = sum;
}

#ifdef QS_USE_FLOAT
#define QS_SIN_S1 QS_R(-1.6666654611e-1)
#else
#define QS_SIN_S1 -1.66666666666666324348e-01
#endif

/* sin x = x + S1 x^3 + x^5 r(x^2): r of z = x^2 */
static inline qs_lane qs_lane_sin_poly(qs_lane z)
{
#ifdef QS_USE_FLOAT
    const qs_real S2 = QS_R(8.3321608736e-3), S3 = QS_R(-1.9515295891e-4);
    return S2 + z * S3;
#else
    const qs_real S2 = 8.33333333332248946124e-03, S3 = -1.98412698298579493134e-04,
                  S4 = 2.75573137070700676789e-06, S5 = -2.50507602534068634195e-08,
                  S6 = 1.58969099521155010221e-10;
    return S2 + z * (S3 + z * S4) + z * (z * z) * (S5 + z * S6);
#endif
}

/* cos x = 1 - x^2/2 + x^2 r(x^2): r of z = x^2 */
static inline qs_lane qs_lane_cos_poly(qs_lane z)
{
#ifdef QS_USE_FLOAT
    const qs_real C1 = QS_R(4.166664568298827e-02), C2 = QS_R(-1.388731625493765e-03),
                  C3 = QS_R(2.443315711809948e-05);
    return z * (C1 + z * (C2 + z * C3));
#else
    const qs_real C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                  C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                  C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
    const qs_lane zz = z * z;
    return z * (C1 + z * (C2 + z * C3)) + zz * zz * (C4 + z * (C5 + z * C6));
#endif
}

/* sin(y0 + y1), |y0| <= pi/4 + a little, |y1| below half an ulp of y0 (fdlibm's __kernel_sin) */
static inline qs_lane qs_lane_sin_kernel(qs_lane x, qs_lane y)
{
    const qs_lane z = x * x, v = z * x, r = qs_lane_sin_poly(z);
    return x - ((z * (QS_R(0.5) * y - v * r) - y) - v * QS_SIN_S1);
}

/* cos(y0 + y1) (fdlibm's __kernel_cos, FreeBSD's arrangement: w = 1 - z/2 rounded, its rounding
 * recovered exactly by (1 - w) - z/2) */
static inline qs_lane qs_lane_cos_kernel(qs_lane x, qs_lane y)
{
    const qs_lane z = x * x, r = qs_lane_cos_poly(z), hz = QS_R(0.5) * z, w = 1 - hz;
    return w + (((1 - w) - hz) + (z * r - x * y));
}

/* The two kernels at y = +0, bit for bit, with the operations on y left out: +0 - a is -a, and
 * a - (+0) is a, but for the sign of a zero, which the sums after them do not show (x = +-0
 * included; test_elementary.c compares them). One lane takes them when n = 0. */
static inline qs_lane qs_lane_sin_kernel0(qs_lane x)
{
    const qs_lane z = x * x, v = z * x, r = qs_lane_sin_poly(z);
    return x - (z * -(v * r) - v * QS_SIN_S1);
}

static inline qs_lane qs_lane_cos_kernel0(qs_lane x)
{
    const qs_lane z = x * x, r = qs_lane_cos_poly(z), hz = QS_R(0.5) * z, w = 1 - hz;
    return w + (((1 - w) - hz) + z * r);
}

/* x = n pi/2 + (y0 + y1), |y0| <= pi/4 + a little; returns the bits of t, whose low two bits are
 * n mod 4; *n = n. y0 is x itself when n = 0 (the reduction is then exact, and the sign of -0
 * kept). */
static inline qs_lane_bits qs_lane_reduce_pio2(qs_lane x, qs_lane *n_out, qs_lane *y0, qs_lane *y1)
{
    const qs_lane t = x * QS_SINCOS_TWO_OVER_PI + QS_SINCOS_ROUNDER;
    const qs_lane n = t - QS_SINCOS_ROUNDER;
    qs_lane r1, e1, r2, e2, tail;
    qs_lane_two_sum(x - n * QS_SINCOS_P1, -(n * QS_SINCOS_P2), &r1, &e1);   /* all three exact */
    qs_lane_two_sum(r1, -(n * QS_SINCOS_P3), &r2, &e2);
    tail = (e1 + e2) - n * QS_SINCOS_P4;
    *y0 = qs_lane_select(n == 0, x, r2 + tail);
    *y1 = (r2 - *y0) + tail;
    *n_out = n;
    return qs_lane_as_bits(t);
}

/* -0 where |x| <= QS_SINCOS_MAX (x + -0 is x, signs of zeros included), NaN elsewhere (the
 * comparison is false for NaN) */
static inline qs_lane qs_lane_sincos_invalid(qs_lane x)
{
    return qs_lane_select(qs_lane_abs(x) <= QS_SINCOS_MAX, qs_lane_splat(QS_R(-0.0)),
                          qs_lane_splat((qs_real)NAN));
}

/* *s = sin x, *c = cos x, lane by lane, every lane reduced */
static inline void qs_lane_sincos_reduced(qs_lane x, qs_lane *s, qs_lane *c)
{
    qs_lane n, y0, y1;
    const qs_lane_bits q = qs_lane_reduce_pio2(x, &n, &y0, &y1);
    const qs_lane_bits swap = -(q & 1);                      /* n odd: all ones */
    const qs_lane_bits sin_sign = (q >> 1 & 1) << QS_REAL_SIGN_SHIFT;
    const qs_lane_bits cos_sign = ((q + 1) >> 1 & 1) << QS_REAL_SIGN_SHIFT;
    const qs_lane invalid = qs_lane_sincos_invalid(x);
    const qs_lane_bits bs = qs_lane_as_bits(qs_lane_sin_kernel(y0, y1));
    const qs_lane_bits bc = qs_lane_as_bits(qs_lane_cos_kernel(y0, y1));
    (void)n;
    *s = qs_lane_from_bits(((bs & ~swap) | (bc & swap)) ^ sin_sign) + invalid;
    *c = qs_lane_from_bits(((bc & ~swap) | (bs & swap)) ^ cos_sign) + invalid;
}

#if QS_W == 1
/* One lane: elementary.c's qs_sincos, out of line (its short paths give qs_lane_sincos_reduced's
 * bits: test_elementary.c; one call per site keeps the flight code's flash small). */
void qs_sincos(qs_real x, qs_real *s, qs_real *c);

static inline void qs_lane_sincos(qs_lane x, qs_lane *s, qs_lane *c)
{
    qs_sincos(x, s, c);
}
#else
/* *s = sin x, *c = cos x, lane by lane. Where no lane needs a reduction (n = 0 in every lane:
 * |x| < pi/4 about, the attitude angles' usual case) the kernels at y = +0 alone, the bits the
 * reduced path gives there (elementary.c's qs_sincos takes the same short path at one lane). */
static inline void qs_lane_sincos(qs_lane x, qs_lane *s, qs_lane *c)
{
    if (qs_lane_any(x * QS_SINCOS_TWO_OVER_PI + QS_SINCOS_ROUNDER != QS_SINCOS_ROUNDER)) {
        qs_lane_sincos_reduced(x, s, c);
        return;
    }
    *s = qs_lane_sin_kernel0(x);
    *c = qs_lane_cos_kernel0(x);
}
#endif

#endif /* QUADSMC_LANE_SINCOS_H */
