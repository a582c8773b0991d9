/* pid.c - the PX4 multicopter cascade (quadsmc_flight.h; docs/controllers.md, section "pid"),
 * after PX4's PositionControl (src/modules/mc_pos_control/PositionControl), written in this
 * project's frames (world z up, body z up) and SI units (PX4's normalised thrust is m a here):
 *
 *   position P:      v_sp = v_d + K_pos (p_d - p)
 *   velocity PID:    a_sp = a_d + K_vp e_v + i_v - K_vd LPF(d/dt (v - v_d)),  e_v = v_sp - v
 *   thrust vector:   b = normalise(a_x, a_y, g [+ a_z when not decoupled]), tilted back to at
 *                    most tilt_max from e_z;  T = max(m (g + a_z) / b_z, T_min);  F = T b
 *   vertical priority (thrust limited to T_max): F_z <= sqrt(T_max^2 - min(|F_xy|, margin)^2),
 *                    then |F_xy| <= sqrt(T_max^2 - F_z^2) (the horizontal is cut, not F_z)
 *   anti-windup:     vertical, conditional integration: e_v,z is not integrated while F_z is
 *                    at T_min and e_v,z <= 0, or at T_max and e_v,z >= 0; horizontal, PX4's
 *                    tracking anti-windup (Rundqwist 1990): the integrated error is
 *                    e_v,xy - (2 / K_vp) (a_sp,xy - F_xy / m), which bleeds the integrator
 *                    while the tilt or thrust limit cuts the acceleration; |i_v| bounded per axis
 *   integration:     i_v += K_vi e dt (forward Euler, after the output, as PX4)
 * The thrust command is |F| (PX4's thrust_body), the attitude setpoint is built from F / |F| and
 * the reference's yaw, and the attitude and rate loops follow in pid_attitude.c.
 *
 * The D term differentiates v - v_d, the measured velocity less the reference's, where PX4
 * differentiates the measured velocity alone: the same for set-points, and on a path it does not
 * oppose the acceleration feed-forward. T_min and T_max: thrust_min m g and thrust_max times the
 * rotors' full thrust n k_eta w_max^2 (and at least n k_eta w_min^2); without rotors (the
 * paper's plant, whose thrust has no bound) only T_min applies. */
#include "flight_internal.h"

void qs_pid_reset(qs_pid_memory *memory)
{
    int i;
    for (i = 0; i < 3; ++i) {
        memory->velocity_integral[i] = memory->velocity_error[i] = 0;
        memory->velocity_error_rate[i] = 0;
        memory->rate_integral[i] = memory->rate[i] = memory->angular_acceleration[i] = 0;
    }
}

/* The thrust bounds: T_min always, T_max and the horizontal margin only with rotors. */
typedef struct {
    qs_real min, max, margin;
    int bounded;        /* 1: T_max and the margin apply */
} thrust_bounds;

static thrust_bounds bounds_of(const qs_pid_params *p, const qs_vehicle_model *model,
                               const qs_mixer *mixer)
{
    thrust_bounds b;
    b.min = p->thrust_min * model->mass * model->g;
    b.bounded = mixer->n_rotors > 0;
    b.max = b.margin = 0;
    if (b.bounded) {
        const qs_real per_speed2 = (qs_real)mixer->n_rotors * mixer->k_eta;
        const qs_real full = per_speed2 * mixer->speed_max * mixer->speed_max;
        const qs_real floor = per_speed2 * mixer->speed_min * mixer->speed_min;
        b.max = p->thrust_max * full;
        b.margin = p->thrust_xy_margin * full;
        if (b.min < floor)
            b.min = floor;
    }
    return b;
}

/* PX4's ControlMath::limitTilt: the unit vector b turned toward e_z until its angle from e_z is
 * at most tilt_max, in the plane of b and e_z (toward +x when b is e_z or -e_z). */
static void limit_tilt(qs_real b[3], qs_real tilt_max)
{
    const qs_real cos_max = QS_COS(tilt_max);
    qs_real rx = b[0], ry = b[1], norm, s;
    if (b[2] >= cos_max)
        return;
    norm = QS_SQRT(rx * rx + ry * ry);
    if (!(norm > QS_EPSILON)) {
        rx = 1;
        ry = 0;
        norm = 1;
    }
    s = QS_SIN(tilt_max) / norm;
    b[0] = s * rx;
    b[1] = s * ry;
    b[2] = cos_max;
}

/* The cut of PX4's _velocityControl: keep the vertical thrust, shorten the horizontal. */
static void vertical_priority(const thrust_bounds *tb, qs_real F[3])
{
    const qs_real xy = QS_SQRT(F[0] * F[0] + F[1] * F[1]);
    const qs_real allocated = xy < tb->margin ? xy : tb->margin;
    const qs_real z_max = QS_SQRT(tb->max * tb->max - allocated * allocated);
    qs_real rest;
    if (F[2] > z_max)
        F[2] = z_max;
    rest = tb->max * tb->max - F[2] * F[2];
    rest = rest > 0 ? QS_SQRT(rest) : 0;
    if (xy > rest) {
        F[0] *= rest / xy;
        F[1] *= rest / xy;
    }
}

void qs_pid_update(const qs_pid_params *p, const qs_vehicle_model *model, const qs_mixer *mixer,
                   qs_pid_memory *memory, int first, qs_real dt, const qs_measurement *m,
                   const qs_setpoint *sp, qs_command *out, qs_real diag[12])
{
    const thrust_bounds tb = bounds_of(p, model, mixer);
    const qs_real gain = qs_lowpass_gain(p->velocity_d_cutoff_hz, dt);
    const qs_real mass = model->mass, g = model->g;
    qs_real e_v[3], a[3], b[3], F[3], b3[3], R_d[9], rate_sp[3], norm, thrust;
    int i;

    for (i = 0; i < 3; ++i) {
        const qs_real v_sp = sp->velocity[i]
                             + p->position_p[i] * (sp->position[i] - m->position[i]);
        e_v[i] = v_sp - m->velocity[i];
        qs_filtered_derivative(m->velocity[i] - sp->velocity[i], dt, gain, first,
                               &memory->velocity_error[i], &memory->velocity_error_rate[i]);
        a[i] = sp->acceleration[i] + p->velocity_p[i] * e_v[i] + memory->velocity_integral[i]
               - p->velocity_d[i] * memory->velocity_error_rate[i];
    }

    /* the thrust direction and the collective thrust (PX4's _accelerationControl) */
    b[0] = a[0];
    b[1] = a[1];
    b[2] = g + (p->acceleration_decouple ? 0 : a[2]);
    norm = QS_SQRT(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    if (norm > 0) {
        for (i = 0; i < 3; ++i)
            b[i] /= norm;
    } else {
        b[0] = b[1] = 0;
        b[2] = 1;
    }
    limit_tilt(b, p->tilt_max);
    thrust = mass * (g + a[2]) / b[2];   /* b[2] >= cos(tilt_max) > 0 */
    if (thrust < tb.min)
        thrust = tb.min;
    for (i = 0; i < 3; ++i)
        F[i] = thrust * b[i];

    if (p->anti_windup && ((F[2] <= tb.min && e_v[2] <= 0)
                           || (tb.bounded && F[2] >= tb.max && e_v[2] >= 0)))
        e_v[2] = 0;
    if (tb.bounded)
        vertical_priority(&tb, F);
    if (p->anti_windup)
        for (i = 0; i < 2; ++i)
            if (p->velocity_p[i] > 0)
                e_v[i] -= 2 / p->velocity_p[i] * (a[i] - F[i] / mass);
    for (i = 0; i < 3; ++i) {
        const qs_real limit = p->velocity_i_limit[i];
        qs_real next = memory->velocity_integral[i] + p->velocity_i[i] * e_v[i] * dt;
        if (limit > 0)
            next = next > limit ? limit : (next < -limit ? -limit : next);
        memory->velocity_integral[i] = next;
    }

    thrust = QS_SQRT(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]);
    for (i = 0; i < 3; ++i)
        b3[i] = thrust > 0 ? F[i] / thrust : b[i];
    qs_pid_attitude_setpoint(b3, sp->yaw, R_d);
    qs_pid_rate_setpoint(p, m->rotation, R_d, sp->yaw_rate, rate_sp);
    out->kind = QS_COMMAND_MOMENT;
    out->thrust = thrust;
    qs_pid_rate_control(p, model, memory, first, dt, rate_sp, m->body_rate, out->torque);

    if (diag)
        qs_diag_desired_attitude(R_d, diag);
}
