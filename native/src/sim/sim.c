/* sim.c - the sampled-data loop: the controller at its own rate with a zero-order hold, the plant
 * by fixed-step RK4 with an integer number of substeps per control period, every step recorded
 * (or every record_every-th) and the streaming metrics updated. */
#include "sim_internal.h"

static int is_finite(qs_real v)
{
    return v - v == 0;
}

static long control_ticks(const qs_sim_config *sim)
{
    return (long)(sim->duration * sim->control_rate_hz + QS_R(0.5));
}

static int config_valid(const qs_sim_config *sim)
{
    return is_finite(sim->duration) && sim->duration > 0 && is_finite(sim->control_rate_hz)
           && sim->control_rate_hz > 0 && sim->substeps >= 1 && control_ticks(sim) >= 1;
}

size_t qs_record_count(const qs_sim_config *sim, size_t record_every)
{
    size_t steps;
    if (!config_valid(sim) || record_every == 0)
        return 0;
    steps = (size_t)control_ticks(sim) * (size_t)sim->substeps;
    return steps / record_every + 1;
}

/* Classical fourth-order Runge-Kutta over [t, t + h], input and turbulence held, disturbances
 * and gust at t, t + h/2, t + h. */
static void rk4_step(const qs_scenario *sc, qs_sinusoid_stepper *stepper,
                     const qs_wind_state *ws, qs_real t, qs_real h, qs_real x[12],
                     const qs_real input[4])
{
    qs_real k1[12], k2[12], k3[12], k4[12], tmp[12], gamma_0[6], gamma_half[6], gamma_1[6];
    qs_real wind_0[3] = {0, 0, 0}, wind_half[3] = {0, 0, 0}, wind_1[3] = {0, 0, 0};
    int i;
    qs_sinusoids_rk4(stepper, &sc->disturbance, gamma_0, gamma_half, gamma_1);
    if (ws->active) {
        qs_wind_eval(ws, &sc->wind, t, wind_0);
        if (sc->wind.gust.duration > 0) {   /* otherwise W is held over the step */
            qs_wind_eval(ws, &sc->wind, t + QS_R(0.5) * h, wind_half);
            qs_wind_eval(ws, &sc->wind, t + h, wind_1);
        } else {
            for (i = 0; i < 3; ++i)
                wind_half[i] = wind_1[i] = wind_0[i];
        }
    }
    qs_plant_derivative(&sc->plant, x, input, gamma_0, wind_0, k1);
    for (i = 0; i < 12; ++i) tmp[i] = x[i] + QS_R(0.5) * h * k1[i];
    qs_plant_derivative(&sc->plant, tmp, input, gamma_half, wind_half, k2);
    for (i = 0; i < 12; ++i) tmp[i] = x[i] + QS_R(0.5) * h * k2[i];
    qs_plant_derivative(&sc->plant, tmp, input, gamma_half, wind_half, k3);
    for (i = 0; i < 12; ++i) tmp[i] = x[i] + h * k3[i];
    qs_plant_derivative(&sc->plant, tmp, input, gamma_1, wind_1, k4);
    for (i = 0; i < 12; ++i)
        x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

/* The domain of the model: |theta|, |phi| < pi/2 and every state finite. */
static int state_status(const qs_real x[12])
{
    int i;
    for (i = 0; i < 12; ++i)
        if (!is_finite(x[i]))
            return QS_DOMAIN_NONFINITE;
    if (QS_FABS(x[QS_THETA]) >= QS_PI / 2 || QS_FABS(x[QS_PHI]) >= QS_PI / 2)
        return QS_DOMAIN_TILT;
    return QS_OK;
}

static int input_status(const qs_real input[4])
{
    int i;
    for (i = 0; i < 4; ++i)
        if (!is_finite(input[i]))
            return QS_DOMAIN_NONFINITE;
    return QS_OK;
}

static void metrics_init(qs_run_metrics *m, const qs_scenario *sc)
{
    const qs_set_points *ref = &sc->controller.reference;
    const qs_real *x0 = sc->sim.state0;
    qs_axis_metrics_init(&m->x, ref->x_d, x0[QS_X]);
    qs_axis_metrics_init(&m->y, ref->y_d, x0[QS_Y]);
    qs_axis_metrics_init(&m->z, ref->z_d, x0[QS_Z]);
    qs_axis_metrics_init(&m->psi, ref->psi_d, x0[QS_PSI]);
    qs_control_metrics_init(&m->u, sc->plant.m * sc->plant.g);
    qs_control_metrics_init(&m->tau_theta, 0);
    qs_control_metrics_init(&m->tau_phi, 0);
    qs_control_metrics_init(&m->tau_psi, 0);
}

static void metrics_update(qs_run_metrics *m, qs_real t, const qs_real x[12], const qs_real in[4])
{
    qs_axis_metrics_update(&m->x, t, x[QS_X]);
    qs_axis_metrics_update(&m->y, t, x[QS_Y]);
    qs_axis_metrics_update(&m->z, t, x[QS_Z]);
    qs_axis_metrics_update(&m->psi, t, x[QS_PSI]);
    qs_control_metrics_update(&m->u, t, in[QS_U]);
    qs_control_metrics_update(&m->tau_theta, t, in[QS_TAU_THETA]);
    qs_control_metrics_update(&m->tau_phi, t, in[QS_TAU_PHI]);
    qs_control_metrics_update(&m->tau_psi, t, in[QS_TAU_PSI]);
}

static void metrics_finish(const qs_run_metrics *m, qs_run_metrics_result *out)
{
    qs_axis_metrics_finish(&m->x, &out->x);
    qs_axis_metrics_finish(&m->y, &out->y);
    qs_axis_metrics_finish(&m->z, &out->z);
    qs_axis_metrics_finish(&m->psi, &out->psi);
    qs_control_metrics_finish(&m->u, &out->u);
    qs_control_metrics_finish(&m->tau_theta, &out->tau_theta);
    qs_control_metrics_finish(&m->tau_phi, &out->tau_phi);
    qs_control_metrics_finish(&m->tau_psi, &out->tau_psi);
}

static void write_record(qs_record *rec, qs_real t, const qs_real x[12], const qs_real in[4],
                         const qs_real diag[12], const qs_real wind[3])
{
    int i;
    rec->t = t;
    for (i = 0; i < 12; ++i) rec->state[i] = x[i];
    for (i = 0; i < 4; ++i) rec->input[i] = in[i];
    for (i = 0; i < 12; ++i) rec->diag[i] = diag[i];
    for (i = 0; i < 3; ++i) rec->wind[i] = wind[i];
}

/* Whether a record is written before the next control tick (steps i .. i + substeps - 1),
 * so that the controller's diagnostics of the tick at step i are wanted. */
static int records_until_tick(const qs_record *records, size_t record_every, size_t i,
                              size_t substeps)
{
    size_t next;
    if (!records || record_every == 0)
        return 0;
    next = (i + record_every - 1) / record_every * record_every;
    return next < i + substeps;
}

/* Measurement noise: one stream per state component, from the run's seed. */
typedef struct {
    qs_rng rng[12];
    int any;
} noise_state;

static void noise_init(noise_state *ns, const qs_noise_params *p, uint64_t seed)
{
    int i;
    ns->any = 0;
    for (i = 0; i < 12; ++i) {
        qs_rng_init(&ns->rng[i], seed, (uint32_t)(QS_STREAM_NOISE + i));
        ns->any |= p->std[i] != 0 || p->bias[i] != 0;
    }
}

/* What the controller sees: truth + bias + N(0, std^2); the truth is what is recorded. */
static void measure(noise_state *ns, const qs_noise_params *p, const qs_real x[12],
                    qs_real meas[12])
{
    int i;
    for (i = 0; i < 12; ++i) {
        meas[i] = x[i] + p->bias[i];
        if (p->std[i] != 0)
            meas[i] += p->std[i] * (qs_real)qs_rng_normal(&ns->rng[i]);
    }
}

/* Runs one scenario. records may be NULL (metrics only); otherwise it must hold
 * qs_record_count(&scenario->sim, record_every) records. Returns the summary's status. */
int qs_simulate(const qs_scenario *sc, qs_record *records, size_t capacity,
                size_t record_every, qs_run_summary *summary)
{
    const qs_sim_config *sim = &sc->sim;
    qs_controller_memory memory;
    qs_run_metrics metrics;
    qs_wind_state wind;
    qs_sinusoid_stepper stepper;
    noise_state noise;
    qs_real x[12], meas[12], input[4] = {0, 0, 0, 0}, diag[12] = {0}, w_now[3];
    qs_real h, control_dt;
    size_t steps, i, n_records = 0, wind_every;
    int status = QS_OK, j;

    summary->n_records = summary->n_steps = 0;
    summary->fail_time = 0;
    for (j = 0; j < 12; ++j) summary->fail_state[j] = 0;
    if (!config_valid(sim)) {
        summary->status = QS_ERROR_CONFIG;
        return QS_ERROR_CONFIG;
    }
    if (records && (record_every == 0 || capacity < qs_record_count(sim, record_every))) {
        summary->status = QS_ERROR_CAPACITY;
        return QS_ERROR_CAPACITY;
    }
    control_dt = 1 / sim->control_rate_hz;
    h = control_dt / (qs_real)sim->substeps;
    steps = (size_t)control_ticks(sim) * (size_t)sim->substeps;
    for (j = 0; j < 12; ++j) x[j] = sim->state0[j];
    qs_controller_reset(&memory);
    metrics_init(&metrics, sc);
    qs_wind_init(&wind, &sc->wind, sc->seed, x);
    wind_every = sc->wind.update_hz > 0 ? (size_t)(1 / (h * sc->wind.update_hz) + QS_R(0.5)) : 1;
    if (wind_every < 1)
        wind_every = 1;
    qs_sinusoid_stepper_init(&stepper, &sc->disturbance, h);
    noise_init(&noise, &sc->noise, sc->seed);

    for (i = 0; i <= steps; ++i) {
        const qs_real t = (qs_real)i * h;
        status = state_status(x);
        if (status == QS_OK && i % (size_t)sim->substeps == 0) {
            const qs_real *seen = x;
            if (noise.any) {
                measure(&noise, &sc->noise, x, meas);
                seen = meas;
            }
            status = qs_controller_update(&sc->controller, &memory, t, control_dt, seen, input,
                                          records_until_tick(records, record_every, i,
                                                             (size_t)sim->substeps)
                                          ? diag : NULL);
            if (status == QS_OK)
                status = input_status(input);
        }
        if (records && n_records < capacity && (i % record_every == 0 || status != QS_OK)) {
            qs_wind_eval(&wind, &sc->wind, t, w_now);
            write_record(&records[n_records++], t, x, input, diag, w_now);
        }
        if (status != QS_OK) {
            summary->fail_time = t;
            for (j = 0; j < 12; ++j) summary->fail_state[j] = x[j];
            break;
        }
        metrics_update(&metrics, t, x, input);
        if (i == steps)
            break;
        rk4_step(sc, &stepper, &wind, t, h, x, input);
        if ((i + 1) % wind_every == 0)
            qs_wind_step(&wind, &sc->wind, x, (qs_real)wind_every * h);
        summary->n_steps += 1;
    }
    metrics_finish(&metrics, &summary->metrics);
    summary->n_records = n_records;
    summary->status = status;
    return status;
}
