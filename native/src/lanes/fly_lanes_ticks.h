/* fly_lanes_ticks.h - the batch kernel's control ticks (fly_lanes.h): the group's controller over
 * lanes (paper_laws_lane.h, se3_lane.h, pid_lane.h, sta_lane.h, mixer_lane.h) with its set-points
 * (reference_lane.h), what each flight sees, and each flight's held command after the tick, as
 * sim.c's qs_sim_control_tick_seen does for one flight. Compiled once per ISA level with the
 * kernel. */
#ifndef QUADSMC_FLY_LANES_TICKS_H
#define QUADSMC_FLY_LANES_TICKS_H

#include "fly_lanes_flight.h"
#include "mixer_lane.h"
#include "paper_laws_lane.h"
#include "paper_plant_lane.h"
#include "pid_lane.h"
#include "reference_lane.h"
#include "se3_lane.h"
#include "sta_lane.h"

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
    /* what each flight holds from its last tick that went well (sim.c's qs_held_command and
     * plant input, over lanes: hold_command), read per flight only where a flight needs it
     * (held_of_lane) */
    qs_lane held_input[4], held_moment[3], held_speed[8];
    qs_lane_mask held_saturated;
    /* every flight's control ticks and saturated ones (sim.c's tracking.ticks and
     * saturated_ticks), counted over lanes (tick_close) and given to the flight's metrics at its
     * end (ticks_of_lane) */
    qs_lane ticks, saturated_ticks;
    int sensed_per_flight;   /* some flight reads a sensor model or an accelerometer */
} lane_laws;

static void laws_init(lane_laws *laws, const lane_flight *f, int count)
{
    int i, k;
    memset(laws, 0, sizeof *laws);   /* qs_controller_reset: all zero, not initialised */
    laws->sensed_per_flight = f[0].sc->controller.wants_specific_force;
    for (k = 0; k < count; ++k)
        laws->sensed_per_flight |= f[k].sensor.any;
    laws->reference_in_lanes = qs_lane_reference_covers(f[0].sc->reference.kind);
    for (k = 0; k < QS_W; ++k) {   /* the tail lanes repeat the first flight */
        const qs_controller_params *ctl = &f[k].sc->controller;
        switch (ctl->kind) {   /* the group's controller (qs_lanes_cover: one of these) */
        case QS_CONTROLLER_SE3:
            qs_lane_se3_params_put(&laws->se3, k, &ctl->se3);
            break;
        case QS_CONTROLLER_STA:
            qs_lane_sta_params_put(&laws->sta, k, &ctl->sta);
            break;
        case QS_CONTROLLER_PID:
            qs_lane_pid_params_put(&laws->pid, k, &ctl->pid);
            break;
        default:   /* the paper's laws */
            qs_lane_law_params_put(&laws->params, k, ctl);
            break;
        }
        qs_lane_reference_put(&laws->reference, k, &f[k].sc->reference);
        qs_lane_vehicle_model_put(&laws->model, k, &ctl->model);   /* the moments' inertia */
        qs_lane_mixer_put(&laws->mixer, k, &ctl->mixer);           /* no rotors: the paper's */
        qs_lane_setpoint_put(&laws->sp, k, &f[f[k].summary ? k : 0].sp);
        for (i = 0; i < 8; ++i)   /* qs_sim_flight_start's plant input (the rest: zero) */
            qs_lane_set(&laws->held_speed[i], k, f[k].input[i]);
    }
}

/* The command of a tick that went well, at the lanes of `held` (sim.c's qs_sim_control_tick_seen,
 * over lanes): the held command in the paper's units and the plant's input, which on the rigid
 * body (rigid) is the rotor speeds, with the body moment and whether the mixer saturated. The
 * other lanes keep what they hold. */
static void hold_command(lane_laws *laws, qs_lane_mask held, int rigid, int n_rotors)
{
    int i;
    for (i = 0; i < 4; ++i)
        laws->held_input[i] = qs_lane_select(held, laws->input[i], laws->held_input[i]);
    if (!rigid)   /* the paper plant's input is the held command; it never saturates */
        return;
    for (i = 0; i < n_rotors; ++i)
        laws->held_speed[i] = qs_lane_select(held, laws->speed[i], laws->held_speed[i]);
    for (i = 0; i < 3; ++i)
        laws->held_moment[i] = qs_lane_select(held, laws->moment[i], laws->held_moment[i]);
    laws->held_saturated = (held & laws->saturated)
                           | (qs_lane_mask_not(held) & laws->held_saturated);
}

/* The end of a tick: the command held at the lanes of `held` (hold_command), and every flight of
 * `ticked` one control tick more, a saturated one where the command it holds saturated the mixer
 * (sim.c's tracking.ticks and saturated_ticks; counts exact in double). */
static void tick_close(lane_laws *laws, qs_lane_mask held, qs_lane_mask ticked, int rigid,
                       int n_rotors)
{
    const qs_lane one = qs_lane_splat(1), zero = qs_lane_splat(0);
    hold_command(laws, held, rigid, n_rotors);
    laws->ticks += qs_lane_select(ticked, one, zero);
    laws->saturated_ticks += qs_lane_select(ticked & laws->held_saturated, one, zero);
}

/* Flight k's control ticks from the lanes into its metrics (at its exit, or at the end). */
static void ticks_of_lane(const lane_laws *laws, lane_flight *fk, int k)
{
    fk->metrics.tracking.ticks = (long)qs_lane_get(laws->ticks, k);
    fk->metrics.tracking.saturated_ticks = (long)qs_lane_get(laws->saturated_ticks, k);
}

/* Flight k's held command and plant input (qs_held_command, sim.c's plant_input) from the lanes
 * (its diagnostics are kept per flight already). */
static void held_of_lane(const lane_laws *laws, lane_flight *fk, int k, int rigid, int n_rotors)
{
    int i;
    for (i = 0; i < 4; ++i)
        fk->held.input[i] = qs_lane_get(laws->held_input[i], k);
    if (rigid) {
        for (i = 0; i < n_rotors; ++i)
            fk->input[i] = qs_lane_get(laws->held_speed[i], k);
        for (i = 0; i < 3; ++i)
            fk->held.moment[i] = qs_lane_get(laws->held_moment[i], k);
        fk->held.saturated = qs_lane_mask_get(laws->held_saturated, k);
    } else {
        for (i = 0; i < 4; ++i)
            fk->input[i] = fk->held.input[i];
    }
}

/* What the flights still flying see at a tick (sim.c's qs_sim_measure): the ideal measurement,
 * the paper plant's (truth NULL: qs_lane_paper_measure) or the rigid body's
 * qs_lane_rigid_body_measure (truth), then, per flight where there is noise or an accelerometer
 * to read, qs_sim_measure or qs_sim_sense on the flight's own state. Returns the measurement to
 * read: m, or truth itself where every flight sees it as it is (not copied: at AVX-512 the copy
 * was 1.7 kB per tick, a `rep movsq`). */
static const qs_lane_measurement *tick_measurement(const lane_laws *laws, lane_flight *f,
                                                   int count, unsigned ready, const qs_lane *x,
                                                   int n_state, int n_rotors,
                                                   const qs_lane_measurement *truth, qs_real t,
                                                   qs_lane_measurement *m)
{
    const int per_flight = f[0].sc->controller.wants_specific_force;
    int k;
    if (truth && !laws->sensed_per_flight)
        return truth;
    if (truth)
        *m = *truth;
    else
        qs_lane_paper_measure(x, qs_controller_reads_rotation(f[0].sc->controller.kind), m);
    for (k = 0; k < count && laws->sensed_per_flight; ++k) {
        qs_measurement ideal, noisy;
        qs_real xk[QS_PLANT_MAX_STATE];
        if (!(ready >> k & 1) || (!per_flight && !f[k].sensor.any))
            continue;
        state_of_lane(x, n_state, k, xk);
        held_of_lane(laws, &f[k], k, truth != NULL, n_rotors);   /* the plant input it reads */
        if (truth) {
            qs_lane_measurement_get(truth, k, &ideal);
            qs_lane_measurement_put(m, k, qs_sim_sense(f[k].sc, &f[k].sensor, t, xk, f[k].input,
                                                       &f[k].wind, &ideal, &noisy));
        } else {
            qs_lane_measurement_put(m, k, qs_sim_measure(f[k].sc, &f[k].sensor, t, xk,
                                                         f[k].input, &f[k].wind, &ideal, &noisy));
        }
    }
    return m;
}

/* The set-points of a tick into the controller's lanes (a set-point's were put once, a reference
 * over lanes is there already). */
static void tick_setpoints(lane_laws *laws, const lane_flight *f, int count, unsigned flying)
{
    int k;
    for (k = 0; k < count && !laws->reference_in_lanes; ++k)
        if ((flying >> k & 1) && f[k].sc->reference.kind != QS_REFERENCE_SETPOINT)
            qs_lane_setpoint_put(&laws->sp, k, &f[k].sp);
}
/* One control tick of SE(3), PID or the super-twisting controller for the flights `ready` (still
 * flying, in the domain at the tick: bit k for flight k) (sim.c's qs_sim_control_tick_seen): what
 * each flight sees (tick_measurement), the controller, the command in the paper's units (the paper
 * plant's input) and, on the rigid body (truth not NULL), the mixer over lanes; then the
 * diagnostics and the finiteness of the plant input, per flight where a flight needs them (the
 * usual tick is masks only), and over lanes the held command. Returns 1 when some flight's tick
 * failed. */
static int moment_tick(lane_laws *laws, lane_flight *f, int count, unsigned ready,
                       unsigned flying, const qs_lane *x, const qs_lane_measurement *truth,
                       int n_state, int n_rotors, qs_real t, qs_real dt, int first, int want_diag)
{
    const qs_controller_params *ctl = &f[0].sc->controller;
    const int sta = ctl->kind == QS_CONTROLLER_STA, pid = ctl->kind == QS_CONTROLLER_PID;
    qs_lane_measurement seen;
    const qs_lane_measurement *m;
    qs_lane_command command;
    qs_lane_mask nonfinite, ticked;
    qs_lane diag[12];
    int i, k, per_flight, failed = 0;
    m = tick_measurement(laws, f, count, ready, x, n_state, n_rotors, truth, t, &seen);
    tick_setpoints(laws, f, count, flying);
    if (sta)
        qs_lane_sta_update(&laws->sta, &laws->model, dt, m, &laws->sp, laws->sta_position,
                           laws->sta_attitude, &command, want_diag ? diag : NULL);
    else if (pid)   /* first: the group's first tick (its flights start together) */
        qs_lane_pid_update(&laws->pid, &laws->model, &laws->mixer, &laws->pid_memory, first, dt,
                           m, &laws->sp, &command, want_diag ? diag : NULL);
    else
        qs_lane_se3_update(&laws->se3, &laws->model, m, &laws->sp, &command);
    for (i = 0; i < 3; ++i)
        laws->moment[i] = command.torque[i];
    laws->input[QS_U] = command.thrust;   /* qs_command_to_paper_input of a body moment */
    qs_lane_euler_accel_from_moment(laws->model.inertia, m->euler, m->euler_rate, laws->moment,
                                    &laws->input[QS_TAU_THETA]);
    nonfinite = qs_lane_nonfinite(laws->input, 4);
    if (truth) {   /* qs_command_to_rotor_speeds of a body moment */
        laws->saturated = qs_lane_mixer_allocate(&laws->mixer, command.thrust, laws->moment,
                                                 laws->speed);
        nonfinite |= qs_lane_nonfinite(laws->speed, n_rotors);
    }
    /* every flight ticked holds its command; per flight only diagnostics and failures (SE(3)
     * keeps no diagnostics: held.diag stays zero) */
    per_flight = ((sta || pid) && want_diag) || (qs_lane_mask_bits(nonfinite) & ready);
    for (k = 0; k < count && per_flight; ++k) {
        lane_flight *fk = &f[k];
        if (!(ready >> k & 1))
            continue;
        if ((sta || pid) && want_diag)
            for (i = 0; i < 12; ++i)
                fk->held.diag[i] = qs_lane_get(diag[i], k);
        if (qs_lane_mask_get(nonfinite, k))
            fk->status = QS_DOMAIN_NONFINITE;
        failed |= fk->status != QS_OK;
    }
    ticked = qs_lane_mask_from_flags(ready);
    tick_close(laws, ticked, ticked, truth != NULL, n_rotors);
    return failed;
}

/* One control tick of the paper's laws for the flights `ready` (still flying, in the domain at
 * the tick: bit k for flight k) (sim.c's qs_sim_control_tick_seen): what each flight sees
 * (tick_measurement; on the paper's plant, plant_trig is the sines and cosines its step takes of
 * the state, qs_lane_paper_trig, which the laws take where every flight sees the state itself;
 * NULL on the rigid body), the domain check of qs_controller_update_split, the law over lanes
 * and, on the rigid body, the body moment of its Euler-angle accelerations and the mixer over
 * lanes (qs_command_to_rotor_speeds); then the diagnostics, the statuses and the finiteness of the
 * plant input, per flight where a flight needs them (the usual tick is masks only), and over lanes
 * the held command. Returns 1 when some flight's tick failed. */
static int laws_tick(lane_laws *laws, lane_flight *f, int count, unsigned ready, unsigned flying,
                     const qs_lane *x, const qs_lane *plant_trig,
                     const qs_lane_measurement *truth, int n_state, int n_rotors, qs_real t,
                     qs_real dt, int want_diag)
{
    const qs_controller_params *ctl = &f[0].sc->controller;
    const qs_lane *euler_trig = laws->sensed_per_flight ? NULL : plant_trig;
    qs_lane_measurement seen;
    const qs_lane_measurement *m;
    qs_lane_command command;
    qs_lane diag[12];
    qs_lane_mask tilt, nonfinite;
    int status[QS_W], k, failed = 0;
    unsigned no_thrust, tilted, held;
    m = tick_measurement(laws, f, count, ready, x, n_state, n_rotors, truth, t, &seen);
    tick_setpoints(laws, f, count, flying);
    tilt = (qs_lane_abs(m->euler[0]) >= QS_PI / 2) | (qs_lane_abs(m->euler[1]) >= QS_PI / 2);
    if (ctl->kind == QS_CONTROLLER_FTSMC)
        no_thrust = qs_lane_ftsmc_update(&laws->params, &laws->memory, t, 0, dt, m, euler_trig,
                                         &laws->sp, want_diag, &command, diag, status);
    else
        no_thrust = qs_lane_ntsmc_update(&laws->params, &laws->memory, t, 0, dt, m, euler_trig,
                                         &laws->sp, &command, diag, status);
    laws->input[QS_U] = command.thrust;
    laws->input[QS_TAU_THETA] = command.torque[0];
    laws->input[QS_TAU_PHI] = command.torque[1];
    laws->input[QS_TAU_PSI] = command.torque[2];
    nonfinite = qs_lane_nonfinite(laws->input, 4);   /* sim.c's input check */
    if (truth) {   /* the rigid body: the moment, the mixer, and the rotor speeds' check first */
        qs_lane_moment_from_euler_accel(laws->model.inertia, m->euler, m->euler_rate,
                                        command.torque, laws->moment);
        laws->saturated = qs_lane_mixer_allocate(&laws->mixer, command.thrust, laws->moment,
                                                 laws->speed);
        nonfinite |= qs_lane_nonfinite(laws->speed, n_rotors);
    }
    /* every flight ticked; those tilted or without thrust hold their last command (statuses
     * QS_DOMAIN_TILT, status[k]); per flight only diagnostics and failures */
    tilted = qs_lane_mask_bits(tilt);
    held = ready & ~(tilted | no_thrust);
    for (k = 0; k < count && (want_diag || ((tilted | no_thrust | qs_lane_mask_bits(nonfinite))
                                            & ready)); ++k) {
        lane_flight *fk = &f[k];
        int j;
        if (!(ready >> k & 1))
            continue;
        if (tilted >> k & 1) {
            fk->status = QS_DOMAIN_TILT;
        } else {
            if (want_diag)
                for (j = 0; j < 12; ++j)
                    fk->held.diag[j] = qs_lane_get(diag[j], k);
            fk->status = status[k];
        }
        if (fk->status == QS_OK && qs_lane_mask_get(nonfinite, k))
            fk->status = QS_DOMAIN_NONFINITE;
        failed |= fk->status != QS_OK;
    }
    tick_close(laws, qs_lane_mask_from_flags(held), qs_lane_mask_from_flags(ready),
               truth != NULL, n_rotors);
    return failed;
}

#endif /* QUADSMC_FLY_LANES_TICKS_H */
