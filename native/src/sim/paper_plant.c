/* paper_plant.c - the quadrotor model of eq. (1) (written over the lane type in
 * lanes/paper_plant_lane.h) and the Table 1 disturbances stepped over RK4. */
#include "sim_internal.h"
#include "../lanes/paper_plant_lane.h"
#include "../lanes/sinusoids_lane.h"

/* The plant's own parameters as one lane. */
static qs_plant_lanes one_lane(const qs_plant_params *plant)
{
    qs_plant_lanes p;
    qs_plant_lanes_gather(&p, plant, sizeof *plant, 1);
    return p;
}

void qs_drag_accel(const qs_plant_params *plant, const qs_real state[12], const qs_real wind[3],
                   qs_real accel[3])
{
    const qs_plant_lanes p = one_lane(plant);
    qs_real st, ct, sp, cp, b3[3];
    qs_sincos(state[QS_THETA], &st, &ct);   /* the rotor axis of eq. (1) */
    qs_sincos(state[QS_PHI], &sp, &cp);
    b3[0] = -st;
    b3[1] = ct * sp;
    b3[2] = ct * cp;
    qs_lane_drag_accel(&p, state, b3, wind, accel);
}

/* eq. (1) with the drag of the wind: lanes/paper_plant_lane.h at one lane. */
void qs_plant_derivative(const qs_plant_params *plant, const qs_real state[12],
                         const qs_real input[4], const qs_real accel_disturbance[6],
                         const qs_real wind[3], qs_real state_dot[12])
{
    const qs_plant_lanes p = one_lane(plant);
    qs_lane_paper_derivative(&p, state, input, accel_disturbance, wind, state_dot);
}

/* The stepper of the Table 1 sinusoids: lanes/sinusoids_lane.h at one lane. */
void qs_sinusoid_stepper_init(qs_sinusoid_stepper *st, const qs_sinusoids *d, qs_real h)
{
    qs_lane_sinusoids_rotations(d->omega, h, st->sin_half, st->cos_half, st->sin_full,
                                st->cos_full);
    st->h = h;
    st->step = 0;
    qs_lane_sinusoids_sync(d->omega, d->phase, st->step, st->h, st->sin_now, st->cos_now);
}

/* Gamma at t, t + h/2 and t + h of the current step, then on to the next step. */
void qs_sinusoids_rk4(qs_sinusoid_stepper *st, const qs_sinusoids *d,
                      qs_real at_t[6], qs_real at_half[6], qs_real at_full[6])
{
    qs_lane_sinusoids_rk4(d->amplitude, st->sin_now, st->cos_now, st->sin_half, st->cos_half,
                          st->sin_full, st->cos_full, at_t, at_half, at_full);
    st->step += 1;
    if (st->step % QS_SINUSOID_RESYNC == 0)
        qs_lane_sinusoids_sync(d->omega, d->phase, st->step, st->h, st->sin_now, st->cos_now);
}

/* The measurement of the paper's plant: its state as position, Euler angles, velocity and
 * Euler-angle rates; the rotation and body rates of those angles (quadsmc_flight.h) only when
 * asked, as the paper's laws do not read them. */
void qs_measurement_from_paper_state(const qs_real state[12], int with_rotation,
                                     qs_measurement *out)
{
    qs_lane_paper_measure(state, with_rotation, out);   /* lanes/paper_plant_lane.h at one lane */
}
