/* bench_sta.c - ns per controller update: qs_controller_update with the super-twisting controller
 * (sta) beside SE(3), Crazyflie gains, over 1,000 measurements near a circle's (random small
 * attitudes, rates and errors), cycled 1,000 times, best of 5; with and without diagnostics.
 * Prints figures, asserts nothing; not part of the tests. Built with the extension's flags:
 *
 *   cc -std=c99 -O2 -fno-math-errno -Inative/include benchmarks/bench_sta.c \
 *      $(find native/src -name '*.c') -lm -pthread -o /tmp/bench_sta && /tmp/bench_sta
 *
 * The whole loop's cost per step is benchmarks/bench_sta.py. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "quadsmc.h"

#define N 1000

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static double uniform(unsigned long long *s, double lo, double hi)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return lo + (hi - lo) * (double)(*s >> 11) / 9007199254740992.0;
}

static void sta_loop(qs_sta_loop *l, double L, double lambda)
{
    l->k1 = (qs_real)(3.5 * sqrt(L));
    l->k2 = (qs_real)(2 * L);
    l->lambda = (qs_real)lambda;
    l->switching.kind = QS_SWITCH_SGN;
    l->switching.width = QS_R(0.1);
}

int main(void)
{
    static qs_measurement m[N];
    static qs_setpoint sp[N];
    static qs_controller_params p;
    const char *names[2] = {"se3", "sta"};
    const int kinds[2] = {QS_CONTROLLER_SE3, QS_CONTROLLER_STA};
    unsigned long long seed = 88172645463325252ULL;
    qs_real diag[12];
    int c, i, k, d;
    memset(&p, 0, sizeof p);
    p.model.mass = QS_R(0.03);
    p.model.g = QS_R(9.81);
    p.model.inertia[0] = p.model.inertia[4] = QS_R(1.43e-5);
    p.model.inertia[8] = QS_R(2.89e-5);
    p.se3.kp_position[0] = p.se3.kp_position[1] = QS_R(6.5);
    p.se3.kp_position[2] = 15;
    p.se3.kd_position[0] = p.se3.kd_position[1] = 4;
    p.se3.kd_position[2] = 9;
    p.se3.kp_attitude = 310;
    p.se3.kd_attitude = 57;
    sta_loop(&p.sta.position, 0.5, 2);
    sta_loop(&p.sta.attitude, 20, 10);
    for (i = 0; i < N; ++i) {
        const double a = 2 * 3.14159265358979 * i / N;
        qs_real euler[3];
        memset(&m[i], 0, sizeof m[i]);
        memset(&sp[i], 0, sizeof sp[i]);
        for (k = 0; k < 3; ++k) {
            euler[k] = (qs_real)uniform(&seed, -0.3, 0.3);
            m[i].euler_rate[k] = (qs_real)uniform(&seed, -1, 1);
            m[i].position[k] = (qs_real)uniform(&seed, -0.05, 0.05);
            m[i].velocity[k] = (qs_real)uniform(&seed, -0.1, 0.1);
        }
        sp[i].position[0] = (qs_real)cos(a);
        sp[i].position[1] = (qs_real)sin(a);
        sp[i].position[2] = 1;
        sp[i].acceleration[0] = (qs_real)(-1.58 * cos(a));
        sp[i].acceleration[1] = (qs_real)(-1.58 * sin(a));
        for (k = 0; k < 3; ++k)
            m[i].position[k] += sp[i].position[k];
        memcpy(m[i].euler, euler, sizeof euler);
        qs_rotation_from_euler(euler, m[i].rotation);
        qs_body_rate_from_euler_rate(euler, m[i].euler_rate, m[i].body_rate);
    }
    printf("controller update, %s, %d measurements x 1000, best of 5\n",
           sizeof(qs_real) == 8 ? "double" : "float", N);
    for (c = 0; c < 2; ++c)
        for (d = 0; d < 2; ++d) {
            qs_controller_memory memory;
            qs_command command;
            volatile qs_real sink = 0;
            double best = 1e30;
            int repeat;
            p.kind = kinds[c];
            qs_controller_reset(&memory);
            for (repeat = 0; repeat < 5; ++repeat) {
                const double start = now();
                for (k = 0; k < 1000; ++k)
                    for (i = 0; i < N; ++i) {
                        qs_controller_update(&p, &memory, 0, QS_R(0.001), &m[i], &sp[i], &command,
                                             d ? diag : NULL);
                        sink = command.torque[0];
                    }
                best = fmin(best, (now() - start) / (1000.0 * N));
            }
            printf("%s %-22s %6.1f ns/update\n", names[c],
                   d ? "(with diagnostics)" : "(without diagnostics)", best * 1e9);
            (void)sink;
        }
    return 0;
}
