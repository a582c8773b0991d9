/* dryden_lane.h - the Dryden turbulence of W flights stepped together (sim/wind.c's qs_wind_step
 * and sim/dryden.c's qs_dryden_step without gust rates), for the batch kernel: the same
 * operations in the same order lane by lane, so each flight's turbulence is the same bits as
 * its own qs_wind_step would give.
 *
 * Per lane: the airspeed of the frozen field and its tolerance, the u, v, w filters, and the
 * random streams u, v, w as their Philox counters (each Box-Muller pair takes one whole block,
 * drawn for all lanes at once by philox_lane.h, so a stream never holds words between steps)
 * with u's spare variate. What stays per flight: the filter coefficients, recomputed by
 * dryden.c's own cache (qs_dryden_coeffs_at) for the lanes whose airspeed moved past the
 * tolerance. The Box-Muller pair is normal_lane.h's over lanes in double (rng.c's
 * qs_rng_normal_pair is it at one lane), lane by lane in float. The world-frame turbulence of
 * each step is written to the flight's qs_wind_state, where the kernel's winds and records read
 * it; the rest of that state (its filters, streams and airspeed) is left as it was at the start
 * and is not read. */
#ifndef QUADSMC_DRYDEN_LANE_H
#define QUADSMC_DRYDEN_LANE_H

#include <math.h>

#include "../sim/sim_internal.h"
#include "normal_lane.h"
#include "philox_lane.h"

typedef struct {
    qs_lane x_u, x_v[2], x_w[2];               /* the normalised filter states */
    qs_lane spare_u;                           /* stream u's second variate, where kept */
    qs_lane_mask has_spare_u;
    qs_lane_u64 counter[3][4], key[2];         /* streams u, v, w: Philox counter; the seed */
    qs_lane phi_u, chol_u, phi_v[4], chol_v[3], phi_w[4], chol_w[3], gain[3];
    qs_lane coef_airspeed;                     /* V of those coefficients (NaN: none yet) */
    qs_lane airspeed_used, mean[3], heading_cos, heading_sin;
    qs_lane fixed_airspeed, v_min, tolerance, dt;
    qs_lane_mask fixed;                        /* the airspeed is fixed_airspeed */
} qs_lane_turbulence;

/* Whether the turbulence of this wind can be stepped in lanes from this state (just after
 * qs_wind_init): no gust rates, a positive step, and the streams u, v, w holding no words and v,
 * w no spare (what qs_dryden_init leaves). */
static inline int qs_lane_turbulence_fits(const qs_wind_state *ws, const qs_wind_config *w,
                                          qs_real dt)
{
    int s;
    if (!w->turbulence || w->dryden.enable_rates || !(dt > 0))
        return 0;
    for (s = 0; s < 3; ++s)
        if (ws->dryden.rng[s].buffered != 0 || (s > 0 && ws->dryden.rng[s].has_spare))
            return 0;
    return 1;
}

/* Lane k from flight k's wind state just after qs_wind_init (qs_lane_turbulence_fits) and its
 * step dt. */
static void qs_lane_turbulence_put(qs_lane_turbulence *t, int k, const qs_wind_state *ws,
                                   const qs_wind_config *w, qs_real dt)
{
    const qs_dryden_state *st = &ws->dryden;
    int s, i;
    qs_lane_set(&t->x_u, k, st->x_u);
    for (i = 0; i < 2; ++i) {
        qs_lane_set(&t->x_v[i], k, st->x_v[i]);
        qs_lane_set(&t->x_w[i], k, st->x_w[i]);
    }
    qs_lane_set(&t->spare_u, k, (qs_real)st->rng[0].spare_normal);
    qs_lane_mask_set(&t->has_spare_u, k, st->rng[0].has_spare);
    for (s = 0; s < 3; ++s)
        for (i = 0; i < 4; ++i)
            QS_LANE_U64_SET(t->counter[s][i], k, st->rng[s].counter[i]);
    QS_LANE_U64_SET(t->key[0], k, st->rng[0].key[0]);
    QS_LANE_U64_SET(t->key[1], k, st->rng[0].key[1]);
    qs_lane_set(&t->coef_airspeed, k, (qs_real)NAN);
    qs_lane_set(&t->airspeed_used, k, ws->airspeed_used);
    for (i = 0; i < 3; ++i)
        qs_lane_set(&t->mean[i], k, ws->mean[i]);
    qs_lane_set(&t->heading_cos, k, ws->heading_cos);
    qs_lane_set(&t->heading_sin, k, ws->heading_sin);
    qs_lane_set(&t->fixed_airspeed, k, w->airspeed);
    qs_lane_mask_set(&t->fixed, k, w->airspeed_fixed);
    qs_lane_set(&t->v_min, k, qs_dryden_v_min(&w->dryden));
    qs_lane_set(&t->tolerance, k, w->airspeed_tolerance);
    qs_lane_set(&t->dt, k, dt);
}

/* Lane k of the coefficients from dryden.c's cache. */
static void turbulence_coefficients(qs_lane_turbulence *t, int k, const qs_dryden_coeffs *c,
                                    qs_real V)
{
    int i;
    qs_lane_set(&t->phi_u, k, c->phi_u);
    qs_lane_set(&t->chol_u, k, c->chol_u);
    for (i = 0; i < 4; ++i) {
        qs_lane_set(&t->phi_v[i], k, c->phi_v[i]);
        qs_lane_set(&t->phi_w[i], k, c->phi_w[i]);
    }
    for (i = 0; i < 3; ++i) {
        qs_lane_set(&t->chol_v[i], k, c->chol_v[i]);
        qs_lane_set(&t->chol_w[i], k, c->chol_w[i]);
        qs_lane_set(&t->gain[i], k, c->gain[i]);
    }
    qs_lane_set(&t->coef_airspeed, k, V);
}

/* One Box-Muller pair of stream s for the lanes `wanted` (the next block of each, the counter
 * advanced past it, the 64-bit carry included); other lanes' first and second are left. */
static void turbulence_pairs(qs_lane_turbulence *t, int s, unsigned wanted, qs_lane *first,
                             qs_lane *second)
{
    qs_lane_u64 block[4];
    int i, k;
    for (i = 0; i < 4; ++i)
        block[i] = t->counter[s][i];
    qs_lane_philox4x32_10(block, t->key);
#ifndef QS_USE_FLOAT
    {
        const qs_lane_mask drawn = qs_lane_mask_from_flags(wanted);
        qs_lane z1, z2;
        qs_lane_normal_pair(block, &z1, &z2);
        *first = qs_lane_select(drawn, z1, *first);
        *second = qs_lane_select(drawn, z2, *second);
    }
#endif
    for (k = 0; k < QS_W; ++k) {
        uint64_t lo;
        if (!(wanted >> k & 1))
            continue;
#ifdef QS_USE_FLOAT
        {
            double z1, z2;
            uint32_t word[4];
            for (i = 0; i < 4; ++i)
                word[i] = (uint32_t)QS_LANE_U64_GET(block[i], k);
            qs_rng_normal_pair(word[0], word[1], word[2], word[3], &z1, &z2);
            qs_lane_set(first, k, (qs_real)z1);
            qs_lane_set(second, k, (qs_real)z2);
        }
#endif
        lo = (QS_LANE_U64_GET(t->counter[s][0], k) + 1u) & 0xFFFFFFFFu;
        QS_LANE_U64_SET(t->counter[s][0], k, lo);
        if (lo == 0u)
            QS_LANE_U64_SET(t->counter[s][1], k, (QS_LANE_U64_GET(t->counter[s][1], k) + 1u) & 0xFFFFFFFFu);
    }
}

/* dryden.c's exact double-pole step z <- Phi z + L n, in its order. */
static inline void turbulence_second_order(qs_lane z[2], const qs_lane phi[4], const qs_lane l[3],
                                           qs_lane n0, qs_lane n1)
{
    const qs_lane z0 = z[0], z1 = z[1];
    z[0] = phi[0] * z0 + phi[1] * z1 + l[0] * n0;
    z[1] = phi[2] * z0 + phi[3] * z1 + l[1] * n0 + l[2] * n1;
}

/* One turbulence step of dt for the lanes `stepping` (bit k: lane k; each one's flight ws[k],
 * w[k]) at their velocities: qs_wind_step lane by lane. The new world-frame turbulence goes to
 * world (every lane) and to each stepping flight's ws[k]->turbulence. */
static void qs_lane_turbulence_step(qs_lane_turbulence *t, qs_wind_state *const ws[],
                                    const qs_wind_config *const w[], unsigned stepping,
                                    const qs_lane velocity[3], qs_lane world[3])
{
    const qs_lane_mask on = qs_lane_mask_from_flags(stepping);
    qs_lane speed2 = qs_lane_splat(0), free_air, v, V, n_u, n_v[2], n_w[2], x_u, out[3];
    qs_lane x_v[2], x_w[2], cv, cw;
    unsigned refresh, fresh_u;
    int i, k;
    for (i = 0; i < 3; ++i) {   /* qs_wind_airspeed */
        const qs_lane d = velocity[i] - t->mean[i];
        speed2 += d * d;
    }
    free_air = qs_lane_sqrt(speed2);
    free_air = qs_lane_select(free_air > t->v_min, free_air, t->v_min);
    v = qs_lane_select(t->fixed, t->fixed_airspeed, free_air);
    t->airspeed_used = qs_lane_select(
        on & (qs_lane_abs(v - t->airspeed_used) > t->tolerance * t->airspeed_used), v,
        t->airspeed_used);
    V = qs_lane_select(t->airspeed_used > t->v_min, t->airspeed_used, t->v_min);
    refresh = qs_lane_mask_bits(V != t->coef_airspeed) & stepping;
    for (k = 0; k < QS_W && refresh; ++k)
        if (refresh >> k & 1)
            turbulence_coefficients(t, k,
                                    qs_dryden_coeffs_at(&ws[k]->dryden, &w[k]->dryden,
                                                        qs_lane_get(V, k), qs_lane_get(t->dt, k)),
                                    qs_lane_get(V, k));
    /* the draws: u's spare where kept, else a new pair whose second is kept; v, w a pair each */
    fresh_u = stepping & ~qs_lane_mask_bits(t->has_spare_u);
    n_u = t->spare_u;
    if (fresh_u)
        turbulence_pairs(t, 0, fresh_u, &n_u, &t->spare_u);
    t->has_spare_u = (on & qs_lane_mask_from_flags(fresh_u))
                     | (qs_lane_mask_not(on) & t->has_spare_u);
    n_v[0] = n_v[1] = n_w[0] = n_w[1] = qs_lane_splat(0);
    turbulence_pairs(t, 1, stepping, &n_v[0], &n_v[1]);
    turbulence_pairs(t, 2, stepping, &n_w[0], &n_w[1]);
    /* the filters (qs_dryden_step) and their output */
    x_u = t->phi_u * t->x_u + t->chol_u * n_u;
    for (i = 0; i < 2; ++i) {
        x_v[i] = t->x_v[i];
        x_w[i] = t->x_w[i];
    }
    turbulence_second_order(x_v, t->phi_v, t->chol_v, n_v[0], n_v[1]);
    turbulence_second_order(x_w, t->phi_w, t->chol_w, n_w[0], n_w[1]);
    t->x_u = qs_lane_select(on, x_u, t->x_u);
    for (i = 0; i < 2; ++i) {
        t->x_v[i] = qs_lane_select(on, x_v[i], t->x_v[i]);
        t->x_w[i] = qs_lane_select(on, x_w[i], t->x_w[i]);
    }
    cv = QS_DRYDEN_C1 * t->x_v[0] + QS_DRYDEN_C2 * t->x_v[1];
    cw = QS_DRYDEN_C1 * t->x_w[0] + QS_DRYDEN_C2 * t->x_w[1];
    out[0] = t->gain[0] * t->x_u;
    out[1] = t->gain[1] * cv;
    out[2] = t->gain[2] * cw;
    /* wind.c's rotate_heading */
    world[0] = t->heading_cos * out[0] - t->heading_sin * out[1];
    world[1] = t->heading_sin * out[0] + t->heading_cos * out[1];
    world[2] = out[2];
    for (k = 0; k < QS_W; ++k)
        if (stepping >> k & 1)
            for (i = 0; i < 3; ++i)
                ws[k]->turbulence[i] = qs_lane_get(world[i], k);
}

#endif /* QUADSMC_DRYDEN_LANE_H */
