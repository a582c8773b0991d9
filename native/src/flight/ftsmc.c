/* ftsmc.c - the fixed-time sliding mode controller of the horizontal channels, eqs. (7)-(42),
 * for a reference (docs/paper-notes.md, "Paths"), and its extended state observer. */
#include "flight_internal.h"

/* eq. (26)/(41): s_dot = -k1 sw(s) - k2 |s|^alpha sgn s - k3 |s|^gamma sgn s - k4 (s or y), with
 * sw = sgn as printed or the channel's chattering remedy (the |s|^alpha, |s|^gamma terms are
 * continuous and keep their sgn). */
qs_real qs_ftsmc_reaching_law(const qs_ftsmc_channel *c, qs_real s, qs_real k4_argument)
{
    return -c->k1 * qs_switch(&c->switching, s) - c->k2 * qs_sig(s, c->alpha)
           - c->k3 * qs_sig(s, c->gamma) - c->k4 * k4_argument;
}

/* One channel, written for y/roll; x/pitch is the same with sign = -1 (eq. 1) and theta. With the
 * tracking error eps = y - y_d and the reference's derivatives y_d^(i):
 *   a      = sign (g+r) tan(phi)                          nominal y_ddot, eq. (5b)
 *   nu     = eps_dot + k eps                              eq. (10)
 *   E      = (a - y_d_ddot) + nu + k eps_dot  (= nu_dot + nu)            eq. (17)
 *   E_dot  = (a_dot - y_d^(3)) + (1 + k)(a - y_d_ddot) + k eps_dot      eq. (18)
 *   E_ddot = b tau + (F - y_d^(4)) + (1 + k)(a_dot - y_d^(3)) + k (a - y_d_ddot)   eq. (19)
 *   s      = E_dot + beta E                               eq. (23)
 *   tau    = (reaching law - beta E_dot - [E_ddot - b tau]) / b          eq. (28)
 * with a_dot = sign (r_dot tan(phi) + (g+r) sec^2(phi) phi_dot) (y^(3), eq. 21),
 * F = sign (r_ddot tan(phi) + 2 r_dot sec^2(phi) phi_dot + 2 (g+r) sec^2(phi) tan(phi) phi_dot^2)
 * and b = sign (g+r) sec^2(phi). For a constant set-point the y_d^(i) are zeros and this is the
 * set-point law operation for operation. Where the acceleration is measured or observed
 * (flags->acceleration), a is replaced by the measurement, or has the observer's d_hat added, in
 * E, E_dot and E_ddot, and the observer's estimate of the disturbance's rate is added to a_dot;
 * otherwise a_dot and F stay the model's (the disturbance is taken as slow). */
void qs_ftsmc_channel_update(const qs_ftsmc_channel *c, const qs_ftsmc_params *flags,
                             int printed_pitch, const qs_ftsmc_inputs *in, qs_ftsmc_outputs *out)
{
    const qs_real cos_a = in->cos_angle;
    const qs_real tan_a = in->sin_angle / cos_a;
    const qs_real sec2 = 1 / (cos_a * cos_a);
    const qs_real rate = in->angle_rate;
    const qs_real gr = in->g_plus_r;
    const qs_real k = c->k;
    const qs_real ev = in->velocity_error;
    qs_real accel = in->sign * gr * tan_a;
    qs_real jerk = in->sign * (in->r_dot * tan_a + gr * sec2 * rate);
    qs_real snap_free = in->sign * (in->r_ddot * tan_a + 2 * in->r_dot * sec2 * rate
                                    + 2 * gr * sec2 * tan_a * rate * rate);
    qs_real b = in->sign * gr * sec2;
    qs_real beta_damping = c->beta;
    qs_real nu, e, e_dot, s, e_ddot_free, reaching, accel_error, jerk_error;

    switch (flags->disturbance_model) {
    case QS_DISTURBANCE_FEEDFORWARD: /* exact: y_ddot = a + Gamma, y_dddd gains b Gamma_phi */
        accel += in->gamma[0];
        jerk += in->gamma[1];
        snap_free += in->gamma[2] + b * in->gamma_angle;
        break;
    case QS_DISTURBANCE_PRINTED: /* eqs. (17)-(19) and the bracket of (28) as printed */
        accel += in->gamma[0];
        jerk += in->gamma[1];
        snap_free += in->gamma[2] + in->gamma_angle;
        break;
    default:
        break;
    }
    out->nominal_acceleration = accel;
    if (flags->acceleration == QS_ACCELERATION_MEASURED)
        accel = in->measured_acceleration;
    else if (flags->acceleration == QS_ACCELERATION_OBSERVER) {
        accel += in->disturbance_estimate;
        jerk += in->disturbance_rate;
    }
    if (printed_pitch) { /* eq. (42) as printed: cos^2(phi) and -e_dot_x */
        const qs_real cos_o = in->cos_other;
        b = in->sign * gr / (cos_o * cos_o);
        beta_damping = 1;
    }

    accel_error = accel - in->reference[0];
    jerk_error = jerk - in->reference[1];
    nu = ev + k * in->error;
    e = accel_error + nu + k * ev;
    e_dot = jerk_error + (1 + k) * accel_error + k * ev;
    s = e_dot + c->beta * e;
    e_ddot_free = (snap_free - in->reference[2]) + (1 + k) * jerk_error + k * accel_error;
    reaching = qs_ftsmc_reaching_law(c, s, flags->k4_on_position ? in->position : s);

    out->torque = (reaching - beta_damping * e_dot - e_ddot_free) / b;
    out->surface = s;
    out->error = e;
    out->error_dot = e_dot;
    out->error_ddot_free = e_ddot_free;
    out->torque_gain = b;
    out->angle_d = in->want_angle_d                                    /* eq. (16) */
                   ? QS_ATAN((-nu - k * ev + in->reference[0]) / (in->sign * gr)) : 0;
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
    qs_real next[3];
    int i;
    for (i = 0; i < 3; ++i)
        next[i] = coefficients[3 * i] * state[0] + coefficients[3 * i + 1] * state[1]
                  + coefficients[3 * i + 2] * state[2] + coefficients[9 + i] * acceleration
                  + coefficients[12 + i] * velocity;
    for (i = 0; i < 3; ++i)
        state[i] = next[i];
}
