/* rotation_lane.h - R(eta) of the paper's Euler angles over lanes (lane.h): R = Rz(psi) Rx(-phi)
 * Ry(-theta), body to world, row-major (docs/conventions.md); attitude.c's qs_rotation_from_euler
 * is this at one lane. */
#ifndef QUADSMC_ROTATION_LANE_H
#define QUADSMC_ROTATION_LANE_H

#include "lane_sincos.h"

static inline void qs_lane_rotation_from_euler(const qs_lane euler[3], qs_lane R[9])
{
    qs_lane st, ct, sph, cph, sps, cps, m10, m12;
    qs_lane_sincos(euler[0], &st, &ct);
    qs_lane_sincos(euler[1], &sph, &cph);
    qs_lane_sincos(euler[2], &sps, &cps);
    m10 = sph * st;   /* rows 0 and 1 of Rx(-phi) Ry(-theta) */
    m12 = sph * ct;
    R[0] = cps * ct - sps * m10;
    R[1] = -sps * cph;
    R[2] = -cps * st - sps * m12;
    R[3] = sps * ct + cps * m10;
    R[4] = cps * cph;
    R[5] = -sps * st + cps * m12;
    R[6] = cph * st;
    R[7] = -sph;
    R[8] = cph * ct;
}

#endif /* QUADSMC_ROTATION_LANE_H */
