/* dryden.c - Dryden turbulence (MIL-F-8785C, MIL-HDBK-1797) with exact discretisation, and the
 * 1-cosine discrete gust. Spec: docs/dryden.md; design notes: docs/dryden-implementation.md.
 *
 * Normalised filters, in units of tau = t / T (T the component's time constant, theta = dt / T):
 *   first order (u, p):  dx = -x dtau + sqrt(2) dW,           output sigma x;
 *   double pole (v, w):  dz = [[0, 1], [-1, -2]] z dtau + [0, 2] dW,
 *                        output sigma (z1/2 + sqrt(3)/2 z2), i.e. sigma sqrt(T)(1 + sqrt3 T s)/(1 + T s)^2;
 *   rates q (r):         y' = k (c.z - y) appended to the w (v) filter, k = T_w / T_q (T_v / T_r),
 *                        output gain (c.z - y), i.e. (s/V) / (1 + T_q s) applied to w (v).
 * u, v, w, p use the closed forms of dryden.md; the 3x3 q and r systems use an exact Taylor series
 * of the Van Loan integral on dt / 2^s followed by s doublings (Phi, Q) <- (Phi^2, Phi Q Phi^T + Q). */
#include <math.h>
#include <string.h>

#include "quadsmc_wind.h"
#include "sim_internal.h"

/* Series lengths: with ||A h|| <= 1/2 the k-th Van Loan term is at most 4h/(k+1)! of the leading
 * one (up to 4 orders later for the smallest entry), hence 4 + 20 terms for double, 4 + 12 for float. */
#ifdef QS_USE_FLOAT
#define DR_THETA_MAX 80.0f   /* exp(-2 theta) is 0 in float beyond this */
#define DR_EPS 6e-8f
#define DR_TAYLOR_TERMS 16
#else
#define DR_THETA_MAX 700.0   /* exp(-2 theta) is 0 in double beyond this */
#define DR_EPS 1e-17
#define DR_TAYLOR_TERMS 24
#endif

static const qs_real C1 = QS_DRYDEN_C1;   /* output weight of z1 */
static const qs_real C2 = QS_DRYDEN_C2;   /* sqrt(3)/2, weight of z2 */
static const double FT = 0.3048;                  /* m per ft */
static const double KNOT = 1852.0 / 3600.0;       /* m/s per kt */
static const double PI_D = 3.14159265358979323846264338327950;

/* ------------------------------------------------------------------ small helpers */

/* dryden.md: V_min = 1 m/s unless the user sets a positive (finite) one. */
qs_real qs_dryden_v_min(const qs_dryden_params *p)
{
    return (p->v_min > QS_R(0.0) && p->v_min < QS_R(1e30)) ? p->v_min : QS_R(1.0);
}

/* dryden.md: V = max(airspeed, V_min). */
qs_real qs_dryden_airspeed(const qs_dryden_params *p, qs_real airspeed)
{
    const qs_real vmin = qs_dryden_v_min(p);
    return airspeed > vmin ? airspeed : vmin;   /* NaN airspeed -> vmin */
}

/* dryden.md: 1797 v, w spectra equal 8785C ones with L(8785C) = 2 L(1797); u lengths agree. */
static qs_real length_eff(const qs_dryden_params *p, int component)
{
    const qs_real twice = p->standard == QS_MIL_HDBK_1797 ? QS_R(2.0) : QS_R(1.0);
    if (component == QS_DRYDEN_U)
        return p->L_u;
    if (component == QS_DRYDEN_V || component == QS_DRYDEN_R)
        return twice * p->L_v;
    return twice * p->L_w;   /* w, and p, q which are built on w */
}

/* Gust rates need a positive, finite span. */
static int span_ok(const qs_dryden_params *p)
{
    return p->span_b > QS_R(0.0) && p->span_b < QS_R(1e30);
}

/* Rates are generated when asked for and the span is usable. */
static int rates_wanted(const qs_dryden_params *p)
{
    return p->enable_rates != 0 && span_ok(p);
}

/* k = T_w / T_q = pi L_w / (4 b) for q, T_v / T_r = pi L_v / (3 b) for r (both V-independent). */
static qs_real rate_ratio(const qs_dryden_params *p, int component)
{
    const qs_real factor = component == QS_DRYDEN_Q ? QS_R(4.0) : QS_R(3.0);
    return QS_PI * length_eff(p, component) / (factor * p->span_b);
}

/* dryden.md H_p: sigma_p^2 = sigma_w^2 0.8 (pi/(4b))^(1/3) L_w^(-2/3) pi^2/(8b) (V-independent). */
static qs_real sigma_p(const qs_dryden_params *p)
{
    const qs_real b = p->span_b, L = length_eff(p, QS_DRYDEN_W);
    if (!(L > QS_R(0.0)))
        return QS_R(0.0);
    return p->sigma_w * QS_SQRT(QS_R(0.1) * QS_PI * QS_PI / b)
           * QS_POW(QS_PI / (QS_R(4.0) * b), QS_R(1.0) / QS_R(6.0)) / QS_POW(L, QS_R(1.0) / QS_R(3.0));
}

/* Output gains: sigma_u, sigma_v, sigma_w, sigma_p, sigma_w pi/(4b) (q), -sigma_v pi/(3b) (r). */
static void output_gains(const qs_dryden_params *p, qs_real g[6])
{
    g[0] = p->sigma_u;
    g[1] = p->sigma_v;
    g[2] = p->sigma_w;
    g[3] = g[4] = g[5] = QS_R(0.0);
    if (!span_ok(p))
        return;
    g[3] = sigma_p(p);
    g[4] = p->sigma_w * QS_PI / (QS_R(4.0) * p->span_b);    /* q = +(w - w_lowpassed)/(V T_q) */
    g[5] = -p->sigma_v * QS_PI / (QS_R(3.0) * p->span_b);   /* r = -(v - v_lowpassed)/(V T_r) */
}

/* ------------------------------------------------------------------ closed-form transitions */

/* dryden.md: first-order exact step, Phi = exp(-theta), Q = -expm1(-2 theta). */
static void first_order_transition(qs_real theta, qs_real *phi, qs_real *q)
{
    if (!(theta < DR_THETA_MAX)) {
        *phi = QS_R(0.0);
        *q = QS_R(1.0);
    } else if (!(theta > QS_R(0.0))) {
        *phi = QS_R(1.0);
        *q = QS_R(0.0);
    } else {
        *phi = QS_EXP(-theta);
        *q = -QS_EXPM1(QS_R(-2.0) * theta);
    }
}

/* sum_{k>=3} a^k / k! (no cancellation), used for Q11 when a = 2 theta < 1. */
static qs_real poisson_tail3(qs_real a)
{
    qs_real term = a * a * a / QS_R(6.0), sum = term;
    int k;
    for (k = 3; k < 60; ++k) {
        term *= a / (qs_real)(k + 1);
        sum += term;
        if (term <= sum * DR_EPS)
            break;
    }
    return sum;
}

/* dryden.md: double-pole Phi_n and Q_n = [Q11, Q12, Q22], written without cancellation:
 * Q11 = e^-a sum_{k>=3} a^k/k! (a = 2 theta < 1) or -expm1(-a) - e^-a (a + a^2/2);
 * Q12 = a^2/2 e^-a; Q22 = -expm1(-a) + a e^-a (1 - a/2). */
static void second_order_transition(qs_real theta, qs_real phi[4], qs_real q[3])
{
    qs_real e, a, ea, em1;
    if (!(theta < DR_THETA_MAX)) {
        phi[0] = phi[1] = phi[2] = phi[3] = QS_R(0.0);
        q[0] = QS_R(1.0);
        q[1] = QS_R(0.0);
        q[2] = QS_R(1.0);
        return;
    }
    if (!(theta > QS_R(0.0))) {
        phi[0] = phi[3] = QS_R(1.0);
        phi[1] = phi[2] = QS_R(0.0);
        q[0] = q[1] = q[2] = QS_R(0.0);
        return;
    }
    e = QS_EXP(-theta);
    phi[0] = e * (QS_R(1.0) + theta);
    phi[1] = e * theta;
    phi[2] = -e * theta;
    phi[3] = e * (QS_R(1.0) - theta);
    a = QS_R(2.0) * theta;
    ea = QS_EXP(-a);
    em1 = -QS_EXPM1(-a);
    q[0] = a < QS_R(1.0) ? ea * poisson_tail3(a) : em1 - ea * (a + QS_R(0.5) * a * a);
    q[1] = QS_R(0.5) * a * a * ea;
    q[2] = em1 + a * ea * (QS_R(1.0) - QS_R(0.5) * a);
}

/* Cholesky factor [L11, L21, L22] of the 2x2 [Q11, Q12, Q22] (semi-definite safe). */
static void cholesky2(const qs_real q[3], qs_real l[3])
{
    qs_real d;
    l[0] = q[0] > QS_R(0.0) ? QS_SQRT(q[0]) : QS_R(0.0);
    l[1] = l[0] > QS_R(0.0) ? q[1] / l[0] : QS_R(0.0);
    d = q[2] - l[1] * l[1];
    l[2] = d > QS_R(0.0) ? QS_SQRT(d) : QS_R(0.0);
}

/* ------------------------------------------------------------------ 3x3 rate systems */

/* out = a b (3x3 row-major); out may not alias a or b. */
static void mat3_mul(const qs_real a[9], const qs_real b[9], qs_real out[9])
{
    int i, j;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            out[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

/* out = a b^T (3x3 row-major); out may not alias a or b. */
static void mat3_mul_bt(const qs_real a[9], const qs_real b[9], qs_real out[9])
{
    int i, j;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j)
            out[3 * i + j] = a[3 * i] * b[3 * j] + a[3 * i + 1] * b[3 * j + 1] + a[3 * i + 2] * b[3 * j + 2];
}

/* Exact (Phi, Q_d) of dx = A x dtau + B dW over h (BBt = B B^T): Taylor series of expm(A h') and of
 * the Van Loan integral sum_k h'^(k+1)/(k+1)! M_k, M_k = A M_(k-1) + M_(k-1) A^T, on h' = h/2^s with
 * ||A h'|| <= 1/2, then s doublings Q <- Phi Q Phi^T + Q, Phi <- Phi^2 (no growing terms). */
static void lti3_discretise(const qs_real A[9], const qs_real BBt[9], qs_real h, qs_real Phi[9],
                            qs_real Q[9])
{
    qs_real norm = QS_R(0.0), hs = h, T[9], G[9], tmp[9], tmp2[9];
    int i, k, s = 0;
    for (i = 0; i < 3; ++i) {
        const qs_real row = QS_FABS(A[3 * i]) + QS_FABS(A[3 * i + 1]) + QS_FABS(A[3 * i + 2]);
        norm = row > norm ? row : norm;
    }
    norm *= h;
    while (norm > QS_R(0.5) && s < 2000) {
        norm *= QS_R(0.5);
        hs *= QS_R(0.5);
        ++s;
    }
    for (i = 0; i < 9; ++i) {
        T[i] = Phi[i] = (i % 4 == 0) ? QS_R(1.0) : QS_R(0.0);
        G[i] = Q[i] = hs * BBt[i];
    }
    for (k = 1; k <= DR_TAYLOR_TERMS; ++k) {
        mat3_mul(T, A, tmp);
        mat3_mul(A, G, tmp2);
        for (i = 0; i < 9; ++i) {
            T[i] = tmp[i] * (hs / (qs_real)k);
            Phi[i] += T[i];
        }
        for (i = 0; i < 3; ++i) {   /* G <- (A G + G A^T) hs/(k+1); G symmetric so G A^T = (A G)^T */
            int j;
            for (j = 0; j < 3; ++j)
                tmp[3 * i + j] = (tmp2[3 * i + j] + tmp2[3 * j + i]) * (hs / (qs_real)(k + 1));
        }
        for (i = 0; i < 9; ++i) {
            G[i] = tmp[i];
            Q[i] += G[i];
        }
    }
    for (k = 0; k < s; ++k) {
        mat3_mul(Phi, Q, tmp);
        mat3_mul_bt(tmp, Phi, tmp2);
        for (i = 0; i < 9; ++i)
            Q[i] += tmp2[i];
        mat3_mul(Phi, Phi, tmp);
        for (i = 0; i < 9; ++i)
            Phi[i] = tmp[i];
    }
    Q[1] = Q[3] = QS_R(0.5) * (Q[1] + Q[3]);   /* remove rounding asymmetry of the doublings */
    Q[2] = Q[6] = QS_R(0.5) * (Q[2] + Q[6]);
    Q[5] = Q[7] = QS_R(0.5) * (Q[5] + Q[7]);
}

/* Stationary covariance of (z1, z2, y): z block I, cross p = k/(k+1)^2 [(2+k)c1 + c2, k c2 - c1],
 * var y = k (1 + 2k) / (2 (k+1)^2) (from A P + P A^T + B B^T = 0). */
static void rate_stationary(qs_real k, qs_real P[9])
{
    const qs_real k1 = k + QS_R(1.0), f = k / (k1 * k1);
    P[0] = P[4] = QS_R(1.0);
    P[1] = P[3] = QS_R(0.0);
    P[2] = P[6] = f * ((QS_R(2.0) + k) * C1 + C2);
    P[5] = P[7] = f * (k * C2 - C1);
    P[8] = QS_R(0.5) * f * (QS_R(1.0) + QS_R(2.0) * k);
}

/* Exact 3x3 (Phi, Q) of the q (r) system over theta = dt / T_w (T_v); the z block is replaced by
 * the closed forms used for w (v), so the w (v) output does not depend on the rates. */
static void rate_transition(qs_real k, qs_real theta, qs_real Phi[9], qs_real Q[9])
{
    qs_real phi2[4], q2[3];
    const qs_real slowest = k < QS_R(1.0) ? k : QS_R(1.0);
    second_order_transition(theta, phi2, q2);
    if (!(slowest * theta < DR_THETA_MAX)) {   /* every mode has died out: Phi = 0, Q = P */
        int i;
        rate_stationary(k, Q);
        for (i = 0; i < 9; ++i)
            Phi[i] = QS_R(0.0);
    } else {
        const qs_real A[9] = {QS_R(0.0), QS_R(1.0), QS_R(0.0),
                              QS_R(-1.0), QS_R(-2.0), QS_R(0.0),
                              k * C1, k * C2, -k};
        const qs_real BBt[9] = {QS_R(0.0), QS_R(0.0), QS_R(0.0),
                                QS_R(0.0), QS_R(4.0), QS_R(0.0),
                                QS_R(0.0), QS_R(0.0), QS_R(0.0)};
        lti3_discretise(A, BBt, theta, Phi, Q);
    }
    Phi[0] = phi2[0];
    Phi[1] = phi2[1];
    Phi[3] = phi2[2];
    Phi[4] = phi2[3];
    Phi[2] = Phi[5] = QS_R(0.0);
    Q[0] = q2[0];
    Q[1] = Q[3] = q2[1];
    Q[4] = q2[2];
}

/* Last row of the 3x3 Cholesky factor whose leading 2x2 block is l2 (the z factor). */
static void cholesky_last_row(const qs_real l2[3], const qs_real Q[9], qs_real row[3])
{
    qs_real d;
    row[0] = l2[0] > QS_R(0.0) ? Q[2] / l2[0] : QS_R(0.0);
    row[1] = l2[2] > QS_R(0.0) ? (Q[5] - l2[1] * row[0]) / l2[2] : QS_R(0.0);
    d = Q[8] - row[0] * row[0] - row[1] * row[1];
    row[2] = d > QS_R(0.0) ? QS_SQRT(d) : QS_R(0.0);
}

/* q (r) coefficients: last rows of Phi and of the Cholesky factor of the augmented system. */
static void rate_coeffs(qs_real k, qs_real theta, const qs_real chol2[3], qs_real phi_row[3],
                        qs_real chol_row[3])
{
    qs_real Phi[9], Q[9];
    rate_transition(k, theta, Phi, Q);
    phi_row[0] = Phi[6];
    phi_row[1] = Phi[7];
    phi_row[2] = Phi[8];
    cholesky_last_row(chol2, Q, chol_row);
}

/* ------------------------------------------------------------------ coefficient cache */

/* Whether the cached coefficients were computed for these parameters, V and dt. */
static int key_matches(const qs_dryden_coeffs *c, const qs_dryden_params *p, qs_real V, qs_real dt)
{
    const qs_dryden_params *k = &c->key;
    return c->valid && c->airspeed == V && c->dt == dt && k->standard == p->standard
           && k->sigma_u == p->sigma_u && k->sigma_v == p->sigma_v && k->sigma_w == p->sigma_w
           && k->L_u == p->L_u && k->L_v == p->L_v && k->L_w == p->L_w && k->span_b == p->span_b;
}

/* theta = V dt / L_eff of a component (u, v, w). */
static qs_real theta_of(const qs_dryden_params *p, int component, qs_real V, qs_real dt)
{
    return V * dt / length_eff(p, component);
}

/* Recompute Phi and the Cholesky factors when V, dt or the parameters changed (rates on demand). */
static void refresh_coeffs(qs_dryden_coeffs *c, const qs_dryden_params *p, qs_real V, qs_real dt,
                           int rates)
{
    if (!key_matches(c, p, V, dt)) {
        qs_real q[3], q1;
        first_order_transition(theta_of(p, QS_DRYDEN_U, V, dt), &c->phi_u, &q1);
        c->chol_u = QS_SQRT(q1);
        second_order_transition(theta_of(p, QS_DRYDEN_V, V, dt), c->phi_v, q);
        cholesky2(q, c->chol_v);
        second_order_transition(theta_of(p, QS_DRYDEN_W, V, dt), c->phi_w, q);
        cholesky2(q, c->chol_w);
        output_gains(p, c->gain);
        c->key = *p;
        c->airspeed = V;
        c->dt = dt;
        c->valid = 1;
        c->rates_valid = 0;
    }
    if (rates && !c->rates_valid) {
        qs_real q1;
        first_order_transition(V * dt * QS_PI / (QS_R(4.0) * p->span_b), &c->phi_p, &q1);
        c->chol_p = QS_SQRT(q1);
        rate_coeffs(rate_ratio(p, QS_DRYDEN_Q), theta_of(p, QS_DRYDEN_W, V, dt), c->chol_w, c->phi_q,
                    c->chol_q);
        rate_coeffs(rate_ratio(p, QS_DRYDEN_R), theta_of(p, QS_DRYDEN_V, V, dt), c->chol_v, c->phi_r,
                    c->chol_r);
        c->rates_valid = 1;
    }
}

const qs_dryden_coeffs *qs_dryden_coeffs_at(qs_dryden_state *st, const qs_dryden_params *p,
                                            qs_real V, qs_real dt)
{
    refresh_coeffs(&st->coef, p, V, dt, 0);
    return &st->coef;
}

/* ------------------------------------------------------------------ state */

/* y | z from the stationary law: mean p.z, sd sqrt(k/2) |sqrt(3) k - 1| / (k+1)^2. */
static qs_real conditional_rate_state(qs_real k, const qs_real z[2], qs_real n)
{
    qs_real P[9];
    const qs_real k1 = k + QS_R(1.0);
    const qs_real sd = QS_SQRT(QS_R(0.5) * k) * QS_FABS(QS_R(2.0) * C2 * k - QS_R(1.0)) / (k1 * k1);
    rate_stationary(k, P);
    return P[2] * z[0] + P[5] * z[1] + sd * n;
}

/* Start p, y_q, y_r from their stationary law given the current v, w states (streams 4, 5, 6). */
static void draw_rate_states(qs_dryden_state *st, const qs_dryden_params *p)
{
    st->x_p = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_P]);
    st->y_q = conditional_rate_state(rate_ratio(p, QS_DRYDEN_Q), st->x_w,
                                     (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_Q]));
    st->y_r = conditional_rate_state(rate_ratio(p, QS_DRYDEN_R), st->x_v,
                                     (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_R]));
    st->rates_live = 1;
}

/* dryden.md: defaults (V_min = 1 m/s). */
void qs_dryden_params_default(qs_dryden_params *p)
{
    p->standard = QS_MIL_F_8785C;
    p->sigma_u = p->sigma_v = p->sigma_w = QS_R(0.0);
    p->L_u = p->L_v = p->L_w = QS_R(1.0);
    p->span_b = QS_R(0.5);
    p->enable_rates = 0;
    p->v_min = QS_R(1.0);
}

/* dryden.md: seeds one stream per component and starts from the stationary distribution. */
void qs_dryden_init(qs_dryden_state *st, const qs_dryden_params *p, uint64_t seed)
{
    int i;
    memset(st, 0, sizeof *st);
    for (i = 0; i < 6; ++i)
        qs_rng_init(&st->rng[i], seed, (uint32_t)(QS_STREAM_TURB_U + i));
    st->x_u = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_U]);
    st->x_v[0] = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_V]);
    st->x_v[1] = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_V]);
    st->x_w[0] = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_W]);
    st->x_w[1] = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_W]);
    st->coef.valid = 0;
    st->coef.rates_valid = 0;
    st->rates_live = 0;
    if (rates_wanted(p))
        draw_rate_states(st, p);
}

/* Output from the normalised states and the gains. */
static void output_from(const qs_dryden_state *st, const qs_real g[6], int rates, qs_real out[6])
{
    const qs_real cv = C1 * st->x_v[0] + C2 * st->x_v[1];
    const qs_real cw = C1 * st->x_w[0] + C2 * st->x_w[1];
    out[0] = g[0] * st->x_u;
    out[1] = g[1] * cv;
    out[2] = g[2] * cw;
    if (rates && st->rates_live) {
        out[3] = g[3] * st->x_p;
        out[4] = g[4] * (cw - st->y_q);
        out[5] = g[5] * (cv - st->y_r);
    } else {
        out[3] = out[4] = out[5] = QS_R(0.0);
    }
}

void qs_dryden_output(const qs_dryden_state *st, const qs_dryden_params *p, qs_real out[6])
{
    qs_real g[6];
    output_gains(p, g);
    output_from(st, g, rates_wanted(p), out);
}

/* dryden.md: exact double-pole step z <- Phi z + L n. */
static void step_second_order(qs_real z[2], const qs_real phi[4], const qs_real l[3], const qs_real n[2])
{
    const qs_real z0 = z[0], z1 = z[1];
    z[0] = phi[0] * z0 + phi[1] * z1 + l[0] * n[0];
    z[1] = phi[2] * z0 + phi[3] * z1 + l[1] * n[0] + l[2] * n[1];
}

/* Exact augmented step of y: last rows of Phi and of the Cholesky factor, with the z noise n. */
static qs_real step_rate_state(qs_real y, const qs_real z_old[2], const qs_real phi[3],
                               const qs_real l[3], const qs_real n[2], qs_real n3)
{
    return phi[0] * z_old[0] + phi[1] * z_old[1] + phi[2] * y + l[0] * n[0] + l[1] * n[1] + l[2] * n3;
}

void qs_dryden_step(qs_dryden_state *st, const qs_dryden_params *p, qs_real airspeed, qs_real dt,
                    qs_real out[6])
{
    const int rates = rates_wanted(p);
    const qs_real V = qs_dryden_airspeed(p, airspeed);
    qs_dryden_coeffs *c = &st->coef;
    qs_real nu, nv[2], nw[2], v_old[2], w_old[2];
    if (!(dt > QS_R(0.0))) {
        qs_dryden_output(st, p, out);
        return;
    }
    refresh_coeffs(c, p, V, dt, rates);
    if (!rates)
        st->rates_live = 0;
    else if (!st->rates_live)
        draw_rate_states(st, p);
    nu = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_U]);
    nv[0] = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_V]);
    nv[1] = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_V]);
    nw[0] = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_W]);
    nw[1] = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_W]);
    v_old[0] = st->x_v[0];
    v_old[1] = st->x_v[1];
    w_old[0] = st->x_w[0];
    w_old[1] = st->x_w[1];
    st->x_u = c->phi_u * st->x_u + c->chol_u * nu;
    step_second_order(st->x_v, c->phi_v, c->chol_v, nv);
    step_second_order(st->x_w, c->phi_w, c->chol_w, nw);
    if (rates) {
        const qs_real np = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_P]);
        const qs_real nq = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_Q]);
        const qs_real nr = (qs_real)qs_rng_normal(&st->rng[QS_DRYDEN_R]);
        st->x_p = c->phi_p * st->x_p + c->chol_p * np;
        st->y_q = step_rate_state(st->y_q, w_old, c->phi_q, c->chol_q, nw, nq);
        st->y_r = step_rate_state(st->y_r, v_old, c->phi_r, c->chol_r, nv, nr);
    }
    output_from(st, c->gain, rates, out);
}

/* ------------------------------------------------------------------ parameters from altitude */

/* MIL-F-8785C fig. 7 (as tabulated in JSBSim FGWinds and the MATLAB Dryden blocks): rms (ft/s)
 * exceeded with probability 1e-2 (light), 1e-3 (moderate), 1e-5 (severe) against altitude (ft). */
static const double HIGH_ALT_FT[12] = {500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0,
                                       35000.0, 45000.0, 55000.0, 65000.0, 75000.0, 80000.0};
static const double HIGH_SIGMA_FPS[3][12] = {
    {6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0},
    {8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0},
    {15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1}};

/* Linear interpolation of one intensity row of the table at h_ft (500..80000 ft). */
static double high_row(int row, double h_ft)
{
    int i;
    if (h_ft <= HIGH_ALT_FT[0])
        return HIGH_SIGMA_FPS[row][0];
    for (i = 1; i < 12; ++i)
        if (h_ft <= HIGH_ALT_FT[i]) {
            const double f = (h_ft - HIGH_ALT_FT[i - 1]) / (HIGH_ALT_FT[i] - HIGH_ALT_FT[i - 1]);
            return HIGH_SIGMA_FPS[row][i - 1] + f * (HIGH_SIGMA_FPS[row][i] - HIGH_SIGMA_FPS[row][i - 1]);
        }
    return HIGH_SIGMA_FPS[row][11];
}

/* Medium/high-altitude rms (m/s): the table at h, blended piecewise linearly in W20 through
 * (0, 0), (15 kt, light), (30 kt, moderate), (45 kt, severe), extrapolated above 45 kt. */
static double high_sigma(double h_ft, double w20)
{
    const double w_l = 15.0 * KNOT, w_m = 30.0 * KNOT, w_s = 45.0 * KNOT;
    const double s_l = high_row(0, h_ft), s_m = high_row(1, h_ft), s_s = high_row(2, h_ft);
    double s;
    if (w20 <= w_l)
        s = s_l * w20 / w_l;
    else if (w20 <= w_m)
        s = s_l + (s_m - s_l) * (w20 - w_l) / (w_m - w_l);
    else
        s = s_m + (s_s - s_m) * (w20 - w_m) / (w_s - w_m);
    return s * FT;
}

/* dryden.md low altitude, in ft: 8785C-equivalent lengths (ft) and sigmas (W20's unit). */
static void low_altitude_model(double h_ft, double w20, double L_ft[3], double sigma[3])
{
    const double d = 0.177 + 0.000823 * h_ft;
    L_ft[0] = L_ft[1] = h_ft / pow(d, 1.2);
    L_ft[2] = h_ft;
    sigma[2] = 0.1 * w20;
    sigma[0] = sigma[1] = sigma[2] / pow(d, 0.4);
}

int qs_dryden_params_low_altitude(int standard, double altitude_m, double w20_mps,
                                  qs_dryden_params *out)
{
    double h_ft, L_ft[3], sigma[3];
    int i;
    if (out == NULL || (standard != QS_MIL_F_8785C && standard != QS_MIL_HDBK_1797))
        return QS_DRYDEN_EINVAL;
    if (!isfinite(altitude_m) || altitude_m < 0.0 || !isfinite(w20_mps) || w20_mps < 0.0)
        return QS_DRYDEN_EINVAL;
    h_ft = altitude_m / FT;
    if (h_ft < 10.0)
        h_ft = 10.0;
    if (h_ft > HIGH_ALT_FT[11])
        return QS_DRYDEN_ERANGE;
    if (h_ft <= 1000.0) {
        low_altitude_model(h_ft, w20_mps, L_ft, sigma);
    } else {
        /* dryden.md: blend from the low-altitude model at 1000 ft to L = 1750 ft and the table
         * intensity at 2000 ft; the table model alone above 2000 ft. */
        const double f = h_ft >= 2000.0 ? 1.0 : (h_ft - 1000.0) / 1000.0;
        const double s_hi = high_sigma(h_ft >= 2000.0 ? h_ft : 2000.0, w20_mps);
        low_altitude_model(1000.0, w20_mps, L_ft, sigma);
        for (i = 0; i < 3; ++i) {
            L_ft[i] += f * (1750.0 - L_ft[i]);
            sigma[i] += f * (s_hi - sigma[i]);
        }
    }
    out->standard = standard;
    out->sigma_u = (qs_real)sigma[0];
    out->sigma_v = (qs_real)sigma[1];
    out->sigma_w = (qs_real)sigma[2];
    out->L_u = (qs_real)(L_ft[0] * FT);
    /* 1797 writes its own halves of the 8785C v and w lengths (dryden.md) */
    out->L_v = (qs_real)(L_ft[1] * FT * (standard == QS_MIL_HDBK_1797 ? 0.5 : 1.0));
    out->L_w = (qs_real)(L_ft[2] * FT * (standard == QS_MIL_HDBK_1797 ? 0.5 : 1.0));
    return QS_DRYDEN_OK;
}

double qs_dryden_w20_from_intensity(int intensity)
{
    switch (intensity) {
    case QS_TURB_LIGHT: return 15.0 * KNOT;
    case QS_TURB_MODERATE: return 30.0 * KNOT;
    case QS_TURB_SEVERE: return 45.0 * KNOT;
    default: return -1.0;
    }
}

/* ------------------------------------------------------------------ analysis helpers */

/* dryden.md spectra, one-sided: the formula of p->standard with its own lengths. */
double qs_dryden_psd(const qs_dryden_params *p, int component, double airspeed, double omega_rad_s)
{
    const double V = (double)qs_dryden_airspeed(p, (qs_real)airspeed);
    const double w = fabs(omega_rad_s), W = w / V;   /* W: spatial frequency, rad/m */
    const int is_1797 = p->standard == QS_MIL_HDBK_1797;
    double L, s2, x;
    switch (component) {
    case QS_DRYDEN_U:
        L = (double)p->L_u;
        s2 = (double)p->sigma_u * (double)p->sigma_u;
        x = L * W;
        return s2 * (2.0 * L / PI_D) / (1.0 + x * x) / V;
    case QS_DRYDEN_V:
    case QS_DRYDEN_W:
        L = (double)(component == QS_DRYDEN_V ? p->L_v : p->L_w);
        s2 = component == QS_DRYDEN_V ? (double)p->sigma_v * (double)p->sigma_v
                                      : (double)p->sigma_w * (double)p->sigma_w;
        x = L * W;
        if (is_1797)
            return s2 * (2.0 * L / PI_D) * (1.0 + 12.0 * x * x) / ((1.0 + 4.0 * x * x) * (1.0 + 4.0 * x * x)) / V;
        return s2 * (L / PI_D) * (1.0 + 3.0 * x * x) / ((1.0 + x * x) * (1.0 + x * x)) / V;
    case QS_DRYDEN_P: {
        const double b = (double)p->span_b, Lw = (double)p->L_w * (is_1797 ? 2.0 : 1.0);
        const double s2w = (double)p->sigma_w * (double)p->sigma_w, y = 4.0 * b * w / (PI_D * V);
        if (!span_ok(p))
            return 0.0;
        return s2w * 0.8 / V * pow(PI_D / (4.0 * b), 1.0 / 3.0) / pow(Lw, 2.0 / 3.0) / (1.0 + y * y);
    }
    case QS_DRYDEN_Q:
    case QS_DRYDEN_R: {
        const double b = (double)p->span_b;
        const double y = (component == QS_DRYDEN_Q ? 4.0 : 3.0) * b * w / (PI_D * V);
        if (!span_ok(p))
            return 0.0;
        return W * W / (1.0 + y * y)
               * qs_dryden_psd(p, component == QS_DRYDEN_Q ? QS_DRYDEN_W : QS_DRYDEN_V, airspeed, omega_rad_s);
    }
    default:
        return 0.0;
    }
}

double qs_dryden_sigma(const qs_dryden_params *p, int component)
{
    qs_real g[6];
    double k;
    if (component < 0 || component > 5)
        return 0.0;
    output_gains(p, g);
    if (component <= QS_DRYDEN_P)
        return fabs((double)g[component]);
    if (!span_ok(p))
        return 0.0;
    /* var(c.z - y) = 1 - p_yy = (3k + 2) / (2 (k+1)^2) */
    k = (double)rate_ratio(p, component);
    return fabs((double)g[component]) * sqrt((3.0 * k + 2.0) / (2.0 * (k + 1.0) * (k + 1.0)));
}

double qs_dryden_time_constant(const qs_dryden_params *p, int component, double airspeed)
{
    const double V = (double)qs_dryden_airspeed(p, (qs_real)airspeed);
    const double b = (double)p->span_b;
    switch (component) {
    case QS_DRYDEN_U:
    case QS_DRYDEN_V:
    case QS_DRYDEN_W: return (double)length_eff(p, component) / V;
    case QS_DRYDEN_P:
    case QS_DRYDEN_Q: return 4.0 * b / (PI_D * V);
    case QS_DRYDEN_R: return 3.0 * b / (PI_D * V);
    default: return 0.0;
    }
}

/* Zero an n x n block stored with leading dimension n. */
static void zero9(double M[9])
{
    int i;
    for (i = 0; i < 9; ++i)
        M[i] = 0.0;
}

int qs_dryden_model(const qs_dryden_params *p, int component, double airspeed,
                    double A[9], double B[3], double C[3])
{
    const double V = (double)qs_dryden_airspeed(p, (qs_real)airspeed);
    qs_real g[6];
    double T, Tr;
    if (component < 0 || component > 5 || (component >= QS_DRYDEN_P && !span_ok(p)))
        return 0;
    output_gains(p, g);
    zero9(A);
    B[0] = B[1] = B[2] = C[0] = C[1] = C[2] = 0.0;
    if (component == QS_DRYDEN_U || component == QS_DRYDEN_P) {
        T = qs_dryden_time_constant(p, component, airspeed);
        A[0] = -1.0 / T;
        B[0] = sqrt(2.0 / T);
        C[0] = (double)g[component];
        return 1;
    }
    T = (double)length_eff(p, component) / V;   /* the v or w filter */
    A[0] = 0.0;
    A[1] = 1.0 / T;
    if (component == QS_DRYDEN_V || component == QS_DRYDEN_W) {
        A[2] = -1.0 / T;
        A[3] = -2.0 / T;
        B[1] = 2.0 / sqrt(T);
        C[0] = (double)g[component] * (double)C1;
        C[1] = (double)g[component] * (double)C2;
        return 2;
    }
    Tr = qs_dryden_time_constant(p, component, airspeed);
    A[3] = -1.0 / T;
    A[4] = -2.0 / T;
    A[6] = (double)C1 / Tr;
    A[7] = (double)C2 / Tr;
    A[8] = -1.0 / Tr;
    B[1] = 2.0 / sqrt(T);
    C[0] = (double)g[component] * (double)C1;
    C[1] = (double)g[component] * (double)C2;
    C[2] = -(double)g[component];
    return 3;
}

int qs_dryden_stationary_cov(const qs_dryden_params *p, int component, double P[9])
{
    qs_real P3[9];
    int i;
    zero9(P);
    switch (component) {
    case QS_DRYDEN_U:
        P[0] = 1.0;
        return 1;
    case QS_DRYDEN_P:
        if (!span_ok(p))
            return 0;
        P[0] = 1.0;
        return 1;
    case QS_DRYDEN_V:
    case QS_DRYDEN_W:
        P[0] = P[3] = 1.0;
        return 2;
    case QS_DRYDEN_Q:
    case QS_DRYDEN_R:
        if (!span_ok(p))
            return 0;
        rate_stationary(rate_ratio(p, component), P3);
        for (i = 0; i < 9; ++i)
            P[i] = (double)P3[i];
        return 3;
    default:
        return 0;
    }
}

int qs_dryden_transition(const qs_dryden_params *p, int component, double airspeed, double dt,
                         double Phi[9], double Q[9])
{
    const qs_real V = qs_dryden_airspeed(p, (qs_real)airspeed);
    const qs_real h = dt > 0.0 ? (qs_real)dt : QS_R(0.0);
    qs_real phi1, q1, phi2[4], q2[3], Phi3[9], Q3[9];
    int i;
    zero9(Phi);
    zero9(Q);
    switch (component) {
    case QS_DRYDEN_U:
    case QS_DRYDEN_P:
        if (component == QS_DRYDEN_P && !span_ok(p))
            return 0;
        first_order_transition(component == QS_DRYDEN_U ? theta_of(p, QS_DRYDEN_U, V, h)
                                                        : V * h * QS_PI / (QS_R(4.0) * p->span_b),
                               &phi1, &q1);
        Phi[0] = (double)phi1;
        Q[0] = (double)q1;
        return 1;
    case QS_DRYDEN_V:
    case QS_DRYDEN_W:
        second_order_transition(theta_of(p, component, V, h), phi2, q2);
        for (i = 0; i < 4; ++i)
            Phi[i] = (double)phi2[i];
        Q[0] = (double)q2[0];
        Q[1] = Q[2] = (double)q2[1];
        Q[3] = (double)q2[2];
        return 2;
    case QS_DRYDEN_Q:
    case QS_DRYDEN_R:
        if (!span_ok(p))
            return 0;
        rate_transition(rate_ratio(p, component),
                        theta_of(p, component == QS_DRYDEN_Q ? QS_DRYDEN_W : QS_DRYDEN_V, V, h), Phi3, Q3);
        for (i = 0; i < 9; ++i) {
            Phi[i] = (double)Phi3[i];
            Q[i] = (double)Q3[i];
        }
        return 3;
    default:
        return 0;
    }
}

double qs_dryden_propagated_variance(const qs_dryden_params *p, int component, double airspeed,
                                     double dt)
{
    double A[9], B[3], C[3], P[9], Phi[9], Q[9], PP[9], var = 0.0;
    int n, i, j, k, l;
    n = qs_dryden_model(p, component, airspeed, A, B, C);
    if (n == 0)
        return 0.0;
    qs_dryden_stationary_cov(p, component, P);
    qs_dryden_transition(p, component, airspeed, dt, Phi, Q);
    for (i = 0; i < n; ++i)   /* PP = Phi P Phi^T + Q */
        for (j = 0; j < n; ++j) {
            double s = Q[i * n + j];
            for (k = 0; k < n; ++k)
                for (l = 0; l < n; ++l)
                    s += Phi[i * n + k] * P[k * n + l] * Phi[j * n + l];
            PP[i * n + j] = s;
        }
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j)
            var += C[i] * PP[i * n + j] * C[j];
    return var;
}

/* ------------------------------------------------------------------ discrete gust */

/* 1-cosine gust: A/2 (1 - cos(2 pi (t - t0) / T)) on [t0, t0 + T], 0 elsewhere. */
void qs_gust_eval(const qs_gust *g, qs_real t, qs_real out[3])
{
    qs_real shape = QS_R(0.0);
    int i;
    if (g->duration > QS_R(0.0) && t >= g->t_start && t <= g->t_start + g->duration)
        shape = QS_R(0.5) * (QS_R(1.0) - QS_COS(QS_R(2.0) * QS_PI * (t - g->t_start) / g->duration));
    for (i = 0; i < 3; ++i)
        out[i] = g->amplitude[i] * shape;
}
