/* geometric.c - the attitude of the geometric controllers (Lee, Leok and McClamroch 2010, in the
 * form of RotorPy 3.0.0's SE3Control), shared by SE(3) (se3.c) and the super-twisting controller
 * (sta.c): the rotation that points the body z axis along a wanted force and heads along a yaw,
 * and the attitude error on SO(3).
 *   b3_des = F / |F|,  c1 = (cos yaw_d, sin yaw_d, 0)
 *   b2_des = b3_des x c1 / |.|,  b1_des = b2_des x b3_des,  R_des = [b1_des b2_des b3_des]
 *   e_R = 1/2 (P - P^T)^vee,  P = R_des^T R
 * Two fallbacks where RotorPy divides by zero (and returns NaN):
 *   - F = 0 (no wanted thrust direction): b3_des = b3, the current thrust axis, so the
 *     attitude error comes from yaw alone;
 *   - b3_des parallel to c1 (|b3_des x c1| <= sqrt(epsilon)): b2_des is the heading's
 *     horizontal y axis c2 = (-sin yaw_d, cos yaw_d, 0) made orthogonal to b3_des,
 *     normalise(c2 - (c2 . b3_des) b3_des), which is c2 itself when b3_des = c1 exactly. */
#include "flight_internal.h"

static void normalise(qs_real v[3], qs_real norm)
{
    v[0] /= norm;
    v[1] /= norm;
    v[2] /= norm;
}

void qs_desired_rotation(const qs_real force[3], qs_real yaw, const qs_real R[9],
                         qs_real R_des[9])
{
    const qs_real b3[3] = {R[2], R[5], R[8]};
    qs_real cy, sy, c1[3], b3_des[3], b2_des[3], b1_des[3], norm2, norm;
    int i;
    qs_sincos(yaw, &sy, &cy);
    c1[0] = cy;
    c1[1] = sy;
    c1[2] = 0;
    norm2 = force[0] * force[0] + force[1] * force[1] + force[2] * force[2];
    for (i = 0; i < 3; ++i)
        b3_des[i] = norm2 > 0 ? force[i] : b3[i];
    if (norm2 > 0)
        normalise(b3_des, QS_SQRT(norm2));
    qs_cross3(b3_des, c1, b2_des);
    norm = QS_SQRT(b2_des[0] * b2_des[0] + b2_des[1] * b2_des[1] + b2_des[2] * b2_des[2]);
    if (!(norm > QS_SQRT(QS_EPSILON))) {
        const qs_real c2[3] = {-sy, cy, 0};
        const qs_real along = c2[0] * b3_des[0] + c2[1] * b3_des[1] + c2[2] * b3_des[2];
        for (i = 0; i < 3; ++i)
            b2_des[i] = c2[i] - along * b3_des[i];
        norm = QS_SQRT(b2_des[0] * b2_des[0] + b2_des[1] * b2_des[1] + b2_des[2] * b2_des[2]);
    }
    normalise(b2_des, norm);
    qs_cross3(b2_des, b3_des, b1_des);
    for (i = 0; i < 3; ++i) {
        R_des[3 * i + 0] = b1_des[i];
        R_des[3 * i + 1] = b2_des[i];
        R_des[3 * i + 2] = b3_des[i];
    }
}

void qs_attitude_error(const qs_real R_des[9], const qs_real R[9], qs_real e_R[3], qs_real P[9])
{
    int i, j;
    /* P = R_des^T R: P_ij = b_i_des . (column j of R) */
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            P[i * 3 + j] = R_des[i] * R[j] + R_des[3 + i] * R[3 + j] + R_des[6 + i] * R[6 + j];
    /* vee of S = (P - P^T) / 2: (-S12, S02, -S01) */
    e_R[0] = QS_R(0.5) * (P[7] - P[5]);
    e_R[1] = QS_R(0.5) * (P[2] - P[6]);
    e_R[2] = QS_R(0.5) * (P[3] - P[1]);
}
