/* board.h - what the example firmware (main.c) expects of its board: the functions a flight
 * computer's own code provides (estimator, guidance, motor outputs, failsafe). */
#ifndef BOARD_H
#define BOARD_H

#include "quadsmc_controller.h"

void board_read_measurement(qs_measurement *measurement);   /* the estimator's latest state */
void board_read_setpoint(qs_setpoint *setpoint);            /* guidance: where to be now */
void board_write_rotor_speeds(const qs_real rotor_speed[8]);  /* to the motor controllers, rad/s */
void board_failsafe(int status);                            /* the controller cannot command */

#endif /* BOARD_H */
