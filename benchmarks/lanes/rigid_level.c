/* rigid_level.c - one ISA level of bench_lanes for the rigid body: N flights of RotorPy's
 * Crazyflie (aerodynamics on), W at a time (one per lane), each its own mass, inertia, drag
 * coefficients, motor constant, disturbances, wind and initial state, 30,000 RK4 steps of 1 ms
 * under held rotor commands near hover, with the Table 1 stepper, the quaternion renormalised
 * and the domain checked after every step (lanes/rigid_body_lane.h, lanes/sinusoids_lane.h: the
 * scalar core's own step at W = 1; the plant half of a rigid-body flight in the batch kernel).
 * Compiled once per level by run.sh (QS_W, -march, LEVEL naming the entry point). Returns CPU
 * seconds; fills a digest of the final states (the same bits at every level). */
#define _POSIX_C_SOURCE 199309L
#include <string.h>
#include <time.h>

#include "../../native/src/lanes/rigid_body_lane.h"
#include "../../native/src/lanes/sinusoids_lane.h"
#include "../../native/src/sim/sim_internal.h"

enum { FLIGHTS = 64, STEPS = 30000, N = QS_RB_ROTOR + 4 };

static qs_real flight_value(int flight, int k, qs_real lo, qs_real hi)
{
    unsigned long s = (unsigned long)flight * 2654435761UL + (unsigned long)k * 40503UL + 7;
    s = s * 6364136223846793005UL + 1442695040888963407UL;
    return lo + (hi - lo) * (qs_real)(s >> 11) * QS_R(1.1102230246251565e-16);
}

/* RotorPy 3.0.0's Crazyflie (quadsmc's vehicles.py), its coefficients moved by up to 10 % */
static void crazyflie(int f, qs_rigid_body_params *p)
{
    const qs_real arm = QS_R(0.043) * QS_R(0.70710678118654752);
    const qs_real x[4] = {arm, arm, -arm, -arm}, y[4] = {arm, -arm, -arm, arm};
    int i;
    memset(p, 0, sizeof *p);
    p->mass = QS_R(0.03) * flight_value(f, 0, QS_R(0.9), QS_R(1.1));
    p->g = QS_R(9.81);
    p->inertia[0] = QS_R(1.43e-5) * flight_value(f, 1, QS_R(0.9), QS_R(1.1));
    p->inertia[4] = QS_R(1.43e-5) * flight_value(f, 2, QS_R(0.9), QS_R(1.1));
    p->inertia[8] = QS_R(2.89e-5) * flight_value(f, 3, QS_R(0.9), QS_R(1.1));
    qs_mat3_inverse(p->inertia, p->inertia_inverse);
    p->rotors.n_rotors = 4;
    for (i = 0; i < 4; ++i) {
        p->rotors.position[i][0] = x[i];
        p->rotors.position[i][1] = y[i];
        p->rotors.direction[i] = i % 2 ? -1 : 1;
    }
    p->k_eta = QS_R(2.3e-08);
    p->k_m = QS_R(7.8e-10);
    p->k_d = QS_R(10.2506e-07) * flight_value(f, 4, QS_R(0.9), QS_R(1.1));
    p->k_z = QS_R(7.553e-07) * flight_value(f, 5, QS_R(0.9), QS_R(1.1));
    p->k_h = QS_R(1e-2) * flight_value(f, 6, 0, 1) * QS_R(1e-3);
    p->k_flap = QS_R(1e-9) * flight_value(f, 7, 0, 1);
    for (i = 0; i < 3; ++i)
        p->c_d[i] = QS_R(1e-4) * flight_value(f, 8 + i, 0, 1);
    p->tau_m = QS_R(0.072) * flight_value(f, 11, QS_R(0.9), QS_R(1.1));
    p->rotor_speed_min = 0;
    p->rotor_speed_max = 2500;
    p->aero = 1;
}

double LEVEL(unsigned long *digest)
{
    struct timespec t0, t1;
    unsigned long in_domain = 0;   /* the flights still in the domain at the end */
    int group, i;
    *digest = 1469598103934665603UL;   /* FNV-1a over the final states' bytes */
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t0);
    for (group = 0; group < FLIGHTS; group += QS_W) {
        qs_rigid_body_params vehicles[QS_W];
        qs_real rows[QS_W][N + 4 + 3 + 18];
        qs_lane x[N], u[8], w[3], amplitude[6], omega[6], phase[6];
        qs_lane sin_half[6], cos_half[6], sin_full[6], cos_full[6], sin_now[6], cos_now[6];
        const qs_lane h = qs_lane_splat(QS_R(1e-3));
        qs_rigid_body_lanes p;
        int k, step, status[QS_W];
        for (k = 0; k < QS_W; ++k) {
            const int f = group + k;
            qs_real hover, q[4], norm = 0;
            crazyflie(f, &vehicles[k]);
            hover = QS_SQRT(vehicles[k].mass * vehicles[k].g / (4 * vehicles[k].k_eta));
            for (i = 0; i < 6; ++i)   /* position, velocity */
                rows[k][i] = flight_value(f, 20 + i, QS_R(-0.1), QS_R(0.1));
            for (i = 0; i < 4; ++i) {   /* a small tilt */
                q[i] = i < 3 ? flight_value(f, 26 + i, QS_R(-0.05), QS_R(0.05)) : 1;
                norm += q[i] * q[i];
            }
            for (i = 0; i < 4; ++i)
                rows[k][QS_RB_Q + i] = q[i] / QS_SQRT(norm);
            for (i = 0; i < 3; ++i)
                rows[k][QS_RB_W + i] = flight_value(f, 30 + i, QS_R(-0.05), QS_R(0.05));
            for (i = 0; i < 4; ++i) {
                rows[k][QS_RB_ROTOR + i] = hover;
                rows[k][N + i] = hover * flight_value(f, 33 + i, QS_R(0.9999), QS_R(1.0001));
            }
            for (i = 0; i < 3; ++i)
                rows[k][N + 4 + i] = flight_value(f, 37 + i, -1, 1);
            for (i = 0; i < 18; ++i)
                rows[k][N + 7 + i] = flight_value(f, 40 + i, 0, i < 6 ? QS_R(0.01)
                                                             : (i < 12 ? 45 : 3));
        }
        qs_rigid_body_lanes_gather(&p, vehicles, sizeof vehicles[0], QS_W);
        for (i = 0; i < N; ++i) x[i] = qs_lane_gather(&rows[0][i], sizeof rows[0], QS_W, 0);
        for (i = 0; i < 8; ++i)
            u[i] = qs_lane_gather(&rows[0][N + (i < 4 ? i : 0)], sizeof rows[0], QS_W, 0);
        for (i = 0; i < 3; ++i) w[i] = qs_lane_gather(&rows[0][N + 4 + i], sizeof rows[0], QS_W, 0);
        for (i = 0; i < 6; ++i) {
            amplitude[i] = qs_lane_gather(&rows[0][N + 7 + i], sizeof rows[0], QS_W, 0);
            omega[i] = qs_lane_gather(&rows[0][N + 13 + i], sizeof rows[0], QS_W, 0);
            phase[i] = qs_lane_gather(&rows[0][N + 19 + i], sizeof rows[0], QS_W, 0);
        }
        qs_lane_sinusoids_rotations(omega, h, sin_half, cos_half, sin_full, cos_full);
        qs_lane_sinusoids_sync(omega, phase, 0, h, sin_now, cos_now);
        for (step = 0; step < STEPS; ++step) {
            qs_lane g0[6], gh[6], g1[6];
            qs_lane_sinusoids_rk4(amplitude, sin_now, cos_now, sin_half, cos_half, sin_full,
                                  cos_full, g0, gh, g1);
            if ((step + 1) % QS_SINUSOID_RESYNC == 0)
                qs_lane_sinusoids_sync(omega, phase, step + 1, h, sin_now, cos_now);
            qs_lane_rigid_body_rk4(&p, h, u, g0, gh, g1, w, w, w, x);
            (void)qs_lane_rigid_body_renormalise(x);
            qs_lane_rigid_body_status(x, 4, p.speed_min, p.speed_max, status);
        }
        for (k = 0; k < QS_W; ++k)
            for (i = 0; i < N; ++i) {
                const qs_real v = qs_lane_get(x[i], k);
                unsigned char b[sizeof v];
                size_t j;
                memcpy(b, &v, sizeof v);
                for (j = 0; j < sizeof v; ++j)
                    *digest = (*digest ^ b[j]) * 1099511628211UL;
            }
        for (k = 0; k < QS_W; ++k)
            in_domain += status[k] == QS_OK;
    }
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t1);
    *digest += in_domain;
    return (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
}
