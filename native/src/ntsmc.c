/* ntsmc.c - the non-singular terminal sliding mode law of Feng, Yu and Man (2002), eqs. (43)-(56). */
#include "internal.h"

/* eqs. (44), (46): for e_ddot = f + b v + disturbance, the law
 *   v = -(1/b) (f + beta (q/p) sig^(2-p/q)(e_dot) + (l_g + eta) sgn(s)),
 *   s = e + sig^(p/q)(e_dot) / beta.
 * This returns the bracket beta (q/p) sig^(2-p/q)(e_dot) + (l_g + eta) sw(s) without f and b,
 * sw = sgn, or sat(s / layer) when a boundary layer is set. Powers are sign-preserving. */
qs_real qs_ntsmc_virtual_input(const qs_ntsmc_loop *loop, qs_real e, qs_real e_dot,
                               qs_real l_g, qs_real boundary_layer, qs_real *surface)
{
    const qs_real ratio = loop->p / loop->q;
    const qs_real s = e + qs_sig(e_dot, ratio) / loop->beta;
    const qs_real sw = boundary_layer > 0 ? qs_sat(s / boundary_layer) : qs_sgn(s);
    if (surface)
        *surface = s;
    return loop->beta * (loop->q / loop->p) * qs_sig(e_dot, 2 - ratio) + (l_g + loop->eta) * sw;
}
