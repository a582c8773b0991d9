/* elementary.c - exp, expm1, tanh, log and pow for the flight code, written so that no call can
 * write errno (C99 lets libm's exp, expm1, tanh, log and pow report range and domain errors there,
 * and newlib does: errno is its writable global reent structure, which a flight computer's code
 * must not touch; docs/embedded.md). The one libm function called is frexp, which C99 gives no
 * errors.
 *
 * Method (Cody and Waite; Muller, "Elementary Functions", ch. 11):
 *   exp:   x = k ln 2 + r, |r| <= ln 2 / 2, ln 2 split in a high part with trailing zeros (k ln2_hi
 *          exact) and the rest; e^r = 1 + expm1(r) by its Taylor series to the order where the
 *          next term is below half an ulp; 2^k applied by exact multiplications by powers of two.
 *   expm1: 2^k expm1(r) + (2^k - 1), the same reduction, the second term exact.
 *   tanh:  tanh(|x|) = expm1(2|x|) / (expm1(2|x|) + 2), odd, 1 beyond where it rounds to 1.
 *   log:   x = 2^k (1 + f), 1 + f in [sqrt(1/2), sqrt(2)), log(1 + f) = 2 atanh(f / (2 + f)) by
 *          its series, the small terms added last (fdlibm's arrangement); log x kept as hi + lo.
 *   pow:   x^e = e^(e log x) for x > 0, e log x carried in two parts (an exact product by fma).
 *   sin, cos: lanes/lane_sincos.h (fdlibm), one lane.
 *   cbrt (double): lanes/lane_cbrt.h (glibc's method), one lane.
 *   atan2 (double): lanes/lane_atan2.h (fdlibm's reductions and polynomial), one lane.
 * Errors against a correctly rounded result are measured in native/tests/test_elementary.c. */
#include "flight_internal.h"
#include "../lanes/lane_atan2.h"
#include "../lanes/lane_cbrt.h"
#include "log_constants.h"
#include "../lanes/lane_sincos.h"

#ifdef QS_USE_FLOAT
#define EXP_ORDER 8                              /* r^9 / 9! < 2^-25 r on |r| <= ln 2 / 2 */
#define EXP_MAX QS_R(88.72283)                   /* e^x overflows beyond */
#define EXP_MIN QS_R(-103.97208)                 /* e^x underflows to 0 beyond */
#define TANH_ONE QS_R(9.1)                       /* tanh(x) rounds to 1 beyond */
#else
#define EXP_ORDER 14                             /* r^15 / 15! < 2^-54 r */
#define EXP_MAX QS_R(709.782712893384)
#define EXP_MIN QS_R(-745.1332191019412)
#define TANH_ONE QS_R(19.1)
#endif
#define INV_LN2 QS_R(1.44269504088896340736)
#define HALF_LN2 QS_R(0.346573590279972654709)
#define TWO_POW_60 QS_R(1152921504606846976.0)
#define TWO_POW_M60 QS_R(8.67361737988403547206e-19)

/* 1/n!, n = 2 .. 14 (the first EXP_ORDER - 1 are used) */
static const qs_real EXPM1_COEFFICIENT[13] = {
    QS_R(5.00000000000000000000e-1), QS_R(1.66666666666666666667e-1),
    QS_R(4.16666666666666666667e-2), QS_R(8.33333333333333333333e-3),
    QS_R(1.38888888888888888889e-3), QS_R(1.98412698412698412698e-4),
    QS_R(2.48015873015873015873e-5), QS_R(2.75573192239858906526e-6),
    QS_R(2.75573192239858906526e-7), QS_R(2.50521083854417187751e-8),
    QS_R(2.08767569878680989792e-9), QS_R(1.60590438368216145994e-10),
    QS_R(1.14707455977297247139e-11)
};

static const qs_real LOG_COEFFICIENT[10] = QS_LOG_COEFFICIENTS;

/* y 2^k, exactly unless the result is subnormal (then rounded at most once per factor 2^60). */
static qs_real scale_by_power_of_two(qs_real y, long k)
{
    qs_real factor, base;
    unsigned long n;
    while (k > 60) {
        y *= TWO_POW_60;
        k -= 60;
    }
    while (k < -60) {
        y *= TWO_POW_M60;
        k += 60;
    }
    base = k < 0 ? QS_R(0.5) : 2;
    n = (unsigned long)(k < 0 ? -k : k);
    factor = 1;
    while (n) {   /* base^n by squaring: every product is a power of two, exact */
        if (n & 1u)
            factor *= base;
        base *= base;
        n >>= 1;
    }
    return y * factor;
}

/* expm1(r) = r + r^2/2! + ... + r^EXP_ORDER/EXP_ORDER! by Horner's scheme. */
static qs_real expm1_series(qs_real r)
{
    qs_real p = EXPM1_COEFFICIENT[EXP_ORDER - 2];
    int n;
    for (n = EXP_ORDER - 3; n >= 0; --n)
        p = p * r + EXPM1_COEFFICIENT[n];
    return r + r * r * p;
}

/* x = k ln 2 + r with |r| <= ln 2 / 2 (k ln2_hi exact); returns k. */
static long reduce_ln2(qs_real x, qs_real *r)
{
    const long k = (long)(x * INV_LN2 + (x < 0 ? QS_R(-0.5) : QS_R(0.5)));   /* nearest */
    *r = (x - (qs_real)k * QS_LN2_HI) - (qs_real)k * QS_LN2_LO;
    return k;
}

qs_real qs_exp(qs_real x)
{
    qs_real r;
    long k;
    if (x != x)
        return x;
    if (x > EXP_MAX)
        return (qs_real)HUGE_VAL;
    if (x < EXP_MIN)
        return 0;
    k = reduce_ln2(x, &r);
    return scale_by_power_of_two(1 + expm1_series(r), k);
}

/* e^x - 1 = 2^k expm1(r) + (2^k - 1), the second term exact for the k where it matters. */
qs_real qs_expm1(qs_real x)
{
    qs_real r;
    long k;
    if (x != x)
        return x;
    if (x > EXP_MAX)
        return (qs_real)HUGE_VAL;
    if (x < -2 * TANH_ONE)   /* e^x below half an ulp of 1 */
        return -1;
    k = reduce_ln2(x, &r);
    if (k == 0)
        return expm1_series(r);
    return (scale_by_power_of_two(1, k) - 1) + scale_by_power_of_two(expm1_series(r), k);
}

qs_real qs_tanh(qs_real x)
{
    const qs_real a = QS_FABS(x);
    qs_real t, e;
    if (x != x)
        return x;
    if (a >= TANH_ONE)
        t = 1;
    else {
        e = qs_expm1(2 * a);
        t = e / (e + 2);
    }
    return x < 0 ? -t : t;
}

/* log x as hi + lo (|lo| below an ulp of hi), for x > 0 finite: x = 2^k (1 + f), 1 + f in
 * [sqrt(1/2), sqrt(2)), log(1 + f) = 2 atanh(s) = 2 s + s R(s^2), s = f / (2 + f), written as
 * f - (f^2/2 - s (f^2/2 + R)) so that the small part is added last (fdlibm's e_log.c). */
static void log_parts(qs_real x, qs_real *hi, qs_real *lo)
{
    qs_real m, f, s, z, big, R, hfsq, small, sum, error;
    int k, n;
    m = QS_FREXP(x, &k);
    if (m < QS_R(0.70710678118654752440)) {
        m *= 2;
        k -= 1;
    }
    f = m - 1;   /* exact (Sterbenz) */
    s = f / (2 + f);
    z = s * s;
    R = LOG_COEFFICIENT[QS_LOG_ORDER - 1];
    for (n = QS_LOG_ORDER - 2; n >= 0; --n)
        R = R * z + LOG_COEFFICIENT[n];
    R *= 2 * z;
    hfsq = QS_R(0.5) * f * f;
    small = (qs_real)k * QS_LN2_LO - (hfsq - s * (hfsq + R));
    big = (qs_real)k * QS_LN2_HI;   /* exact */
    sum = big + f;               /* big + f = sum + error exactly (two-sum, larger first) */
    error = QS_FABS(big) >= QS_FABS(f) ? (big - sum) + f : (f - sum) + big;
    error += small;
    *hi = sum + error;           /* renormalised: |lo| within half an ulp of hi */
    *lo = (sum - *hi) + error;
}

qs_real qs_log(qs_real x)
{
    qs_real hi, lo;
    if (!(x > 0))   /* 0, negative or NaN */
        return x == 0 ? -(qs_real)HUGE_VAL : (qs_real)NAN;
    if (x - x != 0)  /* +inf */
        return x;
    log_parts(x, &hi, &lo);
    return hi + lo;
}

/* x^e = e^(e log x) with e log x carried as y + y_lo (an exact product by fma), so that the
 * result keeps a few ulps even where |e log x| is large: e^(y + y_lo) = e^y (1 + y_lo). */
qs_real qs_pow_positive(qs_real x, qs_real e)
{
    qs_real hi, lo, y, y_lo;
    if (e == 0 || x == 1)
        return 1;
    if (x == 0)
        return e > 0 ? 0 : (qs_real)HUGE_VAL;
    if (!(x > 0) || x - x != 0 || e - e != 0)   /* NaN, infinite: the plain formula */
        return qs_exp(e * qs_log(x));
    log_parts(x, &hi, &lo);
    y = e * hi;
    y_lo = QS_FMA(e, hi, -y) + e * lo;
    return qs_exp(y) * (1 + y_lo);
}

/* sin and cos, in both precisions: the branch-free fdlibm reduction and kernels of
 * lanes/lane_sincos.h at one lane, so the same bits as every lane of the batch kernels
 * (docs/lanes.md). One lane may branch where the lanes cannot: it skips the reduction's two-sums
 * when n = 0 (|x| < pi/4 about: the reduction is then x itself, exactly) and evaluates only the
 * kernels the quadrant needs; the results are the bits qs_lane_sincos gives (test_elementary.c
 * compares them). In float they also spare the flight computer newlib's sinf and cosf, whose
 * reduction of large arguments (Payne and Hanek) costs 2.8 KB of flash and 480 bytes of stack that
 * the flight code's arguments (angles, phases already reduced) never need. Accurate to 0.8 ulp for
 * |x| <= 2^27 (double) or 2^12 (float), NaN beyond (native/tests/test_elementary.c). */

/* n = 0: t is the rounder itself (then |x| < pi/4 about, and x is in the range) */
#define REDUCES_TO_ITSELF(x) ((x) * QS_SINCOS_TWO_OVER_PI + QS_SINCOS_ROUNDER == QS_SINCOS_ROUNDER)
#define OUT_OF_RANGE(x) (!(QS_FABS(x) <= QS_SINCOS_MAX))

void qs_sincos(qs_real x, qs_real *s, qs_real *c)
{
    qs_real n, y0, y1, ks, kc;
    unsigned q;
    if (REDUCES_TO_ITSELF(x)) {
        *s = qs_lane_sin_kernel0(x);
        *c = qs_lane_cos_kernel0(x);
        return;
    }
    if (OUT_OF_RANGE(x)) {
        *s = *c = x - x + (qs_real)NAN;
        return;
    }
    q = (unsigned)(qs_lane_reduce_pio2(x, &n, &y0, &y1) & 3);
    ks = qs_lane_sin_kernel(y0, y1);
    kc = qs_lane_cos_kernel(y0, y1);
    *s = q & 1 ? kc : ks;              /* quadrants 1, 3: swapped */
    *c = q & 1 ? ks : kc;
    if (q & 2)                         /* 2, 3: sin negated */
        *s = -*s;
    if ((q + 1) & 2)                   /* 1, 2: cos negated */
        *c = -*c;
}

/* sin x (cosine 0) or cos x (cosine 1) */
static qs_real sin_or_cos(qs_real x, unsigned cosine)
{
    qs_real n, y0, y1, k;
    unsigned q;
    if (REDUCES_TO_ITSELF(x))
        return cosine ? qs_lane_cos_kernel0(x) : qs_lane_sin_kernel0(x);
    if (OUT_OF_RANGE(x))
        return x - x + (qs_real)NAN;
    q = (unsigned)(qs_lane_reduce_pio2(x, &n, &y0, &y1) & 3) + cosine;   /* cos x = sin(x + pi/2) */
    k = q & 1 ? qs_lane_cos_kernel(y0, y1) : qs_lane_sin_kernel(y0, y1);
    return q & 2 ? -k : k;
}

qs_real qs_sin(qs_real x)
{
    return sin_or_cos(x, 0);
}

qs_real qs_cos(qs_real x)
{
    return sin_or_cos(x, 1);
}

#ifndef QS_USE_FLOAT
qs_real qs_cbrt(qs_real x)
{
    return qs_lane_cbrt(x);
}

qs_real qs_atan2(qs_real y, qs_real x)
{
    return qs_lane_atan2_branch_free(y, x);
}
#endif
