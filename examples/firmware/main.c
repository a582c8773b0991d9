/* main.c - a bare-metal Cortex-M4F firmware skeleton around the flight task: SysTick interrupts
 * at 1 kHz, and each interrupt reads the measurement and the setpoint, steps the controller and
 * writes the rotor speeds. The controller's parameters are a constant generated from a quadsmc
 * scenario (flight_params.c, by quadsmc.embedded.controller_source); the board functions are the
 * firmware's own (board.h). The task's memory is the firmware's one static object. */
#include <stdint.h>
#include "board.h"
#include "flight_task.h"

#define CORE_CLOCK_HZ 168000000u   /* the board's core clock (an STM32F4 at 168 MHz, say) */
#define TASK_RATE_HZ 1000u

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

extern const qs_controller_params flight_params;   /* flight_params.c */

static flight_task task;
static volatile uint32_t tick;

void SysTick_Handler(void)
{
    qs_measurement measurement;
    qs_setpoint setpoint;
    qs_command command;
    qs_real rotor_speed[8];
    int status;
    board_read_measurement(&measurement);
    board_read_setpoint(&setpoint);
    status = flight_task_step(&task, tick, &measurement, &setpoint, &command, rotor_speed);
    if (status != QS_OK)
        board_failsafe(status);
    else
        board_write_rotor_speeds(rotor_speed);
    tick = tick + 1;
}

int main(void)
{
    flight_task_init(&task, &flight_params, TASK_RATE_HZ, 1);
    SYST_RVR = CORE_CLOCK_HZ / TASK_RATE_HZ - 1;   /* an interrupt every millisecond */
    SYST_CVR = 0;
    SYST_CSR = 7;                                   /* processor clock, interrupt, enable */
    for (;;)
        __asm__ volatile("wfi");
}
