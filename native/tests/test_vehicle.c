/* test_vehicle.c - unit tests of the rigid-body plant (rigid_body.c), the attitude kinematics
 * (attitude.c), the mixer (mixer.c) and the SE(3) controller (se3.c), against exact properties:
 * equilibria, conservation laws, finite differences, hand-computed allocations and the stated
 * saturation rule; and rigid-body SE(3) flights in the lane kernels (quadrotors and hexacopters in
 * one batch, exits included) at every ISA level, bit for bit those of qs_simulate. Built strict,
 * sanitized and in single precision by the Makefile; the tolerances are multiples of QS_EPSILON
 * (the spacing of qs_real at 1), so each build is held to its own precision. The cross-check against RotorPy itself is tests/test_vehicle_rotorpy.py. */
#include <string.h>

#include "quadsmc.h"
#include "check.h"

#define EPS ((double)QS_EPSILON)
#define PI 3.14159265358979323846

/* --- small helpers of the tests (double, whatever qs_real is) --- */

typedef struct {
    unsigned long long s;
} rng;

static double uniform(rng *r, double lo, double hi)
{
    r->s ^= r->s << 13;
    r->s ^= r->s >> 7;
    r->s ^= r->s << 17;
    return lo + (hi - lo) * (double)(r->s >> 11) / 9007199254740992.0;
}

static double max_abs_diff(const qs_real *a, const qs_real *b, int n)
{
    double m = 0;
    int i;
    for (i = 0; i < n; ++i)
        if (fabs((double)a[i] - (double)b[i]) > m)
            m = fabs((double)a[i] - (double)b[i]);
    return m;
}

static double norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* a quad-X of arm d, rotors 1..4 at 45, -45, -135, 135 degrees, directions (1, -1, 1, -1): RotorPy's
 * crazyflie and hummingbird layout */
static qs_rotor_layout quad_x(double d)
{
    qs_rotor_layout l;
    const double s = d * 0.70710678118;
    const double x[4] = {s, s, -s, -s}, y[4] = {s, -s, -s, s}, dir[4] = {1, -1, 1, -1};
    int i;
    memset(&l, 0, sizeof l);
    l.n_rotors = 4;
    for (i = 0; i < 4; ++i) {
        l.position[i][0] = (qs_real)x[i];
        l.position[i][1] = (qs_real)y[i];
        l.direction[i] = (qs_real)dir[i];
    }
    return l;
}

/* a quad-+ of arm d: front, left, back, right */
static qs_rotor_layout quad_plus(double d)
{
    qs_rotor_layout l;
    const double x[4] = {d, 0, -d, 0}, y[4] = {0, d, 0, -d}, dir[4] = {1, -1, 1, -1};
    int i;
    memset(&l, 0, sizeof l);
    l.n_rotors = 4;
    for (i = 0; i < 4; ++i) {
        l.position[i][0] = (qs_real)x[i];
        l.position[i][1] = (qs_real)y[i];
        l.direction[i] = (qs_real)dir[i];
    }
    return l;
}

/* a hexa of arm d, rotors every 60 degrees from 30, alternating directions */
static qs_rotor_layout hexa(double d)
{
    qs_rotor_layout l;
    int i;
    memset(&l, 0, sizeof l);
    l.n_rotors = 6;
    for (i = 0; i < 6; ++i) {
        const double a = PI / 6 + i * PI / 3;
        l.position[i][0] = (qs_real)(d * cos(a));
        l.position[i][1] = (qs_real)(d * sin(a));
        l.direction[i] = (qs_real)(i % 2 ? -1 : 1);
    }
    return l;
}

enum vehicle_kind { CRAZYFLIE, HUMMINGBIRD, EVERY_TERM, HEXA };

/* RotorPy 3.0.0's crazyflie and hummingbird; EVERY_TERM is the hummingbird with every
 * aerodynamic coefficient non-zero, products of inertia and rotors off the x-y plane; HEXA a
 * hexarotor of hummingbird-like rotors. */
static qs_rigid_body_params vehicle(int kind)
{
    qs_rigid_body_params p;
    memset(&p, 0, sizeof p);
    p.g = QS_R(9.81);
    p.aero = 1;
    if (kind == CRAZYFLIE) {
        p.mass = QS_R(0.03);
        p.inertia[0] = QS_R(1.43e-5);
        p.inertia[4] = QS_R(1.43e-5);
        p.inertia[8] = QS_R(2.89e-5);
        p.rotors = quad_x(0.043);
        p.k_eta = QS_R(2.3e-08);
        p.k_m = QS_R(7.8e-10);
        p.k_d = QS_R(10.2506e-07);
        p.k_z = QS_R(7.553e-07);
        p.tau_m = QS_R(0.072);
        p.rotor_speed_max = 2500;
    } else {
        p.mass = QS_R(0.5);
        p.inertia[0] = QS_R(3.65e-3);
        p.inertia[4] = QS_R(3.68e-3);
        p.inertia[8] = QS_R(7.03e-3);
        p.rotors = kind == HEXA ? hexa(0.17) : quad_x(0.17);
        p.k_eta = QS_R(5.57e-06);
        p.k_m = QS_R(1.36e-07);
        p.k_d = QS_R(1.19e-04);
        p.k_z = QS_R(2.32e-04);
        p.k_h = QS_R(3.39e-3);
        p.c_d[0] = p.c_d[1] = QS_R(0.5e-2);
        p.c_d[2] = QS_R(1e-2);
        p.tau_m = QS_R(0.005);
        p.rotor_speed_max = 1500;
    }
    if (kind == EVERY_TERM) {
        int i;
        p.k_flap = QS_R(2e-5);
        p.inertia[1] = p.inertia[3] = QS_R(1.1e-4);
        p.inertia[2] = p.inertia[6] = QS_R(-0.7e-4);
        p.inertia[5] = p.inertia[7] = QS_R(0.4e-4);
        for (i = 0; i < 4; ++i)
            p.rotors.position[i][2] = QS_R(0.02);
    }
    return p;
}

static void unit_quaternion(rng *r, qs_real q[4])
{
    double v[4], n = 0;
    int i;
    for (i = 0; i < 4; ++i) {
        v[i] = uniform(r, -1, 1);
        n += v[i] * v[i];
    }
    n = sqrt(n);
    for (i = 0; i < 4; ++i)
        q[i] = (qs_real)(v[i] / n);
}

/* one RK4 step of the rigid body under a constant command, then the quaternion renormalised (as
 * the loop and RotorPy do) */
static void rk4(const qs_rigid_body_params *p, qs_real *x, const qs_real cmd[8], double h,
                const qs_real wind[3])
{
    const int n = QS_RB_ROTOR + p->rotors.n_rotors;
    qs_real k1[QS_RB_MAX_STATE], k2[QS_RB_MAX_STATE], k3[QS_RB_MAX_STATE],
        k4[QS_RB_MAX_STATE], t[QS_RB_MAX_STATE];
    double norm = 0;
    int i;
    qs_rigid_body_derivative(p, x, cmd, wind, NULL, k1);
    for (i = 0; i < n; ++i)
        t[i] = (qs_real)(x[i] + 0.5 * h * k1[i]);
    qs_rigid_body_derivative(p, t, cmd, wind, NULL, k2);
    for (i = 0; i < n; ++i)
        t[i] = (qs_real)(x[i] + 0.5 * h * k2[i]);
    qs_rigid_body_derivative(p, t, cmd, wind, NULL, k3);
    for (i = 0; i < n; ++i)
        t[i] = (qs_real)(x[i] + h * k3[i]);
    qs_rigid_body_derivative(p, t, cmd, wind, NULL, k4);
    for (i = 0; i < n; ++i)
        x[i] = (qs_real)(x[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]));
    for (i = 0; i < 4; ++i)
        norm += (double)x[QS_RB_Q + i] * x[QS_RB_Q + i];
    norm = sqrt(norm);
    for (i = 0; i < 4; ++i)
        x[QS_RB_Q + i] = (qs_real)(x[QS_RB_Q + i] / norm);
}

/* --- the rigid body --- */

static void test_init(void)
{
    qs_rigid_body_params p = vehicle(EVERY_TERM);
    qs_real product[9];
    int i, j, k;
    CHECK(qs_rigid_body_init(&p) == 0, "RotorPy-like parameters are accepted");
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) {
            double s = 0;
            for (k = 0; k < 3; ++k)
                s += (double)p.inertia[i * 3 + k] * p.inertia_inverse[k * 3 + j];
            product[i * 3 + j] = (qs_real)s;
            CHECK_CLOSE(product[i * 3 + j], i == j, 64 * EPS, "J J^-1 = I");
        }
#define REJECT(field, value, what)                                                           \
    do {                                                                                     \
        qs_rigid_body_params bad = vehicle(HUMMINGBIRD);                                     \
        bad.field = value;                                                                   \
        CHECK(qs_rigid_body_init(&bad) == -1, "rejects %s", what);                           \
    } while (0)
    REJECT(mass, 0, "zero mass");
    REJECT(mass, (qs_real)NAN, "NaN mass");
    REJECT(k_eta, -1, "a negative k_eta");
    REJECT(k_m, 0, "zero k_m");
    REJECT(tau_m, 0, "zero tau_m");
    REJECT(k_d, -1, "a negative k_d");
    REJECT(c_d[2], (qs_real)INFINITY, "an infinite c_Dz");
    REJECT(rotor_speed_max, 0, "speed_max <= speed_min");
    REJECT(rotor_speed_min, -1, "a negative speed_min");
    REJECT(rotors.n_rotors, 3, "three rotors");
    REJECT(rotors.n_rotors, 9, "nine rotors");
    REJECT(rotors.direction[2], 0, "a rotor direction 0");
    REJECT(inertia[0], -1, "J not positive definite");
    REJECT(inertia[1], QS_R(1e-3), "J not symmetric");
    REJECT(aero, 2, "aero not 0 or 1");
#undef REJECT
    {
        qs_rigid_body_params bad = vehicle(HUMMINGBIRD);
        bad.rotors.direction[1] = bad.rotors.direction[3] = 1;
        CHECK(qs_rigid_body_init(&bad) == -1, "rejects rotors all spinning one way (no yaw)");
    }
    CHECK(qs_rigid_body_init(NULL) == -1, "rejects NULL");
}

/* Hover: at the hover speeds, at rest, in still air, the derivative is zero. The thrusts are
 * k_eta w_i^2 with w_i = sqrt(m g a_i / k_eta) rounded, so sum_i k_eta w_i^2 / m = g to a few
 * roundings of each of the n terms: |v_dot| <= 4 (n + 2) eps g. The moments are sums of terms of
 * size f_i |r_i| that cancel: |w_dot| <= 4 n eps f_i |r_i| / min(J_ii). */
static void test_hover(int kind)
{
    qs_rigid_body_params p = vehicle(kind);
    qs_real x[QS_RB_MAX_STATE], dx[QS_RB_MAX_STATE], speeds[8];
    const int n = p.rotors.n_rotors;
    double arm, moment_scale, jmin;
    int i, yaw;
    CHECK(qs_rigid_body_init(&p) == 0, "init");
    qs_rigid_body_hover_speeds(&p, speeds);
    for (i = 0; i < n; ++i)
        CHECK(fabs(speeds[i] / sqrt((double)p.mass * p.g / (n * (double)p.k_eta)) - 1) <= 8 * EPS,
              "hover speed %d = sqrt(m g / (n k_eta)) (%g)", i, (double)speeds[i]);
    for (i = n; i < 8; ++i)
        CHECK(speeds[i] == 0, "unused rotor entries are 0");
    arm = sqrt((double)p.rotors.position[0][0] * p.rotors.position[0][0]
               + (double)p.rotors.position[0][1] * p.rotors.position[0][1]);
    jmin = fmin(fmin(p.inertia[0], p.inertia[4]), p.inertia[8]);
    moment_scale = (double)p.mass * p.g / n * arm / jmin;
    for (yaw = 0; yaw < 3; ++yaw) {
        const double psi = yaw * 2.1;
        memset(x, 0, sizeof x);
        x[QS_RB_X + 2] = 5;
        x[QS_RB_Q + 2] = (qs_real)sin(psi / 2);
        x[QS_RB_Q + 3] = (qs_real)cos(psi / 2);
        for (i = 0; i < n; ++i)
            x[QS_RB_ROTOR + i] = speeds[i];
        qs_rigid_body_derivative(&p, x, speeds, NULL, NULL, dx);
        for (i = 0; i < 3; ++i) {
            CHECK(dx[QS_RB_X + i] == 0, "hover: x_dot = v = 0");
            CHECK(fabs(dx[QS_RB_V + i]) <= 4 * (n + 2) * EPS * p.g,
                  "hover (yaw %.1f): v_dot[%d] = %g", psi, i, (double)dx[QS_RB_V + i]);
            CHECK(fabs(dx[QS_RB_W + i]) <= 4 * n * EPS * moment_scale,
                  "hover (yaw %.1f): w_dot[%d] = %g (scale %g)", psi, i, (double)dx[QS_RB_W + i],
                  moment_scale);
        }
        for (i = 0; i < 4; ++i)
            CHECK(dx[QS_RB_Q + i] == 0, "hover: q_dot = 0");
        for (i = 0; i < n; ++i)
            CHECK(dx[QS_RB_ROTOR + i] == 0, "hover: rotor speeds steady");
    }
    /* and the accelerometer reads g up, the reaction to gravity */
    qs_rigid_body_specific_force(&p, x, NULL, NULL, speeds);
    CHECK(fabs(speeds[2] - p.g) <= 4 * (n + 2) * EPS * p.g && fabs(speeds[0]) <= EPS * p.g
              && fabs(speeds[1]) <= EPS * p.g,
          "hover: specific force (0, 0, g), got (%g, %g, %g)", (double)speeds[0],
          (double)speeds[1], (double)speeds[2]);
}

/* Free fall with the rotors stopped: v_dot = -g e_z and w_dot = 0, exactly, at any attitude;
 * with aero on (at zero airspeed) and off (at any velocity). */
static void test_free_fall(void)
{
    rng r = {12345};
    int trial;
    for (trial = 0; trial < 20; ++trial) {
        qs_rigid_body_params p = vehicle(trial % 2 ? EVERY_TERM : CRAZYFLIE);
        qs_real x[QS_RB_MAX_STATE], dx[QS_RB_MAX_STATE], cmd[8] = {0}, f[3];
        int i;
        p.aero = trial % 4 < 2;
        qs_rigid_body_init(&p);
        memset(x, 0, sizeof x);
        unit_quaternion(&r, x + QS_RB_Q);
        if (!p.aero)
            for (i = 0; i < 3; ++i)
                x[QS_RB_V + i] = (qs_real)uniform(&r, -10, 10);
        qs_rigid_body_derivative(&p, x, cmd, NULL, NULL, dx);
        CHECK(dx[QS_RB_V] == 0 && dx[QS_RB_V + 1] == 0 && dx[QS_RB_V + 2] == -p.g,
              "free fall (aero %d): v_dot = (%g, %g, %g)", p.aero, (double)dx[QS_RB_V],
              (double)dx[QS_RB_V + 1], (double)dx[QS_RB_V + 2]);
        CHECK(dx[QS_RB_W] == 0 && dx[QS_RB_W + 1] == 0 && dx[QS_RB_W + 2] == 0,
              "free fall: w_dot = 0");
        for (i = 0; i < 3; ++i)
            CHECK(dx[QS_RB_X + i] == x[QS_RB_V + i], "x_dot = v");
        qs_rigid_body_specific_force(&p, x, NULL, NULL, f);
        CHECK(f[0] == 0 && f[1] == 0 && f[2] == 0, "free fall: the accelerometer reads 0");
    }
}

/* A pure yaw moment: speeds w_h + delta dir_i (the yaw pattern). The roll and pitch moments
 * cancel and the rotation stays about z, with every aerodynamic term on; w_dot_z at rest is the
 * hand value 4 k_m ((w + delta)^2 - (w - delta)^2) / 2 / J_zz. */
static void test_pure_yaw(void)
{
    qs_rigid_body_params p = vehicle(HUMMINGBIRD);
    qs_real x[QS_RB_MAX_STATE], dx[QS_RB_MAX_STATE], cmd[8], hover[8];
    const double delta = 40;
    double expected, worst_tilt = 0, worst_rate = 0;
    int i, step;
    p.k_flap = QS_R(2e-5);
    CHECK(qs_rigid_body_init(&p) == 0, "init");
    qs_rigid_body_hover_speeds(&p, hover);
    memset(x, 0, sizeof x);
    x[QS_RB_Q + 3] = 1;
    for (i = 0; i < 4; ++i)
        x[QS_RB_ROTOR + i] = cmd[i] = (qs_real)(hover[i] + delta * p.rotors.direction[i]);
    qs_rigid_body_derivative(&p, x, cmd, NULL, NULL, dx);
    expected = 2 * (double)p.k_m
               * ((hover[0] + delta) * (hover[0] + delta) - (hover[0] - delta) * (hover[0] - delta))
               / p.inertia[8];
    CHECK(fabs(dx[QS_RB_W + 2] / expected - 1) <= 64 * EPS, "yaw acceleration %g vs %g",
          (double)dx[QS_RB_W + 2], expected);
    CHECK(fabs(dx[QS_RB_W]) <= 64 * EPS * expected && fabs(dx[QS_RB_W + 1]) <= 64 * EPS * expected,
          "no roll or pitch acceleration: %g %g", (double)dx[QS_RB_W], (double)dx[QS_RB_W + 1]);
    for (step = 0; step < 500; ++step) {
        double R[9];
        qs_real Rq[9];
        rk4(&p, x, cmd, 1e-3, NULL);
        qs_rotation_from_quaternion(x + QS_RB_Q, Rq);
        for (i = 0; i < 9; ++i)
            R[i] = Rq[i];
        worst_tilt = fmax(worst_tilt, fabs(R[6]) + fabs(R[7]) + fabs(R[2]) + fabs(R[5]));
        worst_rate = fmax(worst_rate, fabs(x[QS_RB_W]) + fabs(x[QS_RB_W + 1]));
    }
    CHECK(x[QS_RB_W + 2] > 1, "it spins up about z: w_z = %g rad/s after 0.5 s",
          (double)x[QS_RB_W + 2]);
    CHECK(worst_tilt <= 1e3 * EPS && worst_rate <= 1e3 * EPS,
          "it spins only about z: tilt %g, roll-pitch rate %g", worst_tilt, worst_rate);
}

/* L = R J w, the rotational energy, the total energy and the size of the energies exchanged
 * (kinetic plus |potential|), against which the total's drift is measured */
static void world_momentum(const qs_rigid_body_params *p, const qs_real *x, double L[3],
                           double *rotational, double *total, double *exchanged)
{
    qs_real R[9];
    double Jw[3], v2 = 0;
    int i, j;
    qs_rotation_from_quaternion(x + QS_RB_Q, R);
    *rotational = 0;
    for (i = 0; i < 3; ++i) {
        Jw[i] = 0;
        for (j = 0; j < 3; ++j)
            Jw[i] += (double)p->inertia[i * 3 + j] * x[QS_RB_W + j];
        *rotational += 0.5 * x[QS_RB_W + i] * Jw[i];
        v2 += (double)x[QS_RB_V + i] * x[QS_RB_V + i];
    }
    for (i = 0; i < 3; ++i)
        L[i] = R[i * 3] * Jw[0] + R[i * 3 + 1] * Jw[1] + R[i * 3 + 2] * Jw[2];
    *total = *rotational + 0.5 * p->mass * v2 + (double)p->mass * p->g * x[QS_RB_X + 2];
    *exchanged = *rotational + 0.5 * p->mass * v2 + fabs((double)p->mass * p->g * x[QS_RB_X + 2]);
}

/* Rotors off, no drag: the torque-free rigid body (a tumbling, non-principal J) keeps its
 * rotational kinetic energy and the world-frame angular momentum R J w; with gravity it keeps its
 * total energy too. RK4 at h = 1 ms over 2 s of a tumble at ~5 rad/s has a local error of order
 * (w h)^5 ~ 3e-12, so the drift is held to 1e-9 relative (in float, 2e3 steps of rounding: 1e-4);
 * the total energy's drift is relative to the energies it exchanges (a fall of 12 m). */
static void test_conservation(void)
{
    qs_rigid_body_params p = vehicle(EVERY_TERM);
    qs_real x[QS_RB_MAX_STATE], cmd[8] = {0};
    double L0[3], L[3], e0, e, E0, E, scale, dL = 0, de = 0, dE = 0, worst_norm = 0;
    const double tolerance = sizeof(qs_real) == sizeof(float) ? 1e-4 : 1e-9;
    int i, step;
    p.aero = 0;
    CHECK(qs_rigid_body_init(&p) == 0, "init");
    memset(x, 0, sizeof x);
    x[QS_RB_Q + 0] = QS_R(0.3);
    x[QS_RB_Q + 1] = QS_R(-0.5);
    x[QS_RB_Q + 2] = QS_R(0.1);
    x[QS_RB_Q + 3] = QS_R(0.8062257748298549);
    x[QS_RB_V + 0] = 3;
    x[QS_RB_V + 2] = 4;
    x[QS_RB_W + 0] = 4;
    x[QS_RB_W + 1] = -2;
    x[QS_RB_W + 2] = 3;
    world_momentum(&p, x, L0, &e0, &E0, &scale);
    for (step = 0; step < 2000; ++step) {
        double n2 = 0;
        rk4(&p, x, cmd, 1e-3, NULL);
        world_momentum(&p, x, L, &e, &E, &scale);
        for (i = 0; i < 3; ++i)
            dL = fmax(dL, fabs(L[i] - L0[i]) / norm3(L0));
        de = fmax(de, fabs(e - e0) / e0);
        dE = fmax(dE, fabs(E - E0) / scale);
        for (i = 0; i < 4; ++i)
            n2 += (double)x[QS_RB_Q + i] * x[QS_RB_Q + i];
        worst_norm = fmax(worst_norm, fabs(sqrt(n2) - 1));
    }
    CHECK(de <= tolerance, "rotational kinetic energy kept: drift %.3g", de);
    CHECK(dL <= tolerance, "world angular momentum R J w kept: drift %.3g", dL);
    CHECK(dE <= tolerance, "total energy kept under gravity: drift %.3g", dE);
    CHECK(worst_norm <= 4 * EPS, "unit quaternion after renormalisation: |q| - 1 = %.3g",
          worst_norm);
    CHECK(x[QS_RB_X + 2] < 0, "and it fell");
}

/* The measurement: R from q, the Euler angles of R, the Euler rates W^-1 w; and the Euler rates
 * match finite differences of the Euler angles along the quaternion's own motion q + t q_dot. */
static void test_measurement(void)
{
    rng r = {777};
    qs_rigid_body_params p = vehicle(EVERY_TERM);
    int trial;
    qs_rigid_body_init(&p);
    for (trial = 0; trial < 50; ++trial) {
        qs_real x[QS_RB_MAX_STATE], dx[QS_RB_MAX_STATE], cmd[8] = {0}, e_plus[3], e_minus[3],
            R[9], wind[3], gamma[6], f[3], Rtf[3];
        qs_measurement m;
        const double h = sizeof(qs_real) == sizeof(float) ? 1e-2 : 1e-6;
        double fd_error = 0, scale = 0;
        int i;
        memset(x, 0, sizeof x);
        memset(&m, 0, sizeof m);
        {
            const qs_real euler[3] = {(qs_real)uniform(&r, -1.2, 1.2),
                                      (qs_real)uniform(&r, -1.2, 1.2),
                                      (qs_real)uniform(&r, -3, 3)};
            qs_rotation_from_euler(euler, R);
            qs_quaternion_from_rotation(R, x + QS_RB_Q);
        }
        for (i = 0; i < 3; ++i) {
            x[QS_RB_X + i] = (qs_real)uniform(&r, -5, 5);
            x[QS_RB_V + i] = (qs_real)uniform(&r, -5, 5);
            x[QS_RB_W + i] = (qs_real)uniform(&r, -3, 3);
            wind[i] = (qs_real)uniform(&r, -4, 4);
            gamma[i] = (qs_real)uniform(&r, -1, 1);
            gamma[i + 3] = (qs_real)uniform(&r, -1, 1);
        }
        for (i = 0; i < 4; ++i)
            x[QS_RB_ROTOR + i] = cmd[i] = (qs_real)uniform(&r, 200, 1400);
        qs_rigid_body_measure(&p, x, &m);
        qs_rotation_from_quaternion(x + QS_RB_Q, R);
        CHECK(max_abs_diff(m.rotation, R, 9) == 0, "measured R is R(q)");
        CHECK(max_abs_diff(m.position, x + QS_RB_X, 3) == 0
                  && max_abs_diff(m.velocity, x + QS_RB_V, 3) == 0
                  && max_abs_diff(m.body_rate, x + QS_RB_W, 3) == 0,
              "position, velocity, body rate");
        qs_rigid_body_derivative(&p, x, cmd, wind, gamma, dx);
        {
            qs_real q[4];
            for (i = 0; i < 4; ++i)
                q[i] = (qs_real)(x[QS_RB_Q + i] + h * dx[QS_RB_Q + i]);
            qs_rotation_from_quaternion(q, R);
            qs_euler_from_rotation(R, e_plus);
            for (i = 0; i < 4; ++i)
                q[i] = (qs_real)(x[QS_RB_Q + i] - h * dx[QS_RB_Q + i]);
            qs_rotation_from_quaternion(q, R);
            qs_euler_from_rotation(R, e_minus);
        }
        for (i = 0; i < 3; ++i) {
            double d = e_plus[i] - e_minus[i];
            if (d > PI)
                d -= 2 * PI;
            if (d < -PI)
                d += 2 * PI;
            fd_error = fmax(fd_error, fabs(d / (2 * h) - m.euler_rate[i]));
            scale = fmax(scale, fabs(m.euler_rate[i]));
        }
        CHECK(fd_error <= (sizeof(qs_real) == sizeof(float) ? 1e-2 : 1e-7) * (1 + scale),
              "Euler rates = d/dt of the Euler angles along q_dot: error %.3g (scale %.3g)",
              fd_error, scale);
        /* the accelerometer: R^T (v_dot + g e_z) */
        qs_rigid_body_specific_force(&p, x, wind, gamma, f);
        {
            qs_real a[3] = {dx[QS_RB_V], dx[QS_RB_V + 1], (qs_real)(dx[QS_RB_V + 2] + p.g)};
            for (i = 0; i < 3; ++i)
                Rtf[i] = m.rotation[i] * a[0] + m.rotation[3 + i] * a[1]
                         + m.rotation[6 + i] * a[2];
        }
        CHECK(max_abs_diff(f, Rtf, 3) <= 64 * EPS * (p.g + 10),
              "specific force = R^T (v_dot + g e_z): %.3g", max_abs_diff(f, Rtf, 3));
    }
}

/* The paper's signs on the rigid body (eq. 1): a positive pitch accelerates toward -x, a positive
 * roll toward +y, at the hover thrust. */
static void test_paper_signs(void)
{
    qs_rigid_body_params p = vehicle(CRAZYFLIE);
    qs_real x[QS_RB_MAX_STATE], dx[QS_RB_MAX_STATE], hover[8], R[9];
    qs_real pitch[3] = {QS_R(0.2), 0, 0}, roll[3] = {0, QS_R(0.2), 0};
    int i;
    qs_rigid_body_init(&p);
    qs_rigid_body_hover_speeds(&p, hover);
    memset(x, 0, sizeof x);
    for (i = 0; i < 4; ++i)
        x[QS_RB_ROTOR + i] = hover[i];
    qs_rotation_from_euler(pitch, R);
    qs_quaternion_from_rotation(R, x + QS_RB_Q);
    qs_rigid_body_derivative(&p, x, hover, NULL, NULL, dx);
    CHECK_CLOSE(dx[QS_RB_V], -9.81 * sin(0.2), 64 * EPS * 10,
                "positive pitch: x_ddot = -u sin(theta) / m");
    qs_rotation_from_euler(roll, R);
    qs_quaternion_from_rotation(R, x + QS_RB_Q);
    qs_rigid_body_derivative(&p, x, hover, NULL, NULL, dx);
    CHECK_CLOSE(dx[QS_RB_V + 1], 9.81 * sin(0.2), 64 * EPS * 10,
                "positive roll: y_ddot = u cos(theta) sin(phi) / m");
}

/* The command clip of RotorPy's step(): commands beyond [min, max] act as the bounds. */
static void test_command_clip(void)
{
    qs_rigid_body_params p = vehicle(HUMMINGBIRD);
    qs_real x[QS_RB_MAX_STATE], dx[QS_RB_MAX_STATE];
    const qs_real cmd[8] = {-100, 3000, 700, 1500, 0, 0, 0, 0};
    p.rotor_speed_min = 100;
    qs_rigid_body_init(&p);
    memset(x, 0, sizeof x);
    x[QS_RB_Q + 3] = 1;
    x[QS_RB_ROTOR + 0] = x[QS_RB_ROTOR + 1] = x[QS_RB_ROTOR + 2] = x[QS_RB_ROTOR + 3] = 500;
    qs_rigid_body_derivative(&p, x, cmd, NULL, NULL, dx);
    CHECK_CLOSE(dx[QS_RB_ROTOR + 0], (100 - 500) / 0.005, 64 * EPS * 2e5,
                "a command below min acts as min");
    CHECK_CLOSE(dx[QS_RB_ROTOR + 1], (1500 - 500) / 0.005, 64 * EPS * 2e5,
                "a command above max acts as max");
    CHECK_CLOSE(dx[QS_RB_ROTOR + 2], (700 - 500) / 0.005, 64 * EPS * 2e5, "within: as is");
}

/* --- attitude kinematics --- */

/* the rotation built as the product Rz(psi) Rx(-phi) Ry(-theta), in double */
static void euler_product(const double e[3], double R[9])
{
    const double ct = cos(-e[0]), st = sin(-e[0]), cf = cos(-e[1]), sf = sin(-e[1]),
                 cp = cos(e[2]), sp = sin(e[2]);
    const double Rz[9] = {cp, -sp, 0, sp, cp, 0, 0, 0, 1};
    const double Rx[9] = {1, 0, 0, 0, cf, -sf, 0, sf, cf};
    const double Ry[9] = {ct, 0, st, 0, 1, 0, -st, 0, ct};
    double A[9];
    int i, j, k;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) {
            A[i * 3 + j] = 0;
            for (k = 0; k < 3; ++k)
                A[i * 3 + j] += Rx[i * 3 + k] * Ry[k * 3 + j];
        }
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) {
            R[i * 3 + j] = 0;
            for (k = 0; k < 3; ++k)
                R[i * 3 + j] += Rz[i * 3 + k] * A[k * 3 + j];
        }
}

static void test_euler_conversions(void)
{
    rng r = {99};
    double worst_R = 0, worst_euler = 0, worst_q = 0, worst_rate = 0, worst_W = 0;
    int trial, i;
    for (trial = 0; trial < 500; ++trial) {
        const double e[3] = {uniform(&r, -1.5, 1.5), uniform(&r, -1.5, 1.5), uniform(&r, -3.1, 3.1)};
        const qs_real eq[3] = {(qs_real)e[0], (qs_real)e[1], (qs_real)e[2]};
        double oracle[9];
        qs_real R[9], back[3], q[4], Rq[9], w[3], rate[3], rate_back[3];
        euler_product(e, oracle);
        qs_rotation_from_euler(eq, R);
        for (i = 0; i < 9; ++i)
            worst_R = fmax(worst_R, fabs(R[i] - oracle[i]));
        qs_euler_from_rotation(R, back);
        for (i = 0; i < 3; ++i)
            worst_euler = fmax(worst_euler, fabs(back[i] - e[i]) * cos(e[1]));
        /* R -> q -> R */
        qs_quaternion_from_rotation(R, q);
        CHECK(fabs(sqrt((double)q[0] * q[0] + (double)q[1] * q[1] + (double)q[2] * q[2]
                        + (double)q[3] * q[3]) - 1) <= 4 * EPS, "unit quaternion from R");
        qs_rotation_from_quaternion(q, Rq);
        worst_q = fmax(worst_q, max_abs_diff(R, Rq, 9));
        /* body rate <-> Euler rate */
        for (i = 0; i < 3; ++i)
            rate[i] = (qs_real)uniform(&r, -3, 3);
        qs_body_rate_from_euler_rate(eq, rate, w);
        qs_euler_rate_from_body_rate(eq, w, rate_back);
        worst_rate = fmax(worst_rate, max_abs_diff(rate, rate_back, 3) * cos(e[1]));
        /* W against the rotation itself: [w]x = R^T R_dot, R_dot by central differences of R
         * along eta + t eta_dot (double oracle, so only the double build is held tightly) */
        {
            const double h = 1e-6;
            double ep[3], em[3], Rp[9], Rm[9], Rdot[9], Omega[9];
            int j, k;
            for (i = 0; i < 3; ++i) {
                ep[i] = e[i] + h * rate[i];
                em[i] = e[i] - h * rate[i];
            }
            euler_product(ep, Rp);
            euler_product(em, Rm);
            for (i = 0; i < 9; ++i)
                Rdot[i] = (Rp[i] - Rm[i]) / (2 * h);
            for (i = 0; i < 3; ++i)
                for (j = 0; j < 3; ++j) {
                    Omega[i * 3 + j] = 0;
                    for (k = 0; k < 3; ++k)
                        Omega[i * 3 + j] += oracle[k * 3 + i] * Rdot[k * 3 + j];
                }
            worst_W = fmax(worst_W, fabs(Omega[7] - w[0]));
            worst_W = fmax(worst_W, fabs(Omega[2] - w[1]));
            worst_W = fmax(worst_W, fabs(Omega[3] - w[2]));
        }
    }
    CHECK(worst_R <= 8 * EPS, "R(eta) = Rz(psi) Rx(-phi) Ry(-theta): %.3g", worst_R);
    CHECK(worst_euler <= 64 * EPS, "eta -> R -> eta: %.3g", worst_euler);
    CHECK(worst_q <= 16 * EPS, "R -> q -> R: %.3g", worst_q);
    CHECK(worst_rate <= 64 * EPS * 10, "eta_dot -> w -> eta_dot: %.3g", worst_rate);
    CHECK(worst_W <= fmax(1e-8, 64 * EPS * 10), "w = W eta_dot matches R^T R_dot: %.3g", worst_W);
    /* R -> eta -> R for random rotations (|phi| <= pi/2 always), near the singularity too */
    {
        double worst = 0;
        for (trial = 0; trial < 500; ++trial) {
            qs_real q[4], R[9], e[3], back[9];
            unit_quaternion(&r, q);
            qs_rotation_from_quaternion(q, R);
            qs_euler_from_rotation(R, e);
            qs_rotation_from_euler(e, back);
            worst = fmax(worst, max_abs_diff(R, back, 9));
        }
        CHECK(worst <= 512 * EPS, "R -> eta -> R: %.3g", worst);
    }
    /* SciPy's conventions at known values: q = (0, 0, sin(a/2), cos(a/2)) is a yaw of a */
    {
        const qs_real q[4] = {0, 0, (qs_real)sin(0.35), (qs_real)cos(0.35)};
        qs_real R[9], e[3];
        qs_rotation_from_quaternion(q, R);
        qs_euler_from_rotation(R, e);
        CHECK_CLOSE(e[2], 0.7, 16 * EPS, "a quaternion about z is a yaw");
        CHECK_CLOSE(R[3], sin(0.7), 16 * EPS, "R10 = sin(yaw)");
    }
}

/* d/dt (W(eta(t)) eta_dot(t)) = W eta_ddot + W_dot eta_dot along eta(t) = e0 + a t + b t^2 + c t^3,
 * by central differences: qs_moment_from_euler_accel with J = I gives exactly the right side (the
 * gyroscopic term w x w is 0); with a general J it gives J d/dt(w) + w x J w. */
static void test_euler_accel(void)
{
    rng r = {4242};
    const double h = sizeof(qs_real) == sizeof(float) ? 3e-3 : 1e-5;
    const double tolerance = sizeof(qs_real) == sizeof(float) ? 2e-3 : 1e-8;
    const qs_real identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const qs_real J[9] = {QS_R(3.65e-3), QS_R(1.1e-4), QS_R(-0.7e-4), QS_R(1.1e-4), QS_R(3.68e-3),
                          QS_R(0.4e-4), QS_R(-0.7e-4), QS_R(0.4e-4), QS_R(7.03e-3)};
    double worst = 0, worst_J = 0, worst_trip = 0;
    int trial, i, k;
    for (trial = 0; trial < 200; ++trial) {
        double e0[3], a[3], b[3], c[3];
        qs_measurement m;
        qs_real w_plus[3], w_minus[3], M[3], MJ[3], eta_ddot[3], back[3], Jw[3];
        double dw[3], moment_J[3];
        memset(&m, 0, sizeof m);
        for (i = 0; i < 3; ++i) {
            e0[i] = uniform(&r, -1.2, 1.2);
            a[i] = uniform(&r, -3, 3);
            b[i] = uniform(&r, -5, 5);
            c[i] = uniform(&r, -5, 5);
        }
        for (k = -1; k <= 1; k += 2) {
            const double t = k * h;
            qs_real e[3], rate[3];
            for (i = 0; i < 3; ++i) {
                e[i] = (qs_real)(e0[i] + a[i] * t + b[i] * t * t + c[i] * t * t * t);
                rate[i] = (qs_real)(a[i] + 2 * b[i] * t + 3 * c[i] * t * t);
            }
            qs_body_rate_from_euler_rate(e, rate, k < 0 ? w_minus : w_plus);
        }
        for (i = 0; i < 3; ++i) {
            m.euler[i] = (qs_real)e0[i];
            m.euler_rate[i] = (qs_real)a[i];
            eta_ddot[i] = (qs_real)(2 * b[i]);
            dw[i] = ((double)w_plus[i] - w_minus[i]) / (2 * h);
        }
        qs_body_rate_from_euler_rate(m.euler, m.euler_rate, m.body_rate);
        qs_moment_from_euler_accel(identity, &m, eta_ddot, M);
        for (i = 0; i < 3; ++i)
            worst = fmax(worst, fabs(M[i] - dw[i]) / (1 + fabs(dw[i])));
        /* with J: J dw + w x J w */
        for (i = 0; i < 3; ++i)
            Jw[i] = J[i * 3] * m.body_rate[0] + J[i * 3 + 1] * m.body_rate[1]
                    + J[i * 3 + 2] * m.body_rate[2];
        for (i = 0; i < 3; ++i)
            moment_J[i] = J[i * 3] * dw[0] + J[i * 3 + 1] * dw[1] + J[i * 3 + 2] * dw[2];
        moment_J[0] += (double)m.body_rate[1] * Jw[2] - (double)m.body_rate[2] * Jw[1];
        moment_J[1] += (double)m.body_rate[2] * Jw[0] - (double)m.body_rate[0] * Jw[2];
        moment_J[2] += (double)m.body_rate[0] * Jw[1] - (double)m.body_rate[1] * Jw[0];
        qs_moment_from_euler_accel(J, &m, eta_ddot, MJ);
        for (i = 0; i < 3; ++i)
            worst_J = fmax(worst_J, fabs(MJ[i] - moment_J[i]) / (7.03e-3 * (1 + fabs(dw[i]))));
        /* and the inverse */
        qs_euler_accel_from_moment(J, &m, MJ, back);
        worst_trip = fmax(worst_trip, max_abs_diff(back, eta_ddot, 3) / 10);
    }
    CHECK(worst <= tolerance, "W eta_ddot + W_dot eta_dot = d/dt (W eta_dot): %.3g", worst);
    CHECK(worst_J <= tolerance, "M = J w_dot + w x J w against the finite difference: %.3g",
          worst_J);
    CHECK(worst_trip <= 1e4 * EPS, "eta_ddot -> M -> eta_ddot: %.3g", worst_trip);
    {
        const qs_real singular[9] = {0};
        qs_measurement m;
        qs_real M[3] = {1, 2, 3}, out[3];
        memset(&m, 0, sizeof m);
        qs_euler_accel_from_moment(singular, &m, M, out);
        CHECK(isnan(out[0]) && isnan(out[1]) && isnan(out[2]),
              "a singular J gives NaN, not a guess");
    }
}

/* --- the mixer --- */

static int mixer_of(qs_mixer *mx, const qs_rotor_layout *l, double smin, double smax, int rule)
{
    return qs_mixer_init(mx, l, QS_R(5.57e-06), QS_R(1.36e-07), (qs_real)smin, (qs_real)smax,
                         rule);
}

/* (T, M) = A f, with f = k_eta w^2, in double */
static void wrench_of(const qs_mixer *mx, const qs_real w[8], double out[4])
{
    int r, i;
    for (r = 0; r < 4; ++r) {
        out[r] = 0;
        for (i = 0; i < mx->n_rotors; ++i)
            out[r] += (double)mx->allocation[r][i] * mx->k_eta * w[i] * w[i];
    }
}

static void test_mixer_unsaturated(void)
{
    const qs_rotor_layout layouts[3] = {quad_x(0.17), quad_plus(0.17), hexa(0.17)};
    const char *names[3] = {"quad-X", "quad-+", "hexa"};
    rng r = {31337};
    int l, rule, trial;
    for (l = 0; l < 3; ++l)
        for (rule = 0; rule < 2; ++rule) {
            qs_mixer mx;
            double worst = 0, hover;
            int i, j, k, any_saturated = 0;
            CHECK(mixer_of(&mx, &layouts[l], 0, 1500, rule) == 0, "%s mixer", names[l]);
            /* A has the stated columns, and A A^+ = I */
            for (i = 0; i < layouts[l].n_rotors; ++i) {
                CHECK(mx.allocation[0][i] == 1 && mx.allocation[1][i] == layouts[l].position[i][1]
                          && mx.allocation[2][i] == -layouts[l].position[i][0]
                          && mx.allocation[3][i]
                                 == layouts[l].direction[i] * (QS_R(1.36e-07) / QS_R(5.57e-06)),
                      "%s column %d = (1, y, -x, dir k_m / k_eta)", names[l], i);
            }
            for (j = 0; j < 4; ++j)
                for (k = 0; k < 4; ++k) {
                    double s = 0;
                    for (i = 0; i < layouts[l].n_rotors; ++i)
                        s += (double)mx.allocation[j][i] * mx.inverse[i][k];
                    CHECK(fabs(s - (j == k)) <= 64 * EPS * (j == k ? 1 : 10),
                          "%s A A^+ [%d][%d] = %.3g", names[l], j, k, s);
                }
            hover = 0.5 * 9.81;
            for (trial = 0; trial < 200; ++trial) {
                const double T = hover * uniform(&r, 0.5, 1.5);
                const qs_real M[3] = {(qs_real)uniform(&r, -0.05, 0.05),
                                      (qs_real)uniform(&r, -0.05, 0.05),
                                      (qs_real)uniform(&r, -0.01, 0.01)};
                qs_real w[8];
                double back[4];
                any_saturated |= qs_mixer_allocate(&mx, (qs_real)T, M, w);
                wrench_of(&mx, w, back);
                worst = fmax(worst, fabs(back[0] - T) / T);
                for (i = 0; i < 3; ++i)
                    worst = fmax(worst, fabs(back[i + 1] - M[i]) / T);
            }
            CHECK(!any_saturated, "%s (%s): commands within reach are not saturated", names[l],
                  rule ? "clip" : "prioritized");
            CHECK(worst <= 64 * EPS, "%s (%s): A f = (T, M), relative %.3g", names[l],
                  rule ? "clip" : "prioritized", worst);
        }
}

/* The quad-X of half-diagonal s has orthogonal rows, A A^T = diag(4, 4 s^2, 4 s^2, 4 k^2), so
 * f_i = T / 4 + y_i M_x / (4 s^2) - x_i M_y / (4 s^2) + dir_i M_z / (4 k), k = k_m / k_eta. */
static void hand_thrusts(const qs_rotor_layout *l, double T, const double M[3], double f[4])
{
    const double k = 1.36e-07 / 5.57e-06;
    const double s2 = (double)l->position[0][0] * l->position[0][0];
    int i;
    for (i = 0; i < 4; ++i)
        f[i] = T / 4 + l->position[i][1] * M[0] / (4 * s2) - l->position[i][0] * M[1] / (4 * s2)
               + l->direction[i] * M[2] / (4 * k);
}

static void test_mixer_clip(void)
{
    const qs_rotor_layout l = quad_x(0.17);
    const double k_eta = 5.57e-06, smin = 100, smax = 1000;
    const double M[3] = {1.0, -0.4, 0.1};
    qs_mixer mx;
    qs_real w[8], Mq[3] = {(qs_real)M[0], (qs_real)M[1], (qs_real)M[2]};
    double f[4], worst = 0;
    int i, saturated, clipped = 0;
    CHECK(mixer_of(&mx, &l, smin, smax, QS_SATURATION_CLIP) == 0, "clip mixer");
    saturated = qs_mixer_allocate(&mx, 8, Mq, w);
    hand_thrusts(&l, 8, M, f);
    for (i = 0; i < 4; ++i) {
        double e = (f[i] > 0 ? 1 : -1) * sqrt(fabs(f[i]) / k_eta);
        if (e < smin || e > smax)
            ++clipped;
        e = e < smin ? smin : (e > smax ? smax : e);
        worst = fmax(worst, fabs(w[i] - e) / smax);
    }
    CHECK(clipped >= 2, "the case clips (%d rotors)", clipped);
    CHECK(saturated == 1, "clipped commands are reported saturated");
    CHECK(worst <= 16 * EPS, "clip = sgn(f) sqrt(|f| / k_eta) clipped, by hand: %.3g", worst);
    for (i = 4; i < 8; ++i)
        CHECK(w[i] == 0, "unused entries are 0");
}

/* the thrust, moment and rotor extremes of an allocation */
typedef struct {
    double T, M[3], f_lo, f_hi, f[8];
    int in_bounds;   /* every speed in [speed_min, speed_max] */
} mixed;

static mixed mix(const qs_mixer *mx, double T, const double M[3], int *saturated)
{
    qs_real w[8], Mq[3] = {(qs_real)M[0], (qs_real)M[1], (qs_real)M[2]};
    double back[4];
    mixed out;
    int i;
    *saturated = qs_mixer_allocate(mx, (qs_real)T, Mq, w);
    wrench_of(mx, w, back);
    out.T = back[0];
    for (i = 0; i < 3; ++i)
        out.M[i] = back[i + 1];
    out.f_lo = 1e300;
    out.f_hi = -1e300;
    out.in_bounds = 1;
    for (i = 0; i < mx->n_rotors; ++i) {
        const double f = (double)mx->k_eta * w[i] * w[i];
        out.f[i] = f;
        out.f_lo = fmin(out.f_lo, f);
        out.f_hi = fmax(out.f_hi, f);
        out.in_bounds = out.in_bounds && w[i] >= mx->speed_min && w[i] <= mx->speed_max;
    }
    return out;
}

static void test_mixer_prioritized(void)
{
    const qs_rotor_layout l = quad_x(0.17);
    const double k_eta = 5.57e-06, smin = 100, smax = 1000;
    const double f_min = k_eta * smin * smin, f_max = k_eta * smax * smax;
    const double tol = 256 * EPS;   /* relative to f_max: the sqrt and square of each rotor */
    qs_mixer mx;
    double f[4], lambda, delta, scale, lo, hi;
    int i, saturated;
    mixed out;
    CHECK(mixer_of(&mx, &l, smin, smax, QS_SATURATION_PRIORITIZED) == 0, "prioritized mixer");
    {   /* 1. yaw given up: T, roll and pitch fit, the yaw does not */
        const double T = 10, M[3] = {0.1, -0.05, 0.3}, noyaw[3] = {M[0], M[1], 0};
        double frp[4], fy[4];
        hand_thrusts(&l, T, noyaw, frp);
        hand_thrusts(&l, 0, (const double[3]){0, 0, M[2]}, fy);
        lambda = 1;
        for (i = 0; i < 4; ++i)
            lambda = fmin(lambda, fy[i] > 0 ? (f_max - frp[i]) / fy[i] : (f_min - frp[i]) / fy[i]);
        out = mix(&mx, T, M, &saturated);
        CHECK(out.in_bounds, "case 1 speeds within bounds");
        CHECK(lambda > 0 && lambda < 1, "case 1 saturates only in yaw (lambda %g)", lambda);
        CHECK(saturated, "case 1 reported saturated");
        CHECK(fabs(out.T - T) <= tol * f_max && fabs(out.M[0] - M[0]) <= tol * f_max
                  && fabs(out.M[1] - M[1]) <= tol * f_max,
              "case 1 keeps thrust, roll and pitch: %g %g %g", out.T, out.M[0], out.M[1]);
        CHECK(fabs(out.M[2] - lambda * M[2]) <= tol * f_max,
              "case 1 keeps the largest yaw fraction %g: M_z %g vs %g", lambda, out.M[2],
              lambda * M[2]);
        CHECK(fabs(out.f_hi - f_max) <= tol * f_max || fabs(out.f_lo - f_min) <= tol * f_max,
              "case 1: a rotor sits at a bound");
    }
    {   /* 2a. thrust lowered: roll and pitch fit the range, but not at this thrust */
        const double T = 20, M[3] = {0.3, 0.1, 0.05};
        double frp[4], fy[4];
        hand_thrusts(&l, T, (const double[3]){M[0], M[1], 0}, frp);
        hi = -1e300;
        for (i = 0; i < 4; ++i)
            hi = fmax(hi, frp[i]);
        delta = 4 * (f_max - hi);   /* a_T = 1/4: the least shift down */
        CHECK(hi > f_max && delta < 0, "case 2a needs the thrust lowered (%g)", delta);
        for (i = 0; i < 4; ++i)
            frp[i] += delta / 4;
        hand_thrusts(&l, 0, (const double[3]){0, 0, M[2]}, fy);
        lambda = 1;
        for (i = 0; i < 4; ++i)
            if (fy[i] != 0)
                lambda = fmin(lambda,
                              fy[i] > 0 ? (f_max - frp[i]) / fy[i] : (f_min - frp[i]) / fy[i]);
        lambda = fmax(lambda, 0);
        out = mix(&mx, T, M, &saturated);
        CHECK(saturated && out.in_bounds, "case 2a reported saturated, speeds within bounds");
        CHECK(fabs(out.M[0] - M[0]) <= tol * f_max && fabs(out.M[1] - M[1]) <= tol * f_max,
              "case 2a keeps roll and pitch exactly: %g %g", out.M[0], out.M[1]);
        CHECK(fabs(out.T - (T + delta)) <= tol * f_max,
              "case 2a lowers the thrust by the least amount: %g vs %g", out.T, T + delta);
        CHECK(fabs(out.M[2] - lambda * M[2]) <= tol * f_max,
              "case 2a: yaw gets what fits after (lambda %g): %g vs %g", lambda, out.M[2],
              lambda * M[2]);
    }
    {   /* 2b. thrust raised: at low thrust a rotor would go below its minimum */
        const double T = 0.5, M[3] = {-0.1, 0.05, 0};
        double frp[4];
        hand_thrusts(&l, T, M, frp);
        lo = 1e300;
        for (i = 0; i < 4; ++i)
            lo = fmin(lo, frp[i]);
        delta = 4 * (f_min - lo);
        CHECK(lo < f_min && delta > 0, "case 2b needs the thrust raised (%g)", delta);
        out = mix(&mx, T, M, &saturated);
        CHECK(saturated && out.in_bounds, "case 2b reported saturated, speeds within bounds");
        CHECK(fabs(out.M[0] - M[0]) <= tol * f_max && fabs(out.M[1] - M[1]) <= tol * f_max,
              "case 2b keeps roll and pitch exactly: %g %g", out.M[0], out.M[1]);
        CHECK(fabs(out.T - (T + delta)) <= tol * f_max,
              "case 2b raises the thrust by the least amount: %g vs %g", out.T, T + delta);
    }
    {   /* 3. roll-pitch scaled: the moment alone spans more than f_max - f_min */
        const double T = 12, M[3] = {1.5, -0.8, 0.2};
        double frp[4];
        hand_thrusts(&l, 0, (const double[3]){M[0], M[1], 0}, frp);
        lo = 1e300;
        hi = -1e300;
        for (i = 0; i < 4; ++i) {
            lo = fmin(lo, frp[i]);
            hi = fmax(hi, frp[i]);
        }
        scale = (f_max - f_min) / (hi - lo);
        CHECK(scale < 1, "case 3 needs roll and pitch scaled (%g)", scale);
        out = mix(&mx, T, M, &saturated);
        CHECK(saturated && out.in_bounds, "case 3 reported saturated, speeds within bounds");
        CHECK(fabs(out.M[0] - scale * M[0]) <= tol * f_max
                  && fabs(out.M[1] - scale * M[1]) <= tol * f_max,
              "case 3 scales roll and pitch by the largest factor %g: %g %g vs %g %g", scale,
              out.M[0], out.M[1], scale * M[0], scale * M[1]);
        CHECK(fabs(out.f_lo - f_min) <= tol * f_max && fabs(out.f_hi - f_max) <= tol * f_max,
              "case 3 spans the whole range");
        /* the one thrust that fits: the rotors at f_min - s lo and f_max - s hi */
        CHECK(fabs(out.T - 4 * (f_min - scale * lo)) <= tol * f_max,
              "case 3 thrust %g vs %g", out.T, 4 * (f_min - scale * lo));
        CHECK(fabs(out.M[2]) <= tol * f_max, "case 3 has no room left for yaw: %g", out.M[2]);
    }
    {   /* the same rule on a hexa (the pseudo-inverse path): yaw given up, the rest kept */
        const qs_rotor_layout h6 = hexa(0.17);
        const double M[3] = {0.1, 0.05, 0.5};
        qs_mixer m6;
        CHECK(mixer_of(&m6, &h6, smin, smax, QS_SATURATION_PRIORITIZED) == 0, "hexa mixer");
        out = mix(&m6, 15, M, &saturated);
        CHECK(saturated && fabs(out.T - 15) <= tol * f_max
                  && fabs(out.M[0] - M[0]) <= tol * f_max && fabs(out.M[1] - M[1]) <= tol * f_max
                  && fabs(out.M[2]) < M[2] && out.M[2] * M[2] >= 0,
              "hexa: thrust, roll and pitch kept, yaw reduced (%g of %g)", out.M[2], M[2]);
        CHECK(fabs(out.f_hi - f_max) <= tol * f_max || fabs(out.f_lo - f_min) <= tol * f_max,
              "hexa: a rotor at a bound");
    }
    {   /* zero thrust with speed_min > 0 is lifted to the least thrust that fits */
        const double M[3] = {0, 0, 0};
        out = mix(&mx, 0, M, &saturated);
        CHECK(saturated && fabs(out.T - 4 * f_min) <= tol * f_max,
              "zero thrust lifted to 4 f_min: %g", out.T);
    }
    (void)hand_thrusts;
    (void)f;
}

/* The prioritized rule at random commands far beyond reach, on three layouts: speeds within
 * bounds; unsaturated means reproduced; saturated means roll and pitch scaled by one factor s in
 * [0, 1] (the direction kept), yaw by a lambda in [0, 1], and a rotor at a bound whenever
 * something was given up (nothing is given up that still fit). */
static void test_mixer_prioritized_random(void)
{
    const qs_rotor_layout layouts[3] = {quad_x(0.17), quad_plus(0.17), hexa(0.17)};
    rng r = {2718};
    int l, trial, bad = 0, saturated_count = 0;
    double worst = 0;
    for (l = 0; l < 3; ++l) {
        qs_mixer mx;
        const double smin = l == 1 ? 150 : 0, smax = 1200;
        const double k_eta = 5.57e-06, f_min = k_eta * smin * smin, f_max = k_eta * smax * smax;
        /* rounding of the wrench A f (entries of A up to 1, thrusts up to f_max), and of a rotor */
        const double tol = 1024 * EPS * f_max, tol_f = 64 * EPS * f_max;
        mixer_of(&mx, &layouts[l], smin, smax, QS_SATURATION_PRIORITIZED);
        for (trial = 0; trial < 20000; ++trial) {
            const double T = uniform(&r, -5, 40);
            const double M[3] = {uniform(&r, -1, 1) * uniform(&r, 0, 1),
                                 uniform(&r, -1, 1) * uniform(&r, 0, 1),
                                 uniform(&r, -1, 1) * uniform(&r, 0, 1)};
            const double m_rp = sqrt(M[0] * M[0] + M[1] * M[1]);
            int saturated, i, ok;
            const mixed out = mix(&mx, T, M, &saturated);
            /* s: the least-squares factor of (M_x, M_y); lambda: of M_z */
            const double s = (out.M[0] * M[0] + out.M[1] * M[1]) / (m_rp * m_rp);
            const double lambda = out.M[2] / M[2];
            double lo = 1e300, hi = -1e300;
            int final_at_bound, rpt_at_bound;
            saturated_count += saturated;
            if (!out.in_bounds && ++bad <= 5)
                printf("  layout %d T %g: a speed out of bounds\n", l, T);
            if (!saturated) {
                worst = fmax(worst, fabs(out.T - T) + fabs(out.M[0] - M[0])
                                        + fabs(out.M[1] - M[1]) + fabs(out.M[2] - M[2]));
                continue;
            }
            for (i = 0; i < mx.n_rotors; ++i) {   /* the roll-pitch-thrust part: f - lambda f_yaw */
                const double f = out.f[i] - out.M[2] * mx.inverse[i][3];
                lo = fmin(lo, f);
                hi = fmax(hi, f);
            }
            final_at_bound = out.f_lo <= f_min + tol_f || out.f_hi >= f_max - tol_f;
            rpt_at_bound = lo <= f_min + tol || hi >= f_max - tol;
            ok = fabs(out.M[0] - s * M[0]) <= tol && fabs(out.M[1] - s * M[1]) <= tol
                 && s * m_rp >= -tol && s * m_rp <= m_rp + tol   /* s in [0, 1], direction kept */
                 && out.M[2] * M[2] >= -tol * fabs(M[2])
                 && fabs(out.M[2]) <= fabs(M[2]) + tol;         /* lambda in [0, 1] */
            /* what was given up was given up against a bound */
            if ((1 - lambda) * fabs(M[2]) > tol)
                ok = ok && final_at_bound;
            if ((1 - s) * m_rp > tol || fabs(out.T - T) > tol)
                ok = ok && rpt_at_bound;
            ok = ok && (final_at_bound || rpt_at_bound);
            if (!ok && ++bad <= 5)
                printf("  layout %d T %g M %g %g %g: T' %.17g s %.17g lambda %.17g, rotors "
                       "%.17g..%.17g, rp-thrust part %.17g..%.17g\n", l, T, M[0], M[1], M[2],
                       out.T, s, lambda, out.f_lo, out.f_hi, lo, hi);
        }
    }
    CHECK(bad == 0, "prioritized rule at random commands: %d cases break it", bad);
    CHECK(saturated_count > 10000, "most random commands saturate (%d)", saturated_count);
    CHECK(worst <= 256 * EPS * 40, "unsaturated ones are reproduced: %.3g", worst);
}

static void test_mixer_rejects(void)
{
    qs_rotor_layout l = quad_x(0.17);
    qs_mixer mx;
    CHECK(mixer_of(&mx, &l, 0, 1500, 7) == -1, "an unknown saturation rule");
    CHECK(mixer_of(&mx, &l, 1500, 1500, 0) == -1, "speed_max = speed_min");
    CHECK(qs_mixer_init(&mx, &l, 0, QS_R(1e-7), 0, 1500, 0) == -1, "k_eta = 0");
    CHECK(qs_mixer_init(&mx, &l, QS_R(1e-6), 0, 0, 1500, 0) == -1, "k_m = 0");
    l.direction[1] = l.direction[3] = 1;
    CHECK(mixer_of(&mx, &l, 0, 1500, 0) == -1, "one spin direction: no yaw authority");
    l = quad_x(0.17);
    l.position[2][0] = l.position[0][0];
    l.position[2][1] = l.position[0][1];
    CHECK(mixer_of(&mx, &l, 0, 1500, 0) == -1, "two rotors at one place, same direction");
    {
        int i;
        l = hexa(0.17);
        for (i = 0; i < 6; ++i)
            l.position[i][1] = 0;
        CHECK(mixer_of(&mx, &l, 0, 1500, 0) == -1, "rotors on a line: no roll authority");
    }
    l = quad_x(0.17);
    l.n_rotors = 3;
    CHECK(mixer_of(&mx, &l, 0, 1500, 0) == -1, "three rotors");
}

/* --- SE(3) --- */

static void test_se3(void)
{
    qs_se3_params gains = {{QS_R(6.5), QS_R(6.5), 15}, {4, 4, 9}, 544, QS_R(46.64)};
    qs_vehicle_model model;
    qs_measurement m;
    qs_setpoint sp;
    qs_command c;
    const qs_real eq[3] = {0, 0, QS_R(0.4)};
    int i;
    memset(&model, 0, sizeof model);
    memset(&m, 0, sizeof m);
    memset(&sp, 0, sizeof sp);
    model.mass = QS_R(0.5);
    model.g = QS_R(9.81);
    model.inertia[0] = QS_R(3.65e-3);
    model.inertia[4] = QS_R(3.68e-3);
    model.inertia[8] = QS_R(7.03e-3);
    qs_rotation_from_euler(eq, m.rotation);
    for (i = 0; i < 3; ++i)
        m.position[i] = sp.position[i] = (qs_real)(i + 1);
    sp.yaw = QS_R(0.4);
    qs_se3_update(&gains, &model, &m, &sp, &c);
    CHECK(c.kind == QS_COMMAND_MOMENT, "SE(3) returns a moment");
    CHECK_CLOSE(c.thrust, 0.5 * 9.81, 16 * EPS * 5, "at the setpoint: thrust m g");
    CHECK(fabs(c.torque[0]) + fabs(c.torque[1]) + fabs(c.torque[2]) <= 64 * EPS,
          "at the setpoint: no moment");
    /* a rolled vehicle (positive paper roll phi: body y tipped down) gets a restoring M_x: the
     * body rotation is about -x, so the moment is about +x */
    {
        const qs_real rolled[3] = {0, QS_R(0.1), QS_R(0.4)};
        qs_rotation_from_euler(rolled, m.rotation);
        qs_se3_update(&gains, &model, &m, &sp, &c);
        CHECK(c.torque[0] > 0 && fabs(c.torque[1]) < 1e-3 * c.torque[0],
              "restoring roll moment: %g %g", (double)c.torque[0], (double)c.torque[1]);
    }
    /* F_des = 0: the feed-forward cancels gravity at zero error */
    qs_rotation_from_euler(eq, m.rotation);
    sp.acceleration[2] = -model.g;
    qs_se3_update(&gains, &model, &m, &sp, &c);
    CHECK(c.thrust == 0 && isfinite(c.torque[0]) && isfinite(c.torque[1])
              && isfinite(c.torque[2]),
          "F_des = 0: no NaN (thrust %g)", (double)c.thrust);
    CHECK(fabs(c.torque[0]) + fabs(c.torque[1]) + fabs(c.torque[2]) <= 64 * EPS,
          "F_des = 0: the current thrust axis is kept, at the wanted yaw no moment");
    /* b3_des parallel to c1: F_des along the heading (yaw 0, F_des = m a e_x) */
    sp.yaw = 0;
    sp.acceleration[0] = 3;
    qs_rotation_from_euler((const qs_real[3]){0, 0, 0}, m.rotation);
    qs_se3_update(&gains, &model, &m, &sp, &c);
    CHECK(isfinite(c.thrust) && isfinite(c.torque[0]) && isfinite(c.torque[1])
              && isfinite(c.torque[2]),
          "b3_des parallel to c1: no NaN");
    CHECK(c.torque[1] > 0 && fabs(c.torque[0]) <= 64 * EPS * fabs(c.torque[1]),
          "b3_des = e_x from level: the body z tips toward +x (M_y > 0: %g), no roll (%g)",
          (double)c.torque[1], (double)c.torque[0]);
}

/* --- rigid-body flights in the lane kernels (lanes/fly_lanes.h, docs/lanes.md) --- */

/* An SE(3) flight of a vehicle towards a set-point, its own mass, aerodynamics, start and
 * disturbances by `variant`; some, on coarser steps, leave the domain. */
static qs_scenario rigid_flight(int kind, int variant)
{
    const qs_se3_params gains = {{QS_R(6.5), QS_R(6.5), 15}, {4, 4, 9}, 544, QS_R(46.64)};
    qs_scenario sc;
    int i;
    memset(&sc, 0, sizeof sc);
    sc.plant_model = QS_PLANT_RIGID_BODY;
    sc.vehicle = vehicle(kind);
    sc.vehicle.mass *= 1 + QS_R(0.03) * (qs_real)(variant % 5);
    sc.vehicle.aero = variant % 3 != 0;
    CHECK(qs_rigid_body_init(&sc.vehicle) == 0, "flight %d: the vehicle is accepted", variant);
    sc.controller.kind = QS_CONTROLLER_SE3;
    sc.controller.se3 = gains;
    sc.controller.model.mass = vehicle(kind).mass;
    sc.controller.model.g = sc.vehicle.g;
    for (i = 0; i < 9; ++i)
        sc.controller.model.inertia[i] = sc.vehicle.inertia[i];
    CHECK(qs_mixer_init(&sc.controller.mixer, &sc.vehicle.rotors, sc.vehicle.k_eta,
                        sc.vehicle.k_m, sc.vehicle.rotor_speed_min, sc.vehicle.rotor_speed_max,
                        QS_SATURATION_CLIP) == 0, "flight %d: the mixer", variant);
    for (i = 0; i < 6; ++i) {
        sc.disturbance.amplitude[i] = QS_R(0.05) * (qs_real)(variant % 2);
        sc.disturbance.omega[i] = (qs_real)(5 + 3 * i);
    }
    sc.reference.kind = QS_REFERENCE_SETPOINT;
    sc.reference.position[0] = QS_R(0.2) * (qs_real)(variant % 4);
    sc.reference.position[2] = 1;
    sc.sim.state0[QS_Z] = QS_R(0.8);
    sc.sim.state0[QS_THETA] = QS_R(0.05) * (qs_real)(variant % 3);
    qs_rigid_body_hover_speeds(&sc.vehicle, sc.sim.rotor_speed0);
    sc.sim.duration = QS_R(0.6);
    sc.sim.control_rate_hz = 500;
    sc.sim.substeps = 2;
    if (variant % 7 == 6) {   /* steps of 20 ms at 80 rad/s: the quaternion drifts, an exit */
        sc.sim.state0[QS_PHI_DOT] = 80;
        sc.sim.control_rate_hz = 50;
        sc.sim.substeps = 1;
    }
    sc.seed = (uint64_t)variant;
    return sc;
}

/* Groups of W and tails, quadrotors and hexacopters mixed in one batch: every flight in lanes,
 * at every ISA level this build and processor have, each the bits of sim.c's own loop
 * (qs_simulate_ticks) alone. */
static void test_batch_in_lanes(void)
{
    enum { N = 21, PER_RUN = 601 / 3 + 1, EVERY = 3 };
    static qs_scenario sc[N];
    static qs_record want_records[N * PER_RUN], records[N * PER_RUN];
    static qs_run_summary want[N], got[N];
    int i, level, exits = 0;
    for (i = 0; i < N; ++i)
        sc[i] = rigid_flight(i % 4 == 3 ? HEXA : (i % 2 ? HUMMINGBIRD : CRAZYFLIE), i);
    CHECK(qs_record_count(&sc[0].sim, EVERY) == PER_RUN, "records per run");
    memset(want_records, 0, sizeof want_records);
    for (i = 0; i < N; ++i) {
        qs_simulate_ticks(&sc[i], want_records + i * PER_RUN, PER_RUN, EVERY, NULL, 0, &want[i]);
        exits += want[i].status != QS_OK;
    }
    CHECK(exits > 0 && exits < N, "some flights leave the domain (%d of %d)", exits, N);
    for (level = 0; level < QS_ISA_LEVELS; ++level) {
        size_t in_lanes = 0;
        if (!(qs_isa_available() >> level & 1))
            continue;
        memset(records, 0, sizeof records);
        memset(got, 0, sizeof got);   /* as want: the same padding */
        CHECK(qs_batch_run_isa(sc, N, 1, level, records, PER_RUN, EVERY, got, NULL, &in_lanes)
              == 0, "level %d: the batch runs", level);
        CHECK(in_lanes == N, "level %d: %zu of %d flights in lanes", level, in_lanes, N);
        CHECK(memcmp(got, want, sizeof want) == 0, "level %d: summaries of the single runs",
              level);
        CHECK(memcmp(records, want_records, sizeof records) == 0,
              "level %d: records of the single runs", level);
    }
}

int main(void)
{
    test_init();
    test_hover(CRAZYFLIE);
    test_hover(HUMMINGBIRD);
    test_hover(EVERY_TERM);
    test_hover(HEXA);
    test_free_fall();
    test_pure_yaw();
    test_conservation();
    test_measurement();
    test_paper_signs();
    test_command_clip();
    test_euler_conversions();
    test_euler_accel();
    test_mixer_unsaturated();
    test_mixer_clip();
    test_mixer_prioritized();
    test_mixer_prioritized_random();
    test_mixer_rejects();
    test_se3();
    test_batch_in_lanes();
    return check_summary();
}
