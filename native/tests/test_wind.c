/* test_wind.c - checks of the RNG, the Dryden turbulence and the 1-cosine gust (docs/dryden.md).
 *
 * Build and run (from the repository root):
 *   gcc -std=c99 -Wall -Wextra -Werror -pedantic -Inative native/src/rng.c native/src/dryden.c \
 *       native/tests/test_wind.c -lm -o test_wind && ./test_wind
 * Also with -DQS_USE_FLOAT (looser tolerances on the precision checks) and under
 * -fsanitize=address,undefined. Prints one line per check and "N passed, M failed"; exits 1 on
 * any failure. */
#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "quadsmc_wind.h"

#ifdef QS_USE_FLOAT
#define TOL_IDENTITY 2e-5   /* float: identities hold to a few ulps of float */
#define TOL_REF 1e-4        /* float: closed forms against the long double reference */
#define TOL_GEN 1e-3        /* float: 3x3 series and doublings, errors relative to 1e-3 max|Phi| */
#define TOL_MODEL 1e-5      /* float: the filter gains are computed in float */
#define ABS_FLOOR 1e-30     /* float: smaller magnitudes underflow and count as 0 */
#else
#define TOL_IDENTITY 1e-12
#define TOL_REF 1e-10
#define TOL_GEN 1e-10
#define TOL_MODEL 1e-10
#define ABS_FLOOR 1e-300
#endif

static int n_pass = 0, n_fail = 0;
static const double PI_T = 3.14159265358979323846;

/* Record and print one check. */
static void check(int ok, const char *name, const char *detail)
{
    if (ok)
        ++n_pass;
    else
        ++n_fail;
    printf("%s %s%s%s\n", ok ? "PASS" : "FAIL", name, detail[0] ? ": " : "", detail);
}

static double max_d(double a, double b) { return a > b ? a : b; }

/* ------------------------------------------------------------------ reference parameters */

/* S1 of dryden.md: h = 10 m, light, 8785C (or 1797), span 0.5 m, rates on. */
static qs_dryden_params params_s1(int standard)
{
    qs_dryden_params p;
    qs_dryden_params_default(&p);
    qs_dryden_params_low_altitude(standard, 10.0, qs_dryden_w20_from_intensity(QS_TURB_LIGHT), &p);
    p.span_b = QS_R(0.5);
    p.enable_rates = 1;
    return p;
}

/* S2 of dryden.md: sigma = 1, L_u = L_v = 10 m, L_w = 2 m (8785C), span 0.5 m. */
static qs_dryden_params params_s2(int rates)
{
    qs_dryden_params p;
    qs_dryden_params_default(&p);
    p.sigma_u = p.sigma_v = p.sigma_w = QS_R(1.0);
    p.L_u = p.L_v = QS_R(10.0);
    p.L_w = QS_R(2.0);
    p.span_b = QS_R(0.5);
    p.enable_rates = rates;
    return p;
}

/* ------------------------------------------------------------------ RNG */

static void test_philox(void)
{
    static const uint32_t ctr[3][4] = {{0u, 0u, 0u, 0u},
                                       {0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu},
                                       {0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u}};
    static const uint32_t key[3][2] = {{0u, 0u}, {0xffffffffu, 0xffffffffu}, {0xa4093822u, 0x299f31d0u}};
    static const uint32_t expect[3][4] = {{0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u},
                                          {0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu},
                                          {0xd16cfe09u, 0x94fdccebu, 0x5001e420u, 0x24126ea1u}};
    int i;
    for (i = 0; i < 3; ++i) {
        uint32_t out[4];
        char detail[160];
        qs_philox4x32_10(ctr[i], key[i], out);
        snprintf(detail, sizeof detail, "%08lx %08lx %08lx %08lx", (unsigned long)out[0],
                 (unsigned long)out[1], (unsigned long)out[2], (unsigned long)out[3]);
        check(memcmp(out, expect[i], sizeof out) == 0, i == 0 ? "philox KAT ctr=0 key=0"
              : i == 1 ? "philox KAT ctr=ff.. key=ff.." : "philox KAT ctr=pi key=pi", detail);
    }
}

static void test_uniform(void)
{
    qs_rng rng;
    double lo = 1.0, hi = 0.0;
    const double umin = qs_rng_uniform_from_bits(0u, 0u), umax = qs_rng_uniform_from_bits(0xffffffffu, 0xffffffffu);
    char detail[160];
    long i, bad = 0;
    snprintf(detail, sizeof detail, "bits 0 -> %.3e, bits all 1 -> 1 - %.3e", umin, 1.0 - umax);
    check(umin > 0.0 && umax < 1.0 && umin == ldexp(1.0, -53) && umax == 1.0 - ldexp(1.0, -53),
          "uniform extremes strictly inside (0,1)", detail);
    qs_rng_init(&rng, 12345u, QS_STREAM_USER);
    for (i = 0; i < 1000000; ++i) {
        const double u = qs_rng_uniform(&rng);
        if (!(u > 0.0 && u < 1.0))
            ++bad;
        lo = u < lo ? u : lo;
        hi = u > hi ? u : hi;
    }
    snprintf(detail, sizeof detail, "1e6 draws, min %.3e, max 1 - %.3e, outside: %ld", lo, 1.0 - hi, bad);
    check(bad == 0, "uniform never 0 or 1", detail);
}

static void test_normal(void)
{
    qs_rng rng;
    const long n = 1000000;
    double s1 = 0.0, s2 = 0.0, s4 = 0.0, mean, var;
    char detail[200];
    long i;
    qs_rng_init(&rng, 2024u, QS_STREAM_USER + 1);
    for (i = 0; i < n; ++i) {
        const double z = qs_rng_normal(&rng);
        s1 += z;
        s2 += z * z;
        s4 += z * z * z * z;
    }
    mean = s1 / (double)n;
    var = s2 / (double)n - mean * mean;
    snprintf(detail, sizeof detail, "mean %.5f (tol %.4f), var %.5f (tol %.4f), kurtosis %.4f", mean,
             4.0 / sqrt((double)n), var, 4.0 * sqrt(2.0 / (double)n), s4 / (double)n);
    check(fabs(mean) < 4.0 / sqrt((double)n) && fabs(var - 1.0) < 4.0 * sqrt(2.0 / (double)n)
          && fabs(s4 / (double)n - 3.0) < 4.0 * sqrt(96.0 / (double)n),
          "normal mean/variance/kurtosis over 1e6 draws (4 sigma)", detail);
}

static void test_streams(void)
{
    qs_rng a, b, c, d;
    int i, same_ab = 0, equal_ac = 1, same_ad = 0;
    const long n = 200000;
    double sxy = 0.0, sxx = 0.0, syy = 0.0, r;
    char detail[160];
    qs_rng_init(&a, 42u, QS_STREAM_TURB_U);
    qs_rng_init(&b, 42u, QS_STREAM_TURB_V);
    qs_rng_init(&c, 42u, QS_STREAM_TURB_U);
    qs_rng_init(&d, 43u, QS_STREAM_TURB_U);
    for (i = 0; i < 64; ++i) {
        const uint32_t xa = qs_rng_next_u32(&a), xb = qs_rng_next_u32(&b);
        const uint32_t xc = qs_rng_next_u32(&c), xd = qs_rng_next_u32(&d);
        same_ab += xa == xb;
        equal_ac &= xa == xc;
        same_ad += xa == xd;
    }
    check(equal_ac, "same seed and stream give the identical sequence", "64 words");
    snprintf(detail, sizeof detail, "coinciding words of 64: streams %d, seeds %d", same_ab, same_ad);
    check(same_ab == 0 && same_ad == 0, "different stream or seed gives a different sequence", detail);
    qs_rng_init(&a, 42u, QS_STREAM_TURB_U);
    qs_rng_init(&b, 42u, QS_STREAM_TURB_V);
    for (i = 0; i < n; ++i) {
        const double x = qs_rng_normal(&a), y = qs_rng_normal(&b);
        sxy += x * y;
        sxx += x * x;
        syy += y * y;
    }
    r = sxy / sqrt(sxx * syy);
    snprintf(detail, sizeof detail, "corr %.5f (tol %.5f)", r, 4.0 / sqrt((double)n));
    check(fabs(r) < 4.0 / sqrt((double)n), "streams 1 and 2 uncorrelated (2e5 normals)", detail);
    qs_rng_init(&a, 7u, 9u);
    for (i = 0; i < 9; ++i)
        qs_rng_next_u32(&a);
    snprintf(detail, sizeof detail, "counter after 9 words: %lu %lu %lu %lu", (unsigned long)a.counter[0],
             (unsigned long)a.counter[1], (unsigned long)a.counter[2], (unsigned long)a.counter[3]);
    check(a.counter[0] == 3u && a.counter[1] == 0u && a.counter[2] == 9u && a.counter[3] == 0u,
          "counter layout (block lo, block hi, stream, 0)", detail);
}

/* ------------------------------------------------------------------ parameters */

static void test_table(void)
{
    static const double h[4] = {1.0, 10.0, 50.0, 100.0};   /* 1 m clamps to 10 ft = 3.048 m */
    static const double Lu[4] = {23.05, 67.37, 202.3, 262.8}, Lw[4] = {3.05, 10.0, 50.0, 100.0};
    static const double ratio[4] = {1.963, 1.889, 1.593, 1.380}, su[4] = {1.515, 1.457, 1.230, 1.065};
    int i;
    for (i = 0; i < 4; ++i) {
        qs_dryden_params p;
        double e;
        char detail[200];
        qs_dryden_params_default(&p);
        qs_dryden_params_low_altitude(QS_MIL_F_8785C, h[i], qs_dryden_w20_from_intensity(QS_TURB_LIGHT), &p);
        e = max_d(max_d(fabs(p.L_u / Lu[i] - 1.0), fabs(p.L_w / Lw[i] - 1.0)),
                  max_d(fabs(p.sigma_u / p.sigma_w / ratio[i] - 1.0), fabs(p.sigma_u / su[i] - 1.0)));
        e = max_d(e, fabs(p.L_v / p.L_u - 1.0) + fabs(p.sigma_v / p.sigma_u - 1.0));
        snprintf(detail, sizeof detail, "h %.2f m: L_u %.3f L_w %.3f ratio %.4f sigma_u %.4f, max rel err %.1e",
                 h[i], p.L_u, p.L_w, p.sigma_u / p.sigma_w, p.sigma_u, e);
        check(e < 1e-3, "dryden.md reference table (light, 8785C)", detail);
    }
}

static void test_params_edges(void)
{
    qs_dryden_params p, lo, hi;
    const double w20 = qs_dryden_w20_from_intensity(QS_TURB_LIGHT);
    char detail[240];
    int bad;
    qs_dryden_params_default(&p);
    bad = (qs_dryden_params_low_altitude(QS_MIL_F_8785C, -1.0, w20, &p) != 0)
          + (qs_dryden_params_low_altitude(QS_MIL_F_8785C, NAN, w20, &p) != 0)
          + (qs_dryden_params_low_altitude(QS_MIL_F_8785C, INFINITY, w20, &p) != 0)
          + (qs_dryden_params_low_altitude(QS_MIL_F_8785C, 10.0, -1.0, &p) != 0)
          + (qs_dryden_params_low_altitude(QS_MIL_F_8785C, 10.0, NAN, &p) != 0)
          + (qs_dryden_params_low_altitude(7, 10.0, w20, &p) != 0)
          + (qs_dryden_params_low_altitude(QS_MIL_F_8785C, 10.0, w20, NULL) != 0)
          + (qs_dryden_params_low_altitude(QS_MIL_F_8785C, 80001.0 * 0.3048, w20, &p) == QS_DRYDEN_ERANGE);
    snprintf(detail, sizeof detail, "%d of 8 invalid inputs rejected", bad);
    check(bad == 8, "invalid altitude / W20 / standard rejected", detail);
    snprintf(detail, sizeof detail, "15 kt %.4f, 30 kt %.4f, 45 kt %.4f m/s", qs_dryden_w20_from_intensity(0),
             qs_dryden_w20_from_intensity(1), qs_dryden_w20_from_intensity(2));
    check(fabs(qs_dryden_w20_from_intensity(0) - 7.717) < 1e-3 && fabs(qs_dryden_w20_from_intensity(1) - 15.433) < 1e-3
          && fabs(qs_dryden_w20_from_intensity(2) - 23.150) < 1e-3 && qs_dryden_w20_from_intensity(3) < 0.0,
          "W20 of light / moderate / severe", detail);
    qs_dryden_params_default(&lo);
    qs_dryden_params_default(&hi);
    qs_dryden_params_low_altitude(QS_MIL_F_8785C, 999.999 * 0.3048, w20, &lo);
    qs_dryden_params_low_altitude(QS_MIL_F_8785C, 1000.001 * 0.3048, w20, &hi);
    snprintf(detail, sizeof detail, "at 1000 ft: L_u %.4f/%.4f m sigma_u %.5f/%.5f m/s", lo.L_u, hi.L_u, lo.sigma_u, hi.sigma_u);
    check(fabs(lo.L_u / hi.L_u - 1.0) < 1e-5 && fabs(lo.sigma_u / hi.sigma_u - 1.0) < 1e-5
          && fabs(lo.L_w / hi.L_w - 1.0) < 1e-5 && fabs(lo.sigma_w / hi.sigma_w - 1.0) < 1e-5,
          "continuous at 1000 ft", detail);
    qs_dryden_params_low_altitude(QS_MIL_F_8785C, 1999.999 * 0.3048, w20, &lo);
    qs_dryden_params_low_altitude(QS_MIL_F_8785C, 2000.001 * 0.3048, w20, &hi);
    snprintf(detail, sizeof detail, "at 2000 ft: L %.3f m, sigma %.5f m/s (table 6.9625 ft/s = %.5f)", hi.L_u,
             hi.sigma_u, 6.9625 * 0.3048);
    check(fabs(lo.L_u / hi.L_u - 1.0) < 1e-5 && fabs(lo.sigma_w / hi.sigma_w - 1.0) < 1e-5
          && fabs(hi.L_u - 1750.0 * 0.3048) < 1e-3 && fabs(hi.L_w - 1750.0 * 0.3048) < 1e-3
          && fabs(hi.sigma_w - 6.9625 * 0.3048) < 1e-4 && fabs(hi.sigma_u - hi.sigma_w) < 1e-6,
          "continuous at 2000 ft, medium/high-altitude model above", detail);
    qs_dryden_params_low_altitude(QS_MIL_F_8785C, 0.5, w20, &lo);
    qs_dryden_params_low_altitude(QS_MIL_F_8785C, 0.0, w20, &hi);
    check(lo.L_w == hi.L_w && fabs(lo.L_w - 3.048) < 1e-6, "altitude clamped to 10 ft below 3.048 m", "");
}

/* ------------------------------------------------------------------ spectra */

/* Trapezoid of Phi(omega) over ln omega from 1e-7/T to 1e7/T (T the slowest time constant). */
static double psd_integral(const qs_dryden_params *p, int c, double V)
{
    const int n = 40001;
    double T = qs_dryden_time_constant(p, c, V), lo, hi, h, sum = 0.0;
    int i;
    if (c >= QS_DRYDEN_Q)
        T = max_d(T, qs_dryden_time_constant(p, c == QS_DRYDEN_Q ? QS_DRYDEN_W : QS_DRYDEN_V, V));
    lo = log(1e-7 / T);
    hi = log(1e7 / T) + 4.0;
    h = (hi - lo) / (double)(n - 1);
    for (i = 0; i < n; ++i) {
        const double w = exp(lo + h * (double)i), f = qs_dryden_psd(p, c, V, w) * w;
        sum += (i == 0 || i == n - 1) ? 0.5 * f : f;
    }
    return sum * h;
}

static void test_psd_integral(void)
{
    static const char *names[6] = {"u", "v", "w", "p", "q", "r"};
    int set, c;
    for (set = 0; set < 3; ++set) {
        const qs_dryden_params p = set == 0 ? params_s2(1) : params_s1(set == 1 ? QS_MIL_F_8785C : QS_MIL_HDBK_1797);
        const double V = set == 0 ? 10.0 : 5.0;
        double worst = 0.0;
        char detail[300], *at = detail;
        at += sprintf(at, "%s V=%g:", set == 0 ? "S2" : set == 1 ? "S1 8785C" : "S1 1797", V);
        for (c = 0; c < 6; ++c) {
            const double s = qs_dryden_sigma(&p, c), e = fabs(psd_integral(&p, c, V) / (s * s) - 1.0);
            worst = max_d(worst, e);
            at += sprintf(at, " %s %.4g (%.1e)", names[c], s, e);
        }
        check(worst < 1e-3, "one-sided PSD integrates to sigma^2 (sigma, rel err)", detail);
    }
}

/* G(j w) = C (j w I - A)^-1 B by Gaussian elimination with partial pivoting. */
static double complex transfer(int n, const double A[9], const double B[3], const double C[3], double w)
{
    double complex M[3][4], g = 0.0;
    int i, j, k;
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j)
            M[i][j] = (i == j ? I * w : 0.0) - A[i * n + j];
        M[i][n] = B[i];
    }
    for (k = 0; k < n; ++k) {
        int piv = k;
        for (i = k + 1; i < n; ++i)
            if (cabs(M[i][k]) > cabs(M[piv][k]))
                piv = i;
        for (j = 0; j <= n; ++j) {
            const double complex t = M[k][j];
            M[k][j] = M[piv][j];
            M[piv][j] = t;
        }
        for (i = k + 1; i < n; ++i) {
            const double complex f = M[i][k] / M[k][k];
            for (j = k; j <= n; ++j)
                M[i][j] -= f * M[k][j];
        }
    }
    for (i = n - 1; i >= 0; --i) {
        double complex s = M[i][n];
        for (j = i + 1; j < n; ++j)
            s -= M[i][j] * M[j][n];
        M[i][n] = s / M[i][i];
    }
    for (i = 0; i < n; ++i)
        g += C[i] * M[i][n];
    return g;
}

static void test_transfer_vs_psd(void)
{
    int set, c, i;
    for (set = 0; set < 2; ++set) {
        const qs_dryden_params p = set == 0 ? params_s1(QS_MIL_F_8785C) : params_s1(QS_MIL_HDBK_1797);
        double worst = 0.0;
        char detail[200];
        for (c = 0; c < 6; ++c) {
            double A[9], B[3], C[3];
            const int n = qs_dryden_model(&p, c, 5.0, A, B, C);
            for (i = -60; i <= 60; ++i) {
                const double w = pow(10.0, 0.1 * (double)i);
                const double g = cabs(transfer(n, A, B, C, w));
                worst = max_d(worst, fabs(g * g / PI_T / qs_dryden_psd(&p, c, 5.0, w) - 1.0));
            }
        }
        snprintf(detail, sizeof detail, "%s, u..r, omega 1e-6..1e6 rad/s: max rel err %.1e",
                 set == 0 ? "8785C" : "1797", worst);
        check(worst < TOL_MODEL, "|G(jw)|^2/pi of the implemented filters equals Phi(w)", detail);
    }
}

static void test_standards_agree(void)
{
    const qs_dryden_params a = params_s1(QS_MIL_F_8785C), b = params_s1(QS_MIL_HDBK_1797);
    double worst = 0.0, Pa[9], Qa[9], Pb[9], Qb[9];
    int c, i, same = 1;
    char detail[240];
    for (c = 0; c < 6; ++c)
        for (i = -60; i <= 60; ++i) {
            const double w = pow(10.0, 0.1 * (double)i);
            worst = max_d(worst, fabs(qs_dryden_psd(&a, c, 5.0, w) / qs_dryden_psd(&b, c, 5.0, w) - 1.0));
        }
    snprintf(detail, sizeof detail, "L_v %.3f/%.3f, L_w %.3f/%.3f m; spectra max rel diff %.1e", a.L_v, b.L_v, a.L_w,
             b.L_w, worst);
    check(worst < 1e-12 && b.L_v == a.L_v / 2 && b.L_w == a.L_w / 2 && b.L_u == a.L_u,
          "8785C and 1797 spectra identical with their own lengths", detail);
    for (c = 0; c < 6; ++c) {
        const int n = qs_dryden_transition(&a, c, 5.0, 0.01, Pa, Qa);
        qs_dryden_transition(&b, c, 5.0, 0.01, Pb, Qb);
        same &= memcmp(Pa, Pb, sizeof(double) * (size_t)(n * n)) == 0 && memcmp(Qa, Qb, sizeof(double) * (size_t)(n * n)) == 0;
    }
    snprintf(detail, sizeof detail, "T_w = %.4f s (8785C), %.4f s (1797: 2 L_w / V)", qs_dryden_time_constant(&a, 2, 5.0),
             qs_dryden_time_constant(&b, 2, 5.0));
    check(same && qs_dryden_time_constant(&a, 2, 5.0) == qs_dryden_time_constant(&b, 2, 5.0),
          "8785C and 1797 use identical filters (bitwise Phi, Q)", detail);
    {   /* the mix-up dryden.md warns about: 1797 formula with 8785C lengths doubles T */
        qs_dryden_params mixed = a;
        mixed.standard = QS_MIL_HDBK_1797;
        snprintf(detail, sizeof detail, "T_w %.4f s vs %.4f s", qs_dryden_time_constant(&mixed, 2, 5.0),
                 qs_dryden_time_constant(&a, 2, 5.0));
        check(fabs(qs_dryden_time_constant(&mixed, 2, 5.0) / qs_dryden_time_constant(&a, 2, 5.0) - 2.0) < 1e-12,
              "mixing 1797 forms with 8785C lengths doubles the time constant", detail);
    }
}

/* ------------------------------------------------------------------ discretisation identities */

/* out = a b for n x n (leading dimension n). */
static void matmul(int n, const double *a, const double *b, double *out)
{
    int i, j, k;
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) {
            double s = 0.0;
            for (k = 0; k < n; ++k)
                s += a[i * n + k] * b[k * n + j];
            out[i * n + j] = s;
        }
}

/* out = Phi S Phi^T + Q for n x n. */
static void propagate(int n, const double *Phi, const double *S, const double *Q, double *out)
{
    double t[9];
    int i, j, k;
    matmul(n, Phi, S, t);
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) {
            double s = Q[i * n + j];
            for (k = 0; k < n; ++k)
                s += t[i * n + k] * Phi[j * n + k];
            out[i * n + j] = s;
        }
}

static void test_stationary_invariance(void)
{
    static const double dts[5] = {1e-4, 1e-3, 1e-2, 0.1, 1.0};
    int set, c, k;
    for (set = 0; set < 2; ++set) {
        const qs_dryden_params p = set == 0 ? params_s1(QS_MIL_F_8785C) : params_s2(1);
        const double V = set == 0 ? 5.0 : 10.0;
        double worst_var = 0.0, worst_P = 0.0;
        char detail[200];
        for (c = 0; c < 6; ++c) {
            const double s = qs_dryden_sigma(&p, c);
            for (k = 0; k < 5; ++k) {
                double P[9], Phi[9], Q[9], PP[9];
                int n = qs_dryden_stationary_cov(&p, c, P), i;
                qs_dryden_transition(&p, c, V, dts[k], Phi, Q);
                propagate(n, Phi, P, Q, PP);
                for (i = 0; i < n * n; ++i)
                    worst_P = max_d(worst_P, fabs(PP[i] - P[i]));
                worst_var = max_d(worst_var, fabs(qs_dryden_propagated_variance(&p, c, V, dts[k]) / (s * s) - 1.0));
            }
        }
        snprintf(detail, sizeof detail, "%s, u..r, dt 1e-4..1 s: |C P C^T/sigma^2 - 1| <= %.1e, |Phi P Phi^T + Q - P| <= %.1e",
                 set == 0 ? "S1" : "S2", worst_var, worst_P);
        check(worst_var < TOL_IDENTITY && worst_P < TOL_IDENTITY, "stationary covariance invariant (C P C^T = sigma^2)", detail);
    }
}

static void test_semigroup(void)
{
    static const double dts[3] = {1e-3, 1e-2, 0.1};
    const qs_dryden_params p = params_s1(QS_MIL_F_8785C);
    double worst_phi = 0.0, worst_q = 0.0;
    int c, k, i, j;
    char detail[200];
    for (c = 0; c < 6; ++c)
        for (k = 0; k < 3; ++k) {
            double Phi[9], Q[9], Phi10[9], Q10[9], Pk[9], Sk[9], t[9];
            const int n = qs_dryden_transition(&p, c, 5.0, dts[k], Phi, Q);
            qs_dryden_transition(&p, c, 5.0, 10.0 * dts[k], Phi10, Q10);
            memcpy(Pk, Phi, sizeof Pk);
            memcpy(Sk, Q, sizeof Sk);
            for (j = 1; j < 10; ++j) {
                matmul(n, Pk, Phi, t);
                memcpy(Pk, t, sizeof t);
                propagate(n, Phi, Sk, Q, t);
                memcpy(Sk, t, sizeof t);
            }
            for (i = 0; i < n * n; ++i) {
                worst_phi = max_d(worst_phi, fabs(Pk[i] - Phi10[i]));
                worst_q = max_d(worst_q, fabs(Sk[i] - Q10[i]));
            }
        }
    snprintf(detail, sizeof detail, "u..r, dt 1e-3..0.1 s: max |Phi(dt)^10 - Phi(10dt)| %.1e, Q %.1e", worst_phi, worst_q);
    check(worst_phi < TOL_IDENTITY && worst_q < TOL_IDENTITY, "Phi(dt)^10 = Phi(10 dt), Q composes", detail);
}

/* ------------------------------------------------------------------ long double reference */

typedef long double ld;

/* 3x3 long double product. */
static void ld_mul(const ld a[9], const ld b[9], ld out[9])
{
    int i, j;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            out[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

/* Reference Phi = expm(A h), Q = int_0^h expm(A s) BBt expm(A^T s) ds: 60-term Taylor series in
 * long double on h / 2^s with ||A h / 2^s|| <= 1/4, then doublings. */
static void ld_van_loan(const ld A[9], const ld BBt[9], ld h, ld Phi[9], ld Q[9])
{
    ld norm = 0.0L, hs = h, T[9], G[9], t1[9], t2[9];
    int i, j, k, s = 0;
    for (i = 0; i < 3; ++i)
        norm = fmaxl(norm, fabsl(A[3 * i]) + fabsl(A[3 * i + 1]) + fabsl(A[3 * i + 2]));
    norm *= h;
    while (norm > 0.25L) {
        norm *= 0.5L;
        hs *= 0.5L;
        ++s;
    }
    for (i = 0; i < 9; ++i) {
        T[i] = Phi[i] = (i % 4 == 0) ? 1.0L : 0.0L;
        G[i] = Q[i] = hs * BBt[i];
    }
    for (k = 1; k <= 60; ++k) {
        ld At[9];
        ld_mul(T, A, t1);
        for (i = 0; i < 9; ++i) {
            T[i] = t1[i] * hs / (ld)k;
            Phi[i] += T[i];
        }
        for (i = 0; i < 3; ++i)
            for (j = 0; j < 3; ++j)
                At[3 * i + j] = A[3 * j + i];
        ld_mul(A, G, t1);
        ld_mul(G, At, t2);
        for (i = 0; i < 9; ++i) {
            G[i] = (t1[i] + t2[i]) * hs / (ld)(k + 1);
            Q[i] += G[i];
        }
    }
    for (k = 0; k < s; ++k) {
        ld PhiT[9];
        for (i = 0; i < 3; ++i)
            for (j = 0; j < 3; ++j)
                PhiT[3 * i + j] = Phi[3 * j + i];
        ld_mul(Phi, Q, t1);
        ld_mul(t1, PhiT, t2);
        for (i = 0; i < 9; ++i)
            Q[i] += t2[i];
        ld_mul(Phi, Phi, t1);
        memcpy(Phi, t1, sizeof t1);
    }
}

/* Worst error of the library's Phi and Q against the reference, entry by entry: Phi relative to
 * max(|Phi_ij|, 1e-3 max|Phi|) (an entry that cancels to 0, e.g. e^-1 (1 - 1), is judged against
 * the matrix), Q relative to sqrt(Q_ii Q_jj) (relative accuracy of every variance, even 4/3 theta^3). */
static void compare_transition(const qs_dryden_params *p, int c, double V, double dt, double *err_phi, double *err_q)
{
    double A[9], B[3], C[3], Phi[9], Q[9];
    ld A3[9] = {0}, BB3[9] = {0}, Pr[9], Qr[9];
    const int n = qs_dryden_model(p, c, V, A, B, C);
    double phi_max = 0.0;
    int i, j;
    qs_dryden_transition(p, c, V, dt, Phi, Q);
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) {
            A3[3 * i + j] = A[i * n + j];
            BB3[3 * i + j] = (ld)B[i] * (ld)B[j];
        }
    ld_van_loan(A3, BB3, dt, Pr, Qr);
    *err_phi = *err_q = 0.0;
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j)
            phi_max = max_d(phi_max, fabs((double)Pr[3 * i + j]));
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) {
            const double rp = (double)Pr[3 * i + j], rq = (double)Qr[3 * i + j];
            const double qscale = sqrt((double)Qr[4 * i] * (double)Qr[4 * j]);
            const double ep = fabs(Phi[i * n + j] - rp) / max_d(max_d(fabs(rp), 1e-3 * phi_max), ABS_FLOOR);
            const double eq = fabs(Q[i * n + j] - rq) / max_d(qscale, ABS_FLOOR);
            *err_phi = max_d(*err_phi, ep);
            *err_q = max_d(*err_q, eq);
        }
}

static void test_against_reference(void)
{
    static const double thetas[11] = {1e-6, 1e-5, 1e-4, 1e-2, 0.05, 0.3, 0.4999, 0.5001, 1.0, 3.0, 10.0};
    static const char *names[6] = {"u", "v", "w", "p", "q", "r"};
    qs_dryden_params p;
    int c, k, set;
    /* L = 1 m, V = 1 m/s: theta = dt for u, v, w; b = pi/4 makes theta_p = dt and k_q = 1 (T_q = T_w,
     * a triple pole), k_r = 4/3. The second set has k_q = pi 10 / 0.2 (a fast rate pole). */
    for (set = 0; set < 2; ++set) {
        double worst_uvwp = 0.0, worst_qr_phi = 0.0, worst_qr_q = 0.0, small = 0.0;
        char detail[300];
        qs_dryden_params_default(&p);
        p.sigma_u = p.sigma_v = p.sigma_w = QS_R(1.0);
        p.L_u = p.L_v = p.L_w = set == 0 ? QS_R(1.0) : QS_R(10.0);
        p.span_b = set == 0 ? (qs_real)(PI_T / 4.0) : QS_R(0.05);
        p.enable_rates = 1;
        for (c = 0; c < 6; ++c)
            for (k = 0; k < 11; ++k) {
                double ep, eq;
                const double dt = thetas[k] * (double)p.L_u;
                compare_transition(&p, c, 1.0, dt, &ep, &eq);
                if (c <= QS_DRYDEN_P) {
                    worst_uvwp = max_d(worst_uvwp, max_d(ep, eq));
                    if (k == 0)
                        small = max_d(small, eq);
                } else {
                    worst_qr_phi = max_d(worst_qr_phi, ep);
                    worst_qr_q = max_d(worst_qr_q, eq);
                }
            }
        snprintf(detail, sizeof detail, "L %g m, b %.4g m, theta 1e-6..10: u,v,w,p max rel err %.1e (Q at theta=1e-6: %.1e)",
                 (double)p.L_u, (double)p.span_b, worst_uvwp, small);
        check(worst_uvwp < TOL_REF && small < TOL_REF, "closed-form Phi, Q_d vs long double Van Loan", detail);
        snprintf(detail, sizeof detail, "%s,%s 3x3: Phi max rel err %.1e, Q max rel err %.1e", names[4], names[5],
                 worst_qr_phi, worst_qr_q);
        check(worst_qr_phi < TOL_GEN && worst_qr_q < TOL_GEN, "rate-filter Phi, Q_d vs long double Van Loan", detail);
    }
    {   /* the closed form of dryden.md evaluated naively loses Q11 at theta = 1e-6: show it */
        const double th = 1e-6, naive = 1.0 - exp(-2.0 * th) * (1.0 + 2.0 * th + 2.0 * th * th);
        double Phi[9], Q[9];
        char detail[200];
        qs_dryden_params_default(&p);
        p.sigma_w = QS_R(1.0);
        p.L_w = QS_R(1.0);
        qs_dryden_transition(&p, QS_DRYDEN_W, 1.0, th, Phi, Q);
        snprintf(detail, sizeof detail, "Q11 = %.10e (4/3 theta^3 = %.10e), naive formula %.3e", Q[0], 4.0 / 3.0 * th * th * th, naive);
        check(fabs(Q[0] / (4.0 / 3.0 * th * th * th) - 1.0) < 2.0 * th + TOL_REF, "Q11 ~ 4 theta^3 / 3 at theta = 1e-6", detail);
    }
}

/* ------------------------------------------------------------------ the stepper */

static int all_finite(const qs_real *x, int n)
{
    int i;
    for (i = 0; i < n; ++i)
        if (!isfinite(x[i]))
            return 0;
    return 1;
}

static void test_edge_cases(void)
{
    qs_dryden_params p;
    qs_dryden_state st;
    qs_real out[6];
    static const double speeds[5] = {0.0, -3.0, 1e-300, 1e300, 5.0};
    int i, k, ok = 1;
    char detail[200];
    qs_dryden_params_default(&p);
    qs_dryden_params_low_altitude(QS_MIL_HDBK_1797, 0.5, qs_dryden_w20_from_intensity(QS_TURB_SEVERE), &p);
    p.enable_rates = 1;
    qs_dryden_init(&st, &p, 99u);
    for (k = 0; k < 5; ++k)
        for (i = 0; i < 1000; ++i) {
            qs_dryden_step(&st, &p, (qs_real)speeds[k], QS_R(0.001), out);
            ok &= all_finite(out, 6);
        }
    qs_dryden_step(&st, &p, (qs_real)NAN, QS_R(0.001), out);
    ok &= all_finite(out, 6);
    qs_dryden_step(&st, &p, QS_R(0.0), QS_R(100.0), out);
    ok &= all_finite(out, 6);
    qs_dryden_step(&st, &p, QS_R(0.0), QS_R(1e-9), out);
    ok &= all_finite(out, 6);
    snprintf(detail, sizeof detail, "h 0.5 m, severe, V in {0, <0, 1e-300, 1e300, NaN}, dt 1e-9..100 s; last out %.3g %.3g %.3g %.3g %.3g %.3g",
             out[0], out[1], out[2], out[3], out[4], out[5]);
    check(ok, "no NaN at airspeed 0 and altitude 0.5 m (rates on)", detail);
    {
        qs_real before[6], after[6];
        qs_dryden_state copy;
        qs_dryden_output(&st, &p, before);
        copy = st;
        qs_dryden_step(&st, &p, QS_R(3.0), QS_R(0.0), after);
        check(memcmp(before, after, sizeof before) == 0 && memcmp(&copy.rng, &st.rng, sizeof st.rng) == 0,
              "dt = 0 leaves the state and streams unchanged", "");
    }
    p.span_b = QS_R(0.0);
    qs_dryden_step(&st, &p, QS_R(3.0), QS_R(0.01), out);
    check(all_finite(out, 6) && out[3] == 0 && out[4] == 0 && out[5] == 0, "span 0 with rates on gives p = q = r = 0", "");
}

static void test_reproducible(void)
{
    const qs_dryden_params p = params_s1(QS_MIL_F_8785C);
    qs_dryden_params off = p;
    qs_dryden_state a, b, c, d, e;
    qs_real oa[6], ob[6], oc[6], od[6], oe[6];
    int i, same = 1, uvw = 1, toggled = 1, differ = 0;
    off.enable_rates = 0;
    qs_dryden_init(&a, &p, 777u);
    qs_dryden_init(&b, &p, 777u);
    qs_dryden_init(&c, &off, 777u);
    qs_dryden_init(&d, &off, 777u);
    qs_dryden_init(&e, &p, 778u);
    for (i = 0; i < 20000; ++i) {
        const qs_real V = QS_R(5.0) + QS_R(3.0) * (qs_real)sin(0.001 * i);   /* airspeed varies */
        qs_dryden_step(&a, &p, V, QS_R(0.002), oa);
        qs_dryden_step(&b, &p, V, QS_R(0.002), ob);
        qs_dryden_step(&c, &off, V, QS_R(0.002), oc);
        qs_dryden_step(&d, (i / 1000) % 2 ? &p : &off, V, QS_R(0.002), od);   /* rates toggled */
        qs_dryden_step(&e, &p, V, QS_R(0.002), oe);
        same &= memcmp(oa, ob, sizeof oa) == 0;
        uvw &= memcmp(oa, oc, 3 * sizeof(qs_real)) == 0 && oc[3] == 0 && oc[4] == 0 && oc[5] == 0;
        toggled &= memcmp(oa, od, 3 * sizeof(qs_real)) == 0;
        differ += oa[0] != oe[0];
    }
    check(same, "bit-identical output for the same seed (2e4 steps, varying V)", "");
    check(uvw, "enabling rates leaves u, v, w bit-identical", "");
    check(toggled, "toggling rates mid-run leaves u, v, w bit-identical", "");
    check(differ > 19990, "another seed gives another realisation", "");
}

/* Sample variances of the six outputs with batch-means standard errors. */
typedef struct {
    double sum2[6], batch[50][6];
    long n;
} var_acc;

static void var_add(var_acc *acc, const qs_real out[6], long i, long total)
{
    int c;
    const long b = i * 50 / total;
    for (c = 0; c < 6; ++c) {
        const double y = (double)out[c];
        acc->sum2[c] += y * y;
        acc->batch[b][c] += y * y;
    }
    ++acc->n;
}

/* Relative error of the variance and its batch-means standard error. */
static void var_result(const var_acc *acc, int c, double sigma, double *rel, double *se)
{
    const double v = acc->sum2[c] / (double)acc->n, per = (double)acc->n / 50.0;
    double s = 0.0;
    int b;
    for (b = 0; b < 50; ++b) {
        const double d = acc->batch[b][c] / per - v;
        s += d * d;
    }
    *rel = v / (sigma * sigma) - 1.0;
    *se = sqrt(s / 49.0 / 50.0) / (sigma * sigma);
}

static void report_variances(const char *name, const var_acc *acc, const qs_dryden_params *p, int ncomp, double cap)
{
    static const char *names[6] = {"u", "v", "w", "p", "q", "r"};
    char detail[400], *at = detail;
    int c, ok = 1;
    for (c = 0; c < ncomp; ++c) {
        double rel, se;
        var_result(acc, c, qs_dryden_sigma(p, c), &rel, &se);
        ok &= fabs(rel) < 5.0 * se && fabs(rel) < cap;
        at += sprintf(at, "%s%s %+.2f%% (se %.2f%%)", c ? ", " : "", names[c], 100.0 * rel, 100.0 * se);
    }
    check(ok, name, detail);
}

static var_acc acc_main, acc_dt[3], acc_v;   /* large; kept off the stack */

static void test_statistics(void)
{
    const qs_dryden_params p = params_s2(1), p_norates = params_s2(0);
    const long n = 1000000, maxlag = 40;
    static qs_real wbuf[1000000];
    qs_dryden_state st;
    qs_real out[6];
    double r[41] = {0}, r0 = 0.0;
    long i, j;
    int k;
    char detail[300];
    qs_dryden_init(&st, &p, 1u);
    for (i = 0; i < n; ++i) {
        qs_dryden_step(&st, &p, QS_R(10.0), QS_R(0.01), out);
        var_add(&acc_main, out, i, n);
        wbuf[i] = out[2];
    }
    report_variances("S2 variances, dt 10 ms, 1e4 s (within 5 se)", &acc_main, &p, 6, 0.1);
    for (i = 0; i + maxlag < n; ++i) {
        r0 += (double)wbuf[i] * (double)wbuf[i];
        for (j = 10; j <= maxlag; j += 10)
            r[j] += (double)wbuf[i] * (double)wbuf[i + j];
    }
    snprintf(detail, sizeof detail, "rho(0.5 T) %.4f (0.4549), rho(T) %.4f (0.1839), rho(2T) %.4f (0)",
             r[10] / r0, r[20] / r0, r[40] / r0);
    check(fabs(r[10] / r0 - 0.75 * exp(-0.5)) < 0.012 && fabs(r[20] / r0 - 0.5 * exp(-1.0)) < 0.015
          && fabs(r[40] / r0) < 0.015, "w autocorrelation, S2, T_w = 0.2 s", detail);
    for (k = 0; k < 3; ++k) {   /* dt independence: 2000 s at 10, 2 and 1 ms */
        static const double dts[3] = {0.01, 0.002, 0.001};
        const long m = (long)(2000.0 / dts[k] + 0.5);
        qs_dryden_init(&st, &p_norates, 100u + (uint64_t)k);
        for (i = 0; i < m; ++i) {
            qs_dryden_step(&st, &p_norates, QS_R(10.0), (qs_real)dts[k], out);
            var_add(&acc_dt[k], out, i, m);
        }
        snprintf(detail, sizeof detail, "S2 variances, dt %g ms, 2000 s (within 5 se)", 1000.0 * dts[k]);
        report_variances(detail, &acc_dt[k], &p_norates, 3, 0.2);
    }
    qs_dryden_init(&st, &p, 5u);   /* airspeed changes every second: variance must stay sigma^2 */
    for (i = 0; i < n; ++i) {
        static const qs_real Vs[4] = {QS_R(2.0), QS_R(5.0), QS_R(10.0), QS_R(20.0)};
        qs_dryden_step(&st, &p, Vs[(i / 100) % 4], QS_R(0.01), out);
        var_add(&acc_v, out, i, n);
    }
    report_variances("S2 variances with V cycling 2/5/10/20 m/s (within 5 se)", &acc_v, &p, 6, 0.1);
}

/* ------------------------------------------------------------------ gust */

static void test_gust(void)
{
    const qs_gust g = {QS_R(1.0), QS_R(0.5), {QS_R(3.0), QS_R(-2.0), QS_R(1.0)}};
    qs_real out[3], a[3], b[3];
    int i, zero = 1, cont = 1;
    char detail[200];
    double jump = 0.0;
    for (i = 0; i <= 100; ++i) {
        qs_gust_eval(&g, QS_R(-1.0) + (qs_real)i * QS_R(0.0199), out);   /* t in [-1, 0.99] */
        zero &= out[0] == 0 && out[1] == 0 && out[2] == 0;
        qs_gust_eval(&g, QS_R(1.5001) + (qs_real)i * QS_R(0.01), out);
        zero &= out[0] == 0 && out[1] == 0 && out[2] == 0;
    }
    check(zero, "gust is zero outside [t0, t0 + T]", "");
    qs_gust_eval(&g, QS_R(1.25), out);
    snprintf(detail, sizeof detail, "at mid: %.12g %.12g %.12g", out[0], out[1], out[2]);
    check(fabs(out[0] - 3.0) < 1e-6 && fabs(out[1] + 2.0) < 1e-6 && fabs(out[2] - 1.0) < 1e-6, "gust peak A at mid-time", detail);
    for (i = 0; i < 1000; ++i) {
        const qs_real t = QS_R(0.99) + (qs_real)i * QS_R(0.00052);
        qs_gust_eval(&g, t, a);
        qs_gust_eval(&g, t + QS_R(1e-4), b);
        jump = max_d(jump, fabs((double)b[0] - (double)a[0]));
    }
    qs_gust_eval(&g, QS_R(1.0), a);
    qs_gust_eval(&g, QS_R(1.5), b);
    snprintf(detail, sizeof detail, "max change over 1e-4 s: %.2e m/s (bound %.2e); ends %.1e %.1e", jump,
             3.0 * PI_T * 1e-4 / 0.5, (double)a[0], (double)b[0]);
    cont = jump <= 1.01 * 3.0 * PI_T * 1e-4 / 0.5 + 1e-6 && fabs(a[0]) < 1e-6 && fabs(b[0]) < 1e-5;
    check(cont, "gust continuous (Lipschitz A pi / T)", detail);
}

int main(void)
{
    test_philox();
    test_uniform();
    test_normal();
    test_streams();
    test_table();
    test_params_edges();
    test_psd_integral();
    test_transfer_vs_psd();
    test_standards_agree();
    test_stationary_invariance();
    test_semigroup();
    test_against_reference();
    test_edge_cases();
    test_reproducible();
    test_statistics();
    test_gust();
    printf("%d passed, %d failed\n", n_pass, n_fail);
    return n_fail != 0;
}
