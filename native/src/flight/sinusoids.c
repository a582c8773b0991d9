/* sinusoids.c - the Table 1 disturbances Gamma_i(t) as a controller that knows them evaluates them
 * (feed-forward and literal readings); the plant steps them by rotation (sim/paper_plant.c). In a
 * float build the phase omega t is taken in turns, whole turns dropped first (qs_turns_rad,
 * internal.h), so that it keeps its accuracy however long the flight. */
#include "flight_internal.h"

#ifdef QS_USE_FLOAT
/* The quadrant k and the rest r, |r| <= pi/4, of an angle of u turns: the nearest quarter turn
 * k/4 is taken off exactly in turns, and the quadrant is applied by symmetry, so that sin and cos
 * see their short path only. */
static long quadrant_of_turns(qs_real u, qs_real *r)
{
    const qs_real quarter = qs_floor(4 * u + QS_R(0.5));
    *r = 2 * QS_PI * (u - QS_R(0.25) * quarter);
    return (long)(quarter - 4 * qs_floor(QS_R(0.25) * quarter));   /* quarter mod 4 */
}

static void sincos_turns(qs_real u, qs_real *s, qs_real *c)
{
    qs_real r, s0, c0;
    const long k = quadrant_of_turns(u, &r);
    qs_sincos(r, &s0, &c0);
    switch (k) {
    case 1:  *s = c0;  *c = -s0; break;
    case 2:  *s = -s0; *c = -c0; break;
    case 3:  *s = -c0; *c = s0;  break;
    default: *s = s0;  *c = c0;  break;
    }
}

static qs_real sin_turns(qs_real u)
{
    qs_real r;
    switch (quadrant_of_turns(u, &r)) {
    case 1:  return QS_COS(r);
    case 2:  return -QS_SIN(r);
    case 3:  return -QS_COS(r);
    default: return QS_SIN(r);
    }
}
#endif

/* Gamma_i = A_i sin(w_i t + phase_i) and its derivatives A_i w_i cos(.) and -A_i w_i^2 sin(.),
 * orders 0 .. n_orders - 1 (n_orders 1 to 3), at t = t_whole + t_fraction. In float the phase is
 * taken in turns (qs_turns_rad, internal.h), whole turns dropped before the sine. */
void qs_sinusoid_channel(const qs_sinusoids *d, int i, qs_real t_whole, qs_real t_fraction,
                         int n_orders, qs_real out[3])
{
    const qs_real a = d->amplitude[i], w = d->omega[i];
    qs_real s, c;
    int k;
    if (a == 0) {
        for (k = 0; k < n_orders; ++k)
            out[k] = 0;
        return;
    }
#ifdef QS_USE_FLOAT
    {
        const qs_real u = qs_turns_rad(w, t_whole, t_fraction) + d->phase[i] * QS_INV_TWO_PI_HI;
        if (n_orders > 1)
            sincos_turns(u, &s, &c);
        else
            s = sin_turns(u), c = 0;
    }
#else
    {   /* double keeps 1e-10 rad at t = 10,000 s without the reduction; this is the formula
         * every double result was computed with, kept bit for bit (docs/embedded.md) */
        const qs_real arg = w * t_whole + w * t_fraction + d->phase[i];
        if (n_orders > 1)
            qs_sincos(arg, &s, &c);
        else
            s = QS_SIN(arg), c = 0;
    }
#endif
    out[0] = a * s;
    if (n_orders > 1)
        out[1] = a * w * c;
    if (n_orders > 2)
        out[2] = -a * w * w * s;
}

/* Table 1 disturbances, or their derivative of the given order (0, 1 or 2), channel order x, y, z,
 * theta, phi, psi. */
void qs_sinusoids_eval_split(const qs_sinusoids *d, qs_real t_whole, qs_real t_fraction,
                             int derivative, qs_real out[6])
{
    const int order = derivative < 0 ? 0 : (derivative > 2 ? 2 : derivative);
    qs_real value[3];
    int i;
    for (i = 0; i < 6; ++i) {
        qs_sinusoid_channel(d, i, t_whole, t_fraction, order + 1, value);
        out[i] = value[order];
    }
}

void qs_sinusoids_eval(const qs_sinusoids *d, qs_real t, int derivative, qs_real out[6])
{
    qs_sinusoids_eval_split(d, t, 0, derivative, out);
}
