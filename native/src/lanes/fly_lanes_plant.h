/* fly_lanes_plant.h - the batch kernel's plant (fly_lanes.h): the Table 1 stepper, the plant's
 * initial state, domain check and RK4 step over lanes (paper_plant_lane.h, rigid_body_lane.h,
 * sinusoids_lane.h), and the rigid body's ideal measurement with the paper 12-state it holds.
 * Compiled once per ISA level with the kernel; its wind is fly_lanes_wind.h. */
#ifndef QUADSMC_FLY_LANES_PLANT_H
#define QUADSMC_FLY_LANES_PLANT_H

#include "fly_lanes_flight.h"
#include "paper_plant_lane.h"
#include "rigid_body_lane.h"
#include "sinusoids_lane.h"

/* The Table 1 disturbances of every lane's plant, stepped over RK4 (sim/paper_plant.c's stepper
 * at W lanes). */
typedef struct {
    qs_lane amplitude[6], omega[6], phase[6];
    qs_lane sin_half[6], cos_half[6], sin_full[6], cos_full[6], sin_now[6], cos_now[6];
    qs_lane h;
    long step;
} lane_stepper;

static void stepper_init(lane_stepper *st, const lane_flight *f, int count, qs_real h)
{
    int i, k;
    for (i = 0; i < 6; ++i) {
        st->amplitude[i] = st->omega[i] = st->phase[i] = qs_lane_splat(0);
        for (k = 0; k < QS_W; ++k) {
            const qs_sinusoids *d = &f[k < count ? k : 0].sc->disturbance;
            qs_lane_set(&st->amplitude[i], k, d->amplitude[i]);
            qs_lane_set(&st->omega[i], k, d->omega[i]);
            qs_lane_set(&st->phase[i], k, d->phase[i]);
        }
    }
    st->h = qs_lane_splat(h);
    st->step = 0;
    qs_lane_sinusoids_rotations(st->omega, st->h, st->sin_half, st->cos_half, st->sin_full,
                                st->cos_full);
    qs_lane_sinusoids_sync(st->omega, st->phase, 0, st->h, st->sin_now, st->cos_now);
}

static void stepper_rk4(lane_stepper *st, qs_lane at_t[6], qs_lane at_half[6],
                        qs_lane at_full[6])
{
    qs_lane_sinusoids_rk4(st->amplitude, st->sin_now, st->cos_now, st->sin_half, st->cos_half,
                          st->sin_full, st->cos_full, at_t, at_half, at_full);
    st->step += 1;
    if (st->step % QS_SINUSOID_RESYNC == 0)
        qs_lane_sinusoids_sync(st->omega, st->phase, st->step, st->h, st->sin_now, st->cos_now);
}

/* The plant of a group over lanes: the paper's (12 states, 4 inputs) or the rigid body
 * (QS_RB_ROTOR + n_rotors states, n_rotors rotor-speed commands), with the rigid body's
 * quaternion drift of the last step per lane (sim.c's `drift`). */
typedef struct {
    int rigid, n_state, n_input, velocity;   /* velocity: the index of v in the state */
    qs_plant_params paper_params[QS_W];
    qs_plant_lanes paper;
    qs_rigid_body_params vehicles[QS_W];
    qs_rigid_body_lanes body;
    int drift[QS_W], drifted;   /* drifted: some lane's drift is not QS_OK */
} lane_plant;

/* The plant of the group f[0 .. QS_W) (lanes from count on repeat the first flight) and every
 * lane's initial state (qs_plant_initial_state), with each flight's held command and plant input
 * before the first tick (qs_sim_flight_start). */
static void plant_init(lane_plant *pl, lane_flight f[QS_W], qs_lane *x)
{
    const qs_scenario *first = f[0].sc;
    int i, k;
    pl->rigid = first->plant_model == QS_PLANT_RIGID_BODY;
    pl->n_state = qs_plant_state_size(first);
    pl->n_input = pl->rigid ? first->vehicle.rotors.n_rotors : 4;
    pl->velocity = pl->rigid ? QS_RB_V : QS_X_DOT;
    pl->drifted = 0;
    for (i = 0; i < QS_PLANT_MAX_STATE; ++i)
        x[i] = qs_lane_splat(0);
    for (k = 0; k < QS_W; ++k) {
        qs_real x0[QS_PLANT_MAX_STATE];
        pl->paper_params[k] = f[k].sc->plant;
        pl->vehicles[k] = f[k].sc->vehicle;
        pl->drift[k] = QS_OK;
        qs_plant_initial_state(f[k].sc, x0);
        for (i = 0; i < pl->n_state; ++i)
            qs_lane_set(&x[i], k, x0[i]);
        qs_sim_flight_start(f[k].sc, x0, &f[k].held, f[k].input);
    }
    if (pl->rigid)
        qs_rigid_body_lanes_gather(&pl->body, pl->vehicles, sizeof pl->vehicles[0], QS_W);
    else
        qs_plant_lanes_gather(&pl->paper, pl->paper_params, sizeof pl->paper_params[0], QS_W);
}

/* qs_plant_status at every lane, then the last step's drift where the state is in the domain
 * (sim.c's order). Returns 1 when some lane is not QS_OK. */
static int plant_status(const lane_plant *pl, const qs_lane *x, int status[QS_W])
{
    int k, outside;
    if (!pl->rigid)
        return qs_lane_paper_status(x, status);
    outside = qs_lane_rigid_body_status(x, pl->body.n_rotors, pl->body.speed_min,
                                        pl->body.speed_max, status);
    if (!outside && !pl->drifted)
        return 0;
    for (k = 0; k < QS_W; ++k)
        if (status[k] == QS_OK)
            status[k] = pl->drift[k];
    return 1;
}

/* The RK4 step of every lane (sim.c's rk4_step; on the paper's plant with x's
 * qs_lane_paper_trig, trig) and, on the rigid body, the renormalisation after it
 * (qs_plant_after_step). */
static void plant_step(lane_plant *pl, qs_lane h, const qs_lane input[8], qs_lane gamma[3][6],
                       qs_lane wind[3][3], const qs_lane trig[4], qs_lane *x)
{
    qs_lane_mask within;
    int k;
    if (!pl->rigid) {
        qs_lane_paper_rk4(&pl->paper, h, input, gamma[0], gamma[1], gamma[2], wind[0], wind[1],
                          wind[2], trig, x);
        return;
    }
    qs_lane_rigid_body_rk4(&pl->body, h, input, gamma[0], gamma[1], gamma[2], wind[0], wind[1],
                           wind[2], x);
    within = qs_lane_rigid_body_renormalise(x);
    pl->drifted = qs_lane_any(qs_lane_mask_not(within));
    for (k = 0; k < QS_W; ++k)
        pl->drift[k] = !pl->drifted || qs_lane_mask_get(within, k) ? QS_OK : QS_DOMAIN_ATTITUDE;
}

/* The rigid body's ideal measurement at every lane (qs_rigid_body_measure over lanes) and the
 * paper 12-state it contains (qs_plant_paper_state: position, Euler angles, velocity, Euler
 * rates), which the metrics, the records and the exits read. */
static void rigid_measure(const qs_lane *x, qs_lane_measurement *m, qs_lane paper[12])
{
    int i;
    qs_lane_rigid_body_measure(x, m);
    for (i = 0; i < 3; ++i) {
        paper[QS_X + i] = m->position[i];
        paper[QS_THETA + i] = m->euler[i];
        paper[QS_X_DOT + i] = m->velocity[i];
        paper[QS_THETA_DOT + i] = m->euler_rate[i];
    }
}

#endif /* QUADSMC_FLY_LANES_PLANT_H */
