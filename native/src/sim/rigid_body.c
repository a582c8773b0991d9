/* rigid_body.c - the rigid-body multirotor plant, the physics of RotorPy 3.0.0's Multirotor
 * (multirotor.py: _s_dot_fn, compute_body_wrench, quat_dot; quadsmc_rigid_body.h):
 *     x_dot = v,  v_dot = g_vec + R F_B / m + Gamma_xyz
 *     q_dot = 1/2 G(q)^T w,  G = [[ q3,  q2, -q1, -q0], [-q2,  q3,  q0, -q1], [ q1, -q0,  q3, -q2]]
 *     w_dot = J^-1 (M_B - w x J w) + (-Gamma_phi, -Gamma_theta, Gamma_psi)
 *     w_i_dot = (clip(w_cmd_i, rotor_speed_min, rotor_speed_max) - w_i) / tau_m
 * with, per rotor i at r_i, v_i = R^T (v - W) + w x r_i and
 *     T_i = (0, 0, k_eta w_i^2 + k_h (v_ix^2 + v_iy^2)),  H_i = -w_i diag(k_d, k_d, k_z) v_i,
 *     M_flap_i = -k_flap w_i (v_i x e_z) = -k_flap w_i (v_iy, -v_ix, 0),
 *     D = -|v_B| diag(c_Dx, c_Dy, c_Dz) v_B,  v_B = R^T (v - W),
 *     F_B = sum_i (T_i + H_i) + D,  M_B = sum_i (r_i x (T_i + H_i) + dir_i k_m w_i^2 e_z + M_flap_i)
 * RotorPy's M_force = -einsum('ijk,ik->j', hat(r), T + H) is sum_i r_i x (T_i + H_i), since
 * sum_a hat(r)_ab F_a = (hat(r)^T F)_b = -(r x F)_b. The lift, H, flapping and D are on with aero.
 * Per call: one rotation matrix (no trig, no pow), one square root (for |v_B|, with aero). */
#include "sim_internal.h"

/* F_B and M_B at a state whose rotation R is given (compute_body_wrench). */
static void body_wrench(const qs_rigid_body_params *p, const qs_real *state, const qs_real R[9],
                        const qs_real wind[3], qs_real F[3], qs_real M[3])
{
    const qs_real *v = state + QS_RB_V, *w = state + QS_RB_W, *speed = state + QS_RB_ROTOR;
    const int n = p->rotors.n_rotors;
    int i;
    F[0] = F[1] = F[2] = 0;
    M[0] = M[1] = M[2] = 0;
    if (p->aero) {
        qs_real relative[3], vb[3], speed_b;
        for (i = 0; i < 3; ++i)
            relative[i] = v[i] - (wind ? wind[i] : 0);
        qs_mat3_transpose_vec(R, relative, vb);
        for (i = 0; i < n; ++i) {
            const qs_real *r = p->rotors.position[i];
            const qs_real wi = speed[i];
            qs_real vi[3], f[3], rf[3];
            qs_cross3(w, r, vi);
            vi[0] += vb[0];
            vi[1] += vb[1];
            vi[2] += vb[2];
            f[0] = -wi * p->k_d * vi[0];
            f[1] = -wi * p->k_d * vi[1];
            f[2] = p->k_eta * wi * wi + p->k_h * (vi[0] * vi[0] + vi[1] * vi[1])
                   - wi * p->k_z * vi[2];
            qs_cross3(r, f, rf);
            F[0] += f[0];
            F[1] += f[1];
            F[2] += f[2];
            M[0] += rf[0] - p->k_flap * wi * vi[1];
            M[1] += rf[1] + p->k_flap * wi * vi[0];
            M[2] += rf[2] + p->rotors.direction[i] * p->k_m * wi * wi;
        }
        speed_b = QS_SQRT(vb[0] * vb[0] + vb[1] * vb[1] + vb[2] * vb[2]);
        for (i = 0; i < 3; ++i)
            F[i] -= speed_b * p->c_d[i] * vb[i];
    } else {
        for (i = 0; i < n; ++i) {
            const qs_real *r = p->rotors.position[i];
            const qs_real wi = speed[i];
            const qs_real thrust = p->k_eta * wi * wi;
            /* r x (0, 0, thrust) = thrust (r_y, -r_x, 0) */
            F[2] += thrust;
            M[0] += r[1] * thrust;
            M[1] -= r[0] * thrust;
            M[2] += p->rotors.direction[i] * p->k_m * wi * wi;
        }
    }
}

void qs_rigid_body_wrench(const qs_rigid_body_params *p, const qs_real *state,
                          const qs_real wind[3], qs_real force[3], qs_real moment[3])
{
    qs_real R[9];
    qs_rotation_from_quaternion(state + QS_RB_Q, R);
    body_wrench(p, state, R, wind, force, moment);
}

void qs_rigid_body_derivative(const qs_rigid_body_params *p, const qs_real *state,
                              const qs_real speed_command[8], const qs_real wind[3],
                              const qs_real gamma[6], qs_real *state_dot)
{
    const qs_real *q = state + QS_RB_Q, *w = state + QS_RB_W;
    const qs_real inverse_mass = 1 / p->mass, inverse_tau = 1 / p->tau_m;
    const int n = p->rotors.n_rotors;
    qs_real R[9], F[3], M[3], RF[3], Jw[3], net[3], w_dot[3];
    int i;
    qs_rotation_from_quaternion(q, R);
    body_wrench(p, state, R, wind, F, M);

    for (i = 0; i < 3; ++i)
        state_dot[QS_RB_X + i] = state[QS_RB_V + i];

    qs_mat3_vec(R, F, RF);
    state_dot[QS_RB_V + 0] = RF[0] * inverse_mass;
    state_dot[QS_RB_V + 1] = RF[1] * inverse_mass;
    state_dot[QS_RB_V + 2] = RF[2] * inverse_mass - p->g;

    /* quat_dot: q_dot = 1/2 G^T w */
    state_dot[QS_RB_Q + 0] = QS_R(0.5) * (q[3] * w[0] - q[2] * w[1] + q[1] * w[2]);
    state_dot[QS_RB_Q + 1] = QS_R(0.5) * (q[2] * w[0] + q[3] * w[1] - q[0] * w[2]);
    state_dot[QS_RB_Q + 2] = QS_R(0.5) * (-q[1] * w[0] + q[0] * w[1] + q[3] * w[2]);
    state_dot[QS_RB_Q + 3] = QS_R(0.5) * (-q[0] * w[0] - q[1] * w[1] - q[2] * w[2]);

    qs_mat3_vec(p->inertia, w, Jw);
    qs_cross3(w, Jw, net);
    for (i = 0; i < 3; ++i)
        net[i] = M[i] - net[i];
    qs_mat3_vec(p->inertia_inverse, net, w_dot);
    for (i = 0; i < 3; ++i)
        state_dot[QS_RB_W + i] = w_dot[i];

    if (gamma) {
        for (i = 0; i < 3; ++i)
            state_dot[QS_RB_V + i] += gamma[i];
        state_dot[QS_RB_W + 0] -= gamma[4];
        state_dot[QS_RB_W + 1] -= gamma[3];
        state_dot[QS_RB_W + 2] += gamma[5];
    }

    for (i = 0; i < n; ++i) {
        const qs_real c = speed_command[i];
        const qs_real clipped = c < p->rotor_speed_min ? p->rotor_speed_min
                                : (c > p->rotor_speed_max ? p->rotor_speed_max : c);
        state_dot[QS_RB_ROTOR + i] = inverse_tau * (clipped - state[QS_RB_ROTOR + i]);
    }
}

void qs_rigid_body_specific_force(const qs_rigid_body_params *p, const qs_real *state,
                                  const qs_real wind[3], const qs_real gamma[6], qs_real f[3])
{
    qs_real R[9], F[3], M[3], gamma_body[3];
    int i;
    qs_rotation_from_quaternion(state + QS_RB_Q, R);
    body_wrench(p, state, R, wind, F, M);
    if (gamma)
        qs_mat3_transpose_vec(R, gamma, gamma_body);
    else
        gamma_body[0] = gamma_body[1] = gamma_body[2] = 0;
    for (i = 0; i < 3; ++i)
        f[i] = F[i] / p->mass + gamma_body[i];
}

void qs_rigid_body_measure(const qs_rigid_body_params *p, const qs_real *state,
                           qs_measurement *out)
{
    int i;
    (void)p;   /* the ideal sensor needs no parameter; kept for sensor offsets to come */
    for (i = 0; i < 3; ++i) {
        out->position[i] = state[QS_RB_X + i];
        out->velocity[i] = state[QS_RB_V + i];
        out->body_rate[i] = state[QS_RB_W + i];
    }
    qs_rotation_from_quaternion(state + QS_RB_Q, out->rotation);
    qs_euler_from_rotation(out->rotation, out->euler);
    qs_euler_rate_from_body_rate(out->euler, out->body_rate, out->euler_rate);
}

void qs_rigid_body_hover_speeds(const qs_rigid_body_params *p, qs_real speeds[8])
{
    qs_mixer mixer;
    int i;
    for (i = 0; i < QS_MAX_ROTORS; ++i)
        speeds[i] = 0;
    if (qs_mixer_init(&mixer, &p->rotors, p->k_eta, p->k_m, p->rotor_speed_min,
                      p->rotor_speed_max, QS_SATURATION_CLIP) != 0) {
        for (i = 0; i < QS_MAX_ROTORS; ++i)   /* parameters qs_rigid_body_init rejects */
            speeds[i] = (qs_real)NAN;
        return;
    }
    for (i = 0; i < mixer.n_rotors; ++i) {
        const qs_real s = mixer.inverse[i][0] * (p->mass * p->g) / p->k_eta;
        speeds[i] = qs_sgn(s) * QS_SQRT(QS_FABS(s));
    }
}

static int finite_non_negative(qs_real v)
{
    return v >= 0 && isfinite(v);
}

static int finite_positive(qs_real v)
{
    return v > 0 && isfinite(v);
}

int qs_rigid_body_init(qs_rigid_body_params *p)
{
    const qs_real *J = p ? p->inertia : NULL;
    qs_real largest = 0, tolerance;
    qs_mixer mixer;
    int i;
    if (p == NULL)
        return -1;
    if (!finite_positive(p->mass) || !finite_non_negative(p->g) || !finite_positive(p->k_eta)
        || !finite_positive(p->k_m) || !finite_positive(p->tau_m) || !finite_non_negative(p->k_d)
        || !finite_non_negative(p->k_z) || !finite_non_negative(p->k_h)
        || !finite_non_negative(p->k_flap) || !finite_non_negative(p->c_d[0])
        || !finite_non_negative(p->c_d[1]) || !finite_non_negative(p->c_d[2])
        || (p->aero != 0 && p->aero != 1))
        return -1;
    /* rotor count, directions, positions (x, y), speeds 0 <= min < max and a right inverse of
     * the allocation: the mixer's checks */
    if (qs_mixer_init(&mixer, &p->rotors, p->k_eta, p->k_m, p->rotor_speed_min,
                      p->rotor_speed_max, QS_SATURATION_CLIP) != 0)
        return -1;
    for (i = 0; i < p->rotors.n_rotors; ++i)
        if (!isfinite(p->rotors.position[i][2]))
            return -1;
    /* J symmetric (to rounding) and positive definite (Sylvester: leading minors positive) */
    for (i = 0; i < 9; ++i) {
        if (!isfinite(J[i]))
            return -1;
        if (QS_FABS(J[i]) > largest)
            largest = QS_FABS(J[i]);
    }
    tolerance = 64 * QS_EPSILON * largest;
    if (QS_FABS(J[1] - J[3]) > tolerance || QS_FABS(J[2] - J[6]) > tolerance
        || QS_FABS(J[5] - J[7]) > tolerance)
        return -1;
    if (!(J[0] > 0) || !(J[0] * J[4] - J[1] * J[3] > 0)
        || !(qs_mat3_inverse(J, p->inertia_inverse) > 0))
        return -1;
    return 0;
}
