/* internal.h - small numeric helpers shared by the flight and simulation code of the core (not part
 * of the public API). */
#ifndef QUADSMC_INTERNAL_H
#define QUADSMC_INTERNAL_H

#include "quadsmc.h"

/* sgn(v) in {-1, 0, 1} */
static inline qs_real qs_sgn(qs_real v)
{
    return (qs_real)((v > 0) - (v < 0));
}

/* x^e for x >= 0, with the exponents of the paper's laws (1/2, 3/2 of Table 1; the thirds of
 * p/q = 5/3) by sqrt and cbrt, several times cheaper than pow. */
static inline qs_real qs_pow_nonneg(qs_real x, qs_real e)
{
    const qs_real third = QS_R(1.0) / 3;
    if (e == QS_R(0.5))
        return QS_SQRT(x);
    if (e == QS_R(1.5))
        return x * QS_SQRT(x);
    if (e == 1)
        return x;
    if (e == 2)
        return x * x;
    if (QS_FABS(e - third) < QS_R(1e-12))
        return QS_CBRT(x);
    if (QS_FABS(e - 5 * third) < QS_R(1e-12)) {
        const qs_real c = QS_CBRT(x);
        return x * c * c;
    }
    return QS_POW(x, e);
}

/* sign-preserving power sig^a(v) = |v|^a sgn(v); sig^0 is sgn */
static inline qs_real qs_sig(qs_real v, qs_real a)
{
    if (v == 0)
        return 0;
    if (a == 0)
        return qs_sgn(v);
    return qs_pow_nonneg(QS_FABS(v), a) * qs_sgn(v);
}

/* saturation sat(v) = clamp(v, -1, 1) */
static inline qs_real qs_sat(qs_real v)
{
    return v > 1 ? 1 : (v < -1 ? -1 : v);
}

/* eq. (2) from the cosines of the attitude: u = m (g + r) / (cos(theta) cos(phi)). */
static inline qs_real qs_thrust_from_cosines(const qs_plant_params *plant, qs_real r,
                                             qs_real cos_theta, qs_real cos_phi)
{
    return plant->m * (plant->g + r) / (cos_theta * cos_phi);
}

#endif /* QUADSMC_INTERNAL_H */
