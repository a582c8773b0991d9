/* fly_lanes_wind.h - the batch kernel's wind (fly_lanes.h): every lane's wind over a plant step,
 * and the turbulence advanced at its steps, flight by flight (sim/wind.c) with the random blocks
 * of all the group's flights drawn at once over lanes (philox_lane.h). Compiled once per ISA level
 * with the kernel. */
#ifndef QUADSMC_FLY_LANES_WIND_H
#define QUADSMC_FLY_LANES_WIND_H

#include "fly_lanes_flight.h"
#include "philox_lane.h"

/* The wind of every lane at t, t + h/2 and t + h of a step (sim.c's qs_sim_step_winds, flight
 * by flight, for the flights `flying`: bit k for flight k; the other lanes still air). */
static void winds_of_step(const lane_flight *f, int count, unsigned flying, qs_real t, qs_real h,
                          qs_lane wind[3][3])
{
    int i, j, k;
    for (j = 0; j < 3; ++j)
        for (i = 0; i < 3; ++i)
            wind[j][i] = qs_lane_splat(0);
    for (k = 0; k < count; ++k) {
        qs_real w[3][3];
        if (!(flying >> k & 1) || !f[k].wind.active)
            continue;
        qs_sim_step_winds(&f[k].wind, &f[k].sc->wind, t, h, w);
        for (j = 0; j < 3; ++j)
            for (i = 0; i < 3; ++i)
                qs_lane_set(&wind[j][i], k, w[j][i]);
    }
}

/* The next block of turbulence streams 0 .. streams - 1 of each flight of `stepping` whose next
 * normal generates one (qs_rng_wants_block), ten Philox rounds for all of them at once, handed to
 * each stream (qs_rng_refill): the draws of qs_wind_step are then the same bits as with blocks of
 * its own. A block served to a stream that does not draw this step (a gust-rate stream without a
 * usable span) is the one its next draw would have made. */
static void turbulence_blocks(lane_flight *f, int count, unsigned stepping, int streams)
{
    int s, i, k;
    for (s = 0; s < streams; ++s) {
        qs_lane_u64 lanes[6];   /* counter 0..3, key 0..1 */
        unsigned served = 0;
        for (i = 0; i < 6; ++i)
            lanes[i] = (qs_lane_u64){0};
        for (k = 0; k < count; ++k) {
            const qs_rng *rng = &f[k].wind.dryden.rng[s];
            if (!(stepping >> k & 1) || !qs_rng_wants_block(rng))
                continue;
            served |= 1u << k;
            QS_LANE_U64_SET(lanes[0], k, rng->counter[0]);
            QS_LANE_U64_SET(lanes[1], k, rng->counter[1]);
            QS_LANE_U64_SET(lanes[2], k, rng->counter[2]);
            QS_LANE_U64_SET(lanes[3], k, rng->counter[3]);
            QS_LANE_U64_SET(lanes[4], k, rng->key[0]);
            QS_LANE_U64_SET(lanes[5], k, rng->key[1]);
        }
        if (!served)
            continue;
        qs_lane_philox4x32_10(lanes, lanes + 4);
        for (k = 0; k < count; ++k) {
            uint32_t block[4];
            if (!(served >> k & 1))
                continue;
            for (i = 0; i < 4; ++i)
                block[i] = (uint32_t)QS_LANE_U64_GET(lanes[i], k);
            qs_rng_refill(&f[k].wind.dryden.rng[s], block);
        }
    }
}

/* The turbulence of every flight of `flying` whose turbulence steps after plant step `step`
 * (sim.c: every wind_every plant steps of h), at the velocity of its lane; 1 if any did. */
static int turbulence_advance(lane_flight *f, int count, unsigned flying, const qs_lane *velocity,
                              size_t step, qs_real h)
{
    unsigned stepping = 0;
    int i, k, streams = 3;   /* u, v, w; and p, q, r where a flight asks for gust rates */
    for (k = 0; k < count; ++k)
        if ((flying >> k & 1) && f[k].sc->wind.turbulence && (step + 1) % f[k].wind_every == 0) {
            stepping |= 1u << k;
            streams = f[k].sc->wind.dryden.enable_rates ? 6 : streams;
        }
    if (!stepping)
        return 0;
    turbulence_blocks(f, count, stepping, streams);
    for (k = 0; k < count; ++k) {
        qs_real v[3];
        if (!(stepping >> k & 1))
            continue;
        for (i = 0; i < 3; ++i)
            v[i] = qs_lane_get(velocity[i], k);
        qs_wind_step(&f[k].wind, &f[k].sc->wind, v, (qs_real)f[k].wind_every * h);
    }
    return 1;
}

#endif /* QUADSMC_FLY_LANES_WIND_H */
