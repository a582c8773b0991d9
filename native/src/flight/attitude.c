/* attitude.c - attitude kinematics (quadsmc_flight.h): quaternions (i, j, k, w) and rotation
 * matrices as SciPy's Rotation; the paper's Euler angles on the rigid body,
 *     R = Rz(psi) Rx(-phi) Ry(-theta),  theta = atan2(R20, R22), phi = asin(-R21),
 *     psi = atan2(-R01, R11);
 * the body rate w = W(eta) eta_dot and its inverse; and the body moment that produces given
 * Euler-angle accelerations, M = J (W eta_ddot + W_dot eta_dot) + w x J w, and its inverse.
 * Euler angles and rates are ordered (theta, phi, psi) throughout. The maps through W are singular
 * at |phi| = pi/2 (cos phi = 0); the callers' domain guards keep the attitude away from it. */
#include "flight_internal.h"
#include "../lanes/attitude_lane.h"
#include "../lanes/euler_lane.h"

/* R from q = (x, y, z, w): SciPy's from_quat (which normalises) and as_matrix, the normalisation
 * folded in as the factor 1 / |q|^2 (one division, no square root). q must not be zero. Written
 * over the lane type (lanes/attitude_lane.h, the rigid body's lane step), here at one lane. */
void qs_rotation_from_quaternion(const qs_real q[4], qs_real R[9])
{
    qs_lane_rotation_from_quaternion(q, R);
}

/* q from a rotation R: SciPy's from_matrix for an orthogonal matrix (the largest of the diagonal
 * and the trace picks the best-conditioned formula, first one on ties, then normalise). Unlike
 * SciPy, a matrix that is not orthogonal is not first projected onto the rotations. */
void qs_quaternion_from_rotation(const qs_real R[9], qs_real q[4])
{
    const qs_real trace = R[0] + R[4] + R[8];
    const qs_real decision[4] = {R[0], R[4], R[8], trace};
    qs_real norm;
    int choice = 0, c;
    for (c = 1; c < 4; ++c)
        if (decision[c] > decision[choice])
            choice = c;
    if (choice == 3) {
        q[0] = R[7] - R[5];
        q[1] = R[2] - R[6];
        q[2] = R[3] - R[1];
        q[3] = 1 + trace;
    } else {
        const int i = choice, j = (i + 1) % 3, k = (j + 1) % 3;
        q[i] = 1 - trace + 2 * R[i * 3 + i];
        q[j] = R[j * 3 + i] + R[i * 3 + j];
        q[k] = R[k * 3 + i] + R[i * 3 + k];
        q[3] = R[k * 3 + j] - R[j * 3 + k];
    }
    norm = QS_SQRT(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (c = 0; c < 4; ++c)
        q[c] /= norm;
}

/* R = Rz(psi) Rx(-phi) Ry(-theta):
 *     [ cps ct - sps sph st   -sps cph   -cps st - sps sph ct ]
 *     [ sps ct + cps sph st    cps cph   -sps st + cps sph ct ]
 *     [ cph st                -sph        cph ct              ] */
void qs_rotation_from_euler(const qs_real euler[3], qs_real R[9])
{
    qs_lane_rotation_from_euler(euler, R);   /* lanes/attitude_lane.h at one lane */
}

/* theta = atan2(R20, R22), phi = asin(-R21), psi = atan2(-R01, R11). phi is computed as
 * atan2(-R21, sqrt(R20^2 + R22^2)), the same angle on a rotation (R20^2 + R21^2 + R22^2 = 1 and
 * sqrt(R20^2 + R22^2) = cos phi >= 0), which needs no clamp against rounding, keeps its digits near
 * |phi| = pi/2, where asin loses half of them, and calls no libm function with a domain error.
 * This and the maps below are lanes/euler_lane.h at one lane (which writes out W, W^-1 and
 * W_dot eta_dot): the rigid body's lane measurement and SE(3) over lanes run them at W lanes. */
void qs_euler_from_rotation(const qs_real R[9], qs_real euler[3])
{
    qs_lane_euler_from_rotation(R, euler);
}

/* w = W(eta) eta_dot; the columns of W (for theta_dot, phi_dot, psi_dot) are
 * (0, -1, 0), (-ct, 0, st) and (st cph, -sph, ct cph). */
void qs_body_rate_from_euler_rate(const qs_real euler[3], const qs_real euler_rate[3],
                                  qs_real body_rate[3])
{
    qs_lane_body_rate_from_euler_rate(euler, euler_rate, body_rate);
}

/* eta_dot = W^-1 w: st w_x + ct w_z = cph psi_dot, ct w_x - st w_z = -phi_dot, and
 * theta_dot = -w_y - sph psi_dot. */
void qs_euler_rate_from_body_rate(const qs_real euler[3], const qs_real body_rate[3],
                                  qs_real euler_rate[3])
{
    qs_lane_euler_rate_from_body_rate(euler, body_rate, euler_rate);
}

/* M = J (W(eta) eta_ddot + W_dot eta_dot) + w x J w (Euler's equation J w_dot + w x J w = M with
 * w_dot = d/dt (W eta_dot)). Differentiating the columns of W along eta(t):
 *     d/dt (-ct, 0, st)            = theta_dot (st, 0, ct)
 *     d/dt (st cph, -sph, ct cph)  = theta_dot (ct cph, 0, -st cph) + phi_dot (-st sph, -cph, -ct sph)
 * (the theta column is constant), so with a = theta_dot, b = phi_dot, c = psi_dot
 *     W_dot eta_dot = b d/dt(phi column) + c d/dt(psi column)
 *                   = ( a b st + a c ct cph - b c st sph,
 *                       -b c cph,
 *                       a b ct - a c st cph - b c ct sph ).
 * The measurement's euler and euler_rate are used, and w = W eta_dot is computed from them rather
 * than read from body_rate, so that this map and its inverse below are exact inverses for the
 * rates the controller used; on a measurement built by qs_rigid_body_measure
 * (euler_rate = W^-1 body_rate) the two agree to rounding. */
void qs_moment_from_euler_accel(const qs_real inertia[9], const qs_measurement *m,
                                const qs_real eta_ddot[3], qs_real moment[3])
{
    qs_lane_moment_from_euler_accel(inertia, m->euler, m->euler_rate, eta_ddot, moment);
}

/* eta_ddot = W^-1 (J^-1 (M - w x J w) - W_dot eta_dot), the same w as above; J^-1 by its
 * adjugate (a singular J gives NaN accelerations). */
void qs_euler_accel_from_moment(const qs_real inertia[9], const qs_measurement *m,
                                const qs_real moment[3], qs_real eta_ddot[3])
{
    qs_lane_euler_accel_from_moment(inertia, m->euler, m->euler_rate, moment, eta_ddot);
}
