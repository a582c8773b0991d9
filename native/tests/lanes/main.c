/* main.c - runs lane_check.c at every width this processor can run (native/Makefile builds it on
 * x86-64): scalar (W = 1, compiled for x86-64-v4 where the compiler can, so that -march alone
 * changes no bit), SSE2 (W = 2), AVX2 (x86-64-v3, W = 4) and AVX-512 (x86-64-v4, W = 8). */
#include <stdio.h>

int lane_check_scalar(long *checks);
int lane_check_sse2(long *checks);
int lane_check_avx2(long *checks);
int lane_check_avx512(long *checks);

int main(void)
{
    const char *names[4] = {"scalar", "sse2", "avx2", "avx512"};
    int (*const checks_of[4])(long *) = {lane_check_scalar, lane_check_sse2, lane_check_avx2,
                                         lane_check_avx512};
    int available[4] = {1, 1, 0, 0};
    int failed = 0, i;
    long passed = 0;
    __builtin_cpu_init();
    available[2] = __builtin_cpu_supports("x86-64-v3") != 0;
    available[3] = __builtin_cpu_supports("x86-64-v4") != 0;
    for (i = 0; i < 4; ++i) {
        long checks = 0;
        int f;
        if (!available[i]) {
            printf("INFO lanes %s: not on this processor, skipped\n", names[i]);
            continue;
        }
        f = checks_of[i](&checks);
        printf("INFO lanes %s: %ld checks, %d failed\n", names[i], checks, f);
        failed += f;
        passed += checks - f;
    }
    printf("%ld passed, %d failed\n", passed, failed);
    return failed != 0;
}
