/* ntsmc.c - the non-singular terminal sliding mode law of Feng, Yu and Man (2002), eqs. (43)-(56):
 * its bracket, lanes/paper_laws_lane.h at one lane (surface may be NULL). */
#include "flight_internal.h"
#include "../lanes/paper_laws_lane.h"

qs_real qs_ntsmc_virtual_input(const qs_ntsmc_loop *loop, qs_real e, qs_real e_dot,
                               qs_real l_g, qs_real *surface)
{
    qs_real s;
    const qs_real bracket = qs_lane_ntsmc_virtual_input(loop, e, e_dot, l_g, &s);
    if (surface)
        *surface = s;
    return bracket;
}
