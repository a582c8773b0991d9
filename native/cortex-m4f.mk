# cortex-m4f.mk - how the flight code is compiled for a Cortex-M4F (included by Makefile and
# embedded/Makefile). -fno-math-errno: the host builds use it too (so both compile the same
# semantics), and it lets sqrtf, fabsf and fmaf become the FPU's VSQRT, VABS and VFMA instead of
# library calls that could write errno (docs/embedded.md). It does not stop a library function from
# writing errno: the flight code calls none that can (elementary.c), which the symbol scan checks.
# -ffp-contract=off: no FMA the source does not write (the ISO -std=c99 default, stated because the
# lane kernels, compiled in GNU mode per ISA level, must not contract either: docs/lanes.md).
ARM_CC = arm-none-eabi-gcc
ARM_AR = arm-none-eabi-ar
CORTEX_M4F_CFLAGS = -std=c99 -O2 -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard \
                    -DQS_USE_FLOAT -fno-math-errno -ffp-contract=off -Wall -Wextra -Werror -pedantic \
                    -Wdouble-promotion -ffunction-sections -fdata-sections -fstack-usage
