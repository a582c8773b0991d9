/* flight_internal.h - what the flight code (controllers, references, mixer) shares between its files;
 * not part of the public API. Nothing here depends on the simulation code. */
#ifndef QUADSMC_FLIGHT_INTERNAL_H
#define QUADSMC_FLIGHT_INTERNAL_H

#include "../internal.h"
#include "../lanes/euler_lane.h"

/* The diagnostics of a controller on a desired rotation R_des (pid, sta): the desired pitch and
 * roll as the paper's angles, every other entry zero for the caller to fill. */
static inline void qs_diag_desired_attitude(const qs_real R_des[9], qs_real diag[12])
{
    qs_real euler_des[3];
    int i;
    for (i = 0; i < 12; ++i)
        diag[i] = 0;
    qs_euler_from_rotation(R_des, euler_des);
    diag[QS_DIAG_THETA_D] = euler_des[0];
    diag[QS_DIAG_PHI_D] = euler_des[1];
}

/* eq. (2) from the cosines of the attitude: u = m (g + r) / (cos(theta) cos(phi)). */
static inline qs_real qs_thrust_from_cosines(const qs_vehicle_model *model, qs_real r,
                                             qs_real cos_theta, qs_real cos_phi)
{
    return model->mass * (model->g + r) / (cos_theta * cos_phi);
}

/* What one FTSMC channel computes at a tick (lanes/paper_laws_lane.h). */
typedef struct {
    qs_real torque;
    qs_real surface;      /* s */
    qs_real error;        /* E */
    qs_real error_dot;    /* E_dot */
    qs_real error_ddot_free;  /* E_ddot less its torque term: E_ddot = b tau + this */
    qs_real torque_gain;  /* b */
    qs_real angle_d;      /* desired angle of eq. (16) */
    qs_real nominal_acceleration;  /* the model's y_ddot (with the known Gamma where it is used):
                                      the observer's input */
} qs_ftsmc_outputs;


/* Euler's equation for the moment that gives the body the angular acceleration w_dot at the rate
 * w: M = J w_dot + w x J w (the controllers' last step to a moment command): lanes/euler_lane.h
 * at one lane (the flight code is compiled at one lane alone; the lane kernels call the lane
 * form). */
#if QS_W == 1
static inline void qs_euler_moment(const qs_real inertia[9], const qs_real w[3],
                                   const qs_real w_dot[3], qs_real moment[3])
{
    qs_lane_euler_moment(inertia, w, w_dot, moment);
}
#endif

/* The switching term of a sliding-mode law under its chattering remedy: sgn(s), sat(s / phi) or
 * tanh(s / phi) (quadsmc_flight.h). */
static inline qs_real qs_switch(const qs_switch_params *p, qs_real s)
{
    switch (p->kind) {
    case QS_SWITCH_SAT:
        return qs_sat(s / p->width);
    case QS_SWITCH_TANH:
        return QS_TANH(s / p->width);
    default:
        return qs_sgn(s);
    }
}

/* The geometric attitude (geometric.c), shared by SE(3) and the super-twisting controller:
 * R_des (row-major, columns b1_des, b2_des, b3_des) that points b3 along force and heads along
 * yaw (force = 0: the current b3 of R), and e_R = 1/2 (P - P^T)^vee with P = R_des^T R (also
 * returned). */
void qs_desired_rotation(const qs_real force[3], qs_real yaw, const qs_real R[9],
                         qs_real R_des[9]);
void qs_attitude_error(const qs_real R_des[9], const qs_real R[9], qs_real e_R[3], qs_real P[9]);

/* One channel's Table 1 disturbance and its derivatives (sinusoids.c): orders 0 .. n_orders - 1
 * (1 to 3) of Gamma_i at t = t_whole + t_fraction. */
void qs_sinusoid_channel(const qs_sinusoids *d, int i, qs_real t_whole, qs_real t_fraction,
                         int n_orders, qs_real out[3]);

/* The update of each controller kind, all with the signature of qs_controller_update_split
 * (controller.c dispatches on params->kind): the paper's FTSMC and NTSMC (paper_laws.c). */
int qs_ftsmc_update(const qs_controller_params *params, qs_controller_memory *memory,
                    qs_real t_whole, qs_real t_fraction, qs_real dt, const qs_measurement *m,
                    const qs_setpoint *sp, qs_command *command, qs_real diag[12]);
int qs_ntsmc_update(const qs_controller_params *params, qs_controller_memory *memory,
                    qs_real t_whole, qs_real t_fraction, qs_real dt, const qs_measurement *m,
                    const qs_setpoint *sp, qs_command *command, qs_real diag[12]);

/* The mixer's QS_SATURATION_PRIORITIZED past its step 1 (mixer.c), for one flight whose
 * f = rpt + yaw does not fit [f_min, f_max]: the parts of f over its n rotors as step 1 computed
 * them (a the thrust column of A^+, base = a T, rp the roll-pitch thrusts, rpt = base + rp, yaw),
 * steps 2 and 3 give f (rpt is overwritten). Returns 1 when anything was given up. The allocation
 * around it is lanes/mixer_lane.h (qs_mixer_allocate at one lane). */
int qs_mixer_desaturate(int n, qs_real f_min, qs_real f_max, const qs_real a[8],
                        const qs_real base[8], const qs_real rp[8], qs_real rpt[8],
                        const qs_real yaw[8], qs_real f[8]);

/* The PX4 cascade (pid.c): position, velocity and thrust vector, then pid_attitude.c; first = 1
 * on the first tick after a reset (the derivative filters start from the measurement). */
void qs_pid_reset(qs_pid_memory *memory);
void qs_pid_update(const qs_pid_params *p, const qs_vehicle_model *model, const qs_mixer *mixer,
                   qs_pid_memory *memory, int first, qs_real dt, const qs_measurement *m,
                   const qs_setpoint *sp, qs_command *out, qs_real diag[12]);
/* pid_attitude.c: the desired attitude of a thrust direction and yaw (PX4's bodyzToAttitude),
 * the body-rate setpoint of the reduced-attitude P law, and the body-rate PID with its moment.
 * All of them lanes/pid_lane.h at one lane (with the low pass and the filtered derivative). */
void qs_pid_attitude_setpoint(const qs_real b3[3], qs_real yaw, qs_real R_d[9]);
void qs_pid_rate_setpoint(const qs_pid_params *p, const qs_real R[9], const qs_real R_d[9],
                          qs_real yaw_rate, qs_real rate_sp[3]);
void qs_pid_rate_control(const qs_pid_params *p, const qs_vehicle_model *model,
                         qs_pid_memory *memory, int first, qs_real dt, const qs_real rate_sp[3],
                         const qs_real w[3], qs_real moment[3]);

#endif /* QUADSMC_FLIGHT_INTERNAL_H */
