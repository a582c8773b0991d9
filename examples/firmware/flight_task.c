/* flight_task.c - one tick of a firmware's flight controller (flight_task.h). */
#include "flight_task.h"

void flight_task_init(flight_task *task, const qs_controller_params *params, uint32_t rate_hz,
                      int mixed)
{
    task->params = params;
    qs_controller_reset(&task->memory);
    task->rate_hz = rate_hz;
    task->dt = 1 / (qs_real)rate_hz;
    qs_controller_prepare(params, &task->memory, task->dt);   /* every tick then costs the same */
    task->mixed = mixed;
    task->saturated = 0;
}

void flight_task_time(const flight_task *task, uint32_t tick, qs_real *t_whole,
                      qs_real *t_fraction)
{
    *t_whole = (qs_real)(tick / task->rate_hz);
    *t_fraction = (qs_real)(tick % task->rate_hz) * task->dt;
}

int flight_task_step(flight_task *task, uint32_t tick, const qs_measurement *measurement,
                     const qs_setpoint *setpoint, qs_command *command, qs_real rotor_speed[8])
{
    qs_real t_whole, t_fraction, moment[3];
    int status, i;
    flight_task_time(task, tick, &t_whole, &t_fraction);
    status = qs_controller_update_split(task->params, &task->memory, t_whole, t_fraction,
                                        task->dt, measurement, setpoint, command, NULL);
    if (status != QS_OK || !task->mixed) {
        for (i = 0; i < 8; ++i)
            rotor_speed[i] = 0;
        task->saturated = 0;
        return status;
    }
    task->saturated = qs_command_to_rotor_speeds(task->params, measurement, command, moment,
                                                 rotor_speed);
    return QS_OK;
}
