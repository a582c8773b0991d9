/* paper_laws.c - the paper's controllers for a reference: altitude (eqs. 2-3), yaw (eq. 4) and a
 * horizontal law, the FTSMC (eqs. 7-42: qs_ftsmc_update) or the NTSMC cascade (eqs. 47-56:
 * qs_ntsmc_update), from one measurement and setpoint to a command of thrust and Euler-angle
 * accelerations (docs/paper-notes.md). */
#include <string.h>
#include "flight_internal.h"

/* What both horizontal channels share at one tick. The channels are designed in a frame: the
 * world's (the paper's plant, whose translational equations ignore yaw) or the yaw-aligned one
 * (world vectors rotated by -psi: on the rigid body the thrust tilts there exactly as eq. (1)
 * says). Index 0 is x, 1 is y of that frame. */
typedef struct {
    const qs_controller_params *p;
    const qs_measurement *m;
    const qs_setpoint *sp;
    qs_real trig[4];              /* sin, cos of the measured theta and phi */
    qs_real r[3];                 /* r, r_dot, r_ddot (eqs. 3, 20) */
    int rotated;                  /* 1: the yaw-aligned frame */
    qs_real cos_psi, sin_psi;     /* of the frame's yaw (rotated only) */
    qs_real position[2];          /* measured position */
    qs_real error[2];             /* eps = p - p_d */
    qs_real velocity_error[2];    /* eps_dot = v - v_d */
    qs_real reference[3][2];      /* the reference's acceleration, jerk and snap */
    qs_real gamma[3][6];          /* known disturbances, 2 derivatives (x, y in the frame; theta
                                     and phi without derivatives) */
    qs_real lg_gamma[6];          /* NTSMC, l_g = Gamma(t): the disturbances in the world */
    qs_real measured[3];          /* FTSMC, measured acceleration R f - g e_z (x, y in the frame) */
    qs_real estimate[3];          /* FTSMC, observer: d_hat (x, y in the frame) */
    qs_real estimate_rate[3];     /*   and its estimate of the disturbance's rate */
} paper_tick;

/* A world vector's horizontal part in the design frame: Rz(-psi) (w_x, w_y). */
static void to_frame(const paper_tick *k, qs_real wx, qs_real wy, qs_real out[2])
{
    if (!k->rotated) {
        out[0] = wx;
        out[1] = wy;
        return;
    }
    out[0] = k->cos_psi * wx + k->sin_psi * wy;
    out[1] = -k->sin_psi * wx + k->cos_psi * wy;
}

/* A design-frame vector in the world: Rz(psi) (f_x, f_y). */
static void to_world(const paper_tick *k, const qs_real f[2], qs_real out[2])
{
    if (!k->rotated) {
        out[0] = f[0];
        out[1] = f[1];
        return;
    }
    out[0] = k->cos_psi * f[0] - k->sin_psi * f[1];
    out[1] = k->sin_psi * f[0] + k->cos_psi * f[1];
}

/* The known disturbances at t = t_whole + t_fraction in the design frame: Gamma and its first
 * n_orders - 1 derivatives on x and y, Gamma on theta and phi (what the laws read; the rest 0),
 * each channel's sine and cosine taken once (sinusoids.c). */
static void known_disturbances(paper_tick *k, qs_real t_whole, qs_real t_fraction, int n_orders)
{
    static const int angles[2] = {QS_THETA, QS_PHI};
    qs_real value[3], horizontal[2];
    int i, order;
    for (order = 0; order < 3; ++order)
        memset(k->gamma[order], 0, sizeof k->gamma[order]);
    if (n_orders == 0)
        return;
    for (i = 0; i < 2; ++i) {
        qs_sinusoid_channel(&k->p->disturbance, i, t_whole, t_fraction, n_orders, value);
        for (order = 0; order < n_orders; ++order)
            k->gamma[order][i] = value[order];
        qs_sinusoid_channel(&k->p->disturbance, angles[i], t_whole, t_fraction, 1, value);
        k->gamma[0][angles[i]] = value[0];
    }
    for (order = 0; order < n_orders; ++order) {
        to_frame(k, k->gamma[order][0], k->gamma[order][1], horizontal);
        k->gamma[order][0] = horizontal[0];
        k->gamma[order][1] = horizontal[1];
    }
}

/* The tick's frame, tracking errors, reference derivatives and known disturbances (gamma_orders
 * of them; and l_g = Gamma(t) for an NTSMC that reads it). */
static void tick_init(paper_tick *k, const qs_controller_params *p, const qs_measurement *m,
                      const qs_setpoint *sp, qs_real t_whole, qs_real t_fraction, int frame,
                      int gamma_orders)
{
    const qs_real *ref[3] = {sp->acceleration, sp->jerk, sp->snap};
    int i;
    k->p = p;
    k->m = m;
    k->sp = sp;
    qs_sincos(m->euler[0], &k->trig[0], &k->trig[1]);
    qs_sincos(m->euler[1], &k->trig[2], &k->trig[3]);
    k->rotated = frame == QS_FRAME_YAW;
    if (k->rotated)
        qs_sincos(m->euler[2], &k->sin_psi, &k->cos_psi);
    else
        k->cos_psi = 1, k->sin_psi = 0;
    to_frame(k, m->position[0], m->position[1], k->position);
    if (k->rotated)
        to_frame(k, m->position[0] - sp->position[0], m->position[1] - sp->position[1],
                 k->error);
    else
        for (i = 0; i < 2; ++i)
            k->error[i] = m->position[i] - sp->position[i];
    to_frame(k, m->velocity[0] - sp->velocity[0], m->velocity[1] - sp->velocity[1],
             k->velocity_error);
    for (i = 0; i < 3; ++i)
        to_frame(k, ref[i][0], ref[i][1], k->reference[i]);
    known_disturbances(k, t_whole, t_fraction, gamma_orders);
    memset(k->lg_gamma, 0, sizeof k->lg_gamma);
    if (p->kind == QS_CONTROLLER_NTSMC && p->ntsmc.lg_mode == QS_LG_DISTURBANCE) {
        static const int channels[4] = {QS_X, QS_Y, QS_THETA, QS_PHI};
        qs_real value[3];
        for (i = 0; i < 4; ++i) {
            qs_sinusoid_channel(&p->disturbance, channels[i], t_whole, t_fraction, 1, value);
            k->lg_gamma[channels[i]] = value[0];
        }
    }
    for (i = 0; i < 3; ++i)
        k->measured[i] = k->estimate[i] = k->estimate_rate[i] = 0;
}

/* The measured acceleration: the accelerometer's specific force rotated to the world,
 * R f - g e_z (R from the measured Euler angles), its horizontal part in the design frame. The
 * FTSMC's r_dot and r_ddot then take the measured z_ddot in place of the nominal r. */
static void measured_acceleration(paper_tick *k)
{
    qs_real R[9], a[3];
    qs_rotation_from_euler(k->m->euler, R);
    qs_mat3_vec(R, k->m->specific_force, a);
    to_frame(k, a[0], a[1], k->measured);
    k->measured[2] = a[2] - k->p->model.g;
    qs_altitude_rates(&k->p->altitude, k->sp, k->m->velocity[2], k->measured[2], 0, k->r);
}

/* Critically damped command filter c_ddot = w^2 (command - c) - 2 w c_dot: gives the inner loop
 * the command, its rate and its acceleration, then advances exactly over dt with the command
 * held (with d = c - command: d(t) = (d0 + (d0_dot + w d0) t) exp(-w t)). */
static void command_filter(qs_real filter[2], qs_real command, qs_real omega, qs_real dt,
                           qs_real decay, qs_real out[3])
{
    const qs_real d0 = filter[0] - command;
    const qs_real v0 = filter[1];
    const qs_real b = v0 + omega * d0;
    out[0] = filter[0];
    out[1] = filter[1];
    out[2] = -omega * omega * d0 - 2 * omega * v0;
    filter[0] = command + (d0 + b * dt) * decay;
    filter[1] = (b - omega * (d0 + b * dt)) * decay;
}

/* l_g of an NTSMC loop: its bound, or the channel's disturbance at t (literal Table 1). */
static qs_real ntsmc_lg(const paper_tick *k, const qs_ntsmc_loop *loop, int channel)
{
    return k->p->ntsmc.lg_mode == QS_LG_DISTURBANCE ? k->lg_gamma[channel] : loop->l_g;
}

/* One NTSMC horizontal channel: outer loop eq. (51) on e = p_d - p (Feng's sign) under the
 * small-angle model p_ddot ~ sign g angle with the reference's acceleration as feed-forward,
 *   p_ddot wanted = p_d_ddot + beta (q/p) sig^(2-p/q)(e_dot) + (l_g + eta) sw(s) - Gamma,
 * then the inner loop eq. (56) on e_angle = angle_c - angle. */
static qs_real ntsmc_channel(const paper_tick *k, qs_controller_memory *memory, qs_real dt,
                             int axis, qs_real diag[12])
{
    const qs_controller_params *p = k->p;
    const int is_y = axis == QS_Y;
    const qs_ntsmc_loop *outer = is_y ? &p->ntsmc.y : &p->ntsmc.x;
    const qs_ntsmc_loop *inner = is_y ? &p->ntsmc.phi : &p->ntsmc.theta;
    const int angle_index = is_y ? QS_PHI : QS_THETA;
    const int angle = angle_index - QS_THETA;     /* index into euler[] */
    const qs_real sign = is_y ? 1 : -1;           /* y_ddot ~ +g phi, x_ddot ~ -g theta */
    const qs_real g = p->model.g;
    const qs_measurement *m = k->m;
    qs_real *filter = is_y ? memory->phi_filter : memory->theta_filter;
    qs_real command[3], s_outer, s_inner, bracket, accel_d, angle_d, torque;
    const qs_real e = -k->error[axis];
    const qs_real e_dot = -k->velocity_error[axis];

    bracket = qs_ntsmc_virtual_input(outer, e, e_dot, ntsmc_lg(k, outer, axis), &s_outer);
    accel_d = bracket - k->gamma[0][axis] + k->reference[0][axis];
    angle_d = accel_d / (sign * g);

    if (p->ntsmc.command_filter_omega > 0) {
        const qs_real omega = p->ntsmc.command_filter_omega;
        if (!memory->initialised)
            filter[0] = angle_d;
        if (memory->filter_omega != omega || memory->filter_dt != dt) {
            memory->filter_decay = QS_EXP(-omega * dt);
            memory->filter_omega = omega;
            memory->filter_dt = dt;
        }
        command_filter(filter, angle_d, omega, dt, memory->filter_decay, command);
    } else {
        command[0] = angle_d;
        command[1] = command[2] = 0;
    }

    bracket = qs_ntsmc_virtual_input(inner, command[0] - m->euler[angle],
                                     command[1] - m->euler_rate[angle],
                                     ntsmc_lg(k, inner, angle_index), &s_inner);
    torque = command[2] + bracket - k->gamma[0][angle_index];

    diag[is_y ? QS_DIAG_S_Y : QS_DIAG_S_X] = s_outer;
    diag[is_y ? QS_DIAG_S_PHI : QS_DIAG_S_THETA] = s_inner;
    diag[is_y ? QS_DIAG_E_Y : QS_DIAG_E_X] = -e;
    diag[is_y ? QS_DIAG_PHI_D : QS_DIAG_THETA_D] = angle_d;
    return torque;
}

/* One FTSMC channel, y/roll (axis QS_Y) or x/pitch (axis QS_X), at one tick. */
static void ftsmc_evaluate(const paper_tick *k, int axis, int want_angle_d, qs_ftsmc_outputs *out)
{
    const qs_controller_params *p = k->p;
    const qs_ftsmc_params *f = &p->ftsmc;
    const int is_y = axis == QS_Y;
    const int angle_index = is_y ? QS_PHI : QS_THETA;
    qs_ftsmc_inputs in;
    int order;

    for (order = 0; order < 3; ++order) {
        in.gamma[order] = k->gamma[order][axis];
        in.reference[order] = k->reference[order][axis];
    }
    in.gamma_angle = k->gamma[0][angle_index];
    in.position = k->position[axis];
    in.error = k->error[axis];
    in.velocity_error = k->velocity_error[axis];
    in.sin_angle = is_y ? k->trig[2] : k->trig[0];
    in.cos_angle = is_y ? k->trig[3] : k->trig[1];
    in.angle_rate = k->m->euler_rate[angle_index - QS_THETA];
    in.sign = (is_y || f->x_sign_printed) ? 1 : -1;
    in.g_plus_r = p->model.g + k->r[0];
    in.r_dot = k->r[1];
    in.r_ddot = k->r[2];
    in.cos_other = k->trig[3];
    in.measured_acceleration = k->measured[axis];
    in.disturbance_estimate = k->estimate[axis];
    in.disturbance_rate = k->estimate_rate[axis];
    in.want_angle_d = want_angle_d;
    qs_ftsmc_channel_update(is_y ? &f->y : &f->x, f, !is_y && f->pitch_printed_form, &in, out);
}

static qs_real ftsmc_channel(const paper_tick *k, int axis, qs_real diag[12], int want_diag,
                             qs_real *nominal_acceleration)
{
    const int is_y = axis == QS_Y;
    qs_ftsmc_outputs out;
    ftsmc_evaluate(k, axis, want_diag, &out);
    diag[is_y ? QS_DIAG_S_Y : QS_DIAG_S_X] = out.surface;
    diag[is_y ? QS_DIAG_E_Y : QS_DIAG_E_X] = out.error;
    diag[is_y ? QS_DIAG_PHI_D : QS_DIAG_THETA_D] = out.angle_d;
    *nominal_acceleration = out.nominal_acceleration;
    return out.torque;
}

/* How many derivatives of the known disturbances a law reads (0: none). */
static int gamma_orders(const qs_controller_params *p)
{
    if (p->kind == QS_CONTROLLER_NTSMC)
        return p->ntsmc.disturbance_model == QS_DISTURBANCE_FEEDFORWARD ? 1 : 0;
    return p->ftsmc.disturbance_model == QS_DISTURBANCE_UNKNOWN ? 0 : 3;
}

/* The FTSMC's observer before the channels: (re)start it (v_hat = v, no disturbance), hand the
 * channels its estimates of the disturbance and of its rate, and give r_dot and r_ddot the
 * observed z_ddot = r + d_hat_z and z^(3) = r_dot + delta_hat_z. */
static void observer_estimate(paper_tick *k, qs_controller_memory *memory, qs_real dt)
{
    const qs_real omega = k->p->ftsmc.observer_bandwidth;
    qs_real (*x)[3] = memory->observer;
    int i;
    if (!memory->initialised)
        for (i = 0; i < 3; ++i) {
            x[i][0] = k->m->velocity[i];
            x[i][1] = x[i][2] = 0;
        }
    if (memory->observer_omega != omega || memory->observer_dt != dt) {
        qs_ftsmc_observer_coefficients(omega, dt, memory->observer_step);
        memory->observer_omega = omega;
        memory->observer_dt = dt;
    }
    to_frame(k, x[0][1], x[1][1], k->estimate);
    to_frame(k, x[0][2], x[1][2], k->estimate_rate);
    k->estimate[2] = x[2][1];
    k->estimate_rate[2] = x[2][2];
    qs_altitude_rates(&k->p->altitude, k->sp, k->m->velocity[2], k->r[0] + x[2][1], x[2][2],
                      k->r);
}

/* ... and after them: advance it over the tick with the nominal acceleration in the world
 * (horizontal: the channels' model; vertical: r, eq. 5c). */
static void observer_advance(const paper_tick *k, qs_controller_memory *memory,
                             const qs_real nominal[2], qs_real r)
{
    qs_real world[2];
    int i;
    to_world(k, nominal, world);
    for (i = 0; i < 3; ++i)
        qs_ftsmc_observer_update(memory->observer_step, memory->observer[i],
                                 i < 2 ? world[i] : r, k->m->velocity[i]);
}

/* E, E_dot and E_ddot of the FTSMC channel `axis` (QS_X or QS_Y) at a measurement, with
 * `torque` the applied tau_theta or tau_phi: eqs. (17)-(19) / (35)-(37) for the reference as the
 * controller computes them (the observer's estimate taken as zero), so that tests can check them
 * against finite differences. */
void qs_ftsmc_error_derivatives(const qs_controller_params *p, qs_real t,
                                const qs_measurement *m, const qs_setpoint *sp,
                                qs_real torque, int axis, qs_real out[3])
{
    paper_tick k;
    qs_ftsmc_outputs o;
    tick_init(&k, p, m, sp, t, 0, p->ftsmc.frame, gamma_orders(p));
    qs_altitude_law(&p->altitude, sp, m->position[2], m->velocity[2], k.r);
    if (p->ftsmc.acceleration == QS_ACCELERATION_MEASURED)
        measured_acceleration(&k);
    ftsmc_evaluate(&k, axis, 0, &o);
    out[0] = o.error;
    out[1] = o.error_dot;
    out[2] = o.torque_gain * torque + o.error_ddot_free;
}

/* What both of the paper's controllers share at a tick: the frame, errors and known disturbances
 * (tick_init), the thrust of eq. (2) with the altitude law (3) and the yaw torque of eq. (4).
 * Returns QS_OK, or QS_DOMAIN_THRUST when g + r <= 0, where eq. (2) has no positive thrust (the
 * horizontal torques are then 0). */
static int paper_altitude_and_yaw(paper_tick *k, const qs_controller_params *params,
                                  qs_real t_whole, qs_real t_fraction, const qs_measurement *m,
                                  const qs_setpoint *sp, int frame, int orders,
                                  qs_command *command, qs_real diag[12])
{
    qs_real *torque = command->torque;   /* theta_ddot, phi_ddot, psi_ddot (input order) */
    int i;
    command->kind = QS_COMMAND_EULER;
    for (i = 0; i < 12; ++i)
        diag[i] = 0;
    tick_init(k, params, m, sp, t_whole, t_fraction, frame, orders);
    qs_altitude_law(&params->altitude, sp, m->position[2], m->velocity[2], k->r);
    diag[QS_DIAG_R] = k->r[0];
    diag[QS_DIAG_R_DOT] = k->r[1];
    diag[QS_DIAG_R_DDOT] = k->r[2];
    command->thrust = qs_thrust_from_cosines(&params->model, k->r[0], k->trig[1], k->trig[3]);
    torque[2] = qs_yaw_torque(&params->yaw, sp, m->euler[2], m->euler_rate[2],
                              &diag[QS_DIAG_S_PSI]);
    if (params->model.g + k->r[0] <= 0) {
        torque[0] = torque[1] = 0;
        return QS_DOMAIN_THRUST;
    }
    return QS_OK;
}

/* The paper's FTSMC controller: altitude, yaw and the FTSMC on both horizontal channels, with the
 * nominal, measured or observed acceleration. diag may be NULL when no diagnostics are wanted (the
 * desired angles of eq. (16) are then not computed). */
int qs_ftsmc_update(const qs_controller_params *params, qs_controller_memory *memory,
                    qs_real t_whole, qs_real t_fraction, qs_real dt, const qs_measurement *m,
                    const qs_setpoint *sp, qs_command *command, qs_real diag_out[12])
{
    qs_real scratch[12], nominal[2];
    qs_real *diag = diag_out ? diag_out : scratch;
    const int acceleration = params->ftsmc.acceleration;
    const int orders = params->ftsmc.disturbance_model == QS_DISTURBANCE_UNKNOWN ? 0 : 3;
    paper_tick k;
    const int status = paper_altitude_and_yaw(&k, params, t_whole, t_fraction, m, sp,
                                              params->ftsmc.frame, orders, command, diag);
    if (status != QS_OK)
        return status;
    if (acceleration == QS_ACCELERATION_MEASURED)
        measured_acceleration(&k);
    else if (acceleration == QS_ACCELERATION_OBSERVER)
        observer_estimate(&k, memory, dt);
    command->torque[1] = ftsmc_channel(&k, QS_Y, diag, diag_out != NULL, &nominal[1]);
    command->torque[0] = ftsmc_channel(&k, QS_X, diag, diag_out != NULL, &nominal[0]);
    if (acceleration == QS_ACCELERATION_OBSERVER)
        observer_advance(&k, memory, nominal, k.r[0]);
    diag[QS_DIAG_R_DOT] = k.r[1];   /* as the FTSMC used them */
    diag[QS_DIAG_R_DDOT] = k.r[2];
    memory->initialised = 1;
    return QS_OK;
}

/* The paper's NTSMC controller: altitude, yaw and the NTSMC cascade on both horizontal channels. */
int qs_ntsmc_update(const qs_controller_params *params, qs_controller_memory *memory,
                    qs_real t_whole, qs_real t_fraction, qs_real dt, const qs_measurement *m,
                    const qs_setpoint *sp, qs_command *command, qs_real diag_out[12])
{
    qs_real scratch[12];
    qs_real *diag = diag_out ? diag_out : scratch;
    const int orders = params->ntsmc.disturbance_model == QS_DISTURBANCE_FEEDFORWARD ? 1 : 0;
    paper_tick k;
    const int status = paper_altitude_and_yaw(&k, params, t_whole, t_fraction, m, sp,
                                              params->ntsmc.frame, orders, command, diag);
    if (status != QS_OK)
        return status;
    command->torque[1] = ntsmc_channel(&k, memory, dt, QS_Y, diag);
    command->torque[0] = ntsmc_channel(&k, memory, dt, QS_X, diag);
    memory->initialised = 1;
    return QS_OK;
}
