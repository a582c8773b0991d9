/* attitude_lane.h - the rotations of the Euler angles and of a quaternion and the 3-vector and
 * 3x3 products, written once over qs_lane (lane.h): flight/attitude.c's qs_rotation_from_euler
 * and qs_rotation_from_quaternion are this at one lane, the paper's laws (paper_laws_lane.h) and
 * the rigid body's lane step (rigid_body_lane.h) run it at W lanes. The 3-vector and 3x3
 * products serve the scalar code too, at one lane; the inverse matches internal.h's
 * qs_mat3_inverse in its operations (the Euler angles' maps: euler_lane.h). */
#ifndef QUADSMC_ATTITUDE_LANE_H
#define QUADSMC_ATTITUDE_LANE_H

#include "lane.h"
#include "lane_sincos.h"

/* R(eta) of the paper's Euler angles: R = Rz(psi) Rx(-phi) Ry(-theta), body to world,
 * row-major (docs/conventions.md). */
static inline void qs_lane_rotation_from_euler(const qs_lane euler[3], qs_lane R[9])
{
    qs_lane st, ct, sph, cph, sps, cps, m10, m12;
    qs_lane_sincos(euler[0], &st, &ct);
    qs_lane_sincos(euler[1], &sph, &cph);
    qs_lane_sincos(euler[2], &sps, &cps);
    m10 = sph * st;   /* rows 0 and 1 of Rx(-phi) Ry(-theta) */
    m12 = sph * ct;
    R[0] = cps * ct - sps * m10;
    R[1] = -sps * cph;
    R[2] = -cps * st - sps * m12;
    R[3] = sps * ct + cps * m10;
    R[4] = cps * cph;
    R[5] = -sps * st + cps * m12;
    R[6] = cph * st;
    R[7] = -sph;
    R[8] = cph * ct;
}

/* R from q = (x, y, z, w): SciPy's from_quat (which normalises) and as_matrix, the normalisation
 * folded in as the factor 1 / |q|^2 (one division, no square root). q must not be zero. */
static inline void qs_lane_rotation_from_quaternion(const qs_lane q[4], qs_lane R[9])
{
    const qs_lane x = q[0], y = q[1], z = q[2], w = q[3];
    const qs_lane x2 = x * x, y2 = y * y, z2 = z * z, w2 = w * w;
    const qs_lane s = 1 / (x2 + y2 + z2 + w2);
    const qs_lane s2 = 2 * s;
    const qs_lane xy = x * y, zw = z * w, xz = x * z, yw = y * w, yz = y * z, xw = x * w;
    R[0] = (x2 - y2 - z2 + w2) * s;
    R[1] = (xy - zw) * s2;
    R[2] = (xz + yw) * s2;
    R[3] = (xy + zw) * s2;
    R[4] = (-x2 + y2 - z2 + w2) * s;
    R[5] = (yz - xw) * s2;
    R[6] = (xz - yw) * s2;
    R[7] = (yz + xw) * s2;
    R[8] = (-x2 - y2 + z2 + w2) * s;
}

/* c = a x b (c may not alias a or b) */
static inline void qs_lane_cross3(const qs_lane a[3], const qs_lane b[3], qs_lane c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* y = A x, A row-major (y may not alias x) */
static inline void qs_lane_mat3_vec(const qs_lane A[9], const qs_lane x[3], qs_lane y[3])
{
    y[0] = A[0] * x[0] + A[1] * x[1] + A[2] * x[2];
    y[1] = A[3] * x[0] + A[4] * x[1] + A[5] * x[2];
    y[2] = A[6] * x[0] + A[7] * x[1] + A[8] * x[2];
}

/* y = A^T x (y may not alias x) */
static inline void qs_lane_mat3_transpose_vec(const qs_lane A[9], const qs_lane x[3], qs_lane y[3])
{
    y[0] = A[0] * x[0] + A[3] * x[1] + A[6] * x[2];
    y[1] = A[1] * x[0] + A[4] * x[1] + A[7] * x[2];
    y[2] = A[2] * x[0] + A[5] * x[1] + A[8] * x[2];
}

/* A^-1 by the adjugate, A^-1 = adj(A) / det(A), returning det(A): internal.h's qs_mat3_inverse
 * in the same operations, except that a lane whose det is 0 gets adj(A) itself (the reciprocal
 * taken of 1, no division by zero) where the scalar writes nothing; callers select on det == 0.
 * (internal.h's is not this at one lane: it is compiled into the lane kernels too, where qs_lane
 * is a vector and it must stay scalar; and it writes nothing for a singular A.) */
static inline qs_lane qs_lane_mat3_inverse(const qs_lane A[9], qs_lane inverse[9])
{
    const qs_lane c00 = A[4] * A[8] - A[5] * A[7];
    const qs_lane c01 = A[5] * A[6] - A[3] * A[8];
    const qs_lane c02 = A[3] * A[7] - A[4] * A[6];
    const qs_lane det = A[0] * c00 + A[1] * c01 + A[2] * c02;
    const qs_lane r = 1 / qs_lane_select(det == 0, qs_lane_splat(1), det);
    inverse[0] = c00 * r;
    inverse[1] = (A[2] * A[7] - A[1] * A[8]) * r;
    inverse[2] = (A[1] * A[5] - A[2] * A[4]) * r;
    inverse[3] = c01 * r;
    inverse[4] = (A[0] * A[8] - A[2] * A[6]) * r;
    inverse[5] = (A[2] * A[3] - A[0] * A[5]) * r;
    inverse[6] = c02 * r;
    inverse[7] = (A[1] * A[6] - A[0] * A[7]) * r;
    inverse[8] = (A[0] * A[4] - A[1] * A[3]) * r;
    return det;
}

#endif /* QUADSMC_ATTITUDE_LANE_H */
