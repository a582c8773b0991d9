/* rigid_body_lane.h - the rigid-body multirotor (RotorPy 3.0.0's Multirotor, quadsmc_rigid_body.h;
 * the equations are written out in sim/rigid_body.c) written once over qs_lane (lane.h): the
 * scalar core's qs_rigid_body_derivative, qs_rigid_body_wrench, the renormalisation after each
 * step (qs_plant_after_step), the domain check (qs_rigid_body_status), the ideal measurement
 * (qs_rigid_body_measure) and the RK4 step (sim.c) are this at one lane, and the lane kernel (fly_lanes.h) runs it at W lanes, each flight with
 * its own parameters, so that both give the same bits (native/tests/lanes/lane_check.c). The
 * rotor count is one for all lanes (the batch groups by it, sim/batch.c). Where flights may take
 * different paths (aerodynamics on or off, a rotor command clipped or not) both sides are
 * computed and selected per lane, the side a flight does not take contributing exactly what the
 * scalar code's skipped branch did. */
#ifndef QUADSMC_RIGID_BODY_LANE_H
#define QUADSMC_RIGID_BODY_LANE_H

#include "quadsmc.h"
#include "attitude_lane.h"
#include "euler_lane.h"

/* The step's pieces inlined into it (GCC and Clang would not always, and the call costs what the
 * wrench costs at one lane). */
#if defined(__GNUC__)
#define QS_RB_INLINE static inline __attribute__((always_inline))
#else
#define QS_RB_INLINE static inline
#endif

/* qs_rigid_body_params, one lane per flight (1 / mass and 1 / tau_m taken once: the same bits
 * as the scalar code's per-call division). */
typedef struct {
    qs_lane inverse_mass, g, inertia[9], inertia_inverse[9];
    qs_lane position[QS_MAX_ROTORS][3], direction[QS_MAX_ROTORS];
    qs_lane k_eta, k_m, k_d, k_z, k_h, k_flap, c_d[3];
    qs_lane inverse_tau, speed_min, speed_max;
    qs_lane_mask aero, plain;   /* aero = 1, aero = 0 */
    int any_aero, any_plain;    /* whether some lane has it */
    int n_rotors;               /* the same in every lane */
} qs_rigid_body_lanes;

/* Lane i from vehicles[i * stride bytes] (count flights; the rest repeat the first); the rotor
 * count is the first's. */
static inline void qs_rigid_body_lanes_gather(qs_rigid_body_lanes *p,
                                              const qs_rigid_body_params *vehicles, size_t stride,
                                              int count)
{
    const qs_rigid_body_params *v = vehicles;
    qs_lane aero = qs_lane_splat((qs_real)v->aero);
    int i, j, k;
#define QS_RB_GATHER(field) qs_lane_gather(&v->field, stride, count, v->field)
    p->n_rotors = v->rotors.n_rotors;
    p->inverse_mass = 1 / QS_RB_GATHER(mass);
    p->g = QS_RB_GATHER(g);
    for (i = 0; i < 9; ++i) {
        p->inertia[i] = QS_RB_GATHER(inertia[i]);
        p->inertia_inverse[i] = QS_RB_GATHER(inertia_inverse[i]);
    }
    for (i = 0; i < p->n_rotors; ++i) {   /* those of rotors n_rotors .. 7 are not read */
        for (j = 0; j < 3; ++j)
            p->position[i][j] = QS_RB_GATHER(rotors.position[i][j]);
        p->direction[i] = QS_RB_GATHER(rotors.direction[i]);
    }
    p->k_eta = QS_RB_GATHER(k_eta);
    p->k_m = QS_RB_GATHER(k_m);
    p->k_d = QS_RB_GATHER(k_d);
    p->k_z = QS_RB_GATHER(k_z);
    p->k_h = QS_RB_GATHER(k_h);
    p->k_flap = QS_RB_GATHER(k_flap);
    for (i = 0; i < 3; ++i)
        p->c_d[i] = QS_RB_GATHER(c_d[i]);
    p->inverse_tau = 1 / QS_RB_GATHER(tau_m);
    p->speed_min = QS_RB_GATHER(rotor_speed_min);
    p->speed_max = QS_RB_GATHER(rotor_speed_max);
#undef QS_RB_GATHER
    for (k = 1; k < QS_W && k < count; ++k) {   /* an int field: lane by lane */
        const qs_rigid_body_params *vk =
            (const qs_rigid_body_params *)(const void *)((const char *)vehicles
                                                         + (size_t)k * stride);
        qs_lane_set(&aero, k, (qs_real)vk->aero);
    }
    p->aero = aero != 0;
    p->plain = aero == 0;
    p->any_aero = qs_lane_any(p->aero);
    p->any_plain = qs_lane_any(p->plain);
}

/* F_B and M_B at a state whose rotation R is given (RotorPy's compute_body_wrench; rigid_body.c
 * writes the terms out). wind may be NULL (still air). */
QS_RB_INLINE void qs_lane_rigid_body_wrench(const qs_rigid_body_lanes *p, const qs_lane *state,
                                             const qs_lane R[9], const qs_lane *wind,
                                             qs_lane F[3], qs_lane M[3])
{
    const qs_lane *v = state + QS_RB_V, *w = state + QS_RB_W, *speed = state + QS_RB_ROTOR;
    const int n = p->n_rotors;
    qs_lane Fa[3], Ma[3], Fp[3], Mp[3];
    int i;
    for (i = 0; i < 3; ++i)
        Fa[i] = Ma[i] = Fp[i] = Mp[i] = qs_lane_splat(0);
    if (p->any_aero) {   /* lift, rotor drag, flapping and parasitic drag */
        qs_lane relative[3], vb[3], speed_b;
        for (i = 0; i < 3; ++i)
            relative[i] = wind ? v[i] - wind[i] : v[i] - 0;
        qs_lane_mat3_transpose_vec(R, relative, vb);
        for (i = 0; i < n; ++i) {
            const qs_lane *r = p->position[i];
            const qs_lane wi = speed[i];
            qs_lane vi[3], f[3], rf[3];
            qs_lane_cross3(w, r, vi);
            vi[0] += vb[0];
            vi[1] += vb[1];
            vi[2] += vb[2];
            f[0] = -wi * p->k_d * vi[0];
            f[1] = -wi * p->k_d * vi[1];
            f[2] = p->k_eta * wi * wi + p->k_h * (vi[0] * vi[0] + vi[1] * vi[1])
                   - wi * p->k_z * vi[2];
            qs_lane_cross3(r, f, rf);
            Fa[0] += f[0];
            Fa[1] += f[1];
            Fa[2] += f[2];
            Ma[0] += rf[0] - p->k_flap * wi * vi[1];
            Ma[1] += rf[1] + p->k_flap * wi * vi[0];
            Ma[2] += rf[2] + p->direction[i] * p->k_m * wi * wi;
        }
        speed_b = qs_lane_sqrt(vb[0] * vb[0] + vb[1] * vb[1] + vb[2] * vb[2]);
        for (i = 0; i < 3; ++i)
            Fa[i] -= speed_b * p->c_d[i] * vb[i];
    }
    if (p->any_plain) {   /* thrust and yaw moment alone */
        for (i = 0; i < n; ++i) {
            const qs_lane *r = p->position[i];
            const qs_lane wi = speed[i];
            const qs_lane thrust = p->k_eta * wi * wi;
            /* r x (0, 0, thrust) = thrust (r_y, -r_x, 0) */
            Fp[2] += thrust;
            Mp[0] += r[1] * thrust;
            Mp[1] -= r[0] * thrust;
            Mp[2] += p->direction[i] * p->k_m * wi * wi;
        }
    }
    for (i = 0; i < 3; ++i) {
        F[i] = qs_lane_select(p->aero, Fa[i], Fp[i]);
        M[i] = qs_lane_select(p->aero, Ma[i], Mp[i]);
    }
}

/* The state derivative (QS_RB_ROTOR + n_rotors lanes) for rotor-speed commands (clipped to
 * [rotor_speed_min, rotor_speed_max]), the world wind and the paper's disturbances Gamma
 * (quadsmc_rigid_body.h's qs_rigid_body_derivative); wind and gamma may be NULL (none). */
QS_RB_INLINE void qs_lane_rigid_body_derivative(const qs_rigid_body_lanes *p,
                                                 const qs_lane *state,
                                                 const qs_lane speed_command[8],
                                                 const qs_lane *wind, const qs_lane *gamma,
                                                 qs_lane *state_dot)
{
    const qs_lane *q = state + QS_RB_Q, *w = state + QS_RB_W;
    const int n = p->n_rotors;
    qs_lane R[9], F[3], M[3], RF[3], Jw[3], net[3], w_dot[3];
    int i;
    qs_lane_rotation_from_quaternion(q, R);
    qs_lane_rigid_body_wrench(p, state, R, wind, F, M);

    for (i = 0; i < 3; ++i)
        state_dot[QS_RB_X + i] = state[QS_RB_V + i];

    qs_lane_mat3_vec(R, F, RF);
    state_dot[QS_RB_V + 0] = RF[0] * p->inverse_mass;
    state_dot[QS_RB_V + 1] = RF[1] * p->inverse_mass;
    state_dot[QS_RB_V + 2] = RF[2] * p->inverse_mass - p->g;

    /* quat_dot: q_dot = 1/2 G^T w */
    state_dot[QS_RB_Q + 0] = QS_R(0.5) * (q[3] * w[0] - q[2] * w[1] + q[1] * w[2]);
    state_dot[QS_RB_Q + 1] = QS_R(0.5) * (q[2] * w[0] + q[3] * w[1] - q[0] * w[2]);
    state_dot[QS_RB_Q + 2] = QS_R(0.5) * (-q[1] * w[0] + q[0] * w[1] + q[3] * w[2]);
    state_dot[QS_RB_Q + 3] = QS_R(0.5) * (-q[0] * w[0] - q[1] * w[1] - q[2] * w[2]);

    qs_lane_mat3_vec(p->inertia, w, Jw);
    qs_lane_cross3(w, Jw, net);
    for (i = 0; i < 3; ++i)
        net[i] = M[i] - net[i];
    qs_lane_mat3_vec(p->inertia_inverse, net, w_dot);
    for (i = 0; i < 3; ++i)
        state_dot[QS_RB_W + i] = w_dot[i];

    if (gamma) {
        for (i = 0; i < 3; ++i)
            state_dot[QS_RB_V + i] += gamma[i];
        state_dot[QS_RB_W + 0] -= gamma[4];
        state_dot[QS_RB_W + 1] -= gamma[3];
        state_dot[QS_RB_W + 2] += gamma[5];
    }

    for (i = 0; i < n; ++i) {   /* first-order motor lag towards the clipped command */
        const qs_lane c = speed_command[i];
        const qs_lane clipped = qs_lane_select(c < p->speed_min, p->speed_min,
                                               qs_lane_select(c > p->speed_max, p->speed_max, c));
        state_dot[QS_RB_ROTOR + i] = p->inverse_tau * (clipped - state[QS_RB_ROTOR + i]);
    }
}

/* Classical fourth-order Runge-Kutta over [t, t + h], commands held, disturbances and wind at
 * t, t + h/2 and t + h (sim.c's step of any plant, the same operations in the same order). */
static inline void qs_lane_rigid_body_rk4(const qs_rigid_body_lanes *p, qs_lane h,
                                          const qs_lane command[8], const qs_lane gamma_0[6],
                                          const qs_lane gamma_half[6], const qs_lane gamma_1[6],
                                          const qs_lane wind_0[3], const qs_lane wind_half[3],
                                          const qs_lane wind_1[3], qs_lane *x)
{
    const int n = QS_RB_ROTOR + p->n_rotors;
    qs_lane k1[QS_RB_MAX_STATE], k2[QS_RB_MAX_STATE], k3[QS_RB_MAX_STATE];
    qs_lane k4[QS_RB_MAX_STATE], tmp[QS_RB_MAX_STATE];
    int i;
    qs_lane_rigid_body_derivative(p, x, command, wind_0, gamma_0, k1);
    for (i = 0; i < n; ++i) tmp[i] = x[i] + QS_R(0.5) * h * k1[i];
    qs_lane_rigid_body_derivative(p, tmp, command, wind_half, gamma_half, k2);
    for (i = 0; i < n; ++i) tmp[i] = x[i] + QS_R(0.5) * h * k2[i];
    qs_lane_rigid_body_derivative(p, tmp, command, wind_half, gamma_half, k3);
    for (i = 0; i < n; ++i) tmp[i] = x[i] + h * k3[i];
    qs_lane_rigid_body_derivative(p, tmp, command, wind_1, gamma_1, k4);
    for (i = 0; i < n; ++i)
        x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

/* After each step the quaternion renormalised (RotorPy renormalises after each step too), where
 * its squared norm is within 1e-6 of 1 (1e-4 in float); elsewhere (NaN included) it is left as
 * it is and the lane's mask is clear: the step no longer integrates a rotation
 * (QS_DOMAIN_ATTITUDE, sim/plant.c's qs_plant_after_step). Returns the mask of the lanes within. */
QS_RB_INLINE qs_lane_mask qs_lane_rigid_body_renormalise(qs_lane *x)
{
#ifdef QS_USE_FLOAT
    const qs_real tolerance = QS_R(1e-4);
#else
    const qs_real tolerance = QS_R(1e-6);
#endif
    qs_lane *q = &x[QS_RB_Q];
    const qs_lane n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    const qs_lane_mask within = qs_lane_abs(n2 - 1) <= tolerance;
    int i;
    if (qs_lane_any(within)) {
        const qs_lane scale = 1 / qs_lane_sqrt(n2);
        for (i = 0; i < 4; ++i)
            q[i] = qs_lane_select(within, q[i] * scale, q[i]);
    }
    return within;
}

/* The rigid body's domain at every lane (sim_internal.h's qs_plant_status and
 * qs_rigid_body_status), in that order: a state not finite (QS_DOMAIN_NONFINITE); a rotor speed
 * out of [rotor_speed_min, rotor_speed_max] by more than 1e-6 rotor_speed_max (the clipped lag
 * cannot leave it, so leaving it means the integration failed: QS_DOMAIN_ROTOR); RotorPy's
 * out-of-control limits |v| <= 100 m/s, |w| <= 100 rad/s (QS_DOMAIN_SPEED). Returns 1 when some
 * lane is outside (the codes read lane by lane only then). */
QS_RB_INLINE int qs_lane_rigid_body_status(const qs_lane *x, int n_rotors, qs_lane speed_min,
                                            qs_lane speed_max, int status[QS_W])
{
    const qs_lane slack = QS_R(1e-6) * speed_max;
    const qs_lane low = speed_min - slack, high = speed_max + slack;
    const qs_lane *v = &x[QS_RB_V], *w = &x[QS_RB_W];
    const qs_lane_mask nonfinite = qs_lane_nonfinite(x, QS_RB_ROTOR + n_rotors);
    qs_lane_mask rotor, fast;
    int i, k, outside;
    rotor = qs_lane_splat(0) != 0;   /* none yet */
    for (i = 0; i < n_rotors; ++i)
        rotor = rotor | (x[QS_RB_ROTOR + i] < low) | (x[QS_RB_ROTOR + i] > high);
    fast = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] > QS_R(1e4))
           | (w[0] * w[0] + w[1] * w[1] + w[2] * w[2] > QS_R(1e4));
    outside = qs_lane_any(nonfinite | rotor | fast);
    for (k = 0; k < QS_W; ++k)
        status[k] = !outside ? QS_OK
                    : qs_lane_mask_get(nonfinite, k) ? QS_DOMAIN_NONFINITE
                    : qs_lane_mask_get(rotor, k) ? QS_DOMAIN_ROTOR
                    : qs_lane_mask_get(fast, k) ? QS_DOMAIN_SPEED : QS_OK;
    return outside;
}

/* The ideal sensor (qs_rigid_body_measure): position, velocity and body rate as they are, R from
 * the quaternion, the Euler angles of R and their rates W^-1 w (euler_lane.h). The specific force
 * is the caller's (sim.c's qs_sim_measure): at one lane it is left as the scalar leaves it,
 * over lanes set to 0. */
static inline void qs_lane_rigid_body_measure(const qs_lane *state, qs_lane_measurement *out)
{
    int i;
    for (i = 0; i < 3; ++i) {
        out->position[i] = state[QS_RB_X + i];
        out->velocity[i] = state[QS_RB_V + i];
        out->body_rate[i] = state[QS_RB_W + i];
    }
    qs_lane_rotation_from_quaternion(state + QS_RB_Q, out->rotation);
    qs_lane_euler_from_rotation(out->rotation, out->euler);
    qs_lane_euler_rate_from_body_rate(out->euler, out->body_rate, out->euler_rate);
#if QS_W > 1
    for (i = 0; i < 3; ++i)
        out->specific_force[i] = qs_lane_splat(0);
#endif
}

#endif /* QUADSMC_RIGID_BODY_LANE_H */
