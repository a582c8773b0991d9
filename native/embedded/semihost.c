/* semihost.c - ARM semihosting calls (ARM DUI 0471, "Semihosting operations"): the operation in
 * r0, a pointer to its argument block in r1, BKPT 0xAB on M-profile; the result comes back in r0. */
#include <string.h>
#include "semihost.h"

enum {
    SYS_OPEN = 0x01, SYS_CLOSE = 0x02, SYS_WRITE0 = 0x04, SYS_WRITE = 0x05, SYS_READ = 0x06,
    SYS_FLEN = 0x0C, SYS_EXIT_EXTENDED = 0x20
};

static long semihost(int operation, void *argument)
{
    register long r0 __asm__("r0") = operation;
    register void *r1 __asm__("r1") = argument;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void sh_write0(const char *text)
{
    semihost(SYS_WRITE0, (void *)text);
}

int sh_open(const char *path, int write)
{
    long block[3];
    block[0] = (long)path;
    block[1] = write ? 5 : 1;   /* "wb" : "rb" (ISO C fopen mode index) */
    block[2] = (long)strlen(path);
    return (int)semihost(SYS_OPEN, block);
}

int sh_close(int handle)
{
    long block[1];
    block[0] = handle;
    return (int)semihost(SYS_CLOSE, block);
}

size_t sh_read(int handle, void *buffer, size_t n)
{
    long block[3];
    block[0] = handle;
    block[1] = (long)buffer;
    block[2] = (long)n;
    return n - (size_t)semihost(SYS_READ, block);   /* r0: the bytes NOT read */
}

size_t sh_write(int handle, const void *buffer, size_t n)
{
    long block[3];
    block[0] = handle;
    block[1] = (long)buffer;
    block[2] = (long)n;
    return n - (size_t)semihost(SYS_WRITE, block);  /* r0: the bytes NOT written */
}

long sh_file_length(int handle)
{
    long block[1];
    block[0] = handle;
    return semihost(SYS_FLEN, block);
}

void sh_exit(int status)
{
    long block[2];
    block[0] = 0x20026;   /* ADP_Stopped_ApplicationExit */
    block[1] = status;
    semihost(SYS_EXIT_EXTENDED, block);
    for (;;) {
    }
}
