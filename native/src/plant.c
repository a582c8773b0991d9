/* plant.c - the quadrotor model of eq. (1) and the Table 1 disturbances. */
#include "quadsmc.h"

/* eq. (1), mass placed as in Lozano (2010):
 *   m x_ddot = -u sin(theta),  m y_ddot = u cos(theta) sin(phi),
 *   m z_ddot = u cos(theta) cos(phi) - m g,  angle_ddot = tau_angle,
 * plus the disturbances Gamma (accelerations) of every channel. */
void qs_plant_derivative(const qs_plant_params *plant, const qs_real state[12],
                         const qs_real input[4], const qs_real accel_disturbance[6],
                         qs_real state_dot[12])
{
    const qs_real theta = state[QS_THETA];
    const qs_real phi = state[QS_PHI];
    const qs_real thrust_accel = input[QS_U] / plant->m;
    int i;

    for (i = 0; i < 6; ++i)
        state_dot[i] = state[i + 6];
    state_dot[QS_X_DOT] = -thrust_accel * QS_SIN(theta) + accel_disturbance[0];
    state_dot[QS_Y_DOT] = thrust_accel * QS_COS(theta) * QS_SIN(phi) + accel_disturbance[1];
    state_dot[QS_Z_DOT] = thrust_accel * QS_COS(theta) * QS_COS(phi) - plant->g + accel_disturbance[2];
    state_dot[QS_THETA_DOT] = input[QS_TAU_THETA] + accel_disturbance[3];
    state_dot[QS_PHI_DOT] = input[QS_TAU_PHI] + accel_disturbance[4];
    state_dot[QS_PSI_DOT] = input[QS_TAU_PSI] + accel_disturbance[5];
}

/* Table 1 disturbances Gamma_i = A_i sin(w_i t + phase_i), or their derivative of the given
 * order (0, 1 or 2), channel order x, y, z, theta, phi, psi. */
void qs_sinusoids_eval(const qs_sinusoids *d, qs_real t, int derivative, qs_real out[6])
{
    int i;
    for (i = 0; i < 6; ++i) {
        const qs_real w = d->omega[i];
        const qs_real arg = w * t + d->phase[i];
        if (d->amplitude[i] == 0) {
            out[i] = 0;
            continue;
        }
        switch (derivative) {
        case 0: out[i] = d->amplitude[i] * QS_SIN(arg); break;
        case 1: out[i] = d->amplitude[i] * w * QS_COS(arg); break;
        default: out[i] = -d->amplitude[i] * w * w * QS_SIN(arg); break;
        }
    }
}
