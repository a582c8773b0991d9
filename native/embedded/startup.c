/* startup.c - reset and fault handling for the Cortex-M4F of mps2-an386: the vector table, the
 * copy of .data and the clearing of .bss, the FPU enabled (CPACR: full access to CP10 and CP11),
 * then main; a fault ends the emulation with status 3 after naming it. */
#include <stdint.h>
#include "semihost.h"

int main(void);

extern uint32_t __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[];
extern uint32_t __stack_top[];

void reset_handler(void);
static void fault_handler(void);

#define CPACR (*(volatile uint32_t *)0xE000ED88u)

/* An entry of the vector table: the initial stack pointer, then the handlers. */
typedef union {
    uint32_t *stack;
    void (*handler)(void);
} vector;

__attribute__((section(".vectors"), used))
static const vector vector_table[16] = {
    {.stack = __stack_top},        /* initial main stack pointer */
    {.handler = reset_handler},
    {.handler = fault_handler},    /* NMI */
    {.handler = fault_handler},    /* HardFault */
    {.handler = fault_handler},    /* MemManage */
    {.handler = fault_handler},    /* BusFault */
    {.handler = fault_handler},    /* UsageFault */
    {0}, {0}, {0}, {0},
    {.handler = fault_handler},    /* SVCall */
    {.handler = fault_handler},    /* DebugMonitor */
    {0},
    {.handler = fault_handler},    /* PendSV */
    {.handler = fault_handler}     /* SysTick (never enabled as an interrupt here) */
};

void reset_handler(void)
{
    uint32_t *src = __data_load, *dst = __data_start;
    while (dst < __data_end)
        *dst++ = *src++;
    for (dst = __bss_start; dst < __bss_end; ++dst)
        *dst = 0;
    CPACR |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    sh_exit(main());
}

static void fault_handler(void)
{
    sh_write0("harness: fault (HardFault, bus, usage or memory management)\n");
    sh_exit(3);
}
