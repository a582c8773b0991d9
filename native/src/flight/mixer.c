/* mixer.c - the allocation of a rotor layout and rotor-speed commands from a collective thrust and
 * a body moment (quadsmc_flight.h), with two saturation rules.
 *
 * Allocation (RotorPy's f_to_TM): (T, M_x, M_y, M_z) = A f, f the rotor thrusts, column i of A
 * = (1, y_i, -x_i, dir_i k_m / k_eta) (the moment of a thrust f_i e_z at r_i is r_i x f_i e_z =
 * f_i (y_i, -x_i, 0); the drag torque of rotor i is dir_i k_m w_i^2 = dir_i (k_m / k_eta) f_i).
 * Its right inverse A^+ = A^T (A A^T)^-1 (A^-1 for four rotors) gives the thrusts
 * f = A^+ (T, M); with the columns a_T, a_x, a_y, a_z of A^+:
 *     f = f_rp + f_yaw,  f_rp = T a_T + M_x a_x + M_y a_y,  f_yaw = M_z a_z.
 *
 * QS_SATURATION_CLIP (RotorPy's get_cmd_motor_speeds for cmd_ctbm, then the plant's clip):
 *     w_i = sgn(f_i) sqrt(|f_i| / k_eta), clipped to [speed_min, speed_max];
 *     saturated when a clip changed a value.
 *
 * QS_SATURATION_PRIORITIZED (the default; roll and pitch first, then the collective thrust, and
 * yaw given up first, after PX4's sequential desaturation), in thrust space with
 * f_min = k_eta speed_min^2 and f_max = k_eta speed_max^2; "fits" means every
 * f_i in [f_min, f_max]:
 *   1. f = f_rp + f_yaw fits: done (not saturated).
 *   2. Roll, pitch and thrust: if f_rp fits, keep it. Otherwise shift the collective thrust along
 *      a_T, f_rp + delta a_T, by the delta of least |delta| that fits; the thrust may fall or rise
 *      (PX4's MC_AIRMODE 0 only lowers it; raising it too keeps the roll and pitch authority at
 *      low thrust, at the cost of a climb). If no delta fits (the roll-pitch moment alone spans
 *      more than f_max - f_min), scale roll and pitch together by the largest s in [0, 1] for
 *      which some delta fits, T a_T + delta a_T + s (M_x a_x + M_y a_y), and take the delta of
 *      least |delta| there (the one thrust that fits, up to rounding). Scaling both by one factor
 *      keeps the direction of the roll-pitch moment.
 *   3. Yaw: add lambda f_yaw with the largest lambda in [0, 1] for which the result still fits
 *      (0 when none does); yaw never costs roll, pitch or thrust.
 *   w_i = sqrt(f_i / k_eta); saturated when lambda < 1, delta != 0 or s < 1.
 * A layout whose thrust column cannot fit at any thrust (possible only with speed_min > 0 and
 * unequal thrust shares) gets s = 0, the middle of its delta bounds, no yaw, and a final clip.
 * Non-finite commands give non-finite speeds (the caller's domain guard reports them).
 *
 * qs_mixer_allocate is lanes/mixer_lane.h at one lane (the clip, and step 1 of the prioritized
 * rule, are written once over lanes for the lane kernels); steps 2 and 3 are qs_mixer_desaturate
 * below, which the lanes call one flight at a time. */
#include "flight_internal.h"
#include "../lanes/mixer_lane.h"

/* inverse of a 4x4 matrix (M is not changed) by Gauss-Jordan elimination with partial pivoting; returns -1 when a
 * pivot is below tolerance times the largest entry of M (numerically singular). */
static int invert4(qs_real M[4][4], qs_real inverse[4][4], qs_real tolerance)
{
    qs_real a[4][8], largest = 0;
    int r, c, k;
    for (r = 0; r < 4; ++r)
        for (c = 0; c < 4; ++c) {
            a[r][c] = M[r][c];
            a[r][c + 4] = (qs_real)(r == c);
            if (QS_FABS(M[r][c]) > largest)
                largest = QS_FABS(M[r][c]);
        }
    if (!(largest > 0))
        return -1;
    for (c = 0; c < 4; ++c) {
        int pivot = c;
        qs_real p;
        for (r = c + 1; r < 4; ++r)
            if (QS_FABS(a[r][c]) > QS_FABS(a[pivot][c]))
                pivot = r;
        if (!(QS_FABS(a[pivot][c]) > tolerance * largest))
            return -1;
        if (pivot != c)
            for (k = 0; k < 8; ++k) {
                const qs_real t = a[c][k];
                a[c][k] = a[pivot][k];
                a[pivot][k] = t;
            }
        p = 1 / a[c][c];
        for (k = 0; k < 8; ++k)
            a[c][k] *= p;
        for (r = 0; r < 4; ++r)
            if (r != c) {
                const qs_real factor = a[r][c];
                for (k = 0; k < 8; ++k)
                    a[r][k] -= factor * a[c][k];
            }
    }
    for (r = 0; r < 4; ++r)
        for (c = 0; c < 4; ++c)
            inverse[r][c] = a[r][c + 4];
    return 0;
}

int qs_mixer_init(qs_mixer *mixer, const qs_rotor_layout *layout, qs_real k_eta, qs_real k_m,
                  qs_real speed_min, qs_real speed_max, int saturation)
{
    /* pivots below this (relative, after equilibrating the rows of A) mean no right inverse */
    const qs_real tolerance = 1000 * QS_EPSILON;
    qs_real scaled[4][8], gram[4][4], gram_inverse[4][4], row_scale[4];
    int n, i, r, c;
    if (mixer == NULL || layout == NULL)
        return -1;
    n = layout->n_rotors;
    if (n < 4 || n > QS_MAX_ROTORS || !(k_eta > 0) || !(k_m > 0) || !isfinite(k_eta)
        || !isfinite(k_m) || !(speed_min >= 0) || !(speed_max > speed_min) || !isfinite(speed_max)
        || (saturation != QS_SATURATION_PRIORITIZED && saturation != QS_SATURATION_CLIP))
        return -1;
    for (i = 0; i < n; ++i)
        if (!isfinite(layout->position[i][0]) || !isfinite(layout->position[i][1])
            || (layout->direction[i] != 1 && layout->direction[i] != -1))
            return -1;
    for (r = 0; r < 4; ++r)
        for (i = 0; i < QS_MAX_ROTORS; ++i) {
            mixer->allocation[r][i] = 0;
            mixer->inverse[i][r] = 0;
        }
    for (i = 0; i < n; ++i) {
        mixer->allocation[0][i] = 1;
        mixer->allocation[1][i] = layout->position[i][1];
        mixer->allocation[2][i] = -layout->position[i][0];
        mixer->allocation[3][i] = layout->direction[i] * (k_m / k_eta);
    }
    /* A = D S with D = diag(row_scale) and rows of S of largest entry 1; A^+ = S^+ D^-1, and
     * S^+ = S^-1 (n = 4) or S^T (S S^T)^-1 */
    for (r = 0; r < 4; ++r) {
        row_scale[r] = 0;
        for (i = 0; i < n; ++i)
            if (QS_FABS(mixer->allocation[r][i]) > row_scale[r])
                row_scale[r] = QS_FABS(mixer->allocation[r][i]);
        if (!(row_scale[r] > 0))
            return -1;
        for (i = 0; i < n; ++i)
            scaled[r][i] = mixer->allocation[r][i] / row_scale[r];
    }
    if (n == 4) {
        qs_real square[4][4];
        for (r = 0; r < 4; ++r)
            for (c = 0; c < 4; ++c)
                square[r][c] = scaled[r][c];
        if (invert4(square, gram_inverse, tolerance) != 0)
            return -1;
        for (i = 0; i < 4; ++i)
            for (c = 0; c < 4; ++c)
                mixer->inverse[i][c] = gram_inverse[i][c] / row_scale[c];
    } else {
        for (r = 0; r < 4; ++r)
            for (c = 0; c < 4; ++c) {
                qs_real sum = 0;
                for (i = 0; i < n; ++i)
                    sum += scaled[r][i] * scaled[c][i];
                gram[r][c] = sum;
            }
        if (invert4(gram, gram_inverse, tolerance) != 0)
            return -1;
        for (i = 0; i < n; ++i)
            for (c = 0; c < 4; ++c) {
                qs_real sum = 0;
                for (r = 0; r < 4; ++r)
                    sum += scaled[r][i] * gram_inverse[r][c];
                mixer->inverse[i][c] = sum / row_scale[c];
            }
    }
    mixer->n_rotors = n;
    mixer->k_eta = k_eta;
    mixer->speed_min = speed_min;
    mixer->speed_max = speed_max;
    mixer->saturation = saturation;
    return 0;
}

static qs_real clamp(qs_real v, qs_real lo, qs_real hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

static qs_real larger(qs_real a, qs_real b)
{
    return a > b ? a : b;
}

static qs_real smaller(qs_real a, qs_real b)
{
    return a < b ? a : b;
}

/* The interval [lo, hi] of t for which every f_i + t d_i lies in [f_min, f_max]; returns 0 when
 * it is empty (lo and hi are then both 0 when a rotor with d_i = 0 does not fit). */
static int fitting_interval(int n, const qs_real f[8], const qs_real d[8], qs_real f_min,
                            qs_real f_max, qs_real *lo, qs_real *hi)
{
    qs_real a = -(qs_real)INFINITY, b = (qs_real)INFINITY;
    int i;
    for (i = 0; i < n; ++i) {
        if (d[i] > 0) {
            a = larger(a, (f_min - f[i]) / d[i]);
            b = smaller(b, (f_max - f[i]) / d[i]);
        } else if (d[i] < 0) {
            a = larger(a, (f_max - f[i]) / d[i]);
            b = smaller(b, (f_min - f[i]) / d[i]);
        } else if (!(f[i] >= f_min && f[i] <= f_max)) {
            *lo = *hi = 0;
            return 0;
        }
    }
    *lo = a;
    *hi = b;
    return a <= b;
}

/* The largest s in [0, 1] for which some delta makes base + delta a + s r fit (step 2 of the
 * rule): each rotor bounds delta from below by L_i(s) and from above by U_i(s), both affine in s,
 * and a delta exists iff L_i(s) <= U_j(s) for every pair, each an inequality alpha s <= beta.
 * Returns -1 when no s in [0, 1] fits. */
static qs_real largest_roll_pitch_scale(int n, const qs_real base[8], const qs_real a[8],
                                        const qs_real r[8], qs_real f_min, qs_real f_max)
{
    qs_real lo_p[8], lo_q[8], hi_p[8], hi_q[8];   /* L_i(s) = lo_p + lo_q s, U_i = hi_p + hi_q s */
    qs_real s_lo = 0, s_hi = 1;
    int i, j, m = 0;
    for (i = 0; i < n; ++i) {
        if (a[i] != 0) {
            const qs_real first = (f_min - base[i]) / a[i], second = (f_max - base[i]) / a[i];
            lo_p[m] = a[i] > 0 ? first : second;
            hi_p[m] = a[i] > 0 ? second : first;
            lo_q[m] = hi_q[m] = -r[i] / a[i];
            ++m;
        } else {
            /* f_min - base_i <= s r_i <= f_max - base_i */
            const qs_real low = f_min - base[i], high = f_max - base[i];
            if (r[i] > 0) {
                s_lo = larger(s_lo, low / r[i]);
                s_hi = smaller(s_hi, high / r[i]);
            } else if (r[i] < 0) {
                s_lo = larger(s_lo, high / r[i]);
                s_hi = smaller(s_hi, low / r[i]);
            } else if (!(low <= 0 && high >= 0)) {
                return -1;
            }
        }
    }
    for (i = 0; i < m; ++i)
        for (j = 0; j < m; ++j) {
            const qs_real alpha = lo_q[i] - hi_q[j], beta = hi_p[j] - lo_p[i];
            if (alpha > 0)
                s_hi = smaller(s_hi, beta / alpha);
            else if (alpha < 0)
                s_lo = larger(s_lo, beta / alpha);
            else if (beta < 0)
                return -1;
        }
    return s_lo <= s_hi ? s_hi : -1;
}

/* Steps 2 and 3 of QS_SATURATION_PRIORITIZED (see the top of the file) for a command whose
 * f = rpt + yaw does not fit; step 1 and its parts are computed by the caller (lanes/mixer_lane.h,
 * flight_internal.h). Returns 1 when anything was given up. */
int qs_mixer_desaturate(int n, qs_real f_min, qs_real f_max, const qs_real a[8],
                        const qs_real base[8], const qs_real rp[8], qs_real rpt[8],
                        const qs_real yaw[8], qs_real f[8])
{
    qs_real lo, hi, delta = 0, scale = 1, lambda = 1;
    int i, fits_rp = 1, fallback = 0;
    for (i = 0; i < n; ++i)
        fits_rp = fits_rp && rpt[i] >= f_min && rpt[i] <= f_max;
    if (!fits_rp) {
        if (fitting_interval(n, rpt, a, f_min, f_max, &lo, &hi)) {
            delta = clamp(0, lo, hi);   /* the least |delta| */
        } else {
            scale = largest_roll_pitch_scale(n, base, a, rp, f_min, f_max);
            if (scale < 0) {
                scale = 0;
                fallback = 1;
            }
            for (i = 0; i < n; ++i)
                rpt[i] = base[i] + scale * rp[i];
            /* at the largest scale the interval is one point, or inverted by rounding */
            fitting_interval(n, rpt, a, f_min, f_max, &lo, &hi);
            delta = lo <= hi ? clamp(0, lo, hi) : (lo + hi) / 2;
        }
        for (i = 0; i < n; ++i)   /* the clip removes what rounding left outside */
            rpt[i] = clamp(rpt[i] + delta * a[i], f_min, f_max);
    }
    lambda = fallback ? 0 : (fitting_interval(n, rpt, yaw, f_min, f_max, &lo, &hi)
                             ? clamp(hi, 0, 1) : 0);
    for (i = 0; i < n; ++i)
        f[i] = clamp(rpt[i] + lambda * yaw[i], f_min, f_max);
    return lambda < 1 || delta != 0 || scale < 1 || fallback;
}

/* Both rules over lanes (lanes/mixer_lane.h), here at one lane. */
int qs_mixer_allocate(const qs_mixer *mixer, qs_real thrust, const qs_real moment[3],
                      qs_real speed_command[8])
{
    return qs_lane_mixer_allocate(mixer, thrust, moment, speed_command);
}
