/* sinusoids_lane.h - the Table 1 disturbances Gamma_i = A_i sin(omega_i t + phase_i) over the RK4
 * steps of a flight, written once over qs_lane (lane.h): the scalar core's stepper
 * (sim/paper_plant.c) is this at one lane, the lane kernels run it at W lanes with each flight's
 * own amplitudes, rates and phases. sin and cos of omega t + phase are carried from step to step
 * by the rotation of angle omega h (angle addition) and evaluated afresh every QS_SINUSOID_RESYNC
 * steps (sim_internal.h) so that rounding cannot build up; the arrays are of the six channels. */
#ifndef QUADSMC_SINUSOIDS_LANE_H
#define QUADSMC_SINUSOIDS_LANE_H

#include "lane_sincos.h"

/* sin, cos of omega t + phase at t = step h */
static inline void qs_lane_sinusoids_sync(const qs_lane omega[6], const qs_lane phase[6],
                                          long step, qs_lane h, qs_lane sin_now[6],
                                          qs_lane cos_now[6])
{
    const qs_lane t = (qs_real)step * h;
    int i;
    for (i = 0; i < 6; ++i)
        qs_lane_sincos(omega[i] * t + phase[i], &sin_now[i], &cos_now[i]);
}

/* sin, cos of omega h / 2 and of omega h */
static inline void qs_lane_sinusoids_rotations(const qs_lane omega[6], qs_lane h,
                                               qs_lane sin_half[6], qs_lane cos_half[6],
                                               qs_lane sin_full[6], qs_lane cos_full[6])
{
    int i;
    for (i = 0; i < 6; ++i) {
        qs_lane_sincos(QS_R(0.5) * omega[i] * h, &sin_half[i], &cos_half[i]);
        qs_lane_sincos(omega[i] * h, &sin_full[i], &cos_full[i]);
    }
}

/* Gamma at t, t + h/2 and t + h of the current step (sin(a + b) = sin a cos b + cos a sin b);
 * sin_now, cos_now move on to the next step. */
static inline void qs_lane_sinusoids_rk4(const qs_lane amplitude[6], qs_lane sin_now[6],
                                         qs_lane cos_now[6], const qs_lane sin_half[6],
                                         const qs_lane cos_half[6], const qs_lane sin_full[6],
                                         const qs_lane cos_full[6], qs_lane at_t[6],
                                         qs_lane at_half[6], qs_lane at_full[6])
{
    int i;
    for (i = 0; i < 6; ++i) {
        const qs_lane a = amplitude[i];
        const qs_lane s = sin_now[i], c = cos_now[i];
        const qs_lane s_full = s * cos_full[i] + c * sin_full[i];
        const qs_lane c_full = c * cos_full[i] - s * sin_full[i];
        at_t[i] = a * s;
        at_half[i] = a * (s * cos_half[i] + c * sin_half[i]);
        at_full[i] = a * s_full;
        sin_now[i] = s_full;
        cos_now[i] = c_full;
    }
}

#endif /* QUADSMC_SINUSOIDS_LANE_H */
