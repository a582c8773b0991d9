/* measure.c - what a call costs on the emulated Cortex-M4F.
 *
 * Instructions: QEMU run with -icount shift=S advances its virtual clock by exactly 2^S ns per
 * instruction executed, and SysTick counts the 25 MHz processor clock of mps2-an386 from that
 * clock; so the SysTick ticks between two reads are 0.025 2^S instructions (25.6 at S = 10, the
 * value check.py passes), and check.py calibrates the ratio on a loop of known length. This counts
 * instructions, not cycles: QEMU is not cycle-accurate (docs/embedded.md estimates cycles).
 *
 * Stack: a window of bytes below the current stack pointer is painted with a pattern before a
 * call; after it, the lowest word no longer holding the pattern gives the depth the call
 * reached (the deepest write; a call could in principle write the pattern itself, which the
 * static analysis of check.py bounds from above). */
#include "measure.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

enum { MARGIN = 64 };
#define PATTERN 0xC5A3F00Du

extern uint32_t __stack_limit[];

void measure_init(void)
{
    SYST_RVR = 0xFFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 5;   /* enable, processor clock, no interrupt */
}

uint32_t measure_ticks(void)
{
    return SYST_CVR;   /* counts down */
}

uint32_t measure_ticks_since(uint32_t start)
{
    return (start - SYST_CVR) & 0xFFFFFFu;
}

uint32_t measure_stack_pointer(void)
{
    uint32_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    return sp;
}

/* The window starts MARGIN bytes below this function's own frame, so painting never touches a
 * live word; the measured call runs from the caller's frame above it. */
void measure_paint_stack(uint32_t window)
{
    volatile uint32_t *top = (volatile uint32_t *)(measure_stack_pointer() - MARGIN);
    volatile uint32_t *p = (volatile uint32_t *)((uint32_t)top - window);
    if ((uint32_t)p < (uint32_t)__stack_limit)
        p = (volatile uint32_t *)__stack_limit;
    for (; p < top; ++p)
        *p = PATTERN;
}

uint32_t measure_painted_depth(uint32_t sp, uint32_t window)
{
    const volatile uint32_t *p = (const volatile uint32_t *)(sp - MARGIN - window);
    if ((uint32_t)p < (uint32_t)__stack_limit)
        p = (const volatile uint32_t *)__stack_limit;
    while ((uint32_t)p < sp && *p == PATTERN)
        ++p;
    return sp - (uint32_t)p;   /* window or more: the window overflowed */
}
