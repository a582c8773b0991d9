/* mps2_an386.ld - the memory of QEMU's mps2-an386 machine (ARM's AN386 image of the MPS2 board: a
 * Cortex-M4 with FPU): 4 MiB of code memory (ZBT SSRAM1) from 0x00000000, where the vector table
 * sits, and 4 MiB of data memory (ZBT SSRAM2/3) from 0x20000000. The main stack, STACK_SIZE bytes,
 * ends at the top of data memory; the stack painter (measure.c) fills it between the limits
 * __stack_limit and the current stack pointer. .noinit holds buffers that need no clearing. */
ENTRY(reset_handler)

STACK_SIZE = 0x10000;

MEMORY
{
    CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    DATA (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

SECTIONS
{
    .vectors : { KEEP(*(.vectors)) } > CODE
    .text : {
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > CODE
    .ARM.exidx : { *(.ARM.exidx .ARM.exidx.* .gnu.linkonce.armexidx.*) } > CODE
    __data_load = LOADADDR(.data);
    .data : {
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > DATA AT > CODE
    .bss (NOLOAD) : {
        __bss_start = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > DATA
    .noinit (NOLOAD) : {            /* buffers the startup code need not clear */
        *(.noinit .noinit.*)
    } > DATA
    .stack (NOLOAD) : {
        . = ORIGIN(DATA) + LENGTH(DATA) - STACK_SIZE;
        __stack_limit = .;
        . += STACK_SIZE;
        __stack_top = .;
    } > DATA
}
