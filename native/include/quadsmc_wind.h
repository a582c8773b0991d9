/* quadsmc_wind.h - random numbers, Dryden turbulence and the 1-cosine discrete gust.
 *
 * Spec: docs/dryden.md (shared) and docs/dryden-implementation.md. SI units and radians throughout.
 *
 * RNG: Philox4x32-10 (Salmon, Moraes, Dror, Shaw 2011), keyed by the run's 64-bit seed; the 32-bit
 * stream id goes into the counter, so every (seed, stream) pair is an independent sequence.
 *
 * Turbulence: the MIL-F-8785C / MIL-HDBK-1797 Dryden forms (u, v, w and optionally the gust rates
 * p, q, r), stepped with the simulation by exact discretisation x <- Phi x + e, e ~ N(0, Q_d), from
 * a stationary start. The filters run on normalised states (unit stationary variance for u, v, w,
 * p), so a change of airspeed or of the parameters between steps keeps the variance at sigma^2.
 * The output is in the turbulence frame: u along the mean wind, v horizontal across it, w vertical
 * (the caller rotates it to the world frame). No heap, no globals, no I/O; everything is reentrant.
 *
 * The declarations between CFFI-BEGIN and CFFI-END are read verbatim by the Python bridge: they hold
 * no preprocessor directives, no macros and only literal array sizes. */
#ifndef QUADSMC_WIND_H
#define QUADSMC_WIND_H

#include <stddef.h>
#include <stdint.h>
#include "quadsmc_config.h"

#ifdef __cplusplus
extern "C" {
#endif

/* CFFI-BEGIN */

/* --- counter-based random numbers --- */

/* Stream ids (the third counter word). Turbulence components use 1..6 so that switching the rates
 * p, q, r on or off leaves u, v, w untouched; 7..15 are reserved for wind; 16 and up are free for
 * other consumers (sensor noise, initial-condition scatter, ...). */
enum qs_rng_stream {
    QS_STREAM_TURB_U = 1,
    QS_STREAM_TURB_V = 2,
    QS_STREAM_TURB_W = 3,
    QS_STREAM_TURB_P = 4,
    QS_STREAM_TURB_Q = 5,
    QS_STREAM_TURB_R = 6,
    QS_STREAM_USER = 16
};

typedef struct {
    uint32_t key[2];       /* Philox key: seed bits 0-31, seed bits 32-63 (-) */
    uint32_t counter[4];   /* counter of the NEXT block: block index lo, hi, stream id, 0 (-) */
    uint32_t buffer[4];    /* the last block generated (-) */
    int buffered;          /* words of buffer not yet handed out, 0..4 (-) */
    int has_spare;         /* 1 when spare_normal holds the unused second Box-Muller variate (-) */
    double spare_normal;   /* that variate, standard normal (-) */
} qs_rng;

/* The raw Philox4x32-10 block function: out = Philox(counter, key), 10 rounds. */
void qs_philox4x32_10(const uint32_t counter[4], const uint32_t key[2], uint32_t out[4]);
/* Start the sequence of (seed, stream) at block 0. */
void qs_rng_init(qs_rng *rng, uint64_t seed, uint32_t stream);
/* Next 32 random bits. */
uint32_t qs_rng_next_u32(qs_rng *rng);
/* Map 52 of 64 bits to (k + 1/2) 2^-52: strictly inside (0, 1), never 0 or 1. */
double qs_rng_uniform_from_bits(uint32_t hi, uint32_t lo);
/* Uniform on (0, 1), never 0 or 1 (two words per draw). */
double qs_rng_uniform(qs_rng *rng);
/* Standard normal, Box-Muller on two uniforms (the second variate is kept for the next call). */
double qs_rng_normal(qs_rng *rng);

/* --- Dryden turbulence --- */

enum qs_dryden_standard { QS_MIL_F_8785C = 0, QS_MIL_HDBK_1797 = 1 };

enum qs_turbulence_intensity { QS_TURB_LIGHT = 0, QS_TURB_MODERATE = 1, QS_TURB_SEVERE = 2 };

/* Output components, in the order of qs_dryden_step's out[6]. */
enum qs_dryden_component {
    QS_DRYDEN_U = 0,   /* m/s, along the mean wind */
    QS_DRYDEN_V = 1,   /* m/s, horizontal, across the mean wind */
    QS_DRYDEN_W = 2,   /* m/s, vertical */
    QS_DRYDEN_P = 3,   /* rad/s, gust roll rate */
    QS_DRYDEN_Q = 4,   /* rad/s, gust pitch rate, +(s/V) H_w / (1 + 4b s/(pi V)) */
    QS_DRYDEN_R = 5    /* rad/s, gust yaw rate, -(s/V) H_v / (1 + 3b s/(pi V)) */
};

enum qs_dryden_status {
    QS_DRYDEN_OK = 0,
    QS_DRYDEN_EINVAL = 1,   /* negative or non-finite altitude, W20 < 0 or non-finite, bad standard */
    QS_DRYDEN_ERANGE = 2    /* altitude above 80000 ft, the top of the MIL-F-8785C intensity table */
};

/* Turbulence parameters. The lengths are in the convention of `standard`: for MIL-HDBK-1797 the
 * v and w lengths are half those of MIL-F-8785C for the same air (dryden.md), and the filters use
 * the 8785C-equivalent lengths 2 L_v and 2 L_w, so both give the same spectra. */
typedef struct {
    int standard;          /* enum qs_dryden_standard (-) */
    qs_real sigma_u;       /* m/s, rms of u */
    qs_real sigma_v;       /* m/s, rms of v */
    qs_real sigma_w;       /* m/s, rms of w */
    qs_real L_u;           /* m, scale length of u (same in both standards) */
    qs_real L_v;           /* m, scale length of v in the standard's own convention */
    qs_real L_w;           /* m, scale length of w in the standard's own convention */
    qs_real span_b;        /* m, rotor tip-to-tip span b of the gust-rate filters (> 0 for p, q, r) */
    int enable_rates;      /* 1: also generate p, q, r; 0: p, q, r are 0 and their streams unused (-) */
    qs_real v_min;         /* m/s, floor of the airspeed of the frozen-field model (<= 0 means 1) */
} qs_dryden_params;

/* Transition coefficients for one (airspeed, dt, params); recomputed only when one changes. */
typedef struct {
    int valid;             /* 1 when the u, v, w, p coefficients below belong to the key (-) */
    int rates_valid;       /* 1 when the q, r coefficients belong to the key (-) */
    qs_real airspeed;      /* m/s, airspeed of the key, after the v_min floor */
    qs_real dt;            /* s, step of the key */
    qs_dryden_params key;  /* parameters of the key (enable_rates and v_min not compared) */
    qs_real gain[6];       /* output gains: sigma_u, sigma_v, sigma_w (m/s), sigma_p, q and r gains (rad/s) */
    qs_real phi_u;         /* u: exp(-theta_u) (-) */
    qs_real chol_u;        /* u: sqrt(Q) = sqrt(-expm1(-2 theta_u)) (-) */
    qs_real phi_v[4];      /* v: Phi_n row-major (-) */
    qs_real chol_v[3];     /* v: Cholesky factor of Q_n: L11, L21, L22 (-) */
    qs_real phi_w[4];      /* w: Phi_n row-major (-) */
    qs_real chol_w[3];     /* w: Cholesky factor of Q_n: L11, L21, L22 (-) */
    qs_real phi_p;         /* p: exp(-theta_p) (-) */
    qs_real chol_p;        /* p: sqrt(-expm1(-2 theta_p)) (-) */
    qs_real phi_q[3];      /* q: last row of the 3x3 Phi of (w states, y_q) (-) */
    qs_real chol_q[3];     /* q: last row of the 3x3 Cholesky factor of Q_d (-) */
    qs_real phi_r[3];      /* r: last row of the 3x3 Phi of (v states, y_r) (-) */
    qs_real chol_r[3];     /* r: last row of the 3x3 Cholesky factor of Q_d (-) */
} qs_dryden_coeffs;

/* Turbulence state. All filter states are normalised (dimensionless). */
typedef struct {
    qs_real x_u;           /* u filter state, unit stationary variance (-) */
    qs_real x_v[2];        /* v double-pole filter states, stationary covariance I (-) */
    qs_real x_w[2];        /* w double-pole filter states, stationary covariance I (-) */
    qs_real x_p;           /* p filter state, unit stationary variance (-) */
    qs_real y_q;           /* w / sigma_w low-passed with time constant 4b/(pi V), for q (-) */
    qs_real y_r;           /* v / sigma_v low-passed with time constant 3b/(pi V), for r (-) */
    int rates_live;        /* 1 while x_p, y_q, y_r are being advanced (-) */
    qs_rng rng[6];         /* streams QS_STREAM_TURB_U .. QS_STREAM_TURB_R, in component order */
    qs_dryden_coeffs coef; /* cached transition coefficients */
} qs_dryden_state;

/* Defaults: MIL-F-8785C, sigma 0, lengths 1 m, span 0.5 m, rates off, v_min 1 m/s. */
void qs_dryden_params_default(qs_dryden_params *p);
/* W20 (wind speed at 20 ft, m/s) of light, moderate, severe: 15, 30, 45 kt; -1 for a bad value. */
double qs_dryden_w20_from_intensity(int intensity);
/* Sigmas and lengths at height altitude_m (m above ground) for wind w20_mps at 20 ft (m/s):
 * low-altitude model below 1000 ft (h clamped to >= 10 ft), linear blend to the medium/high
 * altitude model (L = 1750 ft, MIL-F-8785C figure 7 intensities) between 1000 and 2000 ft, that
 * model up to 80000 ft. Writes standard, sigma_u/v/w and L_u/v/w only; the other fields of *out
 * are left as they are (call qs_dryden_params_default first). Returns enum qs_dryden_status. */
int qs_dryden_params_low_altitude(int standard, double altitude_m, double w20_mps,
                                  qs_dryden_params *out);

/* The airspeed the filters use: V = max(airspeed, v_min) (v_min <= 0 means 1 m/s; NaN gives v_min). */
qs_real qs_dryden_airspeed(const qs_dryden_params *p, qs_real airspeed);
/* Seed the six streams from `seed` and draw the state from the stationary distribution. */
void qs_dryden_init(qs_dryden_state *st, const qs_dryden_params *p, uint64_t seed);
/* Advance by dt (s) at airspeed (m/s; V = max(airspeed, v_min), NaN counts as 0) and write
 * out = u, v, w (m/s), p, q, r (rad/s; 0 when rates are off). dt <= 0 leaves the state unchanged. */
void qs_dryden_step(qs_dryden_state *st, const qs_dryden_params *p, qs_real airspeed, qs_real dt,
                    qs_real out[6]);
/* The current output without advancing. */
void qs_dryden_output(const qs_dryden_state *st, const qs_dryden_params *p, qs_real out[6]);

/* --- analysis helpers (double; not needed per step) --- */

/* One-sided spectrum Phi(omega) of a component, (m/s)^2/(rad/s) or (rad/s)^2/(rad/s), from the
 * formula of p->standard with its own lengths; integrates to sigma^2 over omega in [0, inf). */
double qs_dryden_psd(const qs_dryden_params *p, int component, double airspeed, double omega_rad_s);
/* Stationary rms of a component (m/s or rad/s); for p, q, r it does not depend on the airspeed. */
double qs_dryden_sigma(const qs_dryden_params *p, int component);
/* Effective time constant (s) of a component's filter: L_eff / V for u, v, w (L_eff = L_u; L_v, L_w
 * for 8785C; 2 L_v, 2 L_w for 1797), 4b/(pi V) for p and q, 3b/(pi V) for r. */
double qs_dryden_time_constant(const qs_dryden_params *p, int component, double airspeed);
/* Continuous model of the normalised filter: dx = A x dt + B dW (unit-intensity W), y = C x.
 * A is n x n row-major (1/s), B n (1/sqrt(s)), C n (output units). Returns n (1, 2 or 3), 0 if
 * the component is invalid (or b <= 0 for p, q, r). */
int qs_dryden_model(const qs_dryden_params *p, int component, double airspeed,
                    double A[9], double B[3], double C[3]);
/* Stationary covariance P (n x n row-major) of the normalised state; returns n or 0. */
int qs_dryden_stationary_cov(const qs_dryden_params *p, int component, double P[9]);
/* The exact one-step Phi and Q_d (n x n row-major) that qs_dryden_step uses; returns n or 0. */
int qs_dryden_transition(const qs_dryden_params *p, int component, double airspeed, double dt,
                         double Phi[9], double Q[9]);
/* C (Phi P Phi^T + Q_d) C^T with P the stationary covariance: equals sigma^2 when exact. */
double qs_dryden_propagated_variance(const qs_dryden_params *p, int component, double airspeed,
                                     double dt);

/* --- 1-cosine discrete gust --- */

typedef struct {
    qs_real t_start;       /* s, start time t0 */
    qs_real duration;      /* s, length T of the gust (<= 0: no gust) */
    qs_real amplitude[3];  /* m/s, peak gust per world axis */
} qs_gust;

/* out = A/2 (1 - cos(2 pi (t - t0) / T)) for t0 <= t <= t0 + T, else 0 (m/s). */
void qs_gust_eval(const qs_gust *g, qs_real t, qs_real out[3]);

/* CFFI-END */

#ifdef __cplusplus
}
#endif

#endif /* QUADSMC_WIND_H */
