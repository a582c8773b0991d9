/* internal.h - small numeric helpers shared by the core's files (not part of the public API). */
#ifndef QUADSMC_INTERNAL_H
#define QUADSMC_INTERNAL_H

#include "quadsmc.h"

/* sgn(v) in {-1, 0, 1} */
static inline qs_real qs_sgn(qs_real v)
{
    return (qs_real)((v > 0) - (v < 0));
}

/* x^e for x >= 0, with the exponents of the paper's laws (1/2, 3/2 of Table 1; the thirds of
 * p/q = 5/3) by sqrt and cbrt, several times cheaper than pow. */
static inline qs_real qs_pow_nonneg(qs_real x, qs_real e)
{
    const qs_real third = QS_R(1.0) / 3;
    if (e == QS_R(0.5))
        return QS_SQRT(x);
    if (e == QS_R(1.5))
        return x * QS_SQRT(x);
    if (e == 1)
        return x;
    if (e == 2)
        return x * x;
    if (QS_FABS(e - third) < QS_R(1e-12))
        return QS_CBRT(x);
    if (QS_FABS(e - 5 * third) < QS_R(1e-12)) {
        const qs_real c = QS_CBRT(x);
        return x * c * c;
    }
    return QS_POW(x, e);
}

/* sign-preserving power sig^a(v) = |v|^a sgn(v); sig^0 is sgn */
static inline qs_real qs_sig(qs_real v, qs_real a)
{
    if (v == 0)
        return 0;
    if (a == 0)
        return qs_sgn(v);
    return qs_pow_nonneg(QS_FABS(v), a) * qs_sgn(v);
}

/* saturation sat(v) = clamp(v, -1, 1) */
static inline qs_real qs_sat(qs_real v)
{
    return v > 1 ? 1 : (v < -1 ? -1 : v);
}

/* eq. (2) from the cosines of the attitude: u = m (g + r) / (cos(theta) cos(phi)). */
static inline qs_real qs_thrust_from_cosines(const qs_plant_params *plant, qs_real r,
                                             qs_real cos_theta, qs_real cos_phi)
{
    return plant->m * (plant->g + r) / (cos_theta * cos_phi);
}

/* Horizontal FTSMC channel (y/roll or x/pitch): everything eqs. (10)-(28) need at one tick. */
typedef struct {
    qs_real position, velocity;      /* y, y_dot (or x, x_dot) */
    qs_real sin_angle, cos_angle;    /* of phi (or theta) */
    qs_real angle_rate;              /* phi_dot (or theta_dot) */
    qs_real reference;               /* y_d (or x_d) */
    qs_real sign;                    /* +1: acceleration +(g+r) tan(angle); -1: the minus of eq. (1) */
    qs_real g_plus_r, r_dot, r_ddot; /* eq. (3), (20) */
    qs_real gamma[3];                /* the channel's Gamma and its first two derivatives */
    qs_real gamma_angle;             /* Gamma of the angle channel */
    qs_real cos_other;               /* cos(phi): cos^2(phi) replaces cos^2(theta) in the printed eq. (42) */
    int want_angle_d;                /* 1: compute the desired angle of eq. (16) (a diagnostic) */
} qs_ftsmc_inputs;

typedef struct {
    qs_real torque;
    qs_real surface;      /* s_e */
    qs_real error;        /* e */
    qs_real error_dot;    /* e_dot */
    qs_real error_ddot_free;  /* e_ddot less its torque term: e_ddot = b tau + this */
    qs_real torque_gain;  /* b */
    qs_real angle_d;      /* desired angle of eq. (16) */
} qs_ftsmc_outputs;

void qs_ftsmc_channel_update(const qs_ftsmc_channel *c, const qs_ftsmc_params *flags,
                             int printed_pitch, const qs_ftsmc_inputs *in, qs_ftsmc_outputs *out);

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

#endif /* QUADSMC_INTERNAL_H */
