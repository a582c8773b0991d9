/* wind.c - the wind the vehicle flies in: mean wind, Dryden turbulence (dryden.c) and the 1-cosine
 * gust, in the world frame, and a generator of turbulence series for `quadsmc wind`. */
#include "sim_internal.h"

/* (u, v, w) along the heading, across it to the left and up, to world axes. */
static void rotate_heading(qs_real c, qs_real s, const qs_real uvw[3], qs_real world[3])
{
    world[0] = c * uvw[0] - s * uvw[1];
    world[1] = s * uvw[0] + c * uvw[1];
    world[2] = uvw[2];
}

void qs_wind_heading_to_world(qs_real heading, const qs_real uvw[3], qs_real world[3])
{
    qs_real s, c;
    qs_sincos(heading, &s, &c);
    rotate_heading(c, s, uvw, world);
}

/* n steps of turbulence at a fixed airspeed: out holds n rows of u, v, w, p, q, r. */
void qs_dryden_generate(qs_dryden_state *st, const qs_dryden_params *p, qs_real airspeed,
                        qs_real dt, size_t n, qs_real *out)
{
    size_t i;
    if (n == 0)
        return;
    qs_dryden_output(st, p, out);
    for (i = 1; i < n; ++i)
        qs_dryden_step(st, p, airspeed, dt, out + 6 * i);
}

/* Frozen-field airspeed (dryden.md): fixed, or V = max(|v - W_mean|, v_min). */
qs_real qs_wind_airspeed(const qs_wind_config *w, const qs_real mean[3], const qs_real velocity[3])
{
    qs_real speed2 = 0;
    int i;
    if (w->airspeed_fixed)
        return w->airspeed;
    for (i = 0; i < 3; ++i) {
        const qs_real d = velocity[i] - mean[i];
        speed2 += d * d;
    }
    return qs_dryden_airspeed(&w->dryden, QS_SQRT(speed2));
}

void qs_wind_init(qs_wind_state *ws, const qs_wind_config *w, uint64_t seed, const qs_real velocity[3])
{
    qs_sincos(w->mean_heading, &ws->heading_sin, &ws->heading_cos);
    ws->mean[0] = w->mean_speed * ws->heading_cos;
    ws->mean[1] = w->mean_speed * ws->heading_sin;
    ws->mean[2] = 0;
    ws->active = w->mean_speed != 0 || w->turbulence || w->gust.duration > 0;
    ws->airspeed_used = qs_wind_airspeed(w, ws->mean, velocity);
    ws->turbulence[0] = ws->turbulence[1] = ws->turbulence[2] = 0;
    if (w->turbulence) {
        qs_real out[6];
        qs_dryden_init(&ws->dryden, &w->dryden, seed);
        qs_dryden_output(&ws->dryden, &w->dryden, out);
        rotate_heading(ws->heading_cos, ws->heading_sin, out, ws->turbulence);
    }
}

/* Advance the turbulence by dt (one or more plant steps). The filter coefficients follow the
 * airspeed, updated when it has changed by more than airspeed_tolerance (relative): the
 * normalised state is kept, so the variance stays sigma^2 whatever the airspeed does. */
void qs_wind_step(qs_wind_state *ws, const qs_wind_config *w, const qs_real velocity[3], qs_real dt)
{
    qs_real out[6], v;
    if (!w->turbulence)
        return;
    v = qs_wind_airspeed(w, ws->mean, velocity);
    if (QS_FABS(v - ws->airspeed_used) > w->airspeed_tolerance * ws->airspeed_used)
        ws->airspeed_used = v;
    qs_dryden_step(&ws->dryden, &w->dryden, ws->airspeed_used, dt, out);
    rotate_heading(ws->heading_cos, ws->heading_sin, out, ws->turbulence);
}

/* W(t) = mean + turbulence (held over the plant step) + gust(t). */
void qs_wind_eval(const qs_wind_state *ws, const qs_wind_config *w, qs_real t, qs_real wind[3])
{
    qs_real gust[3] = {0, 0, 0};
    int i;
    if (w->gust.duration > 0)
        qs_gust_eval(&w->gust, t, gust);
    for (i = 0; i < 3; ++i)
        wind[i] = ws->mean[i] + ws->turbulence[i] + gust[i];
}
