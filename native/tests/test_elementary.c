/* test_elementary.c - the flight code's errno-free elementary functions (flight/elementary.c) and
 * its sine and cosine (lanes/lane_sincos.h) against long double libm (an oracle some 11 bits finer than double), in ulps of qs_real over
 * sweeps of their arguments; their special values; that none of them writes errno even where C99
 * lets libm report a range or domain error; and the Table 1 sinusoids at t = 10,000 s given in two
 * parts (sinusoids.c) against the closed form: in float as accurate as at t = 0, in double within
 * 1e-10 of the amplitude; in double, the core's cube root (lanes/lane_cbrt.h) against long double
 * and, where libm is glibc's, bit for bit against its cbrt, and the core's atan2
 * (lanes/lane_atan2.h) against long double and C99's special values. Built strict, sanitized
 * and float by native/Makefile. */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "../src/internal.h"
#include "../src/lanes/lane_atan2.h"
#include "../src/lanes/lane_sincos.h"

#ifdef QS_USE_FLOAT
#define MANTISSA_BITS 24
#define SPACING_MIN 0x1p-149L   /* the smallest subnormal */
#define EXP_RANGE 87.0L
#else
#define MANTISSA_BITS 53
#define SPACING_MIN 0x1p-1074L
#define EXP_RANGE 700.0L
#endif

/* |computed - exact| in units of the last place of qs_real at exact (the subnormals' spacing
 * below the normal range). */
static double ulps(qs_real computed, long double exact)
{
    int e;
    long double spacing;
    if (exact == 0)
        return computed == 0 ? 0 : 1e30;
    frexpl(exact, &e);
    spacing = ldexpl(1.0L, e - MANTISSA_BITS);
    spacing = spacing < SPACING_MIN ? SPACING_MIN : spacing;
    return (double)(fabsl((long double)computed - exact) / spacing);
}

typedef qs_real (*unary)(qs_real);
typedef long double (*unary_l)(long double);

/* The largest error in ulps of f against the oracle on n points evenly spread over [lo, hi]. */
static double sweep(unary f, unary_l oracle, long double lo, long double hi, int n)
{
    double worst = 0;
    int i;
    for (i = 0; i <= n; ++i) {
        const qs_real x = (qs_real)(lo + (hi - lo) * (long double)i / (long double)n);
        const double u = ulps(f(x), oracle((long double)x));
        if (u > worst)
            worst = u;
    }
    return worst;
}

static qs_real sqrt_pow(qs_real x) { return qs_pow_positive(x, QS_R(0.7)); }
static long double sqrt_pow_l(long double x) { return powl(x, (long double)QS_R(0.7)); }
static qs_real cube_pow(qs_real x) { return qs_pow_positive(x, QS_R(1.9)); }
static long double cube_pow_l(long double x) { return powl(x, (long double)QS_R(1.9)); }

static void test_accuracy(void)
{
    double u;
    u = sweep(qs_exp, expl, -EXP_RANGE, EXP_RANGE, 200000);
    CHECK(u <= 1.0, "exp over +-%g: %.3f ulp (bound 1)", (double)EXP_RANGE, u);
    printf("INFO exp: %.3f ulp\n", u);
    u = sweep(qs_exp, expl, -1, 1, 200000);
    CHECK(u <= 1.0, "exp on [-1, 1]: %.3f ulp (bound 1)", u);
    u = sweep(qs_expm1, expm1l, -1, 1, 200000);
    CHECK(u <= 2.0, "expm1 on [-1, 1]: %.3f ulp (bound 2)", u);
    printf("INFO expm1: %.3f ulp\n", u);
    u = sweep(qs_expm1, expm1l, -1e-6L, 1e-6L, 20000);
    CHECK(u <= 1.0, "expm1 near 0: %.3f ulp (bound 1)", u);
    u = sweep(qs_expm1, expm1l, -40, 40, 200000);
    CHECK(u <= 2.0, "expm1 on [-40, 40]: %.3f ulp (bound 2)", u);
    u = sweep(qs_tanh, tanhl, -25, 25, 200000);
    CHECK(u <= 3.0, "tanh on [-25, 25]: %.3f ulp (bound 3)", u);
    printf("INFO tanh: %.3f ulp\n", u);
    u = sweep(qs_tanh, tanhl, -1e-5L, 1e-5L, 20000);
    CHECK(u <= 2.0, "tanh near 0: %.3f ulp (bound 2)", u);
    u = sweep(qs_log, logl, 1e-30L, 1e30L, 200000);
    CHECK(u <= 1.0, "log on [1e-30, 1e30]: %.3f ulp (bound 1)", u);
    u = sweep(qs_log, logl, QS_R(0.5), 2, 200000);
    CHECK(u <= 1.0, "log on [0.5, 2]: %.3f ulp (bound 1)", u);
    printf("INFO log: %.3f ulp\n", u);
    u = sweep(sqrt_pow, sqrt_pow_l, 1e-6L, 1e6L, 200000);
    CHECK(u <= 4.0, "x^0.7 on [1e-6, 1e6]: %.3f ulp (bound 4)", u);
    u = sweep(cube_pow, cube_pow_l, 1e-4L, 1e4L, 200000);
    CHECK(u <= 4.0, "x^1.9 on [1e-4, 1e4]: %.3f ulp (bound 4)", u);
    printf("INFO pow: %.3f ulp\n", u);
}

#ifdef QS_USE_FLOAT
#define SINCOS_MAX 4096.0L        /* 2^12 */
#define MULTIPLES_MAX 2607L       /* k pi/2 <= 2^12 */
#define NEXT(x, to) nextafterf(x, to)
#else
#define SINCOS_MAX 134217728.0L   /* 2^27 */
#define MULTIPLES_MAX 85445659L   /* k pi/2 <= 2^27 */
#define NEXT(x, to) nextafter(x, to)
#endif

/* The worst error of qs_sin and qs_cos at x and its two neighbours on each side, and at -x. */
static double sin_cos_around(qs_real x, double worst)
{
    int side, step;
    for (side = -1; side <= 1; side += 2) {
        qs_real y = x;
        for (step = 0; step <= 2; ++step) {
            const qs_real v[2] = {y, -y};
            int k;
            for (k = 0; k < 2; ++k) {
                double u = ulps(qs_sin(v[k]), sinl((long double)v[k]));
                if (u > worst)
                    worst = u;
                u = ulps(qs_cos(v[k]), cosl((long double)v[k]));
                if (u > worst)
                    worst = u;
            }
            y = NEXT(y, side * (qs_real)HUGE_VAL);
        }
    }
    return worst;
}

/* The core's sine and cosine (lanes/lane_sincos.h) against long double over their whole range
 * |x| <= 2^27 (double) or 2^12 (float), near 0, over the angles and reduced phases the flights
 * take, and at the doubles (floats) nearest to multiples k pi/2 of pi/2, where the reduction
 * cancels most: every k up to 10^6 and 10^6 drawn ones beyond; bound 1 ulp (fdlibm's kernels:
 * measured 0.78 in double, 0.80 in float). Beyond the range, infinities and NaN: NaN. */
static void test_sin_cos(void)
{
    const long double half_pi = 1.570796326794896619231321691639751442L;
    unsigned long state = 12345;
    double u, worst = 0;
    long i, k;
    u = sweep(qs_sin, sinl, -1e-3L, 1e-3L, 20000);
    CHECK(u <= 1.0, "sin near 0: %.3f ulp (bound 1)", u);
    u = sweep(qs_sin, sinl, -7, 7, 400000);
    CHECK(u <= 1.0, "sin on [-7, 7]: %.3f ulp (bound 1)", u);
    printf("INFO sin: %.3f ulp on [-7, 7]\n", u);
    u = sweep(qs_cos, cosl, -7, 7, 400000);
    CHECK(u <= 1.0, "cos on [-7, 7]: %.3f ulp (bound 1)", u);
    printf("INFO cos: %.3f ulp on [-7, 7]\n", u);
    u = sweep(qs_sin, sinl, -SINCOS_MAX, SINCOS_MAX, 400000);
    CHECK(u <= 1.0, "sin on +-%g: %.3f ulp (bound 1)", (double)SINCOS_MAX, u);
    u = sweep(qs_cos, cosl, -SINCOS_MAX, SINCOS_MAX, 400000);
    CHECK(u <= 1.0, "cos on +-%g: %.3f ulp (bound 1)", (double)SINCOS_MAX, u);
    printf("INFO sin, cos: %.3f ulp over +-%g\n", u, (double)SINCOS_MAX);
    for (i = 0; i < 2000000; ++i) {
        if (i < 1000000 && i <= MULTIPLES_MAX)
            k = i;
        else {   /* a 64-bit LCG (Knuth's MMIX constants) */
            state = state * 6364136223846793005UL + 1442695040888963407UL;
            k = (long)((state >> 20) % (unsigned long)MULTIPLES_MAX);
        }
        worst = sin_cos_around((qs_real)((long double)k * half_pi), worst);
    }
    CHECK(worst <= 1.0, "sin, cos near multiples of pi/2: %.3f ulp (bound 1)", worst);
    printf("INFO sin, cos near multiples of pi/2: %.3f ulp\n", worst);
    CHECK(qs_sin(0) == 0 && !signbit(qs_sin(0)) && signbit(qs_sin(QS_R(-0.0))) && qs_cos(0) == 1,
          "sin(+-0), cos(0)");
    CHECK(qs_sin((qs_real)SINCOS_MAX) == qs_sin((qs_real)SINCOS_MAX)
          && isnan(qs_sin(NEXT((qs_real)SINCOS_MAX, (qs_real)HUGE_VAL)))
          && isnan(qs_cos(-NEXT((qs_real)SINCOS_MAX, (qs_real)HUGE_VAL)))
          && isnan(qs_sin(QS_R(1e30))), "sin, cos beyond +-%g are NaN", (double)SINCOS_MAX);
    CHECK(isnan(qs_sin((qs_real)HUGE_VAL)) && isnan(qs_cos(-(qs_real)HUGE_VAL))
          && isnan(qs_sin((qs_real)NAN)) && isnan(qs_cos((qs_real)NAN)), "sin, cos of inf, NaN");
}

static int same_bits(qs_real a, qs_real b)
{
    return memcmp(&a, &b, sizeof a) == 0 || (a != a && b != b);
}

/* qs_sin, qs_cos and qs_sincos (one lane, with the shortcuts one lane can take) give the bits of
 * the branch-free qs_lane_sincos_reduced every lane width computes (and the lanes' short path,
 * lane_check.c), signed zeros included, over the range, at quadrant boundaries and beyond it. */
static void test_sin_cos_are_the_lane_bits(void)
{
    int ok = 1;
    long i;
    for (i = -400000; i <= 400000; ++i) {
        const qs_real xs[3] = {(qs_real)((long double)i * 1e-5L),
                               (qs_real)((long double)i * (SINCOS_MAX / 400000)),
                               (qs_real)((long double)i * 0.785398163397448309615660845819875721L)};
        int k;
        for (k = 0; k < 3; ++k) {
            qs_real s, c, s1, c1;
            qs_lane_sincos_reduced(xs[k], &s, &c);
            qs_sincos(xs[k], &s1, &c1);
            ok &= same_bits(s, qs_sin(xs[k])) && same_bits(c, qs_cos(xs[k]))
                  && same_bits(s, s1) && same_bits(c, c1);
        }
    }
    {
        const qs_real special[4] = {QS_R(-0.0), 0, (qs_real)(SINCOS_MAX * 2), (qs_real)NAN};
        for (i = 0; i < 4; ++i) {
            qs_real s, c;
            qs_lane_sincos_reduced(special[i], &s, &c);
            ok &= same_bits(s, qs_sin(special[i])) && same_bits(c, qs_cos(special[i]));
        }
    }
    CHECK(ok, "qs_sin, qs_cos, qs_sincos give qs_lane_sincos_reduced's bits");
}

#ifndef QS_USE_FLOAT
/* A uniform in [0, 1) from a 64-bit LCG (Knuth's MMIX constants), 53 bits. */
static double lcg_unit(unsigned long long *state)
{
    *state = *state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*state >> 11) * 0x1p-53;
}

/* The core's cbrt (glibc's method over lanes, at one lane): within 4 ulp of the long-double cube
 * root (glibc's own bound for its cbrt; 3.4 measured: cbrt(-27) is -3 - 4e-16 there too) and, on
 * glibc, libm's very bits, over every binade of double (subnormals included, both
 * signs, 2,000 mantissas each, drawn by a fixed LCG) and at zeros, infinities and NaN. */
static void test_cbrt(void)
{
    const double special[5] = {0.0, -0.0, HUGE_VAL, -HUGE_VAL, NAN};
    unsigned long long state = 12345;
    double worst = 0;
    long mismatches = 0, points = 0;
    int e, j, k;
    for (e = -1074; e <= 1023; ++e)
        for (j = 0; j < 2000; ++j) {
            double x = ldexp(1.0 + lcg_unit(&state), e);   /* [2^e, 2^(e+1)) */
            if (j & 1)
                x = -x;
            {
                const double y = qs_cbrt(x), u = ulps(y, cbrtl((long double)x));
                worst = u > worst ? u : worst;
#ifdef __GLIBC__
                mismatches += !same_bits(y, cbrt(x));
#endif
                ++points;
            }
        }
    CHECK(worst <= 4.0, "cbrt over every binade: %.3f ulp (bound 4)", worst);
    printf("INFO cbrt: %.3f ulp over %ld points\n", worst, points);
#ifdef __GLIBC__
    CHECK(mismatches == 0, "cbrt differs from glibc's at %ld of %ld points", mismatches, points);
#endif
    for (k = 0; k < 5; ++k)
        CHECK(same_bits(qs_cbrt(special[k]), cbrt(special[k]))
              && same_bits(qs_cbrt(special[k]), special[k] + special[k]),
              "cbrt(%g) is %g + %g", special[k], special[k], special[k]);
    CHECK(qs_cbrt(8.0) == 2.0 && qs_cbrt(-8.0) == -2.0
          && ulps(qs_cbrt(0x1p-1074), cbrtl(0x1p-1074L)) <= 4.0, "cbrt(+-8), of 2^-1074");
}
/* The core's atan2 (lanes/lane_atan2.h at one lane): within QS_ATAN2_ULP of atan2l
 *  - over pairs of binades of y and x from 2^-1074 to 2^1023 (every 7th exponent of each, the
 *    ratio's every binade met), every sign, mantissas from a fixed LCG;
 *  - on the unit square (rotation-matrix entries, the Euler angles' arguments);
 *  - a few ulp either side of each interval's edge t = 7/16, 11/16, 19/16, 39/16 and of t = 1;
 * and C99's special values (Annex F.9.1.4) exactly. */
static double atan2_ulps(double y, double x)
{
    return ulps(qs_lane_atan2(y, x), atan2l((long double)y, (long double)x));
}

static void test_atan2(void)
{
    const double edges[5] = {0.4375, 0.6875, 1.0, 1.1875, 2.4375};
    const double pi = 0x1.921fb54442d18p+1, half = 0x1.921fb54442d18p+0,
                 quarter = 0x1.921fb54442d18p-1, three_quarters = 0x1.2d97c7f3321d2p+1;
    unsigned long long state = 2718281828ULL;
    double worst = 0;
    long points = 0, differ = 0;
    int ey, ex, j, k, s;
    for (ey = -1074; ey <= 1023; ey += 7)
        for (ex = -1074; ex <= 1023; ex += 7)
            for (j = 0; j < 4; ++j) {
                double y = ldexp(1.0 + lcg_unit(&state), ey), x = ldexp(1.0 + lcg_unit(&state), ex);
                double u;
                y = j & 1 ? -y : y;
                x = j & 2 ? -x : x;
                u = atan2_ulps(y, x);
                worst = u > worst ? u : worst;
                ++points;
            }
    for (j = 0; j < 400000; ++j) {
        const double y = 2 * lcg_unit(&state) - 1, x = 2 * lcg_unit(&state) - 1;
        const double u = atan2_ulps(y, x);
        worst = u > worst ? u : worst;
#ifdef __GLIBC__
        differ += !same_bits(qs_lane_atan2(y, x), atan2(y, x));
#endif
        ++points;
    }
    for (k = 0; k < 5; ++k)
        for (j = 0; j < 2000; ++j) {
            const double x = 0.25 + lcg_unit(&state);
            double y = edges[k] * x;
            for (s = 0; s < (j % 8); ++s)
                y = j & 8 ? nextafter(y, 0) : nextafter(y, 4);
            worst = fmax(worst, fmax(atan2_ulps(y, x), atan2_ulps(y, -x)));
            points += 2;
        }
    CHECK(worst <= QS_ATAN2_ULP, "atan2: %.3f ulp (bound %.1f)", worst, QS_ATAN2_ULP);
    printf("INFO atan2: %.3f ulp over %ld points; on the unit square %.1f %% differ from libm's\n",
           worst, points, 100.0 * (double)differ / 400000);
    /* C99 F.9.1.4, both signs of y (atan2(-y, x) = -atan2(y, x)) */
    for (s = 0; s < 2; ++s) {
        const double sy = s ? -1.0 : 1.0;
        CHECK(same_bits(qs_lane_atan2(sy * 0.0, -0.0), sy * pi)
              && same_bits(qs_lane_atan2(sy * 0.0, 0.0), sy * 0.0)
              && same_bits(qs_lane_atan2(sy * 0.0, -3.0), sy * pi)
              && same_bits(qs_lane_atan2(sy * 0.0, 3.0), sy * 0.0), "atan2(+-0, x)");
        CHECK(same_bits(qs_lane_atan2(sy * 2.0, 0.0), sy * half)
              && same_bits(qs_lane_atan2(sy * 2.0, -0.0), sy * half)
              && same_bits(qs_lane_atan2(sy * 0x1p-1074, -0.0), sy * half), "atan2(y, +-0)");
        CHECK(same_bits(qs_lane_atan2(sy * 2.0, -HUGE_VAL), sy * pi)
              && same_bits(qs_lane_atan2(sy * DBL_MAX, HUGE_VAL), sy * 0.0), "atan2(y, +-inf)");
        CHECK(same_bits(qs_lane_atan2(sy * HUGE_VAL, 5.0), sy * half)
              && same_bits(qs_lane_atan2(sy * HUGE_VAL, -DBL_MAX), sy * half)
              && same_bits(qs_lane_atan2(sy * HUGE_VAL, -HUGE_VAL), sy * three_quarters)
              && same_bits(qs_lane_atan2(sy * HUGE_VAL, HUGE_VAL), sy * quarter), "atan2(+-inf, x)");
        CHECK(same_bits(qs_lane_atan2(sy * 1.0, 1.0), sy * quarter)
              && same_bits(qs_lane_atan2(sy * DBL_MAX, DBL_MAX), sy * quarter)
              && same_bits(qs_lane_atan2(sy * 0x1p-1074, -0x1p-1074), sy * three_quarters),
              "atan2 on the diagonals");
    }
    CHECK(isnan(qs_lane_atan2(NAN, 1.0)) && isnan(qs_lane_atan2(1.0, NAN))
          && isnan(qs_lane_atan2(NAN, 0.0)) && isnan(qs_lane_atan2(HUGE_VAL, NAN)),
          "atan2 of NaN is NaN");
}
#endif

static void test_special_values(void)
{
    const qs_real inf = (qs_real)HUGE_VAL;
    CHECK(qs_exp(0) == 1, "exp(0) = %g", (double)qs_exp(0));
    CHECK(qs_exp(-inf) == 0 && qs_exp(QS_R(-1e6)) == 0, "exp(-inf), exp(-1e6) = 0");
    CHECK(qs_exp(inf) == inf && qs_exp(QS_R(1e6)) == inf, "exp(+inf), exp(1e6) = inf");
    CHECK(isnan(qs_exp((qs_real)NAN)), "exp(NaN) is NaN");
    CHECK(qs_expm1(0) == 0 && qs_expm1(-inf) == -1, "expm1(0) = 0, expm1(-inf) = -1");
    CHECK(qs_tanh(0) == 0 && qs_tanh(inf) == 1 && qs_tanh(-inf) == -1, "tanh(0, +-inf)");
    CHECK(isnan(qs_tanh((qs_real)NAN)), "tanh(NaN) is NaN");
    CHECK(qs_log(1) == 0 && qs_log(0) == -inf && qs_log(inf) == inf, "log(1, 0, inf)");
    CHECK(isnan(qs_log(-1)) && isnan(qs_log((qs_real)NAN)), "log(-1), log(NaN) are NaN");
    CHECK(qs_pow_positive(0, QS_R(0.5)) == 0 && qs_pow_positive(0, 0) == 1
          && qs_pow_positive(0, -1) == inf && qs_pow_positive(QS_R(3.7), 0) == 1
          && qs_pow_positive(1, QS_R(123.4)) == 1, "pow at 0 and 1");
    /* the fast paths of qs_pow_nonneg agree with the general one */
    CHECK(ulps(qs_pow_nonneg(QS_R(2.5), QS_R(1.5)), powl(2.5L, 1.5L)) <= 1.0, "2.5^1.5");
    CHECK(ulps(qs_pow_nonneg(QS_R(2.5), QS_R(0.75)), powl(2.5L, 0.75L)) <= 2.0, "2.5^0.75");
}

static void test_no_errno(void)
{
    const qs_real inf = (qs_real)HUGE_VAL;
    volatile qs_real sink = 0;
    errno = 0;
    sink += qs_exp(QS_R(1e6));        /* libm: ERANGE (overflow) */
    sink += qs_exp(QS_R(-1e6));       /* libm: may set ERANGE (underflow) */
    sink += qs_expm1(QS_R(1e6));
    sink += qs_tanh(QS_R(1e-40));     /* libm: may set ERANGE (subnormal) */
    sink += qs_log(0);                /* libm: ERANGE (pole) */
    sink += qs_log(-1);               /* libm: EDOM */
    sink += qs_pow_positive(0, -1);   /* libm: ERANGE (pole) */
    sink += qs_pow_positive(QS_R(1e30), QS_R(1e30));
    sink += qs_exp(inf) + qs_log(inf);
    CHECK(errno == 0, "errno untouched by overflow, underflow, poles and domain errors (%d)", errno);
    (void)sink;
}

/* Table 1's sinusoids at t = 10,000 s + f, with the time in two parts, against the closed form
 * A w^k sin^(k)(w t + phase) in long double: as accurate, relative to A w^k, as at t = f. */
static void test_sinusoids_long_flight(void)
{
    const qs_sinusoids d = {{1, 1, 1, 1, 1, 1}, {40, 45, 30, 30, 35, 45},
                            {0, QS_R(0.3), 0, QS_R(-1.0), 0, QS_R(2.0)}};
    const double fractions[3] = {0.0009765625, 0.125, 0.9990234375};   /* exact, few bits */
    double worst_long = 0, worst_start = 0;
    int k, i, j, whole;
    for (whole = 0; whole <= 10000; whole += 10000) {
        for (j = 0; j < 3; ++j) {
            for (k = 0; k < 3; ++k) {
                qs_real out[6];
                qs_sinusoids_eval_split(&d, (qs_real)whole, (qs_real)fractions[j], k, out);
                for (i = 0; i < 6; ++i) {
                    /* sin(w W + b) by angle addition, with w W an exact integer (long double
                     * sinl reduces it correctly) and b = w f + phase small: w t + phase itself
                     * would round to 3e-14 rad in long double at t = 10,000 s */
                    const long double w = (long double)d.omega[i];
                    const long double a = w * (long double)whole;
                    const long double b = w * (long double)(qs_real)fractions[j]
                                          + (long double)d.phase[i];
                    const long double sin_arg = sinl(a) * cosl(b) + cosl(a) * sinl(b);
                    const long double cos_arg = cosl(a) * cosl(b) - sinl(a) * sinl(b);
                    const long double scale = powl(w, (long double)k);
                    const long double exact = k == 0 ? sin_arg
                                              : (k == 1 ? w * cos_arg : -w * w * sin_arg);
                    const double err = (double)(fabsl((long double)out[i] - exact) / scale);
                    if (whole == 0 && err > worst_start)
                        worst_start = err;
                    if (whole > 0 && err > worst_long)
                        worst_long = err;
                }
            }
        }
    }
#ifdef QS_USE_FLOAT   /* the phase in turns: as accurate as at the start */
    CHECK(worst_long <= 2 * worst_start + 8 * QS_EPSILON,
          "sinusoids at t = 10,000 s: %.3g of the amplitude (at t < 1 s: %.3g)", worst_long,
          worst_start);
#else                 /* w t + phase as the double results always had it: w t eps at most */
    CHECK(worst_long <= 1e-10 && worst_start <= 16 * QS_EPSILON,
          "sinusoids at t = 10,000 s: %.3g of the amplitude (at t < 1 s: %.3g)", worst_long,
          worst_start);
#endif
    printf("INFO sinusoids: %.3g at 10,000 s, %.3g at the start\n", worst_long, worst_start);
}

/* qs_floor is floor exactly, signed zeros, whole values, huge values and NaN included. */
static void test_floor(void)
{
    const qs_real values[] = {0, QS_R(-0.0), QS_R(0.5), QS_R(-0.5), QS_R(1.0), QS_R(-1.0),
                              QS_R(2.999999), QS_R(-2.999999), QS_R(1e7), QS_R(-1e7) - QS_R(0.5),
                              QS_R(8388607.5), QS_R(-8388607.5), QS_R(1e20), QS_R(-1e20),
                              (qs_real)HUGE_VAL, -(qs_real)HUGE_VAL, QS_R(123456.789)};
    unsigned i;
    int ok = 1;
    for (i = 0; i < sizeof values / sizeof values[0]; ++i) {
        const qs_real f = qs_floor(values[i]), g = QS_FLOOR(values[i]);
        ok &= f == g && signbit(f) == signbit(g);
    }
    for (i = 0; i < 100000; ++i) {
        const qs_real x = (qs_real)(((double)i - 50000.0) * 0.0137);
        ok &= qs_floor(x) == QS_FLOOR(x);
    }
    CHECK(ok, "qs_floor is floor");
    CHECK(isnan(qs_floor((qs_real)NAN)), "qs_floor(NaN) is NaN");
}

int main(void)
{
    test_floor();
    test_accuracy();
    test_sin_cos();
    test_sin_cos_are_the_lane_bits();
#ifndef QS_USE_FLOAT
    test_cbrt();
    test_atan2();
#endif
    test_special_values();
    test_no_errno();
    test_sinusoids_long_flight();
    return check_summary();
}
