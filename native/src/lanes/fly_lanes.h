/* fly_lanes.h - the batch kernel: up to QS_W flights of one plant model (the paper's plant, or the
 * rigid body with one rotor count) and one controller flown side by side, one per lane
 * (docs/lanes.md). Included once per ISA level by sim/lanes_<level>.c with QS_W and
 * QS_LANES_ENTRY defined (and that level's target). The loop is sim.c's qs_simulate_ticks, step
 * for step and in the same order of operations. Over lanes: the plant's RK4 step (with the rigid
 * body's renormalisation after it), the Table 1 stepper and the domain check
 * (lanes/paper_plant_lane.h, rigid_body_lane.h, sinusoids_lane.h); the ideal measurement; every
 * controller (paper_laws_lane.h, se3_lane.h, pid_lane.h, sta_lane.h) with the mixer
 * (mixer_lane.h) and the command's conversions (euler_lane.h); the periodic references
 * (reference_lane.h); the streaming metrics (metrics_lane.h, one update per step); the Dryden
 * turbulence at its own rate and the winds without gusts (fly_lanes_wind.h, dryden_lane.h). Per
 * flight, through the very functions qs_simulate calls (sim_internal.h): the piecewise
 * references, the turbulence with gust rates or rates that differ in the group, the winds with a
 * gust, the sensor model and the accelerometer, the records and the exits.
 * So a flight's result is the same bits whatever the width, the level and its neighbours in the
 * group. A flight that leaves the domain records its status, time and state as qs_simulate does
 * and stops counting (its metrics taken out of its lane then, the others' at the end); its lane
 * goes on computing unread values until the group ends. */
#include "fly_lanes_flight.h"
#include "fly_lanes_plant.h"
#include "fly_lanes_ticks.h"
#include "fly_lanes_wind.h"

#ifndef QS_LANES_ENTRY
#error "QS_LANES_ENTRY names the kernel of this level (sim/lanes_<level>.c)"
#endif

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
    const int moment_law = sc[0]->controller.kind == QS_CONTROLLER_SE3
                           || sc[0]->controller.kind == QS_CONTROLLER_STA
                           || sc[0]->controller.kind == QS_CONTROLLER_PID;
    qs_run_metrics_lanes metrics;   /* every flight's metrics in its lane (lanes/metrics_lane.h) */
    qs_lane_measurement truth;      /* the rigid body's ideal measurement at the step */
    qs_lane paper_lanes[12];        /* the rigid body's paper 12-state (in truth) */
    qs_lane input[8], gamma[3][6], wind[3][3];
    qs_lane trig[4];   /* the paper plant's sines and cosines of the step's state (its RK4's first
                          stage and the tick's: qs_lane_paper_trig) */
    int any_records = 0, moving_reference = 0, wind_changed = 1;
    int lane_reference, reference_per_flight;
    qs_lane x[QS_PLANT_MAX_STATE];
    int status[QS_W], i, k, live = count;
    unsigned flying = 0;   /* the flights still flying: bit k for flight k */
    size_t step;
    lane_wind air;   /* every flight's wind (fly_lanes_wind.h); declared last: in the middle of the
                        locals it moved the frame so that the scalar rigid-body kernel ran 30 %
                        slower at the same instructions (docs/lanes.md) */

    for (k = 0; k < QS_W; ++k) {
        const qs_scenario *s = sc[k < count ? k : 0];
        flying |= (unsigned)(k < count) << k;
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
        qs_reference_eval(&fk->sc->reference, 0, &fk->sp);
        qs_sim_metrics_init(&fk->metrics, fk->sc, &fk->sp);
        qs_wind_init(&fk->wind, &fk->sc->wind, fk->sc->seed, fk->sc->sim.state0 + QS_X_DOT);
        fk->wind_every = qs_sim_wind_every(fk->sc, h);
        qs_sensor_init(&fk->sensor, &fk->sc->noise, fk->sc->seed);
    }
    wind_init(&air, f, count, h);
    for (k = 0; k < QS_W; ++k)   /* the lanes past count copy flight 0's */
        qs_run_metrics_lanes_put(&metrics, k, &f[k < count ? k : 0].metrics);
    for (i = 0; i < 12; ++i)
        paper_lanes[i] = qs_lane_splat(0);
    stepper_init(&stepper, f, count, h);
    laws_init(&laws, f, count);
    /* the group's reference over lanes (reference_lane.h: the group shares its kind), else per
     * flight */
    lane_reference = laws.reference_in_lanes;

    for (k = 0; k < count; ++k) {
        any_records |= f[k].records != NULL;
        moving_reference |= f[k].sc->reference.kind != QS_REFERENCE_SETPOINT;
    }
    reference_per_flight = moving_reference && !lane_reference;
    for (i = 0; i < 8; ++i)
        input[i] = qs_lane_splat(0);
    for (i = 0; i < 4; ++i)   /* (the rigid body reads none) */
        trig[i] = qs_lane_splat(0);
    for (step = 0; step <= steps && live > 0; ++step) {
        const qs_real t = (qs_real)step * h;
        const int tick = step % substeps == 0;
        /* what needs the flights one by one at this step: a record, a reference to evaluate, or
         * an exit */
        int per_flight = (any_records && step % record_every == 0)
                         || (reference_per_flight && step > 0 && !tick);
        const int outside = plant_status(&plant, x, status);   /* 0: every lane in the domain */
        int tick_failed = 0;
        if (lane_reference && moving_reference && step > 0)
            qs_lane_reference_eval(&laws.reference, t, &laws.sp);
        if (plant.rigid)
            rigid_measure(x, &truth, paper_lanes);
        else
            qs_lane_paper_trig(x, trig);
        if (tick) {   /* the statuses before the tick, then the tick over lanes */
            int want_diag = 0;
            unsigned ready = flying;   /* the flights in the domain: every flying one (each holds
                                          QS_OK) unless some lane is outside */
            for (k = 0; k < count && (outside || any_records || reference_per_flight); ++k) {
                if (!(flying >> k & 1))
                    continue;
                if (step > 0 && reference_per_flight
                    && f[k].sc->reference.kind != QS_REFERENCE_SETPOINT)
                    qs_reference_eval(&f[k].sc->reference, t, &f[k].sp);
                f[k].status = status[k];
                if (f[k].status != QS_OK)
                    ready &= ~(1u << k);
                if (any_records)
                    want_diag |= qs_sim_records_until_tick(f[k].records, record_every, step,
                                                           substeps);
            }
            const qs_lane_measurement *seen = plant.rigid ? &truth : NULL;
            if (moment_law)
                tick_failed = moment_tick(&laws, f, count, ready, flying, x, seen, plant.n_state,
                                          plant.n_input, t, control_dt, step == 0, want_diag);
            else
                tick_failed = laws_tick(&laws, f, count, ready, flying, x,
                                        plant.rigid ? NULL : trig, seen, plant.n_state,
                                        plant.n_input, t, control_dt, want_diag);
        }
        for (k = 0; k < count && !per_flight && (outside || tick_failed); ++k)
            per_flight = (flying >> k & 1) && (tick ? f[k].status : status[k]) != QS_OK;
        for (k = 0; k < count && per_flight; ++k) {
            lane_flight *fk = &f[k];
            qs_real xk[QS_PLANT_MAX_STATE], paper_buffer[12];
            const qs_real *paper = xk;   /* the paper's plant: its state */
            if (!(flying >> k & 1))
                continue;
            state_of_lane(x, plant.n_state, k, xk);
            if (plant.rigid) {   /* qs_plant_paper_state, from the lanes' measurement */
                state_of_lane(paper_lanes, 12, k, paper_buffer);
                paper = paper_buffer;
            }
            if (lane_reference && moving_reference)   /* for the record */
                qs_lane_setpoint_get(&laws.sp, k, &fk->sp);
            if (!tick) {
                if (step > 0 && !lane_reference
                    && fk->sc->reference.kind != QS_REFERENCE_SETPOINT)
                    qs_reference_eval(&fk->sc->reference, t, &fk->sp);
                fk->status = status[k];
            }
            if (fk->records && fk->n_records < capacity
                && (step % record_every == 0 || fk->status != QS_OK)) {
                qs_real w_now[3];
                qs_wind_eval(&fk->wind, &fk->sc->wind, t, w_now);
                held_of_lane(&laws, fk, k, plant.rigid, plant.n_input);
                qs_sim_write_record(&fk->records[fk->n_records++], fk->sc, t, xk, paper,
                                    &fk->held, &fk->sp, w_now);
            }
            if (fk->status != QS_OK) {
                qs_run_metrics_lanes_get(&metrics, k, &fk->metrics);   /* as they are now */
                ticks_of_lane(&laws, fk, k);
                qs_sim_summary_exit(fk->summary, fk->sc, t, xk, paper);
                fk->summary->n_steps = step;
                flying &= ~(1u << k);
                --live;
            }
        }
        if (reference_per_flight && !tick)   /* for the metrics */
            for (k = 0; k < count; ++k)
                if (flying >> k & 1)
                    qs_lane_setpoint_put(&laws.sp, k, &f[k].sp);
        if (live > 0) {   /* the metrics of every lane still flying, in one update */
            const qs_lane *state = plant.rigid ? paper_lanes : x;
#if QS_W == 1   /* the same update, out of line in sim.c: 4 % fewer instructions per step here */
            qs_sim_metrics_update(&metrics, t, state, &laws.sp, laws.held_input);
#else       /* the controller's lanes: its set-points and the command of its last tick */
            qs_run_metrics_lanes_update(&metrics, t, state, laws.sp.position, laws.sp.yaw,
                                        laws.input);
#endif
        }
        if (step == steps || live == 0)
            break;
        if (tick)   /* the commands held until the next tick */
            for (i = 0; i < plant.n_input; ++i)
                input[i] = plant.rigid ? laws.speed[i] : laws.input[i];
        stepper_rk4(&stepper, gamma[0], gamma[1], gamma[2]);
        if (air.any_gust || wind_changed)   /* otherwise every flight's wind is as it was */
            winds_of_step(&air, f, count, flying, t, h, wind);
        wind_changed = 0;
        plant_step(&plant, stepper.h, input, gamma, wind, trig, x);
        if (air.every && (step + 1) % air.every == 0)
            wind_changed |= turbulence_advance(&air, f, count, flying, x + plant.velocity, step,
                                               h);
    }
    for (k = 0; k < count; ++k) {
        if (flying >> k & 1) {
            qs_run_metrics_lanes_get(&metrics, k, &f[k].metrics);
            ticks_of_lane(&laws, &f[k], k);
            f[k].summary->n_steps = steps;
        }
        qs_sim_metrics_finish(&f[k].metrics, &f[k].summary->metrics);
        f[k].summary->n_records = f[k].n_records;
        f[k].summary->status = f[k].status;
    }
    return 0;
}
