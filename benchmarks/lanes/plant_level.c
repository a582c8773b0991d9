/* plant_level.c - one ISA level of bench_lanes: N flights of the paper's plant, W at a time (one
 * per lane), each its own parameters, disturbances and initial state, 30,000 RK4 steps of 1 ms
 * under a held input and wind, with the Table 1 stepper (lanes/paper_plant_lane.h,
 * lanes/sinusoids_lane.h: the scalar core's own step at W = 1). Compiled once per level by
 * run.sh (QS_W, -march, LEVEL naming the entry point). Returns CPU seconds; fills a digest of the
 * final states (the same bits at every level). */
#define _POSIX_C_SOURCE 199309L
#include <string.h>
#include <time.h>

#include "../../native/src/lanes/paper_plant_lane.h"
#include "../../native/src/lanes/sinusoids_lane.h"
#include "../../native/src/sim/sim_internal.h"

enum { FLIGHTS = 64, STEPS = 30000 };

static qs_real flight_value(int flight, int k, qs_real lo, qs_real hi)
{
    unsigned long s = (unsigned long)flight * 2654435761UL + (unsigned long)k * 40503UL + 1;
    s = s * 6364136223846793005UL + 1442695040888963407UL;
    return lo + (hi - lo) * (qs_real)(s >> 11) * QS_R(1.1102230246251565e-16);
}

double LEVEL(unsigned long *digest)
{
    struct timespec t0, t1;
    int group, i;
    *digest = 1469598103934665603UL;   /* FNV-1a over the final states' bytes */
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t0);
    for (group = 0; group < FLIGHTS; group += QS_W) {
        qs_plant_params plants[QS_W];
        qs_real rows[QS_W][12 + 4 + 3 + 18];
        qs_lane x[12], u[4], w[3], amplitude[6], omega[6], phase[6];
        qs_lane sin_half[6], cos_half[6], sin_full[6], cos_full[6], sin_now[6], cos_now[6];
        const qs_lane h = qs_lane_splat(QS_R(1e-3));
        qs_plant_lanes p;
        int k, step;
        for (k = 0; k < QS_W; ++k) {
            const int f = group + k;
            plants[k].m = flight_value(f, 0, QS_R(0.8), QS_R(1.2));
            plants[k].g = QS_R(9.81);
            plants[k].d_xy = flight_value(f, 1, 0, QS_R(0.3));
            plants[k].d_z = flight_value(f, 2, 0, QS_R(0.3));
            plants[k].cd_area = 0;
            plants[k].air_density = QS_R(1.225);
            for (i = 0; i < 12; ++i)
                rows[k][i] = flight_value(f, 10 + i, QS_R(-0.1), QS_R(0.1));
            rows[k][12] = plants[k].m * QS_R(9.81);
            for (i = 13; i < 16; ++i)
                rows[k][i] = flight_value(f, 10 + i, QS_R(-1e-3), QS_R(1e-3));
            for (i = 16; i < 19; ++i)
                rows[k][i] = flight_value(f, 10 + i, -2, 2);
            for (i = 19; i < 37; ++i)
                rows[k][i] = flight_value(f, 10 + i, 0, i < 25 ? 1 : (i < 31 ? 45 : 3));
        }
        qs_plant_lanes_gather(&p, plants, sizeof plants[0], QS_W);
        for (i = 0; i < 12; ++i) x[i] = qs_lane_gather(&rows[0][i], sizeof rows[0], QS_W, 0);
        for (i = 0; i < 4; ++i) u[i] = qs_lane_gather(&rows[0][12 + i], sizeof rows[0], QS_W, 0);
        for (i = 0; i < 3; ++i) w[i] = qs_lane_gather(&rows[0][16 + i], sizeof rows[0], QS_W, 0);
        for (i = 0; i < 6; ++i) {
            amplitude[i] = qs_lane_gather(&rows[0][19 + i], sizeof rows[0], QS_W, 0);
            omega[i] = qs_lane_gather(&rows[0][25 + i], sizeof rows[0], QS_W, 0);
            phase[i] = qs_lane_gather(&rows[0][31 + i], sizeof rows[0], QS_W, 0);
        }
        qs_lane_sinusoids_rotations(omega, h, sin_half, cos_half, sin_full, cos_full);
        qs_lane_sinusoids_sync(omega, phase, 0, h, sin_now, cos_now);
        for (step = 0; step < STEPS; ++step) {
            qs_lane g0[6], gh[6], g1[6];
            qs_lane_sinusoids_rk4(amplitude, sin_now, cos_now, sin_half, cos_half, sin_full,
                                  cos_full, g0, gh, g1);
            if ((step + 1) % QS_SINUSOID_RESYNC == 0)
                qs_lane_sinusoids_sync(omega, phase, step + 1, h, sin_now, cos_now);
            qs_lane_paper_rk4(&p, h, u, g0, gh, g1, w, w, w, NULL, x);
        }
        for (k = 0; k < QS_W; ++k)
            for (i = 0; i < 12; ++i) {
                const qs_real v = qs_lane_get(x[i], k);
                unsigned char b[sizeof v];
                size_t j;
                memcpy(b, &v, sizeof v);
                for (j = 0; j < sizeof v; ++j)
                    *digest = (*digest ^ b[j]) * 1099511628211UL;
            }
    }
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t1);
    return (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
}
