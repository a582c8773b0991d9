/* lane_log.h - log of qs_lane in double for positive finite arguments, branch-free: flight/
 * elementary.c's qs_log (log_parts, then hi + lo) operation for operation, so that every lane
 * gives qs_log's bits (native/tests/lanes/lane_check.c) at every width and ISA level. Its user is
 * the turbulence's Box-Muller over lanes (qs_lane_normal_pair, dryden_lane.h), whose uniforms
 * lie in [2^-53, 1).
 *
 *     x = 2^k (1 + f), 1 + f in [sqrt(1/2), sqrt(2)), s = f / (2 + f),
 *     log x = k ln2_hi + f - (f^2/2 - s (f^2/2 + R(s^2))) + k ln2_lo, R = 2 s^2 sum 1/(2n+1) s^2n
 * (fdlibm's e_log.c arrangement; the constants are log_constants.h's). */
#ifndef QUADSMC_LANE_LOG_H
#define QUADSMC_LANE_LOG_H

#include "../flight/log_constants.h"
#include "lane_cbrt.h"

#ifndef QS_USE_FLOAT

/* log x for x > 0 finite (zero, negative, infinite and NaN arguments are qs_log's to handle) */
static inline qs_lane qs_lane_log_positive(qs_lane x)
{
    static const qs_real coefficient[10] = QS_LOG_COEFFICIENTS;
    qs_lane k, m, f, s, z, R, hfsq, small, big, sum, error, hi, lo;
    qs_lane_mask below;
    int n;
    m = qs_lane_frexp_abs(x, &k);   /* frexp: m in [0.5, 1), k exact */
    below = m < QS_R(0.70710678118654752440);
    m = qs_lane_select(below, m * 2, m);
    k = qs_lane_select(below, k - 1, k);
    f = m - 1;   /* exact (Sterbenz) */
    s = f / (2 + f);
    z = s * s;
    R = qs_lane_splat(coefficient[QS_LOG_ORDER - 1]);
    for (n = QS_LOG_ORDER - 2; n >= 0; --n)
        R = R * z + coefficient[n];
    R = R * (2 * z);
    hfsq = QS_R(0.5) * f * f;
    small = k * QS_LN2_LO - (hfsq - s * (hfsq + R));
    big = k * QS_LN2_HI;   /* exact */
    sum = big + f;         /* two-sum, the larger first */
    error = qs_lane_select(qs_lane_abs(big) >= qs_lane_abs(f), (big - sum) + f, (f - sum) + big);
    error += small;
    hi = sum + error;
    lo = (sum - hi) + error;
    return hi + lo;
}

#endif /* !QS_USE_FLOAT */

#endif /* QUADSMC_LANE_LOG_H */
