/* controller.c - the controller interface: altitude (eqs. 2-3), yaw (eq. 4) and a horizontal law,
 * FTSMC (eqs. 7-42) or the NTSMC cascade (eqs. 47-56), from one measurement to one input. */
#include <string.h>
#include "flight_internal.h"

void qs_controller_reset(qs_controller_memory *memory)
{
    memory->initialised = 0;
    memory->theta_filter[0] = memory->theta_filter[1] = 0;
    memory->phi_filter[0] = memory->phi_filter[1] = 0;
    memory->filter_decay = memory->filter_omega = memory->filter_dt = 0;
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

static qs_real ntsmc_lg(const qs_controller_params *p, const qs_ntsmc_loop *loop, qs_real t,
                        int channel)
{
    qs_real gamma[6];
    if (p->ntsmc.lg_mode != QS_LG_DISTURBANCE)
        return loop->l_g;
    qs_sinusoids_eval(&p->disturbance, t, 0, gamma);
    return gamma[channel];
}

/* One NTSMC horizontal channel: outer loop eq. (51) on e = p_d - p under the small-angle model
 * p_ddot ~ sign g angle, then inner loop eq. (56) on e_angle = angle_c - angle. */
static qs_real ntsmc_channel(const qs_controller_params *p, qs_controller_memory *memory,
                             qs_real t, qs_real dt, const qs_real meas[12], int axis,
                             qs_real diag[12])
{
    const int is_y = axis == QS_Y;
    const qs_ntsmc_loop *outer = is_y ? &p->ntsmc.y : &p->ntsmc.x;
    const qs_ntsmc_loop *inner = is_y ? &p->ntsmc.phi : &p->ntsmc.theta;
    const int angle_index = is_y ? QS_PHI : QS_THETA;
    const qs_real sign = is_y ? 1 : -1;           /* y_ddot ~ +g phi, x_ddot ~ -g theta */
    const qs_real reference = is_y ? p->reference.y_d : p->reference.x_d;
    const qs_real g = p->plant.g;
    qs_real *filter = is_y ? memory->phi_filter : memory->theta_filter;
    qs_real gamma[6], command[3], s_outer, s_inner, bracket, accel_d, angle_d, torque;
    const qs_real e = reference - meas[axis];
    const qs_real e_dot = -meas[axis + 6];          /* constant reference */
    const int feedforward = p->ntsmc.disturbance_model == QS_DISTURBANCE_FEEDFORWARD;

    if (feedforward)   /* the known Gamma cancelled; zero when unknown */
        qs_sinusoids_eval(&p->disturbance, t, 0, gamma);
    else
        memset(gamma, 0, sizeof gamma);
    bracket = qs_ntsmc_virtual_input(outer, e, e_dot, ntsmc_lg(p, outer, t, axis),
                                     p->ntsmc.boundary_layer, &s_outer);
    accel_d = bracket - gamma[axis];   /* p_ddot wanted, p_d_ddot = 0 */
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

    bracket = qs_ntsmc_virtual_input(inner, command[0] - meas[angle_index],
                                     command[1] - meas[angle_index + 6],
                                     ntsmc_lg(p, inner, t, angle_index), 0, &s_inner);
    torque = command[2] + bracket - gamma[angle_index];

    diag[is_y ? QS_DIAG_S_Y : QS_DIAG_S_X] = s_outer;
    diag[is_y ? QS_DIAG_S_PHI : QS_DIAG_S_THETA] = s_inner;
    diag[is_y ? QS_DIAG_E_Y : QS_DIAG_E_X] = -e;
    diag[is_y ? QS_DIAG_PHI_D : QS_DIAG_THETA_D] = angle_d;
    return torque;
}

/* The inputs of one FTSMC channel, y/roll (axis QS_Y) or x/pitch (axis QS_X), at one tick. */
static void ftsmc_inputs(const qs_controller_params *p, qs_real t, const qs_real meas[12],
                         const qs_real trig[4], const qs_real r[3], int axis,
                         qs_ftsmc_inputs *in)
{
    const int is_y = axis == QS_Y;
    const qs_ftsmc_params *f = &p->ftsmc;
    const int angle_index = is_y ? QS_PHI : QS_THETA;
    qs_real gamma[3][6];
    int order;

    if (f->disturbance_model == QS_DISTURBANCE_UNKNOWN) {
        in->gamma[0] = in->gamma[1] = in->gamma[2] = in->gamma_angle = 0;
    } else {
        for (order = 0; order < 3; ++order) {
            qs_sinusoids_eval(&p->disturbance, t, order, gamma[order]);
            in->gamma[order] = gamma[order][axis];
        }
        in->gamma_angle = gamma[0][angle_index];
    }
    in->position = meas[axis];
    in->velocity = meas[axis + 6];
    in->sin_angle = is_y ? trig[2] : trig[0];
    in->cos_angle = is_y ? trig[3] : trig[1];
    in->angle_rate = meas[angle_index + 6];
    in->reference = is_y ? p->reference.y_d : p->reference.x_d;
    in->sign = (is_y || f->x_sign_printed) ? 1 : -1;
    in->g_plus_r = p->plant.g + r[0];
    in->r_dot = r[1];
    in->r_ddot = r[2];
    in->cos_other = trig[3];
}

static void ftsmc_evaluate(const qs_controller_params *p, qs_real t, const qs_real meas[12],
                           const qs_real trig[4], const qs_real r[3], int axis,
                           int want_angle_d, qs_ftsmc_outputs *out)
{
    const int is_y = axis == QS_Y;
    qs_ftsmc_inputs in;
    ftsmc_inputs(p, t, meas, trig, r, axis, &in);
    in.want_angle_d = want_angle_d;
    qs_ftsmc_channel_update(is_y ? &p->ftsmc.y : &p->ftsmc.x, &p->ftsmc,
                            !is_y && p->ftsmc.pitch_printed_form, &in, out);
}

static qs_real ftsmc_channel(const qs_controller_params *p, qs_real t, const qs_real meas[12],
                             const qs_real trig[4], const qs_real r[3], int axis,
                             qs_real diag[12], int want_diag)
{
    const int is_y = axis == QS_Y;
    qs_ftsmc_outputs out;
    ftsmc_evaluate(p, t, meas, trig, r, axis, want_diag, &out);
    diag[is_y ? QS_DIAG_S_Y : QS_DIAG_S_X] = out.surface;
    diag[is_y ? QS_DIAG_E_Y : QS_DIAG_E_X] = out.error;
    diag[is_y ? QS_DIAG_PHI_D : QS_DIAG_THETA_D] = out.angle_d;
    return out.torque;
}

/* e, e_dot and e_ddot of the FTSMC channel `axis` (QS_X or QS_Y) at a measurement, with
 * `torque` the applied tau_theta or tau_phi: eqs. (17)-(19) / (35)-(37) as the controller
 * computes them, so that tests can check them against finite differences. */
void qs_ftsmc_error_derivatives(const qs_controller_params *p, qs_real t,
                                const qs_real meas[12], qs_real torque, int axis,
                                qs_real out[3])
{
    qs_real r[3];
    const qs_real trig[4] = {QS_SIN(meas[QS_THETA]), QS_COS(meas[QS_THETA]),
                             QS_SIN(meas[QS_PHI]), QS_COS(meas[QS_PHI])};
    qs_ftsmc_outputs o;
    qs_altitude_law(&p->altitude, p->reference.z_d, meas[QS_Z], meas[QS_Z_DOT], r);
    ftsmc_evaluate(p, t, meas, trig, r, axis, 0, &o);
    out[0] = o.error;
    out[1] = o.error_dot;
    out[2] = o.torque_gain * torque + o.error_ddot_free;
}

/* update(params, memory, t, measurement) -> input. Returns QS_OK, or QS_DOMAIN_THRUST when
 * g + r <= 0, where eq. (2) has no positive thrust. diag may be NULL when no diagnostics are
 * wanted (the desired angles of eq. (16) are then not computed). */
int qs_controller_update(const qs_controller_params *params, qs_controller_memory *memory,
                         qs_real t, qs_real dt, const qs_real meas[12],
                         qs_real input[4], qs_real diag_out[12])
{
    qs_real r[3], scratch[12];
    qs_real *diag = diag_out ? diag_out : scratch;
    /* sin and cos of the measured pitch and roll, once for the thrust and both channels */
    const qs_real trig[4] = {QS_SIN(meas[QS_THETA]), QS_COS(meas[QS_THETA]),
                             QS_SIN(meas[QS_PHI]), QS_COS(meas[QS_PHI])};
    int i;

    for (i = 0; i < 12; ++i)
        diag[i] = 0;
    qs_altitude_law(&params->altitude, params->reference.z_d, meas[QS_Z], meas[QS_Z_DOT], r);
    diag[QS_DIAG_R] = r[0];
    diag[QS_DIAG_R_DOT] = r[1];
    diag[QS_DIAG_R_DDOT] = r[2];
    input[QS_U] = qs_thrust_from_cosines(&params->plant, r[0], trig[1], trig[3]);
    input[QS_TAU_PSI] = qs_yaw_torque(&params->yaw, params->reference.psi_d, meas[QS_PSI],
                                      meas[QS_PSI_DOT], &diag[QS_DIAG_S_PSI]);
    if (params->plant.g + r[0] <= 0) {
        input[QS_TAU_THETA] = input[QS_TAU_PHI] = 0;
        return QS_DOMAIN_THRUST;
    }
    if (params->kind == QS_CONTROLLER_NTSMC) {
        input[QS_TAU_PHI] = ntsmc_channel(params, memory, t, dt, meas, QS_Y, diag);
        input[QS_TAU_THETA] = ntsmc_channel(params, memory, t, dt, meas, QS_X, diag);
    } else {
        input[QS_TAU_PHI] = ftsmc_channel(params, t, meas, trig, r, QS_Y, diag,
                                          diag_out != NULL);
        input[QS_TAU_THETA] = ftsmc_channel(params, t, meas, trig, r, QS_X, diag,
                                            diag_out != NULL);
    }
    memory->initialised = 1;
    return QS_OK;
}
