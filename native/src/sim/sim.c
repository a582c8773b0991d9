/* sim.c - the sampled-data loop: the controller at its own rate with a zero-order hold, the plant
 * by fixed-step RK4 with an integer number of substeps per control period, every step recorded
 * (or every record_every-th) and the streaming metrics updated. */
#include "sim_internal.h"
#include "lanes_levels.h"
#include "../lanes/metrics_lane.h"
#include "../lanes/paper_plant_lane.h"
#include "../lanes/rigid_body_lane.h"

static int is_finite(qs_real v)
{
    return v - v == 0;
}

long qs_sim_control_ticks(const qs_sim_config *sim)
{
    return (long)(sim->duration * sim->control_rate_hz + QS_R(0.5));
}

int qs_sim_config_valid(const qs_sim_config *sim)
{
    return is_finite(sim->duration) && sim->duration > 0 && is_finite(sim->control_rate_hz)
           && sim->control_rate_hz > 0 && sim->substeps >= 1 && qs_sim_control_ticks(sim) >= 1;
}

size_t qs_record_count(const qs_sim_config *sim, size_t record_every)
{
    size_t steps;
    if (!qs_sim_config_valid(sim) || record_every == 0)
        return 0;
    steps = (size_t)qs_sim_control_ticks(sim) * (size_t)sim->substeps;
    return steps / record_every + 1;
}


/* The wind at t, t + h/2 and t + h of a plant step: zeros without wind, held over the step
 * without a gust (the turbulence is held between its own steps). */
void qs_sim_step_winds(const qs_wind_state *ws, const qs_wind_config *w, qs_real t, qs_real h,
                       qs_real wind[3][3])
{
    int i, j;
    for (j = 0; j < 3; ++j)
        for (i = 0; i < 3; ++i)
            wind[j][i] = 0;
    if (!ws->active)
        return;
    qs_wind_eval(ws, w, t, wind[0]);
    if (w->gust.duration > 0) {
        qs_wind_eval(ws, w, t + QS_R(0.5) * h, wind[1]);
        qs_wind_eval(ws, w, t + h, wind[2]);
    } else {
        for (i = 0; i < 3; ++i)
            wind[1][i] = wind[2][i] = wind[0][i];
    }
}

/* A summary before its flight: nothing flown, no failure. */
void qs_sim_summary_start(qs_run_summary *summary)
{
    int j;
    summary->n_records = summary->n_steps = 0;
    summary->fail_time = 0;
    for (j = 0; j < 12; ++j) summary->fail_state[j] = 0;
    for (j = 0; j < 8; ++j) summary->fail_rotor_speed[j] = 0;
}

/* A flight's start from its initial state x: the command held before the first tick (zeros) and
 * the plant input (the rigid body's rotors: their speeds). */
void qs_sim_flight_start(const qs_scenario *sc, const qs_real *x, qs_held_command *held,
                         qs_real plant_input[8])
{
    const int rotors = sc->plant_model == QS_PLANT_RIGID_BODY ? sc->vehicle.rotors.n_rotors : 0;
    int j;
    for (j = 0; j < 8; ++j) plant_input[j] = j < rotors ? x[QS_RB_ROTOR + j] : 0;
    for (j = 0; j < 4; ++j) held->input[j] = 0;
    for (j = 0; j < 3; ++j) held->moment[j] = 0;
    for (j = 0; j < 12; ++j) held->diag[j] = 0;
    held->saturated = 0;
}

/* What a summary keeps of a flight that left the domain at t: the time, the paper 12-state and
 * the rigid body's rotor speeds. */
void qs_sim_summary_exit(qs_run_summary *summary, const qs_scenario *sc, qs_real t,
                         const qs_real *x, const qs_real paper[12])
{
    const int rotors = sc->plant_model == QS_PLANT_RIGID_BODY ? sc->vehicle.rotors.n_rotors : 0;
    int j;
    summary->fail_time = t;
    for (j = 0; j < 12; ++j) summary->fail_state[j] = paper[j];
    for (j = 0; j < rotors; ++j) summary->fail_rotor_speed[j] = x[QS_RB_ROTOR + j];
}

/* Classical fourth-order Runge-Kutta over [t, t + h] on the plant's states, input and
 * turbulence held, disturbances and gust at t, t + h/2, t + h: each plant by its step over the
 * lane type at one lane (lanes/paper_plant_lane.h, lanes/rigid_body_lane.h: the lane kernels'
 * steps). */
static void rk4_step(const qs_scenario *sc, qs_sinusoid_stepper *stepper,
                     const qs_wind_state *ws, qs_real t, qs_real h, qs_real *x,
                     const qs_real input[8])
{
    qs_real gamma_0[6], gamma_half[6], gamma_1[6], wind[3][3];
    qs_sinusoids_rk4(stepper, &sc->disturbance, gamma_0, gamma_half, gamma_1);
    qs_sim_step_winds(ws, &sc->wind, t, h, wind);
    if (sc->plant_model != QS_PLANT_RIGID_BODY) {
        qs_plant_lanes p;
        qs_plant_lanes_gather(&p, &sc->plant, sizeof sc->plant, 1);
        qs_lane_paper_rk4(&p, h, input, gamma_0, gamma_half, gamma_1, wind[0], wind[1], wind[2],
                          NULL, x);
    } else {
        qs_rigid_body_lanes p;
        qs_rigid_body_lanes_gather(&p, &sc->vehicle, sizeof sc->vehicle, 1);
        qs_lane_rigid_body_rk4(&p, h, input, gamma_0, gamma_half, gamma_1, wind[0], wind[1],
                               wind[2], x);
    }
}

static int input_status(const qs_real *input, int n)
{
    int i;
    for (i = 0; i < n; ++i)
        if (!is_finite(input[i]))
            return QS_DOMAIN_NONFINITE;
    return QS_OK;
}

void qs_sim_metrics_init(qs_run_metrics *m, const qs_scenario *sc, const qs_setpoint *sp)
{
    const qs_real *x0 = sc->sim.state0;
    const qs_real hover = sc->plant_model == QS_PLANT_RIGID_BODY
                          ? sc->vehicle.mass * sc->vehicle.g : sc->plant.m * sc->plant.g;
    qs_axis_metrics_init(&m->x, sp->position[0], x0[QS_X]);
    qs_axis_metrics_init(&m->y, sp->position[1], x0[QS_Y]);
    qs_axis_metrics_init(&m->z, sp->position[2], x0[QS_Z]);
    qs_axis_metrics_init(&m->psi, sp->yaw, x0[QS_PSI]);
    qs_control_metrics_init(&m->u, hover);
    qs_control_metrics_init(&m->tau_theta, 0);
    qs_control_metrics_init(&m->tau_phi, 0);
    qs_control_metrics_init(&m->tau_psi, 0);
    qs_tracking_metrics_init(&m->tracking);
}

/* qs_run_metrics_lanes_update (lanes/metrics_lane.h) at one lane, on the scalar structs */
void qs_sim_metrics_update(qs_run_metrics *m, qs_real t, const qs_real x[12],
                           const qs_setpoint *sp, const qs_real in[4])
{
    qs_run_metrics_lanes_update(m, t, x, sp->position, sp->yaw, in);
}

void qs_sim_metrics_finish(const qs_run_metrics *m, qs_run_metrics_result *out)
{
    qs_axis_metrics_finish(&m->x, &out->x);
    qs_axis_metrics_finish(&m->y, &out->y);
    qs_axis_metrics_finish(&m->z, &out->z);
    qs_axis_metrics_finish(&m->psi, &out->psi);
    qs_control_metrics_finish(&m->u, &out->u);
    qs_control_metrics_finish(&m->tau_theta, &out->tau_theta);
    qs_control_metrics_finish(&m->tau_phi, &out->tau_phi);
    qs_control_metrics_finish(&m->tau_psi, &out->tau_psi);
    qs_tracking_metrics_finish(&m->tracking, &m->x, &m->y, &m->z, &out->tracking);
}

void qs_sim_write_record(qs_record *rec, const qs_scenario *sc, qs_real t, const qs_real *x,
                         const qs_real paper[12], const qs_held_command *held,
                         const qs_setpoint *sp, const qs_real wind[3])
{
    int i;
    rec->t = t;
    for (i = 0; i < 12; ++i) rec->state[i] = paper[i];
    for (i = 0; i < 4; ++i) rec->input[i] = held->input[i];
    for (i = 0; i < 12; ++i) rec->diag[i] = held->diag[i];
    for (i = 0; i < 3; ++i) rec->wind[i] = wind[i];
    for (i = 0; i < 3; ++i) rec->reference[i] = sp->position[i];
    rec->reference[3] = sp->yaw;
    if (sc->plant_model == QS_PLANT_RIGID_BODY) {
        const int rotors = sc->vehicle.rotors.n_rotors;
        for (i = 0; i < 3; ++i) rec->moment[i] = held->moment[i];
        for (i = 0; i < 8; ++i) rec->rotor_speed[i] = i < rotors ? x[QS_RB_ROTOR + i] : 0;
        for (i = 0; i < 4; ++i) rec->quaternion[i] = x[QS_RB_Q + i];
        rec->saturated = (qs_real)held->saturated;
    } else {   /* the paper's plant has none of these: zeros */
        for (i = 0; i < 3; ++i) rec->moment[i] = 0;
        for (i = 0; i < 8; ++i) rec->rotor_speed[i] = 0;
        for (i = 0; i < 4; ++i) rec->quaternion[i] = 0;
        rec->saturated = 0;
    }
}

/* Whether a record is written before the next control tick (steps i .. i + substeps - 1),
 * so that the controller's diagnostics of the tick at step i are wanted. */
int qs_sim_records_until_tick(const qs_record *records, size_t record_every, size_t i,
                              size_t substeps)
{
    size_t next;
    if (!records || record_every == 0)
        return 0;
    next = (i + record_every - 1) / record_every * record_every;
    return next < i + substeps;
}

/* The tick log's entry of one control tick: what the controller was given and what it returned. */
static void log_tick(qs_tick_record *tick, const qs_scenario *sc, qs_real t, qs_real dt,
                     const qs_measurement *seen, const qs_setpoint *sp, const qs_command *command,
                     const qs_held_command *held, const qs_real plant_input[8], int status)
{
    const int rotors = sc->plant_model == QS_PLANT_RIGID_BODY ? sc->vehicle.rotors.n_rotors : 0;
    int i;
    tick->t = t;
    tick->dt = dt;
    tick->measurement = *seen;
    tick->setpoint = *sp;
    tick->command = *command;
    for (i = 0; i < 12; ++i) tick->diag[i] = held->diag[i];
    for (i = 0; i < 3; ++i) tick->moment[i] = rotors ? held->moment[i] : 0;
    for (i = 0; i < 8; ++i) tick->rotor_speed[i] = i < rotors ? plant_input[i] : 0;
    tick->status = status;
    tick->saturated = held->saturated;
}

/* What the controller sees at a tick: the plant's measurement (with the accelerometer's reading
 * under the held input when the controller wants it), through the sensor model when it has
 * noise. Returns truth or noisy. */
const qs_measurement *qs_sim_measure(const qs_scenario *sc, qs_sensor_state *sensor, qs_real t,
                                     const qs_real *x, const qs_real plant_input[8],
                                     const qs_wind_state *wind, qs_measurement *truth,
                                     qs_measurement *noisy)
{
    qs_plant_measure(sc, x, qs_controller_reads_rotation(sc->controller.kind), truth);
    return qs_sim_sense(sc, sensor, t, x, plant_input, wind, truth, noisy);
}

/* The same from the plant's ideal measurement truth at x (qs_plant_measure's, which the lane
 * kernels compute over lanes): the accelerometer's reading into truth when the controller wants
 * it, then the sensor model when it has noise. Returns truth or noisy. */
const qs_measurement *qs_sim_sense(const qs_scenario *sc, qs_sensor_state *sensor, qs_real t,
                                   const qs_real *x, const qs_real plant_input[8],
                                   const qs_wind_state *wind, qs_measurement *truth,
                                   qs_measurement *noisy)
{
    const qs_controller_params *ctl = &sc->controller;
    if (ctl->wants_specific_force) {
        qs_real gamma[6], w_now[3];
        qs_sinusoids_eval(&sc->disturbance, t, 0, gamma);
        qs_wind_eval(wind, &sc->wind, t, w_now);
        qs_plant_specific_force(sc, x, plant_input, gamma, w_now, truth->specific_force);
    }
    if (!sensor->any)
        return truth;
    qs_sensor_measure(sensor, &sc->noise, sc->plant_model,
                      qs_controller_reads_rotation(ctl->kind), truth, noisy);
    return noisy;
}

/* One control tick: measure, update the controller, turn its command into the plant input, and
 * log it when tick is not NULL. Returns the status. */
int qs_sim_control_tick(const qs_scenario *sc, qs_controller_memory *memory,
                        qs_sensor_state *sensor, qs_real t, qs_real dt, const qs_real *x,
                        const qs_setpoint *sp, const qs_wind_state *wind, int want_diag,
                        qs_real plant_input[8], qs_held_command *held, qs_tick_record *tick)
{
    qs_measurement truth, noisy;
    const qs_measurement *seen = qs_sim_measure(sc, sensor, t, x, plant_input, wind, &truth,
                                                &noisy);
    return qs_sim_control_tick_seen(sc, memory, t, dt, seen, sp, want_diag, plant_input, held,
                                    tick);
}

/* The same tick from what the controller sees (qs_sim_measure's or qs_sim_sense's). */
int qs_sim_control_tick_seen(const qs_scenario *sc, qs_controller_memory *memory, qs_real t,
                             qs_real dt, const qs_measurement *seen, const qs_setpoint *sp,
                             int want_diag, qs_real plant_input[8], qs_held_command *held,
                             qs_tick_record *tick)
{
    const qs_controller_params *ctl = &sc->controller;
    const int rigid = sc->plant_model == QS_PLANT_RIGID_BODY;
    qs_command command = {QS_COMMAND_EULER, 0, {0, 0, 0}};
    int status;

    status = qs_controller_update(ctl, memory, t, dt, seen, sp, &command,
                                  want_diag || tick ? held->diag : NULL);
    if (status != QS_OK) {
        if (tick)
            log_tick(tick, sc, t, dt, seen, sp, &command, held, plant_input, status);
        return status;
    }
    if (rigid) {
        held->saturated = qs_command_to_rotor_speeds(ctl, seen, &command, held->moment,
                                                     plant_input);
        held->input[QS_U] = command.thrust;
        if (command.kind == QS_COMMAND_EULER) {
            held->input[QS_TAU_THETA] = command.torque[0];
            held->input[QS_TAU_PHI] = command.torque[1];
            held->input[QS_TAU_PSI] = command.torque[2];
        } else {
            qs_euler_accel_from_moment(ctl->model.inertia, seen, command.torque,
                                       &held->input[QS_TAU_THETA]);
        }
        status = input_status(plant_input, sc->vehicle.rotors.n_rotors);
    } else {
        qs_command_to_paper_input(ctl, seen, &command, plant_input);
        held->input[QS_U] = plant_input[QS_U];
        held->input[QS_TAU_THETA] = plant_input[QS_TAU_THETA];
        held->input[QS_TAU_PHI] = plant_input[QS_TAU_PHI];
        held->input[QS_TAU_PSI] = plant_input[QS_TAU_PSI];
    }
    if (tick)
        log_tick(tick, sc, t, dt, seen, sp, &command, held, plant_input, QS_OK);
    if (status == QS_OK)
        status = input_status(held->input, 4);
    return status;
}

/* Plant steps between turbulence updates (at least 1). */
size_t qs_sim_wind_every(const qs_scenario *sc, qs_real h)
{
    const size_t every = sc->wind.update_hz > 0
                         ? (size_t)(1 / (h * sc->wind.update_hz) + QS_R(0.5)) : 1;
    return every < 1 ? 1 : every;
}

size_t qs_tick_count(const qs_sim_config *sim)
{
    return qs_sim_config_valid(sim) ? (size_t)qs_sim_control_ticks(sim) + 1 : 0;
}

/* Runs one scenario. records may be NULL (metrics only); otherwise it must hold
 * qs_record_count(&scenario->sim, record_every) records. Returns the summary's status. A flight
 * the lane kernels cover flies in the batch kernel at one lane (lanes/fly_lanes.h, the same bits
 * as the loop below, which logs ticks and checks what the kernel is given). */
int qs_simulate(const qs_scenario *sc, qs_record *records, size_t capacity,
                size_t record_every, qs_run_summary *summary)
{
    if (qs_lanes_cover(sc)
        && (!records || (record_every > 0 && capacity >= qs_record_count(&sc->sim,
                                                                         record_every)))) {
        qs_lanes_fly_scalar(&sc, 1, &records, capacity, record_every, &summary);
        return summary->status;
    }
    return qs_simulate_ticks(sc, records, capacity, record_every, NULL, 0, summary);
}

/* The same, logging every control tick into ticks when it is not NULL (then it must hold
 * qs_tick_count(&scenario->sim) entries; summary->n_steps tells how many were flown). */
int qs_simulate_ticks(const qs_scenario *sc, qs_record *records, size_t capacity,
                      size_t record_every, qs_tick_record *ticks, size_t tick_capacity,
                      qs_run_summary *summary)
{
    const qs_sim_config *sim = &sc->sim;
    qs_controller_memory memory;
    qs_run_metrics metrics;
    qs_wind_state wind;
    qs_sinusoid_stepper stepper;
    qs_sensor_state sensor;
    qs_setpoint sp;
    qs_held_command held;
    qs_real x[QS_PLANT_MAX_STATE], paper_buffer[12], plant_input[8], w_now[3];
    const qs_real *paper;
    qs_real h, control_dt;
    size_t steps, i, n_records = 0, wind_every;
    int status = QS_OK, drift = QS_OK;

    qs_sim_summary_start(summary);
    if (!qs_sim_config_valid(sim) || !qs_plant_valid(sc)) {
        summary->status = QS_ERROR_CONFIG;
        return QS_ERROR_CONFIG;
    }
    if ((records && (record_every == 0 || capacity < qs_record_count(sim, record_every)))
        || (ticks && tick_capacity < qs_tick_count(sim))) {
        summary->status = QS_ERROR_CAPACITY;
        return QS_ERROR_CAPACITY;
    }
    control_dt = 1 / sim->control_rate_hz;
    h = control_dt / (qs_real)sim->substeps;
    steps = (size_t)qs_sim_control_ticks(sim) * (size_t)sim->substeps;
    qs_plant_initial_state(sc, x);
    qs_sim_flight_start(sc, x, &held, plant_input);
    qs_controller_reset(&memory);
    qs_reference_eval(&sc->reference, 0, &sp);
    qs_sim_metrics_init(&metrics, sc, &sp);
    qs_wind_init(&wind, &sc->wind, sc->seed, qs_plant_velocity(sc, x));
    wind_every = qs_sim_wind_every(sc, h);
    qs_sinusoid_stepper_init(&stepper, &sc->disturbance, h);
    qs_sensor_init(&sensor, &sc->noise, sc->seed);

    for (i = 0; i <= steps; ++i) {
        const qs_real t = (qs_real)i * h;
        paper = qs_plant_paper_state(sc, x, paper_buffer);
        if (i > 0 && sc->reference.kind != QS_REFERENCE_SETPOINT)   /* a set-point is constant */
            qs_reference_eval(&sc->reference, t, &sp);
        if (status == QS_OK)   /* the state's own domain first, then the last step's drift */
            status = qs_plant_status(sc, x);
        if (status == QS_OK)
            status = drift;
        if (status == QS_OK && i % (size_t)sim->substeps == 0) {
            status = qs_sim_control_tick(sc, &memory, &sensor, t, control_dt, x, &sp, &wind,
                                  qs_sim_records_until_tick(records, record_every, i,
                                                     (size_t)sim->substeps),
                                  plant_input, &held,
                                  ticks ? &ticks[i / (size_t)sim->substeps] : NULL);
            metrics.tracking.ticks += 1;
            metrics.tracking.saturated_ticks += held.saturated;
        }
        if (records && n_records < capacity && (i % record_every == 0 || status != QS_OK)) {
            qs_wind_eval(&wind, &sc->wind, t, w_now);
            qs_sim_write_record(&records[n_records++], sc, t, x, paper, &held, &sp, w_now);
        }
        if (status != QS_OK) {
            qs_sim_summary_exit(summary, sc, t, x, paper);
            break;
        }
        qs_sim_metrics_update(&metrics, t, paper, &sp, held.input);
        if (i == steps)
            break;
        rk4_step(sc, &stepper, &wind, t, h, x, plant_input);
        drift = qs_plant_after_step(sc, x);
        if ((i + 1) % wind_every == 0)
            qs_wind_step(&wind, &sc->wind, qs_plant_velocity(sc, x), (qs_real)wind_every * h);
        summary->n_steps += 1;
    }
    qs_sim_metrics_finish(&metrics, &summary->metrics);
    summary->n_records = n_records;
    summary->status = status;
    return status;
}
