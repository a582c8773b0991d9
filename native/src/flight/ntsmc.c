/* ntsmc.c - the non-singular terminal sliding mode law of Feng, Yu and Man (2002), eqs. (43)-(56). */
#include "flight_internal.h"

/* eqs. (44), (46): for e_ddot = f + b v + disturbance, the law
 *   v = -(1/b) (f + beta (q/p) sig^(2-p/q)(e_dot) + (l_g + eta) sgn(s)),
 *   s = e + sig^(p/q)(e_dot) / beta.
 * This returns the bracket beta (q/p) sig^(2-p/q)(e_dot) + (l_g + eta) sw(s) without f and b,
 * sw = sgn as printed, or the loop's chattering remedy sat(s / phi) or tanh(s / phi).
 * Powers are sign-preserving. */
qs_real qs_ntsmc_virtual_input(const qs_ntsmc_loop *loop, qs_real e, qs_real e_dot,
                               qs_real l_g, qs_real *surface)
{
    const qs_real ratio = loop->p / loop->q;
    const qs_real magnitude = QS_FABS(e_dot);
    qs_real power, complement, s;
    if (QS_FABS(ratio - QS_R(5.0) / 3) < QS_R(1e-12)) { /* one cbrt for both powers */
        const qs_real c = QS_CBRT(magnitude);
        power = magnitude * c * c;
        complement = c;
    } else {
        power = qs_pow_nonneg(magnitude, ratio);
        complement = qs_pow_nonneg(magnitude, 2 - ratio);
    }
    if (e_dot == 0)
        power = complement = 0;
    else if (e_dot < 0) {
        power = -power;
        complement = -complement;
    }
    s = e + power / loop->beta;
    if (surface)
        *surface = s;
    return loop->beta * (loop->q / loop->p) * complement
           + (l_g + loop->eta) * qs_switch(&loop->switching, s);
}
