/* fly_paper.c - the paper's simulation study flown from C, without Python: Table 1 of Olguin-Roque
 * et al. (2023) as a qs_scenario, one 30 s flight of the FTSMC (or the NTSMC), and its metrics
 * printed one per line, "key value", with the keys of quadsmc's metrics.json and the fewest digits
 * that read back as the same double. They are the values of `quadsmc run paper --controller ftsmc`
 * bit for bit (tests/test_embedded.py checks it).
 *
 *   make -C examples && ./examples/build/fly_paper [ftsmc|ntsmc]
 *
 * Where Table 1 is silent, the values are the defaults of docs/paper-notes.md (m, g, beta_psi, the
 * NTSMC's gains and command filter), as in src/quadsmc/scenarios/paper.toml. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "quadsmc.h"

static void paper_controller(qs_controller_params *c, int kind)
{
    int i;
    c->kind = kind;
    c->model.mass = 1.0;                 /* kg (not in Table 1) */
    c->model.g = 9.81;                   /* m/s^2 */
    for (i = 0; i < 9; ++i)              /* the paper's torques are angular accelerations: J = I */
        c->model.inertia[i] = i % 4 == 0 ? 1.0 : 0.0;
    c->altitude.k_z1 = 1.0;              /* eq. (3) */
    c->altitude.k_z2 = 1.0;
    c->yaw.k_psi = 1.0;                  /* eq. (4) */
    c->yaw.beta_psi = 1.0;               /* not in Table 1 */
    c->yaw.literal = 0;                  /* tau = -beta psi_dot - k sgn(s), the corrected law */
    c->yaw.switching.kind = QS_SWITCH_SGN;   /* the switching terms as printed: sgn(s) */
    c->yaw.switching.width = 0.1;
    /* FTSMC, eqs. (10)-(42): x/pitch and y/roll */
    c->ftsmc.x.k = 1.0;   c->ftsmc.x.beta = 0.5;
    c->ftsmc.y.k = 1.0;   c->ftsmc.y.beta = 0.35;
    c->ftsmc.x.k1 = c->ftsmc.y.k1 = 2.5;
    c->ftsmc.x.k2 = c->ftsmc.y.k2 = 1.0;
    c->ftsmc.x.k3 = c->ftsmc.y.k3 = 1.0;
    c->ftsmc.x.k4 = c->ftsmc.y.k4 = 1.0;
    c->ftsmc.x.alpha = c->ftsmc.y.alpha = 1.5;
    c->ftsmc.x.gamma = c->ftsmc.y.gamma = 0.5;
    c->ftsmc.x.switching.kind = c->ftsmc.y.switching.kind = QS_SWITCH_SGN;
    c->ftsmc.x.switching.width = c->ftsmc.y.switching.width = 0.1;
    c->ftsmc.k4_on_position = 0;         /* the corrected readings (docs/paper-notes.md) */
    c->ftsmc.disturbance_model = QS_DISTURBANCE_UNKNOWN;
    c->ftsmc.pitch_printed_form = 0;
    c->ftsmc.x_sign_printed = 0;
    c->ftsmc.frame = QS_FRAME_WORLD;     /* the paper's plant: x and y of the world */
    c->ftsmc.acceleration = QS_ACCELERATION_NOMINAL;   /* the error of eq. (17) as printed */
    c->ftsmc.observer_bandwidth = 5.0;   /* rad/s, read only with QS_ACCELERATION_OBSERVER */
    /* NTSMC after Feng et al., eqs. (43)-(56): p/q = 5/3, l_g a bound */
    c->ntsmc.x.p = c->ntsmc.y.p = c->ntsmc.theta.p = c->ntsmc.phi.p = 5.0;
    c->ntsmc.x.q = c->ntsmc.y.q = c->ntsmc.theta.q = c->ntsmc.phi.q = 3.0;
    c->ntsmc.x.beta = c->ntsmc.y.beta = 1.0;
    c->ntsmc.theta.beta = c->ntsmc.phi.beta = 10.0;
    c->ntsmc.x.eta = c->ntsmc.y.eta = c->ntsmc.theta.eta = c->ntsmc.phi.eta = 1.0;
    c->ntsmc.x.l_g = c->ntsmc.y.l_g = c->ntsmc.theta.l_g = c->ntsmc.phi.l_g = 1.0;
    c->ntsmc.x.switching.kind = c->ntsmc.y.switching.kind = QS_SWITCH_SGN;
    c->ntsmc.theta.switching.kind = c->ntsmc.phi.switching.kind = QS_SWITCH_SGN;
    c->ntsmc.x.switching.width = c->ntsmc.y.switching.width = 0.05;
    c->ntsmc.theta.switching.width = c->ntsmc.phi.switching.width = 0.05;
    c->ntsmc.lg_mode = QS_LG_BOUND;
    c->ntsmc.disturbance_model = QS_DISTURBANCE_UNKNOWN;
    c->ntsmc.command_filter_omega = 20.0;   /* rad/s */
    c->ntsmc.frame = QS_FRAME_WORLD;
}

/* Table 1: Gamma_i = sin(omega_i t) on every channel, x, y, z, theta, phi, psi. */
static void paper_disturbances(qs_sinusoids *d)
{
    static const double omega[6] = {40.0, 45.0, 30.0, 30.0, 35.0, 45.0};
    int i;
    for (i = 0; i < 6; ++i) {
        d->amplitude[i] = 1.0;
        d->omega[i] = omega[i];
        d->phase[i] = 0.0;
    }
}

static void paper_scenario(qs_scenario *sc, int kind)
{
    static const double state0[12] = {1.0, 1.0, 0.1, 0.1, 0.1, 0.1,   /* x y z theta phi psi */
                                      0.1, 0.1, 0.1, 0.0, 0.0, 0.0};  /* and their rates */
    int i;
    memset(sc, 0, sizeof *sc);   /* no wind, no noise, no drag, seed 0 */
    sc->plant_model = QS_PLANT_PAPER;
    sc->plant.m = 1.0;
    sc->plant.g = 9.81;
    sc->plant.air_density = 1.225;
    qs_dryden_params_default(&sc->wind.dryden);
    sc->reference.kind = QS_REFERENCE_SETPOINT;
    sc->reference.position[0] = 6.0;     /* x_d, y_d, z_d, psi_d of Table 1 */
    sc->reference.position[1] = 6.0;
    sc->reference.position[2] = 4.0;
    sc->reference.yaw = 0.0;
    paper_disturbances(&sc->disturbance);
    paper_controller(&sc->controller, kind);
    paper_disturbances(&sc->controller.disturbance);   /* read only by feed-forward modes */
    for (i = 0; i < 12; ++i)
        sc->sim.state0[i] = state0[i];
    sc->sim.duration = 30.0;             /* s */
    sc->sim.control_rate_hz = 1000.0;    /* Hz */
    sc->sim.substeps = 1;                /* one RK4 step per control period */
}

/* v with the fewest significant digits that read back as v (as Python prints a float). */
static void print_value(const char *key, const char *field, double v)
{
    char text[32];
    int digits;
    for (digits = 1; digits < 17; ++digits) {
        snprintf(text, sizeof text, "%.*g", digits, v);
        if (strtod(text, NULL) == v)
            break;
    }
    snprintf(text, sizeof text, "%.*g", digits, v);
    printf("%s.%s %s\n", key, field, text);
}

static void print_settling(const char *key, const char *field, double v)
{
    if (v < 0)
        printf("%s.%s never\n", key, field);
    else
        print_value(key, field, v);
}

static void print_axis(const char *key, const qs_axis_result *a)
{
    print_value(key, "iae", a->iae);
    print_value(key, "ise", a->ise);
    print_value(key, "itae", a->itae);
    print_value(key, "rmse", a->rmse);
    print_settling(key, "settling_time_2pct", a->settling_time_2pct);
    print_settling(key, "settling_time_5pct", a->settling_time_5pct);
    print_value(key, "overshoot_pct", a->overshoot_pct);
    print_value(key, "final_error", a->final_error);
}

static void print_control(const char *key, const qs_control_result *c)
{
    print_value(key, "effort", c->effort);
    print_value(key, "total_variation", c->total_variation);
    print_value(key, "sign_changes_per_s", c->sign_changes_per_s);
}

int main(int argc, char **argv)
{
    static qs_scenario scenario;
    qs_run_summary summary;
    const qs_run_metrics_result *m = &summary.metrics;
    int kind = QS_CONTROLLER_FTSMC, status;
    if (argc > 2 || (argc == 2 && strcmp(argv[1], "ftsmc") != 0 && strcmp(argv[1], "ntsmc") != 0)) {
        fprintf(stderr, "usage: fly_paper [ftsmc|ntsmc]\n");
        return 2;
    }
    if (argc == 2 && strcmp(argv[1], "ntsmc") == 0)
        kind = QS_CONTROLLER_NTSMC;
    paper_scenario(&scenario, kind);
    status = qs_simulate(&scenario, NULL, 0, 0, &summary);   /* metrics only */
    printf("status %s\n", status == QS_OK ? "ok" : "domain_exit");
    print_axis("x", &m->x);
    print_axis("y", &m->y);
    print_axis("z", &m->z);
    print_axis("psi", &m->psi);
    print_control("controls.u", &m->u);
    print_control("controls.tau_theta", &m->tau_theta);
    print_control("controls.tau_phi", &m->tau_phi);
    print_control("controls.tau_psi", &m->tau_psi);
    print_value("tracking", "rms_position", m->tracking.rms_position);
    print_value("tracking", "max_position", m->tracking.max_position);
    print_value("tracking", "rms_yaw", m->tracking.rms_yaw);
    print_value("tracking", "max_yaw", m->tracking.max_yaw);
    print_value("tracking", "saturated_fraction", m->tracking.saturated_fraction);
    return status == QS_OK ? 0 : 3;
}
