/* flight_task.h - the flight-controller task a firmware runs at a fixed rate (1 kHz here): from the
 * measurement of its estimator and the setpoint of its guidance to the command of a quadsmc
 * controller and, on a real vehicle, the rotor speeds through the mixer. Copy flight_task.h and
 * flight_task.c into a firmware and link it with libquadsmc_flight.a (README.md, "On a flight
 * computer"). No heap, no global state: the firmware owns the task's memory. */
#ifndef FLIGHT_TASK_H
#define FLIGHT_TASK_H

#include <stdint.h>
#include "quadsmc_controller.h"

typedef struct {
    const qs_controller_params *params;  /* the tuned controller, a constant in flash (generated
                                            by quadsmc.embedded.controller_source) */
    qs_controller_memory memory;         /* what the controller keeps between ticks */
    uint32_t rate_hz;                    /* ticks per second: the task's rate */
    qs_real dt;                          /* 1 / rate_hz, s */
    int mixed;                           /* 1: rotor speeds through params->mixer (a vehicle with
                                            a rotor layout); 0: the command alone */
    int saturated;                       /* the last tick's mixer could not reproduce the command */
} flight_task;

/* Sets up the task for a controller at rate_hz (mixed: 1 to fill rotor speeds). */
void flight_task_init(flight_task *task, const qs_controller_params *params, uint32_t rate_hz,
                      int mixed);

/* The time of a tick in two parts, t = t_whole + t_fraction, exact whole seconds and the rest,
 * so that a flight of hours keeps the controller's time to microseconds in float. */
void flight_task_time(const flight_task *task, uint32_t tick, qs_real *t_whole,
                      qs_real *t_fraction);

/* One tick: the command for the measurement and setpoint, and the rotor-speed commands (rad/s,
 * entries past the layout's rotors 0) when the task is mixed. Returns QS_OK, or the controller's
 * status when it cannot command (QS_DOMAIN_TILT, QS_DOMAIN_THRUST, QS_ERROR_CONFIG): the firmware's
 * failsafe takes over then. */
int flight_task_step(flight_task *task, uint32_t tick, const qs_measurement *measurement,
                     const qs_setpoint *setpoint, qs_command *command, qs_real rotor_speed[8]);

#endif /* FLIGHT_TASK_H */
