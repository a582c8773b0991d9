/* lane_cbrt.h - the cube root of qs_lane, branch-free, in double: the NTSMC's sig^(5/3) and the
 * laws' powers of a third (internal.h's qs_pow_nonneg) at every lane width and ISA level, the same
 * bits everywhere (docs/lanes.md).
 *
 * Method: glibc's cbrt (sysdeps/ieee754/dbl-64/s_cbrt.c, Ulrich Drepper 1997), operation for
 * operation, so that on glibc (the hosts the project's stored results come from) the lanes give
 * libm's bits, and elsewhere the same bits as on glibc (native/tests/test_elementary.c compares
 * them with libm's cbrt where libm is glibc's, and with a long-double cube root everywhere):
 *  1. |x| = xm 2^xe, xm in [0.5, 1) (frexp; a subnormal scaled by 2^54 first, exactly);
 *  2. u = a degree-6 polynomial in xm, about xm^(1/3);
 *  3. one Halley step, u (u^3 + 2 xm) / (2 u^3 + xm), times 2^(r/3) (a table of five rounded
 *     constants) for r = xe % 3, then by 2^(xe / 3) (exact), both as C's truncating division and
 *     remainder give them; the sign of x.
 * Zero, infinities and NaN give x + x, as glibc's does. Accurate to about 1 ulp.
 *
 * In float (the flight computer, one lane) qs_lane_cbrt stays libm's cbrtf (flight_lane.h's
 * QS_LANE_MAP1 at one lane): newlib's does not write errno. */
#ifndef QUADSMC_LANE_CBRT_H
#define QUADSMC_LANE_CBRT_H

#include "lane.h"

#ifndef QS_USE_FLOAT

/* The integer lanes of an exact small integer in double (|v| < 2^51): the low bits of v + 2^52
 * + 2^51 (two's complement), and back. */
#define QS_CBRT_INT_ROUNDER 6755399441055744.0   /* 1.5 2^52 */

/* 2^q for integer-valued q, -1022 <= q <= 1023: the exponent field q + 1023 (the low bits of
 * q + 1023 + 1.5 2^52) moved into place. */
static inline qs_lane qs_lane_power_of_two(qs_lane q)
{
    const qs_lane biased = q + (1023 + QS_CBRT_INT_ROUNDER);
    return qs_lane_from_bits(qs_lane_as_bits(biased) << 52);
}

/* frexp of |x| for finite nonzero x: *xm in [0.5, 1) and the exponent xe (an exact integer in
 * double) with |x| = xm 2^xe. */
static inline qs_lane qs_lane_frexp_abs(qs_lane x, qs_lane *xe)
{
    const qs_lane_bits fraction = (((qs_lane_bits){0} + 1) << 52) - 1;   /* the 52 fraction bits */
    const qs_lane a = qs_lane_abs(x);
    const qs_lane_mask subnormal = a < 0x1p-1022;
    const qs_lane scaled = qs_lane_select(subnormal, a * 0x1p54, a);
    const qs_lane_bits bits = qs_lane_as_bits(scaled);
    /* the biased exponent as a double: its 11 bits in 2^52's mantissa, less 2^52 */
    const qs_lane two52 = qs_lane_splat(0x1p52);
    const qs_lane exponent = qs_lane_from_bits((bits >> 52) | qs_lane_as_bits(two52)) - two52;
    *xe = exponent - 1022 - qs_lane_select(subnormal, qs_lane_splat(54), qs_lane_splat(0));
    return qs_lane_from_bits((bits & fraction) | qs_lane_as_bits(qs_lane_splat(0.5)));
}

/* cbrt x, lane by lane (glibc's s_cbrt.c over lanes) */
static inline qs_lane qs_lane_cbrt(qs_lane x)
{
    /* 2^(r/3), r = -2 .. 2, rounded (glibc's factor[]) */
    const qs_real f_m2 = 0x1.428a2f98d728ap-1, f_m1 = 0x1.965fea53d6e3cp-1,
                  f_p1 = 0x1.428a2f98d728bp+0, f_p2 = 0x1.965fea53d6e3dp+0;
    const qs_lane a = qs_lane_abs(x);
    const qs_lane_mask special = (a == 0) | qs_lane_mask_not(a <= 0x1.fffffffffffffp+1023);
    qs_lane xe, xm, u, t2, ym, n, r, q, factor;
    qs_lane_mask low, high;
    xm = qs_lane_frexp_abs(x, &xe);
    /* glibc's polynomial, in its order: c0 + (c1 + (c2 + ... (c5 - c6 xm) xm ...) xm) xm */
    u = 0x1.91e2a6fe7e984p-1 - 0x1.29801e893366dp-3 * xm;
    u = u * xm - 0x1.d5ae6cfa20f0cp+0;
    u = u * xm + 0x1.39350adad51ecp+1;
    u = u * xm - 0x1.0eb8277cd8d5dp+1;
    u = u * xm + 0x1.8218dde9028b4p+0;
    u = u * xm + 0x1.6b69cba168ff2p-2;
    t2 = u * u * u;
    /* q = xe / 3 and r = xe % 3 as C truncates them: n the nearest integer to xe / 3, r0 = xe - 3 n
     * in {-1, 0, 1}, then one step toward zero where r0 has the other sign than xe */
    n = (xe * (QS_R(1.0) / 3) + QS_CBRT_INT_ROUNDER) - QS_CBRT_INT_ROUNDER;
    r = xe - 3 * n;
    low = (xe >= 0) & (r < 0);    /* xe = 3 n - 1 >= 0: q = n - 1, r = 2 */
    high = (xe < 0) & (r > 0);    /* xe = 3 n + 1 < 0: q = n + 1, r = -2 */
    q = qs_lane_select(low, n - 1, qs_lane_select(high, n + 1, n));
    r = qs_lane_select(low, r + 3, qs_lane_select(high, r - 3, r));
    factor = qs_lane_select(r == -2, qs_lane_splat(f_m2),
             qs_lane_select(r == -1, qs_lane_splat(f_m1),
             qs_lane_select(r == 1, qs_lane_splat(f_p1),
             qs_lane_select(r == 2, qs_lane_splat(f_p2), qs_lane_splat(1)))));
    ym = u * (t2 + (xm + xm)) / ((t2 + t2) + xm) * factor;
    ym = qs_lane_select(x > 0, ym, -ym) * qs_lane_power_of_two(q);
    return qs_lane_select(special, x + x, ym);
}

#endif /* !QS_USE_FLOAT */

#endif /* QUADSMC_LANE_CBRT_H */
