/* quadsmc.h - the public C API of the quadsmc core: the flight code (quadsmc_controller.h, which
 * brings quadsmc_flight.h, quadsmc_reference.h and quadsmc_config.h) and the simulation around it,
 * declared here: the plant of eq. (1) and the rigid-body multirotor (quadsmc_rigid_body.h), wind
 * and random numbers (quadsmc_wind.h), measurement noise, the scenario, the sampled-data loop, the
 * streaming metrics and batches. A flight computer includes quadsmc_controller.h alone
 * (docs/embedded.md); a simulation includes this header.
 *
 * Conventions (docs/conventions.md): SI units, radians; the paper's state order and input order
 * are listed in quadsmc_controller.h. Errors are value minus reference.
 *
 * Rules: no heap allocation, no global mutable state and no I/O anywhere in the core; every
 * function is reentrant, so batch runs may call it from many threads. The real type is qs_real
 * (double, or float with -DQS_USE_FLOAT; quadsmc_config.h).
 *
 * The declarations between CFFI-BEGIN and CFFI-END are read verbatim by the Python bridge
 * (src/quadsmc/_build.py): they hold no preprocessor directives and only literal array sizes. */
#ifndef QUADSMC_H
#define QUADSMC_H

#include <stddef.h>
#include "quadsmc_config.h"
#include "quadsmc_wind.h"
#include "quadsmc_controller.h"
#include "quadsmc_rigid_body.h"

#ifdef __cplusplus
extern "C" {
#endif

/* CFFI-BEGIN */

enum qs_record_sizes {
    QS_NRECORD = 52        /* reals per record (qs_record) */
};

/* The plant a scenario flies. */
enum qs_plant_model {
    QS_PLANT_PAPER = 0,        /* eq. (1): 12 states, inputs u and the Euler-angle accelerations */
    QS_PLANT_RIGID_BODY = 1    /* quadsmc_rigid_body.h: RotorPy's multirotor, rotor-speed commands */
};

/* The simulation's outcomes beyond a controller's (quadsmc_controller.h, enum qs_status: QS_OK,
 * QS_DOMAIN_TILT, QS_DOMAIN_THRUST, QS_ERROR_CONFIG), in the same numbering. */
enum qs_sim_status {
    QS_DOMAIN_NONFINITE = 3,  /* a state or an input is not finite */
    QS_DOMAIN_ATTITUDE = 4,   /* rigid body: the quaternion drifted from unit norm (not a rotation) */
    QS_DOMAIN_ROTOR = 5,      /* rigid body: a rotor speed left [rotor_speed_min, rotor_speed_max] */
    QS_DOMAIN_SPEED = 6,      /* rigid body: |v| > 100 m/s or |w| > 100 rad/s (RotorPy's limits) */
    QS_ERROR_CAPACITY = 10    /* the record buffer is too small for the run */
};

/* Plant of eq. (1), in the mass placement of the cited model (Lozano 2010), plus the drag through
 * which wind acts (dryden.md): linear rotor drag -R D R^T v_a, D = diag(d_xy, d_xy, d_z), and
 * quadratic body drag -1/2 rho C_D A |v_a| v_a, with v_a = v - W the air-relative velocity. */
typedef struct {
    qs_real m;            /* mass, kg */
    qs_real g;            /* gravitational acceleration, m/s^2 */
    qs_real d_xy;         /* linear rotor drag across the rotor axis, N s/m (kg/s) */
    qs_real d_z;          /* linear rotor drag along the rotor axis, N s/m */
    qs_real cd_area;      /* quadratic body drag C_D A, m^2 */
    qs_real air_density;  /* rho, kg/m^3 */
} qs_plant_params;

/* The sampled-data simulation. */
typedef struct {
    qs_real state0[12];        /* initial state in the paper's state order (on the rigid body: its
                                  position, paper Euler angles, velocity and Euler-angle rates) */
    qs_real rotor_speed0[8];   /* rigid body: initial rotor speeds, rad/s */
    qs_real duration;          /* s */
    qs_real control_rate_hz;   /* controller rate, Hz; the input is held between ticks */
    int substeps;              /* RK4 plant steps per control period, >= 1 */
} qs_sim_config;

/* Wind in the world frame: a constant mean wind, Dryden turbulence stepped with the plant and a
 * 1-cosine discrete gust. The turbulence components u, v, w lie along the mean wind heading,
 * across it (horizontal, to the left) and up. */
typedef struct {
    qs_real mean_speed;        /* m/s */
    qs_real mean_heading;      /* rad, direction the air moves toward, from +x toward +y */
    int turbulence;            /* 1: Dryden turbulence on */
    qs_dryden_params dryden;
    int airspeed_fixed;        /* 1: the frozen-field airspeed is `airspeed`; 0: max(|v - W_mean|, v_min) */
    qs_real airspeed;          /* m/s, when fixed */
    qs_real airspeed_tolerance;/* relative change of V that triggers new filter coefficients */
    qs_real update_hz;         /* turbulence steps per second (exact discretisation, held between
                                  steps); 0 = every plant step */
    qs_gust gust;
} qs_wind_config;

/* What the controller measures: truth + bias + N(0, std^2), per component of the paper's state
 * order: position, Euler angles, velocity, and the rates (the Euler-angle rates on the paper's
 * plant, the body rates, a gyroscope, on the rigid body); and the accelerometer's specific force. */
typedef struct {
    qs_real std[12];
    qs_real bias[12];
    qs_real accel_std[3];           /* m/s^2, body frame */
    qs_real accel_bias[3];
} qs_noise_params;

typedef struct {
    int plant_model;                /* enum qs_plant_model */
    qs_plant_params plant;          /* the true plant of eq. (1) (QS_PLANT_PAPER) */
    qs_rigid_body_params vehicle;   /* the true rigid body (QS_PLANT_RIGID_BODY), initialised by
                                       qs_rigid_body_init */
    qs_reference reference;         /* what the vehicle is to follow */
    qs_sinusoids disturbance;       /* the true disturbances */
    qs_wind_config wind;
    qs_noise_params noise;
    uint64_t seed;                  /* the run's seed: turbulence and noise streams derive from it */
    qs_controller_params controller;
    qs_sim_config sim;
} qs_scenario;

/* Streaming metrics of one regulated axis; error e = value - reference (the reference at the
 * sample's time, which is constant for a set-point). */
typedef struct {
    qs_real reference;       /* the reference at t = 0 */
    qs_real step;            /* reference - initial value (band and overshoot are relative to |step|) */
    qs_real band_2, band_5;  /* 2 % and 5 % of |step| */
    qs_real step_sign;       /* sgn(step) */
    qs_real t_first;         /* time of the first sample */
    qs_real t_prev;
    qs_real abs_prev;        /* |e| at the previous sample */
    qs_real iae, ise, itae;  /* running integrals */
    qs_real settled_since_2; /* first time of the current run inside the 2 % band; < 0 if outside */
    qs_real settled_since_5;
    qs_real peak_beyond;     /* largest excursion beyond the reference in the direction of the step */
    qs_real max_abs;         /* largest |e| */
    qs_real e_last;
    long n;
} qs_axis_metrics;

typedef struct {
    qs_real iae;                 /* integral of |e| dt, trapezoidal */
    qs_real ise;                 /* integral of e^2 dt */
    qs_real itae;                /* integral of t |e| dt */
    qs_real rmse;                /* sqrt(ise / duration) */
    qs_real settling_time_2pct;  /* s; < 0 when it never settles */
    qs_real settling_time_5pct;
    qs_real overshoot_pct;       /* % of |step| */
    qs_real final_error;         /* e at the last sample */
    qs_real max_abs_error;       /* largest |e| */
} qs_axis_result;

/* Streaming metrics of one input; the value is taken relative to an offset (m g for the thrust). */
typedef struct {
    qs_real offset;
    qs_real t_prev;
    qs_real v_prev;
    qs_real t_first;
    qs_real effort;            /* integral of (v - offset)^2 dt under the zero-order hold */
    qs_real total_variation;   /* sum |v_k - v_(k-1)| */
    long sign_changes;
    int last_sign;             /* sign of the last non-zero value, 0 before the first */
    long n;
} qs_control_metrics;

typedef struct {
    qs_real effort;
    qs_real total_variation;
    qs_real sign_changes_per_s;
} qs_control_result;

/* Streaming tracking metrics: the 3-D position error and the yaw error wrapped to (-pi, pi], and
 * how often the mixer could not reproduce a command. */
typedef struct {
    qs_real max_position2;     /* largest |p - p_d|^2, m^2 */
    qs_real yaw_ise;           /* integral of the wrapped yaw error squared, trapezoidal */
    qs_real yaw_e_prev;
    qs_real yaw_max;           /* largest |wrapped yaw error| */
    qs_real t_first, t_prev;
    long n;
    long ticks;                /* control ticks */
    long saturated_ticks;      /* ticks whose command the mixer could not reproduce */
} qs_tracking_metrics;

typedef struct {
    qs_real rms_position;        /* sqrt((ISE_x + ISE_y + ISE_z) / duration), m */
    qs_real max_position;        /* largest |p - p_d|, m */
    qs_real rms_yaw;             /* RMS of the wrapped yaw error, rad */
    qs_real max_yaw;             /* largest |wrapped yaw error|, rad */
    qs_real saturated_fraction;  /* saturated control ticks / control ticks (0 on the paper's plant) */
} qs_tracking_result;

typedef struct {
    qs_axis_metrics x, y, z, psi;
    qs_control_metrics u, tau_theta, tau_phi, tau_psi;
    qs_tracking_metrics tracking;
} qs_run_metrics;

typedef struct {
    qs_axis_result x, y, z, psi;
    qs_control_result u, tau_theta, tau_phi, tau_psi;
    qs_tracking_result tracking;
} qs_run_metrics_result;

/* One recorded sample (QS_NRECORD reals). state is the paper's 12-state on both plants (on the
 * rigid body: its position, paper Euler angles, velocity and their rates); input is the command in
 * the paper's units (thrust u, N, and the Euler-angle accelerations tau_theta, tau_phi, tau_psi,
 * rad/s^2; a moment command is recorded as the accelerations it produces). */
typedef struct {
    qs_real t;
    qs_real state[12];
    qs_real input[4];
    qs_real diag[12];
    qs_real wind[3];         /* world wind velocity W = mean + turbulence + gust at t, m/s */
    qs_real reference[4];    /* x_d, y_d, z_d, psi_d at t */
    qs_real moment[3];       /* rigid body: the commanded body moment M_x, M_y, M_z, N m */
    qs_real rotor_speed[8];  /* rigid body: rotor speeds, rad/s */
    qs_real quaternion[4];   /* rigid body: attitude (i, j, k, w) */
    qs_real saturated;       /* 1 when the mixer could not reproduce the command held from t */
} qs_record;

/* One control tick as the controller saw it and answered: its inputs (the measurement, noise
 * included, and the setpoint) and its outputs, for replaying a flight's controller on a flight
 * computer and comparing (docs/embedded.md). */
typedef struct {
    qs_real t;                   /* s */
    qs_real dt;                  /* the control period, s */
    qs_measurement measurement;  /* as the controller was given it */
    qs_setpoint setpoint;
    qs_command command;          /* as the controller returned it */
    qs_real diag[12];            /* its diagnostics (qs_diag_index) */
    qs_real moment[3];           /* rigid body: the body moment sent to the mixer, N m */
    qs_real rotor_speed[8];      /* rigid body: the mixer's rotor-speed commands, rad/s */
    int status;                  /* the controller's status (enum qs_status) */
    int saturated;               /* rigid body: 1 when the mixer could not reproduce the command */
} qs_tick_record;

typedef struct {
    int status;                  /* enum qs_status or qs_sim_status */
    qs_real fail_time;           /* s, when status is a domain error */
    qs_real fail_state[12];      /* the state that left the domain (paper's state order) */
    qs_real fail_rotor_speed[8]; /* rigid body: the rotor speeds then */
    size_t n_records;            /* records written */
    size_t n_steps;              /* plant steps taken */
    qs_run_metrics_result metrics;
} qs_run_summary;

/* --- plant, eq. (1) --- */
void qs_plant_derivative(const qs_plant_params *plant, const qs_real state[12],
                         const qs_real input[4], const qs_real accel_disturbance[6],
                         const qs_real wind[3], qs_real state_dot[12]);
void qs_drag_accel(const qs_plant_params *plant, const qs_real state[12], const qs_real wind[3],
                   qs_real accel[3]);

/* The measurement of the paper's plant at its 12-state (rotation and body rates only when
 * with_rotation; the specific force zero, set by the simulation when it is wanted). */
void qs_measurement_from_paper_state(const qs_real state[12], int with_rotation,
                                     qs_measurement *out);

/* --- streaming metrics --- */
void qs_axis_metrics_init(qs_axis_metrics *m, qs_real reference, qs_real initial_value);
void qs_axis_metrics_update(qs_axis_metrics *m, qs_real t, qs_real value, qs_real reference);
void qs_axis_metrics_finish(const qs_axis_metrics *m, qs_axis_result *out);
void qs_control_metrics_init(qs_control_metrics *m, qs_real offset);
void qs_control_metrics_update(qs_control_metrics *m, qs_real t, qs_real value);
void qs_control_metrics_finish(const qs_control_metrics *m, qs_control_result *out);
void qs_tracking_metrics_init(qs_tracking_metrics *m);
void qs_tracking_metrics_update(qs_tracking_metrics *m, qs_real t, const qs_real e[3],
                                qs_real yaw_error);
void qs_tracking_metrics_finish(const qs_tracking_metrics *m, const qs_axis_metrics *x,
                                const qs_axis_metrics *y, const qs_axis_metrics *z,
                                qs_tracking_result *out);

/* --- wind and measurement noise --- */
enum qs_noise_stream {
    QS_STREAM_NOISE = 16,        /* streams 16..27: one per state component */
    QS_STREAM_ACCEL_NOISE = 28   /* streams 28..30: the accelerometer's axes */
};
void qs_wind_heading_to_world(qs_real heading, const qs_real turbulence_uvw[3], qs_real world[3]);
void qs_dryden_generate(qs_dryden_state *st, const qs_dryden_params *p, qs_real airspeed,
                        qs_real dt, size_t n, qs_real *out);

/* --- the sampled-data loop --- */
size_t qs_record_count(const qs_sim_config *sim, size_t record_every);
int qs_simulate(const qs_scenario *scenario, qs_record *records, size_t capacity,
                size_t record_every, qs_run_summary *summary);

/* Control ticks of a run (at t = 0, 1/rate, ..., duration), 0 for an invalid configuration. */
size_t qs_tick_count(const qs_sim_config *sim);
/* qs_simulate, also logging every control tick into ticks (qs_tick_count entries) unless NULL. */
int qs_simulate_ticks(const qs_scenario *scenario, qs_record *records, size_t capacity,
                      size_t record_every, qs_tick_record *ticks, size_t tick_capacity,
                      qs_run_summary *summary);

/* --- batches: N runs on a pool of threads (batch.c) --- */
/* The flights the lane kernels cover fly side by side at the best ISA level (qs_batch_run_isa
 * below). cancel may be NULL; once *cancel != 0 no further run starts. Returns the count of runs
 * with a configuration or capacity error, -1 when threads could not start, -2 when cancelled. */
int qs_batch_run(const qs_scenario *scenarios, size_t n, int threads, qs_record *records,
                 size_t records_per_run, size_t record_every, qs_run_summary *summaries,
                 const volatile int *cancel);

/* --- ISA levels of the lane kernels (isa.c, docs/lanes.md) --- */
enum {
    QS_ISA_BEST = -1,     /* the best level this processor runs */
    QS_ISA_SCALAR = 0,    /* one lane, every build */
    QS_ISA_SSE2 = 1,      /* 2 lanes (x86-64 baseline) */
    QS_ISA_AVX2 = 2,      /* 4 lanes (x86-64-v3) */
    QS_ISA_AVX512 = 3,    /* 8 lanes (x86-64-v4) */
    QS_ISA_LEVELS = 4
};
/* bit (1 << level) set for each level this library has and this processor runs */
int qs_isa_available(void);
int qs_isa_best(void);
/* lanes of a level (1, 2, 4, 8), 0 for no level */
int qs_isa_lane_width(int level);

/* qs_batch_run at an ISA level (QS_ISA_BEST: the best available): the flights the lane kernels
 * cover fly in groups of that level's width, the rest one by one; *in_lanes (may be NULL) gets
 * how many flew in lanes. Returns as qs_batch_run, or -3 when the level is not available. */
int qs_batch_run_isa(const qs_scenario *scenarios, size_t n, int threads, int level,
                     qs_record *records, size_t records_per_run, size_t record_every,
                     qs_run_summary *summaries, const volatile int *cancel, size_t *in_lanes);

/* CFFI-END */

#ifdef __cplusplus
}
#endif

#endif /* QUADSMC_H */
