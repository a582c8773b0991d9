/* paper_plant.c - the quadrotor model of eq. (1) and the Table 1 disturbances stepped over RK4. */
#include "sim_internal.h"

/* Drag acceleration from the air-relative velocity v_a = v - W (dryden.md): linear rotor drag
 * -R D R^T v_a / m with D = diag(d_xy, d_xy, d_z), which depends only on the rotor axis b3:
 * R D R^T = d_xy I + (d_z - d_xy) b3 b3^T; plus quadratic body drag -rho C_D A |v_a| v_a / (2 m). */
static void drag_accel(const qs_plant_params *plant, const qs_real state[12], const qs_real b3[3],
                       const qs_real wind[3], qs_real accel[3])
{
    const qs_real inv_m = 1 / plant->m;
    qs_real va[3], along = 0, linear, axial, quadratic = 0;
    int i;
    for (i = 0; i < 3; ++i) {
        va[i] = state[QS_X_DOT + i] - wind[i];
        along += b3[i] * va[i];
    }
    if (plant->cd_area != 0)
        quadratic = QS_R(0.5) * plant->air_density * plant->cd_area
                    * QS_SQRT(va[0] * va[0] + va[1] * va[1] + va[2] * va[2]);
    linear = (plant->d_xy + quadratic) * inv_m;
    axial = (plant->d_z - plant->d_xy) * along * inv_m;
    for (i = 0; i < 3; ++i)
        accel[i] = -(linear * va[i] + axial * b3[i]);
}

/* The rotor axis of eq. (1): b3 = (-sin th, cos th sin ph, cos th cos ph). */
static void rotor_axis(qs_real theta, qs_real phi, qs_real b3[3])
{
    qs_real st, ct, sp, cp;
    qs_sincos(theta, &st, &ct);
    qs_sincos(phi, &sp, &cp);
    b3[0] = -st;
    b3[1] = ct * sp;
    b3[2] = ct * cp;
}

void qs_drag_accel(const qs_plant_params *plant, const qs_real state[12], const qs_real wind[3],
                   qs_real accel[3])
{
    qs_real b3[3];
    rotor_axis(state[QS_THETA], state[QS_PHI], b3);
    drag_accel(plant, state, b3, wind, accel);
}

/* eq. (1), mass placed as in Lozano (2010):
 *   m x_ddot = -u sin(theta),  m y_ddot = u cos(theta) sin(phi),
 *   m z_ddot = u cos(theta) cos(phi) - m g,  angle_ddot = tau_angle,
 * that is m v_dot = u b3 - m g e_z, plus the disturbances Gamma (accelerations) of every channel
 * and the drag of the wind W. */
void qs_plant_derivative(const qs_plant_params *plant, const qs_real state[12],
                         const qs_real input[4], const qs_real accel_disturbance[6],
                         const qs_real wind[3], qs_real state_dot[12])
{
    const qs_real thrust_accel = input[QS_U] / plant->m;
    qs_real drag[3] = {0, 0, 0}, st, ct, sp, cp;
    int i;
    qs_sincos(state[QS_THETA], &st, &ct);
    qs_sincos(state[QS_PHI], &sp, &cp);

    if (plant->d_xy != 0 || plant->d_z != 0 || plant->cd_area != 0) {
        const qs_real b3[3] = {-st, ct * sp, ct * cp};
        drag_accel(plant, state, b3, wind, drag);
    }
    for (i = 0; i < 6; ++i)
        state_dot[i] = state[i + 6];
    state_dot[QS_X_DOT] = -thrust_accel * st + accel_disturbance[0] + drag[0];
    state_dot[QS_Y_DOT] = thrust_accel * ct * sp + accel_disturbance[1] + drag[1];
    state_dot[QS_Z_DOT] = thrust_accel * ct * cp - plant->g + accel_disturbance[2] + drag[2];
    state_dot[QS_THETA_DOT] = input[QS_TAU_THETA] + accel_disturbance[3];
    state_dot[QS_PHI_DOT] = input[QS_TAU_PHI] + accel_disturbance[4];
    state_dot[QS_PSI_DOT] = input[QS_TAU_PSI] + accel_disturbance[5];
}

static void stepper_sync(qs_sinusoid_stepper *st, const qs_sinusoids *d)
{
    const qs_real t = (qs_real)st->step * st->h;
    int i;
    for (i = 0; i < 6; ++i) {
        const qs_real arg = d->omega[i] * t + d->phase[i];
        qs_sincos(arg, &st->sin_now[i], &st->cos_now[i]);
    }
}

void qs_sinusoid_stepper_init(qs_sinusoid_stepper *st, const qs_sinusoids *d, qs_real h)
{
    int i;
    for (i = 0; i < 6; ++i) {
        qs_sincos(QS_R(0.5) * d->omega[i] * h, &st->sin_half[i], &st->cos_half[i]);
        qs_sincos(d->omega[i] * h, &st->sin_full[i], &st->cos_full[i]);
    }
    st->h = h;
    st->step = 0;
    stepper_sync(st, d);
}

/* Gamma at t, t + h/2 and t + h of the current step (sin(a + b) = sin a cos b + cos a sin b),
 * then on to the next step. */
void qs_sinusoids_rk4(qs_sinusoid_stepper *st, const qs_sinusoids *d,
                      qs_real at_t[6], qs_real at_half[6], qs_real at_full[6])
{
    int i;
    for (i = 0; i < 6; ++i) {
        const qs_real a = d->amplitude[i];
        const qs_real s = st->sin_now[i], c = st->cos_now[i];
        const qs_real s_full = s * st->cos_full[i] + c * st->sin_full[i];
        const qs_real c_full = c * st->cos_full[i] - s * st->sin_full[i];
        at_t[i] = a * s;
        at_half[i] = a * (s * st->cos_half[i] + c * st->sin_half[i]);
        at_full[i] = a * s_full;
        st->sin_now[i] = s_full;
        st->cos_now[i] = c_full;
    }
    st->step += 1;
    if (st->step % QS_SINUSOID_RESYNC == 0)
        stepper_sync(st, d);
}

/* The measurement of the paper's plant: its state as position, Euler angles, velocity and
 * Euler-angle rates; the rotation and body rates of those angles (quadsmc_flight.h) only when
 * asked, as the paper's laws do not read them. */
void qs_measurement_from_paper_state(const qs_real state[12], int with_rotation,
                                     qs_measurement *out)
{
    int i;
    for (i = 0; i < 3; ++i) {
        out->position[i] = state[QS_X + i];
        out->euler[i] = state[QS_THETA + i];
        out->velocity[i] = state[QS_X_DOT + i];
        out->euler_rate[i] = state[QS_THETA_DOT + i];
        out->specific_force[i] = 0;
    }
    if (with_rotation) {
        qs_rotation_from_euler(out->euler, out->rotation);
        qs_body_rate_from_euler_rate(out->euler, out->euler_rate, out->body_rate);
    } else {
        for (i = 0; i < 9; ++i)
            out->rotation[i] = (i % 4 == 0);
        for (i = 0; i < 3; ++i)
            out->body_rate[i] = 0;
    }
}
