/* bench_rigid_body.c - the cost of the rigid-body plant and of a 30 s SE(3) flight at 1 kHz.
 * Prints figures, asserts nothing; not part of the tests. Built with the extension's flags:
 *
 *   cc -std=c99 -O2 -fno-math-errno -Inative/include benchmarks/bench_rigid_body.c \
 *      $(find native/src -name '*.c') -lm -pthread -o /tmp/bench_rigid_body
 *   /tmp/bench_rigid_body
 *
 * (a) ns per qs_rigid_body_derivative call, crazyflie and hummingbird (RotorPy 3.0.0's
 *     parameters, aero on), over 1,000 states of a flight cycled 1,000 times (best of 5);
 * (b) a 30 s flight at 1 kHz: RotorPy's circle (radius 1 m, 0.2 Hz, z = 1 m, its setpoint
 *     written out here), qs_rigid_body_measure, qs_se3_update and the mixer every step (the
 *     controller at the plant rate), RK4 (four derivatives) and the quaternion renormalised;
 *     ms per flight (best of 5) and the RMS position error after 3 s as a sanity figure. This is
 *     the loop's physics and control without its recording, wind and metrics. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "quadsmc.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static qs_rigid_body_params vehicle(int hummingbird)
{
    qs_rigid_body_params p;
    const double d = hummingbird ? 0.17 : 0.043, s = d * 0.70710678118;
    const double x[4] = {s, s, -s, -s}, y[4] = {s, -s, -s, s}, dir[4] = {1, -1, 1, -1};
    int i;
    memset(&p, 0, sizeof p);
    p.g = 9.81;
    p.aero = 1;
    p.rotors.n_rotors = 4;
    for (i = 0; i < 4; ++i) {
        p.rotors.position[i][0] = x[i];
        p.rotors.position[i][1] = y[i];
        p.rotors.direction[i] = dir[i];
    }
    if (hummingbird) {
        p.mass = 0.5;
        p.inertia[0] = 3.65e-3;
        p.inertia[4] = 3.68e-3;
        p.inertia[8] = 7.03e-3;
        p.k_eta = 5.57e-06;
        p.k_m = 1.36e-07;
        p.k_d = 1.19e-04;
        p.k_z = 2.32e-04;
        p.k_h = 3.39e-3;
        p.c_d[0] = p.c_d[1] = 0.5e-2;
        p.c_d[2] = 1e-2;
        p.tau_m = 0.005;
        p.rotor_speed_max = 1500;
    } else {
        p.mass = 0.03;
        p.inertia[0] = 1.43e-5;
        p.inertia[4] = 1.43e-5;
        p.inertia[8] = 2.89e-5;
        p.k_eta = 2.3e-08;
        p.k_m = 7.8e-10;
        p.k_d = 10.2506e-07;
        p.k_z = 7.553e-07;
        p.tau_m = 0.072;
        p.rotor_speed_max = 2500;
    }
    qs_rigid_body_init(&p);
    return p;
}

/* RotorPy's ThreeDCircularTraj, radius (1, 1, 0), 0.2 Hz, centre (0, 0, 1), yaw 0 */
static void circle(double t, qs_setpoint *sp)
{
    const double w = 2 * 3.14159265358979323846 * 0.2, c = cos(w * t), s = sin(w * t);
    memset(sp, 0, sizeof *sp);
    sp->position[0] = c;
    sp->position[1] = s;
    sp->position[2] = 1;
    sp->velocity[0] = -w * s;
    sp->velocity[1] = w * c;
    sp->acceleration[0] = -w * w * c;
    sp->acceleration[1] = -w * w * s;
}

typedef struct {
    double seconds, rms;
} flight;

static flight fly(const qs_rigid_body_params *p, int hummingbird, int rule, qs_real *trace,
                  int trace_n)
{
    const double h = 1e-3;
    const int steps = 30000, n = QS_RB_ROTOR + 4;
    qs_se3_params gains = {{6.5, 6.5, 15}, {4, 4, 9}, hummingbird ? 544 : 310,
                           hummingbird ? 46.64 : 57};
    qs_vehicle_model model;
    qs_mixer mixer;
    qs_measurement m;
    qs_setpoint sp;
    qs_command c;
    qs_real x[QS_RB_MAX_STATE], k1[QS_RB_MAX_STATE], k2[QS_RB_MAX_STATE], k3[QS_RB_MAX_STATE],
        k4[QS_RB_MAX_STATE], t[QS_RB_MAX_STATE], cmd[8], hover[8];
    double start, sum2 = 0;
    int i, step, counted = 0;
    memset(&model, 0, sizeof model);
    memset(&m, 0, sizeof m);
    model.mass = p->mass;
    model.g = p->g;
    memcpy(model.inertia, p->inertia, sizeof model.inertia);
    qs_mixer_init(&mixer, &p->rotors, p->k_eta, p->k_m, p->rotor_speed_min, p->rotor_speed_max,
                  rule);
    qs_rigid_body_hover_speeds(p, hover);
    memset(x, 0, sizeof x);
    x[QS_RB_X] = 1;
    x[QS_RB_X + 2] = 1;
    x[QS_RB_Q + 3] = 1;
    for (i = 0; i < 4; ++i)
        x[QS_RB_ROTOR + i] = hover[i];
    start = now();
    for (step = 0; step < steps; ++step) {
        double norm = 0;
        circle(step * h, &sp);
        qs_rigid_body_measure(p, x, &m);
        qs_se3_update(&gains, &model, &m, &sp, &c);
        qs_mixer_allocate(&mixer, c.thrust, c.torque, cmd);
        if (step >= 3000) {
            for (i = 0; i < 3; ++i)
                sum2 += (x[i] - sp.position[i]) * (x[i] - sp.position[i]);
            ++counted;
        }
        qs_rigid_body_derivative(p, x, cmd, NULL, NULL, k1);
        for (i = 0; i < n; ++i)
            t[i] = x[i] + 0.5 * h * k1[i];
        qs_rigid_body_derivative(p, t, cmd, NULL, NULL, k2);
        for (i = 0; i < n; ++i)
            t[i] = x[i] + 0.5 * h * k2[i];
        qs_rigid_body_derivative(p, t, cmd, NULL, NULL, k3);
        for (i = 0; i < n; ++i)
            t[i] = x[i] + h * k3[i];
        qs_rigid_body_derivative(p, t, cmd, NULL, NULL, k4);
        for (i = 0; i < n; ++i)
            x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        for (i = 0; i < 4; ++i)
            norm += x[QS_RB_Q + i] * x[QS_RB_Q + i];
        norm = sqrt(norm);
        for (i = 0; i < 4; ++i)
            x[QS_RB_Q + i] /= norm;
        if (trace && step < trace_n)
            memcpy(trace + step * QS_RB_MAX_STATE, x, sizeof x);
    }
    {
        flight f;
        f.seconds = now() - start;
        f.rms = sqrt(sum2 / counted);
        return f;
    }
}

int main(void)
{
    static qs_real states[1000 * QS_RB_MAX_STATE];
    int hummingbird;
    printf("rigid-body plant (RotorPy 3.0.0 physics, aero on), %s\n",
           sizeof(qs_real) == 8 ? "double" : "float");
    for (hummingbird = 0; hummingbird < 2; ++hummingbird) {
        const qs_rigid_body_params p = vehicle(hummingbird);
        const char *name = hummingbird ? "hummingbird" : "crazyflie";
        qs_real dx[QS_RB_MAX_STATE], cmd[8], wind[3] = {1, -0.5, 0.2};
        double best = 1e30, best_flight[2] = {1e30, 1e30}, rms[2] = {0, 0};
        volatile qs_real sink = 0;   /* keeps the calls from being optimised away */
        int repeat, rule, i, k;
        fly(&p, hummingbird, QS_SATURATION_CLIP, states, 1000);   /* states to evaluate at */
        qs_rigid_body_hover_speeds(&p, cmd);
        for (repeat = 0; repeat < 5; ++repeat) {
            const double start = now();
            for (k = 0; k < 1000; ++k)
                for (i = 0; i < 1000; ++i) {
                    qs_rigid_body_derivative(&p, states + i * QS_RB_MAX_STATE, cmd, wind, NULL,
                                             dx);
                    sink = dx[QS_RB_W];
                }
            best = fmin(best, (now() - start) / 1e6);
        }
        for (rule = 0; rule < 2; ++rule)
            for (repeat = 0; repeat < 5; ++repeat) {
                const flight f = fly(&p, hummingbird, rule, NULL, 0);
                best_flight[rule] = fmin(best_flight[rule], f.seconds);
                rms[rule] = f.rms;
            }
        printf("%-12s derivative %.1f ns/call | 30 s SE(3) circle at 1 kHz (RK4): "
               "%.2f ms prioritized, %.2f ms clip (%.0f ns/step); RMS error after 3 s %.2f cm "
               "(clip)\n",
               name, best * 1e9, best_flight[0] * 1e3, best_flight[1] * 1e3,
               best_flight[1] / 30000 * 1e9, rms[1] * 100);
        (void)sink;
    }
    return 0;
}
