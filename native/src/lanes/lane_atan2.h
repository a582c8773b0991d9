/* lane_atan2.h - atan2 of qs_lane, branch-free, in double: the Euler angles of the rigid body's
 * rotation (euler_lane.h) and the PID's yaw (pid_lane.h) at every lane width and ISA level, the
 * same bits everywhere and whatever the host's libm (docs/lanes.md).
 *
 * Method (fdlibm's s_atan.c and e_atan2.c, Sun Microsystems 1993, reworked for lanes):
 *  1. a = |y|, b = |x|, both multiplied by 2^-600 where the larger is above 2^1000 and by 2^600
 *     where it is below 2^-900 (exact, the ratio kept), so that the sums below stay finite and
 *     normal.
 *  2. t = a / b falls in one of five intervals, found by comparing a with multiples of b, and
 *     atan t = c_hi + c_lo + atan r (c_hi + c_lo: atan c in two parts) with r formed from a and
 *     b (t itself is never rounded):
 *         [0, 7/16)       atan r,                  r = a / b
 *         [7/16, 11/16)   atan(1/2) + atan r,      r = (a - b/2) / (b + a/2)
 *         [11/16, 19/16)  atan(1) + atan r,        r = (a - b) / (b + a)
 *         [19/16, 39/16)  atan(2) + atan r,        r = (a - 2 b) / (b + 2 a)
 *         [39/16, inf]    pi/2 + atan r,           r = -b / a
 *     Every numerator is exact (Sterbenz; fdlibm's third point is 3/2, whose numerator would
 *     round), the denominator is one rounding, and one division serves every lane; |r| <= 7/16.
 *  3. atan r = r - r (s1 + s2), fdlibm's minimax polynomial in r^2 split into its odd and even
 *     halves, added to c_hi + c_lo in fdlibm's order.
 *  4. Where x's sign bit is set, pi - c_hi - c_lo - atan r instead (pi - c in two parts of its
 *     own, so that atan2(1, -0) is pi/2 rounded); then y's sign bit. C99's special values follow
 *     (atan2(+-0, +-0), infinities, NaN): both infinite are taken as 1 and 1, both zero as 0 and
 *     1, so the rest gives pi/4, 3 pi/4, 0 and pi.
 * Accurate to QS_ATAN2_ULP ulp against a long-double atan2 (native/tests/test_elementary.c over
 * every binade and both signs of both arguments, and every special value).
 *
 * In float (the flight computer, one lane) qs_lane_atan2 stays libm's atan2f (flight_lane.h's
 * QS_LANE_MAP2 at one lane). */
#ifndef QUADSMC_LANE_ATAN2_H
#define QUADSMC_LANE_ATAN2_H

#include "lane.h"

#ifndef QS_USE_FLOAT

#define QS_ATAN2_ULP 1.6   /* the bound test_elementary.c holds it to (1.5: r's rounding) */

/* one of an interval's two constants: pi - c where x's sign bit is set, else c */
static inline qs_lane qs_lane_atan2_constant(qs_lane_mask x_negative, qs_real c, qs_real pi_less_c)
{
    return qs_lane_select(x_negative, qs_lane_splat(pi_less_c), qs_lane_splat(c));
}

/* atan2 over lanes; qs_lane_atan2 below is the name to call */
static inline qs_lane qs_lane_atan2_branch_free(qs_lane y, qs_lane x)
{
    const qs_lane_bits sign = ((qs_lane_bits){0} + 1) << 63;
    const qs_lane_bits x_sign = qs_lane_as_bits(x) & sign;
    /* x's sign bit as a mask by a comparison of doubles (+-1 with x's sign), not by
     * qs_lane_mask_of_bits: SSE2 has no 64-bit integer comparison, which GCC then emulates
     * (about 10 instructions more per SE(3) vehicle-step there; the same at AVX2) */
    const qs_lane_mask x_negative =
        qs_lane_from_bits(qs_lane_as_bits(qs_lane_splat(1)) | x_sign) < 0;
    qs_lane a = qs_lane_abs(y), b = qs_lane_abs(x);
    const qs_lane larger = qs_lane_select(a > b, a, b);
    const qs_lane scale = qs_lane_select(larger > 0x1p1000, qs_lane_splat(0x1p-600),
                          qs_lane_select(larger < 0x1p-900, qs_lane_splat(0x1p600),
                                         qs_lane_splat(1)));
    const qs_lane_mask both_zero = (a == 0) & (b == 0),
                       both_infinite = (a == INFINITY) & (b == INFINITY);
    qs_lane c, num, den, k_hi, k_lo, r, z, w, s1, s2, q;
    qs_lane_mask beyond_1, beyond_2, beyond_3, beyond_4;
    /* both infinite are taken as 1 and 1 (pi/4), both zero as 0 and 1 (0) */
    a = qs_lane_select(both_infinite, qs_lane_splat(1), a * scale);
    b = qs_lane_select(both_infinite | both_zero, qs_lane_splat(1), b * scale);
    /* the interval of t = a / b (a NaN in none: the first, whose r is NaN) */
    beyond_1 = a >= QS_R(0.4375) * b;
    beyond_2 = a >= QS_R(0.6875) * b;
    beyond_3 = a >= QS_R(1.1875) * b;
    beyond_4 = a >= QS_R(2.4375) * b;
    c = qs_lane_select(beyond_3, qs_lane_splat(2),
                       qs_lane_select(beyond_2, qs_lane_splat(1), qs_lane_splat(0.5)));
    num = qs_lane_select(beyond_4, -b, qs_lane_select(beyond_1, a - c * b, a));
    den = qs_lane_select(beyond_4, a, qs_lane_select(beyond_1, b + c * a, b));
    /* the interval's atan c (x's sign bit clear) or pi - atan c (set), hi + lo: pi/2 (either),
     * atan 2, atan 1, atan(1/2), 0 */
    k_hi = qs_lane_select(beyond_4, qs_lane_splat(0x1.921fb54442d18p+0),
           qs_lane_select(beyond_3, qs_lane_atan2_constant(x_negative, 0x1.1b6e192ebbe44p+0,
                                                           0x1.0468a8ace4df6p+1),
           qs_lane_select(beyond_2, qs_lane_atan2_constant(x_negative, 0x1.921fb54442d18p-1,
                                                           0x1.2d97c7f3321d2p+1),
           qs_lane_select(beyond_1, qs_lane_atan2_constant(x_negative, 0x1.dac670561bb4fp-2,
                                                           0x1.56c6e7397f5aep+1),
                          qs_lane_atan2_constant(x_negative, 0, 0x1.921fb54442d18p+1)))));
    k_lo = qs_lane_select(beyond_4, qs_lane_splat(0x1.1a62633145c07p-54),
           qs_lane_select(beyond_3, qs_lane_atan2_constant(x_negative, 0x1.b1b466a88828ep-54,
                                                           0x1.0620bf7406affp-55),
           qs_lane_select(beyond_2, qs_lane_atan2_constant(x_negative, 0x1.1a62633145c07p-55,
                                                           0x1.a79394c9e8a0ap-54),
           qs_lane_select(beyond_1, qs_lane_atan2_constant(x_negative, 0x1.a2b7f222f65e2p-56,
                                                           0x1.660b64ece6f4bp-53),
                          qs_lane_atan2_constant(x_negative, 0, 0x1.1a62633145c07p-53)))));
    r = num / den;
    /* fdlibm's aT[0..10]: atan r = r - r (s1 + s2) on |r| <= 7/16 */
    z = r * r;
    w = z * z;
    s1 = z * (0x1.555555555550dp-2 + w * (0x1.24924920083ffp-3 + w * (0x1.745cdc54c206ep-4
             + w * (0x1.10d66a0d03d51p-4 + w * (0x1.97b4b24760debp-5
             + w * 0x1.0ad3ae322da11p-6)))));
    s2 = w * (-0x1.999999998ebc4p-3 + w * (-0x1.c71c6fe231671p-4 + w * (-0x1.3b0f2af749a6dp-4
             + w * (-0x1.dde2d52defd9ap-5 + w * -0x1.2b4442c6a6c2fp-5))));
    q = r * (s1 + s2);
    /* k + atan r, or k - atan r where x's sign bit is set (r and q negated), in fdlibm's order;
     * then y's sign */
    r = qs_lane_from_bits(qs_lane_as_bits(r) ^ x_sign);
    q = qs_lane_from_bits(qs_lane_as_bits(q) ^ x_sign);
    r = k_hi - ((q - k_lo) - r);
    return qs_lane_from_bits(qs_lane_as_bits(r) | (qs_lane_as_bits(y) & sign));
}

#if QS_W == 1
/* One lane: out of line, a copy in each unit that calls it (the same code). Inlined into the
 * one-lane kernel (the rigid body's measurement calls it three times a tick) it made that kernel
 * 6 to 12 % slower for the same instructions, and so did a call to elementary.c's qs_atan2 in
 * another unit (alternated runs): GCC then saves every vector register around the call, where for
 * a static function it knows which ones the callee uses. Other compilers: a plain static
 * function. */
#if defined(__GNUC__)
#define QS_ATAN2_ONE_LANE __attribute__((noinline, unused)) static
#else
#define QS_ATAN2_ONE_LANE static
#endif
QS_ATAN2_ONE_LANE qs_lane qs_lane_atan2(qs_lane y, qs_lane x)
{
    return qs_lane_atan2_branch_free(y, x);
}
#else
static inline qs_lane qs_lane_atan2(qs_lane y, qs_lane x)
{
    return qs_lane_atan2_branch_free(y, x);
}
#endif

#endif /* !QS_USE_FLOAT */

#endif /* QUADSMC_LANE_ATAN2_H */
