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
 * Per call: one rotation matrix (no trig, no pow), one square root (for |v_B|, with aero). The
 * wrench, the derivative, the domain check and the measurement are written once over the lane type
 * (lanes/rigid_body_lane.h) and run here at one lane. */
#include "sim_internal.h"
#include "../lanes/rigid_body_lane.h"

/* F_B and M_B at a state whose rotation R is given (compute_body_wrench): the lane wrench at one
 * lane. */
static void body_wrench(const qs_rigid_body_params *p, const qs_real *state, const qs_real R[9],
                        const qs_real wind[3], qs_real F[3], qs_real M[3])
{
    qs_rigid_body_lanes lanes;   /* the vehicle's parameters as one lane */
    qs_rigid_body_lanes_gather(&lanes, p, sizeof *p, 1);
    qs_lane_rigid_body_wrench(&lanes, state, R, wind, F, M);
}

void qs_rigid_body_wrench(const qs_rigid_body_params *p, const qs_real *state,
                          const qs_real wind[3], qs_real force[3], qs_real moment[3])
{
    qs_real R[9];
    qs_rotation_from_quaternion(state + QS_RB_Q, R);
    body_wrench(p, state, R, wind, force, moment);
}

/* The derivative: lanes/rigid_body_lane.h at one lane. */
void qs_rigid_body_derivative(const qs_rigid_body_params *p, const qs_real *state,
                              const qs_real speed_command[8], const qs_real wind[3],
                              const qs_real gamma[6], qs_real *state_dot)
{
    qs_rigid_body_lanes lanes;
    qs_rigid_body_lanes_gather(&lanes, p, sizeof *p, 1);
    qs_lane_rigid_body_derivative(&lanes, state, speed_command, wind, gamma, state_dot);
}

/* The domain check (sim_internal.h): lanes/rigid_body_lane.h at one lane. */
int qs_rigid_body_status(const qs_rigid_body_params *p, const qs_real *x)
{
    int status[1];
    qs_lane_rigid_body_status(x, p->rotors.n_rotors, p->rotor_speed_min, p->rotor_speed_max,
                              status);
    return status[0];
}

void qs_rigid_body_specific_force(const qs_rigid_body_params *p, const qs_real *state,
                                  const qs_real wind[3], const qs_real gamma[6], qs_real f[3])
{
    qs_real R[9], F[3], M[3], gamma_body[3];
    int i;
    qs_rotation_from_quaternion(state + QS_RB_Q, R);
    body_wrench(p, state, R, wind, F, M);
    if (gamma)
        qs_lane_mat3_transpose_vec(R, gamma, gamma_body);   /* attitude_lane.h at one lane */
    else
        gamma_body[0] = gamma_body[1] = gamma_body[2] = 0;
    for (i = 0; i < 3; ++i)
        f[i] = F[i] / p->mass + gamma_body[i];
}

void qs_rigid_body_measure(const qs_rigid_body_params *p, const qs_real *state,
                           qs_measurement *out)
{
    (void)p;   /* the ideal sensor needs no parameter; kept for sensor offsets to come */
    qs_lane_rigid_body_measure(state, out);   /* lanes/rigid_body_lane.h at one lane */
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
