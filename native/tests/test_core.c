/* test_core.c - unit tests of the core's per-step functions and of the simulation loop.
 * Built with -std=c99 -Wall -Wextra -Werror -pedantic, run plain, under AddressSanitizer and
 * UndefinedBehaviorSanitizer, and once more in single precision (-DQS_USE_FLOAT). */
#include <string.h>

#include "quadsmc.h"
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
    sc.controller.plant = sc.plant;
    sc.controller.altitude.k_z1 = sc.controller.altitude.k_z2 = 1;
    sc.controller.yaw.k_psi = sc.controller.yaw.beta_psi = 1;
    {
        qs_ftsmc_channel ch = {1, QS_R(0.35), QS_R(2.5), 1, 1, 1, QS_R(1.5), QS_R(0.5)};
        sc.controller.ftsmc.y = ch;
        ch.beta = QS_R(0.5);
        sc.controller.ftsmc.x = ch;
    }
    {
        qs_ntsmc_loop outer = {5, 3, 1, 1, 1}, inner = {5, 3, 10, 1, 1};
        sc.controller.ntsmc.x = sc.controller.ntsmc.y = outer;
        sc.controller.ntsmc.theta = sc.controller.ntsmc.phi = inner;
        sc.controller.ntsmc.command_filter_omega = 20;
    }
    sc.controller.reference.x_d = sc.controller.reference.y_d = 6;
    sc.controller.reference.z_d = 4;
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
    qs_real x[12] = {0}, u[4] = {0}, d[6] = {0}, w[3] = {0}, dx[12];
    u[QS_U] = plant.m * plant.g;
    qs_plant_derivative(&plant, x, u, d, w, dx);
    CHECK_CLOSE(dx[QS_Z_DOT], 0, TOL, "hover thrust m g balances gravity");
    /* with u of eq. (2): z_ddot = r, y_ddot = (g + r) tan(phi), x_ddot = -(g+r) tan(theta)/cos(phi) */
    x[QS_THETA] = QS_R(0.2);
    x[QS_PHI] = QS_R(-0.3);
    u[QS_U] = qs_thrust(&plant, QS_R(0.7), x[QS_THETA], x[QS_PHI]);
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
    const qs_yaw_params corrected = {QS_R(1.5), 2, 0}, literal = {QS_R(1.5), 2, 1};
    qs_real r[3], s;
    qs_altitude_law(&a, 4, 1, QS_R(0.5), r);
    CHECK_CLOSE(r[0], -2 * 0.5 - 3 * (1 - 4), TOL, "eq. (3)");
    CHECK_CLOSE(r[1], -2 * r[0] - 3 * 0.5, TOL, "eq. (20) r_dot");
    CHECK_CLOSE(r[2], -2 * r[1] - 3 * r[0], 10 * TOL, "eq. (20) r_ddot");
    CHECK_CLOSE(qs_yaw_torque(&corrected, 0, QS_R(0.1), QS_R(-0.5), &s), -2 * -0.5 + 1.5, TOL,
                "corrected yaw law, s < 0");
    CHECK_CLOSE(s, -0.5 + 2 * 0.1, TOL, "yaw surface");
    CHECK_CLOSE(qs_yaw_torque(&literal, 0, QS_R(0.1), QS_R(-0.5), &s), -0.5 + 1.5, TOL,
                "printed yaw law");
}

static void test_reaching_laws(void)
{
    const qs_ftsmc_channel c = {1, QS_R(0.35), QS_R(2.5), 1, 1, 1, QS_R(1.5), QS_R(0.5)};
    const qs_ntsmc_loop pq2 = {2, 1, 3, 1, QS_R(0.5)}, pq53 = {5, 3, 2, 1, 1};
    qs_real s;
    CHECK_CLOSE(qs_ftsmc_reaching_law(&c, 4, 4), -2.5 - 8 - 2 - 4, 10 * TOL, "eq. (26), s = 4");
    CHECK_CLOSE(qs_ftsmc_reaching_law(&c, -4, -4), 2.5 + 8 + 2 + 4, 10 * TOL, "odd in s");
    CHECK(qs_ftsmc_reaching_law(&c, 0, 0) == 0, "zero on the surface");
    CHECK_CLOSE(qs_ftsmc_reaching_law(&c, 0, 6), -6, TOL, "printed -k4 y term");
    /* p/q = 2: sig^0(e_dot) = sgn(e_dot), and s = e + sig^2(e_dot)/beta keeps the sign */
    CHECK_CLOSE(qs_ntsmc_virtual_input(&pq2, 1, -2, QS_R(0.5), 0, &s), 3 * 0.5 * -1 + 1.5 * -1,
                TOL, "p/q = 2 virtual input");
    CHECK_CLOSE(s, 1 - 4.0 / 3, TOL, "sign-preserving surface with p/q = 2");
    CHECK_CLOSE(qs_ntsmc_virtual_input(&pq53, QS_R(0.2), QS_R(0.3), 1, 0, &s),
                2 * 0.6 * pow(0.3, 1.0 / 3) + 2, 100 * TOL, "p/q = 5/3 virtual input");
    CHECK_CLOSE(qs_ntsmc_virtual_input(&pq53, QS_R(0.01), 0, 1, QS_R(0.1), &s), 2 * 0.1, TOL,
                "boundary layer saturation");
}

static void test_controller_hover(int kind)
{
    qs_scenario sc = paper(kind);
    qs_controller_memory mem;
    qs_real meas[12] = {6, 6, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0}, in[4], diag[12];
    int status;
    memset(sc.controller.disturbance.amplitude, 0, sizeof sc.controller.disturbance.amplitude);
    qs_controller_reset(&mem);
    status = qs_controller_update(&sc.controller, &mem, 0, QS_R(1e-3), meas, in, diag);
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
    sc.controller.reference.z_d = -100;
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
        qs_axis_metrics_update(&m, (qs_real)(i * h), (qs_real)exp(-i * h));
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
    CHECK(qs_batch_run(scenarios, N, 1, records, 301, 100, one) == 0, "batch on one thread");
    for (threads = 2; threads <= 4; ++threads) {
        CHECK(qs_batch_run(scenarios, N, threads, records, 301, 100, three) == 0,
              "batch on %d threads", threads);
        CHECK(memcmp(one, three, sizeof one) == 0, "%d threads give the one-thread results",
              threads);
    }
    for (i = 0; i < N; ++i) {
        qs_simulate(&scenarios[i], single_records, 301, 100, &single);
        CHECK(memcmp(&single, &one[i], sizeof single) == 0, "run %d equals its single run", i);
        CHECK(memcmp(single_records, records + 301 * i, sizeof single_records) == 0,
              "run %d records equal its single run's", i);
    }
}

int main(void)
{
    test_plant();
    test_sinusoids();
    test_altitude_and_yaw();
    test_reaching_laws();
    test_controller_hover(QS_CONTROLLER_FTSMC);
    test_controller_hover(QS_CONTROLLER_NTSMC);
    test_simulation(QS_CONTROLLER_FTSMC);
    test_simulation(QS_CONTROLLER_NTSMC);
    test_domain_guard();
    test_metrics();
    test_batch();
    return check_summary();
}
