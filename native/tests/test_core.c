/* test_core.c - unit tests of the core's per-step functions and of the simulation loop.
 * Built with -std=c99 -Wall -Wextra -Werror -pedantic, run plain, under AddressSanitizer and
 * UndefinedBehaviorSanitizer, and once more in single precision (-DQS_USE_FLOAT). */
#include <string.h>

#include "quadsmc.h"
#include "../src/internal.h"
#include "check.h"

#ifdef QS_USE_FLOAT
#define TOL 1e-4
#else
#define TOL 1e-12
#endif

static qs_scenario paper(int kind)
{
    qs_scenario sc;
    const qs_real x0[12] = {1, 1, QS_R(0.1), QS_R(0.1), QS_R(0.1), QS_R(0.1),
                            QS_R(0.1), QS_R(0.1), QS_R(0.1), 0, 0, 0};
    const qs_real omega[6] = {40, 45, 30, 30, 35, 45};
    int i;
    memset(&sc, 0, sizeof sc);
    sc.plant.m = 1;
    sc.plant.g = QS_R(9.81);
    for (i = 0; i < 6; ++i) {
        sc.disturbance.amplitude[i] = 1;
        sc.disturbance.omega[i] = omega[i];
    }
    sc.controller.kind = kind;
    sc.controller.model.mass = sc.plant.m;
    sc.controller.model.g = sc.plant.g;
    sc.controller.model.inertia[0] = sc.controller.model.inertia[4] = sc.controller.model.inertia[8] = 1;
    sc.controller.altitude.k_z1 = sc.controller.altitude.k_z2 = 1;
    sc.controller.yaw.k_psi = sc.controller.yaw.beta_psi = 1;
    {
        qs_ftsmc_channel ch = {1, QS_R(0.35), QS_R(2.5), 1, 1, 1, QS_R(1.5), QS_R(0.5), {0, 0}};
        sc.controller.ftsmc.y = ch;
        ch.beta = QS_R(0.5);
        sc.controller.ftsmc.x = ch;
    }
    {
        qs_ntsmc_loop outer = {5, 3, 1, 1, 1, {0, 0}}, inner = {5, 3, 10, 1, 1, {0, 0}};
        sc.controller.ntsmc.x = sc.controller.ntsmc.y = outer;
        sc.controller.ntsmc.theta = sc.controller.ntsmc.phi = inner;
        sc.controller.ntsmc.command_filter_omega = 20;
    }
    sc.reference.kind = QS_REFERENCE_SETPOINT;
    sc.reference.position[0] = sc.reference.position[1] = 6;
    sc.reference.position[2] = 4;
    sc.controller.disturbance = sc.disturbance;
    for (i = 0; i < 12; ++i)
        sc.sim.state0[i] = x0[i];
    sc.sim.duration = 30;
    sc.sim.control_rate_hz = 1000;
    sc.sim.substeps = 1;
    return sc;
}

static void test_plant(void)
{
    const qs_plant_params plant = {2, QS_R(9.81), 0, 0, 0, 0};
    const qs_vehicle_model model = {2, QS_R(9.81), {1, 0, 0, 0, 1, 0, 0, 0, 1}};
    qs_real x[12] = {0}, u[4] = {0}, d[6] = {0}, w[3] = {0}, dx[12];
    u[QS_U] = plant.m * plant.g;
    qs_plant_derivative(&plant, x, u, d, w, dx);
    CHECK_CLOSE(dx[QS_Z_DOT], 0, TOL, "hover thrust m g balances gravity");
    /* with u of eq. (2): z_ddot = r, y_ddot = (g + r) tan(phi), x_ddot = -(g+r) tan(theta)/cos(phi) */
    x[QS_THETA] = QS_R(0.2);
    x[QS_PHI] = QS_R(-0.3);
    u[QS_U] = qs_thrust(&model, QS_R(0.7), x[QS_THETA], x[QS_PHI]);
    u[QS_TAU_THETA] = QS_R(0.4);
    d[4] = QS_R(0.25);
    qs_plant_derivative(&plant, x, u, d, w, dx);
    CHECK_CLOSE(dx[QS_Z_DOT], 0.7, 10 * TOL, "z_ddot = r under eq. (2)");
    CHECK_CLOSE(dx[QS_Y_DOT], (9.81 + 0.7) * tan(-0.3), 10 * TOL, "y_ddot = (g + r) tan(phi)");
    CHECK_CLOSE(dx[QS_X_DOT], -(9.81 + 0.7) * tan(0.2) / cos(-0.3), 10 * TOL,
                "x_ddot = -(g + r) tan(theta) / cos(phi)");
    CHECK_CLOSE(dx[QS_THETA_DOT], 0.4, TOL, "theta_ddot = tau_theta");
    CHECK_CLOSE(dx[QS_PHI_DOT], 0.25, TOL, "phi_ddot = tau_phi + Gamma_phi");
}

static void test_sinusoids(void)
{
    qs_sinusoids d;
    qs_real v[6], dv[6], ddv[6];
    memset(&d, 0, sizeof d);
    d.amplitude[1] = 2;
    d.omega[1] = 3;
    d.phase[1] = QS_R(0.5);
    qs_sinusoids_eval(&d, QS_R(0.7), 0, v);
    qs_sinusoids_eval(&d, QS_R(0.7), 1, dv);
    qs_sinusoids_eval(&d, QS_R(0.7), 2, ddv);
    CHECK_CLOSE(v[1], 2 * sin(3 * 0.7 + 0.5), TOL, "Gamma");
    CHECK_CLOSE(dv[1], 6 * cos(3 * 0.7 + 0.5), 10 * TOL, "Gamma_dot");
    CHECK_CLOSE(ddv[1], -18 * sin(3 * 0.7 + 0.5), 100 * TOL, "Gamma_ddot");
    CHECK(v[0] == 0 && v[5] == 0, "zero amplitude gives zero");
}

static void test_altitude_and_yaw(void)
{
    const qs_altitude_params a = {2, 3};
    const qs_yaw_params corrected = {QS_R(1.5), 2, 0, {0, 0}}, literal = {QS_R(1.5), 2, 1, {0, 0}};
    qs_yaw_params layer = corrected;
    qs_setpoint sp;
    qs_real r[3], s;
    memset(&sp, 0, sizeof sp);
    sp.position[2] = 4;
    qs_altitude_law(&a, &sp, 1, QS_R(0.5), r);
    CHECK_CLOSE(r[0], -2 * 0.5 - 3 * (1 - 4), TOL, "eq. (3)");
    CHECK_CLOSE(r[1], -2 * r[0] - 3 * 0.5, TOL, "eq. (20) r_dot");
    CHECK_CLOSE(r[2], -2 * r[1] - 3 * r[0], 10 * TOL, "eq. (20) r_ddot");
    /* a reference: r = z_d_ddot - k1 (z_dot - z_d_dot) - k2 (z - z_d), and its derivatives with
     * the jerk and snap */
    sp.velocity[2] = QS_R(0.25);
    sp.acceleration[2] = QS_R(0.7);
    sp.jerk[2] = QS_R(-0.4);
    sp.snap[2] = QS_R(1.3);
    qs_altitude_law(&a, &sp, 1, QS_R(0.5), r);
    CHECK_CLOSE(r[0], 0.7 - 2 * 0.25 - 3 * (1 - 4), 10 * TOL, "eq. (3), tracking");
    CHECK_CLOSE(r[1], -0.4 - 2 * (r[0] - 0.7) - 3 * 0.25, 10 * TOL, "r_dot, tracking");
    CHECK_CLOSE(r[2], 1.3 - 2 * (r[1] + 0.4) - 3 * (r[0] - 0.7), 10 * TOL, "r_ddot, tracking");
    memset(&sp, 0, sizeof sp);
    CHECK_CLOSE(qs_yaw_torque(&corrected, &sp, QS_R(0.1), QS_R(-0.5), &s), -2 * -0.5 + 1.5, TOL,
                "corrected yaw law, s < 0");
    CHECK_CLOSE(s, -0.5 + 2 * 0.1, TOL, "yaw surface");
    CHECK_CLOSE(qs_yaw_torque(&literal, &sp, QS_R(0.1), QS_R(-0.5), &s), -0.5 + 1.5, TOL,
                "printed yaw law");
    /* tracking: e_psi wrapped across +-pi, the reference's rate and acceleration */
    sp.yaw = QS_R(3.1);
    sp.yaw_rate = QS_R(0.2);
    sp.yaw_acceleration = QS_R(0.3);
    CHECK_CLOSE(qs_yaw_torque(&corrected, &sp, QS_R(-3.1), QS_R(0.1), &s),
                0.3 - 2 * (0.1 - 0.2) - 1.5, 100 * TOL, "yaw law across +-pi: e_psi > 0");
    CHECK_CLOSE(s, (0.1 - 0.2) + 2 * (2 * 3.14159265358979323846 - 6.2), 100 * TOL,
                "e_psi = psi - psi_d wrapped to (-pi, pi]");
    layer.switching.kind = QS_SWITCH_SAT;
    layer.switching.width = 4;
    memset(&sp, 0, sizeof sp);
    CHECK_CLOSE(qs_yaw_torque(&layer, &sp, QS_R(0.1), QS_R(-0.5), &s), 1 - 1.5 * (-0.3 / 4),
                TOL, "yaw law with a boundary layer");
}

static void test_wrap(void)
{
    CHECK(qs_wrap_pi(QS_R(0.25)) == QS_R(0.25), "angles inside are unchanged");
    CHECK_CLOSE(qs_wrap_pi(QS_R(4.0)), 4 - 2 * 3.14159265358979323846, 10 * TOL,
                "4 rad wraps");
    CHECK_CLOSE(qs_wrap_pi(-QS_PI), QS_PI, 10 * TOL, "-pi maps to pi");
    CHECK_CLOSE(qs_wrap_pi(QS_R(-13.0)), -13 + 4 * 3.14159265358979323846, 100 * TOL,
                "several turns");
}

static void test_reaching_laws(void)
{
    const qs_ftsmc_channel c = {1, QS_R(0.35), QS_R(2.5), 1, 1, 1, QS_R(1.5), QS_R(0.5), {0, 0}};
    const qs_ntsmc_loop pq2 = {2, 1, 3, 1, QS_R(0.5), {0, 0}}, pq53 = {5, 3, 2, 1, 1, {0, 0}};
    qs_ntsmc_loop layer = pq53;
    qs_ftsmc_channel smooth = c;
    qs_real s;
    CHECK_CLOSE(qs_ftsmc_reaching_law(&c, 4, 4), -2.5 - 8 - 2 - 4, 10 * TOL, "eq. (26), s = 4");
    CHECK_CLOSE(qs_ftsmc_reaching_law(&c, -4, -4), 2.5 + 8 + 2 + 4, 10 * TOL, "odd in s");
    CHECK(qs_ftsmc_reaching_law(&c, 0, 0) == 0, "zero on the surface");
    CHECK_CLOSE(qs_ftsmc_reaching_law(&c, 0, 6), -6, TOL, "printed -k4 y term");
    smooth.switching.kind = QS_SWITCH_TANH;
    smooth.switching.width = 2;
    CHECK_CLOSE(qs_ftsmc_reaching_law(&smooth, QS_R(0.01), QS_R(0.01)),
                -2.5 * tanh(0.005) - pow(0.01, 1.5) - pow(0.01, 0.5) - 0.01, 10 * TOL,
                "reaching law with tanh(s / phi)");
    /* p/q = 2: sig^0(e_dot) = sgn(e_dot), and s = e + sig^2(e_dot)/beta keeps the sign */
    CHECK_CLOSE(qs_ntsmc_virtual_input(&pq2, 1, -2, QS_R(0.5), &s), 3 * 0.5 * -1 + 1.5 * -1,
                TOL, "p/q = 2 virtual input");
    CHECK_CLOSE(s, 1 - 4.0 / 3, TOL, "sign-preserving surface with p/q = 2");
    CHECK_CLOSE(qs_ntsmc_virtual_input(&pq53, QS_R(0.2), QS_R(0.3), 1, &s),
                2 * 0.6 * pow(0.3, 1.0 / 3) + 2, 100 * TOL, "p/q = 5/3 virtual input");
    layer.switching.kind = QS_SWITCH_SAT;
    layer.switching.width = QS_R(0.1);
    CHECK_CLOSE(qs_ntsmc_virtual_input(&layer, QS_R(0.01), 0, 1, &s), 2 * 0.1, TOL,
                "boundary layer saturation");
    CHECK_CLOSE(qs_ntsmc_virtual_input(&layer, QS_R(0.5), 0, 1, &s), 2, TOL,
                "outside the layer: the sgn law");
}

/* The FTSMC's observer (v_hat, d_hat, delta_hat) integrated by RK4 over one step h with a and v
 * held, in n substeps: the oracle of its exact discretisation. */
static void observer_rk4(double w, double h, int n, double x[3], double a, double v)
{
    const double dt = h / n;
    int i, stage, j;
    for (i = 0; i < n; ++i) {
        double k[4][3], y[3];
        for (stage = 0; stage < 4; ++stage) {
            const double c = stage == 0 ? 0 : (stage == 3 ? 1 : 0.5);
            for (j = 0; j < 3; ++j)
                y[j] = x[j] + (stage ? c * dt * k[stage - 1][j] : 0);
            k[stage][0] = a + y[1] + 3 * w * (v - y[0]);
            k[stage][1] = y[2] + 3 * w * w * (v - y[0]);
            k[stage][2] = w * w * w * (v - y[0]);
        }
        for (j = 0; j < 3; ++j)
            x[j] += dt / 6 * (k[0][j] + 2 * k[1][j] + 2 * k[2][j] + k[3][j]);
    }
}

/* The FTSMC's observer: its step is the exact solution over h (against RK4), the true state is
 * its fixed point, and on a constant disturbance d from v_hat = v, d_hat = delta_hat = 0 the
 * estimate's error is the closed form d (1 + w t - w^2 t^2) exp(-w t) of the error dynamics
 * (s + w)^3, up to the sampling: the velocity is held over each step, which lags it by at most one
 * step, so the miss is at most h max|d/dt of the closed form| = 0.80 d w h (at w t = (5 - 13^1/2)/2). */
static void test_observer(void)
{
    const qs_real omega = 5, d = QS_R(0.8), a = QS_R(-0.3);
    const qs_real steps[4] = {QS_R(1e-4), QS_R(1e-3), QS_R(0.02), QS_R(0.5)};
    const double x_max = (5 - sqrt(13.0)) / 2;
    const double slope = fabs(x_max * x_max - 3 * x_max) * exp(-x_max);   /* 0.80 */
    qs_real coefficients[15], state[3];
    int j, i;
    for (j = 0; j < 4; ++j) {
        const qs_real h = steps[j];
        double worst = 0, v = 2, oracle[3] = {1.5, -0.2, 0.3};
        qs_ftsmc_observer_coefficients(omega, h, coefficients);
        state[0] = QS_R(1.5);
        state[1] = QS_R(-0.2);
        state[2] = QS_R(0.3);
        qs_ftsmc_observer_update(coefficients, state, a, 2);
        observer_rk4((double)omega, (double)h, 4000, oracle, (double)a, 2);
        CHECK(fabs((double)state[0] - oracle[0]) < 10 * TOL
              && fabs((double)state[1] - oracle[1]) < 10 * TOL
              && fabs((double)state[2] - oracle[2]) < 10 * TOL,
              "observer step is exact over h = %g: (%.15g, %.15g, %.15g) vs RK4 (%.15g, %.15g, "
              "%.15g)", (double)h, (double)state[0], (double)state[1], (double)state[2],
              oracle[0], oracle[1], oracle[2]);
        state[0] = (qs_real)v;
        state[1] = state[2] = 0;
        for (i = 1; i <= (int)(3 / h + 0.5); ++i) {
            const double t = i * (double)h, x = (double)omega * t;
            double expected, miss;
            qs_ftsmc_observer_update(coefficients, state, a, (qs_real)v);
            v += (double)(a + d) * h;   /* the truth, v_dot = a + d */
            expected = d - d * (1 + x - x * x) * exp(-x);
            miss = fabs((double)state[1] - expected);
            if (miss > worst)
                worst = miss;
        }
        CHECK(worst < slope * (double)(d * omega * h) + 1e4 * TOL,
              "observer estimate follows d (1 - (1 + w t - w^2 t^2) e^-wt), h = %g: worst miss "
              "%g (bound %g)", (double)h, worst, slope * (double)(d * omega * h));
    }
    qs_ftsmc_observer_coefficients(omega, QS_R(1e-3), coefficients);
    state[0] = 1;
    state[1] = d;
    state[2] = 0;
    qs_ftsmc_observer_update(coefficients, state, -d, 1);
    CHECK(fabs((double)state[0] - 1) < 10 * TOL && fabs((double)(state[1] - d)) < 10 * TOL
          && fabs((double)state[2]) < 100 * TOL, "the true state is a fixed point: %g %g %g",
          (double)state[0], (double)state[1], (double)state[2]);
}

static void test_controller_hover(int kind)
{
    qs_scenario sc = paper(kind);
    qs_controller_memory mem;
    const qs_real state[12] = {6, 6, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    qs_real in[4], diag[12];
    qs_measurement meas;
    qs_setpoint sp;
    qs_command command;
    int status;
    memset(sc.controller.disturbance.amplitude, 0, sizeof sc.controller.disturbance.amplitude);
    qs_controller_reset(&mem);
    qs_measurement_from_paper_state(state, 0, &meas);
    qs_reference_eval(&sc.reference, 0, &sp);
    status = qs_controller_update(&sc.controller, &mem, 0, QS_R(1e-3), &meas, &sp, &command, diag);
    qs_command_to_paper_input(&sc.controller, &meas, &command, in);
    CHECK(command.kind == QS_COMMAND_EULER, "the paper's laws command Euler-angle accelerations");
    CHECK(status == QS_OK, "hover update status %d", status);
    CHECK_CLOSE(in[QS_U], 9.81, TOL, "hover thrust");
    CHECK(in[QS_TAU_THETA] == 0 && in[QS_TAU_PHI] == 0 && in[QS_TAU_PSI] == 0,
          "zero torques at hover (kind %d): %g %g %g", kind, (double)in[1], (double)in[2],
          (double)in[3]);
}

static void test_simulation(int kind)
{
    qs_scenario sc = paper(kind);
    static qs_record records[30001];
    qs_run_summary a, b;
    size_t n = qs_record_count(&sc.sim, 1);
    int status;
    CHECK(n == 30001, "record count %lu", (unsigned long)n);
    status = qs_simulate(&sc, records, n, 1, &a);
    CHECK(status == QS_OK && a.n_records == n && a.n_steps == 30000, "paper run (kind %d)", kind);
    CHECK(records[0].t == 0 && records[0].state[QS_X] == 1, "first record is the initial state");
    CHECK_CLOSE(records[n - 1].t, 30, 1e-9 * 30 + TOL, "last record at the duration");
    CHECK(fabs((double)a.metrics.z.final_error) < 0.01, "altitude reaches z_d");
    status = qs_simulate(&sc, NULL, 0, 0, &b);
    CHECK(status == QS_OK && memcmp(&a.metrics, &b.metrics, sizeof a.metrics) == 0,
          "metrics without records equal metrics with records");
    CHECK(qs_simulate(&sc, records, n - 1, 1, &b) == QS_ERROR_CAPACITY, "capacity checked");
    sc.sim.substeps = 0;
    CHECK(qs_simulate(&sc, records, n, 1, &b) == QS_ERROR_CONFIG, "config checked");
}

static void test_domain_guard(void)
{
    qs_scenario sc = paper(QS_CONTROLLER_FTSMC);
    static qs_record records[30001];
    qs_run_summary s;
    int status;
    sc.sim.state0[QS_PHI] = QS_PI / 2;
    CHECK(qs_simulate(&sc, records, 30001, 1, &s) == QS_DOMAIN_TILT && s.n_records == 1
          && s.fail_time == 0, "tilt at pi/2 stops the run at once");
    sc = paper(QS_CONTROLLER_FTSMC);
    sc.sim.state0[QS_Y_DOT] = (qs_real)NAN;
    CHECK(qs_simulate(&sc, records, 30001, 1, &s) == QS_DOMAIN_NONFINITE, "NaN state detected");
    sc = paper(QS_CONTROLLER_FTSMC);
    sc.reference.position[2] = -100;
    CHECK(qs_simulate(&sc, records, 30001, 1, &s) == QS_DOMAIN_THRUST, "g + r <= 0 detected");
    sc = paper(QS_CONTROLLER_FTSMC);
    sc.controller.ftsmc.x_sign_printed = 1;
    status = qs_simulate(&sc, records, 30001, 1, &s);
    CHECK(status != QS_OK && s.fail_time > 1, "printed x sign leaves the domain");
    /* in single precision the run may end a little earlier by another guard of the domain */
    CHECK((status == QS_DOMAIN_TILT && fabs((double)s.fail_state[QS_THETA]) >= 1.5707963)
          || (sizeof(qs_real) == sizeof(float) && status >= QS_DOMAIN_TILT
              && status <= QS_DOMAIN_NONFINITE),
          "printed x sign diverges to the tilt limit (status %d, t = %g, theta %g)", status,
          (double)s.fail_time, (double)s.fail_state[QS_THETA]);
    CHECK(s.n_records >= 1 && records[s.n_records - 1].t == s.fail_time,
          "the failing state is the last record");
}

static void test_metrics(void)
{
    qs_axis_metrics m;
    qs_axis_result r;
    qs_control_metrics c;
    qs_control_result cr;
    const double h = 1e-3;
    long i;
    qs_axis_metrics_init(&m, 0, 1);
    for (i = 0; i <= 40000; ++i)
        qs_axis_metrics_update(&m, (qs_real)(i * h), (qs_real)exp(-i * h), 0);
    qs_axis_metrics_finish(&m, &r);
#ifndef QS_USE_FLOAT
    CHECK_CLOSE(r.iae, 1, 1e-6, "IAE of exp(-t)");
    CHECK_CLOSE(r.ise, 0.5, 1e-6, "ISE of exp(-t)");
    CHECK_CLOSE(r.itae, 1, 1e-6, "ITAE of exp(-t)");
#endif
    CHECK_CLOSE(r.settling_time_2pct, log(50.0), h, "2 % settling of exp(-t)");
    CHECK_CLOSE(r.settling_time_5pct, log(20.0), h, "5 % settling of exp(-t)");
    CHECK(r.overshoot_pct == 0, "no overshoot");
    qs_control_metrics_init(&c, 1);
    for (i = 0; i <= 1000; ++i)
        qs_control_metrics_update(&c, (qs_real)(i * h), (i / 100) % 2 ? 3 : -1);
    qs_control_metrics_finish(&c, &cr);
    CHECK_CLOSE(cr.sign_changes_per_s, 10, 1e-9, "square wave at 5 Hz: 10 sign changes per s");
    CHECK_CLOSE(cr.total_variation, 4 * 10, 1e-9, "total variation of ten flips of 4");
    CHECK_CLOSE(cr.effort, 4 * 1.0, 1e-6, "effort of |v - offset| = 2 over 1 s");
}

static void test_batch(void)
{
    enum { N = 6 };
    static qs_scenario scenarios[N];
    static qs_run_summary one[N], three[N], single;
    static qs_record records[N * 301], single_records[301];
    int i, threads;
    for (i = 0; i < N; ++i) {
        scenarios[i] = paper(i % 2 ? QS_CONTROLLER_NTSMC : QS_CONTROLLER_FTSMC);
        scenarios[i].sim.state0[QS_X] = (qs_real)i;
    }
    CHECK(qs_batch_run(scenarios, N, 1, records, 301, 100, one, NULL) == 0, "batch on one thread");
    for (threads = 2; threads <= 4; ++threads) {
        CHECK(qs_batch_run(scenarios, N, threads, records, 301, 100, three, NULL) == 0,
              "batch on %d threads", threads);
        CHECK(memcmp(one, three, sizeof one) == 0, "%d threads give the one-thread results",
              threads);
    }
    for (threads = 1; threads <= 3; threads += 2) {
        static qs_run_summary untouched[N], before[N];
        int stop = 1, go = 0;
        memset(untouched, 0x5a, sizeof untouched);
        memcpy(before, untouched, sizeof before);
        CHECK(qs_batch_run(scenarios, N, threads, records, 301, 100, untouched, &stop) == -2,
              "a set cancel flag stops the batch (%d threads)", threads);
        CHECK(memcmp(untouched, before, sizeof before) == 0,
              "no run starts once the cancel flag is set (%d threads)", threads);
        CHECK(qs_batch_run(scenarios, N, threads, records, 301, 100, three, &go) == 0
              && memcmp(one, three, sizeof one) == 0,
              "a clear cancel flag changes nothing (%d threads)", threads);
    }
    for (i = 0; i < N; ++i) {
        qs_simulate(&scenarios[i], single_records, 301, 100, &single);
        CHECK(memcmp(&single, &one[i], sizeof single) == 0, "run %d equals its single run", i);
        CHECK(memcmp(single_records, records + 301 * i, sizeof single_records) == 0,
              "run %d records equal its single run's", i);
    }
}

/* The time in two parts: qs_controller_update(t) is qs_controller_update_split(t, 0) bit for bit,
 * and a split time gives the torques of the same time whole, for the laws that read the time (the
 * known disturbances: the FTSMC's feed-forward, the NTSMC's l_g = Gamma(t)). */
static void test_split_time(int kind)
{
    qs_scenario sc = paper(kind);
    const qs_real state[12] = {QS_R(5.5), QS_R(6.2), QS_R(3.9), QS_R(0.05), QS_R(-0.03), QS_R(0.02),
                               QS_R(0.1), QS_R(-0.2), QS_R(0.05), QS_R(0.1), QS_R(0.2), 0};
    const qs_real whole = 12, fraction = QS_R(0.375);   /* exact in both precisions */
    qs_controller_memory a, b, c;
    qs_measurement meas;
    qs_setpoint sp;
    qs_command ca, cb, cc;
    qs_real da[12], db[12], dc[12];
    int i;
    if (kind == QS_CONTROLLER_FTSMC)
        sc.controller.ftsmc.disturbance_model = QS_DISTURBANCE_FEEDFORWARD;
    else
        sc.controller.ntsmc.lg_mode = QS_LG_DISTURBANCE;
    qs_measurement_from_paper_state(state, 0, &meas);
    qs_reference_eval(&sc.reference, 0, &sp);
    qs_controller_reset(&a);
    qs_controller_reset(&b);
    qs_controller_reset(&c);
    qs_controller_update(&sc.controller, &a, whole + fraction, QS_R(1e-3), &meas, &sp, &ca, da);
    qs_controller_update_split(&sc.controller, &b, whole + fraction, 0, QS_R(1e-3), &meas, &sp,
                               &cb, db);
    qs_controller_update_split(&sc.controller, &c, whole, fraction, QS_R(1e-3), &meas, &sp, &cc,
                               dc);
    CHECK(memcmp(&ca.thrust, &cb.thrust, sizeof ca.thrust) == 0
          && memcmp(ca.torque, cb.torque, sizeof ca.torque) == 0 && memcmp(da, db, sizeof da) == 0,
          "update(t) is update_split(t, 0) bit for bit (kind %d)", kind);
    for (i = 0; i < 3; ++i)
        CHECK_CLOSE(cc.torque[i], ca.torque[i], 100 * TOL * (1 + QS_FABS(ca.torque[i])),
                    "torque with the time split in two parts");
}

/* qs_simulate_ticks: the same flight as qs_simulate, and each tick's log is what the loop did: the
 * measurement of the state at the tick, the command the plant then held (records at tick times). */
static void test_tick_log(int kind)
{
    qs_scenario sc = paper(kind);
    enum { N = 201 };
    static qs_record plain[N], logged[N];
    static qs_tick_record ticks[N];
    qs_run_summary s1, s2;
    int i, ok = 1;
    sc.sim.duration = QS_R(0.2);
    CHECK(qs_tick_count(&sc.sim) == N, "201 ticks in 0.2 s at 1 kHz: %d", (int)qs_tick_count(&sc.sim));
    qs_simulate(&sc, plain, N, 1, &s1);
    CHECK(qs_simulate_ticks(&sc, logged, N, 1, ticks, N - 1, &s2) == QS_ERROR_CAPACITY,
          "a tick log too small is refused");
    qs_simulate_ticks(&sc, logged, N, 1, ticks, N, &s2);
    CHECK(memcmp(plain, logged, sizeof plain) == 0 && s1.n_steps == s2.n_steps,
          "logging ticks changes nothing of the flight (kind %d)", kind);
    for (i = 0; i < N; ++i) {
        ok &= ticks[i].t == logged[i].t && ticks[i].status == QS_OK;
        ok &= ticks[i].measurement.position[0] == logged[i].state[QS_X]
              && ticks[i].measurement.euler[1] == logged[i].state[QS_PHI]
              && ticks[i].setpoint.position[2] == logged[i].reference[2];
        ok &= ticks[i].command.thrust == logged[i].input[QS_U]
              && ticks[i].command.torque[0] == logged[i].input[QS_TAU_THETA]
              && ticks[i].diag[QS_DIAG_S_Y] == logged[i].diag[QS_DIAG_S_Y];
    }
    CHECK(ok, "each tick logs the measurement, setpoint, command and diagnostics of its record");
}

int main(void)
{
    test_plant();
    test_sinusoids();
    test_altitude_and_yaw();
    test_wrap();
    test_reaching_laws();
    test_observer();
    test_controller_hover(QS_CONTROLLER_FTSMC);
    test_controller_hover(QS_CONTROLLER_NTSMC);
    test_simulation(QS_CONTROLLER_FTSMC);
    test_simulation(QS_CONTROLLER_NTSMC);
    test_domain_guard();
    test_metrics();
    test_batch();
    test_split_time(QS_CONTROLLER_FTSMC);
    test_split_time(QS_CONTROLLER_NTSMC);
    test_tick_log(QS_CONTROLLER_FTSMC);
    test_tick_log(QS_CONTROLLER_NTSMC);
    return check_summary();
}
