/* fly_lanes_wind.h - the batch kernel's wind (fly_lanes.h): every lane's wind over a plant step,
 * and the turbulence advanced at its steps, in lanes (dryden_lane.h) or flight by flight
 * (sim/wind.c). Compiled once per ISA level with the kernel. */
#ifndef QUADSMC_FLY_LANES_WIND_H
#define QUADSMC_FLY_LANES_WIND_H

#include "fly_lanes_flight.h"
#include "dryden_lane.h"

/* The group's turbulence: in lanes (dryden_lane.h) when every flight with turbulence can be
 * stepped there (qs_lane_turbulence_fits) and all step at the same plant steps, else flight by
 * flight (qs_wind_step: gust rates, or flights of one group with different update rates). */
typedef struct {
    int in_lanes;
    qs_lane_turbulence lanes;
    qs_lane mean[3], turbulence[3];   /* every flight's mean wind and turbulence, world frame */
    qs_lane_mask active;              /* the flights with any wind (qs_wind_state's active) */
    int any_gust;                     /* some flight has a gust */
    size_t every;   /* the plant steps between turbulence steps where every flight's are the same,
                       else 1 (the flights are looked at every step); 0: no turbulence */
} lane_wind;

/* After each flight's qs_wind_init and wind_every. */
static void wind_init(lane_wind *lw, const lane_flight *f, int count, qs_real h)
{
    int i, k;
    memset(lw, 0, sizeof *lw);
    lw->in_lanes = 1;
    for (k = 0; k < count; ++k) {
        for (i = 0; i < 3; ++i) {
            qs_lane_set(&lw->mean[i], k, f[k].wind.mean[i]);
            qs_lane_set(&lw->turbulence[i], k, f[k].wind.turbulence[i]);
        }
        qs_lane_mask_set(&lw->active, k, f[k].wind.active);
        lw->any_gust |= f[k].wind.active && f[k].sc->wind.gust.duration > 0;
    }
    for (k = 0; k < count; ++k) {
        const qs_wind_config *w = &f[k].sc->wind;
        const qs_real dt = (qs_real)f[k].wind_every * h;
        const int same = lw->every == 0 || lw->every == f[k].wind_every;
        if (!w->turbulence)
            continue;
        lw->in_lanes &= same && qs_lane_turbulence_fits(&f[k].wind, w, dt);
        lw->every = same ? f[k].wind_every : 1;
        qs_lane_turbulence_put(&lw->lanes, k, &f[k].wind, w, dt);
    }
}

/* The wind of every lane at t, t + h/2 and t + h of a step: sim.c's qs_sim_step_winds for the
 * flights `flying` (bit k: flight k; the other lanes still air), over lanes where no flight has
 * a gust (mean + turbulence + 0, as qs_wind_eval adds them, at all three), else flight by
 * flight. */
static void winds_of_step(const lane_wind *lw, const lane_flight *f, int count, unsigned flying,
                          qs_real t, qs_real h, qs_lane wind[3][3])
{
    int i, j, k;
    if (!lw->any_gust) {
        const qs_lane_mask blowing = lw->active & qs_lane_mask_from_flags(flying);
        for (i = 0; i < 3; ++i) {
            const qs_lane now = qs_lane_select(blowing, lw->mean[i] + lw->turbulence[i] + QS_R(0.0),
                                               qs_lane_splat(0));
            for (j = 0; j < 3; ++j)
                wind[j][i] = now;
        }
        return;
    }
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

/* The turbulence of every flight of `flying` whose turbulence steps after plant step `step`
 * (sim.c: every wind_every plant steps of h), at the velocity of its lane; 1 if any did. */
static int turbulence_advance(lane_wind *lw, lane_flight *f, int count, unsigned flying,
                              const qs_lane *velocity, size_t step, qs_real h)
{
    qs_wind_state *ws[QS_W];
    const qs_wind_config *w[QS_W];
    unsigned stepping = 0;
    int i, k;
    for (k = 0; k < QS_W; ++k) {
        ws[k] = &f[k < count ? k : 0].wind;
        w[k] = &f[k < count ? k : 0].sc->wind;
        if (k < count && (flying >> k & 1) && w[k]->turbulence
            && (step + 1) % f[k].wind_every == 0)
            stepping |= 1u << k;
    }
    if (!stepping)
        return 0;
    if (lw->in_lanes) {
        const qs_lane_mask on = qs_lane_mask_from_flags(stepping);
        qs_lane world[3];
        qs_lane_turbulence_step(&lw->lanes, ws, w, stepping, velocity, world);
        for (i = 0; i < 3; ++i)
            lw->turbulence[i] = qs_lane_select(on, world[i], lw->turbulence[i]);
        return 1;
    }
    for (k = 0; k < count; ++k) {
        qs_real v[3];
        if (!(stepping >> k & 1))
            continue;
        for (i = 0; i < 3; ++i)
            v[i] = qs_lane_get(velocity[i], k);
        qs_wind_step(ws[k], w[k], v, (qs_real)f[k].wind_every * h);
        for (i = 0; i < 3; ++i)
            qs_lane_set(&lw->turbulence[i], k, ws[k]->turbulence[i]);
    }
    return 1;
}

#endif /* QUADSMC_FLY_LANES_WIND_H */
