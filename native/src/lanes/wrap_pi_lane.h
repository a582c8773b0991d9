/* wrap_pi_lane.h - qs_wrap_pi (internal.h: the angle wrapped to (-pi, pi]) at every lane, shared
 * by the laws (paper_laws_lane.h, the yaw surface) and the metrics (metrics_lane.h, the yaw
 * error). At one lane it is qs_wrap_pi itself; at W lanes the lanes outside (-pi, pi] (rare) go
 * through the scalar function, only when some lane is outside, so every lane has its bits. */
#ifndef QUADSMC_WRAP_PI_LANE_H
#define QUADSMC_WRAP_PI_LANE_H

#include "../internal.h"
#include "lane.h"

#if QS_W == 1
#define qs_lane_wrap_pi qs_wrap_pi
#else
static inline qs_lane qs_lane_wrap_pi(qs_lane a)
{
    const qs_lane_mask out = (a > QS_PI) | (a <= -QS_PI);
    if (qs_lane_any(out)) {
        int k;
        for (k = 0; k < QS_W; ++k)
            if (qs_lane_mask_get(out, k))
                qs_lane_set(&a, k, qs_wrap_pi(qs_lane_get(a, k)));
    }
    return a;
}
#endif

#endif /* QUADSMC_WRAP_PI_LANE_H */
