/* flight_internal.h - what the flight code (controllers, references, mixer) shares between its files;
 * not part of the public API. Nothing here depends on the simulation code. */
#ifndef QUADSMC_FLIGHT_INTERNAL_H
#define QUADSMC_FLIGHT_INTERNAL_H

#include "../internal.h"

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

#endif /* QUADSMC_FLIGHT_INTERNAL_H */
