/* sim_internal.h - what the simulation code (plants, wind, loop, batch, metrics) shares between its
 * files; not part of the public API. */
#ifndef QUADSMC_SIM_INTERNAL_H
#define QUADSMC_SIM_INTERNAL_H

#include "quadsmc.h"
#include "../internal.h"

/* The sinusoids over the RK4 steps of a run, without a sin/cos per channel and step: sin and cos
 * of omega t + phase are carried from step to step by the rotation of angle omega h (angle
 * addition), and evaluated afresh every QS_SINUSOID_RESYNC steps so rounding cannot build up. */
enum { QS_SINUSOID_RESYNC = 1024 };

typedef struct {
    qs_real sin_half[6], cos_half[6];   /* of omega h / 2 */
    qs_real sin_full[6], cos_full[6];   /* of omega h */
    qs_real sin_now[6], cos_now[6];     /* of omega t + phase at the current step */
    qs_real h;
    long step;
} qs_sinusoid_stepper;

void qs_sinusoid_stepper_init(qs_sinusoid_stepper *st, const qs_sinusoids *d, qs_real h);
void qs_sinusoids_rk4(qs_sinusoid_stepper *st, const qs_sinusoids *d,
                      qs_real at_t[6], qs_real at_half[6], qs_real at_full[6]);

/* The standard normal pair of four random words (rng.c's Box-Muller: qs_rng_normal's first
 * variate and its spare when they are the stream's next four). */
void qs_rng_normal_pair(uint32_t w0, uint32_t w1, uint32_t w2, uint32_t w3, double *first,
                        double *second);
#define QS_RNG_TWO_PI 6.283185307179586476925286766559   /* its 2 pi */
#define QS_RNG_TWO_POW_M52 (1.0 / 4503599627370496.0)     /* its uniforms' spacing */

/* dryden.c's output weights of the double-pole states z1, z2 (1/2, sqrt(3)/2), and its cached
 * u, v, w coefficients for airspeed V (after the v_min floor) and step dt, computed when they are
 * not the cached ones: what qs_dryden_step uses without gust rates (the kernel's lanes). */
qs_real qs_dryden_v_min(const qs_dryden_params *p);   /* the floor qs_dryden_airspeed applies */
#define QS_DRYDEN_C1 QS_R(0.5)
#define QS_DRYDEN_C2 QS_R(0.86602540378443864676372317075294)
const qs_dryden_coeffs *qs_dryden_coeffs_at(qs_dryden_state *st, const qs_dryden_params *p,
                                            qs_real V, qs_real dt);

/* The wind of one run (wind.c). */
typedef struct {
    qs_dryden_state dryden;
    qs_real mean[3];         /* world-frame mean wind, m/s */
    qs_real heading_cos, heading_sin;  /* of the mean wind heading */
    qs_real turbulence[3];   /* world-frame turbulence over the current plant step, m/s */
    qs_real airspeed_used;   /* m/s, airspeed of the current filter coefficients */
    int active;              /* 0 when there is no wind at all (mean, turbulence and gust off) */
} qs_wind_state;

qs_real qs_wind_airspeed(const qs_wind_config *w, const qs_real mean[3], const qs_real velocity[3]);
void qs_wind_init(qs_wind_state *ws, const qs_wind_config *w, uint64_t seed,
                  const qs_real velocity[3]);
void qs_wind_step(qs_wind_state *ws, const qs_wind_config *w, const qs_real velocity[3], qs_real dt);
void qs_wind_eval(const qs_wind_state *ws, const qs_wind_config *w, qs_real t, qs_real wind[3]);

/* The plant interface (plant.c): the state of either plant in one array of
 * qs_plant_state_size reals, and the plant input in one array of 8 (the paper's u, tau_theta,
 * tau_phi, tau_psi, or the rigid body's rotor-speed commands). */
enum { QS_PLANT_MAX_STATE = QS_RB_MAX_STATE };

int qs_plant_valid(const qs_scenario *sc);

static inline int qs_plant_state_size(const qs_scenario *sc)
{
    return sc->plant_model == QS_PLANT_RIGID_BODY ? QS_RB_ROTOR + sc->vehicle.rotors.n_rotors
                                                  : QS_NSTATE;
}

void qs_plant_initial_state(const qs_scenario *sc, qs_real *x);
int qs_plant_after_step(const qs_scenario *sc, qs_real *x);
/* The rigid body's domain: every state finite, rotor speeds within their limits (they cannot
 * leave them under the clipped first-order lag, so leaving them means the integration failed),
 * and RotorPy's out-of-control limits |v| <= 100 m/s, |w| <= 100 rad/s (rigid_body.c: the lane
 * check of lanes/rigid_body_lane.h at one lane). */
int qs_rigid_body_status(const qs_rigid_body_params *p, const qs_real *x);

/* The domain of the model (plant.c): every state finite; the paper's plant |theta|, |phi| < pi/2;
 * the rigid body's limits above. */
int qs_plant_status(const qs_scenario *sc, const qs_real *x);

const qs_real *qs_plant_paper_state(const qs_scenario *sc, const qs_real *x, qs_real buffer[12]);
const qs_real *qs_plant_velocity(const qs_scenario *sc, const qs_real *x);
void qs_plant_measure(const qs_scenario *sc, const qs_real *x, int with_rotation,
                      qs_measurement *out);
void qs_plant_specific_force(const qs_scenario *sc, const qs_real *x, const qs_real input[8],
                             const qs_real gamma[6], const qs_real wind[3], qs_real f[3]);

/* The sensor model (sensor.c): truth + bias + N(0, std^2), one random stream per component. */
typedef struct {
    qs_rng rng[15];   /* the 12 state components, then the accelerometer's three axes */
    int any;          /* 0 when every std and bias is zero (the truth is used as it is) */
} qs_sensor_state;

void qs_sensor_init(qs_sensor_state *s, const qs_noise_params *p, uint64_t seed);
void qs_sensor_measure(qs_sensor_state *s, const qs_noise_params *p, int plant_model,
                       int with_rotation, const qs_measurement *truth, qs_measurement *out);

/* What the loop holds between control ticks besides the plant input. */
typedef struct {
    qs_real input[4];      /* the command in the paper's units (recorded, metrics) */
    qs_real moment[3];     /* rigid body: the body moment commanded */
    qs_real diag[12];
    int saturated;
} qs_held_command;

/* The loop's pieces (sim.c), shared with the lane kernels (lanes/fly_lanes.h), which fly each
 * flight through the same functions where they do not run a step over lanes. */
long qs_sim_control_ticks(const qs_sim_config *sim);
int qs_sim_config_valid(const qs_sim_config *sim);
size_t qs_sim_wind_every(const qs_scenario *sc, qs_real h);
void qs_sim_metrics_init(qs_run_metrics *m, const qs_scenario *sc, const qs_setpoint *sp);
void qs_sim_metrics_update(qs_run_metrics *m, qs_real t, const qs_real x[12],
                           const qs_setpoint *sp, const qs_real in[4]);
void qs_sim_metrics_finish(const qs_run_metrics *m, qs_run_metrics_result *out);
void qs_sim_write_record(qs_record *rec, const qs_scenario *sc, qs_real t, const qs_real *x,
                         const qs_real paper[12], const qs_held_command *held,
                         const qs_setpoint *sp, const qs_real wind[3]);
int qs_sim_records_until_tick(const qs_record *records, size_t record_every, size_t i,
                              size_t substeps);
void qs_sim_step_winds(const qs_wind_state *ws, const qs_wind_config *w, qs_real t, qs_real h,
                       qs_real wind[3][3]);
void qs_sim_summary_start(qs_run_summary *summary);
void qs_sim_flight_start(const qs_scenario *sc, const qs_real *x, qs_held_command *held,
                         qs_real plant_input[8]);
void qs_sim_summary_exit(qs_run_summary *summary, const qs_scenario *sc, qs_real t,
                         const qs_real *x, const qs_real paper[12]);
const qs_measurement *qs_sim_measure(const qs_scenario *sc, qs_sensor_state *sensor, qs_real t,
                                     const qs_real *x, const qs_real plant_input[8],
                                     const qs_wind_state *wind, qs_measurement *truth,
                                     qs_measurement *noisy);
const qs_measurement *qs_sim_sense(const qs_scenario *sc, qs_sensor_state *sensor, qs_real t,
                                   const qs_real *x, const qs_real plant_input[8],
                                   const qs_wind_state *wind, qs_measurement *truth,
                                   qs_measurement *noisy);
int qs_sim_control_tick(const qs_scenario *sc, qs_controller_memory *memory,
                        qs_sensor_state *sensor, qs_real t, qs_real dt, const qs_real *x,
                        const qs_setpoint *sp, const qs_wind_state *wind, int want_diag,
                        qs_real plant_input[8], qs_held_command *held, qs_tick_record *tick);
int qs_sim_control_tick_seen(const qs_scenario *sc, qs_controller_memory *memory, qs_real t,
                             qs_real dt, const qs_measurement *seen, const qs_setpoint *sp,
                             int want_diag, qs_real plant_input[8], qs_held_command *held,
                             qs_tick_record *tick);

#endif /* QUADSMC_SIM_INTERNAL_H */
