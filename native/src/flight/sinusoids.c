/* sinusoids.c - the Table 1 disturbances Gamma_i(t) as a controller that knows them evaluates them
 * (feed-forward and literal readings); the plant steps them by rotation (sim/paper_plant.c). */
#include "flight_internal.h"

/* Table 1 disturbances Gamma_i = A_i sin(w_i t + phase_i), or their derivative of the given
 * order (0, 1 or 2), channel order x, y, z, theta, phi, psi. */
void qs_sinusoids_eval(const qs_sinusoids *d, qs_real t, int derivative, qs_real out[6])
{
    int i;
    for (i = 0; i < 6; ++i) {
        const qs_real w = d->omega[i];
        const qs_real arg = w * t + d->phase[i];
        if (d->amplitude[i] == 0) {
            out[i] = 0;
            continue;
        }
        switch (derivative) {
        case 0: out[i] = d->amplitude[i] * QS_SIN(arg); break;
        case 1: out[i] = d->amplitude[i] * w * QS_COS(arg); break;
        default: out[i] = -d->amplitude[i] * w * w * QS_SIN(arg); break;
        }
    }
}
