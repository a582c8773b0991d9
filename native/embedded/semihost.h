/* semihost.h - ARM semihosting (the debugger's system calls through BKPT 0xAB; QEMU with
 * -semihosting-config enable=on serves them): console output, files of the host, exit. */
#ifndef QS_SEMIHOST_H
#define QS_SEMIHOST_H

#include <stddef.h>

void sh_write0(const char *text);                   /* text to the console */
int sh_open(const char *path, int write);           /* a host file, binary; -1 on failure */
int sh_close(int handle);
size_t sh_read(int handle, void *buffer, size_t n); /* bytes read */
size_t sh_write(int handle, const void *buffer, size_t n);  /* bytes written */
long sh_file_length(int handle);
void sh_exit(int status);                           /* ends the emulation with this status */

#endif /* QS_SEMIHOST_H */
