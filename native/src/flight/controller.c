/* controller.c - the one controller interface: update(params, memory, t, dt, measurement,
 * setpoint) -> command, a switch on the kind; and the conversion of a command into what a plant
 * takes (the paper's inputs, or rotor speeds through the mixer). */
#include <string.h>
#include "flight_internal.h"

void qs_controller_reset(qs_controller_memory *memory)
{
    memory->initialised = 0;
    memory->theta_filter[0] = memory->theta_filter[1] = 0;
    memory->phi_filter[0] = memory->phi_filter[1] = 0;
    memory->filter_decay = memory->filter_omega = memory->filter_dt = 0;
    qs_pid_reset(&memory->pid);
    memory->sta_position[0] = memory->sta_position[1] = memory->sta_position[2] = 0;
    memory->sta_attitude[0] = memory->sta_attitude[1] = memory->sta_attitude[2] = 0;
    memset(memory->observer, 0, sizeof memory->observer);
    memset(memory->observer_step, 0, sizeof memory->observer_step);
    memory->observer_omega = memory->observer_dt = 0;
}

/* The dt-dependent constants of a law, computed ahead as its first update would compute them (the
 * same functions, so the same bits): the NTSMC command filter's exp(-omega dt) and the FTSMC
 * observer's exact discretisation. */
void qs_controller_prepare(const qs_controller_params *params, qs_controller_memory *memory,
                           qs_real dt)
{
    if (params->kind == QS_CONTROLLER_NTSMC && params->ntsmc.command_filter_omega > 0) {
        const qs_real omega = params->ntsmc.command_filter_omega;
        memory->filter_decay = QS_EXP(-omega * dt);
        memory->filter_omega = omega;
        memory->filter_dt = dt;
    }
    if (params->kind == QS_CONTROLLER_FTSMC
        && params->ftsmc.acceleration == QS_ACCELERATION_OBSERVER) {
        const qs_real omega = params->ftsmc.observer_bandwidth;
        qs_ftsmc_observer_coefficients(omega, dt, memory->observer_step);
        memory->observer_omega = omega;
        memory->observer_dt = dt;
    }
}

int qs_controller_reads_rotation(int kind)
{
    return kind == QS_CONTROLLER_SE3 || kind == QS_CONTROLLER_PID || kind == QS_CONTROLLER_STA;
}

/* The paper's laws hold only while |theta|, |phi| < pi/2 (eq. 2 divides by their cosines). */
static int paper_angles_in_domain(const qs_measurement *m)
{
    return QS_FABS(m->euler[0]) < QS_PI / 2 && QS_FABS(m->euler[1]) < QS_PI / 2;
}

/* One tick of the controller of params->kind: its update, after the domain check of the paper's
 * laws; controllers that keep no diagnostics get them zeroed. */
int qs_controller_update_split(const qs_controller_params *params, qs_controller_memory *memory,
                               qs_real t_whole, qs_real t_fraction, qs_real dt,
                               const qs_measurement *m, const qs_setpoint *sp, qs_command *command,
                               qs_real diag[12])
{
    int i;
    switch (params->kind) {
    case QS_CONTROLLER_FTSMC:
    case QS_CONTROLLER_NTSMC:
        if (!paper_angles_in_domain(m)) {
            command->kind = QS_COMMAND_EULER;
            command->thrust = command->torque[0] = command->torque[1] = command->torque[2] = 0;
            return QS_DOMAIN_TILT;
        }
        if (params->kind == QS_CONTROLLER_FTSMC)
            return qs_ftsmc_update(params, memory, t_whole, t_fraction, dt, m, sp, command, diag);
        return qs_ntsmc_update(params, memory, t_whole, t_fraction, dt, m, sp, command, diag);
    case QS_CONTROLLER_SE3:
        qs_se3_update(&params->se3, &params->model, m, sp, command);
        break;
    case QS_CONTROLLER_PID:   /* PID and STA write their own diagnostics */
        qs_pid_update(&params->pid, &params->model, &params->mixer, &memory->pid,
                      !memory->initialised, dt, m, sp, command, diag);
        memory->initialised = 1;
        return QS_OK;
    case QS_CONTROLLER_STA:
        qs_sta_update(&params->sta, &params->model, dt, m, sp, memory->sta_position,
                      memory->sta_attitude, command, diag);
        memory->initialised = 1;
        return QS_OK;
    default:
        return QS_ERROR_CONFIG;
    }
    if (diag)
        for (i = 0; i < 12; ++i)
            diag[i] = 0;
    memory->initialised = 1;
    return QS_OK;
}

int qs_controller_update(const qs_controller_params *params, qs_controller_memory *memory,
                         qs_real t, qs_real dt, const qs_measurement *m, const qs_setpoint *sp,
                         qs_command *command, qs_real diag[12])
{
    return qs_controller_update_split(params, memory, t, 0, dt, m, sp, command, diag);
}

int qs_command_to_rotor_speeds(const qs_controller_params *params, const qs_measurement *m,
                               const qs_command *command, qs_real moment[3],
                               qs_real speed_command[8])
{
    int i;
    if (command->kind == QS_COMMAND_EULER)
        qs_moment_from_euler_accel(params->model.inertia, m, command->torque, moment);
    else
        for (i = 0; i < 3; ++i)
            moment[i] = command->torque[i];
    return qs_mixer_allocate(&params->mixer, command->thrust, moment, speed_command);
}

void qs_command_to_paper_input(const qs_controller_params *params, const qs_measurement *m,
                               const qs_command *command, qs_real input[4])
{
    input[QS_U] = command->thrust;
    if (command->kind == QS_COMMAND_EULER) {
        input[QS_TAU_THETA] = command->torque[0];
        input[QS_TAU_PHI] = command->torque[1];
        input[QS_TAU_PSI] = command->torque[2];
    } else {
        qs_euler_accel_from_moment(params->model.inertia, m, command->torque,
                                   &input[QS_TAU_THETA]);
    }
}
