/* ftsmc.c - the fixed-time sliding mode controller's reaching law (eq. 26) and the exact
 * discretisation of its extended state observer; the channels themselves, eqs. (7)-(42) for a
 * reference (docs/paper-notes.md, "Paths"), are in lanes/paper_laws_lane.h. */
#include "flight_internal.h"
#include "../lanes/paper_laws_lane.h"

/* eq. (26)/(41), the reaching law (lanes/paper_laws_lane.h at one lane). */
qs_real qs_ftsmc_reaching_law(const qs_ftsmc_channel *c, qs_real s, qs_real k4_argument)
{
    return qs_lane_ftsmc_reaching_law(c, s, k4_argument);
}

/* c_j = integral_0^h tau^j / j! exp(-w tau) d tau for j = 0, 1, 2: as h^(j+1) exp(-x) sum_{i>j}
 * x^(i-j-1) / i! (x = w h; positive terms, exact for small x, also w = 0), or in closed form
 * (1 - exp(-x) sum_{i<=j} x^i / i!) / w^(j+1) from x = 1 on, where that loses little. */
static qs_real exp_moment(int j, qs_real w, qs_real h)
{
    const qs_real x = w * h;
    qs_real term = 1, sum = 0, h_power = h;
    int i;
    for (i = 0; i < j; ++i)
        h_power *= h;
    if (x >= 1) {
        qs_real w_power = w, partial = 0;
        for (i = 0; i <= j; ++i) {
            partial += term;
            term *= x / (qs_real)(i + 1);
        }
        for (i = 0; i < j; ++i)
            w_power *= w;
        return (1 - QS_EXP(-x) * partial) / w_power;
    }
    for (i = 1; i <= j + 1; ++i)   /* term = 1 / (j + 1)! */
        term /= (qs_real)i;
    for (i = j + 1; i < j + 60; ++i) {
        sum += term;
        if (term <= QS_EPSILON * sum)
            break;
        term *= x / (qs_real)(i + 1);
    }
    return h_power * QS_EXP(-x) * sum;
}

/* C = A B for 3 x 3 row-major matrices (C may not alias A or B). */
static void mat3_mul(const qs_real A[9], const qs_real B[9], qs_real C[9])
{
    int i, j;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

/* The observer x_dot = A x + e1 a + L v, x = (v_hat, d_hat, delta_hat),
 * A = [[-3w, 1, 0], [-3w^2, 0, 1], [-w^3, 0, 0]], L = (3w, 3w^2, w^3), over one step h with a and v
 * held, exactly: A has the triple eigenvalue -w, so N = A + w I is nilpotent (N^3 = 0) and
 *   Phi = exp(A h) = exp(-w h) (I + N h + N^2 h^2 / 2),
 *   Psi = integral_0^h exp(A tau) d tau = c_0 I + c_1 N + c_2 N^2,
 * x' = Phi x + (Psi e1) a + (Psi L) v. coefficients = Phi (row-major), Psi e1, Psi L. */
void qs_ftsmc_observer_coefficients(qs_real omega, qs_real dt, qs_real coefficients[15])
{
    const qs_real w = omega, w2 = omega * omega;
    const qs_real N[9] = {-2 * w, 1, 0, -3 * w2, w, 1, -w2 * w, 0, w};
    const qs_real L[3] = {3 * w, 3 * w2, w2 * w};
    const qs_real decay = QS_EXP(-w * dt);
    const qs_real c[3] = {exp_moment(0, w, dt), exp_moment(1, w, dt), exp_moment(2, w, dt)};
    qs_real N2[9], Psi[9];
    int i, j;
    mat3_mul(N, N, N2);
    for (i = 0; i < 9; ++i) {
        const qs_real identity = (i % 4 == 0) ? 1 : 0;
        coefficients[i] = decay * (identity + N[i] * dt + N2[i] * dt * dt / 2);
        Psi[i] = c[0] * identity + c[1] * N[i] + c[2] * N2[i];
    }
    for (i = 0; i < 3; ++i) {
        coefficients[9 + i] = Psi[3 * i];
        coefficients[12 + i] = 0;
        for (j = 0; j < 3; ++j)
            coefficients[12 + i] += Psi[3 * i + j] * L[j];
    }
}

void qs_ftsmc_observer_update(const qs_real coefficients[15], qs_real state[3],
                              qs_real acceleration, qs_real velocity)
{
    qs_lane_observer_update(coefficients, state, acceleration, velocity);
}
