/* paper_plant_lane.h - the paper's plant, eq. (1) with the drag of the wind (dryden.md), written
 * once over qs_lane (lane.h): the scalar core's qs_plant_derivative is this at one lane
 * (sim/paper_plant.c), and the lane kernels run it at W lanes, each flight with its own
 * parameters, so that both give the same bits (native/tests/lanes/lane_check.c). Where a flight's
 * path differs (drag on or off, body drag or none) both sides are computed and selected per lane,
 * the side a flight does not take contributing exactly what the scalar code's skipped branch did. */
#ifndef QUADSMC_PAPER_PLANT_LANE_H
#define QUADSMC_PAPER_PLANT_LANE_H

#include "quadsmc.h"
#include "euler_lane.h"
#include "lane_sincos.h"

/* qs_plant_params, one lane per flight, with what the drag reads of them taken once (the same
 * bits as per call), and the lanes whose flight has drag (drag_on; any_drag: some lane) */
typedef struct {
    qs_lane m, g, d_xy, d_z, cd_area, air_density;
    qs_lane inverse_m, axial_drag;   /* 1 / m, d_z - d_xy */
    qs_lane_mask drag_on;
    int any_drag;
} qs_plant_lanes;

/* Lane i from plants[i * stride bytes] (count flights; the rest repeat the first). */
static inline void qs_plant_lanes_gather(qs_plant_lanes *p, const qs_plant_params *plants,
                                         size_t stride, int count)
{
    p->m = qs_lane_gather(&plants->m, stride, count, plants->m);
    p->g = qs_lane_gather(&plants->g, stride, count, plants->g);
    p->d_xy = qs_lane_gather(&plants->d_xy, stride, count, plants->d_xy);
    p->d_z = qs_lane_gather(&plants->d_z, stride, count, plants->d_z);
    p->cd_area = qs_lane_gather(&plants->cd_area, stride, count, plants->cd_area);
    p->air_density = qs_lane_gather(&plants->air_density, stride, count, plants->air_density);
    p->inverse_m = 1 / p->m;
    p->axial_drag = p->d_z - p->d_xy;
    p->drag_on = (p->d_xy != 0) | (p->d_z != 0) | (p->cd_area != 0);
    p->any_drag = qs_lane_any(p->drag_on);
}

/* Drag acceleration from the air-relative velocity v_a = v - W: linear rotor drag
 * -R D R^T v_a / m with D = diag(d_xy, d_xy, d_z), which depends only on the rotor axis b3:
 * R D R^T = d_xy I + (d_z - d_xy) b3 b3^T; plus quadratic body drag -rho C_D A |v_a| v_a / (2 m)
 * (0 where C_D A is 0). */
static inline void qs_lane_drag_accel(const qs_plant_lanes *p, const qs_lane state[12],
                                      const qs_lane b3[3], const qs_lane wind[3], qs_lane accel[3])
{
    const qs_lane inv_m = p->inverse_m;
    qs_lane va[3], along = qs_lane_splat(0), linear, axial, quadratic;
    int i;
    for (i = 0; i < 3; ++i) {
        va[i] = state[QS_X_DOT + i] - wind[i];
        along += b3[i] * va[i];
    }
    quadratic = qs_lane_splat(0);
    if (qs_lane_any(p->cd_area != 0))   /* a square root only where some flight has body drag */
        quadratic = qs_lane_select(p->cd_area != 0,
                                   QS_R(0.5) * p->air_density * p->cd_area
                                   * qs_lane_sqrt(va[0] * va[0] + va[1] * va[1] + va[2] * va[2]),
                                   quadratic);
    linear = (p->d_xy + quadratic) * inv_m;
    axial = p->axial_drag * along * inv_m;
    for (i = 0; i < 3; ++i)
        accel[i] = -(linear * va[i] + axial * b3[i]);
}

/* The sines and cosines eq. (1) reads of a state: trig = (sin theta, cos theta, sin phi,
 * cos phi), the order of the laws' qs_lane_tick.trig (paper_laws_lane.h), so that a tick that
 * measures the state itself takes them from here. */
static inline void qs_lane_paper_trig(const qs_lane state[12], qs_lane trig[4])
{
    qs_lane_sincos(state[QS_THETA], &trig[0], &trig[1]);
    qs_lane_sincos(state[QS_PHI], &trig[2], &trig[3]);
}

/* eq. (1), mass placed as in Lozano (2010):
 *   m x_ddot = -u sin(theta),  m y_ddot = u cos(theta) sin(phi),
 *   m z_ddot = u cos(theta) cos(phi) - m g,  angle_ddot = tau_angle,
 * that is m v_dot = u b3 - m g e_z, plus the disturbances Gamma (accelerations) of every channel
 * and the drag of the wind W (+0 where the flight has no drag, as the scalar code always had):
 * the second-order rows, accel[i] = state_dot[6 + i] (the first six are the velocities), with
 * the thrust's acceleration u / m and the state's qs_lane_paper_trig given (the input is held
 * over a step). */
QS_LANE_STEP void qs_lane_paper_accelerations(const qs_plant_lanes *p, const qs_lane state[12],
                                              const qs_lane trig[4], qs_lane thrust_accel,
                                              const qs_lane input[4], const qs_lane gamma[6],
                                              const qs_lane wind[3], qs_lane accel[6])
{
    const qs_lane st = trig[0], ct = trig[1], sp = trig[2], cp = trig[3];
    qs_lane b3[3], drag[3];
    int i;
    b3[0] = -st;
    b3[1] = ct * sp;
    b3[2] = ct * cp;
    if (p->any_drag) {
        qs_lane_drag_accel(p, state, b3, wind, drag);
        for (i = 0; i < 3; ++i)
            drag[i] = qs_lane_select(p->drag_on, drag[i], qs_lane_splat(0));
    } else {
        for (i = 0; i < 3; ++i)
            drag[i] = qs_lane_splat(0);
    }
    accel[QS_X_DOT - 6] = -thrust_accel * st + gamma[0] + drag[0];
    accel[QS_Y_DOT - 6] = thrust_accel * ct * sp + gamma[1] + drag[1];
    accel[QS_Z_DOT - 6] = thrust_accel * ct * cp - p->g + gamma[2] + drag[2];
    accel[QS_THETA_DOT - 6] = input[QS_TAU_THETA] + gamma[3];
    accel[QS_PHI_DOT - 6] = input[QS_TAU_PHI] + gamma[4];
    accel[QS_PSI_DOT - 6] = input[QS_TAU_PSI] + gamma[5];
}

/* eq. (1) whole: the velocities, then the accelerations */
static inline void qs_lane_paper_derivative(const qs_plant_lanes *p, const qs_lane state[12],
                                            const qs_lane input[4], const qs_lane gamma[6],
                                            const qs_lane wind[3], qs_lane state_dot[12])
{
    qs_lane trig[4];
    int i;
    for (i = 0; i < 6; ++i)
        state_dot[i] = state[i + 6];
    qs_lane_paper_trig(state, trig);
    qs_lane_paper_accelerations(p, state, trig, input[QS_U] / p->m, input, gamma, wind,
                                state_dot + 6);
}

/* Classical fourth-order Runge-Kutta over [t, t + h] of eq. (1), input held, disturbances and
 * wind at t, t + h/2 and t + h (sim/sim.c gives them; the same operations, in the same order, as
 * its step of any plant). The stages' first six rates are their states' velocities, read where
 * they are: stage j's k_j = (v_j, a_j) with v_1 = the velocity of x and v_j that of stage j's
 * state s_j (x + c h k_(j-1)). trig_x: x's qs_lane_paper_trig where the caller has it (the batch
 * kernel, which gives it to the tick too), else NULL. */
static inline void qs_lane_paper_rk4(const qs_plant_lanes *p, qs_lane h, const qs_lane input[4],
                                     const qs_lane gamma_0[6], const qs_lane gamma_half[6],
                                     const qs_lane gamma_1[6], const qs_lane wind_0[3],
                                     const qs_lane wind_half[3], const qs_lane wind_1[3],
                                     const qs_lane *trig_x, qs_lane x[12])
{
    const qs_lane thrust_accel = input[QS_U] / p->m;
    qs_lane a1[6], a2[6], a3[6], a4[6], s2[12], s3[12], s4[12], trig[4];
    int i;
    if (trig_x)
        for (i = 0; i < 4; ++i)
            trig[i] = trig_x[i];
    else
        qs_lane_paper_trig(x, trig);
    qs_lane_paper_accelerations(p, x, trig, thrust_accel, input, gamma_0, wind_0, a1);
    for (i = 0; i < 6; ++i) {
        s2[i] = x[i] + QS_R(0.5) * h * x[i + 6];
        s2[i + 6] = x[i + 6] + QS_R(0.5) * h * a1[i];
    }
    qs_lane_paper_trig(s2, trig);
    qs_lane_paper_accelerations(p, s2, trig, thrust_accel, input, gamma_half, wind_half, a2);
    for (i = 0; i < 6; ++i) {
        s3[i] = x[i] + QS_R(0.5) * h * s2[i + 6];
        s3[i + 6] = x[i + 6] + QS_R(0.5) * h * a2[i];
    }
    qs_lane_paper_trig(s3, trig);
    qs_lane_paper_accelerations(p, s3, trig, thrust_accel, input, gamma_half, wind_half, a3);
    for (i = 0; i < 6; ++i) {
        s4[i] = x[i] + h * s3[i + 6];
        s4[i + 6] = x[i + 6] + h * a3[i];
    }
    qs_lane_paper_trig(s4, trig);
    qs_lane_paper_accelerations(p, s4, trig, thrust_accel, input, gamma_1, wind_1, a4);
    for (i = 0; i < 6; ++i)   /* the positions first: they read the velocities of x */
        x[i] += h / 6 * (x[i + 6] + 2 * s2[i + 6] + 2 * s3[i + 6] + s4[i + 6]);
    for (i = 0; i < 6; ++i)
        x[i + 6] += h / 6 * (a1[i] + 2 * a2[i] + 2 * a3[i] + a4[i]);
}

/* The paper plant's domain at every lane (plant.c's qs_plant_status is this at one lane): a state
 * not finite (QS_DOMAIN_NONFINITE), then |theta| or |phi| >= pi/2, where eq. (2) divides by their
 * cosines (QS_DOMAIN_TILT). Returns 1 when some lane is outside (the codes read lane by lane only
 * then: the common case is a test of one mask). */
static inline int qs_lane_paper_status(const qs_lane x[12], int status[QS_W])
{
    const qs_lane half_pi = qs_lane_splat(QS_PI / 2);
    const qs_lane_mask nonfinite = qs_lane_nonfinite(x, 12);
    const qs_lane_mask tilt = (qs_lane_abs(x[QS_THETA]) >= half_pi)
                              | (qs_lane_abs(x[QS_PHI]) >= half_pi);
    const int outside = qs_lane_any(nonfinite | tilt);
    int k;
    for (k = 0; k < QS_W; ++k)
        status[k] = !outside ? QS_OK
                    : qs_lane_mask_get(nonfinite, k) ? QS_DOMAIN_NONFINITE
                    : (qs_lane_mask_get(tilt, k) ? QS_DOMAIN_TILT : QS_OK);
    return outside;
}

/* What an ideal sensor reads on the paper's plant: its state, with R(eta) and the body rate
 * W(eta) eta_dot when the controller reads the rotation (else the identity and zeros), no
 * accelerometer reading (qs_sim_sense adds it); paper_plant.c's qs_measurement_from_paper_state is
 * this at one lane. */
static inline void qs_lane_paper_measure(const qs_lane state[12], int with_rotation,
                                         qs_lane_measurement *out)
{
    int i;
    for (i = 0; i < 3; ++i) {
        out->position[i] = state[QS_X + i];
        out->euler[i] = state[QS_THETA + i];
        out->velocity[i] = state[QS_X_DOT + i];
        out->euler_rate[i] = state[QS_THETA_DOT + i];
        out->specific_force[i] = qs_lane_splat(0);
    }
    if (with_rotation) {
        qs_lane_rotation_from_euler(out->euler, out->rotation);
        qs_lane_body_rate_from_euler_rate(out->euler, out->euler_rate, out->body_rate);
    } else {
        for (i = 0; i < 9; ++i)
            out->rotation[i] = qs_lane_splat((qs_real)(i % 4 == 0));
        for (i = 0; i < 3; ++i)
            out->body_rate[i] = qs_lane_splat(0);
    }
}

#endif /* QUADSMC_PAPER_PLANT_LANE_H */
