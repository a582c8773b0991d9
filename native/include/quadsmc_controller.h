/* quadsmc_controller.h - the controllers of the flight code behind one interface: the paper's laws
 * (altitude and yaw, eqs. 2-4; the FTSMC, eqs. 7-42; the NTSMC cascade, eqs. 43-56) and the SE(3)
 * controller (quadsmc_flight.h), their parameters and memory, the controller's model of the
 * disturbances, and the conversion of a command into what a plant takes.
 *
 * Flight code: this header with quadsmc_flight.h, quadsmc_reference.h and quadsmc_config.h is all
 * a flight computer needs (docs/embedded.md); nothing here declares the simulation (plants, wind,
 * RNG, the loop, metrics, batches: quadsmc.h, which includes this header).
 *
 * Conventions (docs/conventions.md): SI units, radians. State order
 *   x, y, z, theta, phi, psi, x_dot, y_dot, z_dot, theta_dot, phi_dot, psi_dot
 * (theta pitch, phi roll, psi yaw); input order u, tau_theta, tau_phi, tau_psi; channel order for
 * disturbances x, y, z, theta, phi, psi. Errors are value minus reference.
 *
 * Same rules as quadsmc.h: no heap, no global state, no I/O, reentrant, qs_real throughout. The
 * declarations between CFFI-BEGIN and CFFI-END are read verbatim by the Python bridge. */
#ifndef QUADSMC_CONTROLLER_H
#define QUADSMC_CONTROLLER_H

#include "quadsmc_flight.h"

#ifdef __cplusplus
extern "C" {
#endif

/* CFFI-BEGIN */

enum qs_sizes {
    QS_NSTATE = 12,        /* plant state length */
    QS_NINPUT = 4,         /* u, tau_theta, tau_phi, tau_psi */
    QS_NCHANNEL = 6,       /* disturbance channels x, y, z, theta, phi, psi */
    QS_NDIAG = 12          /* controller diagnostics recorded per step (qs_diag_index) */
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

enum qs_controller_kind { QS_CONTROLLER_FTSMC = 0, QS_CONTROLLER_NTSMC = 1, QS_CONTROLLER_SE3 = 2,
                         QS_CONTROLLER_PID = 3,
                         QS_CONTROLLER_STA = 4 };

/* How a controller treats the disturbances Gamma of eq. (1). */
enum qs_disturbance_model {
    QS_DISTURBANCE_UNKNOWN = 0,      /* robust: nothing of Gamma is used (default) */
    QS_DISTURBANCE_FEEDFORWARD = 1,  /* exact cancellation of the known sinusoids (an option) */
    QS_DISTURBANCE_PRINTED = 2       /* FTSMC only: Gamma placed as printed in eqs. (17)-(19), (28) */
};

/* The frame the paper's horizontal channels are designed in (docs/paper-notes.md, "Paths"). */
enum qs_horizontal_frame {
    QS_FRAME_WORLD = 0,   /* world x, y: the paper's plant, whose translational equations ignore yaw */
    QS_FRAME_YAW = 1      /* world vectors rotated by -psi: the rigid body, whose thrust tilts in the
                             yaw-aligned frame */
};

/* The acceleration from which the FTSMC builds its error E (eq. 17). */
enum qs_ftsmc_acceleration {
    QS_ACCELERATION_NOMINAL = 0,   /* the model's (g + r) tan(angle), as printed */
    QS_ACCELERATION_MEASURED = 1,  /* the accelerometer's specific force in the world, R f - g e_z */
    QS_ACCELERATION_OBSERVER = 2   /* the nominal one plus an extended state observer's estimate of
                                      the lumped translational disturbance (and its rate in E_dot) */
};

/* What the NTSMC l_g stands for (Table 1 lists "l_gy = sin 45t", the disturbance itself). */
enum qs_ntsmc_lg_mode {
    QS_LG_BOUND = 0,        /* Feng et al.: a positive constant bound on the disturbance (default) */
    QS_LG_DISTURBANCE = 1   /* literal Table 1: l_g(t) is the channel's disturbance at time t */
};

/* What a controller update returns. The simulation's outcomes (quadsmc.h, enum qs_sim_status)
 * continue this numbering, so that one status code never means two things. */
enum qs_status {
    QS_OK = 0,
    QS_DOMAIN_TILT = 1,       /* |theta| or |phi| reached pi/2 */
    QS_DOMAIN_THRUST = 2,     /* g + r reached 0: eq. (2) cannot hold the altitude law */
    QS_ERROR_CONFIG = 11      /* the configuration is invalid (an unknown controller kind) */
};

/* Gamma_i(t) = amplitude_i sin(omega_i t + phase_i), channels x, y, z (m/s^2) and theta, phi, psi
 * (rad/s^2). Table 1 prints units rad/s; they enter eq. (1) as accelerations. */
typedef struct {
    qs_real amplitude[6];   /* m/s^2 or rad/s^2 */
    qs_real omega[6];       /* rad/s */
    qs_real phase[6];       /* rad */
} qs_sinusoids;

/* Altitude law, eq. (3) for a reference: r = z_d_ddot - k_z1 (z_dot - z_d_dot) - k_z2 (z - z_d). */
typedef struct {
    qs_real k_z1;   /* 1/s */
    qs_real k_z2;   /* 1/s^2 */
} qs_altitude_params;

/* Yaw law, eq. (4) for a reference, on s = e_psi_dot + beta_psi e_psi, e_psi = psi - psi_d
 * wrapped to (-pi, pi]. */
typedef struct {
    qs_real k_psi;      /* switching gain, rad/s^2; must dominate |Gamma_psi| */
    qs_real beta_psi;   /* surface slope, 1/s (not in Table 1) */
    int literal;        /* 1: tau_psi = psi_d_ddot + e_psi_dot - k_psi sw(s) (printed: +psi_dot);
                           0: psi_d_ddot - beta_psi e_psi_dot - k_psi sw(s) */
    qs_switch_params switching;   /* sw: sgn as printed, or a boundary layer (rad/s) */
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
    qs_switch_params switching;   /* the k_1 term: sgn(s) as printed, sat or tanh (m/s^3) */
} qs_ftsmc_channel;

typedef struct {
    qs_ftsmc_channel x;
    qs_ftsmc_channel y;
    int k4_on_position;      /* 1: reaching law ends in -k4 y (printed eq. 26/41); 0: -k4 s */
    int disturbance_model;   /* enum qs_disturbance_model */
    int pitch_printed_form;  /* 1: eq. (42) as printed: cos^2(phi) and -e_dot_x; 0: cos^2(theta), -beta e_dot */
    int x_sign_printed;      /* 1: design on x_ddot = +(g+r) tan(theta) of eq. (5a); 0: the minus of eq. (1) */
    int frame;               /* enum qs_horizontal_frame */
    int acceleration;        /* enum qs_ftsmc_acceleration */
    qs_real observer_bandwidth;  /* rad/s: w of the observer, error dynamics (s + w)^3 */
} qs_ftsmc_params;

/* One NTSMC loop after Feng, Yu and Man (2002), eqs. (44)-(46). */
typedef struct {
    qs_real p;      /* numerator of the power p/q (Feng: odd, 1 < p/q < 2) */
    qs_real q;      /* denominator */
    qs_real beta;   /* surface gain of eq. (44), s = e + sig^(p/q)(e_dot) / beta */
    qs_real eta;    /* reaching margin, > 0 */
    qs_real l_g;    /* disturbance bound (QS_LG_BOUND) */
    qs_switch_params switching;   /* the (l_g + eta) term: sgn(s) as printed, sat or tanh (units of s) */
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
    int frame;                     /* enum qs_horizontal_frame */
} qs_ntsmc_params;

/* Everything a controller may know (the setpoint comes with each update). */
typedef struct {
    int kind;                    /* enum qs_controller_kind */
    qs_vehicle_model model;      /* the controller's model of the vehicle: m, g, J */
    qs_altitude_params altitude;
    qs_yaw_params yaw;
    qs_ftsmc_params ftsmc;
    qs_ntsmc_params ntsmc;
    qs_se3_params se3;
    qs_pid_params pid;
    qs_sta_params sta;
    qs_mixer mixer;              /* command -> rotor speeds, for the rigid body */
    qs_sinusoids disturbance;    /* the disturbances, read only by feed-forward and literal modes */
    int wants_specific_force;    /* 1: the measurement must carry the accelerometer's reading */
} qs_controller_params;

/* The controller's memory between ticks (the NTSMC command filter, the FTSMC's observer, the
 * PID's and the super-twisting integrators). */
typedef struct {
    int initialised;
    qs_real theta_filter[2];   /* filtered pitch command and its rate */
    qs_real phi_filter[2];     /* filtered roll command and its rate */
    qs_real filter_decay;      /* exp(-omega dt) of the command filter, for: */
    qs_real filter_omega;      /*   this omega (rad/s) */
    qs_real filter_dt;         /*   and this dt (s) */
    qs_pid_memory pid;
    qs_real sta_position[3];   /* super-twisting integrators v of the position loop, m/s^2 */
    qs_real sta_attitude[3];   /*   and of the attitude loop, rad/s^2 */
    qs_real observer[3][3];    /* FTSMC observer, world x, y and z: estimates of the velocity, the
                                  disturbance and its rate */
    qs_real observer_step[15]; /* its exact discretisation over dt (qs_ftsmc_observer_coefficients) */
    qs_real observer_omega;    /*   for this bandwidth (rad/s) */
    qs_real observer_dt;       /*   and this dt (s) */
} qs_controller_memory;

/* --- the Table 1 disturbances as a controller that knows them evaluates them (sinusoids.c) --- */
void qs_sinusoids_eval(const qs_sinusoids *d, qs_real t, int derivative, qs_real out[6]);
/* The same at the time t = t_whole + t_fraction given in two parts (see qs_reference_eval_split):
 * the phase omega t is reduced to whole turns before the sine, so that it keeps the precision of
 * qs_real however long the flight. qs_sinusoids_eval(d, t, k, out) is
 * qs_sinusoids_eval_split(d, t, 0, k, out). */
void qs_sinusoids_eval_split(const qs_sinusoids *d, qs_real t_whole, qs_real t_fraction,
                             int derivative, qs_real out[6]);

/* --- altitude and yaw, eqs. (2)-(4), (20), for a reference's setpoint --- */
void qs_altitude_law(const qs_altitude_params *a, const qs_setpoint *setpoint, qs_real z,
                     qs_real z_dot, qs_real r_derivatives[3]);
qs_real qs_thrust(const qs_vehicle_model *model, qs_real r, qs_real theta, qs_real phi);
qs_real qs_yaw_torque(const qs_yaw_params *y, const qs_setpoint *setpoint, qs_real psi,
                      qs_real psi_dot, qs_real *surface);

/* --- horizontal channels --- */
qs_real qs_ftsmc_reaching_law(const qs_ftsmc_channel *c, qs_real s, qs_real k4_argument);
qs_real qs_ntsmc_virtual_input(const qs_ntsmc_loop *loop, qs_real e, qs_real e_dot,
                               qs_real l_g, qs_real *surface);

/* E, E_dot and E_ddot of the FTSMC channel axis (QS_X or QS_Y) at a measurement under the
 * applied torque (tau_theta or tau_phi), as the controller computes them with the nominal
 * acceleration (or the measured one, from measurement->specific_force), for tests. */
void qs_ftsmc_error_derivatives(const qs_controller_params *params, qs_real t,
                                const qs_measurement *measurement, const qs_setpoint *setpoint,
                                qs_real torque, int axis, qs_real out[3]);
/* The FTSMC's extended state observer of one horizontal channel (ftsmc.c): for v_dot = a + d
 * with a ramp disturbance model (d_dot = delta, delta_dot = 0) and the measured velocity v,
 *   v_hat_dot = a + d_hat + 3 w (v - v_hat),  d_hat_dot = delta_hat + 3 w^2 (v - v_hat),
 *   delta_hat_dot = w^3 (v - v_hat)                      (error dynamics (s + w)^3),
 * discretised exactly over dt with a and v held: the 15 coefficients of one step (Phi, 3 x 3
 * row-major, then the columns of a and of v). */
void qs_ftsmc_observer_coefficients(qs_real omega, qs_real dt, qs_real coefficients[15]);
/* One step of it: state (v_hat, d_hat, delta_hat) from t to t + dt under the nominal
 * acceleration a and the measured velocity v held over the step. */
void qs_ftsmc_observer_update(const qs_real coefficients[15], qs_real state[3],
                              qs_real acceleration, qs_real velocity);

/* --- the controller interface (controller.c): update(params, memory, t, dt, measurement,
 *     setpoint) -> command; diag may be NULL (no diagnostics). Returns QS_OK or a domain
 *     status (QS_DOMAIN_THRUST, QS_DOMAIN_TILT) --- */
void qs_controller_reset(qs_controller_memory *memory);
/* After a reset, the constants that depend only on the parameters and the control period dt (the
 * NTSMC command filter's decay, the FTSMC observer's discretisation), which the first update
 * computes otherwise: a flight computer calls it at start so that every tick costs the same. */
void qs_controller_prepare(const qs_controller_params *params, qs_controller_memory *memory,
                           qs_real dt);
int qs_controller_update(const qs_controller_params *params, qs_controller_memory *memory,
                         qs_real t, qs_real dt, const qs_measurement *measurement,
                         const qs_setpoint *setpoint, qs_command *command, qs_real diag[12]);
/* The same with the time in two parts, t = t_whole + t_fraction (a whole number of seconds and the
 * rest: a flight computer's tick counter divided exactly), for flights longer than qs_real can
 * time: in float, t = 10,000 s alone is known to 0.5 ms. qs_controller_update(p, mem, t, ...) is
 * qs_controller_update_split(p, mem, t, 0, ...). */
int qs_controller_update_split(const qs_controller_params *params, qs_controller_memory *memory,
                               qs_real t_whole, qs_real t_fraction, qs_real dt,
                               const qs_measurement *measurement, const qs_setpoint *setpoint,
                               qs_command *command, qs_real diag[12]);
/* Whether a controller reads the rotation and body rates of the measurement (the paper's laws
 * read only positions, velocities and Euler angles and rates). */
int qs_controller_reads_rotation(int kind);
/* The command as rotor-speed commands through the mixer (for the rigid body): a command of
 * Euler-angle accelerations becomes a moment with the controller's model of J. moment gets the
 * body moment commanded. Returns 1 when the mixer saturated, else 0. */
int qs_command_to_rotor_speeds(const qs_controller_params *params, const qs_measurement *m,
                               const qs_command *command, qs_real moment[3],
                               qs_real speed_command[8]);
/* The command as the paper's plant inputs u, tau_theta, tau_phi, tau_psi (a moment command
 * becomes Euler-angle accelerations through the model's J). */
void qs_command_to_paper_input(const qs_controller_params *params, const qs_measurement *m,
                               const qs_command *command, qs_real input[4]);

/* CFFI-END */

#ifdef __cplusplus
}
#endif

#endif /* QUADSMC_CONTROLLER_H */
