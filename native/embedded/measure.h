/* measure.h - instructions and stack depth of a call on the emulated Cortex-M4 (measure.c). */
#ifndef QS_MEASURE_H
#define QS_MEASURE_H

#include <stdint.h>

void measure_init(void);                /* SysTick free-running on the processor clock */
uint32_t measure_ticks(void);           /* SysTick ticks elapsed (mod 2^24) */
uint32_t measure_ticks_since(uint32_t start);
/* Fill `window` bytes of stack below the caller's frame with a pattern; then the depth below sp
 * that a call wrote (window or more: the window was too small). */
void measure_paint_stack(uint32_t window);
uint32_t measure_painted_depth(uint32_t sp, uint32_t window);
uint32_t measure_stack_pointer(void);

#endif /* QS_MEASURE_H */
