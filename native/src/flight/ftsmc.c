/* ftsmc.c - the fixed-time sliding mode controller of the horizontal channels, eqs. (7)-(42). */
#include "flight_internal.h"

/* eq. (26)/(41): s_dot = -k1 sgn s - k2 |s|^alpha sgn s - k3 |s|^gamma sgn s - k4 (s or y). */
qs_real qs_ftsmc_reaching_law(const qs_ftsmc_channel *c, qs_real s, qs_real k4_argument)
{
    return -c->k1 * qs_sgn(s) - c->k2 * qs_sig(s, c->alpha) - c->k3 * qs_sig(s, c->gamma)
           - c->k4 * k4_argument;
}

/* One channel, written for y/roll; x/pitch is the same with sign = -1 (eq. 1) and theta.
 *   a      = sign (g+r) tan(phi)                         nominal y_ddot, eq. (5b)
 *   nu     = y_dot + k (y - y_d)                         eq. (10)
 *   e      = a + nu + k y_dot  (= nu_dot + nu)           eq. (17), nominal acceleration
 *   e_dot  = a_dot + (1 + k) a + k y_dot                 eq. (18)
 *   e_ddot = b tau + F + (1 + k) a_dot + k a             eq. (19), b = sign (g+r) sec^2(phi)
 *   s      = e_dot + beta e                              eq. (23)
 *   tau    = (reaching law - beta e_dot - F - (1+k) a_dot - k a) / b        eq. (28)
 * with a_dot = sign (r_dot tan(phi) + (g+r) sec^2(phi) phi_dot) (y^(3), eq. 21) and
 * F = sign (r_ddot tan(phi) + 2 r_dot sec^2(phi) phi_dot + 2 (g+r) sec^2(phi) tan(phi) phi_dot^2). */
void qs_ftsmc_channel_update(const qs_ftsmc_channel *c, const qs_ftsmc_params *flags,
                             int printed_pitch, const qs_ftsmc_inputs *in, qs_ftsmc_outputs *out)
{
    const qs_real cos_a = in->cos_angle;
    const qs_real tan_a = in->sin_angle / cos_a;
    const qs_real sec2 = 1 / (cos_a * cos_a);
    const qs_real rate = in->angle_rate;
    const qs_real gr = in->g_plus_r;
    const qs_real k = c->k;
    qs_real accel = in->sign * gr * tan_a;
    qs_real jerk = in->sign * (in->r_dot * tan_a + gr * sec2 * rate);
    qs_real snap_free = in->sign * (in->r_ddot * tan_a + 2 * in->r_dot * sec2 * rate
                                    + 2 * gr * sec2 * tan_a * rate * rate);
    qs_real b = in->sign * gr * sec2;
    qs_real beta_damping = c->beta;
    qs_real nu, e, e_dot, s, e_ddot_free, reaching;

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
    if (printed_pitch) { /* eq. (42) as printed: cos^2(phi) and -e_dot_x */
        const qs_real cos_o = in->cos_other;
        b = in->sign * gr / (cos_o * cos_o);
        beta_damping = 1;
    }

    nu = in->velocity + k * (in->position - in->reference);
    e = accel + nu + k * in->velocity;
    e_dot = jerk + (1 + k) * accel + k * in->velocity;
    s = e_dot + c->beta * e;
    e_ddot_free = snap_free + (1 + k) * jerk + k * accel;
    reaching = qs_ftsmc_reaching_law(c, s, flags->k4_on_position ? in->position : s);

    out->torque = (reaching - beta_damping * e_dot - e_ddot_free) / b;
    out->surface = s;
    out->error = e;
    out->error_dot = e_dot;
    out->error_ddot_free = e_ddot_free;
    out->torque_gain = b;
    out->angle_d = in->want_angle_d                                    /* eq. (16) */
                   ? QS_ATAN((-nu - k * in->velocity) / (in->sign * gr)) : 0;
}
