/* lanes_cover.c - which flights the lane kernels fly (qs_simulate and qs_batch_run_isa ask), and
 * which may share a group (docs/lanes.md). */
#include "lanes_levels.h"
#include "sim_internal.h"
#include "../lanes/paper_laws_lane.h"

/* Either plant, a valid configuration, and one of the five controllers, each of which runs over
 * lanes (a kind that is none of them flies sim.c's loop, where qs_controller_update reports it). */
int qs_lanes_cover(const qs_scenario *sc)
{
    const int kind = sc->controller.kind;
    return (sc->plant_model == QS_PLANT_PAPER || sc->plant_model == QS_PLANT_RIGID_BODY)
           && qs_sim_config_valid(&sc->sim) && qs_plant_valid(sc)
           && (kind == QS_CONTROLLER_FTSMC || kind == QS_CONTROLLER_NTSMC
               || kind == QS_CONTROLLER_SE3 || kind == QS_CONTROLLER_PID
               || kind == QS_CONTROLLER_STA);
}

/* The same controller (of the same form for the paper's laws: the options the lanes keep as
 * branches; for the super-twisting controller the same switching functions, for PID the same
 * anti-windup and decoupling), the same plant model
 * (and on the rigid body the same rotor count and mixer rule: one state size, one loop over the
 * rotors and one mixer rule for the group), the same kind of reference (evaluated over lanes), the
 * same steps of the same size. */
int qs_lanes_group_fits(const qs_scenario *first, const qs_scenario *other)
{
    const qs_controller_params *a = &first->controller, *b = &other->controller;
    if (a->kind != b->kind || ((a->kind == QS_CONTROLLER_FTSMC || a->kind == QS_CONTROLLER_NTSMC)
                               && !qs_lane_laws_same_form(a, b))
        || (a->kind == QS_CONTROLLER_STA
            && (!qs_lane_switch_same(&a->sta.position.switching, &b->sta.position.switching)
                || !qs_lane_switch_same(&a->sta.attitude.switching,
                                        &b->sta.attitude.switching)))
        || (a->kind == QS_CONTROLLER_PID
            && (a->pid.anti_windup != b->pid.anti_windup
                || a->pid.acceleration_decouple != b->pid.acceleration_decouple)))
        return 0;
    return first->plant_model == other->plant_model
           && first->reference.kind == other->reference.kind
           && (first->plant_model != QS_PLANT_RIGID_BODY
               || (first->vehicle.rotors.n_rotors == other->vehicle.rotors.n_rotors
                   && a->mixer.saturation == b->mixer.saturation))
           && first->sim.substeps == other->sim.substeps
           && first->sim.control_rate_hz == other->sim.control_rate_hz
           && qs_sim_control_ticks(&first->sim) == qs_sim_control_ticks(&other->sim);
}
