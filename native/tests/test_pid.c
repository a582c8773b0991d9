/* test_pid.c - unit tests of the PX4 cascade (pid.c, pid_attitude.c) through the controller
 * interface, against exact properties: the hover equilibrium, the tilt limit of the commanded
 * attitude, vertical priority under a thrust limit, the yaw-rate feed-forward and the rate limit,
 * the anti-windup rules, and the direction of the response on every axis. Built strict,
 * sanitized and in single precision by the Makefile. The flights are tests/test_pid.py. */
#include <string.h>

#include "quadsmc.h"
#include "check.h"

#define EPS ((double)QS_EPSILON)
#define PI 3.14159265358979323846

/* PX4's defaults (docs/controllers.md) in angular-acceleration units for the x500's authority
 * (194.18, 194.18, 13.68 rad/s^2 per unit torque), carried by the time scale c. */
static qs_pid_params px4_defaults(double c)
{
    const double authority[3] = {194.17595599287952, 194.17595599287952, 13.677728};
    const double deg = PI / 180;
    qs_pid_params p;
    int i;
    memset(&p, 0, sizeof p);
    for (i = 0; i < 3; ++i) {
        const double rate_p[3] = {0.15, 0.15, 0.2}, rate_i[3] = {0.2, 0.2, 0.1};
        const double rate_d[3] = {0.003, 0.003, 0}, attitude_p[3] = {4, 4, 2.8};
        const double rate_max[3] = {220 * deg, 220 * deg, 200 * deg};
        p.position_p[i] = (qs_real)((i == 2 ? 1.0 : 0.95) * c);
        p.velocity_p[i] = (qs_real)((i == 2 ? 4.0 : 1.8) * c);
        p.velocity_i[i] = (qs_real)((i == 2 ? 2.0 : 0.4) * c * c);
        p.velocity_d[i] = (qs_real)(i == 2 ? 0.0 : 0.2);
        p.attitude_p[i] = (qs_real)(attitude_p[i] * c);
        p.rate_max[i] = (qs_real)(rate_max[i] * c);
        p.rate_p[i] = (qs_real)(rate_p[i] * authority[i] * c);
        p.rate_i[i] = (qs_real)(rate_i[i] * authority[i] * c * c);
        p.rate_d[i] = (qs_real)(rate_d[i] * authority[i]);
        p.rate_i_limit[i] = (qs_real)(0.3 * authority[i] * c * c);
    }
    p.velocity_i_limit[2] = QS_R(9.80665);
    p.velocity_d_cutoff_hz = (qs_real)(5 * c);
    p.rate_d_cutoff_hz = (qs_real)(20 * c);
    p.acceleration_decouple = 1;
    p.anti_windup = 1;
    p.tilt_max = (qs_real)(45 * deg);
    p.thrust_min = QS_R(0.24);
    p.thrust_max = 1;
    p.thrust_xy_margin = QS_R(0.3);
    p.yaw_weight = QS_R(0.4);
    return p;
}

/* RotorPy's Crazyflie: the model and the mixer of its quad-X (full thrust 4 k_eta w_max^2 =
 * 0.575 N, 1.95 times its weight). */
static qs_controller_params crazyflie(void)
{
    qs_controller_params c;
    qs_rotor_layout l;
    const double s = 0.043 * 0.70710678118;
    const double x[4] = {s, s, -s, -s}, y[4] = {s, -s, -s, s}, dir[4] = {1, -1, 1, -1};
    int i;
    memset(&c, 0, sizeof c);
    memset(&l, 0, sizeof l);
    l.n_rotors = 4;
    for (i = 0; i < 4; ++i) {
        l.position[i][0] = (qs_real)x[i];
        l.position[i][1] = (qs_real)y[i];
        l.direction[i] = (qs_real)dir[i];
    }
    c.kind = QS_CONTROLLER_PID;
    c.model.mass = QS_R(0.03);
    c.model.g = QS_R(9.81);
    c.model.inertia[0] = c.model.inertia[4] = QS_R(1.43e-5);
    c.model.inertia[8] = QS_R(2.89e-5);
    c.pid = px4_defaults(2.11);
    CHECK(qs_mixer_init(&c.mixer, &l, QS_R(2.3e-8), QS_R(7.8e-10), 0, 2500,
                        QS_SATURATION_PRIORITIZED) == 0, "the Crazyflie's mixer");
    return c;
}

/* A measurement at rest at position p with the paper's Euler angles eta. */
static qs_measurement at_rest(const double p[3], const double eta[3])
{
    qs_measurement m;
    qs_real e[3];
    int i;
    memset(&m, 0, sizeof m);
    for (i = 0; i < 3; ++i) {
        m.position[i] = (qs_real)p[i];
        e[i] = m.euler[i] = (qs_real)eta[i];
    }
    qs_rotation_from_euler(e, m.rotation);
    return m;
}

static qs_setpoint hold(const double p[3], double yaw)
{
    qs_setpoint sp;
    int i;
    memset(&sp, 0, sizeof sp);
    for (i = 0; i < 3; ++i)
        sp.position[i] = (qs_real)p[i];
    sp.yaw = (qs_real)yaw;
    return sp;
}

/* the tilt of the commanded attitude from the diagnostics: cos(tilt) = cos(theta_d) cos(phi_d) */
static double commanded_tilt(const qs_real diag[12])
{
    return acos(cos((double)diag[QS_DIAG_THETA_D]) * cos((double)diag[QS_DIAG_PHI_D]));
}

static void test_hover_equilibrium(void)
{
    const double p[3] = {1, -2, 1.5}, eta[3] = {0, 0, 0.4};
    qs_controller_params c = crazyflie();
    qs_controller_memory mem;
    qs_measurement m = at_rest(p, eta);
    qs_setpoint sp = hold(p, 0.4);
    qs_command cmd;
    qs_real diag[12];
    int tick;
    qs_controller_reset(&mem);
    for (tick = 0; tick < 3; ++tick) {   /* the first tick and those with a filter memory */
        CHECK(qs_controller_update(&c, &mem, (qs_real)(tick * 1e-3), QS_R(1e-3), &m, &sp, &cmd,
                                   diag) == QS_OK, "update");
        CHECK(cmd.kind == QS_COMMAND_MOMENT, "PID returns a moment");
        CHECK_CLOSE(cmd.thrust, 0.03 * 9.81, 8 * EPS * 0.3, "hover: thrust m g");
        CHECK(fabs(cmd.torque[0]) + fabs(cmd.torque[1]) + fabs(cmd.torque[2])
                  <= 1e-12 + 64 * EPS * 1e-4,
              "hover: no moment (%g %g %g)", (double)cmd.torque[0], (double)cmd.torque[1],
              (double)cmd.torque[2]);
        CHECK(commanded_tilt(diag) <= 64 * EPS, "hover: level attitude wanted");
    }
    CHECK(qs_controller_reads_rotation(QS_CONTROLLER_PID), "PID reads R and the body rates");
}

/* A large horizontal error: the wanted attitude is tilted exactly tilt_max, toward the error,
 * and the vertical thrust is m g (T = m g / cos(tilt_max), within the rotors' limit). */
static void test_tilt_limit(void)
{
    const double p[3] = {0, 0, 1}, eta[3] = {0, 0, 0}, target[3] = {30, 40, 1};
    qs_controller_params c = crazyflie();
    qs_controller_memory mem;
    qs_measurement m = at_rest(p, eta);
    qs_setpoint sp = hold(target, 0);
    qs_command cmd;
    qs_real diag[12];
    double tilt;
    qs_controller_reset(&mem);
    qs_controller_update(&c, &mem, 0, QS_R(1e-3), &m, &sp, &cmd, diag);
    tilt = commanded_tilt(diag);
    CHECK_CLOSE(tilt, PI / 4, 1e3 * EPS, "the commanded tilt is the limit");
    CHECK_CLOSE(cmd.thrust, 0.03 * 9.81 / cos(PI / 4), 64 * EPS, "T = m g / cos(tilt_max)");
    /* toward (+30, +40): the paper's theta < 0 accelerates toward +x, phi > 0 toward +y */
    CHECK(diag[QS_DIAG_THETA_D] < 0 && diag[QS_DIAG_PHI_D] > 0, "tilted toward the target");
}

/* Thrust limited (tilt limit 80 deg, far target): |F| = T_max and its vertical part stays
 * m g; the horizontal part is what is cut. */
static void test_vertical_priority(void)
{
    const double p[3] = {0, 0, 1}, eta[3] = {0, 0, 0}, target[3] = {50, 0, 1};
    qs_controller_params c = crazyflie();
    qs_controller_memory mem;
    qs_measurement m = at_rest(p, eta);
    qs_setpoint sp = hold(target, 0);
    qs_command cmd;
    qs_real diag[12];
    const double t_max = 4 * 2.3e-8 * 2500.0 * 2500.0, weight = 0.03 * 9.81;
    double tilt;
    c.pid.tilt_max = (qs_real)(80 * PI / 180);
    qs_controller_reset(&mem);
    qs_controller_update(&c, &mem, 0, QS_R(1e-3), &m, &sp, &cmd, diag);
    tilt = commanded_tilt(diag);
    CHECK_CLOSE(cmd.thrust, t_max, 64 * EPS * t_max, "|F| = T_max");
    CHECK_CLOSE(cmd.thrust * cos(tilt), weight, 1e4 * EPS * weight, "F_z = m g kept");
    CHECK(tilt < 80 * PI / 180 - 0.1, "the horizontal was cut below the tilt limit (%g)", tilt);
    /* climbing hard at full thrust: F_z is capped at sqrt(T_max^2 - margin^2), so the margin
     * 0.3 T_max stays for the horizontal */
    sp.position[2] = 100;
    qs_controller_reset(&mem);
    qs_controller_update(&c, &mem, 0, QS_R(1e-3), &m, &sp, &cmd, diag);
    tilt = commanded_tilt(diag);
    CHECK_CLOSE(cmd.thrust * cos(tilt), t_max * sqrt(1 - 0.09), 1e4 * EPS * t_max,
                "F_z keeps the horizontal margin");
    CHECK_CLOSE(cmd.thrust * sin(tilt), 0.3 * t_max, 1e4 * EPS * t_max, "F_xy = the margin");
    /* without rotors (the paper's plant) the thrust is not bounded above */
    memset(&c.mixer, 0, sizeof c.mixer);
    qs_controller_reset(&mem);
    qs_controller_update(&c, &mem, 0, QS_R(1e-3), &m, &sp, &cmd, diag);
    CHECK(cmd.thrust > 10 * t_max, "no thrust limit without a mixer (%g)", (double)cmd.thrust);
}

/* The yaw-rate feed-forward and the rate limit, on the first tick (no integral, no D). */
static void test_rates(void)
{
    const double p[3] = {0, 0, 1}, eta[3] = {0, 0, 0};
    qs_controller_params c = crazyflie();
    qs_controller_memory mem;
    qs_measurement m = at_rest(p, eta);
    qs_setpoint sp = hold(p, 0);
    qs_command cmd;
    const double jz = 2.89e-5;
    sp.yaw_rate = QS_R(0.5);
    qs_controller_reset(&mem);
    qs_controller_update(&c, &mem, 0, QS_R(1e-3), &m, &sp, &cmd, NULL);
    CHECK_CLOSE(cmd.torque[2], jz * (double)c.pid.rate_p[2] * 0.5, 64 * EPS * 1e-4,
                "yaw-rate feed-forward: M_z = J_z K_p yaw_rate_d");
    CHECK(fabs(cmd.torque[0]) + fabs(cmd.torque[1]) <= 1e-12 + 64 * EPS * 1e-6,
          "no roll or pitch moment");
    /* a yaw error of 170 deg: the rate set-point is clamped to MC_YAWRATE_MAX c */
    sp.yaw_rate = 0;
    sp.yaw = (qs_real)(170 * PI / 180);
    qs_controller_reset(&mem);
    qs_controller_update(&c, &mem, 0, QS_R(1e-3), &m, &sp, &cmd, NULL);
    CHECK_CLOSE(cmd.torque[2], jz * (double)c.pid.rate_p[2] * (double)c.pid.rate_max[2],
                64 * EPS * 1e-3, "yaw rate set-point at its limit");
    /* a pitch of 0.3 rad with the yaw error: tilt first, the roll-pitch moment dominates */
    {
        const double tilted[3] = {0.3, 0, 0};
        m = at_rest(p, tilted);
        sp.yaw = QS_R(0.2);
        qs_controller_reset(&mem);
        qs_controller_update(&c, &mem, 0, QS_R(1e-3), &m, &sp, &cmd, NULL);
        /* paper pitch theta > 0 is a body rotation about -y: the restoring moment is about +y */
        CHECK(cmd.torque[1] > 0 && fabs(cmd.torque[1]) / 1.43e-5 > 3 * fabs(cmd.torque[2]) / jz,
              "restoring pitch first (%g, yaw %g)", (double)cmd.torque[1],
              (double)cmd.torque[2]);
    }
}

/* The vertical integrator is frozen while the thrust sits at T_min and the error asks for less;
 * the horizontal one is bled by the tracking anti-windup while the tilt limit cuts the
 * acceleration; without anti-windup both integrate the raw error. */
static void test_anti_windup(void)
{
    const double p[3] = {0, 0, 10}, eta[3] = {0, 0, 0}, below[3] = {0, 0, 0}, far[3] = {40, 0, 10};
    qs_controller_params c = crazyflie();
    qs_controller_memory mem;
    qs_measurement m = at_rest(p, eta);
    qs_setpoint sp = hold(below, 0);
    qs_command cmd;
    qs_real diag[12];
    int tick;
    qs_controller_reset(&mem);
    for (tick = 0; tick < 100; ++tick)
        qs_controller_update(&c, &mem, 0, QS_R(1e-3), &m, &sp, &cmd, diag);
    CHECK_CLOSE(cmd.thrust, 0.24 * 0.03 * 9.81, 64 * EPS, "at T_min");
    CHECK(mem.pid.velocity_integral[2] == 0, "vertical integrator frozen at T_min (%g)",
          (double)mem.pid.velocity_integral[2]);
    c.pid.anti_windup = 0;
    qs_controller_reset(&mem);
    for (tick = 0; tick < 100; ++tick)
        qs_controller_update(&c, &mem, 0, QS_R(1e-3), &m, &sp, &cmd, diag);
    CHECK(mem.pid.velocity_integral[2] < -0.5, "without anti-windup it winds (%g)",
          (double)mem.pid.velocity_integral[2]);

    sp = hold(far, 0);
    c.pid.anti_windup = 1;
    qs_controller_reset(&mem);
    for (tick = 0; tick < 100; ++tick)
        qs_controller_update(&c, &mem, 0, QS_R(1e-3), &m, &sp, &cmd, diag);
    CHECK(mem.pid.velocity_integral[0] <= 0, "tracking anti-windup: no wind-up toward +x (%g)",
          (double)mem.pid.velocity_integral[0]);
    c.pid.anti_windup = 0;
    qs_controller_reset(&mem);
    for (tick = 0; tick < 100; ++tick)
        qs_controller_update(&c, &mem, 0, QS_R(1e-3), &m, &sp, &cmd, diag);
    CHECK_CLOSE(mem.pid.velocity_integral[0],
                100 * 1e-3 * (double)c.pid.velocity_i[0] * 40 * (double)c.pid.position_p[0],
                1e-3, "without: the integral of the raw error");
}

/* A small error on each axis moves the command the right way: x and y tilt toward the error
 * (paper theta < 0 toward +x, phi > 0 toward +y), z raises the thrust, yaw gives +M_z. */
static void test_directions(void)
{
    const double p[3] = {0, 0, 1}, eta[3] = {0, 0, 0};
    qs_controller_params c = crazyflie();
    qs_controller_memory mem;
    qs_measurement m = at_rest(p, eta);
    qs_command cmd;
    qs_real diag[12];
    int axis;
    for (axis = 0; axis < 4; ++axis) {
        double target[3] = {0, 0, 1};
        qs_setpoint sp;
        if (axis < 3)
            target[axis] += 0.1;
        sp = hold(target, axis == 3 ? 0.1 : 0);
        qs_controller_reset(&mem);
        qs_controller_update(&c, &mem, 0, QS_R(1e-3), &m, &sp, &cmd, diag);
        if (axis == 0)
            CHECK(diag[QS_DIAG_THETA_D] < 0, "+x: pitch forward");
        if (axis == 1)
            CHECK(diag[QS_DIAG_PHI_D] > 0, "+y: roll left");
        if (axis == 2)
            CHECK(cmd.thrust > 0.03 * 9.81, "+z: more thrust");
        if (axis == 3)
            CHECK(cmd.torque[2] > 0, "+yaw: positive yaw moment");
    }
}

int main(void)
{
    test_hover_equilibrium();
    test_tilt_limit();
    test_vertical_priority();
    test_rates();
    test_anti_windup();
    test_directions();
    return check_summary();
}
