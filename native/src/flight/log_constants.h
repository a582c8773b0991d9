/* log_constants.h - the constants of the core's log (flight/elementary.c's log_parts, and
 * lanes/lane_log.h over lanes in double): ln 2 in two parts, the high one with trailing zero
 * bits so that k ln2_hi is exact, and the series of 2 atanh s in s^2, 1/(2n + 1) for
 * n = 1 .. 10, of which the first QS_LOG_ORDER are used. */
#ifndef QUADSMC_LOG_CONSTANTS_H
#define QUADSMC_LOG_CONSTANTS_H

#include "quadsmc_config.h"

#ifdef QS_USE_FLOAT
#define QS_LN2_HI QS_R(6.93138122558593750e-01)     /* 0x3f317180: 12 trailing zero bits */
#define QS_LN2_LO QS_R(9.05800061445916141e-06)
#define QS_LOG_ORDER 4                              /* f^10 / 11 < 2^-25 on |f| <= 0.172 */
#else
#define QS_LN2_HI QS_R(6.93147180369123816490e-01)  /* fdlibm's ln2_hi: 32 trailing zero bits */
#define QS_LN2_LO QS_R(1.90821492927058770002e-10)
#define QS_LOG_ORDER 10                             /* f^22 / 23 < 2^-54 */
#endif

/* 1/(2n + 1), n = 1 .. 10 (R of log_parts is twice the series) */
#define QS_LOG_COEFFICIENTS {                                           \
    QS_R(3.33333333333333333333e-1), QS_R(2.00000000000000000000e-1), \
    QS_R(1.42857142857142857143e-1), QS_R(1.11111111111111111111e-1), \
    QS_R(9.09090909090909090909e-2), QS_R(7.69230769230769230769e-2), \
    QS_R(6.66666666666666666667e-2), QS_R(5.88235294117647058824e-2), \
    QS_R(5.26315789473684210526e-2), QS_R(4.76190476190476190476e-2)  \
}

#endif /* QUADSMC_LOG_CONSTANTS_H */
