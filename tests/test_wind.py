"""Dryden turbulence, the 1-cosine gust and wind in the closed loop, through the cffi layer and the
CLI, against the VALIDATION PLAN of dryden.md (shared docs).

Conventions used below (dryden.md):
- Phi(omega) is the one-sided spectrum per rad/s: it integrates to sigma^2 over [0, inf).
- qs_dryden_model gives dx = A x dt + B dW with unit-intensity W (E[dW dW] = dt), y = C x. The
  two-sided output spectrum per rad/s of that system is S(omega) = |C (j omega I - A)^-1 B|^2 and
  var = (1/2pi) int_-inf^inf S = (1/pi) int_0^inf S, so the one-sided Phi is S / pi:
  |G(j omega)|^2 / pi = Phi(omega).
- Welch returns the one-sided PSD per Hz: S_Hz(f) = 2 pi Phi(2 pi f).
- Variances are the mean of y^2 (the mean is known to be zero).
Settings: S1 (physical) h = 10 m, light, V = 5 m/s; S2 (test-friendly) sigma = 1, L_u = L_v = 10 m,
L_w = 2 m, V = 10 m/s. The tolerances are the plan's (each at least four standard deviations wide);
seeds are fixed so the file is deterministic.
"""
from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.linalg import expm, solve_continuous_lyapunov

from conftest import run_cli

from quadsmc import core, wind
from quadsmc._core import ffi, lib
from quadsmc.params import W20_BY_INTENSITY, Turbulence
from quadsmc.scenario import ScenarioError, load_scenario
from quadsmc.simulate import simulate

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
U, V, W, P, Q, R = range(6)
UVW = (U, V, W)
NAMES = "uvwpqr"
DT = 0.01                 # s, the plan's step
DURATION = 600.0          # s per run

LIGHT = W20_BY_INTENSITY["light"]   # 15 kt
S2 = Turbulence(enabled=True, parameters="explicit", sigma_u=1.0, sigma_v=1.0, sigma_w=1.0,
                L_u=10.0, L_v=10.0, L_w=2.0)
S2_V = 10.0
S1 = Turbulence(enabled=True, parameters="altitude", altitude=10.0, w20=LIGHT)
S1_V = 5.0


def c_params(standard=lib.QS_MIL_F_8785C, sigma=(1.0, 1.0, 1.0), length=(10.0, 10.0, 2.0),
             span=0.5, rates=1):
    p = ffi.new("qs_dryden_params *")
    lib.qs_dryden_params_default(p)
    p.standard = standard
    p.sigma_u, p.sigma_v, p.sigma_w = sigma
    p.L_u, p.L_v, p.L_w = length
    p.span_b = span
    p.enable_rates = rates
    return p


def s1_params():
    p = core.dryden_params(S1)
    p.span_b, p.enable_rates = 0.5, 1
    return p


def _square(buf, n):
    return np.array(ffi.unpack(buf, n * n)).reshape(n, n)


def model(p, comp, airspeed):
    A, B, C = ffi.new("double[9]"), ffi.new("double[3]"), ffi.new("double[3]")
    n = lib.qs_dryden_model(p, comp, airspeed, A, B, C)
    assert n in (1, 2, 3)
    return _square(A, n), np.array(ffi.unpack(B, n)), np.array(ffi.unpack(C, n))


def transition(p, comp, airspeed, dt):
    Phi, Qd = ffi.new("double[9]"), ffi.new("double[9]")
    n = lib.qs_dryden_transition(p, comp, airspeed, dt, Phi, Qd)
    assert n in (1, 2, 3)
    return _square(Phi, n), _square(Qd, n)


def stationary(p, comp):
    Pm = ffi.new("double[9]")
    n = lib.qs_dryden_stationary_cov(p, comp, Pm)
    return _square(Pm, n)


def psd_hz(p, comp, airspeed):
    """One-sided PSD per Hz of the standard's formula (scalar function of f)."""
    return lambda f: 2 * math.pi * lib.qs_dryden_psd(p, comp, airspeed, 2 * math.pi * f)


PARAM_SETS = {
    "S1-8785C": (s1_params, S1_V),
    "S2-8785C": (lambda: c_params(), S2_V),
    "S2-1797": (lambda: c_params(lib.QS_MIL_HDBK_1797, length=(10.0, 5.0, 1.0)), S2_V),
}


# =========================================================================== 1. deterministic

@pytest.mark.parametrize("name", PARAM_SETS)
def test_propagated_variance_is_sigma_squared(name):
    """C (Phi P Phi^T + Q_d) C^T = sigma^2 within 1e-12 for dt 1e-4 .. 1 s (all six outputs)."""
    make, airspeed = PARAM_SETS[name]
    p = make()
    worst = 0.0
    for comp in range(6):
        sigma2 = lib.qs_dryden_sigma(p, comp) ** 2
        assert sigma2 > 0
        if comp in UVW:
            assert sigma2 == pytest.approx([p.sigma_u, p.sigma_v, p.sigma_w][comp] ** 2, rel=1e-15)
        for airspeed_i in (1.0, airspeed, 37.0):
            for dt in np.logspace(-4, 0, 9):
                var = lib.qs_dryden_propagated_variance(p, comp, airspeed_i, dt)
                worst = max(worst, abs(var - sigma2) / sigma2)
    assert worst < 1e-12, worst


@pytest.mark.parametrize("name", PARAM_SETS)
def test_stationary_covariance_solves_lyapunov_and_gives_sigma(name):
    """Independent of the C code's own algebra: P solves A P + P A^T + B B^T = 0 and C P C^T
    = sigma^2 (the stationary start of the filters is the stationary law)."""
    make, airspeed = PARAM_SETS[name]
    p = make()
    for comp in range(6):
        A, B, C = model(p, comp, airspeed)
        Pc = stationary(p, comp)
        P_ref = solve_continuous_lyapunov(A, -np.outer(B, B))
        np.testing.assert_allclose(Pc, P_ref, rtol=1e-10, atol=1e-12, err_msg=NAMES[comp])
        assert C @ Pc @ C == pytest.approx(lib.qs_dryden_sigma(p, comp) ** 2, rel=1e-12)


@pytest.mark.parametrize("name", PARAM_SETS)
def test_transition_is_exact_discretisation(name):
    """Phi = expm(A dt) and Q_d = int_0^dt expm(A s) B B^T expm(A^T s) ds (Van Loan, done here
    with scipy) for the dt range of the plan, and Phi(dt)^10 = Phi(10 dt)."""
    make, airspeed = PARAM_SETS[name]
    p = make()
    for comp in range(6):
        A, B, _ = model(p, comp, airspeed)
        n = len(B)
        for dt in np.logspace(-3, 0, 7):
            Phi, Qd = transition(p, comp, airspeed, dt)
            Phi_ref = expm(A * dt)
            if np.abs(A * dt).sum(axis=0).max() < 2:   # Van Loan: fine while expm(-A dt) is small
                big = np.zeros((2 * n, 2 * n))
                big[:n, :n], big[:n, n:], big[n:, n:] = -A, np.outer(B, B), A.T
                E = expm(big * dt)
                np.testing.assert_allclose(E[n:, n:].T, Phi_ref, rtol=1e-12, atol=1e-15)
                Q_ref = Phi_ref @ E[:n, n:]
            else:   # large steps: Q_d = P - Phi P Phi^T with P from the Lyapunov equation
                P_ref = solve_continuous_lyapunov(A, -np.outer(B, B))
                Q_ref = P_ref - Phi_ref @ P_ref @ Phi_ref.T
            np.testing.assert_allclose(Phi, Phi_ref, rtol=1e-9, atol=1e-13,
                                       err_msg=f"{NAMES[comp]} Phi dt={dt}")
            np.testing.assert_allclose(Qd, Q_ref, rtol=1e-8, atol=1e-13,
                                       err_msg=f"{NAMES[comp]} Q dt={dt}")
        for dt in (1e-4, 1e-3, 1e-2, 0.1):
            Phi1, _ = transition(p, comp, airspeed, dt)
            Phi10, _ = transition(p, comp, airspeed, 10 * dt)
            np.testing.assert_allclose(np.linalg.matrix_power(Phi1, 10), Phi10, rtol=0,
                                       atol=1e-13, err_msg=f"{NAMES[comp]} dt={dt}")


@pytest.mark.parametrize("name", PARAM_SETS)
def test_filter_gain_matches_spectrum(name):
    """|C (jwI - A)^-1 B|^2 / pi = Phi(w) over 1e-4 .. 1e4 rad/s, and Phi integrates to sigma^2.
    A filter driven as H (not sqrt(pi) H) would be off by a factor pi here."""
    make, airspeed = PARAM_SETS[name]
    p = make()
    omegas = np.logspace(-4, 4, 161)
    for comp in range(6):
        A, B, C = model(p, comp, airspeed)
        n = len(B)
        for w in omegas:
            G = C @ np.linalg.solve(1j * w * np.eye(n) - A, B)
            phi = lib.qs_dryden_psd(p, comp, airspeed, w)
            assert abs(G) ** 2 / math.pi == pytest.approx(phi, rel=1e-10), (NAMES[comp], w)
        # integral over omega in [0, inf): substitute omega = tan(x) for the infinite range
        T = lib.qs_dryden_time_constant(p, comp, airspeed)
        total = sum(quad(lambda w: lib.qs_dryden_psd(p, comp, airspeed, w), a, b, limit=400)[0]
                    for a, b in ((0, 1 / T), (1 / T, 100 / T), (100 / T, np.inf)))
        assert total == pytest.approx(lib.qs_dryden_sigma(p, comp) ** 2, rel=1e-6), NAMES[comp]


def test_8785c_and_1797_spectra_identical_with_own_lengths():
    """With its own lengths (1797: L_v, L_w halved) each standard gives the same spectrum, the
    same transition and therefore the same series; mixing lengths doubles the time constant."""
    a = c_params(lib.QS_MIL_F_8785C, sigma=(1.3, 1.1, 0.7), length=(40.0, 40.0, 6.0))
    b = c_params(lib.QS_MIL_HDBK_1797, sigma=(1.3, 1.1, 0.7), length=(40.0, 20.0, 3.0))
    for comp in range(6):
        for w in np.logspace(-4, 4, 81):
            pa, pb = lib.qs_dryden_psd(a, comp, 7.0, w), lib.qs_dryden_psd(b, comp, 7.0, w)
            assert pa == pytest.approx(pb, rel=1e-14, abs=0), (NAMES[comp], w)
        assert lib.qs_dryden_time_constant(a, comp, 7.0) == pytest.approx(
            lib.qs_dryden_time_constant(b, comp, 7.0), rel=1e-15)
    mixed = c_params(lib.QS_MIL_HDBK_1797, sigma=(1.3, 1.1, 0.7), length=(40.0, 40.0, 6.0))
    assert lib.qs_dryden_time_constant(mixed, W, 7.0) == pytest.approx(
        2 * lib.qs_dryden_time_constant(a, W, 7.0))
    ta = Turbulence(enabled=True, parameters="explicit", sigma_u=1.3, sigma_v=1.1, sigma_w=0.7,
                    L_u=40.0, L_v=40.0, L_w=6.0, rates=True)
    tb = Turbulence(enabled=True, parameters="explicit", standard="mil-hdbk-1797", sigma_u=1.3,
                    sigma_v=1.1, sigma_w=0.7, L_u=40.0, L_v=20.0, L_w=3.0, rates=True)
    sa = wind.generate(ta, 7.0, DT, 60.0, seed=5)
    sb = wind.generate(tb, 7.0, DT, 60.0, seed=5)
    assert np.array_equal(sa.samples, sb.samples)


# dryden.md reference table (8785C lengths, light): h, L_u = L_v, L_w, sigma_u/sigma_w, sigma_u
REFERENCE_TABLE = [(3.05, 23.05, 3.05, 1.963, 1.515), (10.0, 67.37, 10.0, 1.889, 1.457),
                   (50.0, 202.3, 50.0, 1.593, 1.230), (100.0, 262.8, 100.0, 1.380, 1.065)]


@pytest.mark.parametrize("h, L_uv, L_w, ratio, sigma_u", REFERENCE_TABLE)
def test_low_altitude_reference_table(h, L_uv, L_w, ratio, sigma_u):
    for p in (core.dryden_params(Turbulence(enabled=True, altitude=h, w20=LIGHT)),
              _low_altitude(lib.QS_MIL_F_8785C, h, lib.qs_dryden_w20_from_intensity(
                  lib.QS_TURB_LIGHT))):
        assert p.L_u == pytest.approx(L_uv, rel=1e-3)
        assert p.L_v == pytest.approx(L_uv, rel=1e-3)
        assert p.L_w == pytest.approx(L_w, rel=1e-3)
        assert p.sigma_u / p.sigma_w == pytest.approx(ratio, rel=1e-3)
        assert p.sigma_u == pytest.approx(sigma_u, rel=1e-3)
        assert p.sigma_v == p.sigma_u
        assert p.sigma_w == pytest.approx(0.1 * 7.717, rel=1e-4)
    # MIL-HDBK-1797 at the same height: L_u the same, 2 L_v = L_u, 2 L_w = h
    q = core.dryden_params(Turbulence(enabled=True, altitude=h, w20=LIGHT,
                                      standard="mil-hdbk-1797"))
    assert q.L_u == pytest.approx(L_uv, rel=1e-3)
    assert 2 * q.L_v == pytest.approx(L_uv, rel=1e-3)
    assert 2 * q.L_w == pytest.approx(L_w, rel=1e-3)


def _low_altitude(standard, h, w20):
    p = ffi.new("qs_dryden_params *")
    lib.qs_dryden_params_default(p)
    assert lib.qs_dryden_params_low_altitude(standard, h, w20, p) == lib.QS_DRYDEN_OK
    return p


def test_w20_of_intensities():
    got = [lib.qs_dryden_w20_from_intensity(i)
           for i in (lib.QS_TURB_LIGHT, lib.QS_TURB_MODERATE, lib.QS_TURB_SEVERE)]
    np.testing.assert_allclose(got, [7.717, 15.433, 23.150], atol=6e-4)


# =========================================================================== statistical fixtures

@pytest.fixture(scope="module")
def s2_runs():
    """S2, 16 runs of 600 s at dt = 10 ms (seeds 1000..1015)."""
    return wind.generate(S2, S2_V, DT, DURATION, seed=1000, runs=16)


def mean_square(samples):
    """Mean of y^2 over runs and time, per component: samples[run, k, comp]."""
    return np.einsum("rkc,rkc->c", samples, samples) / (samples.shape[0] * samples.shape[1])


# =========================================================================== 2. variance

def test_variance_s2_one_run(s2_runs):
    """One 600 s run of S2: within 25 % (u), 20 % (v), 10 % (w)."""
    var = mean_square(s2_runs.samples[:1, :, :3])
    err = var / 1.0 - 1
    print(f"S2 one run variance errors u, v, w: {err}")
    assert abs(err[U]) < 0.25 and abs(err[V]) < 0.20 and abs(err[W]) < 0.10, err


def test_variance_s1_64_runs():
    """S1 over 64 runs of 600 s: within 12 % (u), 10 % (v), 5 % (w) of the standard's sigma^2."""
    series = wind.generate(S1, S1_V, DT, DURATION, seed=2000, runs=64)
    p = series.c_params
    assert p.sigma_u == pytest.approx(1.457, rel=1e-3)
    assert p.sigma_w == pytest.approx(0.772, rel=1e-3)
    assert (p.L_u, p.L_w) == (pytest.approx(67.37, rel=1e-3), pytest.approx(10.0, rel=1e-3))
    var = mean_square(series.samples[:, :, :3])
    err = var / np.array([p.sigma_u, p.sigma_v, p.sigma_w]) ** 2 - 1
    print(f"S1 64 runs variance errors u, v, w: {err}")
    assert abs(err[U]) < 0.12 and abs(err[V]) < 0.10 and abs(err[W]) < 0.05, err
    stats = wind.statistics(series)
    for i, name in enumerate("uvw"):
        assert stats["components"][name]["measured_sigma"] == pytest.approx(math.sqrt(var[i]),
                                                                            rel=1e-12)
        assert stats["components"][name]["target_sigma"] == pytest.approx(
            [p.sigma_u, p.sigma_v, p.sigma_w][i], rel=1e-12)


# =========================================================================== 3. PSD

OCTAVES = [((0.05, 0.1), 0.22), ((0.1, 0.2), 0.15), ((0.2, 0.4), 0.12), ((0.4, 0.8), 0.08),
           ((0.8, 1.6), 0.06), ((1.6, 3.2), 0.04), ((0.05, 5.0), 0.035)]


@pytest.mark.parametrize("comp", UVW, ids=list("uvw"))
def test_welch_band_power_s2(s2_runs, comp):
    """Welch (Hann, 81.92 s, 50 %, no detrend) averaged over 16 runs: band power in octaves
    0.05-3.2 Hz within 22/15/12/8/6/4 % and 0.05-5 Hz within 3.5 %. The analytic power is
    integrated over the span the summed bins cover (first centre - df/2 .. last centre + df/2)."""
    fs = 1 / s2_runs.dt
    f, pxx = wind.welch_psd(s2_runs, comp)
    df = f[1] - f[0]
    assert df == pytest.approx(1 / 81.92, rel=1e-12)
    S = psd_hz(s2_runs.c_params, comp, S2_V)
    np.testing.assert_allclose(wind.analytic_psd_hz(s2_runs, comp, f[1:50]),
                               [S(x) for x in f[1:50]], rtol=1e-14)
    errors = []
    for (lo, hi), tol in OCTAVES:
        assert hi <= fs / 20 + 1e-12          # aliasing limit of the plan
        sel = (f >= lo) & (f < hi)
        assert sel.sum() >= 4
        measured = pxx[sel].sum() * df
        analytic = quad(S, f[sel][0] - df / 2, f[sel][-1] + df / 2, limit=200)[0]
        err = measured / analytic - 1
        errors.append(err)
        assert abs(err) < tol, ((lo, hi), err, tol)
    print(f"{NAMES[comp]} band errors: " + ", ".join(f"{e:+.4f}" for e in errors))


def test_welch_detects_unscaled_psd(s2_runs):
    """The band test has teeth: the spectrum of a filter driven by unit-intensity noise without the
    sqrt(pi) factor (power / pi) fails every band."""
    f, pxx = wind.welch_psd(s2_runs, W)
    df = f[1] - f[0]
    S = psd_hz(s2_runs.c_params, W, S2_V)
    sel = (f >= 0.05) & (f < 5.0)
    analytic = quad(S, f[sel][0] - df / 2, f[sel][-1] + df / 2, limit=200)[0]
    assert abs(pxx[sel].sum() * df / math.pi / analytic - 1) > 0.5


# =========================================================================== 4. autocorrelation

def test_autocorrelation_w_s2(s2_runs):
    """rho(0.5 T_w) = 0.455 +- 0.012, rho(T_w) = 0.184 +- 0.015, |rho(2 T_w)| < 0.015, T_w = L_w/V.
    (A first-order w model would give exp(-1) = 0.368 at T_w.)"""
    w = s2_runs.samples[:, :, W]
    T_w = S2.L_w / S2_V
    assert lib.qs_dryden_time_constant(s2_runs.c_params, W, S2_V) == pytest.approx(T_w)
    m2 = np.mean(w * w)
    rho = {}
    for mult in (0.5, 1.0, 2.0):
        lag = int(round(mult * T_w / DT))
        assert lag * DT == pytest.approx(mult * T_w)
        rho[mult] = np.mean(w[:, :-lag] * w[:, lag:]) / m2
        xi = S2_V * mult * T_w
        theory = (1 - xi / (2 * S2.L_w)) * math.exp(-xi / S2.L_w)
        assert theory == pytest.approx({0.5: 0.455, 1.0: 0.184, 2.0: 0.0}[mult], abs=5e-4)
    print(f"rho(0.5 T_w, T_w, 2 T_w) = {rho[0.5]:.4f}, {rho[1.0]:.4f}, {rho[2.0]:.4f}")
    assert abs(rho[0.5] - 0.455) < 0.012
    assert abs(rho[1.0] - 0.184) < 0.015
    assert abs(rho[2.0]) < 0.015


# =========================================================================== 5. dt independence

def _s2_variance(dt, seed, runs=16):
    """Mean square of u, v, w over `runs` runs of 600 s, one run in memory at a time."""
    p = core.dryden_params(S2)
    n = int(round(DURATION / dt)) + 1
    buf = np.empty((n, 6))
    st = ffi.new("qs_dryden_state *")
    acc = np.zeros(3)
    for r in range(runs):
        lib.qs_dryden_init(st, p, seed + r)
        lib.qs_dryden_generate(st, p, S2_V, dt, n, ffi.cast("qs_real *", ffi.from_buffer(buf)))
        acc += np.einsum("kc,kc->c", buf[:, :3], buf[:, :3])
    return acc / (runs * n)


def test_dt_independence_s2():
    """S2 at dt = 10, 2 and 1 ms, 16 independent runs each: the variances agree within 9 % (u) and
    3 % (w) (and each is near sigma^2 = 1). A missing sqrt(dt) would differ by a factor of ten."""
    var = np.array([_s2_variance(dt, seed) for dt, seed in ((0.01, 3000), (0.002, 3100),
                                                            (0.001, 3200))])
    print(f"S2 variances (rows dt = 10, 2, 1 ms; columns u, v, w):\n{var}")
    spread = var.max(axis=0) / var.min(axis=0) - 1
    assert spread[U] < 0.09 and spread[W] < 0.03, spread
    assert np.all(np.abs(var[:, [U, W]] - 1) < [0.09, 0.03])


# ====================================================================== 6. reproducibility, edges

def test_same_seed_bit_identical_other_seed_differs():
    a = wind.generate(S1, S1_V, DT, 120.0, seed=42, runs=2)
    b = wind.generate(S1, S1_V, DT, 120.0, seed=42, runs=2)
    c = wind.generate(S1, S1_V, DT, 120.0, seed=43, runs=1)
    assert np.array_equal(a.samples, b.samples)
    # runs use seeds seed, seed + 1: run 1 of seed 42 is run 0 of seed 43
    assert np.array_equal(a.samples[1], c.samples[0])
    for comp in UVW:
        assert not np.any(a.samples[0, :, comp] == c.samples[0, :, comp])
    # another dt is another series (same streams, other transition)
    d = wind.generate(S1, S1_V, 2 * DT, 120.0, seed=42)
    assert not np.array_equal(a.samples[0, ::2][:d.samples.shape[1]], d.samples[0])


def test_rates_leave_uvw_bit_identical():
    off = wind.generate(S1, S1_V, DT, 120.0, seed=9)
    on = wind.generate(dataclasses.replace(S1, rates=True), S1_V, DT, 120.0, seed=9)
    assert np.array_equal(off.samples[..., :3], on.samples[..., :3])
    assert np.all(off.samples[..., 3:] == 0)
    assert np.all(np.std(on.samples[0, :, 3:], axis=0) > 0)
    assert on.components == tuple("uvwpqr") and off.components == tuple("uvw")


def test_rates_switched_on_mid_run_leave_uvw_bit_identical():
    p_off, p_on = c_params(rates=0), c_params(rates=0)
    sa, sb = ffi.new("qs_dryden_state *"), ffi.new("qs_dryden_state *")
    lib.qs_dryden_init(sa, p_off, 77)
    lib.qs_dryden_init(sb, p_on, 77)
    out_a, out_b = ffi.new("qs_real[6]"), ffi.new("qs_real[6]")
    ya, yb = [], []
    for k in range(4000):
        if k == 1500:
            p_on.enable_rates = 1
        lib.qs_dryden_step(sa, p_off, S2_V, DT, out_a)
        lib.qs_dryden_step(sb, p_on, S2_V, DT, out_b)
        ya.append(list(out_a))
        yb.append(list(out_b))
    ya, yb = np.array(ya), np.array(yb)
    assert np.array_equal(ya[:, :3], yb[:, :3])
    assert np.all(yb[:1500, 3:] == 0) and np.all(np.std(yb[1500:, 3:], axis=0) > 0)


def test_airspeed_zero_is_floored_and_finite():
    """V = 0 (hover) uses V = max(V, v_min) = 1 m/s: finite and identical to V = 1."""
    a = wind.generate(S1, 0.0, DT, 60.0, seed=3)
    b = wind.generate(S1, 1.0, DT, 60.0, seed=3)
    assert np.all(np.isfinite(a.samples))
    assert np.array_equal(a.samples, b.samples)
    stats = wind.statistics(a)
    assert stats["airspeed_used"] == 1.0
    assert stats["components"]["u"]["time_constant_s"] == pytest.approx(67.37, rel=1e-3)
    # directly in C: V of 0, tiny, huge, negative or NaN gives finite output
    p = s1_params()
    st = ffi.new("qs_dryden_state *")
    lib.qs_dryden_init(st, p, 1)
    out = ffi.new("qs_real[6]")
    for airspeed in (0.0, 1e-300, -5.0, float("nan"), 1e300):
        for _ in range(50):
            lib.qs_dryden_step(st, p, airspeed, DT, out)
            assert all(math.isfinite(x) for x in out), airspeed


@pytest.mark.parametrize("h", [0.0, 0.5, 2.9])
def test_altitude_below_3_m_clamps_and_is_finite(h):
    """Below 10 ft the model is clamped: the parameters equal those at 10 ft, no NaN."""
    p = core.dryden_params(Turbulence(enabled=True, altitude=h, w20=LIGHT))
    clamp = core.dryden_params(Turbulence(enabled=True, altitude=3.048, w20=LIGHT))
    for key in ("sigma_u", "sigma_v", "sigma_w", "L_u", "L_v", "L_w"):
        assert getattr(p, key) == pytest.approx(getattr(clamp, key), rel=1e-12), key
        assert math.isfinite(getattr(p, key)) and getattr(p, key) > 0
    series = wind.generate(Turbulence(enabled=True, altitude=h, w20=LIGHT, rates=True),
                           0.0, DT, 60.0, seed=1)
    assert np.all(np.isfinite(series.samples))
    for comp in range(6):
        assert math.isfinite(lib.qs_dryden_psd(p, comp, 0.0, 1.0))


# =========================================================================== 7. CLI

def _wind_cmd(out, *args):
    return [sys.executable, "-m", "quadsmc.cli", "wind", *map(str, args), "--out", str(out)]


@pytest.fixture(scope="module")
def cli_runs(tmp_path_factory):
    """The CLI runs of this file, two at a time (the machine has two cores)."""
    root = tmp_path_factory.mktemp("wind_cli")
    done_when = ["--altitude", 10, "--intensity", "light", "--airspeed", 5, "--duration", 600]
    s2 = ["--sigma", 1, 1, 1, "--length", 10, 10, 2, "--airspeed", 10, "--duration", 600,
          "--runs", 16, "--seed", 500]
    jobs = {
        "done_when": done_when + ["--runs", 64],
        "dt10": s2 + ["--dt", 0.01],
        "dt2": s2 + ["--dt", 0.002],
        "seed7a": ["--duration", 60, "--seed", 7],
        "seed7b": ["--duration", 60, "--seed", 7],
        "seed8": ["--duration", 60, "--seed", 8],
        "rates": ["--duration", 30, "--rates", "--seed", 7],
    }
    results, names = {}, list(jobs)
    for i in range(0, len(names), 2):
        procs = {n: subprocess.Popen(_wind_cmd(root / n, *jobs[n]), stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
                 for n in names[i:i + 2]}
        for n, proc in procs.items():
            out, err = proc.communicate(timeout=300)
            results[n] = (proc.returncode, out, err, root / n)
    return results


def _ok(cli_runs, name):
    rc, out, err, d = cli_runs[name]
    assert rc == 0, err
    return d


def test_cli_done_when_outputs(cli_runs):
    """`quadsmc wind --altitude 10 --intensity light --airspeed 5 --duration 600` (64 runs, so that
    the plan's S1 tolerance applies): wind.csv t,u,v,w; stats.json with target sigma and L,
    measured sigma, airspeed used; measured variance within 12/10/5 %; psd.png a PNG."""
    d = _ok(cli_runs, "done_when")
    with open(d / "wind.csv", encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    assert header == ["t", "u", "v", "w"]
    data = np.loadtxt(d / "wind.csv", delimiter=",", skiprows=1)
    assert data.shape == (60001, 4)
    np.testing.assert_allclose(data[:, 0], np.arange(60001) * DT, rtol=1e-9, atol=1e-12)
    # the CSV is run 0 (seed 0) of the core's generator, to the printed 9 digits
    ref = wind.generate(S1, S1_V, DT, DURATION, seed=0)
    np.testing.assert_allclose(data[:, 1:], ref.samples[0, :, :3], rtol=1e-8, atol=1e-8)

    stats = json.loads((d / "stats.json").read_text(encoding="utf-8"))
    assert stats["airspeed_used"] == 5.0
    assert stats["runs"] == 64 and stats["dt"] == DT
    tol = {"u": 0.12, "v": 0.10, "w": 0.05}
    target = {"u": (1.457, 67.37), "v": (1.457, 67.37), "w": (0.772, 10.0)}
    for name in "uvw":
        c = stats["components"][name]
        assert c["target_sigma"] == pytest.approx(target[name][0], rel=1e-3)
        assert c["L"] == pytest.approx(target[name][1], rel=1e-3)
        assert c["time_constant_s"] == pytest.approx(target[name][1] / 5.0, rel=1e-3)
        err = (c["measured_sigma"] / c["target_sigma"]) ** 2 - 1
        print(f"CLI S1 64 runs {name}: variance error {err:+.4f}")
        assert abs(err) < tol[name], (name, err)
    assert set(stats["components"]) == set("uvw")
    assert (d / "psd.png").read_bytes()[:8] == PNG_SIGNATURE


def test_cli_rates_columns(cli_runs):
    d = _ok(cli_runs, "rates")
    with open(d / "wind.csv", encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    assert header == ["t", "u", "v", "w", "p", "q", "r"]
    data = np.loadtxt(d / "wind.csv", delimiter=",", skiprows=1)
    assert data.shape == (3001, 7) and np.all(np.std(data[:, 4:], axis=0) > 0)
    # u, v, w with rates on equal those of the same seed without rates
    base = np.loadtxt(_ok(cli_runs, "seed7a") / "wind.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(data[:, :4], base[:3001])
    stats = json.loads((d / "stats.json").read_text(encoding="utf-8"))
    assert set(stats["components"]) == set("uvwpqr")


def test_cli_same_seed_identical_csv(cli_runs):
    a = (_ok(cli_runs, "seed7a") / "wind.csv").read_bytes()
    b = (_ok(cli_runs, "seed7b") / "wind.csv").read_bytes()
    c = (_ok(cli_runs, "seed8") / "wind.csv").read_bytes()
    assert a == b
    assert a != c


def test_cli_dt_independence(cli_runs):
    """S2, 16 runs: the measured variance at dt = 10 and 2 ms agree within 9 % (u) and 3 % (w)."""
    s10 = json.loads((_ok(cli_runs, "dt10") / "stats.json").read_text(encoding="utf-8"))
    s2 = json.loads((_ok(cli_runs, "dt2") / "stats.json").read_text(encoding="utf-8"))
    assert s10["dt"] == 0.01 and s2["dt"] == 0.002
    for name, tol in (("u", 0.09), ("v", 0.09), ("w", 0.03)):
        a = s10["components"][name]["measured_sigma"] ** 2
        b = s2["components"][name]["measured_sigma"] ** 2
        print(f"CLI S2 variance {name}: dt 10 ms {a:.4f}, 2 ms {b:.4f}")
        assert abs(a / b - 1) < tol, (name, a, b)
        assert abs(a - 1) < tol and abs(b - 1) < tol


def _one_line(stderr):
    assert "Traceback" not in stderr
    lines = stderr.splitlines()
    assert len(lines) == 1, stderr
    return lines[0]


@pytest.mark.parametrize("args, flag", [
    (["--altitude", "-1"], "--altitude"),
    (["--sigma", "-1", "1", "1", "--length", "10", "10", "2"], "--sigma"),
    (["--standard", "mil-std-9999"], "--standard"),
    (["--intensity", "extreme"], "--intensity"),
    (["--dt", "0"], "--dt"),
    (["--duration", "-1"], "--duration"),
    (["--airspeed", "-2"], "--airspeed"),
    (["--runs", "0"], "--runs"),
    (["--sigma", "1", "1", "1"], "--length"),
    (["--sigma", "1", "1", "1", "--length", "10", "-10", "2"], "--length"),
    (["--v-min", "0"], "--v-min"),
])
def test_cli_bad_input_exits_2_naming_the_flag(tmp_path, args, flag):
    out = tmp_path / "D"
    extra = [] if "--duration" in args else ["--duration", "30"]
    proc = run_cli("wind", *args, *extra, "--out", out)
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    line = _one_line(proc.stderr)
    assert flag in line, line
    assert not (out / "wind.csv").exists()


# ====================================================================== 8a. drag and wind force

def _plant(m=1.3, d_xy=0.4, d_z=0.07, cd_area=0.0, rho=1.225, g=9.81):
    p = ffi.new("qs_plant_params *")
    p.m, p.g, p.d_xy, p.d_z, p.cd_area, p.air_density = m, g, d_xy, d_z, cd_area, rho
    return p


def _state(theta, phi, vel):
    s = np.zeros(12)
    s[3], s[4] = theta, phi
    s[6:9] = vel
    return s


def _drag(plant, state, w):
    acc = ffi.new("qs_real[3]")
    lib.qs_drag_accel(plant, ffi.new("qs_real[12]", list(state)), ffi.new("qs_real[3]", list(w)),
                      acc)
    return np.array(list(acc))


def _accel(plant, state, inp, w):
    sd = ffi.new("qs_real[12]")
    lib.qs_plant_derivative(plant, ffi.new("qs_real[12]", list(state)),
                            ffi.new("qs_real[4]", list(inp)), ffi.new("qs_real[6]", [0.0] * 6),
                            ffi.new("qs_real[3]", list(w)), sd)
    return np.array(list(sd))[6:9]


def test_linear_drag_tilted_state():
    """accel = -(d_xy v_a + (d_z - d_xy)(b3 . v_a) b3) / m, v_a = v - W, b3 the thrust axis (taken
    from the plant itself: the acceleration of unit specific thrust without drag)."""
    plant = _plant()
    theta, phi = 0.2, -0.3
    vel, w = np.array([1.0, -0.5, 0.3]), np.array([3.0, 1.0, -0.2])
    st = _state(theta, phi, vel)
    b3 = _accel(_plant(d_xy=0, d_z=0), st, [1.3, 0, 0, 0], [0, 0, 0]) + [0, 0, 9.81]
    assert np.linalg.norm(b3) == pytest.approx(1.0, rel=1e-14)
    va = vel - w
    expected = -(0.4 * va + (0.07 - 0.4) * (b3 @ va) * b3) / 1.3
    np.testing.assert_allclose(_drag(plant, st, w), expected, rtol=1e-13, atol=1e-15)
    # the plant adds exactly this drag to the thrust and gravity terms
    inp = [1.3 * 9.81, 0, 0, 0]
    np.testing.assert_allclose(_accel(plant, st, inp, w) - _accel(_plant(d_xy=0, d_z=0), st, inp,
                                                                     w), expected, atol=1e-14)
    # forces come from v - W only: flying with the wind gives no drag; W alone is not a force
    assert np.all(_drag(plant, _state(theta, phi, w), w) == 0)
    np.testing.assert_allclose(_drag(plant, _state(theta, phi, vel + 2.0), w + 2.0),
                               expected, atol=1e-15)


def test_hover_in_constant_wind_steady_force():
    """Level hover (v = 0) in a wind U along +x: a = d_xy U / m along +x, nothing else."""
    plant = _plant()
    acc = _accel(plant, _state(0, 0, [0, 0, 0]), [1.3 * 9.81, 0, 0, 0], [2.5, 0, 0])
    np.testing.assert_allclose(acc, [0.4 * 2.5 / 1.3, 0, 0], atol=1e-14)
    acc = _accel(plant, _state(0, 0, [0, 0, 0]), [1.3 * 9.81, 0, 0, 0], [0, 0, 1.5])
    np.testing.assert_allclose(acc, [0, 0, 0.07 * 1.5 / 1.3], atol=1e-14)


def test_quadratic_body_drag():
    """-rho C_D A |v_a| v_a / (2 m), alone and added to the linear drag."""
    vel, w = np.array([1.0, -0.5, 0.3]), np.array([3.0, 1.0, -0.2])
    va = vel - w
    st = _state(0.2, -0.3, vel)
    quad_only = _drag(_plant(d_xy=0, d_z=0, cd_area=0.02), st, w)
    np.testing.assert_allclose(quad_only, -1.225 * 0.02 * np.linalg.norm(va) * va / (2 * 1.3),
                               rtol=1e-13)
    both = _drag(_plant(cd_area=0.02), st, w)
    np.testing.assert_allclose(both, quad_only + _drag(_plant(), st, w), rtol=1e-13, atol=1e-16)


# FTSMC in a steady wind. d = d_xy U / m is a constant acceleration the design does not model.
# The controller computes, from the nominal acceleration a = -(g + r) tan(theta) (x channel),
#   e = a + (1 + k) x_dot + k (x - x_d),   e_dot_nom = a_dot + (1 + k) a + k x_dot,
#   s = e_dot_nom + beta e, and drives s to 0 (k1 = 2.5 dominates the mismatch of s_dot, which
#   is (k + beta (1 + k)) d: 1.2 m/s^3 in the cases below).
# In the steady state the vehicle is at rest: true acceleration a + d = 0, so a = -d, a_dot = 0,
# and the true de/dt = 0 while e_dot_nom = de/dt - (1 + k) d = -(1 + k) d. s = 0 then gives
# e = (1 + k) d / beta, and e = -d + k (x - x_d) gives
#   x - x_d = (d / k) (1 + (1 + k) / beta),
# NOT d / k as in the brief: the sliding variable carries the nominal e_dot, biased by (1 + k) d.
# With k_x = 1, beta_x = 0.5 the offset is 5 d / k. d_z = d_xy makes the drag isotropic
# (R D R^T = d_xy I), so the tilt adds no second-order term and the oracle is exact.
@pytest.mark.parametrize("U, d_xy, k, beta, heading", [
    (2.0, 0.3, 1.0, 0.5, 0.0),            # paper gains: 3.0 m (naive d/k: 0.6 m)
    (1.0, 0.3, 2.0, 1.0, 0.0),            # 0.6 m (naive 0.15 m)
    (1.0, 0.3, 1.0, 2.0, 0.0),            # 0.6 m (naive 0.3 m)
    (1.0, 0.3, 1.0, 0.35, math.pi / 2),   # wind along +y, beta_y = 0.35: 2.014 m
])
def test_ftsmc_steady_offset_in_mean_wind(U, d_xy, k, beta, heading):
    axis = "x" if heading == 0.0 else "y"
    other = "y" if axis == "x" else "x"
    sc = load_scenario("paper-nominal", {
        "plant.d_xy": d_xy, "plant.d_z": d_xy, "wind.mean_speed": U, "wind.mean_heading": heading,
        f"ftsmc.k_{axis}": k, f"ftsmc.beta_{axis}": beta, "sim.duration": 60.0})
    r = simulate(sc, "ftsmc", record_every=10)
    assert r.ok
    d = d_xy * U / sc.plant.m
    expected = d / k * (1 + (1 + k) / beta)
    offset = r.column(axis)[-1] - getattr(sc.reference, f"{axis}_d")
    print(f"{axis} offset {offset:.5f} m, expected {expected:.5f} m, naive d/k {d / k:.5f} m")
    assert offset == pytest.approx(expected, rel=0.01)
    assert r.column(f"e_{axis}")[-1] == pytest.approx((1 + k) * d / beta, rel=0.01)
    assert np.abs(r.column(f"s_{axis}")[-100:]).max() < 0.01   # s stays on the surface
    assert abs(r.column(other)[-1] - 6.0) < 1e-3                # the other axis unaffected
    assert abs(r.column("z")[-1] - 4.0) < 1e-3
    np.testing.assert_allclose(r.column("wind_x"), U * math.cos(heading), atol=1e-15)
    np.testing.assert_allclose(r.column("wind_y"), U * math.sin(heading), atol=1e-15)


def test_no_wind_no_offset_with_drag():
    """Control of the above: drag without wind leaves no steady offset."""
    sc = load_scenario("paper-nominal", {"plant.d_xy": 0.3, "plant.d_z": 0.3, "sim.duration": 60.0})
    r = simulate(sc, "ftsmc", record_every=100)
    assert r.ok and abs(r.column("x")[-1] - 6) < 1e-3 and abs(r.column("y")[-1] - 6) < 1e-3


# =========================================================================== 8b. measurement noise

def _nominal(overrides=None, controller="ftsmc", duration=60.0, every=10):
    ov = {"sim.duration": duration}
    ov.update(overrides or {})
    sc = load_scenario("paper-nominal", ov)
    return sc, simulate(sc, controller, record_every=every)


@pytest.fixture(scope="module")
def clean_run():
    return _nominal()


def test_noise_changes_the_loop_but_records_truth(clean_run):
    sc, clean = clean_run
    _, noisy = _nominal({"noise.position_std": [0.05, 0.05, 0.05]}, every=1)
    clean_full = _nominal(every=1)[1]
    assert noisy.ok
    # the controller saw other inputs, so the trajectory differs
    assert not np.array_equal(noisy.states, clean_full.states)
    assert np.abs(noisy.inputs - clean_full.inputs).max() > 1e-3
    # ... but the recorded states are the plant's truth: the first record is the initial state
    # exactly, and the positions integrate the recorded velocities (0.05 m of measurement noise
    # in the record would break this by four orders of magnitude)
    np.testing.assert_array_equal(noisy.states[0], sc.initial.vector())
    h = noisy.t[1] - noisy.t[0]
    for i, name in enumerate(("x", "y", "z")):
        pos, vel = noisy.column(name), noisy.column(name + "_dot")
        trap = np.diff(pos) - h * (vel[1:] + vel[:-1]) / 2
        assert np.abs(trap).max() < 1e-5, name
    # and the truth still ends near the set-point (noise is zero mean)
    assert abs(noisy.column("x")[-1] - 6) < 0.05 and abs(noisy.column("z")[-1] - 4) < 0.05


def test_position_bias_shifts_truth_by_minus_bias(clean_run):
    """The controller regulates the measurement x + b to x_d: the truth settles at x_d - b."""
    _, clean = clean_run
    b = np.array([0.3, -0.2, 0.1])
    sc, r = _nominal({"noise.position_bias": b.tolist()})
    assert r.ok
    for i, name in enumerate(("x", "y", "z")):
        ref = getattr(sc.reference, f"{name}_d")
        assert abs(clean.column(name)[-1] - ref) < 1e-6
        assert r.column(name)[-1] == pytest.approx(ref - b[i], abs=1e-5), name


def test_velocity_bias_oracle(clean_run):
    """A velocity bias b_v at rest: e = (1 + k) b_v + k (x - x_d), e_dot_nom = k b_v, s = 0 gives
    x - x_d = -b_v ((1 + k) + k / beta) / k; altitude law r = -k_z1 (z_dot + b) - k_z2 (z - z_d)
    gives z - z_d = -k_z1 b / k_z2; yaw s = psi_dot + beta_psi (psi - psi_d) gives -b / beta_psi."""
    _, clean = clean_run
    sc, r = _nominal({"noise.velocity_bias": [0.05, -0.05, 0.1],
                      "noise.rate_bias": [0.0, 0.0, 0.05]})
    assert r.ok
    f = sc.ftsmc
    dx = -0.05 * ((1 + f.k_x) + f.k_x / f.beta_x) / f.k_x
    dy = 0.05 * ((1 + f.k_y) + f.k_y / f.beta_y) / f.k_y
    dz = -sc.altitude.k_z1 * 0.1 / sc.altitude.k_z2
    dpsi = -0.05 / sc.yaw.beta_psi
    # The sampled sgn(s) at 1 kHz keeps |s| within about k1 h of the surface (measured: the final
    # s_x is -0.0025 = -k1 h), which moves x by up to k1 h / (beta k): 0.005 m in x, 0.007 m in y.
    h = 1 / sc.sim.control_rate_hz
    assert r.column("x")[-1] - clean.column("x")[-1] == pytest.approx(
        dx, abs=f.k_1x * h / (f.beta_x * f.k_x))
    assert r.column("y")[-1] - clean.column("y")[-1] == pytest.approx(
        dy, abs=f.k_1y * h / (f.beta_y * f.k_y))
    assert r.column("z")[-1] - clean.column("z")[-1] == pytest.approx(dz, rel=1e-4)
    assert r.column("psi")[-1] - clean.column("psi")[-1] == pytest.approx(
        dpsi, abs=sc.yaw.k_psi * h / sc.yaw.beta_psi)


def test_attitude_bias_oracle(clean_run):
    """A roll bias b: to hover the true roll must be 0 (not -b), so the controller sees phi = b and
    a nominal acceleration a = (g + r) tan b that is not there; the thrust m (g + r)/cos(phi_m)
    holds z only with g + r = g cos b (z - z_d = g (1 - cos b) / k_z2), and, as for a constant
    disturbance, y - y_d = -a (1 + (1 + k) / beta) / k with a = g sin b."""
    _, clean = clean_run
    b = 0.02
    sc, r = _nominal({"noise.attitude_bias": [0.0, b, 0.0]})
    assert r.ok
    g, f = sc.plant.g, sc.ftsmc
    assert abs(r.column("phi")[-1]) < 1e-5
    assert r.column("z")[-1] - 4.0 == pytest.approx(g * (1 - math.cos(b)) / sc.altitude.k_z2,
                                                    rel=0.01)
    dy = -g * math.sin(b) * (1 + (1 + f.k_y) / f.beta_y) / f.k_y
    assert r.column("y")[-1] - 6.0 == pytest.approx(dy, rel=0.01)
    assert abs(r.column("x")[-1] - clean.column("x")[-1]) < 1e-6


def test_noise_same_seed_identical_other_seed_differs():
    ov = {"noise.position_std": [0.05, 0.05, 0.05], "noise.attitude_std": [0.01, 0.01, 0.01]}
    _, a = _nominal({**ov, "sim.seed": 11}, duration=10.0, every=1)
    _, b = _nominal({**ov, "sim.seed": 11}, duration=10.0, every=1)
    _, c = _nominal({**ov, "sim.seed": 12}, duration=10.0, every=1)
    assert np.array_equal(a.records, b.records)
    assert not np.array_equal(a.states, c.states)
    assert not np.array_equal(a.inputs, c.inputs)


# =========================================================================== 8c. presets, gust

@pytest.mark.parametrize("preset", ["paper-dryden", "paper-gust"])
@pytest.mark.parametrize("controller", ["ftsmc", "ntsmc"])
def test_wind_presets_run_to_completion(preset, controller):
    sc = load_scenario(preset)
    r = simulate(sc, controller)
    assert r.ok, r.failure
    assert r.t[-1] == pytest.approx(sc.sim.duration)
    wx, wy, wz = r.column("wind_x"), r.column("wind_y"), r.column("wind_z")
    assert np.all(np.isfinite(r.records))
    if preset == "paper-dryden":
        for col in (wx, wy, wz):
            assert np.std(col) > 0.05 and np.all(col != 0)
        # the turbulence acts: the run differs from the paper scenario without it
        base = simulate(load_scenario("paper", {"plant.d_xy": 0.3, "plant.d_z": 0.05}), controller)
        assert np.abs(base.column("x") - r.column("x")).max() > 1e-3
    else:
        gust = sc.wind.gust
        t0, T = gust.t_start, gust.duration
        t = r.t
        inside = (t >= t0) & (t <= t0 + T)
        shape = np.where(inside, 0.5 * (1 - np.cos(2 * np.pi * (t - t0) / T)), 0.0)
        np.testing.assert_allclose(wx, gust.amplitude_x * shape, rtol=0, atol=1e-13)
        np.testing.assert_allclose(wy, gust.amplitude_y * shape, rtol=0, atol=1e-13)
        assert np.all(wz == 0)
        assert np.all(wx[~inside] == 0) and np.all(wy[~inside] == 0)
        peak = np.argmin(np.abs(t - (t0 + T / 2)))
        assert wx[peak] == pytest.approx(5.0, abs=1e-12) and wy[peak] == pytest.approx(-5.0,
                                                                                      abs=1e-12)
        # the gust acts: x departs from the no-gust run during the gust
        base = simulate(load_scenario(preset, {"wind.gust.duration": 0.0}), controller)
        assert np.abs(base.column("x") - r.column("x")).max() > 1e-2


def test_gust_eval_matches_1_cosine():
    g = ffi.new("qs_gust *")
    g.t_start, g.duration = 1.5, 2.0
    g.amplitude = [1.0, -2.0, 0.5]
    out = ffi.new("qs_real[3]")
    for t in np.linspace(0, 5, 501):
        lib.qs_gust_eval(g, t, out)
        shape = 0.5 * (1 - math.cos(2 * math.pi * (t - 1.5) / 2.0)) if 1.5 <= t <= 3.5 else 0.0
        np.testing.assert_allclose(list(out), [shape, -2 * shape, 0.5 * shape], atol=1e-15)


def test_simulation_turbulence_is_the_generator_series_rotated():
    """With a fixed frozen-field airspeed the recorded wind is W_mean + R(heading) (u, v, w) of the
    stand-alone generator with the run's seed and the plant step: same streams, same stepping."""
    heading, mean = 0.7, 2.0
    sc = load_scenario("paper-dryden", {"wind.turbulence.airspeed_rule": "fixed",
                                        "wind.turbulence.airspeed": 5.0,
                                        "wind.turbulence.update_hz": 0.0,
                                        "wind.mean_speed": mean, "wind.mean_heading": heading,
                                        "sim.duration": 10.0})
    r = simulate(sc, "ftsmc")
    assert r.ok
    h = 1 / (sc.sim.control_rate_hz * sc.sim.substeps)
    series = wind.generate(sc.wind.turbulence, 5.0, h, sc.sim.duration, seed=sc.sim.seed)
    u, v, w = (series.samples[0, :, i] for i in UVW)
    assert len(u) == len(r.t)
    c, s = math.cos(heading), math.sin(heading)
    np.testing.assert_allclose(r.column("wind_x"), mean * c + c * u - s * v, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.column("wind_y"), mean * s + s * u + c * v, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(r.column("wind_z"), w)


def test_cli_gust_longer_than_run_exits_2(tmp_path):
    proc = run_cli("run", "paper-gust", "--controller", "ftsmc", "--set",
                   "wind.gust.duration=100", "--out", tmp_path / "D")
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    assert "wind.gust.duration" in _one_line(proc.stderr)
    assert not (tmp_path / "D" / "timeseries.csv").exists()


def test_turbulence_update_rate_holds_the_generator_series():
    """wind.turbulence.update_hz = 100 on a 1 kHz plant: the recorded wind is the stand-alone
    generator's series at dt = 10 ms, each sample held for 10 plant steps."""
    sc = load_scenario("paper-dryden", {"wind.turbulence.airspeed_rule": "fixed",
                                        "wind.turbulence.airspeed": 5.0,
                                        "wind.turbulence.update_hz": 100.0,
                                        "sim.duration": 5.0})
    r = simulate(sc, "ftsmc")
    series = wind.generate(sc.wind.turbulence, 5.0, 0.01, sc.sim.duration, seed=sc.sim.seed)
    held = np.repeat(series.samples[0, :, 2], 10)[:len(r.t)]
    np.testing.assert_array_equal(r.column("wind_z"), held)
    with pytest.raises(ScenarioError, match="wind.turbulence.update_hz"):
        load_scenario("paper-dryden", {"wind.turbulence.update_hz": 5000.0})
