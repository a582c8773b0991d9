/* lane_check.c - the lane type (src/lanes/lane.h) and the lane sine and cosine at one width,
 * compiled once per ISA level by native/Makefile (QS_W and -march given there, LANE_CHECK naming
 * the entry point) and run by main.c where the processor has the level: every lane of
 * qs_lane_sincos gives the bits of the scalar qs_sin and qs_cos (compiled for baseline x86-64 in
 * elementary.c), whichever arguments its neighbours hold, and so do qs_lane_cbrt and
 * qs_lane_atan2 of qs_cbrt and qs_atan2 (zeros, infinities, NaN, every quadrant and binade),
 * qs_lane_log_positive of qs_log (every binade), and the Box-Muller pair and its uniform over
 * lanes (normal_lane.h) of rng.c's qs_rng_normal_pair (which is it at one lane) and
 * qs_rng_uniform_from_bits (words 0 and 2^32 - 1 too); select, sqrt, abs, any, gather and
 * scatter (a tail group included) against their scalar meaning; the paper's plant
 * (lanes/paper_plant_lane.h) at W lanes, every lane with its own parameters (drag on, off, with
 * and without body drag), state, input, disturbance and wind, against the scalar
 * qs_plant_derivative bit for bit; its RK4 step against the classical step written here on the
 * scalar derivative; the Table 1 stepper (lanes/sinusoids_lane.h) over 3,000 steps (past two
 * resynchronisations), each lane its own amplitudes, rates, phases and step, against the scalar
 * qs_sinusoids_rk4; the rigid body (lanes/rigid_body_lane.h) at W lanes, every lane its own
 * vehicle (inertia, rotor positions and directions, coefficients, limits, aerodynamics on or off),
 * state (quaternions off unit norm, rotor speeds in and out of their limits), rotor commands
 * (below, within, above the limits), wind and disturbances, against the scalar
 * qs_rigid_body_derivative bit for bit (4, 6 and 8 rotors; wind and disturbances absent too);
 * its RK4 step with the renormalisation after it against the classical step on the scalar
 * derivative and qs_plant_after_step, over 2,000 steps with commands changing at every step; its
 * domain check against qs_plant_status on states not finite, with rotors out of their limits
 * and too fast; a tail group of its parameters; the streaming
 * metrics (lanes/metrics_lane.h) over random signals, every lane its own references, offsets and
 * errors (crossing the bands, exact zeros, sign flips, yaw errors beyond pi), each lane taken out
 * at its own step, against metrics.c on the same samples (the state and the finished results,
 * memcmp); the rigid body's measurement (lanes/rigid_body_lane.h), the Euler-angle maps and the
 * inverse inertia (lanes/euler_lane.h) and SE(3) (lanes/se3_lane.h), every lane its own state
 * (random quaternions off unit norm, exactly the identity, near the Euler singularity
 * |phi| -> pi/2 from inside), body rate, inertia (symmetric, unsymmetric, exactly singular: NaN
 * accelerations), gains, vehicle model and set-point (F = 0 exactly, F along c1), against
 * qs_rigid_body_measure, qs_euler_accel_from_moment, qs_moment_from_euler_accel,
 * qs_body_rate_from_euler_rate, qs_desired_rotation, qs_attitude_error and qs_se3_update for that
 * lane alone, bit for bit; the mixer (lanes/mixer_lane.h) at W lanes, every lane its own mixer (4, 6 and 8
 * rotors, both rules, lopsided layouts) and command (near hover, moderate, strongly saturating,
 * NaN, infinite, zero), lanes that fit and lanes that take the prioritized rule's slow path in one
 * group, against qs_mixer_allocate bit for bit (the speeds and the saturated flag); the
 * super-twisting controller (lanes/sta_lane.h) over 40 ticks against qs_sta_update; the periodic
 * references (lanes/reference_lane.h: set-point, circle, Lissajous, sinusoids), every lane its own
 * parameters (axes that stand and axes that move in one group, negative frequencies, phases up to
 * 1e6 rad), at times from 0 to 1e5 s with fractions, against qs_reference_eval_split lane by
 * lane, every field of the setpoint bit for bit, with qs_lane_floor against qs_floor on special
 * values and the phase reductions against internal.h's; the PX4
 * cascade (lanes/pid_lane.h) over 40 ticks against qs_pid_update (command, memory, diag), and its
 * attitude and rate setpoints on thrust directions down and horizontal and attitudes opposite
 * the desired one; Philox4x32-10 over lanes (lanes/philox_lane.h), every lane its own counter and
 * key (words 0 and 2^32 - 1 among them), against rng.c's qs_philox4x32_10; the Dryden turbulence
 * over lanes (lanes/dryden_lane.h) over 400 steps, every lane its own seed, sigmas, lengths,
 * standard, v_min, mean wind, airspeed rule (fixed or frozen-field) and tolerance, step and
 * velocity (the airspeed crossing its tolerance and its floor), lanes that skip steps and a block
 * counter that carries into its high word, against qs_wind_step on the lane's flight alone. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../../src/internal.h"
#include "../../src/flight/flight_internal.h"
#include "../../src/lanes/lane_sincos.h"
#include "../../src/lanes/metrics_lane.h"
#include "../../src/lanes/mixer_lane.h"
#include "../../src/lanes/paper_plant_lane.h"
#include "../../src/lanes/dryden_lane.h"
#include "../../src/lanes/philox_lane.h"
#include "../../src/lanes/pid_lane.h"
#include "../../src/lanes/reference_lane.h"
#include "../../src/lanes/rigid_body_lane.h"
#include "../../src/lanes/se3_lane.h"
#include "../../src/lanes/sinusoids_lane.h"
#include "../../src/lanes/sta_lane.h"
#include "../../src/sim/sim_internal.h"

static int same_bits(qs_real a, qs_real b)
{
    return memcmp(&a, &b, sizeof a) == 0 || (a != a && b != b);
}

typedef struct {
    qs_real a, b;
    int tag;
} record;   /* a struct with a per-lane field, for gather and scatter */

/* a 64-bit LCG (Knuth's MMIX constants) mapped to [lo, hi) */
static qs_real draw(unsigned long *state, qs_real lo, qs_real hi)
{
    *state = *state * 6364136223846793005UL + 1442695040888963407UL;
    return lo + (hi - lo) * (qs_real)(*state >> 11) * QS_R(1.1102230246251565e-16);
}

/* A random 32-bit word, now and then one of the extremes. */
static uint32_t random_word(unsigned long *rng)
{
    const qs_real pick = draw(rng, 0, 1);
    if (pick < QS_R(0.1))
        return 0u;
    if (pick < QS_R(0.2))
        return 0xFFFFFFFFu;
    return (uint32_t)(draw(rng, 0, 1) * QS_R(4294967295.0));
}

static int check_philox(long *checks)
{
    unsigned long rng = 20261224;
    int failed = 0, trial, k, i;
    for (trial = 0; trial < 2000; ++trial) {
        uint32_t counter[QS_W][4], key[QS_W][2], out[4];
        qs_lane_u64 lanes[6];
        for (k = 0; k < QS_W; ++k) {
            for (i = 0; i < 4; ++i) {
                counter[k][i] = random_word(&rng);
                QS_LANE_U64_SET(lanes[i], k, counter[k][i]);
            }
            for (i = 0; i < 2; ++i) {
                key[k][i] = random_word(&rng);
                QS_LANE_U64_SET(lanes[4 + i], k, key[k][i]);
            }
        }
        qs_lane_philox4x32_10(lanes, lanes + 4);
        for (k = 0; k < QS_W; ++k) {
            qs_philox4x32_10(counter[k], key[k], out);
            for (i = 0; i < 4; ++i) {
                failed += QS_LANE_U64_GET(lanes[i], k) != (uint64_t)out[i];
                ++*checks;
            }
        }
    }
    return failed;
}

/* A wind with turbulence for lane k of the turbulence check: every field its own. */
static void random_turbulent_wind(unsigned long *rng, int k, qs_wind_config *w)
{
    memset(w, 0, sizeof *w);
    w->mean_speed = k % 3 == 0 ? QS_R(0.0) : draw(rng, 0, 6);
    w->mean_heading = draw(rng, -4, 4);
    w->turbulence = 1;
    qs_dryden_params_default(&w->dryden);
    w->dryden.standard = k % 2 ? QS_MIL_HDBK_1797 : QS_MIL_F_8785C;
    w->dryden.sigma_u = draw(rng, 0.1, 2);
    w->dryden.sigma_v = draw(rng, 0.1, 2);
    w->dryden.sigma_w = draw(rng, 0.1, 2);
    w->dryden.L_u = draw(rng, 1, 200);
    w->dryden.L_v = draw(rng, 1, 200);
    w->dryden.L_w = draw(rng, 0.5, 50);
    w->dryden.v_min = k % 4 == 1 ? QS_R(0.0) : draw(rng, 0.2, 3);   /* 0: the 1 m/s floor */
    w->airspeed_fixed = k % 5 == 2;
    w->airspeed = draw(rng, 0.5, 20);
    w->airspeed_tolerance = k % 3 == 1 ? QS_R(0.0) : draw(rng, 0, 0.1);
}

static int check_turbulence(long *checks)
{
    unsigned long rng = 17;
    qs_wind_config config[QS_W];
    qs_wind_state lane_flight[QS_W], own[QS_W];
    qs_wind_state *ws[QS_W];
    const qs_wind_config *w[QS_W];
    qs_lane_turbulence t;
    qs_real dt[QS_W];
    int failed = 0, k, i, step;
    memset(&t, 0, sizeof t);
    for (k = 0; k < QS_W; ++k) {
        qs_real v0[3];
        random_turbulent_wind(&rng, k, &config[k]);
        for (i = 0; i < 3; ++i)
            v0[i] = draw(&rng, -3, 3);
        qs_wind_init(&own[k], &config[k], 1000003u * (uint64_t)(k + 1), v0);
        if (k == QS_W - 1)   /* the u stream's block counter carries within the check */
            own[k].dryden.rng[0].counter[0] = 0xFFFFFFF0u;
        lane_flight[k] = own[k];
        dt[k] = k % 2 ? QS_R(0.01) : draw(&rng, 0.001, 0.05);
        failed += !qs_lane_turbulence_fits(&lane_flight[k], &config[k], dt[k]);
        ++*checks;
        qs_lane_turbulence_put(&t, k, &lane_flight[k], &config[k], dt[k]);
        ws[k] = &lane_flight[k];
        w[k] = &config[k];
    }
    for (step = 0; step < 400; ++step) {
        qs_lane velocity[3], world[3];
        unsigned stepping = 0;
        for (k = 0; k < QS_W; ++k) {
            const int phase = step % 50;   /* in the air's mean: still, slow (about the floor
                                              v_min), fast */
            const qs_real reach = phase < 15 ? QS_R(0.0) : phase < 35 ? QS_R(0.9) : QS_R(8.0);
            for (i = 0; i < 3; ++i)
                qs_lane_set(&velocity[i], k, own[k].mean[i] + draw(&rng, -reach, reach));
            stepping |= (unsigned)((step + k) % 7 != 3) << k;
        }
        qs_lane_turbulence_step(&t, ws, w, stepping, velocity, world);
        for (k = 0; k < QS_W; ++k) {
            qs_real v[3];
            if (!(stepping >> k & 1))
                continue;
            for (i = 0; i < 3; ++i)
                v[i] = qs_lane_get(velocity[i], k);
            qs_wind_step(&own[k], &config[k], v, dt[k]);
            for (i = 0; i < 3; ++i) {
                failed += !same_bits(qs_lane_get(world[i], k), own[k].turbulence[i]);
                failed += !same_bits(lane_flight[k].turbulence[i], own[k].turbulence[i]);
                *checks += 2;
            }
        }
    }
    {   /* a wind with gust rates is not for the lanes */
        qs_wind_config rates = config[0];
        rates.dryden.enable_rates = 1;
        failed += qs_lane_turbulence_fits(&own[0], &rates, QS_R(0.01)) != 0;
        ++*checks;
    }
    return failed;
}

static int check_paper_plant(long *checks)
{
    unsigned long rng = 99;
    int failed = 0, trial, k, i;
    for (trial = 0; trial < 20000; ++trial) {
        qs_plant_params plants[QS_W];
        qs_real x[QS_W][12], u[QS_W][4], d[QS_W][6], w[QS_W][3], dx[12];
        qs_plant_lanes p;
        qs_lane xl[12], ul[4], dl[6], wl[3], dxl[12];
        for (k = 0; k < QS_W; ++k) {
            const int kind = (trial + k) % 4;   /* no drag, rotor drag, + body drag, body alone */
            plants[k].m = draw(&rng, QS_R(0.5), 3);
            plants[k].g = draw(&rng, QS_R(9.7), QS_R(9.9));
            plants[k].d_xy = kind == 1 || kind == 2 ? draw(&rng, 0, QS_R(0.5)) : 0;
            plants[k].d_z = kind == 1 || kind == 2 ? draw(&rng, 0, QS_R(0.5)) : 0;
            plants[k].cd_area = kind >= 2 ? draw(&rng, 0, QS_R(0.1)) : 0;
            plants[k].air_density = draw(&rng, 1, QS_R(1.3));
            for (i = 0; i < 12; ++i)
                x[k][i] = draw(&rng, -3, 3);
            for (i = 0; i < 4; ++i)
                u[k][i] = draw(&rng, -2, 20);
            for (i = 0; i < 6; ++i)
                d[k][i] = draw(&rng, -1, 1);
            for (i = 0; i < 3; ++i)
                w[k][i] = draw(&rng, -8, 8);
        }
        qs_plant_lanes_gather(&p, plants, sizeof plants[0], QS_W);
        for (i = 0; i < 12; ++i)
            xl[i] = qs_lane_gather(&x[0][i], sizeof x[0], QS_W, 0);
        for (i = 0; i < 4; ++i)
            ul[i] = qs_lane_gather(&u[0][i], sizeof u[0], QS_W, 0);
        for (i = 0; i < 6; ++i)
            dl[i] = qs_lane_gather(&d[0][i], sizeof d[0], QS_W, 0);
        for (i = 0; i < 3; ++i)
            wl[i] = qs_lane_gather(&w[0][i], sizeof w[0], QS_W, 0);
        qs_lane_paper_derivative(&p, xl, ul, dl, wl, dxl);
        for (k = 0; k < QS_W; ++k) {
            qs_plant_derivative(&plants[k], x[k], u[k], d[k], w[k], dx);
            for (i = 0; i < 12; ++i) {
                if (!same_bits(qs_lane_get(dxl[i], k), dx[i])) {
                    if (failed < 5)
                        printf("FAIL W=%d lane %d: plant derivative %d: %.17g, scalar %.17g\n",
                               QS_W, k, i, (double)qs_lane_get(dxl[i], k), (double)dx[i]);
                    ++failed;
                }
                ++*checks;
            }
        }
    }
    return failed;
}

/* the classical RK4 step on the scalar derivative, in sim.c's order of operations */
static void scalar_rk4(const qs_plant_params *plant, qs_real h, const qs_real u[4],
                       const qs_real g0[6], const qs_real gh[6], const qs_real g1[6],
                       const qs_real w[3], qs_real x[12])
{
    qs_real k1[12], k2[12], k3[12], k4[12], tmp[12];
    int i;
    qs_plant_derivative(plant, x, u, g0, w, k1);
    for (i = 0; i < 12; ++i) tmp[i] = x[i] + QS_R(0.5) * h * k1[i];
    qs_plant_derivative(plant, tmp, u, gh, w, k2);
    for (i = 0; i < 12; ++i) tmp[i] = x[i] + QS_R(0.5) * h * k2[i];
    qs_plant_derivative(plant, tmp, u, gh, w, k3);
    for (i = 0; i < 12; ++i) tmp[i] = x[i] + h * k3[i];
    qs_plant_derivative(plant, tmp, u, g1, w, k4);
    for (i = 0; i < 12; ++i)
        x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

/* lanes gathered from per-flight arrays of n qs_reals */
static void gather_rows(qs_lane *out, const qs_real *rows, int n, int row_length)
{
    int i;
    for (i = 0; i < n; ++i)
        out[i] = qs_lane_gather(rows + i, (size_t)row_length * sizeof(qs_real), QS_W, 0);
}

static int check_stepper_and_rk4(long *checks)
{
    unsigned long rng = 7;
    qs_sinusoids d[QS_W];
    qs_sinusoid_stepper scalar[QS_W];
    qs_plant_params plants[QS_W];
    qs_real x[QS_W][12], u[QS_W][4], w[QS_W][3], h[QS_W];
    qs_lane amplitude[6], omega[6], phase[6], sin_half[6], cos_half[6], sin_full[6], cos_full[6];
    qs_lane sin_now[6], cos_now[6], xl[12], ul[4], wl[3], hl;
    qs_plant_lanes p;
    int failed = 0, k, i, step;
    for (k = 0; k < QS_W; ++k) {
        for (i = 0; i < 6; ++i) {
            d[k].amplitude[i] = draw(&rng, 0, 2);
            d[k].omega[i] = draw(&rng, 0, 50);
            d[k].phase[i] = draw(&rng, -3, 3);
        }
        h[k] = k % 2 ? QS_R(1e-3) : QS_R(2.5e-4);
        plants[k].m = draw(&rng, QS_R(0.5), 3);
        plants[k].g = QS_R(9.81);
        plants[k].d_xy = k % 3 ? draw(&rng, 0, QS_R(0.3)) : 0;
        plants[k].d_z = k % 3 ? draw(&rng, 0, QS_R(0.3)) : 0;
        plants[k].cd_area = k % 2 ? draw(&rng, 0, QS_R(0.05)) : 0;
        plants[k].air_density = QS_R(1.225);
        for (i = 0; i < 12; ++i)
            x[k][i] = draw(&rng, QS_R(-0.5), QS_R(0.5));
        for (i = 0; i < 4; ++i)
            u[k][i] = i == 0 ? plants[k].m * QS_R(9.81) : draw(&rng, QS_R(-0.1), QS_R(0.1));
        for (i = 0; i < 3; ++i)
            w[k][i] = draw(&rng, -3, 3);
        qs_sinusoid_stepper_init(&scalar[k], &d[k], h[k]);
    }
    gather_rows(amplitude, d[0].amplitude, 6, sizeof d[0] / sizeof(qs_real));
    gather_rows(omega, d[0].omega, 6, sizeof d[0] / sizeof(qs_real));
    gather_rows(phase, d[0].phase, 6, sizeof d[0] / sizeof(qs_real));
    gather_rows(xl, x[0], 12, 12);
    gather_rows(ul, u[0], 4, 4);
    gather_rows(wl, w[0], 3, 3);
    hl = qs_lane_gather(h, sizeof h[0], QS_W, 0);
    qs_plant_lanes_gather(&p, plants, sizeof plants[0], QS_W);
    qs_lane_sinusoids_rotations(omega, hl, sin_half, cos_half, sin_full, cos_full);
    qs_lane_sinusoids_sync(omega, phase, 0, hl, sin_now, cos_now);
    for (step = 0; step < 3000; ++step) {
        qs_lane g0[6], gh[6], g1[6], trig[4];
        qs_lane_sinusoids_rk4(amplitude, sin_now, cos_now, sin_half, cos_half, sin_full, cos_full,
                              g0, gh, g1);
        if ((step + 1) % QS_SINUSOID_RESYNC == 0)
            qs_lane_sinusoids_sync(omega, phase, step + 1, hl, sin_now, cos_now);
        qs_lane_paper_trig(xl, trig);   /* every other step from the caller, as the kernel does */
        qs_lane_paper_rk4(&p, hl, ul, g0, gh, g1, wl, wl, wl, step % 2 ? trig : NULL, xl);
        for (k = 0; k < QS_W; ++k) {
            qs_real s0[6], sh[6], s1[6];
            qs_sinusoids_rk4(&scalar[k], &d[k], s0, sh, s1);
            scalar_rk4(&plants[k], h[k], u[k], s0, sh, s1, w[k], x[k]);
            for (i = 0; i < 6; ++i) {
                failed += !same_bits(qs_lane_get(g0[i], k), s0[i])
                          + !same_bits(qs_lane_get(gh[i], k), sh[i])
                          + !same_bits(qs_lane_get(g1[i], k), s1[i]);
                *checks += 3;
            }
            for (i = 0; i < 12; ++i) {
                if (!same_bits(qs_lane_get(xl[i], k), x[k][i])) {
                    if (failed < 5)
                        printf("FAIL W=%d lane %d step %d: RK4 state %d: %.17g, scalar %.17g\n",
                               QS_W, k, step, i, (double)qs_lane_get(xl[i], k), (double)x[k][i]);
                    ++failed;
                }
                ++*checks;
            }
        }
    }
    return failed;
}

/* A random vehicle: every field drawn, aero on or off as asked, n rotors. */
static void random_vehicle(unsigned long *rng, qs_rigid_body_params *v, int n, int aero)
{
    qs_real off[3];
    int i, j;
    memset(v, 0, sizeof *v);
    v->mass = draw(rng, QS_R(0.02), 2);
    v->g = draw(rng, QS_R(9.7), QS_R(9.9));
    for (i = 0; i < 3; ++i)
        off[i] = draw(rng, QS_R(-1e-6), QS_R(1e-6));
    v->inertia[0] = draw(rng, QS_R(1e-5), QS_R(1e-2));
    v->inertia[4] = draw(rng, QS_R(1e-5), QS_R(1e-2));
    v->inertia[8] = draw(rng, QS_R(2e-5), QS_R(2e-2));
    v->inertia[1] = v->inertia[3] = off[0];
    v->inertia[2] = v->inertia[6] = off[1];
    v->inertia[5] = v->inertia[7] = off[2];
    qs_mat3_inverse(v->inertia, v->inertia_inverse);
    v->rotors.n_rotors = n;
    for (i = 0; i < n; ++i) {
        for (j = 0; j < 3; ++j)
            v->rotors.position[i][j] = draw(rng, QS_R(-0.3), QS_R(0.3));
        v->rotors.direction[i] = i % 2 ? -1 : 1;
    }
    v->k_eta = draw(rng, QS_R(1e-8), QS_R(1e-5));
    v->k_m = draw(rng, QS_R(1e-10), QS_R(1e-7));
    v->k_d = draw(rng, 0, QS_R(1e-3));
    v->k_z = draw(rng, 0, QS_R(1e-3));
    v->k_h = draw(rng, 0, QS_R(1e-2));
    v->k_flap = draw(rng, 0, QS_R(1e-4));
    for (i = 0; i < 3; ++i)
        v->c_d[i] = draw(rng, 0, QS_R(1e-2));
    v->tau_m = draw(rng, QS_R(0.005), QS_R(0.1));
    v->rotor_speed_min = draw(rng, 0, 100);
    v->rotor_speed_max = draw(rng, 500, 3000);
    v->aero = aero;
}

static int compare_lanes(const qs_lane *lanes, const qs_real *rows, int n, int row_length,
                         const char *what, int step, int failed)
{
    int k, i, f = 0;
    for (k = 0; k < QS_W; ++k)
        for (i = 0; i < n; ++i) {
            const qs_real scalar = rows[k * row_length + i];
            if (!same_bits(qs_lane_get(lanes[i], k), scalar)) {
                if (failed + f < 5)
                    printf("FAIL W=%d lane %d step %d: rigid body %s %d: %.17g, scalar %.17g\n",
                           QS_W, k, step, what, i, (double)qs_lane_get(lanes[i], k),
                           (double)scalar);
                ++f;
            }
        }
    return f;
}

static int check_rigid_body(long *checks)
{
    unsigned long rng = 2024;
    int failed = 0, trial, k, i;
    for (trial = 0; trial < 6000; ++trial) {
        const int n = 4 + 2 * (trial % 3);
        const int with_wind = trial % 5 != 0, with_gamma = trial % 7 != 0;
        qs_rigid_body_params v[QS_W];
        qs_real x[QS_W][QS_RB_MAX_STATE], c[QS_W][8], w[QS_W][3], d[QS_W][6];
        qs_real dx[QS_W][QS_RB_MAX_STATE];
        qs_rigid_body_lanes p;
        qs_lane xl[QS_RB_MAX_STATE], cl[8], wl[3], dl[6], dxl[QS_RB_MAX_STATE];
        for (k = 0; k < QS_W; ++k) {
            /* aero on, off, or mixed lane by lane, whole groups of each too */
            const int aero = trial % 4 == 0 ? 1 : (trial % 4 == 1 ? 0 : (trial + k) % 2);
            random_vehicle(&rng, &v[k], n, aero);
            for (i = 0; i < QS_RB_MAX_STATE; ++i)
                x[k][i] = draw(&rng, -3, 3);
            for (i = 0; i < 4; ++i)   /* a quaternion near, not at, unit norm */
                x[k][QS_RB_Q + i] = draw(&rng, QS_R(0.45), QS_R(0.55)) * (i % 2 ? -1 : 1);
            for (i = 0; i < 3; ++i)
                x[k][QS_RB_W + i] = draw(&rng, -20, 20);
            for (i = 0; i < n; ++i)   /* in and out of the limits */
                x[k][QS_RB_ROTOR + i] = draw(&rng, 0, 3500);
            for (i = 0; i < 8; ++i) {
                const int where = (trial + k + i) % 3;   /* below, within, above the limits */
                c[k][i] = where == 0 ? draw(&rng, -100, v[k].rotor_speed_min)
                          : where == 1 ? draw(&rng, v[k].rotor_speed_min, v[k].rotor_speed_max)
                          : draw(&rng, v[k].rotor_speed_max, 4000);
            }
            if ((trial + k) % 11 == 0)
                c[k][0] = v[k].rotor_speed_max;   /* at the limits exactly */
            if ((trial + k) % 13 == 0)
                c[k][1] = v[k].rotor_speed_min;
            for (i = 0; i < 3; ++i)
                w[k][i] = draw(&rng, -8, 8);
            if ((trial + k) % 3 == 0)
                w[k][0] = w[k][1] = w[k][2] = 0;
            for (i = 0; i < 6; ++i)
                d[k][i] = draw(&rng, -1, 1);
        }
        qs_rigid_body_lanes_gather(&p, v, sizeof v[0], QS_W);
        gather_rows(xl, x[0], QS_RB_MAX_STATE, QS_RB_MAX_STATE);
        gather_rows(cl, c[0], 8, 8);
        gather_rows(wl, w[0], 3, 3);
        gather_rows(dl, d[0], 6, 6);
        qs_lane_rigid_body_derivative(&p, xl, cl, with_wind ? wl : NULL, with_gamma ? dl : NULL,
                                      dxl);
        for (k = 0; k < QS_W; ++k)
            qs_rigid_body_derivative(&v[k], x[k], c[k], with_wind ? w[k] : NULL,
                                     with_gamma ? d[k] : NULL, dx[k]);
        failed += compare_lanes(dxl, dx[0], QS_RB_ROTOR + n, QS_RB_MAX_STATE, "derivative", -1,
                                failed);
        *checks += QS_W * (QS_RB_ROTOR + n);
    }
    return failed;
}

/* the classical RK4 step on the scalar derivative, in sim.c's order of operations */
static void scalar_rigid_rk4(const qs_rigid_body_params *v, qs_real h, const qs_real c[8],
                             const qs_real g0[6], const qs_real gh[6], const qs_real g1[6],
                             const qs_real w0[3], const qs_real wh[3], const qs_real w1[3],
                             qs_real *x)
{
    const int n = QS_RB_ROTOR + v->rotors.n_rotors;
    qs_real k1[QS_RB_MAX_STATE], k2[QS_RB_MAX_STATE], k3[QS_RB_MAX_STATE];
    qs_real k4[QS_RB_MAX_STATE], tmp[QS_RB_MAX_STATE];
    int i;
    qs_rigid_body_derivative(v, x, c, w0, g0, k1);
    for (i = 0; i < n; ++i) tmp[i] = x[i] + QS_R(0.5) * h * k1[i];
    qs_rigid_body_derivative(v, tmp, c, wh, gh, k2);
    for (i = 0; i < n; ++i) tmp[i] = x[i] + QS_R(0.5) * h * k2[i];
    qs_rigid_body_derivative(v, tmp, c, wh, gh, k3);
    for (i = 0; i < n; ++i) tmp[i] = x[i] + h * k3[i];
    qs_rigid_body_derivative(v, tmp, c, w1, g1, k4);
    for (i = 0; i < n; ++i)
        x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

/* Steps of W lanes, then the renormalisation and the domain check, against the scalar core. */
static int check_rigid_body_steps(long *checks)
{
    static qs_scenario scenario;   /* qs_plant_after_step and qs_plant_status read its plant */
    unsigned long rng = 77;
    int failed = 0, group, k, i, step;
    scenario.plant_model = QS_PLANT_RIGID_BODY;
    for (group = 0; group < 6; ++group) {
        const int n = 4 + 2 * (group % 3);
        qs_rigid_body_params v[QS_W];
        qs_real x[QS_W][QS_RB_MAX_STATE], h[QS_W];
        qs_rigid_body_lanes p;
        qs_lane xl[QS_RB_MAX_STATE], hl;
        for (k = 0; k < QS_W; ++k) {
            qs_real hover;
            random_vehicle(&rng, &v[k], n, group < 2 ? group : (k + group) % 2);
            v[k].rotor_speed_max = 3000;
            hover = QS_SQRT(v[k].mass * v[k].g / ((qs_real)n * v[k].k_eta));
            if (hover > 2500)
                v[k].mass *= 2500 * 2500 / (hover * hover);
            h[k] = k % 2 ? QS_R(1e-3) : QS_R(2.5e-4);
            for (i = 0; i < QS_RB_MAX_STATE; ++i)
                x[k][i] = 0;
            for (i = 0; i < 3; ++i) {
                x[k][QS_RB_X + i] = draw(&rng, -1, 1);
                x[k][QS_RB_V + i] = draw(&rng, QS_R(-0.5), QS_R(0.5));
                x[k][QS_RB_W + i] = draw(&rng, QS_R(-0.5), QS_R(0.5));
            }
            x[k][QS_RB_Q + 3] = 1;
            for (i = 0; i < n; ++i)
                x[k][QS_RB_ROTOR + i] = QS_SQRT(v[k].mass * v[k].g / ((qs_real)n * v[k].k_eta));
        }
        qs_rigid_body_lanes_gather(&p, v, sizeof v[0], QS_W);
        gather_rows(xl, x[0], QS_RB_MAX_STATE, QS_RB_MAX_STATE);
        hl = qs_lane_gather(h, sizeof h[0], QS_W, 0);
        for (step = 0; step < 2000; ++step) {
            qs_real c[QS_W][8], g[3][QS_W][6], w[3][QS_W][3];
            qs_lane cl[8], gl[3][6], wl[3][3];
            qs_lane_mask within;
            int status[QS_W], j;
            for (k = 0; k < QS_W; ++k) {
                for (i = 0; i < 8; ++i)
                    c[k][i] = x[k][QS_RB_ROTOR + (i < n ? i : 0)] + draw(&rng, -300, 300);
                for (j = 0; j < 3; ++j) {
                    for (i = 0; i < 6; ++i)
                        g[j][k][i] = draw(&rng, QS_R(-0.2), QS_R(0.2));
                    for (i = 0; i < 3; ++i)
                        w[j][k][i] = draw(&rng, -4, 4);
                }
            }
            gather_rows(cl, c[0], 8, 8);
            for (j = 0; j < 3; ++j) {
                gather_rows(gl[j], g[j][0], 6, 6);
                gather_rows(wl[j], w[j][0], 3, 3);
            }
            qs_lane_rigid_body_rk4(&p, hl, cl, gl[0], gl[1], gl[2], wl[0], wl[1], wl[2], xl);
            within = qs_lane_rigid_body_renormalise(xl);
            qs_lane_rigid_body_status(xl, n, p.speed_min, p.speed_max, status);
            for (k = 0; k < QS_W; ++k) {
                int drift;
                scenario.vehicle = v[k];
                scalar_rigid_rk4(&v[k], h[k], c[k], g[0][k], g[1][k], g[2][k], w[0][k], w[1][k],
                                 w[2][k], x[k]);
                drift = qs_plant_after_step(&scenario, x[k]);
                failed += (drift == QS_OK) != qs_lane_mask_get(within, k);
                failed += status[k] != qs_plant_status(&scenario, x[k]);
                *checks += 2;
            }
            failed += compare_lanes(xl, x[0], QS_RB_ROTOR + n, QS_RB_MAX_STATE, "RK4 state", step,
                                    failed);
            *checks += QS_W * (QS_RB_ROTOR + n);
        }
    }
    return failed;
}

/* The domain check on states made to fail, lane by lane, and a tail group's parameters. */
static int check_rigid_body_domain(long *checks)
{
    static qs_scenario scenario;
    unsigned long rng = 5;
    int failed = 0, trial, k, i;
    scenario.plant_model = QS_PLANT_RIGID_BODY;
    for (trial = 0; trial < 2000; ++trial) {
        const int n = 4 + 2 * (trial % 3);
        qs_rigid_body_params v[QS_W];
        qs_real x[QS_W][QS_RB_MAX_STATE];
        qs_rigid_body_lanes p;
        qs_lane xl[QS_RB_MAX_STATE];
        int status[QS_W];
        for (k = 0; k < QS_W; ++k) {
            const int kind = (trial + 3 * k) % 7;
            random_vehicle(&rng, &v[k], n, k % 2);
            for (i = 0; i < QS_RB_MAX_STATE; ++i)
                x[k][i] = draw(&rng, -2, 2);
            for (i = 0; i < n; ++i)
                x[k][QS_RB_ROTOR + i] = draw(&rng, v[k].rotor_speed_min, v[k].rotor_speed_max);
            if (kind == 1)
                x[k][trial % (QS_RB_ROTOR + n)] = (qs_real)NAN;
            if (kind == 2)
                x[k][QS_RB_ROTOR + trial % n] = v[k].rotor_speed_max * QS_R(1.01);
            if (kind == 3)
                x[k][QS_RB_ROTOR + trial % n] = v[k].rotor_speed_min - 1;
            if (kind == 4)
                x[k][QS_RB_V + trial % 3] = 101;
            if (kind == 5)
                x[k][QS_RB_W + trial % 3] = -101;
            if (kind == 6)
                x[k][QS_RB_W] = (qs_real)INFINITY;
        }
        qs_rigid_body_lanes_gather(&p, v, sizeof v[0], QS_W);
        gather_rows(xl, x[0], QS_RB_MAX_STATE, QS_RB_MAX_STATE);
        qs_lane_rigid_body_status(xl, n, p.speed_min, p.speed_max, status);
        for (k = 0; k < QS_W; ++k) {
            scenario.vehicle = v[k];
            failed += status[k] != qs_plant_status(&scenario, x[k]);
            ++*checks;
        }
    }
    {   /* a tail group: lanes from count on repeat the first flight's parameters */
        qs_rigid_body_params v[QS_W];
        qs_rigid_body_lanes p;
        const int count = QS_W > 1 ? QS_W - 1 : 1;
        for (k = 0; k < QS_W; ++k)
            random_vehicle(&rng, &v[k], 6, k % 2);
        qs_rigid_body_lanes_gather(&p, v, sizeof v[0], count);
        for (k = 0; k < QS_W; ++k) {
            const qs_rigid_body_params *e = &v[k < count ? k : 0];
            failed += !same_bits(qs_lane_get(p.inverse_mass, k), 1 / e->mass)
                      + !same_bits(qs_lane_get(p.inertia_inverse[5], k), e->inertia_inverse[5])
                      + !same_bits(qs_lane_get(p.position[5][2], k), e->rotors.position[5][2])
                      + !same_bits(qs_lane_get(p.inverse_tau, k), 1 / e->tau_m)
                      + (qs_lane_mask_get(p.aero, k) != (e->aero != 0))
                      + (qs_lane_mask_get(p.plain, k) != (e->aero == 0));
            *checks += 6;
        }
    }
    return failed;
}

/* A random mixer (qs_mixer_init): n rotors on a ring of random radius, each moved off its angle
 * and its distance, directions alternating, the ring off the centre of mass by a little or
 * (lopsided) by up to its radius, so that some thrust shares are far apart or negative and, with
 * speed_min > 0, the thrust column may fit at no thrust (the rule's fallback). */
static void random_mixer(unsigned long *rng, qs_mixer *m, int n, int rule, int lopsided)
{
    qs_rotor_layout l;
    do {
        const qs_real radius = draw(rng, QS_R(0.05), QS_R(0.4));
        const qs_real off = lopsided ? radius : QS_R(0.02) * radius;
        const qs_real jitter = lopsided ? QS_R(0.3) : QS_R(0.1);
        const qs_real cx = draw(rng, -off, off), cy = draw(rng, -off, off);
        const qs_real k_eta = draw(rng, QS_R(1e-8), QS_R(1e-5));
        const qs_real speed_max = draw(rng, 500, 3000);
        const qs_real speed_min = draw(rng, 0, 1) < QS_R(0.3) ? 0
                                  : draw(rng, 0, QS_R(0.5)) * speed_max;
        int i;
        memset(&l, 0, sizeof l);
        l.n_rotors = n;
        for (i = 0; i < n; ++i) {
            const qs_real angle = 2 * QS_PI * (qs_real)i / (qs_real)n + draw(rng, -jitter, jitter);
            const qs_real r = radius * draw(rng, 1 - jitter, 1 + jitter);
            l.position[i][0] = cx + r * qs_cos(angle);
            l.position[i][1] = cy + r * qs_sin(angle);
            l.position[i][2] = draw(rng, QS_R(-0.02), QS_R(0.02));
            l.direction[i] = i % 2 ? -1 : 1;
        }
        if (qs_mixer_init(m, &l, k_eta, k_eta * draw(rng, QS_R(0.005), QS_R(0.05)), speed_min,
                          speed_max, rule) == 0)
            return;
    } while (1);
}

/* A command for a mixer: kind 0 near hover (small moments), 1 moderate, 2 strongly saturating
 * (thrust from below zero to beyond n f_max, moments of the whole range), 3 special values (NaN,
 * zeros, -0, infinities). */
static void random_command(unsigned long *rng, const qs_mixer *m, int kind, int pick,
                           qs_real *thrust, qs_real moment[3])
{
    const qs_real n = (qs_real)m->n_rotors;
    const qs_real f_max = m->k_eta * m->speed_max * m->speed_max;
    const qs_real f_min = m->k_eta * m->speed_min * m->speed_min;
    const qs_real arm = QS_FABS(m->allocation[1][0]) + QS_FABS(m->allocation[2][0]);
    const qs_real yaw_arm = QS_FABS(m->allocation[3][0]);
    qs_real rp, yw;
    if (kind == 0) {
        *thrust = n * (f_min + (f_max - f_min) * draw(rng, QS_R(0.4), QS_R(0.6)));
        rp = QS_R(0.01) * *thrust * arm;
        yw = QS_R(0.01) * *thrust * yaw_arm;
    } else if (kind == 1) {
        const qs_real span = (f_max - f_min) * n;
        *thrust = n * draw(rng, f_min, f_max);
        rp = QS_R(0.15) * span * arm;
        yw = QS_R(0.3) * span * yaw_arm;
    } else {
        *thrust = n * f_max * draw(rng, QS_R(-0.2), QS_R(1.5));
        rp = draw(rng, 0, 2) * n * f_max * arm;
        yw = draw(rng, 0, 2) * n * f_max * yaw_arm;
    }
    moment[0] = draw(rng, -1, 1) * rp;
    moment[1] = draw(rng, -1, 1) * rp;
    moment[2] = draw(rng, -1, 1) * yw;
    if (kind == 3) {
        switch (pick % 8) {
        case 0: *thrust = (qs_real)NAN; break;
        case 1: moment[pick / 8 % 3] = (qs_real)NAN; break;
        case 2: *thrust = 0; break;
        case 3: *thrust = 0; moment[0] = moment[1] = moment[2] = 0; break;
        case 4: *thrust = QS_R(-0.0); moment[0] = QS_R(-0.0); moment[1] = moment[2] = 0; break;
        case 5: moment[0] = moment[1] = moment[2] = 0; break;
        case 6: *thrust = (qs_real)INFINITY; break;
        default: moment[pick / 8 % 3] = -(qs_real)INFINITY; break;
        }
    }
    if (kind == 0 && pick % 17 == 0) {   /* at the limit exactly: a hover at speed_max */
        *thrust = n * f_max;
        moment[0] = moment[1] = moment[2] = 0;
    }
}

/* The mixer (lanes/mixer_lane.h) at W lanes, every lane its own mixer (4, 6 and 8 rotors, both
 * rules, lopsided layouts, speed_min zero or not) and command, kinds mixed within a group (some
 * lanes fit, some take the prioritized rule's slow path), against qs_mixer_allocate lane by lane:
 * all eight speeds and the saturated flag. */
static int check_mixer(long *checks)
{
    unsigned long rng = 31;
    int failed = 0, trial, k, i;
    long saturated = 0, total = 0;
    for (trial = 0; trial < 30000; ++trial) {
        const int n = 4 + 2 * (trial % 3), rule = trial / 3 % 2;
        qs_mixer mixers[QS_W];
        qs_lane_mixer ml;
        qs_real thrust[QS_W], moment[QS_W][3], speed[QS_W][8];
        qs_lane tl, moment_l[3], speed_l[8];
        qs_lane_mask sat;
        int scalar_sat[QS_W];
        for (k = 0; k < QS_W; ++k) {
            /* whole groups near hover (all lanes on the fast path, as a rule), else kinds mixed */
            const int kind = trial % 7 == 0 ? 0 : (trial * 5 + k * 3 + k / 2) % 4;
            random_mixer(&rng, &mixers[k], n, rule, kind != 0 && (trial / 6 + k) % 3 == 0);
            random_command(&rng, &mixers[k], kind, trial + k, &thrust[k], moment[k]);
            qs_lane_mixer_put(&ml, k, &mixers[k]);
            scalar_sat[k] = qs_mixer_allocate(&mixers[k], thrust[k], moment[k], speed[k]);
            saturated += scalar_sat[k];
            ++total;
        }
        tl = qs_lane_gather(thrust, sizeof thrust[0], QS_W, 0);
        gather_rows(moment_l, moment[0], 3, 3);
        for (i = 0; i < 8; ++i)
            speed_l[i] = qs_lane_splat(-1);
        sat = qs_lane_mixer_allocate(&ml, tl, moment_l, speed_l);
        for (k = 0; k < QS_W; ++k) {
            for (i = 0; i < 8; ++i) {
                if (!same_bits(qs_lane_get(speed_l[i], k), speed[k][i])) {
                    if (failed < 5)
                        printf("FAIL W=%d lane %d trial %d: mixer speed %d: %.17g, scalar %.17g\n",
                               QS_W, k, trial, i, (double)qs_lane_get(speed_l[i], k),
                               (double)speed[k][i]);
                    ++failed;
                }
                ++*checks;
            }
            if (qs_lane_mask_get(sat, k) != scalar_sat[k]) {
                if (failed < 5)
                    printf("FAIL W=%d lane %d trial %d: mixer saturated %d, scalar %d\n", QS_W, k,
                           trial, qs_lane_mask_get(sat, k), scalar_sat[k]);
                ++failed;
            }
            ++*checks;
        }
    }
    /* the draw covers both outcomes, each often */
    failed += saturated < total / 5 || saturated > total - total / 5;
    ++*checks;
    return failed;
}

/* An error sample around a band of |step| (outside, inside, exactly zero, either sign) */
static qs_real metrics_error(unsigned long *rng, qs_real abs_step, int step)
{
    const qs_real kind = draw(rng, 0, 1);
    const qs_real scale = abs_step > 0 ? abs_step : 1;
    if (kind < QS_R(0.1))
        return 0;
    if (kind < QS_R(0.15))
        return QS_R(0.02) * scale * (draw(rng, 0, 1) < QS_R(0.5) ? 1 : -1);   /* on the band */
    return draw(rng, -1, 1) * scale * (step < 40 ? QS_R(1.2) : QS_R(0.08));
}

/* A command around its offset: exactly the offset, or either side */
static qs_real metrics_command(unsigned long *rng, qs_real offset)
{
    const qs_real kind = draw(rng, 0, 1);
    if (kind < QS_R(0.15))
        return offset;
    return offset + draw(rng, -1, 1) * (kind < QS_R(0.6) ? QS_R(1e-3) : 2);
}

/* A yaw: mostly inside (-pi, pi], sometimes pi or -pi themselves, sometimes beyond */
static qs_real metrics_yaw(unsigned long *rng)
{
    const qs_real kind = draw(rng, 0, 1);
    if (kind < QS_R(0.03))
        return QS_PI;
    if (kind < QS_R(0.06))
        return -QS_PI;
    return draw(rng, -1, 1) * (kind < QS_R(0.8) ? 3 : 12);
}

static int check_metrics(long *checks)
{
    enum { TRIALS = 60, STEPS = 400 };
    unsigned long rng = 2024;
    int failed = 0, trial;
    for (trial = 0; trial < TRIALS; ++trial) {
        qs_run_metrics scalar[QS_W], taken[QS_W];
        qs_run_metrics_lanes lanes;
        qs_real position[QS_W][3], yaw[QS_W], hover[QS_W];
        int out_at[QS_W], k, i, step;
        const qs_real h = trial % 3 == 0 ? QS_R(1e-3) : draw(&rng, QS_R(1e-4), QS_R(0.02));
        memset(scalar, 0, sizeof scalar);
        memset(taken, 0, sizeof taken);
        memset(&lanes, 0, sizeof lanes);
        for (k = 0; k < QS_W; ++k) {
            qs_run_metrics *m = &scalar[k];
            qs_axis_metrics *axes[4];
            axes[0] = &m->x; axes[1] = &m->y; axes[2] = &m->z; axes[3] = &m->psi;
            for (i = 0; i < 3; ++i)
                position[k][i] = draw(&rng, -2, 2);
            yaw[k] = draw(&rng, -3, 3);
            hover[k] = draw(&rng, 1, 20);
            for (i = 0; i < 4; ++i) {
                const qs_real reference = i < 3 ? position[k][i] : yaw[k];
                const int same = (trial + k + i) % 7 == 0;   /* a zero step: no band */
                qs_axis_metrics_init(axes[i], reference,
                                     same ? reference : reference - draw(&rng, -3, 3));
            }
            qs_control_metrics_init(&m->u, hover[k]);
            qs_control_metrics_init(&m->tau_theta, 0);
            qs_control_metrics_init(&m->tau_phi, 0);
            qs_control_metrics_init(&m->tau_psi, 0);
            qs_tracking_metrics_init(&m->tracking);
            m->tracking.ticks = 10 + k;
            m->tracking.saturated_ticks = k;
            taken[k].tracking.ticks = 10 + k;
            taken[k].tracking.saturated_ticks = k;
            qs_run_metrics_lanes_put(&lanes, k, m);
            /* the step at which the lane leaves: before its first sample, at the end, between */
            out_at[k] = (trial + k) % 5 == 0 ? 0 : ((trial + k) % 5 == 1 ? STEPS
                                                   : 1 + (int)draw(&rng, 0, STEPS - 1));
        }
        for (step = 0; step <= STEPS; ++step) {
            const qs_real t = (qs_real)step * h;
            qs_real x[QS_W][12], in[QS_W][4];
            qs_lane xl[12], pl[3], yl, il[4];
            for (k = 0; k < QS_W; ++k) {
                if (step == out_at[k])
                    qs_run_metrics_lanes_get(&lanes, k, &taken[k]);
                for (i = 0; i < 12; ++i)
                    x[k][i] = draw(&rng, -5, 5);
                x[k][QS_X] = position[k][0] + metrics_error(&rng, QS_FABS(scalar[k].x.step), step);
                x[k][QS_Y] = position[k][1] + metrics_error(&rng, QS_FABS(scalar[k].y.step), step);
                x[k][QS_Z] = position[k][2] + metrics_error(&rng, QS_FABS(scalar[k].z.step), step);
                x[k][QS_PSI] = metrics_yaw(&rng);
                in[k][QS_U] = metrics_command(&rng, hover[k]);
                for (i = 1; i < 4; ++i)
                    in[k][i] = metrics_command(&rng, 0);
                if (step >= out_at[k] && (trial + k) % 2) {   /* a lane out: whatever it holds */
                    x[k][QS_X] = (qs_real)NAN;
                    x[k][QS_PSI] = (qs_real)INFINITY;
                    in[k][QS_U] = (qs_real)NAN;
                }
                if (step < out_at[k]) {   /* the oracle: metrics.c on the lane's samples */
                    qs_run_metrics *m = &scalar[k];
                    const qs_real e[3] = {x[k][QS_X] - position[k][0], x[k][QS_Y] - position[k][1],
                                          x[k][QS_Z] - position[k][2]};
                    qs_axis_metrics_update(&m->x, t, x[k][QS_X], position[k][0]);
                    qs_axis_metrics_update(&m->y, t, x[k][QS_Y], position[k][1]);
                    qs_axis_metrics_update(&m->z, t, x[k][QS_Z], position[k][2]);
                    qs_axis_metrics_update(&m->psi, t, x[k][QS_PSI], yaw[k]);
                    qs_tracking_metrics_update(&m->tracking, t, e, x[k][QS_PSI] - yaw[k]);
                    qs_control_metrics_update(&m->u, t, in[k][QS_U]);
                    qs_control_metrics_update(&m->tau_theta, t, in[k][QS_TAU_THETA]);
                    qs_control_metrics_update(&m->tau_phi, t, in[k][QS_TAU_PHI]);
                    qs_control_metrics_update(&m->tau_psi, t, in[k][QS_TAU_PSI]);
                }
            }
            if (step == STEPS)
                break;
            gather_rows(xl, x[0], 12, 12);
            gather_rows(pl, position[0], 3, 3);
            gather_rows(il, in[0], 4, 4);
            yl = qs_lane_gather(yaw, sizeof yaw[0], QS_W, 0);
            qs_run_metrics_lanes_update(&lanes, t, xl, pl, yl, il);
        }
        for (k = 0; k < QS_W; ++k) {
            qs_run_metrics_result a, b;
            memset(&a, 0, sizeof a);
            memset(&b, 0, sizeof b);
            qs_sim_metrics_finish(&scalar[k], &a);
            qs_sim_metrics_finish(&taken[k], &b);
            if (memcmp(&scalar[k], &taken[k], sizeof scalar[k]) != 0
                || memcmp(&a, &b, sizeof a) != 0) {
                if (failed < 5)
                    printf("FAIL W=%d trial %d lane %d (out at %d): metrics differ (iae x %.17g, "
                           "scalar %.17g; sign changes u %ld, scalar %ld)\n", QS_W, trial, k,
                           out_at[k], (double)taken[k].x.iae, (double)scalar[k].x.iae,
                           taken[k].u.sign_changes, scalar[k].u.sign_changes);
                ++failed;
            }
            *checks += 2;
        }
    }
    return failed;
}

/* lane k of n lanes against n scalars */
static int compare_lane_k(const qs_lane *lanes, const qs_real *scalar, int n, int k,
                          const char *what, int trial, int failed, long *checks)
{
    int i, f = 0;
    for (i = 0; i < n; ++i) {
        if (!same_bits(qs_lane_get(lanes[i], k), scalar[i])) {
            if (failed + f < 5)
                printf("FAIL W=%d trial %d lane %d: %s %d: %.17g, scalar %.17g\n", QS_W, trial, k,
                       what, i, (double)qs_lane_get(lanes[i], k), (double)scalar[i]);
            ++f;
        }
        ++*checks;
    }
    return f;
}

/* A state of the rigid body whose attitude is of one of five kinds: a random quaternion off unit
 * norm, exactly the identity, near the Euler singularity (|phi| just below pi/2, either sign), a
 * small tilt, or a random rotation of unit norm (through the Euler angles). */
static void random_attitude_state(unsigned long *rng, int kind, qs_real *x)
{
    qs_real euler[3], R[9];
    int i;
    for (i = 0; i < QS_RB_MAX_STATE; ++i)
        x[i] = draw(rng, -3, 3);
    for (i = 0; i < 3; ++i)
        x[QS_RB_W + i] = draw(rng, -15, 15);
    switch (kind) {
    case 0:
        for (i = 0; i < 4; ++i)
            x[QS_RB_Q + i] = draw(rng, -1, 1);
        x[QS_RB_Q + 3] += x[QS_RB_Q + 3] < 0 ? QS_R(-0.2) : QS_R(0.2);   /* away from zero */
        return;
    case 1:
        x[QS_RB_Q + 0] = x[QS_RB_Q + 1] = x[QS_RB_Q + 2] = 0;
        x[QS_RB_Q + 3] = 1;
        return;
    case 2:
        euler[0] = draw(rng, -3, 3);
        euler[1] = (QS_R(1.5707963267948966) - draw(rng, QS_R(1e-7), QS_R(1e-2)))
                   * (draw(rng, -1, 1) < 0 ? -1 : 1);
        euler[2] = draw(rng, -3, 3);
        break;
    case 3:
        for (i = 0; i < 3; ++i)
            euler[i] = draw(rng, QS_R(-0.3), QS_R(0.3));
        break;
    default:
        euler[0] = draw(rng, -3, 3);
        euler[1] = draw(rng, QS_R(-1.5), QS_R(1.5));
        euler[2] = draw(rng, -3, 3);
        break;
    }
    qs_rotation_from_euler(euler, R);
    qs_quaternion_from_rotation(R, x + QS_RB_Q);
}

/* An inertia: symmetric positive (random_vehicle's), unsymmetric, or exactly singular (det
 * computes to 0: a row the sum of the others in small integers, or zero) */
static void random_inertia(unsigned long *rng, int kind, qs_real J[9])
{
    static const qs_real dependent[9] = {1, 2, 3, 2, 4, 6, 1, 1, 1};
    int i;
    switch (kind) {
    case 0:
        for (i = 0; i < 9; ++i)
            J[i] = 0;
        J[0] = draw(rng, QS_R(1e-5), QS_R(1e-2));
        J[4] = draw(rng, QS_R(1e-5), QS_R(1e-2));
        J[8] = draw(rng, QS_R(2e-5), QS_R(2e-2));
        J[1] = J[3] = draw(rng, QS_R(-1e-6), QS_R(1e-6));
        J[2] = J[6] = draw(rng, QS_R(-1e-6), QS_R(1e-6));
        J[5] = J[7] = draw(rng, QS_R(-1e-6), QS_R(1e-6));
        return;
    case 1:
        for (i = 0; i < 9; ++i)
            J[i] = draw(rng, -1, 1) + (i % 4 == 0 ? 2 : 0);
        return;
    case 2:
        for (i = 0; i < 9; ++i)
            J[i] = dependent[i];
        return;
    default:
        for (i = 0; i < 9; ++i)
            J[i] = 0;
        return;
    }
}

static int check_measure_and_euler(long *checks)
{
    unsigned long rng = 4242;
    int failed = 0, trial, k, i;
    for (trial = 0; trial < 20000; ++trial) {
        qs_rigid_body_params v;
        qs_real x[QS_W][QS_RB_MAX_STATE], J[QS_W][9], M[QS_W][3], eta_ddot[QS_W][3];
        qs_real acc[3], moment[3], rate[3], w[3], inverse[9];
        qs_measurement ms[QS_W];
        qs_lane_measurement ml;
        qs_lane xl[QS_RB_MAX_STATE], Jl[9], Ml[3], el[3], accl[3], momentl[3], ratel[3], wl[3];
        qs_lane inversel[9], detl;
        memset(&v, 0, sizeof v);
        memset(&ml, 0, sizeof ml);
        for (k = 0; k < QS_W; ++k) {
            random_attitude_state(&rng, (trial + k) % 5, x[k]);
            random_inertia(&rng, (trial + 3 * k) % 23 == 0 ? 2 + k % 2 : (trial + k) % 2, J[k]);
            for (i = 0; i < 3; ++i) {
                M[k][i] = draw(&rng, QS_R(-0.1), QS_R(0.1));
                eta_ddot[k][i] = draw(&rng, -50, 50);
            }
            memset(&ms[k], 0, sizeof ms[k]);
            qs_rigid_body_measure(&v, x[k], &ms[k]);
        }
        gather_rows(xl, x[0], QS_RB_MAX_STATE, QS_RB_MAX_STATE);
        gather_rows(Jl, J[0], 9, 9);
        gather_rows(Ml, M[0], 3, 3);
        gather_rows(el, eta_ddot[0], 3, 3);
        qs_lane_rigid_body_measure(xl, &ml);
        qs_lane_euler_accel_from_moment(Jl, ml.euler, ml.euler_rate, Ml, accl);
        qs_lane_moment_from_euler_accel(Jl, ml.euler, ml.euler_rate, el, momentl);
        qs_lane_body_rate_from_euler_rate(ml.euler, ml.euler_rate, wl);
        qs_lane_euler_rate_from_body_rate(ml.euler, wl, ratel);
        detl = qs_lane_mat3_inverse(Jl, inversel);
        for (k = 0; k < QS_W; ++k) {
            const qs_measurement *m = &ms[k];
            qs_real det;
            failed += compare_lane_k(ml.position, m->position, 3, k, "position", trial, failed,
                                     checks);
            failed += compare_lane_k(ml.velocity, m->velocity, 3, k, "velocity", trial, failed,
                                     checks);
            failed += compare_lane_k(ml.euler, m->euler, 3, k, "euler", trial, failed, checks);
            failed += compare_lane_k(ml.euler_rate, m->euler_rate, 3, k, "euler_rate", trial,
                                     failed, checks);
            failed += compare_lane_k(ml.rotation, m->rotation, 9, k, "rotation", trial, failed,
                                     checks);
            failed += compare_lane_k(ml.body_rate, m->body_rate, 3, k, "body_rate", trial, failed,
                                     checks);
            failed += compare_lane_k(ml.specific_force, m->specific_force, 3, k,
                                     "specific_force", trial, failed, checks);
            qs_euler_accel_from_moment(J[k], m, M[k], acc);
            failed += compare_lane_k(accl, acc, 3, k, "euler accel", trial, failed, checks);
            if (J[k][0] == 1 || J[k][0] == 0) {   /* the singular kinds: NaN, as the scalar */
                failed += !(acc[0] != acc[0] && acc[1] != acc[1] && acc[2] != acc[2]);
                ++*checks;
            }
            qs_moment_from_euler_accel(J[k], m, eta_ddot[k], moment);
            failed += compare_lane_k(momentl, moment, 3, k, "moment", trial, failed, checks);
            qs_body_rate_from_euler_rate(m->euler, m->euler_rate, w);
            failed += compare_lane_k(wl, w, 3, k, "body rate of euler rate", trial, failed,
                                     checks);
            qs_euler_rate_from_body_rate(m->euler, w, rate);
            failed += compare_lane_k(ratel, rate, 3, k, "euler rate of body rate", trial, failed,
                                     checks);
            det = qs_mat3_inverse(J[k], inverse);
            failed += compare_lane_k(&detl, &det, 1, k, "det", trial, failed, checks);
            if (det != 0)
                failed += compare_lane_k(inversel, inverse, 9, k, "inverse", trial, failed,
                                         checks);
        }
    }
    return failed;
}

/* SE(3) and its attitude: every lane its own gains, vehicle model, measurement and set-point; F
 * = 0 exactly (at the set-point with acceleration -g e_z) and F along c1 (b3_des parallel to c1:
 * the set-point's acceleration (a cos yaw, a sin yaw, -g)) in some lanes; the desired rotation
 * also on forces drawn directly (zero, along c1 exactly, along -c1, random). */
static int check_se3(long *checks)
{
    unsigned long rng = 31337;
    int failed = 0, trial, k, i, zero_force = 0, parallel = 0;
    for (trial = 0; trial < 20000; ++trial) {
        qs_rigid_body_params v;
        qs_real x[QS_RB_MAX_STATE], F[QS_W][3], yaw[QS_W];
        qs_real R_des[9], e_R[3], P[9], torque[3];
        qs_measurement ms[QS_W];
        qs_setpoint sp[QS_W];
        qs_se3_params gains[QS_W];
        qs_vehicle_model model[QS_W];
        qs_command cs;
        qs_lane_measurement ml;
        qs_lane_setpoint spl;
        qs_lane_se3_params gl;
        qs_lane_vehicle_model modell;
        qs_lane_command cl;
        qs_lane Fl[3], yawl, Rl[9], R_desl[9], e_Rl[3], Pl[9], thrustl[1];
        memset(&v, 0, sizeof v);
        memset(&ml, 0, sizeof ml);
        memset(&spl, 0, sizeof spl);
        for (k = 0; k < QS_W; ++k) {
            const int form = (trial + 2 * k) % 6;   /* 0: F = 0, 1: F along c1, else random */
            random_attitude_state(&rng, (trial + k) % 5, x);
            memset(&ms[k], 0, sizeof ms[k]);
            qs_rigid_body_measure(&v, x, &ms[k]);
            for (i = 0; i < 3; ++i) {
                gains[k].kp_position[i] = draw(&rng, 1, 20);
                gains[k].kd_position[i] = draw(&rng, 1, 10);
            }
            gains[k].kp_attitude = draw(&rng, 100, 3000);
            gains[k].kd_attitude = draw(&rng, 10, 300);
            model[k].mass = draw(&rng, QS_R(0.02), 2);
            model[k].g = draw(&rng, QS_R(9.7), QS_R(9.9));
            random_inertia(&rng, (trial + k) % 2, model[k].inertia);
            memset(&sp[k], 0, sizeof sp[k]);
            for (i = 0; i < 3; ++i) {
                sp[k].position[i] = draw(&rng, -3, 3);
                sp[k].velocity[i] = draw(&rng, -2, 2);
                sp[k].acceleration[i] = draw(&rng, -5, 5);
                sp[k].jerk[i] = draw(&rng, -1, 1);
                sp[k].snap[i] = draw(&rng, -1, 1);
            }
            sp[k].yaw = draw(&rng, -4, 4);
            sp[k].yaw_rate = draw(&rng, -2, 2);
            sp[k].yaw_acceleration = draw(&rng, -2, 2);
            if (form <= 1) {   /* no position or velocity error */
                const qs_real a = draw(&rng, QS_R(0.5), 5);
                for (i = 0; i < 3; ++i) {
                    sp[k].position[i] = ms[k].position[i];
                    sp[k].velocity[i] = ms[k].velocity[i];
                }
                sp[k].acceleration[0] = form == 0 ? 0 : a * qs_cos(sp[k].yaw);
                sp[k].acceleration[1] = form == 0 ? 0 : a * qs_sin(sp[k].yaw);
                sp[k].acceleration[2] = -model[k].g;
            }
            /* a force drawn directly for qs_desired_rotation */
            yaw[k] = draw(&rng, -4, 4);
            switch ((trial + k) % 5) {
            case 0:
                F[k][0] = F[k][1] = F[k][2] = 0;
                break;
            case 1:
            case 2: {
                const qs_real scale = (trial + k) % 5 == 1 ? draw(&rng, QS_R(0.1), 30)
                                                           : -draw(&rng, QS_R(0.1), 30);
                qs_real sy, cy;
                qs_sincos(yaw[k], &sy, &cy);
                F[k][0] = scale * cy;
                F[k][1] = scale * sy;
                F[k][2] = (trial + k) % 3 == 0 ? QS_R(1e-12) : 0;
                break;
            }
            default:
                for (i = 0; i < 3; ++i)
                    F[k][i] = draw(&rng, -20, 20);
                break;
            }
            qs_lane_measurement_put(&ml, k, &ms[k]);
            qs_lane_setpoint_put(&spl, k, &sp[k]);
            qs_lane_se3_params_put(&gl, k, &gains[k]);
            qs_lane_vehicle_model_put(&modell, k, &model[k]);
        }
        gather_rows(Fl, F[0], 3, 3);
        yawl = qs_lane_gather(yaw, sizeof yaw[0], QS_W, 0);
        for (i = 0; i < 9; ++i)
            Rl[i] = ml.rotation[i];
        qs_lane_desired_rotation(Fl, yawl, Rl, R_desl);
        qs_lane_attitude_error(R_desl, Rl, e_Rl, Pl);
        qs_lane_se3_update(&gl, &modell, &ml, &spl, &cl);
        for (k = 0; k < QS_W; ++k) {
            qs_desired_rotation(F[k], yaw[k], ms[k].rotation, R_des);
            failed += compare_lane_k(R_desl, R_des, 9, k, "desired rotation", trial, failed,
                                     checks);
            qs_attitude_error(R_des, ms[k].rotation, e_R, P);
            failed += compare_lane_k(e_Rl, e_R, 3, k, "e_R", trial, failed, checks);
            failed += compare_lane_k(Pl, P, 9, k, "P", trial, failed, checks);
            memset(&cs, 0, sizeof cs);
            qs_se3_update(&gains[k], &model[k], &ms[k], &sp[k], &cs);
            thrustl[0] = cl.thrust;
            for (i = 0; i < 3; ++i)
                torque[i] = cs.torque[i];
            failed += compare_lane_k(thrustl, &cs.thrust, 1, k, "se3 thrust", trial, failed,
                                     checks);
            failed += compare_lane_k(cl.torque, torque, 3, k, "se3 torque", trial, failed,
                                     checks);
            failed += cl.kind != cs.kind;
            ++*checks;
            {   /* which of geometric.c's fallbacks the lane took (se3.c's F, its b3_des x c1) */
                qs_real Fk[3], b3[3], c1[3], b2[3], norm2, sy, cy;
                for (i = 0; i < 3; ++i)
                    Fk[i] = model[k].mass
                            * (-gains[k].kp_position[i] * (ms[k].position[i] - sp[k].position[i])
                               - gains[k].kd_position[i] * (ms[k].velocity[i] - sp[k].velocity[i])
                               + sp[k].acceleration[i] + (i == 2 ? model[k].g : 0));
                norm2 = Fk[0] * Fk[0] + Fk[1] * Fk[1] + Fk[2] * Fk[2];
                qs_sincos(sp[k].yaw, &sy, &cy);
                c1[0] = cy;
                c1[1] = sy;
                c1[2] = 0;
                for (i = 0; i < 3; ++i)
                    b3[i] = norm2 > 0 ? Fk[i] / QS_SQRT(norm2) : ms[k].rotation[3 * i + 2];
                b2[0] = b3[1] * c1[2] - b3[2] * c1[1];   /* b3 x c1, as the fallback tests it */
                b2[1] = b3[2] * c1[0] - b3[0] * c1[2];
                b2[2] = b3[0] * c1[1] - b3[1] * c1[0];
                zero_force += norm2 == 0;
                parallel += !(QS_SQRT(b2[0] * b2[0] + b2[1] * b2[1] + b2[2] * b2[2])
                              > QS_SQRT(QS_EPSILON));
            }
        }
    }
    if (zero_force < 1000 || parallel < 1000) {   /* both fallbacks taken, in many lanes */
        printf("FAIL W=%d: SE(3) with F = 0 in %d lanes, b3_des parallel to c1 in %d\n", QS_W,
               zero_force, parallel);
        ++failed;
    }
    ++*checks;
    return failed;
}


/* The super-twisting controller (lanes/sta_lane.h) over 40 ticks, every lane its own state, gains
 * (sgn, sat or tanh, the group's kind), model and set-point, against qs_sta_update lane by lane:
 * the command, the integrals v and the diagnostics, bit for bit (s = 0 exactly at the first tick
 * in some lanes: the sgn and the square root at zero). */
static int check_sta(long *checks)
{
    unsigned long rng = 4242;
    int failed = 0, trial, k, i, tick;
    for (trial = 0; trial < 3000; ++trial) {
        const int kind = trial % 3;   /* QS_SWITCH_SGN, SAT, TANH */
        qs_rigid_body_params v;
        qs_real x[QS_RB_MAX_STATE], vp[QS_W][3], va[QS_W][3], diag[12];
        qs_measurement ms[QS_W];
        qs_setpoint sp[QS_W];
        qs_sta_params gains[QS_W];
        qs_vehicle_model model[QS_W];
        qs_command cs;
        qs_lane_measurement ml;
        qs_lane_setpoint spl;
        qs_lane_sta_params gl;
        qs_lane_vehicle_model modell;
        qs_lane_command cl;
        qs_lane vpl[3], val[3], diagl[12];
        const qs_real dt = QS_R(0.002);
        memset(&v, 0, sizeof v);
        memset(&ml, 0, sizeof ml);
        memset(&spl, 0, sizeof spl);
        for (k = 0; k < QS_W; ++k) {
            qs_sta_loop *loops[2] = {&gains[k].position, &gains[k].attitude};
            random_attitude_state(&rng, (trial + k) % 5, x);
            memset(&ms[k], 0, sizeof ms[k]);
            qs_rigid_body_measure(&v, x, &ms[k]);
            for (i = 0; i < 2; ++i) {
                loops[i]->k1 = draw(&rng, 1, 30);
                loops[i]->k2 = draw(&rng, 1, 50);
                loops[i]->lambda = draw(&rng, QS_R(0.5), 10);
                loops[i]->switching.kind = kind;
                loops[i]->switching.width = draw(&rng, QS_R(0.01), 1);
            }
            model[k].mass = draw(&rng, QS_R(0.02), 2);
            model[k].g = draw(&rng, QS_R(9.7), QS_R(9.9));
            random_inertia(&rng, (trial + k) % 2, model[k].inertia);
            memset(&sp[k], 0, sizeof sp[k]);
            for (i = 0; i < 3; ++i) {
                /* lanes 0 and 1 of every 4th trial start on the surface: s_p = 0 */
                const int on_surface = trial % 4 == 0 && k < 2;
                sp[k].position[i] = on_surface ? ms[k].position[i] : draw(&rng, -3, 3);
                sp[k].velocity[i] = on_surface ? ms[k].velocity[i] : draw(&rng, -2, 2);
                sp[k].acceleration[i] = draw(&rng, -5, 5);
                vp[k][i] = draw(&rng, -1, 1);
                va[k][i] = draw(&rng, -1, 1);
            }
            sp[k].yaw = draw(&rng, -4, 4);
            sp[k].yaw_rate = draw(&rng, -2, 2);
            qs_lane_measurement_put(&ml, k, &ms[k]);
            qs_lane_setpoint_put(&spl, k, &sp[k]);
            qs_lane_sta_params_put(&gl, k, &gains[k]);
            qs_lane_vehicle_model_put(&modell, k, &model[k]);
        }
        gather_rows(vpl, vp[0], 3, 3);
        gather_rows(val, va[0], 3, 3);
        for (tick = 0; tick < 40; ++tick) {
            qs_lane_sta_update(&gl, &modell, dt, &ml, &spl, vpl, val, &cl, diagl);
            for (k = 0; k < QS_W; ++k) {
                qs_sta_update(&gains[k], &model[k], dt, &ms[k], &sp[k], vp[k], va[k], &cs, diag);
                failed += compare_lane_k(&cl.thrust, &cs.thrust, 1, k, "sta thrust", trial,
                                         failed, checks);
                failed += compare_lane_k(cl.torque, cs.torque, 3, k, "sta torque", trial, failed,
                                         checks);
                failed += compare_lane_k(vpl, vp[k], 3, k, "sta v_position", trial, failed,
                                         checks);
                failed += compare_lane_k(val, va[k], 3, k, "sta v_attitude", trial, failed,
                                         checks);
                failed += compare_lane_k(diagl, diag, 12, k, "sta diag", trial, failed, checks);
            }
        }
    }
    return failed;
}
/* A parameter of the periodic references: 0, -0 or a random value, so that axes that stand and
 * axes that move share a group. */
static qs_real reference_param(unsigned long *rng, qs_real lo, qs_real hi)
{
    const qs_real u = draw(rng, 0, 1);
    if (u < QS_R(0.2))
        return 0;
    if (u < QS_R(0.25))
        return QS_R(-0.0);
    return draw(rng, lo, hi);
}

static void random_reference(unsigned long *rng, int kind, qs_reference *r)
{
    int i;
    memset(r, 0, sizeof *r);
    r->kind = kind;
    for (i = 0; i < 3; ++i) {
        r->position[i] = draw(rng, -10, 10);
        r->center[i] = reference_param(rng, -5, 5);
        r->radius[i] = reference_param(rng, -4, 4);
        r->frequency[i] = reference_param(rng, -3, 3);        /* Hz, negative too */
        r->amplitude[i] = reference_param(rng, -3, 3);
        r->omega[i] = reference_param(rng, -20, 20);          /* rad/s */
        r->phase[i] = draw(rng, 0, 1) < QS_R(0.3) ? draw(rng, -1e6, 1e6) : draw(rng, -7, 7);
    }
    r->yaw = draw(rng, -4, 4);
    r->A = reference_param(rng, -3, 3);
    r->B = reference_param(rng, -3, 3);
    r->a = reference_param(rng, -15, 15);
    r->b = reference_param(rng, -15, 15);
    r->delta = draw(rng, 0, 1) < QS_R(0.3) ? draw(rng, -1e6, 1e6) : draw(rng, -7, 7);
    r->x_offset = reference_param(rng, -2, 2);
    r->y_offset = reference_param(rng, -2, 2);
    r->height = draw(rng, 0, 3);
}

/* every field of lane k of a lane setpoint against the scalar setpoint */
static int compare_setpoint_k(const qs_lane_setpoint *l, const qs_setpoint *s, int k,
                              const char *what, int trial, int failed, long *checks)
{
    int f = 0;
    f += compare_lane_k(l->position, s->position, 3, k, what, trial, failed + f, checks);
    f += compare_lane_k(l->velocity, s->velocity, 3, k, what, trial, failed + f, checks);
    f += compare_lane_k(l->acceleration, s->acceleration, 3, k, what, trial, failed + f, checks);
    f += compare_lane_k(l->jerk, s->jerk, 3, k, what, trial, failed + f, checks);
    f += compare_lane_k(l->snap, s->snap, 3, k, what, trial, failed + f, checks);
    f += compare_lane_k(&l->yaw, &s->yaw, 1, k, what, trial, failed + f, checks);
    f += compare_lane_k(&l->yaw_rate, &s->yaw_rate, 1, k, what, trial, failed + f, checks);
    f += compare_lane_k(&l->yaw_acceleration, &s->yaw_acceleration, 1, k, what, trial,
                        failed + f, checks);
    return f;
}

/* The periodic references (lanes/reference_lane.h): for each covered kind, every lane its own
 * parameters (axes that stand, by a zero or negative-zero radius, amplitude or frequency, beside
 * axes that move; negative frequencies; phases up to 1e6 rad), times from 0 to 1e5 s in whole
 * seconds and fractions (and unsplit), against qs_reference_eval_split for the lane alone, every
 * field bit for bit; qs_lane_floor against qs_floor on special values and random ones, and the
 * phase reductions against internal.h's. */
static int check_reference(long *checks)
{
    static const int kinds[4] = {QS_REFERENCE_SETPOINT, QS_REFERENCE_CIRCLE,
                                 QS_REFERENCE_LISSAJOUS, QS_REFERENCE_SINUSOIDS};
    const qs_real big = 1 / QS_EPSILON;
    const qs_real specials[] = {0, QS_R(-0.0), QS_R(0.5), QS_R(-0.5), QS_R(0.25), QS_R(-0.25),
                                QS_R(0.75), QS_R(-0.75), 1, -1, QS_R(1.5), QS_R(-1.5),
                                QS_R(2.5), QS_R(-2.5), QS_R(1e-300), QS_R(-1e-300),
                                QS_R(4.9e-324), QS_R(-4.9e-324), QS_R(123456.789),
                                QS_R(-123456.789), big, -big, big - QS_R(0.5), -(big - QS_R(0.5)),
                                big / 2 + QS_R(0.5), -(big / 2 + QS_R(0.5)), big - 1, 1 - big,
                                2 * big, -2 * big, QS_R(1e300), QS_R(-1e300), (qs_real)INFINITY,
                                -(qs_real)INFINITY, (qs_real)NAN, -(qs_real)NAN,
                                QS_R(0.9999999999999999), QS_R(-0.9999999999999999),
                                QS_R(4503599627370495.5), QS_R(-4503599627370495.5)};
    const int n_specials = (int)(sizeof specials / sizeof specials[0]);
    unsigned long rng = 4242;
    int failed = 0, trial, k, i;
    for (i = 0; i < n_specials + 20000; ++i) {   /* floor; neighbours hold other values */
        qs_lane x, y;
        for (k = 0; k < QS_W; ++k) {
            const int j = (i + k * 7) % (n_specials + 20000);
            qs_lane_set(&x, k, j < n_specials ? specials[j]
                                              : draw(&rng, -1, 1) * QS_POW(10, draw(&rng, -3, 17)));
        }
        y = qs_lane_floor(x);
        for (k = 0; k < QS_W; ++k) {
            const qs_real xk = qs_lane_get(x, k);
            if (!same_bits(qs_lane_get(y, k), qs_floor(xk))
                || (xk != xk) != (qs_lane_get(y, k) != qs_lane_get(y, k))) {
                if (failed < 5)
                    printf("FAIL W=%d lane %d: floor(%.17g) = %.17g, qs_floor %.17g\n", QS_W, k,
                           (double)xk, (double)qs_lane_get(y, k), (double)qs_floor(xk));
                ++failed;
            }
            ++*checks;
        }
    }
    for (trial = 0; trial < 4000; ++trial) {   /* the phase reductions */
        const qs_real tw = QS_FLOOR(draw(&rng, 0, 1e5)), tf = draw(&rng, 0, 1);
        qs_lane w, hz, rad, turns;
        for (k = 0; k < QS_W; ++k)
            qs_lane_set(&w, k, reference_param(&rng, -50, 50));
        hz = qs_lane_phase_hz(w, tw, tf);
        rad = qs_lane_phase_rad(w, tw, tf);
        turns = qs_lane_turns_rad(w, tw, tf);
        for (k = 0; k < QS_W; ++k) {
            const qs_real wk = qs_lane_get(w, k);
            const qs_real want[3] = {qs_phase_hz(wk, tw, tf), qs_phase_rad(wk, tw, tf),
                                     qs_turns_rad(wk, tw, tf)};
            const qs_lane got[3] = {hz, rad, turns};
            failed += compare_lane_k(got, want, 3, k, "phase hz, rad, turns", trial, failed,
                                     checks);
        }
    }
    for (trial = 0; trial < 12000; ++trial) {
        const int kind = kinds[trial % 4];
        qs_reference refs[QS_W];
        qs_lane_reference lr;
        int j;
        for (k = 0; k < QS_W; ++k) {
            random_reference(&rng, kind, &refs[k]);
            if (trial / 4 % 4 == 3) {   /* an axis that stands in every lane */
                refs[k].radius[trial % 3] = refs[k].amplitude[trial % 3] = 0;
                if (trial % 2)
                    refs[k].A = 0;
                else
                    refs[k].b = 0;
            }
            qs_lane_reference_put(&lr, k, &refs[k]);
        }
        failed += !qs_lane_reference_covers(kind);
        ++*checks;
        for (j = 0; j < 6; ++j) {
            qs_real tw, tf;
            qs_lane_setpoint l;
            if (j == 0)
                tw = 0, tf = 0;
            else if (j == 1)
                tw = QS_FLOOR(draw(&rng, 0, 1e5)), tf = 0;
            else if (j == 2)
                tw = 100000, tf = draw(&rng, 0, 1);
            else
                tw = QS_FLOOR(draw(&rng, 0, 1e5)), tf = draw(&rng, 0, 1);
            if (j == 5) {
                const qs_real t = draw(&rng, 0, 1e5);
                qs_lane_reference_eval(&lr, t, &l);
                for (k = 0; k < QS_W; ++k) {
                    qs_setpoint s;
                    qs_reference_eval(&refs[k], t, &s);
                    failed += compare_setpoint_k(&l, &s, k, "reference eval", trial, failed,
                                                 checks);
                }
            } else {
                qs_lane_reference_eval_split(&lr, tw, tf, &l);
                for (k = 0; k < QS_W; ++k) {
                    qs_setpoint s;
                    qs_reference_eval_split(&refs[k], tw, tf, &s);
                    failed += compare_setpoint_k(&l, &s, k, "reference eval_split", trial,
                                                 failed, checks);
                }
            }
        }
    }
    failed += qs_lane_reference_covers(QS_REFERENCE_PIECEWISE) != 0;
    failed += qs_lane_reference_covers(99) != 0;
    *checks += 2;
    return failed;
}
/* Random PID gains for one lane: positive gains as a rule, with a zero or negative velocity_p, no
 * integrator bound, no filter (cutoff 0 or below), a yaw weight of 0 or below 1e-4, and (without
 * rotors) a negative thrust_min, mixed in; the group's options given. */
static void random_pid_params(unsigned long *rng, qs_pid_params *p, int anti_windup, int decouple,
                              int pick)
{
    int i;
    memset(p, 0, sizeof *p);
    for (i = 0; i < 3; ++i) {
        p->position_p[i] = draw(rng, QS_R(0.2), 3);
        p->velocity_p[i] = (pick + i) % 11 == 0 ? 0
                           : ((pick + i) % 13 == 0 ? -1 : draw(rng, QS_R(0.5), 6));
        p->velocity_i[i] = draw(rng, 0, 3);
        p->velocity_d[i] = draw(rng, 0, QS_R(0.5));
        p->velocity_i_limit[i] = (pick + i) % 3 == 0 ? 0 : draw(rng, QS_R(0.05), 3);
        p->attitude_p[i] = draw(rng, 1, 8);
        p->rate_max[i] = draw(rng, QS_R(0.5), 6);
        p->rate_p[i] = draw(rng, QS_R(0.05), 2);
        p->rate_i[i] = draw(rng, 0, 2);
        p->rate_d[i] = draw(rng, 0, QS_R(0.02));
        p->rate_i_limit[i] = (pick + 2 * i) % 3 == 0 ? -1 : draw(rng, QS_R(0.01), 2);
    }
    p->velocity_d_cutoff_hz = pick % 5 == 0 ? 0 : (pick % 7 == 0 ? -3 : draw(rng, 1, 50));
    p->rate_d_cutoff_hz = pick % 4 == 0 ? 0 : draw(rng, 5, 100);
    p->acceleration_decouple = decouple;
    p->anti_windup = anti_windup;
    p->tilt_max = draw(rng, QS_R(0.1), QS_R(1.5));
    p->thrust_min = pick % 9 == 0 ? draw(rng, -1, 0) : draw(rng, 0, QS_R(0.5));
    p->thrust_max = draw(rng, QS_R(0.2), QS_R(1.2));
    p->thrust_xy_margin = draw(rng, 0, QS_R(0.6));
    p->yaw_weight = pick % 6 == 0 ? 0 : (pick % 6 == 1 ? QS_R(5e-5) : draw(rng, 0, 1));
}

/* The rotation about axis (0: x, 1: y) by angle (by pi exactly: diag(1, -1, -1) or
 * diag(-1, 1, -1)) */
static void axis_rotation(int axis, qs_real angle, qs_real R[9])
{
    qs_real s = 0, c = -1;
    int i;
    if (angle != QS_PI)
        qs_sincos(angle, &s, &c);
    for (i = 0; i < 9; ++i)
        R[i] = 0;
    if (axis == 0) {
        R[0] = 1;
        R[4] = c; R[5] = -s;
        R[7] = s; R[8] = c;
    } else {
        R[4] = 1;
        R[0] = c; R[2] = s;
        R[6] = -s; R[8] = c;
    }
}

/* The PX4 cascade (lanes/pid_lane.h) over 40 ticks (first = 1, then 0) against qs_pid_update for
 * each lane alone: every lane its own state (the five attitude kinds; some exactly upside down or
 * within 1e-4 of it, at the set-point, so that the thrust is along e_z and the attitude error
 * takes its corner case), gains (filters on and off, integrator bounds or none, velocity_p <= 0,
 * yaw weight 0), model, mixer (no rotors, 4, 6, 8; full thrusts below and far above the weight),
 * set-point (far, near, at it) and measurement noise from tick to tick; the group's options
 * (anti_windup, acceleration_decouple) both ways. Command, memory and diag, bit for bit. Then the
 * attitude setpoint and the rate setpoint on drawn thrust directions and attitudes: b3 up, down,
 * exactly horizontal along y_C, near it, e_z and e_z,d opposite and nearly so. */
static int check_pid(long *checks)
{
    unsigned long rng = 7177;
    int failed = 0, trial, k, i, tick;
    long corner = 0, down = 0, horizontal = 0;
    for (trial = 0; trial < 1200; ++trial) {
        const int anti_windup = trial % 2, decouple = trial / 2 % 2;
        const int n = trial / 4 % 4 == 0 ? 0 : 2 + 2 * (trial / 4 % 4);   /* 0, 4, 6, 8 */
        qs_rigid_body_params v;
        qs_real x[QS_RB_MAX_STATE], diag[12];
        qs_measurement ms[QS_W];
        qs_setpoint sp[QS_W];
        qs_pid_params gains[QS_W];
        qs_vehicle_model model[QS_W];
        qs_mixer mixers[QS_W];
        qs_pid_memory mem[QS_W], mem_k;
        qs_command cs, cl_k;
        qs_lane_measurement ml;
        qs_lane_setpoint spl;
        qs_lane_pid_params gl;
        qs_lane_vehicle_model modell;
        qs_lane_mixer mixl;
        qs_lane_pid_memory meml;
        qs_lane_command cl;
        qs_lane diagl[12];
        int still[QS_W];
        const qs_real dt = trial % 3 == 0 ? QS_R(0.002) : QS_R(0.01);
        memset(&v, 0, sizeof v);
        memset(&ml, 0, sizeof ml);
        memset(&spl, 0, sizeof spl);
        memset(&meml, 0, sizeof meml);
        for (k = 0; k < QS_W; ++k) {
            const int form = (trial * 3 + k) % 7;   /* 0, 1: at the set-point; 2: near */
            random_attitude_state(&rng, (trial + k) % 5, x);
            memset(&ms[k], 0, sizeof ms[k]);
            qs_rigid_body_measure(&v, x, &ms[k]);
            random_pid_params(&rng, &gains[k], anti_windup, decouple, trial * 5 + k);
            model[k].mass = draw(&rng, QS_R(0.02), 2);
            model[k].g = draw(&rng, QS_R(9.7), QS_R(9.9));
            random_inertia(&rng, (trial + k) % 2, model[k].inertia);
            if (n > 0)
                random_mixer(&rng, &mixers[k], n, (trial + k) % 2, 0);
            else
                memset(&mixers[k], 0, sizeof mixers[k]);
            memset(&sp[k], 0, sizeof sp[k]);
            for (i = 0; i < 3; ++i) {
                const qs_real far = form >= 3 ? 20 : QS_R(0.05);
                sp[k].position[i] = ms[k].position[i] + draw(&rng, -far, far);
                sp[k].velocity[i] = ms[k].velocity[i] + draw(&rng, -far, far) / 4;
                sp[k].acceleration[i] = draw(&rng, -5, 5);
            }
            sp[k].yaw = draw(&rng, -4, 4);
            sp[k].yaw_rate = draw(&rng, -2, 2);
            still[k] = form <= 1;
            if (still[k]) {   /* the thrust along e_z: up, or (g + a_z < 0) down or 0 */
                for (i = 0; i < 3; ++i) {
                    sp[k].position[i] = ms[k].position[i];
                    sp[k].velocity[i] = ms[k].velocity[i];
                }
                sp[k].acceleration[0] = sp[k].acceleration[1] = 0;
                if (trial % 5 == 0)
                    sp[k].acceleration[2] = -2 * model[k].g;
                /* upside down exactly, or within 1e-4 of it about x or y */
                axis_rotation((trial + k) % 2, QS_PI - (form == 0 ? 0 : QS_R(1e-4)),
                              ms[k].rotation);
            }
            qs_pid_reset(&mem[k]);
            qs_lane_measurement_put(&ml, k, &ms[k]);
            qs_lane_setpoint_put(&spl, k, &sp[k]);
            qs_lane_pid_params_put(&gl, k, &gains[k]);
            qs_lane_vehicle_model_put(&modell, k, &model[k]);
            qs_lane_mixer_put(&mixl, k, &mixers[k]);
            qs_lane_pid_memory_put(&meml, k, &mem[k]);
        }
        for (tick = 0; tick < 40; ++tick) {
            const int first = tick == 0;
            qs_lane_pid_update(&gl, &modell, &mixl, &meml, first, dt, &ml, &spl, &cl,
                               tick % 7 == 3 ? NULL : diagl);
            for (k = 0; k < QS_W; ++k) {
                qs_pid_update(&gains[k], &model[k], &mixers[k], &mem[k], first, dt, &ms[k],
                              &sp[k], &cs, tick % 7 == 3 ? NULL : diag);
                qs_lane_command_get(&cl, k, &cl_k);
                failed += cl_k.kind != cs.kind;
                failed += compare_lane_k(&cl.thrust, &cs.thrust, 1, k, "pid thrust", trial,
                                         failed, checks);
                failed += compare_lane_k(cl.torque, cs.torque, 3, k, "pid torque", trial, failed,
                                         checks);
                qs_lane_pid_memory_get(&meml, k, &mem_k);
                failed += compare_lane_k(meml.velocity_integral, mem[k].velocity_integral, 3, k,
                                         "pid velocity_integral", trial, failed, checks);
                failed += compare_lane_k(meml.velocity_error, mem[k].velocity_error, 3, k,
                                         "pid velocity_error", trial, failed, checks);
                failed += compare_lane_k(meml.velocity_error_rate, mem[k].velocity_error_rate, 3,
                                         k, "pid velocity_error_rate", trial, failed, checks);
                failed += compare_lane_k(meml.rate_integral, mem[k].rate_integral, 3, k,
                                         "pid rate_integral", trial, failed, checks);
                failed += compare_lane_k(meml.rate, mem[k].rate, 3, k, "pid rate", trial, failed,
                                         checks);
                failed += compare_lane_k(meml.angular_acceleration, mem[k].angular_acceleration,
                                         3, k, "pid angular_acceleration", trial, failed,
                                         checks);
                failed += memcmp(&mem_k, &mem[k], sizeof mem_k) != 0;
                if (tick % 7 != 3)
                    failed += compare_lane_k(diagl, diag, 12, k, "pid diag", trial, failed,
                                             checks);
                if (!still[k]) {   /* the measurement moves: the filters and integrators work */
                    for (i = 0; i < 3; ++i) {
                        ms[k].velocity[i] += draw(&rng, QS_R(-0.2), QS_R(0.2));
                        ms[k].body_rate[i] += draw(&rng, QS_R(-0.5), QS_R(0.5));
                        ms[k].position[i] += ms[k].velocity[i] * dt;
                    }
                    qs_lane_measurement_put(&ml, k, &ms[k]);
                }
                *checks += 2;
            }
        }
    }
    /* the attitude setpoint and the rate setpoint (with the attitude error) on drawn inputs */
    for (trial = 0; trial < 20000; ++trial) {
        qs_real b3[QS_W][3], yaw[QS_W], yaw_rate[QS_W], R[QS_W][9], R_d[9], rate_sp[3];
        qs_pid_params gains[QS_W];
        qs_lane_pid_params gl;
        qs_lane b3l[3], yawl, yaw_ratel, Rl[9], R_dl[9], rate_spl[3];
        for (k = 0; k < QS_W; ++k) {
            const int form = (trial * 5 + k * 3) % 8;
            qs_real s, c, ex[QS_RB_MAX_STATE];
            qs_rigid_body_params v;
            qs_measurement meas;
            random_pid_params(&rng, &gains[k], 1, 1, trial + k);
            yaw[k] = draw(&rng, -4, 4);
            yaw_rate[k] = draw(&rng, -2, 2);
            qs_sincos(yaw[k], &s, &c);
            for (i = 0; i < 3; ++i)
                b3[k][i] = draw(&rng, -1, 1);
            switch (form) {
            case 0:   /* horizontal along +-y_C exactly */
            case 1:
                b3[k][0] = form == 0 ? -s : s;
                b3[k][1] = form == 0 ? c : -c;
                b3[k][2] = 0;
                break;
            case 2:   /* near it */
                b3[k][0] = -s;
                b3[k][1] = c;
                b3[k][2] = QS_R(1e-7);
                break;
            case 3:
                b3[k][0] = b3[k][1] = 0;
                b3[k][2] = trial % 2 ? 1 : -1;
                break;
            default: {
                const qs_real norm = QS_SQRT(b3[k][0] * b3[k][0] + b3[k][1] * b3[k][1]
                                             + b3[k][2] * b3[k][2]);
                for (i = 0; i < 3; ++i)
                    b3[k][i] /= norm;
            }
            }
            down += b3[k][2] < 0;
            horizontal += form <= 1;
            for (i = 0; i < 3; ++i)
                qs_lane_set(&b3l[i], k, b3[k][i]);
            qs_lane_set(&yawl, k, yaw[k]);
            qs_lane_set(&yaw_ratel, k, yaw_rate[k]);
            qs_lane_pid_params_put(&gl, k, &gains[k]);
            memset(&v, 0, sizeof v);
            random_attitude_state(&rng, (trial + k) % 5, ex);
            qs_rigid_body_measure(&v, ex, &meas);
            memcpy(R[k], meas.rotation, sizeof R[k]);
        }
        qs_lane_pid_attitude_setpoint(b3l, yawl, R_dl);
        for (k = 0; k < QS_W; ++k) {
            qs_pid_attitude_setpoint(b3[k], yaw[k], R_d);
            failed += compare_lane_k(R_dl, R_d, 9, k, "pid R_d", trial, failed, checks);
            /* the attitude: R_d itself, turned by pi about its x or y (opposite e_z), or by
             * pi - 1e-4, or random */
            switch ((trial + 2 * k) % 6) {
            case 0:
            case 1:
            case 2:
            case 3: {
                qs_real T[9], RT[9];
                int a, b;
                const qs_real off = (trial + 2 * k) % 6 < 2 ? 0 : QS_R(1e-4);
                axis_rotation((trial + k) % 2, QS_PI - off, T);
                for (a = 0; a < 3; ++a)
                    for (b = 0; b < 3; ++b)
                        RT[a * 3 + b] = R_d[a * 3] * T[b] + R_d[a * 3 + 1] * T[3 + b]
                                        + R_d[a * 3 + 2] * T[6 + b];
                if ((trial + 2 * k) % 6 != 3)
                    memcpy(R[k], RT, sizeof RT);
                corner += (trial + 2 * k) % 6 != 3;
                break;
            }
            default:
                break;
            }
            for (i = 0; i < 9; ++i)
                qs_lane_set(&Rl[i], k, R[k][i]);
        }
        qs_lane_pid_rate_setpoint(&gl, Rl, R_dl, yaw_ratel, rate_spl);
        for (k = 0; k < QS_W; ++k) {
            qs_pid_attitude_setpoint(b3[k], yaw[k], R_d);
            qs_pid_rate_setpoint(&gains[k], R[k], R_d, yaw_rate[k], rate_sp);
            failed += compare_lane_k(rate_spl, rate_sp, 3, k, "pid rate_sp", trial, failed,
                                     checks);
        }
    }
    failed += corner == 0 || down == 0 || horizontal == 0;
    ++*checks;
    return failed;
}

/* How many lanes of y = f(x) over lanes differ from the scalar f of that lane's x, bit for bit
 * (the first few printed while fewer than 5 failures are known). */
static int unary_lanes_differ(const char *name, qs_lane x, qs_lane y, qs_real (*scalar)(qs_real),
                              int failed)
{
    int k, differ = 0;
    for (k = 0; k < QS_W; ++k) {
        const qs_real xk = qs_lane_get(x, k), expected = scalar(xk);
        if (!same_bits(qs_lane_get(y, k), expected)) {
            if (failed + differ < 5)
                printf("FAIL W=%d lane %d: %s(%a) = %a; scalar %a\n", QS_W, k, name, (double)xk,
                       (double)qs_lane_get(y, k), (double)expected);
            ++differ;
        }
    }
    return differ;
}

int LANE_CHECK(long *checks)
{
    enum { N = 200000 };
    int failed = 0;
    long i;
    *checks = 0;
    for (i = 0; i < N; ++i) {
        qs_lane x, s, c;
        int k;
        for (k = 0; k < QS_W; ++k) {   /* lanes hold unrelated arguments: neighbours' */
            const long j = (i * 7919 + (long)k * 104729) % N;
            const qs_real scale = k % 3 == 0 ? QS_R(1e-5) : (k % 3 == 1 ? QS_R(0.7853981633974483)
                                                              : QS_R(671.08864));
            qs_lane_set(&x, k, (qs_real)(j - N / 2) * scale);
        }
        if (i == 0)
            qs_lane_set(&x, 0, QS_R(-0.0));
        if (i == 1)
            qs_lane_set(&x, QS_W - 1, (qs_real)NAN);
        if (i == 2)
            qs_lane_set(&x, QS_W / 2, QS_R(3e8));
        qs_lane_sincos(x, &s, &c);
        for (k = 0; k < QS_W; ++k) {
            const qs_real xk = qs_lane_get(x, k);
            if (!same_bits(qs_lane_get(s, k), qs_sin(xk)) || !same_bits(qs_lane_get(c, k), qs_cos(xk))) {
                if (failed < 5)
                    printf("FAIL W=%d lane %d: sincos(%.17g) = %.17g, %.17g; scalar %.17g, %.17g\n",
                           QS_W, k, (double)xk, (double)qs_lane_get(s, k), (double)qs_lane_get(c, k),
                           (double)qs_sin(xk), (double)qs_cos(xk));
                ++failed;
            }
            *checks += 2;
        }
    }
    for (i = 0; i < N / 4; ++i) {   /* every lane small (n = 0, the short path) or near pi/4 */
        qs_lane x, s, c;
        int k;
        for (k = 0; k < QS_W; ++k) {
            const long j = (i * 7919 + (long)k * 104729) % N;
            const qs_real u = (qs_real)(j - N / 2) / (N / 2);   /* [-1, 1) */
            qs_real v = i % 5 == 0 ? u * QS_R(0.7853981633974483) * QS_R(1.0000001)
                        : (i % 5 == 1 ? u * QS_R(1e-150) : u * QS_R(0.75));
            if (i % 7 == 0 && k == 0)
                v = i % 2 ? QS_R(-0.0) : QS_R(0.0);
            qs_lane_set(&x, k, v);
        }
        qs_lane_sincos(x, &s, &c);
        for (k = 0; k < QS_W; ++k) {
            const qs_real xk = qs_lane_get(x, k);
            if (!same_bits(qs_lane_get(s, k), qs_sin(xk)) || !same_bits(qs_lane_get(c, k), qs_cos(xk))) {
                if (failed < 5)
                    printf("FAIL W=%d lane %d (small): sincos(%.17g) = %.17g, %.17g; scalar %.17g, "
                           "%.17g\n", QS_W, k, (double)xk, (double)qs_lane_get(s, k),
                           (double)qs_lane_get(c, k), (double)qs_sin(xk), (double)qs_cos(xk));
                ++failed;
            }
            *checks += 2;
        }
    }
    for (i = 0; i < N; ++i) {   /* the cube root: neighbours from unrelated binades */
        qs_lane x = qs_lane_splat(0), y;
        int k;
        for (k = 0; k < QS_W; ++k) {
            const long j = (i * 7919 + (long)k * 104729) % N;
            const int binade = (int)(j % 2098) - 1074;   /* subnormals to the largest */
            qs_real v = ldexp(1 + (qs_real)j / N, binade) * (j % 3 == 0 ? -1 : 1);
            if ((i + k) % 97 == 0)
                v = (k % 4 == 0) ? QS_R(0.0) : (k % 4 == 1) ? QS_R(-0.0)
                    : (k % 4 == 2) ? (qs_real)INFINITY : (qs_real)NAN;
            qs_lane_set(&x, k, v);
        }
        y = qs_lane_cbrt(x);
        failed += unary_lanes_differ("cbrt", x, y, qs_cbrt, failed);
        *checks += QS_W;
    }
    for (i = 0; i < N; ++i) {   /* atan2: neighbours from unrelated quadrants, binades, intervals */
        qs_lane y = qs_lane_splat(0), x = qs_lane_splat(0), a;
        int k;
        for (k = 0; k < QS_W; ++k) {
            const long j = (i * 7919 + (long)k * 104729) % N;
            const qs_real u = (qs_real)j / N, sy = j % 3 == 0 ? -1 : 1, sx = j % 5 < 2 ? -1 : 1;
            qs_real yk = sy * u, xk = sx * (1 - u) * QS_R(2.4375);   /* t = a / b over [0, inf) */
            if (i % 4 == 1) {   /* binades apart: the scaling, subnormals */
                yk = ldexp(yk, (int)(j % 2098) - 1074);
                xk = ldexp(xk, (int)(j % 1999) - 1000);
            }
            if ((i + k) % 89 == 0) {
                const qs_real special[6] = {QS_R(0.0), QS_R(-0.0), (qs_real)INFINITY,
                                            -(qs_real)INFINITY, (qs_real)NAN, QS_R(1.0)};
                yk = special[j % 6];
                xk = special[(j / 6) % 6];
            }
            qs_lane_set(&y, k, yk);
            qs_lane_set(&x, k, xk);
        }
        a = qs_lane_atan2(y, x);
        for (k = 0; k < QS_W; ++k) {
            const qs_real yk = qs_lane_get(y, k), xk = qs_lane_get(x, k);
            if (!same_bits(qs_lane_get(a, k), qs_atan2(yk, xk))) {
                if (failed < 5)
                    printf("FAIL W=%d lane %d: atan2(%a, %a) = %a; scalar %a\n", QS_W, k,
                           (double)yk, (double)xk, (double)qs_lane_get(a, k),
                           (double)qs_atan2(yk, xk));
                ++failed;
            }
            *checks += 1;
        }
    }
    for (i = 0; i < N; ++i) {   /* the log over lanes: positive finite, neighbours' binades apart */
        qs_lane x = qs_lane_splat(1), y;
        int k;
        for (k = 0; k < QS_W; ++k) {
            const long j = (i * 7919 + (long)k * 104729) % N;
            qs_real v = ldexp(1 + (qs_real)j / N, (int)(j % 2098) - 1074);
            if ((i + k) % 61 == 0)   /* the uniforms' ends, 1, sqrt(1/2)'s neighbours */
                v = (k % 4 == 0) ? QS_R(0x1p-53) : (k % 4 == 1) ? 1 - QS_R(0x1p-53)
                    : (k % 4 == 2) ? QS_R(1.0) : nextafter(QS_R(0.70710678118654752440), j % 2);
            qs_lane_set(&x, k, v);
        }
        y = qs_lane_log_positive(x);
        failed += unary_lanes_differ("log", x, y, qs_log, failed);
        *checks += QS_W;
    }
    for (i = 0; i < N; ++i) {   /* Box-Muller over lanes against rng.c's pair, words at extremes */
        qs_lane_u64 w[4];
        qs_lane first, second, uniform;
        uint32_t word[QS_W][4];
        int k, m;
        for (k = 0; k < QS_W; ++k)
            for (m = 0; m < 4; ++m) {
                const uint64_t h = ((uint64_t)(i + 1) * 0x9E3779B97F4A7C15ULL)
                                   ^ ((uint64_t)(k * 4 + m + 1) * 0xC2B2AE3D27D4EB4FULL);
                word[k][m] = (uint32_t)(h >> 17);
                if ((i + k + m) % 53 == 0)
                    word[k][m] = (i % 2) ? 0u : 0xFFFFFFFFu;
                QS_LANE_U64_SET(w[m], k, word[k][m]);
            }
        qs_lane_normal_pair(w, &first, &second);
        uniform = qs_lane_uniform_of_words(w[0], w[1]);
        for (k = 0; k < QS_W; ++k) {
            double z1, z2;
            qs_rng_normal_pair(word[k][0], word[k][1], word[k][2], word[k][3], &z1, &z2);
            failed += !same_bits(qs_lane_get(uniform, k),
                                 qs_rng_uniform_from_bits(word[k][0], word[k][1]));
            if (!same_bits(qs_lane_get(first, k), z1) || !same_bits(qs_lane_get(second, k), z2)) {
                if (failed < 5)
                    printf("FAIL W=%d lane %d: normal pair %a, %a; rng.c %a, %a\n", QS_W, k,
                           (double)qs_lane_get(first, k), (double)qs_lane_get(second, k), z1, z2);
                ++failed;
            }
            *checks += 3;
        }
    }
    {   /* a mask's lanes: its bits, get and set */
        qs_lane a = qs_lane_splat(0);
        qs_lane_mask m, built = qs_lane_splat(0) != 0;
        int k, r;
        for (r = 0; r < 1 << QS_W && r < 256; ++r) {
            for (k = 0; k < QS_W; ++k)
                qs_lane_set(&a, k, (qs_real)(r >> k & 1));
            m = a > 0;
            failed += qs_lane_mask_bits(m) != (unsigned)r;
            failed += qs_lane_any(m) != (r != 0);
            for (k = 0; k < QS_W; ++k) {
                failed += qs_lane_mask_get(m, k) != (r >> k & 1);
                qs_lane_mask_set(&built, k, r >> k & 1);
            }
            failed += qs_lane_mask_bits(built) != (unsigned)r;
            *checks += 3 + QS_W;
        }
    }
    {   /* select, sqrt, abs, any */
        qs_lane a, b, r, q;
        qs_lane_mask m;
        int k;
        for (k = 0; k < QS_W; ++k) {
            qs_lane_set(&a, k, (qs_real)k - QS_R(1.5));
            qs_lane_set(&b, k, QS_R(10.0) + (qs_real)k);
        }
        m = a > 0;
        r = qs_lane_select(m, a, b);
        q = qs_lane_sqrt(qs_lane_abs(a) * QS_R(3.3));
        for (k = 0; k < QS_W; ++k) {
            const qs_real ak = (qs_real)k - QS_R(1.5);
            failed += qs_lane_get(r, k) != (ak > 0 ? ak : QS_R(10.0) + (qs_real)k);
            failed += !same_bits(qs_lane_get(q, k), QS_SQRT(QS_FABS(ak) * QS_R(3.3)));
            *checks += 2;
        }
        failed += qs_lane_any(m) != (QS_W > 2);       /* lanes 2.. are positive */
        failed += qs_lane_any(a > QS_R(100.0)) != 0;
        *checks += 2;
    }
    {   /* gather and scatter of a field, a full group and a tail of QS_W - 1 */
        record rec[QS_W];
        qs_lane v;
        int k, count;
        for (count = QS_W; count >= QS_W - 1 && count >= 1; --count) {
            for (k = 0; k < QS_W; ++k) {
                rec[k].a = (qs_real)(k + 1);
                rec[k].b = -1;
                rec[k].tag = k;
            }
            v = qs_lane_gather(&rec[0].a, sizeof rec[0], count, QS_R(42.0));
            for (k = 0; k < QS_W; ++k) {
                failed += qs_lane_get(v, k) != (k < count ? (qs_real)(k + 1) : QS_R(42.0));
                ++*checks;
            }
            qs_lane_scatter(v * 2, &rec[0].b, sizeof rec[0], count);
            for (k = 0; k < QS_W; ++k) {
                failed += rec[k].b != (k < count ? (qs_real)(2 * (k + 1)) : -1) || rec[k].tag != k;
                ++*checks;
            }
        }
    }
    return failed + check_paper_plant(checks) + check_stepper_and_rk4(checks)
           + check_rigid_body(checks) + check_rigid_body_steps(checks)
           + check_rigid_body_domain(checks)
           + check_metrics(checks) + check_measure_and_euler(checks) + check_se3(checks)
           + check_mixer(checks) + check_sta(checks) + check_reference(checks)
           + check_pid(checks) + check_philox(checks) + check_turbulence(checks);
}
