/* quadsmc_config.h - the real type of the core and the math functions that go with it.
 *
 * Build with -DQS_USE_FLOAT to make every per-step computation single precision
 * (flight-controller targets); the default is double. Nothing here allocates or has state. */
#ifndef QUADSMC_CONFIG_H
#define QUADSMC_CONFIG_H

#include <float.h>
#include <math.h>

#ifdef QS_USE_FLOAT
typedef float qs_real;
#define QS_R(x) x##f
#define QS_SIN sinf
#define QS_COS cosf
#define QS_TAN tanf
#define QS_ATAN atanf
#define QS_ATAN2 atan2f
#define QS_EPSILON FLT_EPSILON   /* the spacing of qs_real at 1 */
#define QS_SQRT sqrtf
#define QS_EXP expf
#define QS_EXPM1 expm1f
#define QS_LOG logf
#define QS_POW powf
#define QS_CBRT cbrtf
#define QS_FABS fabsf
#define QS_TANH tanhf
#define QS_FLOOR floorf
#define QS_ATAN2 atan2f
#define QS_ASIN asinf
#define QS_FMA fmaf
#define QS_FREXP frexpf
#else
typedef double qs_real;
#define QS_R(x) x
#define QS_SIN sin
#define QS_COS cos
#define QS_TAN tan
#define QS_ATAN atan
#define QS_ATAN2 atan2
#define QS_EPSILON DBL_EPSILON
#define QS_SQRT sqrt
#define QS_EXP exp
#define QS_EXPM1 expm1
#define QS_LOG log
#define QS_POW pow
#define QS_CBRT cbrt
#define QS_FABS fabs
#define QS_TANH tanh
#define QS_FLOOR floor
#define QS_ATAN2 atan2
#define QS_ASIN asin
#define QS_FMA fma
#define QS_FREXP frexp
#endif

#define QS_PI QS_R(3.14159265358979323846)

#endif /* QUADSMC_CONFIG_H */
