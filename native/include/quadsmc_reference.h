/* quadsmc_reference.h - reference trajectories and the setpoint they give a controller (flight
 * code): a constant set-point, RotorPy's circle and Lissajous, and piecewise polynomials (minimum
 * snap through waypoints, or a spline fitted to a file, both solved in Python and handed over as
 * coefficients). Evaluated in the core, so that batches never call back into Python.
 *
 * Same rules as quadsmc.h: no heap, no global state, no I/O, reentrant, qs_real throughout. The
 * declarations between CFFI-BEGIN and CFFI-END are read verbatim by the Python bridge. */
#ifndef QUADSMC_REFERENCE_H
#define QUADSMC_REFERENCE_H

#include <stddef.h>
#include "quadsmc_config.h"

#ifdef __cplusplus
extern "C" {
#endif

/* CFFI-BEGIN */

/* --- setpoint: the flat outputs of a reference at one time (RotorPy's flat_output) --- */
typedef struct {
    qs_real position[3];       /* world, m */
    qs_real velocity[3];       /* m/s */
    qs_real acceleration[3];   /* m/s^2 */
    qs_real jerk[3];           /* m/s^3 */
    qs_real snap[3];           /* m/s^4 */
    qs_real yaw;               /* rad */
    qs_real yaw_rate;          /* rad/s */
    qs_real yaw_acceleration;  /* rad/s^2 */
} qs_setpoint;

/* --- reference trajectories, evaluated in the core so that batches never call back --- */
enum qs_reference_kind {
    QS_REFERENCE_SETPOINT = 0,   /* constant position and yaw, all derivatives zero */
    QS_REFERENCE_CIRCLE = 1,     /* RotorPy ThreeDCircularTraj */
    QS_REFERENCE_LISSAJOUS = 2,  /* RotorPy TwoDLissajous */
    QS_REFERENCE_PIECEWISE = 3,  /* piecewise polynomial (minimum snap, a fitted file) */
    QS_REFERENCE_SINUSOIDS = 4   /* a sinusoid per axis about center (figure-8s, ellipses) */
};

typedef struct {
    int kind;                    /* enum qs_reference_kind */
    /* setpoint: the position and yaw held; the yaw of the circle and the Lissajous too */
    qs_real position[3];         /* m */
    qs_real yaw;                 /* rad */
    /* circle: x = cx + rx cos(2 pi fx t), y = cy + ry sin(2 pi fy t), z = cz + rz sin(2 pi fz t) */
    qs_real center[3];           /* m */
    qs_real radius[3];           /* m */
    qs_real frequency[3];        /* Hz */
    /* sinusoids: p_i = center_i + amplitude_i sin(omega_i t + phase_i), i = x, y, z; the
     * figure-8 of the Neural-Fly study is amplitude (1.25, 0, 0.75), omega (1, 0, 2) rad/s */
    qs_real amplitude[3];        /* m */
    qs_real omega[3];            /* rad/s */
    qs_real phase[3];            /* rad */
    /* Lissajous: x = x_offset + A sin(a t + delta), y = y_offset + B sin(b t), z = height */
    qs_real A, B;                /* m */
    qs_real a, b;                /* rad/s */
    qs_real delta;               /* rad */
    qs_real x_offset, y_offset, height;   /* m */
    /* piecewise: n_segments pieces on the breaks t_0 < ... < t_n (breaks[0 .. n_segments]); on
     * piece i each of x, y, z, psi is sum_k c_k (t - t_i)^k, k = 0 .. degree, with
     * c_k = coefficients[(i * 4 + axis) * (degree + 1) + k] (axis 0..3 = x, y, z, psi). Before
     * t_0 and after t_n the nearer end point is held with zero derivatives. The arrays belong to the
     * caller and must outlive every use of the reference. */
    size_t n_segments;
    int degree;                  /* 0 .. 15 */
    const qs_real *breaks;
    const qs_real *coefficients;
} qs_reference;

/* --- references (reference.c) --- */
/* The setpoint of a reference at time t. */
void qs_reference_eval(const qs_reference *reference, qs_real t, qs_setpoint *out);

/* The same at the time t = t_whole + t_fraction given in two parts (a whole number of seconds and
 * the rest), for clocks that outgrow qs_real: in float, t = 10,000 s alone is only known to 0.5 ms,
 * while its two parts keep microseconds for 2^24 s. qs_reference_eval(r, t, out) is
 * qs_reference_eval_split(r, t, 0, out). */
void qs_reference_eval_split(const qs_reference *reference, qs_real t_whole, qs_real t_fraction,
                             qs_setpoint *out);

/* NULL if the reference can be evaluated, else a one-line reason (a string constant): an unknown
 * kind, a non-finite parameter of its kind, or a piecewise polynomial without segments, with a
 * degree outside 0 .. 15, without arrays, with breaks that do not increase or with non-finite
 * coefficients. Evaluating a reference it rejects gives a setpoint of NaNs (never a crash). */
const char *qs_reference_check(const qs_reference *reference);

/* CFFI-END */

#ifdef __cplusplus
}
#endif

#endif /* QUADSMC_REFERENCE_H */
