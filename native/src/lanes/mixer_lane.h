/* mixer_lane.h - the mixer's allocation (flight/mixer.c, whose top comment states the allocation
 * f = A^+ (T, M) and both saturation rules) written once over qs_lane (lane.h): mixer.c's
 * qs_mixer_allocate is this at one lane, and the lane kernels run it at W lanes, each flight with
 * its own mixer, so that both give the same bits (native/tests/lanes/lane_check.c). The rotor
 * count and the rule are one for all lanes (the caller groups by them).
 *   QS_SATURATION_CLIP: w_i = sgn(s_i) sqrt(|s_i|), s_i = f_i / k_eta, clipped, entirely over
 *     lanes (the clip by selects, saturated where it changed a value).
 *   QS_SATURATION_PRIORITIZED: step 1 (f = f_rp + f_yaw and whether it fits) and
 *     w_i = sqrt(f_i / k_eta), clipped, over lanes; a lane whose f does not fit (rare) goes
 *     through steps 2 and 3 on its own before the square root (mixer.c's qs_mixer_desaturate on
 *     that lane's parts, its f written back into the lane), so a group where every lane fits
 *     takes no branch but the rule's.
 * Entries from n_rotors on are 0. */
#ifndef QUADSMC_MIXER_LANE_H
#define QUADSMC_MIXER_LANE_H

#include "../flight/flight_internal.h"
#include "flight_lane.h"

#if QS_W == 1

typedef qs_mixer qs_lane_mixer;

/* lane k (there is one) of d from the scalar mixer s */
static inline void qs_lane_mixer_put(qs_lane_mixer *d, int k, const qs_mixer *s)
{
    (void)k;
    *d = *s;
}

/* steps 2 and 3 of the prioritized rule for lane k: at one lane the lanes are the flight's own
 * arrays (f and rpt are written) */
static inline int qs_lane_mixer_desaturate(int n, qs_lane f_min, qs_lane f_max,
                                           const qs_lane a[8], const qs_lane base[8],
                                           const qs_lane rp[8], qs_lane rpt[8],
                                           const qs_lane yaw[8], qs_lane f[8], int k)
{
    (void)k;
    return qs_mixer_desaturate(n, f_min, f_max, a, base, rp, rpt, yaw, f);
}

#else /* QS_W > 1 */

/* qs_mixer's fields that the allocation reads, one lane per flight (the allocation matrix A is not
 * read); n_rotors and saturation are the group's. */
typedef struct {
    int n_rotors, saturation;   /* the same in every lane */
    qs_lane inverse[QS_MAX_ROTORS][4];
    qs_lane k_eta, speed_min, speed_max;
} qs_lane_mixer;

/* Lane k of d from the scalar mixer s (n_rotors and saturation are s's: the same for every lane).
 * Fill every lane before allocating (a tail group repeats a flight). */
static inline void qs_lane_mixer_put(qs_lane_mixer *d, int k, const qs_mixer *s)
{
    int i, j;
    d->n_rotors = s->n_rotors;
    d->saturation = s->saturation;
    for (i = 0; i < QS_MAX_ROTORS; ++i)
        for (j = 0; j < 4; ++j)
            qs_lane_set(&d->inverse[i][j], k, s->inverse[i][j]);
    qs_lane_set(&d->k_eta, k, s->k_eta);
    qs_lane_set(&d->speed_min, k, s->speed_min);
    qs_lane_set(&d->speed_max, k, s->speed_max);
}

/* steps 2 and 3 of the prioritized rule for lane k: its parts taken out of the lanes, its f
 * written back into lane k of f */
static inline int qs_lane_mixer_desaturate(int n, qs_lane f_min, qs_lane f_max,
                                           const qs_lane a[8], const qs_lane base[8],
                                           const qs_lane rp[8], qs_lane rpt[8],
                                           const qs_lane yaw[8], qs_lane f[8], int k)
{
    qs_real a_k[8], base_k[8], rp_k[8], rpt_k[8], yaw_k[8], f_k[8];
    int i, given_up;
    for (i = 0; i < n; ++i) {
        a_k[i] = qs_lane_get(a[i], k);
        base_k[i] = qs_lane_get(base[i], k);
        rp_k[i] = qs_lane_get(rp[i], k);
        rpt_k[i] = qs_lane_get(rpt[i], k);
        yaw_k[i] = qs_lane_get(yaw[i], k);
    }
    given_up = qs_mixer_desaturate(n, qs_lane_get(f_min, k), qs_lane_get(f_max, k), a_k, base_k,
                                   rp_k, rpt_k, yaw_k, f_k);
    for (i = 0; i < n; ++i)
        qs_lane_set(&f[i], k, f_k[i]);
    return given_up;
}

#endif /* QS_W */

/* mixer.c's clamp: v < lo ? lo : (v > hi ? hi : v) (NaN stays NaN) */
static inline qs_lane qs_lane_mixer_clamp(qs_lane v, qs_lane lo, qs_lane hi)
{
    return qs_lane_select(v < lo, lo, qs_lane_select(v > hi, hi, v));
}

/* Rotor-speed commands for a collective thrust and a body moment, one flight per lane
 * (qs_mixer_allocate); returns the lanes whose command was saturated (at one lane 0 or 1). */
static inline qs_lane_mask qs_lane_mixer_allocate(const qs_lane_mixer *m, qs_lane thrust,
                                                  const qs_lane moment[3],
                                                  qs_lane speed_command[8])
{
    const int n = m->n_rotors;
    const qs_lane lo = m->speed_min, hi = m->speed_max;
    qs_lane_mask saturated = qs_lane_splat(0) != 0;   /* none */
    int i;
    if (m->saturation == QS_SATURATION_CLIP) {
        for (i = 0; i < n; ++i) {
            const qs_lane s = (m->inverse[i][0] * thrust + m->inverse[i][1] * moment[0]
                               + m->inverse[i][2] * moment[1]
                               + m->inverse[i][3] * moment[2]) / m->k_eta;
            const qs_lane w = qs_lane_sgn(s) * qs_lane_sqrt(qs_lane_abs(s));
            speed_command[i] = qs_lane_mixer_clamp(w, lo, hi);
            saturated |= speed_command[i] != w;
        }
    } else {
        /* step 1 of the rule, as mixer.c states it */
        const qs_lane f_min = m->k_eta * m->speed_min * m->speed_min;
        const qs_lane f_max = m->k_eta * m->speed_max * m->speed_max;
        qs_lane a[8], base[8], rp[8], rpt[8], yaw[8], f[8];
        qs_lane_mask fits = qs_lane_mask_not(saturated);   /* all */
        for (i = 0; i < n; ++i) {
            a[i] = m->inverse[i][0];
            base[i] = a[i] * thrust;
            rp[i] = m->inverse[i][1] * moment[0] + m->inverse[i][2] * moment[1];
            rpt[i] = base[i] + rp[i];
            yaw[i] = m->inverse[i][3] * moment[2];
            f[i] = rpt[i] + yaw[i];
            fits &= (f[i] >= f_min) & (f[i] <= f_max);
        }
        if (qs_lane_any(qs_lane_mask_not(fits))) {   /* steps 2 and 3, lane by lane */
            qs_lane given_up = qs_lane_splat(0);
            int k;
            for (k = 0; k < QS_W; ++k)
                if (!qs_lane_mask_get(fits, k))
                    qs_lane_set(&given_up, k,
                                (qs_real)qs_lane_mixer_desaturate(n, f_min, f_max, a, base, rp,
                                                                  rpt, yaw, f, k));
            saturated = given_up != 0;
        }
        for (i = 0; i < n; ++i)   /* the clip only removes rounding: f is in [f_min, f_max] */
            speed_command[i] = qs_lane_mixer_clamp(qs_lane_sqrt(f[i] / m->k_eta), lo, hi);
    }
    for (i = n; i < QS_MAX_ROTORS; ++i)
        speed_command[i] = qs_lane_splat(0);
    return saturated;
}

#endif /* QUADSMC_MIXER_LANE_H */
