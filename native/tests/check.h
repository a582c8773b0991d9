/* check.h - a minimal test harness for the C tests: CHECK prints and counts, check_summary
 * prints the closing line "N passed, M failed" and returns the exit status. */
#ifndef QUADSMC_CHECK_H
#define QUADSMC_CHECK_H

#include <math.h>
#include <stdio.h>

static int check_passed = 0;
static int check_failed = 0;

#define CHECK(cond, ...)                                                   \
    do {                                                                   \
        if (cond) {                                                        \
            ++check_passed;                                                \
        } else {                                                           \
            ++check_failed;                                                \
            printf("FAIL %s:%d: ", __FILE__, __LINE__);                    \
            printf(__VA_ARGS__);                                           \
            printf("\n");                                                  \
        }                                                                  \
    } while (0)

#define CHECK_CLOSE(a, b, tol, what)                                       \
    CHECK(fabs((double)(a) - (double)(b)) <= (tol), "%s: %.17g vs %.17g (tol %g)", what, \
          (double)(a), (double)(b), (double)(tol))

static int check_summary(void)
{
    printf("%d passed, %d failed\n", check_passed, check_failed);
    return check_failed != 0;
}

#endif /* QUADSMC_CHECK_H */
