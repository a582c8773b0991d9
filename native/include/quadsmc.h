/* quadsmc.h - the public C API of the quadsmc core.
 *
 * Everything that runs per time step lives behind this header: the plant of eq. (1), the altitude
 * and yaw laws (eqs. 2-4), the FTSMC (eqs. 7-42), the NTSMC cascade (eqs. 43-56), the Table 1
 * disturbances, the sampled-data simulation loop and the streaming metrics.
 *
 * Conventions (docs/conventions.md): SI units, radians. State order
 *   x, y, z, theta, phi, psi, x_dot, y_dot, z_dot, theta_dot, phi_dot, psi_dot
 * (theta pitch, phi roll, psi yaw); input order u, tau_theta, tau_phi, tau_psi; channel order for
 * disturbances x, y, z, theta, phi, psi. Errors are value minus reference.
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
#include "quadsmc_flight.h"
#include "quadsmc_rigid_body.h"


#ifdef __cplusplus
extern "C" {
#endif

/* CFFI-BEGIN */

enum qs_sizes {
    QS_NSTATE = 12,        /* plant state length */
    QS_NINPUT = 4,         /* u, tau_theta, tau_phi, tau_psi */
    QS_NCHANNEL = 6,       /* disturbance channels x, y, z, theta, phi, psi */
    QS_NDIAG = 12,         /* controller diagnostics recorded per step (qs_diag_index) */
    QS_NRECORD = 32        /* reals per record: t, state, input, diagnostics, wind */
};

enum qs_state_index {
    QS_X = 0, QS_Y = 1, QS_Z = 2, QS_THETA = 3, QS_PHI = 4, QS_PSI = 5,
    QS_X_DOT = 6, QS_Y_DOT = 7, QS_Z_DOT = 8, QS_THETA_DOT = 9, QS_PHI_DOT = 10, QS_PSI_DOT = 11
};

enum qs_input_index { QS_U = 0, QS_TAU_THETA = 1, QS_TAU_PHI = 2, QS_TAU_PSI = 3 };

/* Controller diagnostics, recorded after the inputs. Entries a controller has no use for are 0. */
enum qs_diag_index {
    QS_DIAG_S_X = 0,      /* FTSMC s_ex (eq. 38) or NTSMC outer s_x (eq. 47 for x) */
    QS_DIAG_S_Y = 1,      /* FTSMC s_ey (eq. 23) or NTSMC outer s_y (eq. 47) */
    QS_DIAG_S_PSI = 2,    /* yaw surface psi_dot + beta_psi (psi - psi_d) (eq. 4) */
    QS_DIAG_S_THETA = 3,  /* NTSMC inner pitch surface (eq. 52 for theta); 0 for the FTSMC */
    QS_DIAG_S_PHI = 4,    /* NTSMC inner roll surface (eq. 52); 0 for the FTSMC */
    QS_DIAG_E_X = 5,      /* FTSMC nonlinear error e_x (eq. 35); NTSMC x - x_d */
    QS_DIAG_E_Y = 6,      /* FTSMC nonlinear error e_y (eq. 17); NTSMC y - y_d */
    QS_DIAG_THETA_D = 7,  /* desired pitch: FTSMC theta^d of eq. (16) for x; NTSMC outer command */
    QS_DIAG_PHI_D = 8,    /* desired roll: FTSMC phi^d of eq. (16); NTSMC outer command (eq. 51) */
    QS_DIAG_R = 9,        /* altitude virtual input r (eq. 3), m/s^2 */
    QS_DIAG_R_DOT = 10,   /* r_dot (eq. 20), m/s^3 */
    QS_DIAG_R_DDOT = 11   /* r_ddot (eq. 20), m/s^4 */
};

enum qs_controller_kind { QS_CONTROLLER_FTSMC = 0, QS_CONTROLLER_NTSMC = 1 };

/* How a controller treats the disturbances Gamma of eq. (1). */
enum qs_disturbance_model {
    QS_DISTURBANCE_UNKNOWN = 0,      /* robust: nothing of Gamma is used (default) */
    QS_DISTURBANCE_FEEDFORWARD = 1,  /* exact cancellation of the known sinusoids (an option) */
    QS_DISTURBANCE_PRINTED = 2       /* FTSMC only: Gamma placed as printed in eqs. (17)-(19), (28) */
};

/* What the NTSMC l_g stands for (Table 1 lists "l_gy = sin 45t", the disturbance itself). */
enum qs_ntsmc_lg_mode {
    QS_LG_BOUND = 0,        /* Feng et al.: a positive constant bound on the disturbance (default) */
    QS_LG_DISTURBANCE = 1   /* literal Table 1: l_g(t) is the channel's disturbance at time t */
};

enum qs_status {
    QS_OK = 0,
    QS_DOMAIN_TILT = 1,       /* |theta| or |phi| reached pi/2 */
    QS_DOMAIN_THRUST = 2,     /* g + r reached 0: eq. (2) cannot hold the altitude law */
    QS_DOMAIN_NONFINITE = 3,  /* a state or an input is not finite */
    QS_ERROR_CAPACITY = 10,   /* the record buffer is too small for the run */
    QS_ERROR_CONFIG = 11      /* the simulation configuration is invalid */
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

/* Gamma_i(t) = amplitude_i sin(omega_i t + phase_i), channels x, y, z (m/s^2) and theta, phi, psi
 * (rad/s^2). Table 1 prints units rad/s; they enter eq. (1) as accelerations. */
typedef struct {
    qs_real amplitude[6];   /* m/s^2 or rad/s^2 */
    qs_real omega[6];       /* rad/s */
    qs_real phase[6];       /* rad */
} qs_sinusoids;

/* Altitude law, eq. (3): r = -k_z1 z_dot - k_z2 (z - z_d). */
typedef struct {
    qs_real k_z1;   /* 1/s */
    qs_real k_z2;   /* 1/s^2 */
} qs_altitude_params;

/* Yaw law, eq. (4). */
typedef struct {
    qs_real k_psi;      /* switching gain, rad/s^2; must dominate |Gamma_psi| */
    qs_real beta_psi;   /* surface slope, 1/s (not in Table 1) */
    int literal;        /* 1: tau_psi = psi_dot - k_psi sgn(s) as printed; 0: -beta_psi psi_dot - k_psi sgn(s) */
} qs_yaw_params;

/* One horizontal FTSMC channel (y/roll or x/pitch), eqs. (10), (17)-(28) and (33)-(42). */
typedef struct {
    qs_real k;       /* k_y or k_x of eq. (10)/(33), 1/s */
    qs_real beta;    /* beta_y or beta_x of eq. (23)/(38), 1/s */
    qs_real k1;      /* k_1: sgn gain of the reaching law (26) */
    qs_real k2;      /* k_2: gain of |s|^alpha */
    qs_real k3;      /* k_3: gain of |s|^gamma */
    qs_real k4;      /* k_4: linear gain */
    qs_real alpha;   /* alpha > 1 */
    qs_real gamma;   /* 0 < gamma < 1 */
} qs_ftsmc_channel;

typedef struct {
    qs_ftsmc_channel x;
    qs_ftsmc_channel y;
    int k4_on_position;      /* 1: reaching law ends in -k4 y (printed eq. 26/41); 0: -k4 s */
    int disturbance_model;   /* enum qs_disturbance_model */
    int pitch_printed_form;  /* 1: eq. (42) as printed: cos^2(phi) and -e_dot_x; 0: cos^2(theta), -beta e_dot */
    int x_sign_printed;      /* 1: design on x_ddot = +(g+r) tan(theta) of eq. (5a); 0: the minus of eq. (1) */
} qs_ftsmc_params;

/* One NTSMC loop after Feng, Yu and Man (2002), eqs. (44)-(46). */
typedef struct {
    qs_real p;      /* numerator of the power p/q (Feng: odd, 1 < p/q < 2) */
    qs_real q;      /* denominator */
    qs_real beta;   /* surface gain of eq. (44), s = e + sig^(p/q)(e_dot) / beta */
    qs_real eta;    /* reaching margin, > 0 */
    qs_real l_g;    /* disturbance bound (QS_LG_BOUND) */
} qs_ntsmc_loop;

typedef struct {
    qs_ntsmc_loop x;       /* outer x loop -> theta command */
    qs_ntsmc_loop y;       /* outer y loop -> phi command, eq. (51) */
    qs_ntsmc_loop theta;   /* inner pitch loop -> tau_theta */
    qs_ntsmc_loop phi;     /* inner roll loop -> tau_phi, eq. (56) */
    int lg_mode;           /* enum qs_ntsmc_lg_mode */
    int disturbance_model; /* QS_DISTURBANCE_UNKNOWN or QS_DISTURBANCE_FEEDFORWARD */
    qs_real command_filter_omega;  /* rad/s: critically damped filter giving the inner loop the
                                      command and its two derivatives; 0 uses the raw command
                                      with zero derivatives */
    qs_real boundary_layer;        /* outer-loop switching: 0 = sgn(s); > 0 = sat(s / layer) */
} qs_ntsmc_params;

/* Constant set-points (the derivation of the paper holds for constant references). */
typedef struct {
    qs_real x_d;    /* m */
    qs_real y_d;    /* m */
    qs_real z_d;    /* m */
    qs_real psi_d;  /* rad */
} qs_set_points;

/* Everything a controller may know. */
typedef struct {
    int kind;                    /* enum qs_controller_kind */
    qs_plant_params plant;       /* the controller's model of m and g */
    qs_altitude_params altitude;
    qs_yaw_params yaw;
    qs_ftsmc_params ftsmc;
    qs_ntsmc_params ntsmc;
    qs_set_points reference;  /* replaced by the scenario's qs_reference in round 2 */
    qs_sinusoids disturbance;    /* the disturbances, read only by feed-forward and literal modes */
} qs_controller_params;

/* The controller's memory between ticks (the NTSMC command filter). */
typedef struct {
    int initialised;
    qs_real theta_filter[2];   /* filtered pitch command and its rate */
    qs_real phi_filter[2];     /* filtered roll command and its rate */
    qs_real filter_decay;      /* exp(-omega dt) of the command filter, for: */
    qs_real filter_omega;      /*   this omega (rad/s) */
    qs_real filter_dt;         /*   and this dt (s) */
} qs_controller_memory;

/* The sampled-data simulation. */
typedef struct {
    qs_real state0[12];        /* initial state, state order */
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

/* What the controller measures: truth + bias + N(0, std^2), per state component (state order). */
typedef struct {
    qs_real std[12];
    qs_real bias[12];
} qs_noise_params;

typedef struct {
    qs_plant_params plant;          /* the true plant */
    qs_sinusoids disturbance;       /* the true disturbances */
    qs_wind_config wind;
    qs_noise_params noise;
    uint64_t seed;                  /* the run's seed: turbulence and noise streams derive from it */
    qs_controller_params controller;
    qs_sim_config sim;
} qs_scenario;

/* Streaming metrics of one regulated axis; error e = value - reference. */
typedef struct {
    qs_real reference;       /* set-point */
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

typedef struct {
    qs_axis_metrics x, y, z, psi;
    qs_control_metrics u, tau_theta, tau_phi, tau_psi;
} qs_run_metrics;

typedef struct {
    qs_axis_result x, y, z, psi;
    qs_control_result u, tau_theta, tau_phi, tau_psi;
} qs_run_metrics_result;

/* One recorded sample: t, state, input, diagnostics, wind (QS_NRECORD reals). */
typedef struct {
    qs_real t;
    qs_real state[12];
    qs_real input[4];
    qs_real diag[12];
    qs_real wind[3];    /* world wind velocity W = mean + turbulence + gust at t, m/s */
} qs_record;

typedef struct {
    int status;                  /* enum qs_status */
    qs_real fail_time;           /* s, when status is a domain error */
    qs_real fail_state[12];      /* the state that left the domain */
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
void qs_sinusoids_eval(const qs_sinusoids *d, qs_real t, int derivative, qs_real out[6]);

/* --- altitude and yaw, eqs. (2)-(4), (20) --- */
void qs_altitude_law(const qs_altitude_params *a, qs_real z_d, qs_real z, qs_real z_dot,
                     qs_real r_derivatives[3]);
qs_real qs_thrust(const qs_plant_params *plant, qs_real r, qs_real theta, qs_real phi);
qs_real qs_yaw_torque(const qs_yaw_params *y, qs_real psi_d, qs_real psi, qs_real psi_dot,
                      qs_real *surface);

/* --- horizontal channels --- */
qs_real qs_ftsmc_reaching_law(const qs_ftsmc_channel *c, qs_real s, qs_real k4_argument);
qs_real qs_ntsmc_virtual_input(const qs_ntsmc_loop *loop, qs_real e, qs_real e_dot,
                               qs_real l_g, qs_real boundary_layer, qs_real *surface);

void qs_ftsmc_error_derivatives(const qs_controller_params *params, qs_real t,
                                const qs_real measurement[12], qs_real torque, int axis,
                                qs_real out[3]);

/* --- the controller interface: update(params, memory, t, measurement) -> input;
 *     diag may be NULL (no diagnostics) --- */
void qs_controller_reset(qs_controller_memory *memory);
int qs_controller_update(const qs_controller_params *params, qs_controller_memory *memory,
                         qs_real t, qs_real dt, const qs_real measurement[12],
                         qs_real input[4], qs_real diag[12]);

/* --- streaming metrics --- */
void qs_axis_metrics_init(qs_axis_metrics *m, qs_real reference, qs_real initial_value);
void qs_axis_metrics_update(qs_axis_metrics *m, qs_real t, qs_real value);
void qs_axis_metrics_finish(const qs_axis_metrics *m, qs_axis_result *out);
void qs_control_metrics_init(qs_control_metrics *m, qs_real offset);
void qs_control_metrics_update(qs_control_metrics *m, qs_real t, qs_real value);
void qs_control_metrics_finish(const qs_control_metrics *m, qs_control_result *out);

/* --- wind and measurement noise --- */
enum qs_noise_stream { QS_STREAM_NOISE = 16 };   /* streams 16..27: one per state component */
void qs_wind_heading_to_world(qs_real heading, const qs_real turbulence_uvw[3], qs_real world[3]);
void qs_dryden_generate(qs_dryden_state *st, const qs_dryden_params *p, qs_real airspeed,
                        qs_real dt, size_t n, qs_real *out);

/* --- the sampled-data loop --- */
size_t qs_record_count(const qs_sim_config *sim, size_t record_every);
int qs_simulate(const qs_scenario *scenario, qs_record *records, size_t capacity,
                size_t record_every, qs_run_summary *summary);

/* --- batches: N runs on a pool of threads (batch.c) --- */
int qs_batch_run(const qs_scenario *scenarios, size_t n, int threads, qs_record *records,
                 size_t records_per_run, size_t record_every, qs_run_summary *summaries);

/* CFFI-END */

#ifdef __cplusplus
}
#endif

#endif /* QUADSMC_H */
