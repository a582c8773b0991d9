"""The streaming metrics of the C core (native/src/metrics.c) against signals with known answers,
python-control's step_info, and a NumPy oracle on a simulated run."""
from __future__ import annotations

import math

import control
import numpy as np
import pytest

import quadsmc
from quadsmc._core import ffi, lib

DT = 1e-3


# --------------------------------------------------------------------------- helpers

def axis_metrics(t, values, reference, initial_value):
    m = ffi.new("qs_axis_metrics *")
    out = ffi.new("qs_axis_result *")
    lib.qs_axis_metrics_init(m, reference, initial_value)
    update = lib.qs_axis_metrics_update
    for tk, vk in zip(t.tolist(), values.tolist()):
        update(m, tk, vk, reference)
    lib.qs_axis_metrics_finish(m, out)
    return {k: getattr(out, k) for k in ("iae", "ise", "itae", "rmse", "settling_time_2pct",
                                         "settling_time_5pct", "overshoot_pct", "final_error",
                                         "max_abs_error")}


def control_metrics(t, values, offset=0.0):
    m = ffi.new("qs_control_metrics *")
    out = ffi.new("qs_control_result *")
    lib.qs_control_metrics_init(m, offset)
    update = lib.qs_control_metrics_update
    for tk, vk in zip(t.tolist(), values.tolist()):
        update(m, tk, vk)
    lib.qs_control_metrics_finish(m, out)
    return {k: getattr(out, k) for k in ("effort", "total_variation", "sign_changes_per_s")}


def trapz(y, t):
    return float(np.sum(0.5 * np.diff(t) * (y[1:] + y[:-1])))


def grid(t_end, dt=DT):
    n = int(round(t_end / dt))
    return np.arange(n + 1) * dt


def step_info(y, t, threshold):
    return control.step_info(y, T=t, yfinal=1.0, SettlingTimeThreshold=threshold)


# --------------------------------------------------------------------------- exp(-t)

@pytest.fixture(scope="module")
def exponential():
    t = grid(40.0)
    e = np.exp(-t)
    return t, e, axis_metrics(t, 0.0 + e, reference=0.0, initial_value=1.0)


def test_exponential_integrals(exponential):
    t, _, m = exponential
    # Trapezoid error on exp(-t) with h = 1e-3 is about h^2 / 12 ~ 1e-7 relative.
    assert m["iae"] == pytest.approx(1.0 - math.exp(-40.0), rel=1e-6)
    assert m["ise"] == pytest.approx(0.5 * (1.0 - math.exp(-80.0)), rel=1e-6)
    assert m["itae"] == pytest.approx(1.0 - 41.0 * math.exp(-40.0), rel=1e-6)
    assert m["rmse"] == pytest.approx(math.sqrt(0.5 / 40.0), rel=1e-6)
    # ... and equal to the trapezoid of the same samples to round-off.
    assert m["iae"] == pytest.approx(trapz(np.exp(-t), t), rel=1e-12)
    assert m["itae"] == pytest.approx(trapz(t * np.exp(-t), t), rel=1e-12)


def test_exponential_settling_overshoot_final(exponential):
    t, e, m = exponential
    assert abs(m["settling_time_2pct"] - math.log(50.0)) <= DT
    assert abs(m["settling_time_5pct"] - math.log(20.0)) <= DT
    # the first sample strictly inside the band
    assert m["settling_time_2pct"] == t[np.argmax(e < 0.02)]
    assert m["settling_time_5pct"] == t[np.argmax(e < 0.05)]
    assert m["overshoot_pct"] == 0.0
    assert m["final_error"] == pytest.approx(math.exp(-40.0), rel=1e-9)


def test_error_sign_and_step_direction():
    """e = value - reference; a rising step overshoots when value > reference."""
    t = grid(10.0)
    rising = 2.0 + 3.0 * (1.0 - np.exp(-t))  # monotone: no overshoot
    m = axis_metrics(t, rising, reference=5.0, initial_value=2.0)
    assert m["final_error"] == pytest.approx(-3.0 * math.exp(-10.0), rel=1e-9)
    assert m["overshoot_pct"] == 0.0
    assert m["iae"] == pytest.approx(3.0 * (1 - math.exp(-10.0)), rel=1e-6)
    # the band is 2 % of |step| = 3: 3 exp(-t) < 0.06  <=>  t > ln 50
    assert abs(m["settling_time_2pct"] - math.log(50.0)) <= DT
    # a value that goes 10 % past the reference on the side of the step overshoots by 10 %
    past = np.where(t < 5.0, 5.0 + 0.3 * np.sin(np.pi * t / 5.0), 5.0)
    m = axis_metrics(t, past, reference=5.0, initial_value=2.0)
    assert m["overshoot_pct"] == pytest.approx(10.0, rel=1e-6)
    # the same excursion on the other side is not an overshoot
    m = axis_metrics(t, 10.0 - past, reference=5.0, initial_value=2.0)
    assert m["overshoot_pct"] == 0.0
    # for a falling step it is
    m = axis_metrics(t, 10.0 - past, reference=5.0, initial_value=8.0)
    assert m["overshoot_pct"] == pytest.approx(10.0, rel=1e-6)


def test_never_settles_and_empty_band():
    t = grid(5.0)
    m = axis_metrics(t, 1.0 + 0.5 * np.sin(3 * t), reference=1.0, initial_value=0.0)
    assert m["settling_time_2pct"] < 0 and m["settling_time_5pct"] < 0
    # inside the band from the first sample on: settled at t = 0
    m = axis_metrics(t, 1.0 + 0.001 * np.cos(t), reference=1.0, initial_value=0.0)
    assert m["settling_time_2pct"] == 0.0


# --------------------------------------------------------------------------- against step_info

def underdamped(t, a=0.5, w=2.0):
    return 1.0 - np.exp(-a * t) * (np.cos(w * t) + a / w * np.sin(w * t))


@pytest.mark.parametrize("a,w", [(0.5, 2.0), (0.3, 5.0), (1.0, 1.0)])
def test_underdamped_against_step_info(a, w):
    t = grid(30.0)
    y = underdamped(t, a, w)
    m = axis_metrics(t, y, reference=1.0, initial_value=0.0)
    info2, info5 = step_info(y, t, 0.02), step_info(y, t, 0.05)
    assert info2["Overshoot"] > 0
    assert m["settling_time_2pct"] == info2["SettlingTime"]
    assert m["settling_time_5pct"] == info5["SettlingTime"]
    assert m["overshoot_pct"] == pytest.approx(info2["Overshoot"], abs=1e-9)
    # the analytic peak overshoot exp(-a pi / w), at t = pi / w, to sampling accuracy
    assert m["overshoot_pct"] == pytest.approx(100 * math.exp(-a * math.pi / w), rel=1e-5)


def test_shifted_falling_step_against_step_info():
    """From 3 down to 1: shift and flip to a 0 -> 1 step for python-control."""
    t = grid(30.0)
    y = underdamped(t, 0.4, 3.0)
    value = 3.0 - 2.0 * y
    m = axis_metrics(t, value, reference=1.0, initial_value=3.0)
    info2, info5 = step_info(y, t, 0.02), step_info(y, t, 0.05)
    assert abs(m["settling_time_2pct"] - info2["SettlingTime"]) <= DT
    assert abs(m["settling_time_5pct"] - info5["SettlingTime"]) <= DT
    assert m["overshoot_pct"] == pytest.approx(info2["Overshoot"], abs=1e-9)
    assert m["final_error"] == pytest.approx(value[-1] - 1.0, abs=1e-15)


@pytest.mark.parametrize("zeta", [0.2, 0.5, 0.9])
def test_second_order_systems(zeta):
    wn = 2.0
    sys_ = control.tf([wn ** 2], [1.0, 2 * zeta * wn, wn ** 2])
    t = grid(20.0)
    resp = control.step_response(sys_, T=t)
    y = np.squeeze(resp.outputs)
    tt = np.squeeze(resp.time)
    m = axis_metrics(tt, y, reference=1.0, initial_value=0.0)
    info2, info5 = step_info(y, tt, 0.02), step_info(y, tt, 0.05)
    assert m["settling_time_2pct"] == info2["SettlingTime"]
    assert m["settling_time_5pct"] == info5["SettlingTime"]
    assert m["overshoot_pct"] == pytest.approx(info2["Overshoot"], abs=1e-9)
    analytic = 100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2))
    assert m["overshoot_pct"] == pytest.approx(analytic, rel=1e-3, abs=1e-6)
    assert m["iae"] == pytest.approx(trapz(np.abs(y - 1.0), tt), rel=1e-12)
    assert m["ise"] == pytest.approx(trapz((y - 1.0) ** 2, tt), rel=1e-12)
    assert m["itae"] == pytest.approx(trapz(tt * np.abs(y - 1.0), tt), rel=1e-12)
    # ISE of this system in closed form: (1 + 4 zeta^2) / (4 zeta wn)
    assert m["ise"] == pytest.approx((1 + 4 * zeta ** 2) / (4 * zeta * wn), rel=1e-5)


# --------------------------------------------------------------------------- control metrics

@pytest.mark.parametrize("c,offset", [(2.5, 0.0), (-1.5, 0.0), (12.0, 9.81), (9.81, 9.81)])
def test_constant_control(c, offset):
    t_end = 7.0
    t = grid(t_end)
    m = control_metrics(t, np.full(t.shape, c), offset)
    assert m["effort"] == pytest.approx((c - offset) ** 2 * t_end, rel=1e-12, abs=1e-15)
    assert m["total_variation"] == 0.0
    assert m["sign_changes_per_s"] == 0.0


@pytest.mark.parametrize("f,amp", [(1.0, 1.0), (3.0, 0.25), (12.5, 2.0)])
def test_square_wave(f, amp):
    t_end = 10.0
    t = grid(t_end)
    # offset by a quarter sample so no sample falls on an edge
    v = amp * np.where(np.floor(2 * f * (t + 0.25 * DT)) % 2 == 0, 1.0, -1.0)
    flips = int(np.count_nonzero(np.diff(v) != 0))
    m = control_metrics(t, v)
    assert abs(m["sign_changes_per_s"] * t_end - 2 * f * t_end) <= 1.0
    assert m["sign_changes_per_s"] * t_end == pytest.approx(flips, abs=1e-9)
    assert m["total_variation"] == pytest.approx(2 * amp * flips, rel=1e-12)
    assert m["effort"] == pytest.approx(amp ** 2 * t_end, rel=1e-12)


def test_square_wave_around_offset():
    """Signs are taken of value - offset (thrust: u - m g)."""
    t = grid(4.0)
    v = 9.81 + np.where(np.floor(2 * 2.0 * (t + 0.25 * DT)) % 2 == 0, 0.5, -0.5)
    m = control_metrics(t, v, offset=9.81)
    assert abs(m["sign_changes_per_s"] - 4.0) <= 1.0 / 4.0
    assert control_metrics(t, v, offset=0.0)["sign_changes_per_s"] == 0.0


def test_zero_order_hold_effort_on_irregular_samples():
    rng = np.random.default_rng(1234)
    t = np.cumsum(np.concatenate([[0.0], rng.uniform(1e-3, 5e-2, 500)]))
    v = rng.normal(0.0, 2.0, t.size)
    offset = 0.75
    m = control_metrics(t, v, offset)
    h = np.diff(t)
    assert m["effort"] == pytest.approx(float(np.sum((v[:-1] - offset) ** 2 * h)), rel=1e-12)
    assert m["total_variation"] == pytest.approx(float(np.sum(np.abs(np.diff(v)))), rel=1e-12)
    s = np.sign(v - offset)
    s = s[s != 0]
    changes = int(np.count_nonzero(s[1:] != s[:-1]))
    assert m["sign_changes_per_s"] == pytest.approx(changes / (t[-1] - t[0]), rel=1e-12)


def test_sign_changes_skip_zeros():
    t = np.arange(6.0)
    assert control_metrics(t, np.array([1.0, 0.0, -1.0, 0.0, 0.0, -2.0]))["sign_changes_per_s"] \
        == pytest.approx(1 / 5)
    assert control_metrics(t, np.array([1.0, 0.0, 0.0, 1.0, 0.0, 3.0]))["sign_changes_per_s"] == 0
    assert control_metrics(t, np.array([0.0, 0.0, 1.0, -1.0, 1.0, 0.0]))["sign_changes_per_s"] \
        == pytest.approx(2 / 5)


# --------------------------------------------------------------------------- on a simulated run

@pytest.fixture(scope="module")
def nominal_run():
    result = quadsmc.simulate("paper-nominal", "ftsmc")
    assert result.ok
    return result


@pytest.mark.parametrize("axis", ["x", "y", "z", "psi"])
def test_simulated_axis_metrics_match_numpy(nominal_run, axis):
    r = nominal_run
    t = r.t
    ref = getattr(r.scenario.reference, f"{axis}_d")
    v = r.column(axis)
    e = v - ref
    m = r.metrics[axis]
    assert t.size == 30001
    assert m["iae"] == pytest.approx(trapz(np.abs(e), t), rel=1e-9)
    assert m["ise"] == pytest.approx(trapz(e ** 2, t), rel=1e-9)
    assert m["itae"] == pytest.approx(trapz(t * np.abs(e), t), rel=1e-9)
    assert m["rmse"] == pytest.approx(math.sqrt(trapz(e ** 2, t) / (t[-1] - t[0])), rel=1e-9)
    assert m["final_error"] == e[-1]
    step = ref - v[0]
    for pct, key in ((0.02, "settling_time_2pct"), (0.05, "settling_time_5pct")):
        outside = np.nonzero(np.abs(e) >= pct * abs(step))[0]
        expected = t[outside[-1] + 1] if outside.size else t[0]
        assert m[key] == expected, (key, m[key], expected)
    beyond = max(0.0, float(np.max(e * np.sign(step))))
    assert m["overshoot_pct"] == pytest.approx(100 * beyond / abs(step), rel=1e-12, abs=1e-15)


def test_simulated_control_metrics_match_numpy(nominal_run):
    r = nominal_run
    t, h = r.t, np.diff(r.t)
    offsets = {"u": r.scenario.plant.m * r.scenario.plant.g, "tau_theta": 0.0, "tau_phi": 0.0,
               "tau_psi": 0.0}
    for name, offset in offsets.items():
        v = r.column(name)
        m = r.metrics["controls"][name]
        assert m["effort"] == pytest.approx(float(np.sum((v[:-1] - offset) ** 2 * h)), rel=1e-9)
        assert m["total_variation"] == pytest.approx(float(np.sum(np.abs(np.diff(v)))),
                                                     rel=1e-9)
        s = np.sign(v - offset)
        s = s[s != 0]
        changes = int(np.count_nonzero(s[1:] != s[:-1]))
        assert m["sign_changes_per_s"] == pytest.approx(changes / (t[-1] - t[0]), rel=1e-12)
