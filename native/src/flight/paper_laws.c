/* paper_laws.c - the paper's controllers for a reference: altitude (eqs. 2-3), yaw (eq. 4) and a
 * horizontal law, the FTSMC (eqs. 7-42: qs_ftsmc_update) or the NTSMC cascade (eqs. 47-56:
 * qs_ntsmc_update), from one measurement and setpoint to a command of thrust and Euler-angle
 * accelerations (docs/paper-notes.md). The laws are written once over the lane type
 * (lanes/paper_laws_lane.h); these are them at one lane, on the scalar structs. */
#include "flight_internal.h"
#include "../lanes/paper_laws_lane.h"

/* The paper's FTSMC and NTSMC controllers (lanes/paper_laws_lane.h at one lane). diag may be
 * NULL when no diagnostics are wanted (the desired angles of eq. (16) are then not computed).
 * Return QS_OK, or QS_DOMAIN_THRUST when g + r <= 0, where eq. (2) has no positive thrust (the
 * horizontal torques are then 0). */
int qs_ftsmc_update(const qs_controller_params *params, qs_controller_memory *memory,
                    qs_real t_whole, qs_real t_fraction, qs_real dt, const qs_measurement *m,
                    const qs_setpoint *sp, qs_command *command, qs_real diag[12])
{
    qs_real scratch[12];
    int status;
    qs_lane_ftsmc_update(params, memory, t_whole, t_fraction, dt, m, NULL, sp, diag != NULL,
                         command, diag ? diag : scratch, &status);
    return status;
}

int qs_ntsmc_update(const qs_controller_params *params, qs_controller_memory *memory,
                    qs_real t_whole, qs_real t_fraction, qs_real dt, const qs_measurement *m,
                    const qs_setpoint *sp, qs_command *command, qs_real diag[12])
{
    qs_real scratch[12];
    int status;
    qs_lane_ntsmc_update(params, memory, t_whole, t_fraction, dt, m, NULL, sp, command,
                         diag ? diag : scratch, &status);
    return status;
}

/* E, E_dot and E_ddot of the FTSMC channel `axis` (QS_X or QS_Y) at a measurement, with
 * `torque` the applied tau_theta or tau_phi: eqs. (17)-(19) / (35)-(37) for the reference as the
 * controller computes them (the observer's estimate taken as zero), so that tests can check them
 * against finite differences. */
void qs_ftsmc_error_derivatives(const qs_controller_params *p, qs_real t,
                                const qs_measurement *m, const qs_setpoint *sp,
                                qs_real torque, int axis, qs_real out[3])
{
    qs_lane_tick k;
    qs_ftsmc_outputs o;
    qs_lane_tick_init(&k, p, m, NULL, sp, t, 0, p->ftsmc.frame, qs_lane_gamma_orders(p));
    qs_lane_altitude_law(&p->altitude, sp, m->position[2], m->velocity[2], k.r);
    if (p->ftsmc.acceleration == QS_ACCELERATION_MEASURED)
        qs_lane_measured_acceleration(&k);
    qs_lane_ftsmc_channel_update(&k, axis, 0, &o);
    out[0] = o.error;
    out[1] = o.error_dot;
    out[2] = o.torque_gain * torque + o.error_ddot_free;
}
