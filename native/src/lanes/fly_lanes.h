/* fly_lanes.h - the batch kernel: up to QS_W flights of one plant model (the paper's plant, or the
 * rigid body with one rotor count) and one controller flown side by side, one per lane
 * (docs/lanes.md). Included once per ISA level by sim/lanes_<level>.c with QS_W and
 * QS_LANES_ENTRY defined (and that level's target). The loop is sim.c's qs_simulate_ticks, step
 * for step and in the same order of operations. Over lanes: the plant's RK4 step (with the rigid
 * body's renormalisation after it), the Table 1 stepper and the domain check
 * (lanes/paper_plant_lane.h, rigid_body_lane.h, sinusoids_lane.h); the ideal measurement; every
 * controller (paper_laws_lane.h, se3_lane.h, pid_lane.h, sta_lane.h) with the mixer
 * (mixer_lane.h) and the command's conversions (euler_lane.h); the periodic references
 * (reference_lane.h); the streaming metrics (metrics_lane.h, one update per step). Per flight,
 * through the very functions qs_simulate calls (sim_internal.h): the piecewise references, the
 * turbulence at its own rate, the sensor model and the accelerometer, the records and the exits.
 * So a flight's result is the same bits whatever the width, the level and its neighbours in the
 * group. A flight that leaves the domain records its status, time and state as qs_simulate does
 * and stops counting (its metrics taken out of its lane then, the others' at the end); its lane
 * goes on computing unread values until the group ends. */
#include "../sim/sim_internal.h"
#include "metrics_lane.h"
#include "paper_laws_lane.h"
#include "paper_plant_lane.h"
#include "pid_lane.h"
#include "mixer_lane.h"
#include "reference_lane.h"
#include "rigid_body_lane.h"
#include "se3_lane.h"
#include "sinusoids_lane.h"
#include "sta_lane.h"

#ifndef QS_LANES_ENTRY
#error "QS_LANES_ENTRY names the kernel of this level (sim/lanes_<level>.c)"
#endif

/* What a group keeps per flight outside the lane vectors. */
typedef struct {
    const qs_scenario *sc;
    qs_controller_memory memory;
    qs_run_metrics metrics;
    qs_wind_state wind;
    qs_sensor_state sensor;
    qs_setpoint sp;
    qs_held_command held;
    qs_real input[8];
    size_t wind_every, n_records;
    qs_record *records;
    qs_run_summary *summary;
    int status;
} lane_flight;

/* The Table 1 disturbances of every lane's plant, stepped over RK4 (sim/paper_plant.c's stepper
 * at W lanes). */
typedef struct {
    qs_lane amplitude[6], omega[6], phase[6];
    qs_lane sin_half[6], cos_half[6], sin_full[6], cos_full[6], sin_now[6], cos_now[6];
    qs_lane h;
    long step;
} lane_stepper;

static void stepper_init(lane_stepper *st, const lane_flight *f, int count, qs_real h)
{
    int i, k;
    for (i = 0; i < 6; ++i) {
        st->amplitude[i] = st->omega[i] = st->phase[i] = qs_lane_splat(0);
        for (k = 0; k < QS_W; ++k) {
            const qs_sinusoids *d = &f[k < count ? k : 0].sc->disturbance;
            qs_lane_set(&st->amplitude[i], k, d->amplitude[i]);
            qs_lane_set(&st->omega[i], k, d->omega[i]);
            qs_lane_set(&st->phase[i], k, d->phase[i]);
        }
    }
    st->h = qs_lane_splat(h);
    st->step = 0;
    qs_lane_sinusoids_rotations(st->omega, st->h, st->sin_half, st->cos_half, st->sin_full,
                                st->cos_full);
    qs_lane_sinusoids_sync(st->omega, st->phase, 0, st->h, st->sin_now, st->cos_now);
}

static void stepper_rk4(lane_stepper *st, qs_lane at_t[6], qs_lane at_half[6],
                        qs_lane at_full[6])
{
    qs_lane_sinusoids_rk4(st->amplitude, st->sin_now, st->cos_now, st->sin_half, st->cos_half,
                          st->sin_full, st->cos_full, at_t, at_half, at_full);
    st->step += 1;
    if (st->step % QS_SINUSOID_RESYNC == 0)
        qs_lane_sinusoids_sync(st->omega, st->phase, st->step, st->h, st->sin_now, st->cos_now);
}

/* Lane k of the state (n reals) as the scalar core holds it. */
static void state_of_lane(const qs_lane *x, int n, int k, qs_real *out)
{
    int i;
    for (i = 0; i < n; ++i)
        out[i] = qs_lane_get(x[i], k);
}

/* The wind of every lane at t, t + h/2 and t + h of a step (sim.c's qs_sim_step_winds, flight
 * by flight). */
static void winds_of_step(const lane_flight *f, int count, const int active[QS_W], qs_real t,
                          qs_real h, qs_lane wind[3][3])
{
    int i, j, k;
    for (j = 0; j < 3; ++j)
        for (i = 0; i < 3; ++i)
            wind[j][i] = qs_lane_splat(0);
    for (k = 0; k < count; ++k) {
        qs_real w[3][3];
        if (!active[k] || !f[k].wind.active)
            continue;
        qs_sim_step_winds(&f[k].wind, &f[k].sc->wind, t, h, w);
        for (j = 0; j < 3; ++j)
            for (i = 0; i < 3; ++i)
                qs_lane_set(&wind[j][i], k, w[j][i]);
    }
}

/* The plant of a group over lanes: the paper's (12 states, 4 inputs) or the rigid body
 * (QS_RB_ROTOR + n_rotors states, n_rotors rotor-speed commands), with the rigid body's
 * quaternion drift of the last step per lane (sim.c's `drift`). */
typedef struct {
    int rigid, n_state, n_input, velocity;   /* velocity: the index of v in the state */
    qs_plant_params paper_params[QS_W];
    qs_plant_lanes paper;
    qs_rigid_body_params vehicles[QS_W];
    qs_rigid_body_lanes body;
    int drift[QS_W];
} lane_plant;

/* The plant of the group f[0 .. QS_W) (lanes from count on repeat the first flight) and every
 * lane's initial state (qs_plant_initial_state), with each flight's held command and plant input
 * before the first tick (qs_sim_flight_start). */
static void plant_init(lane_plant *pl, lane_flight f[QS_W], qs_lane *x)
{
    const qs_scenario *first = f[0].sc;
    int i, k;
    pl->rigid = first->plant_model == QS_PLANT_RIGID_BODY;
    pl->n_state = qs_plant_state_size(first);
    pl->n_input = pl->rigid ? first->vehicle.rotors.n_rotors : 4;
    pl->velocity = pl->rigid ? QS_RB_V : QS_X_DOT;
    for (i = 0; i < QS_PLANT_MAX_STATE; ++i)
        x[i] = qs_lane_splat(0);
    for (k = 0; k < QS_W; ++k) {
        qs_real x0[QS_PLANT_MAX_STATE];
        pl->paper_params[k] = f[k].sc->plant;
        pl->vehicles[k] = f[k].sc->vehicle;
        pl->drift[k] = QS_OK;
        qs_plant_initial_state(f[k].sc, x0);
        for (i = 0; i < pl->n_state; ++i)
            qs_lane_set(&x[i], k, x0[i]);
        qs_sim_flight_start(f[k].sc, x0, &f[k].held, f[k].input);
    }
    if (pl->rigid)
        qs_rigid_body_lanes_gather(&pl->body, pl->vehicles, sizeof pl->vehicles[0], QS_W);
    else
        qs_plant_lanes_gather(&pl->paper, pl->paper_params, sizeof pl->paper_params[0], QS_W);
}

/* qs_plant_status at every lane, then the last step's drift where the state is in the domain
 * (sim.c's order). */
static void plant_status(const lane_plant *pl, const qs_lane *x, int status[QS_W])
{
    int k;
    if (!pl->rigid) {
        qs_lane_paper_status(x, status);
        return;
    }
    qs_lane_rigid_body_status(x, pl->body.n_rotors, pl->body.speed_min, pl->body.speed_max,
                              status);
    for (k = 0; k < QS_W; ++k)
        if (status[k] == QS_OK)
            status[k] = pl->drift[k];
}

/* The RK4 step of every lane (sim.c's rk4_step) and, on the rigid body, the renormalisation
 * after it (qs_plant_after_step). */
static void plant_step(lane_plant *pl, qs_lane h, const qs_lane input[8], qs_lane gamma[3][6],
                       qs_lane wind[3][3], qs_lane *x)
{
    qs_lane_mask within;
    int k;
    if (!pl->rigid) {
        qs_lane_paper_rk4(&pl->paper, h, input, gamma[0], gamma[1], gamma[2], wind[0], wind[1],
                          wind[2], x);
        return;
    }
    qs_lane_rigid_body_rk4(&pl->body, h, input, gamma[0], gamma[1], gamma[2], wind[0], wind[1],
                           wind[2], x);
    within = qs_lane_rigid_body_renormalise(x);
    for (k = 0; k < QS_W; ++k)
        pl->drift[k] = qs_lane_mask_get(within, k) ? QS_OK : QS_DOMAIN_ATTITUDE;
}

/* The controller of a group over lanes: the paper's laws on either plant
 * (lanes/paper_laws_lane.h), or SE(3), the PX4 cascade or the super-twisting controller on the
 * rigid body (lanes/se3_lane.h, pid_lane.h, sta_lane.h), with the mixer there (mixer_lane.h). */
typedef struct {
    qs_lane_law_params params;
    qs_lane_law_memory memory;
    qs_lane_se3_params se3;
    qs_lane_sta_params sta;
    qs_lane sta_position[3], sta_attitude[3];   /* the super-twisting integrals v */
    qs_lane_pid_params pid;
    qs_lane_pid_memory pid_memory;              /* qs_pid_reset: all zero */
    qs_lane_vehicle_model model;
    qs_lane_mixer mixer;
    qs_lane_reference reference;
    int reference_in_lanes;   /* the group's reference is evaluated over lanes into sp */
    qs_lane_setpoint sp;
    qs_lane input[4];    /* the command of the last tick in the paper's units (the paper plant's
                            input; the metrics' and records' command), lane by lane (the lanes
                            that left the domain at it hold unread values) */
    qs_lane moment[3];   /* the rigid body: the body moment of the last tick */
    qs_lane speed[8];    /* the rigid body: the rotor-speed commands of the last tick */
    qs_lane_mask saturated;
} lane_laws;

/* Whether the group's controller runs over lanes: every controller on either plant does (the
 * group shares the law's form and, on the rigid body, the mixer's rule: qs_lanes_group_fits); a
 * kind that is none of them ticks per flight, where qs_controller_update reports it. */
static int laws_in_lanes(const qs_scenario *sc)
{
    const int kind = sc->controller.kind;
    return kind == QS_CONTROLLER_FTSMC || kind == QS_CONTROLLER_NTSMC || kind == QS_CONTROLLER_SE3
           || kind == QS_CONTROLLER_STA || kind == QS_CONTROLLER_PID;
}

static void laws_init(lane_laws *laws, const lane_flight *f)
{
    int k;
    memset(laws, 0, sizeof *laws);   /* qs_controller_reset: all zero, not initialised */
    laws->reference_in_lanes = qs_lane_reference_covers(f[0].sc->reference.kind);
    for (k = 0; k < QS_W; ++k) {   /* the tail lanes repeat the first flight */
        const qs_controller_params *ctl = &f[k].sc->controller;
        if (ctl->kind == QS_CONTROLLER_SE3 || ctl->kind == QS_CONTROLLER_STA
            || ctl->kind == QS_CONTROLLER_PID) {
            qs_lane_se3_params_put(&laws->se3, k, &ctl->se3);
            qs_lane_sta_params_put(&laws->sta, k, &ctl->sta);
            qs_lane_pid_params_put(&laws->pid, k, &ctl->pid);
        } else {
            qs_lane_law_params_put(&laws->params, k, ctl);
        }
        qs_lane_reference_put(&laws->reference, k, &f[k].sc->reference);
        qs_lane_vehicle_model_put(&laws->model, k, &ctl->model);   /* the moments' inertia */
        qs_lane_mixer_put(&laws->mixer, k, &ctl->mixer);           /* no rotors: the paper's */
        qs_lane_setpoint_put(&laws->sp, k, &f[f[k].summary ? k : 0].sp);
    }
}

/* The rigid body's ideal measurement at every lane (qs_rigid_body_measure over lanes) and the
 * paper 12-state it contains (qs_plant_paper_state: position, Euler angles, velocity, Euler
 * rates), which the metrics, the records and the exits read. */
static void rigid_measure(const qs_lane *x, qs_lane_measurement *m, qs_lane paper[12])
{
    int i;
    qs_lane_rigid_body_measure(x, m);
    for (i = 0; i < 3; ++i) {
        paper[QS_X + i] = m->position[i];
        paper[QS_THETA + i] = m->euler[i];
        paper[QS_X_DOT + i] = m->velocity[i];
        paper[QS_THETA_DOT + i] = m->euler_rate[i];
    }
}

/* What the flights still flying see at a tick (sim.c's qs_sim_measure): the ideal measurement,
 * the paper plant's (truth NULL: qs_lane_paper_measure) or the rigid body's
 * qs_lane_rigid_body_measure (truth), then, per flight where there is noise or an accelerometer to read, qs_sim_measure or
 * qs_sim_sense on the flight's own state. */
static void tick_measurement(lane_flight *f, int count, const int active[QS_W], const qs_lane *x,
                             int n_state, const qs_lane_measurement *truth, qs_real t,
                             qs_lane_measurement *m)
{
    const int per_flight = f[0].sc->controller.wants_specific_force;
    int k;
    if (truth)
        *m = *truth;
    else
        qs_lane_paper_measure(x, qs_controller_reads_rotation(f[0].sc->controller.kind), m);
    for (k = 0; k < count; ++k) {
        qs_measurement ideal, noisy;
        qs_real xk[QS_PLANT_MAX_STATE];
        if (!active[k] || f[k].status != QS_OK || (!per_flight && !f[k].sensor.any))
            continue;
        state_of_lane(x, n_state, k, xk);
        if (truth) {
            qs_lane_measurement_get(truth, k, &ideal);
            qs_lane_measurement_put(m, k, qs_sim_sense(f[k].sc, &f[k].sensor, t, xk, f[k].input,
                                                       &f[k].wind, &ideal, &noisy));
        } else {
            qs_lane_measurement_put(m, k, qs_sim_measure(f[k].sc, &f[k].sensor, t, xk,
                                                         f[k].input, &f[k].wind, &ideal, &noisy));
        }
    }
}

/* The set-points of a tick into the controller's lanes (a set-point's were put once, a reference
 * over lanes is there already). */
static void tick_setpoints(lane_laws *laws, const lane_flight *f, int count,
                           const int active[QS_W])
{
    int k;
    for (k = 0; k < count && !laws->reference_in_lanes; ++k)
        if (active[k] && f[k].sc->reference.kind != QS_REFERENCE_SETPOINT)
            qs_lane_setpoint_put(&laws->sp, k, &f[k].sp);
}
/* A flight's command of a tick that went well (sim.c's qs_sim_control_tick_seen): the held command
 * in the paper's units and the plant's input, which on the rigid body (rigid) is the rotor
 * speeds, with the body moment and whether the mixer saturated. */
static void hold_command(const lane_laws *laws, lane_flight *fk, int k, int rigid, int n_rotors)
{
    int i;
    for (i = 0; i < 4; ++i)
        fk->held.input[i] = qs_lane_get(laws->input[i], k);
    if (rigid) {
        for (i = 0; i < n_rotors; ++i)
            fk->input[i] = qs_lane_get(laws->speed[i], k);
        for (i = 0; i < 3; ++i)
            fk->held.moment[i] = qs_lane_get(laws->moment[i], k);
        fk->held.saturated = qs_lane_mask_get(laws->saturated, k);
    } else {
        for (i = 0; i < 4; ++i)
            fk->input[i] = fk->held.input[i];
    }
}

/* One control tick of SE(3), PID or the super-twisting controller for the flights still flying
 * (sim.c's qs_sim_control_tick_seen): what each flight sees (tick_measurement), the controller,
 * the command in the paper's units (the paper plant's input) and, on the rigid body (truth not
 * NULL), the mixer over lanes; then per flight the held command and diagnostics, the plant input
 * and its finiteness. */
static void moment_tick(lane_laws *laws, lane_flight *f, int count, const int active[QS_W],
                        const qs_lane *x, const qs_lane_measurement *truth, int n_state,
                        int n_rotors, qs_real t, qs_real dt, int first, int want_diag)
{
    const qs_controller_params *ctl = &f[0].sc->controller;
    const int sta = ctl->kind == QS_CONTROLLER_STA, pid = ctl->kind == QS_CONTROLLER_PID;
    qs_lane_measurement m;
    qs_lane_command command;
    qs_lane_mask nonfinite;
    qs_lane diag[12];
    int i, k;
    tick_measurement(f, count, active, x, n_state, truth, t, &m);
    tick_setpoints(laws, f, count, active);
    if (sta)
        qs_lane_sta_update(&laws->sta, &laws->model, dt, &m, &laws->sp, laws->sta_position,
                           laws->sta_attitude, &command, want_diag ? diag : NULL);
    else if (pid)   /* first: the group's first tick (its flights start together) */
        qs_lane_pid_update(&laws->pid, &laws->model, &laws->mixer, &laws->pid_memory, first, dt,
                           &m, &laws->sp, &command, want_diag ? diag : NULL);
    else
        qs_lane_se3_update(&laws->se3, &laws->model, &m, &laws->sp, &command);
    for (i = 0; i < 3; ++i)
        laws->moment[i] = command.torque[i];
    laws->input[QS_U] = command.thrust;   /* qs_command_to_paper_input of a body moment */
    qs_lane_euler_accel_from_moment(laws->model.inertia, m.euler, m.euler_rate, laws->moment,
                                    &laws->input[QS_TAU_THETA]);
    nonfinite = qs_lane_nonfinite(laws->input, 4);
    if (truth) {   /* qs_command_to_rotor_speeds of a body moment */
        laws->saturated = qs_lane_mixer_allocate(&laws->mixer, command.thrust, laws->moment,
                                                 laws->speed);
        nonfinite |= qs_lane_nonfinite(laws->speed, n_rotors);
    }
    for (k = 0; k < count; ++k) {   /* SE(3) keeps no diagnostics: held.diag stays zero */
        lane_flight *fk = &f[k];
        if (!active[k] || fk->status != QS_OK)
            continue;
        if ((sta || pid) && want_diag)
            for (i = 0; i < 12; ++i)
                fk->held.diag[i] = qs_lane_get(diag[i], k);
        hold_command(laws, fk, k, truth != NULL, n_rotors);
        if (qs_lane_mask_get(nonfinite, k))
            fk->status = QS_DOMAIN_NONFINITE;
        fk->metrics.tracking.ticks += 1;
        fk->metrics.tracking.saturated_ticks += fk->held.saturated;
    }
}

/* One control tick of the paper's laws for the flights still flying (sim.c's
 * qs_sim_control_tick_seen): what each flight sees (tick_measurement), the domain check of
 * qs_controller_update_split, the law over lanes and, on the rigid body, the body moment of its
 * Euler-angle accelerations and the mixer over lanes (qs_command_to_rotor_speeds); then per flight
 * the held command and diagnostics, the plant input and its finiteness. */
static void laws_tick(lane_laws *laws, lane_flight *f, int count, const int active[QS_W],
                      const qs_lane *x, const qs_lane_measurement *truth, int n_state,
                      int n_rotors, qs_real t, qs_real dt, int want_diag)
{
    const qs_controller_params *ctl = &f[0].sc->controller;
    qs_lane_measurement m;
    qs_lane_command command;
    qs_lane diag[12];
    qs_lane_mask tilt, nonfinite;
    int status[QS_W], k;
    tick_measurement(f, count, active, x, n_state, truth, t, &m);
    tick_setpoints(laws, f, count, active);
    tilt = (qs_lane_abs(m.euler[0]) >= QS_PI / 2) | (qs_lane_abs(m.euler[1]) >= QS_PI / 2);
    if (ctl->kind == QS_CONTROLLER_FTSMC)
        qs_lane_ftsmc_update(&laws->params, &laws->memory, t, 0, dt, &m, &laws->sp, want_diag,
                             &command, diag, status);
    else
        qs_lane_ntsmc_update(&laws->params, &laws->memory, t, 0, dt, &m, &laws->sp, &command,
                             diag, status);
    laws->input[QS_U] = command.thrust;
    laws->input[QS_TAU_THETA] = command.torque[0];
    laws->input[QS_TAU_PHI] = command.torque[1];
    laws->input[QS_TAU_PSI] = command.torque[2];
    nonfinite = qs_lane_nonfinite(laws->input, 4);   /* sim.c's input check */
    if (truth) {   /* the rigid body: the moment, the mixer, and the rotor speeds' check first */
        qs_lane_moment_from_euler_accel(laws->model.inertia, m.euler, m.euler_rate,
                                        command.torque, laws->moment);
        laws->saturated = qs_lane_mixer_allocate(&laws->mixer, command.thrust, laws->moment,
                                                 laws->speed);
        nonfinite |= qs_lane_nonfinite(laws->speed, n_rotors);
    }
    for (k = 0; k < count; ++k) {
        lane_flight *fk = &f[k];
        int j;
        if (!active[k] || fk->status != QS_OK)
            continue;
        if (qs_lane_mask_get(tilt, k)) {
            fk->status = QS_DOMAIN_TILT;
        } else {
            if (want_diag)
                for (j = 0; j < 12; ++j)
                    fk->held.diag[j] = qs_lane_get(diag[j], k);
            fk->status = status[k];
        }
        if (fk->status == QS_OK) {
            hold_command(laws, fk, k, truth != NULL, n_rotors);
            if (qs_lane_mask_get(nonfinite, k))
                fk->status = QS_DOMAIN_NONFINITE;
        }
        fk->metrics.tracking.ticks += 1;
        fk->metrics.tracking.saturated_ticks += fk->held.saturated;
    }
}

/* Flies the count (1 .. QS_W) flights sc[k], which qs_lanes_group_fits found compatible (the
 * same plant model and rotor count, valid, of the same steps and step size, and records with room
 * for every step
 * when records[k] is not NULL), into summaries[k] (and records[k], capacity records each, every
 * record_every-th step). Returns 0. */
int QS_LANES_ENTRY(const qs_scenario *const sc[], int count, qs_record *const records[],
                   size_t capacity, size_t record_every, qs_run_summary *const summaries[])
{
    const qs_sim_config *sim = &sc[0]->sim;
    const size_t substeps = (size_t)sim->substeps;
    const size_t steps = (size_t)qs_sim_control_ticks(sim) * substeps;
    const qs_real control_dt = 1 / sim->control_rate_hz;
    const qs_real h = control_dt / (qs_real)sim->substeps;
    lane_flight f[QS_W];
    lane_stepper stepper;
    lane_plant plant;
    lane_laws laws;
    const int lanes_law = laws_in_lanes(sc[0]);
    const int moment_law = sc[0]->controller.kind == QS_CONTROLLER_SE3
                           || sc[0]->controller.kind == QS_CONTROLLER_STA
                           || sc[0]->controller.kind == QS_CONTROLLER_PID;
    /* the group's reference over lanes (reference_lane.h: the group shares its kind), else per
     * flight */
    const int lane_reference = lanes_law && qs_lane_reference_covers(sc[0]->reference.kind);
    qs_run_metrics_lanes metrics;   /* every flight's metrics in its lane (lanes/metrics_lane.h) */
    qs_lane_measurement truth;      /* the rigid body's ideal measurement at the step */
    qs_lane paper_lanes[12];        /* the rigid body's paper 12-state (in truth) */
    qs_lane input[8], gamma[3][6], wind[3][3];
    int any_records = 0, moving_reference = 0, any_wind = 0, any_gust = 0, wind_changed = 1;
    qs_lane x[QS_PLANT_MAX_STATE];
    int active[QS_W], status[QS_W], i, k, live = count;
    size_t step;

    for (k = 0; k < QS_W; ++k) {
        const qs_scenario *s = sc[k < count ? k : 0];
        active[k] = k < count;
        f[k].sc = s;
        f[k].records = k < count ? records[k] : NULL;
        f[k].summary = k < count ? summaries[k] : NULL;
        f[k].status = QS_OK;
        f[k].n_records = 0;
    }
    plant_init(&plant, f, x);
    for (k = 0; k < count; ++k) {
        lane_flight *fk = &f[k];
        qs_sim_summary_start(fk->summary);
        qs_controller_reset(&fk->memory);
        qs_reference_eval(&fk->sc->reference, 0, &fk->sp);
        qs_sim_metrics_init(&fk->metrics, fk->sc, &fk->sp);
        qs_wind_init(&fk->wind, &fk->sc->wind, fk->sc->seed, fk->sc->sim.state0 + QS_X_DOT);
        fk->wind_every = qs_sim_wind_every(fk->sc, h);
        qs_sensor_init(&fk->sensor, &fk->sc->noise, fk->sc->seed);
    }
    for (k = 0; k < QS_W; ++k)   /* the lanes past count copy flight 0's */
        qs_run_metrics_lanes_put(&metrics, k, &f[k < count ? k : 0].metrics);
    for (i = 0; i < 12; ++i)
        paper_lanes[i] = qs_lane_splat(0);
    stepper_init(&stepper, f, count, h);
    if (lanes_law)
        laws_init(&laws, f);

    for (k = 0; k < count; ++k) {
        any_records |= f[k].records != NULL;
        moving_reference |= f[k].sc->reference.kind != QS_REFERENCE_SETPOINT;
        any_wind |= f[k].wind.active;
        any_gust |= f[k].wind.active && f[k].sc->wind.gust.duration > 0;
    }
    for (i = 0; i < 8; ++i)
        input[i] = qs_lane_splat(0);
    for (step = 0; step <= steps && live > 0; ++step) {
        const qs_real t = (qs_real)step * h;
        const int tick = step % substeps == 0;
        const int lane_tick = lanes_law && tick;
        /* what needs the flights one by one at this step: a record, a controller that ticks per
         * flight, a reference to evaluate, or an exit */
        int per_flight = (any_records && step % record_every == 0) || (tick && !lanes_law)
                         || (moving_reference && !lane_reference && step > 0 && !lane_tick);
        plant_status(&plant, x, status);
        if (lane_reference && moving_reference && step > 0)
            qs_lane_reference_eval(&laws.reference, t, &laws.sp);
        if (plant.rigid)
            rigid_measure(x, &truth, paper_lanes);
        if (lane_tick) {   /* the statuses before the tick, then the tick over lanes */
            int want_diag = 0;
            for (k = 0; k < count; ++k) {
                if (!active[k])
                    continue;
                if (step > 0 && !lane_reference
                    && f[k].sc->reference.kind != QS_REFERENCE_SETPOINT)
                    qs_reference_eval(&f[k].sc->reference, t, &f[k].sp);
                f[k].status = status[k];
                if (any_records)
                    want_diag |= qs_sim_records_until_tick(f[k].records, record_every, step,
                                                           substeps);
            }
            const qs_lane_measurement *seen = plant.rigid ? &truth : NULL;
            if (moment_law)
                moment_tick(&laws, f, count, active, x, seen, plant.n_state, plant.n_input, t,
                            control_dt, step == 0, want_diag);
            else
                laws_tick(&laws, f, count, active, x, seen, plant.n_state, plant.n_input, t,
                          control_dt, want_diag);
        }
        for (k = 0; k < count && !per_flight; ++k)
            per_flight = active[k] && (lane_tick ? f[k].status : status[k]) != QS_OK;
        for (k = 0; k < count && per_flight; ++k) {
            lane_flight *fk = &f[k];
            qs_real xk[QS_PLANT_MAX_STATE], paper_buffer[12];
            const qs_real *paper = xk;   /* the paper's plant: its state */
            if (!active[k])
                continue;
            state_of_lane(x, plant.n_state, k, xk);
            if (plant.rigid) {   /* qs_plant_paper_state, from the lanes' measurement */
                state_of_lane(paper_lanes, 12, k, paper_buffer);
                paper = paper_buffer;
            }
            if (lane_reference && moving_reference)   /* for the record */
                qs_lane_setpoint_get(&laws.sp, k, &fk->sp);
            if (!lane_tick) {
                if (step > 0 && !lane_reference
                    && fk->sc->reference.kind != QS_REFERENCE_SETPOINT)
                    qs_reference_eval(&fk->sc->reference, t, &fk->sp);
                fk->status = status[k];
            }
            if (fk->status == QS_OK && tick && !lanes_law) {
                const int want_diag = qs_sim_records_until_tick(fk->records, record_every, step,
                                                                substeps);
                if (plant.rigid) {   /* qs_sim_control_tick from the lanes' measurement */
                    qs_measurement ideal, noisy;
                    const qs_measurement *seen;
                    qs_lane_measurement_get(&truth, k, &ideal);
                    seen = qs_sim_sense(fk->sc, &fk->sensor, t, xk, fk->input, &fk->wind,
                                        &ideal, &noisy);
                    fk->status = qs_sim_control_tick_seen(fk->sc, &fk->memory, t, control_dt,
                                                          seen, &fk->sp, want_diag, fk->input,
                                                          &fk->held, NULL);
                } else {
                    fk->status = qs_sim_control_tick(fk->sc, &fk->memory, &fk->sensor, t,
                                                     control_dt, xk, &fk->sp, &fk->wind,
                                                     want_diag, fk->input, &fk->held, NULL);
                }
                fk->metrics.tracking.ticks += 1;
                fk->metrics.tracking.saturated_ticks += fk->held.saturated;
            }
            if (fk->records && fk->n_records < capacity
                && (step % record_every == 0 || fk->status != QS_OK)) {
                qs_real w_now[3];
                qs_wind_eval(&fk->wind, &fk->sc->wind, t, w_now);
                qs_sim_write_record(&fk->records[fk->n_records++], fk->sc, t, xk, paper,
                                    &fk->held, &fk->sp, w_now);
            }
            if (fk->status != QS_OK) {
                qs_run_metrics_lanes_get(&metrics, k, &fk->metrics);   /* as they are now */
                qs_sim_summary_exit(fk->summary, fk->sc, t, xk, paper);
                fk->summary->n_steps = step;
                active[k] = 0;
                --live;
            }
        }
        if (lanes_law && moving_reference && !lane_reference && !lane_tick)   /* for the metrics */
            for (k = 0; k < count; ++k)
                if (active[k])
                    qs_lane_setpoint_put(&laws.sp, k, &f[k].sp);
        if (live > 0) {   /* the metrics of every lane still flying, in one update */
            const qs_lane *state = plant.rigid ? paper_lanes : x;
#if QS_W == 1   /* the same update, out of line in sim.c: 4 % fewer instructions per step here */
            qs_sim_metrics_update(&metrics, t, state, lanes_law ? &laws.sp : &f[0].sp,
                                  f[0].held.input);
#else
            qs_lane position[3], yaw, command[4];
            if (lanes_law) {   /* the tick's own lanes (a set-point's put once) */
                for (i = 0; i < 3; ++i)
                    position[i] = laws.sp.position[i];
                yaw = laws.sp.yaw;
                for (i = 0; i < 4; ++i)
                    command[i] = laws.input[i];
            } else {
                for (i = 0; i < 3; ++i)
                    position[i] = qs_lane_gather(&f[0].sp.position[i], sizeof f[0], count, 0);
                yaw = qs_lane_gather(&f[0].sp.yaw, sizeof f[0], count, 0);
                for (i = 0; i < 4; ++i)
                    command[i] = qs_lane_gather(&f[0].held.input[i], sizeof f[0], count, 0);
            }
            qs_run_metrics_lanes_update(&metrics, t, state, position, yaw, command);
#endif
        }
        if (step == steps || live == 0)
            break;
        if (tick)   /* the commands held until the next tick */
            for (i = 0; i < plant.n_input; ++i)
                input[i] = lanes_law ? (plant.rigid ? laws.speed[i] : laws.input[i])
                                     : qs_lane_gather(&f[0].input[i], sizeof f[0], count, 0);
        stepper_rk4(&stepper, gamma[0], gamma[1], gamma[2]);
        if (any_gust || wind_changed)   /* otherwise every flight's wind is as it was */
            winds_of_step(f, count, active, t, h, wind);
        wind_changed = 0;
        plant_step(&plant, stepper.h, input, gamma, wind, x);
        for (k = 0; k < count && any_wind; ++k) {
            lane_flight *fk = &f[k];
            if (active[k] && fk->sc->wind.turbulence && (step + 1) % fk->wind_every == 0) {
                qs_real v[3];
                for (i = 0; i < 3; ++i)
                    v[i] = qs_lane_get(x[plant.velocity + i], k);
                qs_wind_step(&fk->wind, &fk->sc->wind, v, (qs_real)fk->wind_every * h);
                wind_changed = 1;
            }
        }
    }
    for (k = 0; k < count; ++k) {
        if (active[k]) {
            qs_run_metrics_lanes_get(&metrics, k, &f[k].metrics);
            f[k].summary->n_steps = steps;
        }
        qs_sim_metrics_finish(&f[k].metrics, &f[k].summary->metrics);
        f[k].summary->n_records = f[k].n_records;
        f[k].summary->status = f[k].status;
    }
    return 0;
}
