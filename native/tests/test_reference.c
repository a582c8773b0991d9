/* test_reference.c - checks of the reference trajectories (reference.c): every derivative against
 * central finite differences of the one below it, the circle, the Lissajous and the sinusoids
 * against their closed forms, the piecewise polynomial against a hand-built one (values, derivatives, continuity at the
 * breaks, the holds before and after), the phase at t = 10,000 s (the float build keeps its
 * accuracy), and qs_reference_check. Built strict, sanitized and float by native/Makefile. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "quadsmc_reference.h"

#ifdef QS_USE_FLOAT
#define TOL_CLOSED 2e-6     /* closed forms, relative to each output's amplitude: a few float ulps */
#define TOL_FD 1e-4         /* 5-point differences with h = 2^-7: rounding eps |f| / h dominates */
#define FD_H 0.0078125
#define TOL_LONG 2e-6       /* t = 10,000 s: as accurate as at t = 0 */
#define TOL_POLY 2e-5
#else
#define TOL_CLOSED 1e-14
#define TOL_FD 1e-8
#define FD_H 0.0009765625
#define TOL_LONG 1e-14
#define TOL_POLY 1e-12
#endif

static const double TWO_PI = 6.28318530717958647692;
static const long double TWO_PI_L = 6.283185307179586476925286766559L;

/* The 18 outputs of a setpoint in a fixed order: position, velocity, acceleration, jerk, snap (3
 * each), yaw, yaw rate, yaw acceleration. */
#define N_OUT 18
static void flatten(const qs_setpoint *s, double v[N_OUT])
{
    int i;
    for (i = 0; i < 3; ++i) {
        v[i] = s->position[i];
        v[3 + i] = s->velocity[i];
        v[6 + i] = s->acceleration[i];
        v[9 + i] = s->jerk[i];
        v[12 + i] = s->snap[i];
    }
    v[15] = s->yaw;
    v[16] = s->yaw_rate;
    v[17] = s->yaw_acceleration;
}

static void eval_flat(const qs_reference *r, double t, double v[N_OUT])
{
    qs_setpoint s;
    qs_reference_eval(r, (qs_real)t, &s);
    flatten(&s, v);
}

/* Index of the derivative of output j (-1 for snap and yaw acceleration, which have none here). */
static int derivative_of(int j)
{
    if (j < 12)
        return j + 3;
    if (j == 15 || j == 16)
        return j + 1;
    return -1;
}

/* Every derivative against the 5-point central difference of the output below it, at the given
 * times (exact multiples of the step, so t +- k h carry no rounding); errors relative to the largest
 * magnitude the derivative takes over the times (at least `floor_scale`). */
static void check_finite_differences(const char *name, const qs_reference *r, const double *times,
                                     int n_times, double floor_scale)
{
    double scale[N_OUT];
    double worst = 0;
    int i, j, worst_j = 0;
    for (j = 0; j < N_OUT; ++j)
        scale[j] = floor_scale;
    for (i = 0; i < n_times; ++i) {
        double v[N_OUT];
        eval_flat(r, times[i], v);
        for (j = 0; j < N_OUT; ++j)
            if (fabs(v[j]) > scale[j])
                scale[j] = fabs(v[j]);
    }
    for (i = 0; i < n_times; ++i) {
        const double t = times[i], h = FD_H;
        double m2[N_OUT], m1[N_OUT], p1[N_OUT], p2[N_OUT], v[N_OUT];
        eval_flat(r, t - 2 * h, m2);
        eval_flat(r, t - h, m1);
        eval_flat(r, t + h, p1);
        eval_flat(r, t + 2 * h, p2);
        eval_flat(r, t, v);
        for (j = 0; j < N_OUT; ++j) {
            const int d = derivative_of(j);
            double fd, err;
            if (d < 0)
                continue;
            fd = (m2[j] - 8 * m1[j] + 8 * p1[j] - p2[j]) / (12 * h);
            err = fabs(fd - v[d]) / scale[d];
            if (err > worst) {
                worst = err;
                worst_j = d;
            }
        }
    }
    CHECK(worst <= TOL_FD, "%s: finite differences off by %.3g (output %d) of scale", name, worst,
          worst_j);
}

/* --- set-point --- */
static void test_setpoint(void)
{
    qs_reference r;
    qs_setpoint s;
    double v[N_OUT];
    int j;
    memset(&r, 0, sizeof r);
    r.kind = QS_REFERENCE_SETPOINT;
    r.position[0] = QS_R(1.5);
    r.position[1] = QS_R(-2.0);
    r.position[2] = QS_R(3.25);
    r.yaw = QS_R(0.5);
    r.radius[0] = 7;   /* the other kinds' fields play no part */
    r.frequency[0] = 3;
    qs_reference_eval(&r, QS_R(12.5), &s);
    flatten(&s, v);
    CHECK(v[0] == 1.5 && v[1] == -2.0 && v[2] == 3.25 && v[15] == 0.5, "setpoint: position and yaw");
    for (j = 3; j < N_OUT; ++j)
        if (j != 15)
            CHECK(v[j] == 0, "setpoint: output %d is %g, not 0", j, v[j]);
}

/* --- circle --- */
static void circle_reference(qs_reference *r)
{
    memset(r, 0, sizeof *r);
    r->kind = QS_REFERENCE_CIRCLE;
    r->center[0] = QS_R(0.5);
    r->center[1] = QS_R(-1.0);
    r->center[2] = QS_R(1.0);
    r->radius[0] = QS_R(1.0);
    r->radius[1] = QS_R(0.8);
    r->radius[2] = QS_R(0.3);
    r->frequency[0] = QS_R(0.2);
    r->frequency[1] = QS_R(0.25);
    r->frequency[2] = QS_R(0.5);
    r->yaw = QS_R(0.3);
}

/* x = cx + rx cos(2 pi fx t), y = cy + ry sin(2 pi fy t), z = cz + rz sin(2 pi fz t) and the
 * derivatives, in double from the (qs_real) parameters, the turns reduced in long double. */
static void circle_closed_form(const qs_reference *r, long double t, double v[N_OUT], double scale[N_OUT])
{
    int i, k;
    for (i = 0; i < 3; ++i) {
        const double f = r->frequency[i], rad = r->radius[i], w = TWO_PI * f;
        const long double ft = (long double)f * t;   /* turns, reduced in long double */
        const double ph = TWO_PI * (double)(ft - floorl(ft)), s = sin(ph), c = cos(ph);
        /* derivative k of cos: cos, -sin, -cos, sin, cos; of sin: sin, cos, -sin, -cos, sin */
        const double dc[5] = {c, -s, -c, s, c}, ds[5] = {s, c, -s, -c, s};
        double wk = 1;
        for (k = 0; k < 5; ++k) {
            v[3 * k + i] = (k == 0 ? r->center[i] : 0) + rad * wk * (i == 0 ? dc[k] : ds[k]);
            scale[3 * k + i] = fabs(rad) * wk + (k == 0 ? fabs(r->center[i]) : 0);
            wk *= w;
        }
    }
    v[15] = r->yaw;
    v[16] = v[17] = 0;
    scale[15] = scale[16] = scale[17] = 1;
}

static void compare(const char *name, const double *got, const double *want, const double *scale,
                    double tol)
{
    double worst = 0;
    int j, worst_j = 0;
    for (j = 0; j < N_OUT; ++j) {
        const double err = fabs(got[j] - want[j]) / (scale[j] > 0 ? scale[j] : 1);
        if (err > worst) {
            worst = err;
            worst_j = j;
        }
    }
    CHECK(worst <= tol, "%s: off by %.3g of scale (output %d: %.17g vs %.17g)", name, worst,
          worst_j, got[worst_j], want[worst_j]);
}

static void test_circle(void)
{
    qs_reference r;
    double times[64];
    int i;
    circle_reference(&r);
    for (i = 0; i < 64; ++i) {
        double got[N_OUT], want[N_OUT], scale[N_OUT];
        char name[64];
        times[i] = 0.0625 * (3 * i + 1);   /* 0.0625 .. 12 s, exact in float */
        eval_flat(&r, times[i], got);
        circle_closed_form(&r, times[i], want, scale);
        snprintf(name, sizeof name, "circle closed form at t = %g", times[i]);
        compare(name, got, want, scale, TOL_CLOSED);
    }
    check_finite_differences("circle", &r, times, 64, 1e-3);

    /* An axis without radius or frequency stands at its t = 0 value with zero derivatives. */
    r.frequency[0] = 0;
    r.radius[1] = 0;
    {
        double v[N_OUT];
        eval_flat(&r, 3.3, v);
        CHECK(v[0] == (double)(r.center[0] + r.radius[0]) && v[3] == 0 && v[6] == 0 && v[9] == 0
              && v[12] == 0, "circle: x with frequency 0 stands at cx + rx");
        CHECK(v[1] == (double)r.center[1] && v[4] == 0 && v[13] == 0,
              "circle: y with radius 0 stands at cy");
    }
}

/* --- Lissajous --- */
static void lissajous_reference(qs_reference *r)
{
    memset(r, 0, sizeof *r);
    r->kind = QS_REFERENCE_LISSAJOUS;
    r->A = QS_R(1.0);
    r->B = QS_R(0.5);
    r->a = QS_R(1.0);
    r->b = QS_R(2.0);
    r->delta = QS_R(0.7);
    r->x_offset = QS_R(0.25);
    r->y_offset = QS_R(-0.5);
    r->height = QS_R(1.5);
    r->yaw = QS_R(-0.2);
}

/* x = x_offset + A sin(a t + delta), y = y_offset + B sin(b t), z = height, in double, the turns
 * reduced in long double. */
static void lissajous_closed_form(const qs_reference *r, long double t, double v[N_OUT],
                                  double scale[N_OUT])
{
    const double amp[2] = {r->A, r->B}, w[2] = {r->a, r->b}, off[2] = {r->x_offset, r->y_offset};
    const long double turns[2] = {(long double)r->a * t / TWO_PI_L, (long double)r->b * t / TWO_PI_L};
    const double ph[2] = {TWO_PI * (double)(turns[0] - floorl(turns[0])) + r->delta,
                          TWO_PI * (double)(turns[1] - floorl(turns[1]))};
    int i, k;
    for (i = 0; i < 2; ++i) {
        const double s = sin(ph[i]), c = cos(ph[i]);
        const double ds[5] = {s, c, -s, -c, s};
        double wk = 1;
        for (k = 0; k < 5; ++k) {
            v[3 * k + i] = (k == 0 ? off[i] : 0) + amp[i] * wk * ds[k];
            scale[3 * k + i] = fabs(amp[i]) * wk + (k == 0 ? fabs(off[i]) : 0);
            wk *= w[i];
        }
    }
    for (k = 0; k < 5; ++k) {
        v[3 * k + 2] = k == 0 ? r->height : 0;
        scale[3 * k + 2] = k == 0 ? fabs(r->height) : 1;
    }
    v[15] = r->yaw;
    v[16] = v[17] = 0;
    scale[15] = scale[16] = scale[17] = 1;
}

static void test_lissajous(void)
{
    qs_reference r;
    double times[64];
    int i;
    lissajous_reference(&r);
    for (i = 0; i < 64; ++i) {
        double got[N_OUT], want[N_OUT], scale[N_OUT];
        char name[64];
        times[i] = 0.0625 * (3 * i + 2);
        eval_flat(&r, times[i], got);
        lissajous_closed_form(&r, times[i], want, scale);
        snprintf(name, sizeof name, "lissajous closed form at t = %g", times[i]);
        compare(name, got, want, scale, TOL_CLOSED);
    }
    check_finite_differences("lissajous", &r, times, 64, 1e-3);

    r.a = 0;   /* x stands at x_offset + A sin(delta) */
    {
        double v[N_OUT];
        eval_flat(&r, 2.0, v);
        CHECK(fabs(v[0] - ((double)r.x_offset + (double)r.A * sin((double)r.delta))) < 1e-6
              && v[3] == 0 && v[12] == 0, "lissajous: x with a = 0 stands at x_offset + A sin(delta)");
    }
}

/* --- sinusoids: the Neural-Fly figure-8 (x = 1.25 sin t, z = 0.75 sin 2t) about (0.5, -1, 1),
 *     plus a phase and a y term so that every field counts --- */
static void sinusoids_reference(qs_reference *r)
{
    memset(r, 0, sizeof *r);
    r->kind = QS_REFERENCE_SINUSOIDS;
    r->center[0] = QS_R(0.5);
    r->center[1] = QS_R(-1.0);
    r->center[2] = QS_R(1.0);
    r->amplitude[0] = QS_R(1.25);
    r->amplitude[1] = QS_R(0.3);
    r->amplitude[2] = QS_R(0.75);
    r->omega[0] = QS_R(1.0);
    r->omega[1] = QS_R(3.0);
    r->omega[2] = QS_R(2.0);
    r->phase[1] = QS_R(0.4);
    r->yaw = QS_R(0.1);
}

static void test_sinusoids(void)
{
    qs_reference r;
    double times[64];
    int i, k, axis;
    sinusoids_reference(&r);
    for (i = 0; i < 64; ++i) {
        double got[N_OUT], want[N_OUT], scale[N_OUT];
        char name[64];
        times[i] = 0.0625 * (3 * i + 1);
        eval_flat(&r, times[i], got);
        for (axis = 0; axis < 3; ++axis) {   /* closed form, the turns reduced in long double */
            const long double turns = (long double)r.omega[axis] * times[i] / TWO_PI_L;
            const double ph = TWO_PI * (double)(turns - floorl(turns)) + r.phase[axis];
            const double ds[5] = {sin(ph), cos(ph), -sin(ph), -cos(ph), sin(ph)};
            double wk = 1;
            for (k = 0; k < 5; ++k) {
                want[3 * k + axis] = (k == 0 ? r.center[axis] : 0) + r.amplitude[axis] * wk * ds[k];
                scale[3 * k + axis] = fabs(r.amplitude[axis]) * wk + (k == 0 ? 1 : 0);
                wk *= r.omega[axis];
            }
        }
        want[15] = r.yaw;
        want[16] = want[17] = 0;
        scale[15] = scale[16] = scale[17] = 1;
        snprintf(name, sizeof name, "sinusoids closed form at t = %g", times[i]);
        compare(name, got, want, scale, TOL_CLOSED);
    }
    check_finite_differences("sinusoids", &r, times, 64, 1e-3);
    r.omega[1] = 0;   /* y stands at its t = 0 value */
    {
        double v[N_OUT];
        eval_flat(&r, 2.0, v);
        CHECK(fabs(v[1] - ((double)r.center[1] + (double)r.amplitude[1] * sin((double)r.phase[1])))
              < 1e-6 && v[4] == 0, "sinusoids: y with omega = 0 stands at its t = 0 value");
    }
    CHECK(qs_reference_check(&r) == NULL, "check: the sinusoids are valid");
    r.phase[2] = (qs_real)NAN;
    CHECK(qs_reference_check(&r) != NULL, "check: a NaN phase is refused");
}

/* --- long flights: the phase keeps its precision at t = 10,000 s --- */
static void test_long_time(void)
{
    qs_reference c, l;
    const double t_values[3] = {10000.25, 10000.0 + 1.0 / 1024, 12345.6875};
    int i;
    circle_reference(&c);
    lissajous_reference(&l);
    l.a = QS_R(1.3);   /* not a whole number of radians per second */
    for (i = 0; i < 3; ++i) {
        const qs_real t = (qs_real)t_values[i];
        double got[N_OUT], want[N_OUT], scale[N_OUT];
        char name[80];
        eval_flat(&c, t, got);
        circle_closed_form(&c, t, want, scale);
        snprintf(name, sizeof name, "circle at t = %.6f s", (double)t);
        compare(name, got, want, scale, TOL_LONG);
        eval_flat(&l, t, got);
        lissajous_closed_form(&l, t, want, scale);
        snprintf(name, sizeof name, "lissajous at t = %.6f s", (double)t);
        compare(name, got, want, scale, TOL_LONG);
    }
    /* The time in two parts keeps what a single qs_real cannot (in float, 10,000.123456 s). */
    {
        const qs_real whole = QS_R(10000.0), fraction = QS_R(0.123456);
        const long double t = (long double)whole + (long double)fraction;
        qs_setpoint s;
        double got[N_OUT], want[N_OUT], scale[N_OUT];
        qs_reference_eval_split(&c, whole, fraction, &s);
        flatten(&s, got);
        circle_closed_form(&c, t, want, scale);
        compare("circle at 10,000 s + 0.123456 s (split)", got, want, scale, TOL_LONG);
        qs_reference_eval_split(&l, whole, fraction, &s);
        flatten(&s, got);
        lissajous_closed_form(&l, t, want, scale);
        compare("lissajous at 10,000 s + 0.123456 s (split)", got, want, scale, TOL_LONG);
    }
#ifdef QS_USE_FLOAT
    /* The check discriminates: the unreduced float phase 2 pi f t is off by far more. */
    {
        const float f = c.frequency[0], t = 10000.25f;
        const float naive = cosf(2 * QS_PI * f * t);
        const double exact = cos(TWO_PI * ((double)f * t - floor((double)f * t)));
        CHECK(fabs(naive - exact) > 50 * TOL_LONG, "float: the naive phase is off by only %.3g",
              fabs(naive - exact));
    }
#endif
}

/* --- piecewise polynomial --- */
#define N_PIECES 4
#define DEGREE 7
static const double BREAKS[N_PIECES + 1] = {0.5, 1.25, 2.0, 2.75, 3.5};
/* Global polynomials P_axis(t) = sum_k G[axis][k] t^k (degree 5; yaw degree 4). */
static const double G[4][6] = {
    {0.3, -1.2, 0.8, 0.25, -0.15, 0.02},
    {-1.0, 0.5, 0.0, -0.4, 0.1, -0.01},
    {1.5, 0.0, 0.6, -0.3, 0.05, 0.003},
    {0.2, 0.4, -0.3, 0.1, -0.02, 0.0},
};

/* d^order/dt^order P_axis(t), in double. */
static double global_poly(int axis, int order, double t)
{
    double sum = 0;
    int k, j;
    for (k = 5; k >= order; --k) {
        double falling = 1;
        for (j = 0; j < order; ++j)
            falling *= k - j;
        sum = sum * t + G[axis][k] * falling;
    }
    return sum;
}

/* Piece i holds the Taylor coefficients of P about breaks[i]: c_k = P^(k)(t_i) / k! (zero above
 * degree 5), so the pieces join smoothly and the whole equals P on [t_0, t_n]. */
static void build_smooth(qs_real coefficients[N_PIECES * 4 * (DEGREE + 1)], qs_real breaks[])
{
    int i, axis, k;
    for (i = 0; i <= N_PIECES; ++i)
        breaks[i] = (qs_real)BREAKS[i];
    for (i = 0; i < N_PIECES; ++i)
        for (axis = 0; axis < 4; ++axis) {
            double factorial = 1;
            for (k = 0; k <= DEGREE; ++k) {
                if (k > 0)
                    factorial *= k;
                coefficients[(i * 4 + axis) * (DEGREE + 1) + k] =
                    (qs_real)(k <= 5 ? global_poly(axis, k, BREAKS[i]) / factorial : 0);
            }
        }
}

static void global_flat(double t, double v[N_OUT], double scale[N_OUT])
{
    int axis, k;
    for (axis = 0; axis < 3; ++axis)
        for (k = 0; k < 5; ++k) {
            v[3 * k + axis] = global_poly(axis, k, t);
            scale[3 * k + axis] = 1;
        }
    for (k = 0; k < 3; ++k) {
        v[15 + k] = global_poly(3, k, t);
        scale[15 + k] = 1;
    }
}

static void test_piecewise(void)
{
    qs_real coefficients[N_PIECES * 4 * (DEGREE + 1)], breaks[N_PIECES + 1];
    qs_reference r;
    double times[60], inner[60];
    int i, j, n_inner = 0;
    build_smooth(coefficients, breaks);
    memset(&r, 0, sizeof r);
    r.kind = QS_REFERENCE_PIECEWISE;
    r.n_segments = N_PIECES;
    r.degree = DEGREE;
    r.breaks = breaks;
    r.coefficients = coefficients;
    CHECK(qs_reference_check(&r) == NULL, "piecewise: a valid reference passes the check");

    /* Values and derivatives equal the global polynomial's everywhere on [t_0, t_n], breaks too. */
    for (i = 0; i < 60; ++i) {
        double got[N_OUT], want[N_OUT], scale[N_OUT];
        char name[64];
        times[i] = 0.5 + 0.05 * i;   /* 0.5 .. 3.45, every break among them */
        eval_flat(&r, times[i], got);
        global_flat((double)(qs_real)times[i], want, scale);
        snprintf(name, sizeof name, "piecewise at t = %g", times[i]);
        compare(name, got, want, scale, TOL_POLY);
        if (times[i] > 0.5 + 2.5 * FD_H && times[i] < 3.5 - 2.5 * FD_H)
            inner[n_inner++] = 0.5 + FD_H * floor((times[i] - 0.5) / FD_H);
    }
    check_finite_differences("piecewise", &r, inner, n_inner, 1e-3);

    /* Continuity at the interior breaks: the left limit (the piece before, at its end) equals the
     * value at the break (the piece after, at its start) for every output. */
    for (i = 1; i < N_PIECES; ++i) {
        double left[N_OUT], right[N_OUT], scale[N_OUT];
        qs_reference before = r;   /* the piece before alone: at its own t_n it gives its end */
        char name[64];
        before.n_segments = 1;
        before.breaks = breaks + i - 1;
        before.coefficients = coefficients + (i - 1) * 4 * (DEGREE + 1);
        eval_flat(&before, breaks[i], left);
        eval_flat(&r, breaks[i], right);
        for (j = 0; j < N_OUT; ++j)
            scale[j] = 1;
        snprintf(name, sizeof name, "piecewise: continuity at break %d", i);
        compare(name, left, right, scale, TOL_POLY);
    }

    /* The time in two parts gives the same as in one. */
    {
        qs_setpoint s;
        double split[N_OUT], whole[N_OUT], scale[N_OUT];
        for (j = 0; j < N_OUT; ++j)
            scale[j] = 1;
        qs_reference_eval_split(&r, 2, QS_R(0.25), &s);
        flatten(&s, split);
        eval_flat(&r, 2.25, whole);
        compare("piecewise: t = 2 + 0.25 in two parts", split, whole, scale, TOL_POLY);
    }

    /* Holds: before t_0 the start point, after t_n the end point, both with zero derivatives. */
    {
        double v[N_OUT], want[N_OUT], scale[N_OUT];
        int k;
        eval_flat(&r, -3.0, v);
        global_flat(0.5, want, scale);
        CHECK(fabs(v[0] - want[0]) < TOL_POLY && fabs(v[1] - want[1]) < TOL_POLY
              && fabs(v[2] - want[2]) < TOL_POLY && fabs(v[15] - want[15]) < TOL_POLY,
              "piecewise: holds the start point before t_0");
        for (k = 3; k < N_OUT; ++k)
            if (k != 15)
                CHECK(v[k] == 0, "piecewise: output %d before t_0 is %g, not 0", k, v[k]);
        eval_flat(&r, 9.0, v);
        global_flat(3.5, want, scale);
        CHECK(fabs(v[0] - want[0]) < TOL_POLY && fabs(v[1] - want[1]) < TOL_POLY
              && fabs(v[2] - want[2]) < TOL_POLY && fabs(v[15] - want[15]) < TOL_POLY,
              "piecewise: holds the end point after t_n");
        for (k = 3; k < N_OUT; ++k)
            if (k != 15)
                CHECK(v[k] == 0, "piecewise: output %d after t_n is %g, not 0", k, v[k]);
        /* At t_n itself the last piece still answers, derivatives and all. */
        eval_flat(&r, 3.5, v);
        CHECK(fabs(v[3] - global_poly(0, 1, 3.5)) < TOL_POLY && v[3] != 0,
              "piecewise: at t_n the last piece gives its velocity");
    }

    /* A piecewise constant with jumps: each piece owns [t_i, t_(i+1)), found by bisection. */
    {
        qs_real steps[N_PIECES * 4];
        qs_reference p = r;
        double v[N_OUT];
        for (i = 0; i < N_PIECES * 4; ++i)
            steps[i] = (qs_real)(10 * (i / 4) + i % 4);
        p.degree = 0;
        p.coefficients = steps;
        for (i = 0; i < N_PIECES; ++i) {
            eval_flat(&p, breaks[i], v);
            CHECK(v[0] == 10 * i && v[1] == 10 * i + 1 && v[2] == 10 * i + 2 && v[15] == 10 * i + 3,
                  "piecewise: at break %d the piece after it", i);
            eval_flat(&p, 0.5 * (BREAKS[i] + BREAKS[i + 1]), v);
            CHECK(v[0] == 10 * i, "piecewise: inside piece %d", i);
        }
        eval_flat(&p, BREAKS[N_PIECES], v);
        CHECK(v[0] == 10 * (N_PIECES - 1), "piecewise: at t_n the last piece");
    }
}

/* --- the check and rejected references --- */
static void test_check(void)
{
    qs_real breaks[3] = {0, 1, 2}, coefficients[2 * 4 * 2] = {0};
    qs_reference r;
    qs_setpoint s;
    memset(&r, 0, sizeof r);
    CHECK(qs_reference_check(&r) == NULL, "check: the zero setpoint is valid");
    r.position[1] = (qs_real)NAN;
    CHECK(qs_reference_check(&r) != NULL, "check: a NaN setpoint is rejected");
    circle_reference(&r);
    CHECK(qs_reference_check(&r) == NULL, "check: the circle is valid");
    r.frequency[2] = (qs_real)INFINITY;
    CHECK(qs_reference_check(&r) != NULL, "check: an infinite frequency is rejected");
    lissajous_reference(&r);
    CHECK(qs_reference_check(&r) == NULL, "check: the Lissajous is valid");
    r.delta = (qs_real)NAN;
    CHECK(qs_reference_check(&r) != NULL, "check: a NaN delta is rejected");

    memset(&r, 0, sizeof r);
    r.kind = 17;
    CHECK(qs_reference_check(&r) != NULL, "check: an unknown kind is rejected");
    qs_reference_eval(&r, 1, &s);
    CHECK(isnan(s.position[0]) && isnan(s.snap[2]) && isnan(s.yaw_acceleration),
          "eval: an unknown kind gives NaNs");

    r.kind = QS_REFERENCE_PIECEWISE;
    r.degree = 1;
    r.n_segments = 2;
    CHECK(qs_reference_check(&r) != NULL, "check: a piecewise without arrays is rejected");
    qs_reference_eval(&r, 1, &s);
    CHECK(isnan(s.position[0]), "eval: a piecewise without arrays gives NaNs");
    r.breaks = breaks;
    r.coefficients = coefficients;
    CHECK(qs_reference_check(&r) == NULL, "check: a valid piecewise passes");
    r.n_segments = 0;
    CHECK(qs_reference_check(&r) != NULL, "check: no segments are rejected");
    qs_reference_eval(&r, 1, &s);
    CHECK(isnan(s.position[0]), "eval: no segments give NaNs");
    r.n_segments = 2;
    r.degree = 16;
    CHECK(qs_reference_check(&r) != NULL, "check: degree 16 is rejected");
    r.degree = -1;
    CHECK(qs_reference_check(&r) != NULL, "check: degree -1 is rejected");
    r.degree = 1;
    breaks[2] = 1;
    CHECK(qs_reference_check(&r) != NULL, "check: breaks that do not increase are rejected");
    breaks[2] = 2;
    coefficients[5] = (qs_real)NAN;
    CHECK(qs_reference_check(&r) != NULL, "check: a NaN coefficient is rejected");
    {
        const char *why = qs_reference_check(&r);
        CHECK(why != NULL && strchr(why, '\n') == NULL && strlen(why) < 100,
              "check: the reason is one line");
    }
}

int main(void)
{
    test_setpoint();
    test_circle();
    test_lissajous();
    test_sinusoids();
    test_long_time();
    test_piecewise();
    test_check();
    return check_summary();
}
