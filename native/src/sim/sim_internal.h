/* sim_internal.h - what the simulation code (plants, wind, loop, batch, metrics) shares between its
 * files; not part of the public API. */
#ifndef QUADSMC_SIM_INTERNAL_H
#define QUADSMC_SIM_INTERNAL_H

#include "../internal.h"

/* The sinusoids over the RK4 steps of a run, without a sin/cos per channel and step: sin and cos
 * of omega t + phase are carried from step to step by the rotation of angle omega h (angle
 * addition), and evaluated afresh every QS_SINUSOID_RESYNC steps so rounding cannot build up. */
enum { QS_SINUSOID_RESYNC = 1024 };

typedef struct {
    qs_real sin_half[6], cos_half[6];   /* of omega h / 2 */
    qs_real sin_full[6], cos_full[6];   /* of omega h */
    qs_real sin_now[6], cos_now[6];     /* of omega t + phase at the current step */
    qs_real h;
    long step;
} qs_sinusoid_stepper;

void qs_sinusoid_stepper_init(qs_sinusoid_stepper *st, const qs_sinusoids *d, qs_real h);
void qs_sinusoids_rk4(qs_sinusoid_stepper *st, const qs_sinusoids *d,
                      qs_real at_t[6], qs_real at_half[6], qs_real at_full[6]);

/* The wind of one run (wind.c). */
typedef struct {
    qs_dryden_state dryden;
    qs_real mean[3];         /* world-frame mean wind, m/s */
    qs_real heading_cos, heading_sin;  /* of the mean wind heading */
    qs_real turbulence[3];   /* world-frame turbulence over the current plant step, m/s */
    qs_real airspeed_used;   /* m/s, airspeed of the current filter coefficients */
    int active;              /* 0 when there is no wind at all (mean, turbulence and gust off) */
} qs_wind_state;

qs_real qs_wind_airspeed(const qs_wind_config *w, const qs_real mean[3], const qs_real state[12]);
void qs_wind_init(qs_wind_state *ws, const qs_wind_config *w, uint64_t seed, const qs_real state[12]);
void qs_wind_step(qs_wind_state *ws, const qs_wind_config *w, const qs_real state[12], qs_real dt);
void qs_wind_eval(const qs_wind_state *ws, const qs_wind_config *w, qs_real t, qs_real wind[3]);

#endif /* QUADSMC_SIM_INTERNAL_H */
