/* normal_lane.h - rng.c's Box-Muller pair written once over lanes, in double: qs_rng_normal_pair
 * is it at one lane, the kernel's turbulence (dryden_lane.h) at W lanes, so a draw is the same
 * bits at every width and ISA level (native/tests/lanes/lane_check.c) and, its log, sine and
 * cosine being the core's own (lane_log.h, lane_sincos.h), whatever the host's libm. The float
 * build keeps libm's pair in double (rng.c). */
#ifndef QUADSMC_NORMAL_LANE_H
#define QUADSMC_NORMAL_LANE_H

#include "../sim/sim_internal.h"
#include "lane_log.h"
#include "lane_sincos.h"
#include "philox_lane.h"

#ifndef QS_USE_FLOAT

/* rng.c's qs_rng_uniform_from_bits over lanes: (k + 1/2) 2^-52 with k the top 52 bits of the
 * words (hi, lo), k < 2^52 made a double exactly by its bits under 2^52's. */
static inline qs_lane qs_lane_uniform_of_words(qs_lane_u64 hi, qs_lane_u64 lo)
{
    const qs_lane two52 = qs_lane_splat(0x1p52);
    const qs_lane_u64 k = (hi << 20) | (lo >> 12);
    return ((qs_lane_from_bits(k | qs_lane_as_bits(two52)) - two52) + 0.5) * QS_RNG_TWO_POW_M52;
}

/* Box-Muller on the uniforms u1, u2 of the words (w0, w1) and (w2, w3): r = sqrt(-2 log u1),
 * first r cos 2 pi u2, second r sin 2 pi u2. */
static inline void qs_lane_normal_pair(const qs_lane_u64 w[4], qs_lane *first, qs_lane *second)
{
    const qs_lane u1 = qs_lane_uniform_of_words(w[0], w[1]);
    const qs_lane u2 = qs_lane_uniform_of_words(w[2], w[3]);
    const qs_lane r = qs_lane_sqrt(-2.0 * qs_lane_log_positive(u1));
    qs_lane s, c;
    qs_lane_sincos(QS_RNG_TWO_PI * u2, &s, &c);
    *second = r * s;
    *first = r * c;
}

#endif /* !QS_USE_FLOAT */

#endif /* QUADSMC_NORMAL_LANE_H */
