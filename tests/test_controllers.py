"""The controllers against theory: derivatives by finite differences, the fixed-time reaching law
against its exact settling integral, equilibria, directions, the paper's reproduction."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

import quadsmc
from quadsmc import core
from quadsmc._core import ffi, lib


def _nominal(**overrides):
    return quadsmc.load_scenario("paper-nominal", overrides)


def _central_difference(t, f):
    return (f[2:] - f[:-2]) / (t[2:] - t[:-2])


def _relative_mismatch(estimate, exact):
    return np.max(np.abs(estimate - exact)) / np.max(np.abs(exact))


@pytest.fixture(scope="module")
def nominal_ftsmc():
    return quadsmc.simulate(_nominal(), "ftsmc")


@pytest.mark.parametrize("name,derivative", [("r", "r_dot"), ("r_dot", "r_ddot")])
def test_r_derivatives_match_finite_differences(nominal_ftsmc, name, derivative):
    """eq. (20): r_dot and r_ddot as the controller computes them are the time derivatives
    of r and r_dot along the simulated flight."""
    res = nominal_ftsmc
    t = res.t
    fd = _central_difference(t, res.column(name))
    exact = res.column(derivative)[1:-1]
    assert _relative_mismatch(fd, exact) < 5e-3


def _error_terms(res, axis, torque=None, states=None):
    """e, e_dot, e_ddot from the core at recorded samples (eqs. 17-19, 35-37), with the
    recorded torque unless another is given."""
    c = core.to_c(res.scenario, "ftsmc")
    index = lib.QS_Y if axis == "y" else lib.QS_X
    if torque is None:
        torque = res.column("tau_phi" if axis == "y" else "tau_theta")
    states = res.states if states is None else states
    state_c = ffi.new("qs_real[12]")
    meas = ffi.new("qs_measurement *")
    setpoint = ffi.new("qs_setpoint *")
    out = ffi.new("qs_real[3]")
    terms = np.empty((len(states), 3))
    for k, (tk, state) in enumerate(zip(res.t, states)):
        state_c[0:12] = state.tolist()
        lib.qs_measurement_from_paper_state(state_c, 0, meas)
        lib.qs_reference_eval(ffi.addressof(c.reference), tk, setpoint)
        lib.qs_ftsmc_error_derivatives(ffi.addressof(c.controller), tk, meas, setpoint,
                                       torque[k], index, out)
        terms[k] = out[0], out[1], out[2]
    return terms


@pytest.fixture(scope="module")
def x_only_ftsmc():
    """x/pitch flight with y at rest (phi = 0): there the design model of eq. (30), which drops
    the 1/cos(phi) of eq. (5a), is exact."""
    return quadsmc.simulate(_nominal(**{"initial.y": 6.0, "initial.y_dot": 0.0,
                                        "initial.phi": 0.0}), "ftsmc")


@pytest.mark.parametrize("axis", ["x", "y"])
def test_nonlinear_error_derivatives_match_finite_differences(nominal_ftsmc, x_only_ftsmc, axis):
    """e_dot is the derivative of e and e_ddot that of e_dot, along the flight (the torque is
    held between ticks, so the samples are one control period apart)."""
    res = x_only_ftsmc if axis == "x" else nominal_ftsmc
    terms = _error_terms(res, axis)
    t = res.t
    assert _relative_mismatch(_central_difference(t, terms[:, 0]), terms[1:-1, 1]) < 2e-3
    # e_ddot jumps with the torque at every tick: compare (e_dot(t+h) - e_dot(t)) / h with the
    # trapezoidal mean of e_ddot over [t, t+h] under the torque held from t.
    torque = res.column("tau_phi" if axis == "y" else "tau_theta")
    held_end = _error_terms(res, axis, torque=torque[:-1], states=res.states[1:])
    fd = np.diff(terms[:, 1]) / np.diff(t)
    mean = 0.5 * (terms[:-1, 2] + held_end[:, 2])
    assert _relative_mismatch(fd, mean) < 2e-3


def test_recorded_error_equals_controller_error(nominal_ftsmc):
    terms = _error_terms(nominal_ftsmc, "y")
    np.testing.assert_array_equal(terms[:, 0], nominal_ftsmc.column("e_y"))


def _reaching_rate(channel, s):
    return lib.qs_ftsmc_reaching_law(channel, s, s)


def _simulated_reaching_time(channel, s0, eps, steps=4000, horizon=None):
    """RK4 on s_dot = reaching law until |s| <= eps; the step is horizon / steps."""
    s, t = s0, 0.0
    h = horizon / steps
    while abs(s) > eps:
        k1 = _reaching_rate(channel, s)
        k2 = _reaching_rate(channel, s + 0.5 * h * k1)
        k3 = _reaching_rate(channel, s + 0.5 * h * k2)
        k4 = _reaching_rate(channel, s + h * k3)
        s_next = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if abs(s_next) <= eps:  # interpolate the crossing of |s| = eps within the step
            return t + h * (abs(s) - eps) / (abs(s) - abs(s_next))
        s, t = s_next, t + h
    return t


def _exact_reaching_time(c, s_from, s_to=0.0):
    def integrand(s):
        return 1.0 / (c.k1 + c.k2 * s ** c.alpha + c.k3 * s ** c.gamma + c.k4 * s)
    # quad over each decade: the integrand spans many orders of magnitude
    edges = [s_to] + [10.0 ** k for k in range(-6, 13) if s_to < 10.0 ** k < s_from] + [s_from]
    return sum(quad(integrand, a, b, limit=200)[0] for a, b in zip(edges, edges[1:]))


@pytest.mark.parametrize("s0", np.logspace(-3, 3, 13))
def test_fixed_time_reaching_law_matches_exact_integral(s0):
    """Time for s_dot = -k1 sgn s - k2 |s|^a sgn s - k3 |s|^g sgn s - k4 s to bring s0 to eps,
    against T = integral from eps to |s0| of ds / (k1 + k2 s^a + k3 s^g + k4 s), and below the
    closed-form bound 1/(k2 (a-1)) + 1/(k3 (1-g)) (plus the k1 term that bounds any s0)."""
    sc = quadsmc.load_scenario("paper")
    owner = core.to_c(sc, "ftsmc")   # the cdata that owns the memory c points into
    c = owner.controller.ftsmc.y
    eps = 1e-2 * s0
    exact = _exact_reaching_time(c, s0, eps)
    simulated = _simulated_reaching_time(ffi.addressof(c), s0, eps, horizon=exact)
    assert simulated == pytest.approx(exact, rel=1e-4)
    bound = 1 / (c.k2 * (c.alpha - 1)) + 1 / (c.k3 * (1 - c.gamma))
    assert _exact_reaching_time(c, s0) < bound


def test_reaching_time_is_bounded_uniformly():
    """Fixed time: T(s0) saturates as s0 grows (the k2 |s|^alpha term)."""
    owner = core.to_c(quadsmc.load_scenario("paper"), "ftsmc")
    c = owner.controller.ftsmc.y
    times = [_exact_reaching_time(c, s0) for s0 in (1e2, 1e4, 1e6, 1e8)]
    assert all(b > a for a, b in zip(times, times[1:]))
    increments = np.diff(times)
    assert np.all(increments[1:] < 0.2 * increments[:-1])  # tail ~ 2 / (k2 sqrt(s0))
    assert times[-1] < 1 / (c.k2 * (c.alpha - 1)) + 1 / (c.k3 * (1 - c.gamma))


@pytest.mark.parametrize("controller", ["ftsmc", "ntsmc"])
def test_hover_is_an_equilibrium(controller):
    sc = _nominal(**{"initial.x": 6.0, "initial.y": 6.0, "initial.z": 4.0, "initial.theta": 0.0,
                     "initial.phi": 0.0, "initial.psi": 0.0, "initial.x_dot": 0.0,
                     "initial.y_dot": 0.0, "initial.z_dot": 0.0, "sim.duration": 5.0})
    res = quadsmc.simulate(sc, controller)
    assert res.ok
    hover = np.array([6.0, 6.0, 4.0] + [0.0] * 9)
    np.testing.assert_allclose(res.states, np.tile(hover, (len(res.t), 1)), atol=1e-12)
    np.testing.assert_allclose(res.column("u"), sc.plant.m * sc.plant.g, rtol=1e-14)
    np.testing.assert_allclose(res.inputs[:, 1:], 0.0, atol=1e-12)


@pytest.mark.parametrize("controller", ["ftsmc", "ntsmc"])
@pytest.mark.parametrize("axis,angle,sign", [("x", "theta", -1.0), ("y", "phi", 1.0)])
def test_positive_step_moves_toward_target(controller, axis, angle, sign):
    """From hover at the origin, a +1 m step: the vehicle tilts the way eq. (1) says moves it
    toward +axis (theta < 0 for x, phi > 0 for y) and ends near the target."""
    state = {f"initial.{k}": 0.0 for k in ("x", "y", "theta", "phi", "psi", "x_dot", "y_dot",
                                           "z_dot")}
    sc = _nominal(**state, **{"initial.z": 4.0, "reference.x_d": 0.0, "reference.y_d": 0.0,
                              f"reference.{axis}_d": 1.0, "sim.duration": 20.0})
    res = quadsmc.simulate(sc, controller)
    assert res.ok
    position, tilt = res.column(axis), res.column(angle)
    early = res.t <= 0.5
    assert np.all(sign * tilt[early][1:] >= 0) and sign * tilt[early].sum() > 0
    assert position[res.t <= 2.0][-1] > 0.05
    assert abs(position[-1] - 1.0) < 0.02


def test_paper_ftsmc_holds_the_steps_within_two_percent_from_15s():
    sc = quadsmc.load_scenario("paper")
    res = quadsmc.simulate(sc, "ftsmc")
    assert res.ok
    late = res.t >= 15.0
    for axis in ("x", "y", "z"):
        step = getattr(sc.reference, f"{axis}_d") - getattr(sc.initial, axis)
        error = res.column(axis)[late] - getattr(sc.reference, f"{axis}_d")
        assert np.max(np.abs(error)) < 0.02 * abs(step), axis


@pytest.mark.parametrize("controller", ["ftsmc", "ntsmc"])
def test_same_scenario_gives_identical_output(controller):
    a = quadsmc.simulate("paper", controller)
    b = quadsmc.simulate("paper", controller)
    assert a.records.tobytes() == b.records.tobytes()
    assert a.metrics == b.metrics


def test_substeps_converge_to_the_same_flight():
    """RK4 substeps refine the plant only: with the controller rate fixed, 1 and 4 substeps
    give nearly the same flight (the plant error is O(h^4))."""
    sc = quadsmc.load_scenario("paper-nominal")
    one = quadsmc.simulate(sc, "ftsmc")
    four = quadsmc.simulate(quadsmc.load_scenario(sc, {"sim.substeps": 4}), "ftsmc",
                            record_every=4)
    np.testing.assert_allclose(one.states, four.states, atol=1e-9)


def test_literal_reaching_law_leaves_a_steady_offset():
    """eq. (26) as printed (-k4 y): at y = y_d the term -k4 y_d does not vanish, so s, e and the
    position settle away from the target."""
    sc = quadsmc.load_scenario("paper-nominal", {"ftsmc.reaching_linear_term": "position"})
    res = quadsmc.simulate(sc, "ftsmc")
    assert abs(res.metrics["y"]["final_error"]) > 0.5
    assert res.metrics["y"]["settling_time_2pct"] is None


def test_printed_x_sign_diverges_and_is_reported():
    sc = quadsmc.load_scenario("paper", {"ftsmc.x_sign": "printed"})
    res = quadsmc.simulate(sc, "ftsmc")
    assert res.failure is not None
    assert "pi/2" in res.failure.cause
    assert math.isclose(res.t[-1], res.failure.time)
    assert abs(res.failure.state["theta"]) >= math.pi / 2 or abs(res.failure.state["phi"]) \
        >= math.pi / 2


def test_thrust_domain_guard():
    """A set-point far below drives r below -g: eq. (2) has no positive thrust; the run stops."""
    sc = quadsmc.load_scenario("paper-nominal", {"reference.z_d": -100.0})
    res = quadsmc.simulate(sc, "ftsmc")
    assert res.failure is not None and "g + r" in res.failure.cause
    assert res.failure.time == 0.0


# --- the laws for references (issue 9): derivatives by finite differences along tracking flights
# on the paper's plant, without disturbances, from rest at (circle) or 0.3 m off (polynomial) the
# reference's start, so that the flights carry a transient as well as the tracking. x/pitch
# flights keep y at rest (phi = 0), where the design model of eq. (30) is exact; y/roll's model
# (5b) is exact whatever theta.

_REST = {f"initial.{k}": 0.0 for k in ("theta", "phi", "psi", "x_dot", "y_dot", "z_dot")}


def _circle(radius):
    return {"plant.model": "paper", "reference.kind": "circle",
            "reference.center": [0.0, 0.0, 1.0], "reference.radius": radius,
            "reference.freq": [0.2, 0.2, 0.3], "initial.x": radius[0], "initial.y": 0.0,
            "initial.z": 1.0, "sim.duration": 12.0, **_REST}


def _polynomial(points):
    return {"plant.model": "paper", "reference.kind": "polynomial", "reference.waypoints": points,
            "reference.segment_times": [3.0] * (len(points) - 1),
            "initial.x": points[0][0] + 0.3, "initial.y": points[0][1] + 0.3 * (points[1][1] != 0),
            "initial.z": points[0][2],
            "sim.duration": 3.0 * (len(points) - 1) - 0.1, **_REST}   # the snap jumps at the end


TRACKING_FLIGHTS = {
    "circle": _circle([1.0, 1.0, 0.3]),
    "circle-x": _circle([1.0, 0.0, 0.3]),
    "polynomial": _polynomial([[0.0, 0.0, 1.0], [1.0, 0.5, 1.5], [2.0, -0.5, 1.0],
                               [3.0, 0.0, 1.2]]),
    "polynomial-x": _polynomial([[0.0, 0.0, 1.0], [1.0, 0.0, 1.5], [2.0, 0.0, 1.0],
                                 [3.0, 0.0, 1.2]]),
}


@pytest.fixture(scope="module")
def tracking_flights():
    return {name: quadsmc.simulate(_nominal(**o), "ftsmc") for name, o in TRACKING_FLIGHTS.items()}


@pytest.mark.parametrize("flight", ["circle", "polynomial"])
@pytest.mark.parametrize("name,derivative", [("r", "r_dot"), ("r_dot", "r_ddot")])
def test_tracking_r_derivatives_match_finite_differences(tracking_flights, flight, name,
                                                         derivative):
    """eq. (20) for a reference: r = z_d_ddot - k_z1 (z_dot - z_d_dot) - k_z2 (z - z_d), and r_dot,
    r_ddot with the reference's jerk and snap, are the derivatives of r and r_dot along flights
    whose z_d moves (a vertical sinusoid, a polynomial)."""
    res = tracking_flights[flight]
    assert res.ok and np.ptp(res.column("z_d")) > 0.3
    fd = _central_difference(res.t, res.column(name))
    assert _relative_mismatch(fd, res.column(derivative)[1:-1]) < 5e-3


@pytest.mark.parametrize("flight,axis", [("circle", "y"), ("polynomial", "y"),
                                         ("circle-x", "x"), ("polynomial-x", "x")])
def test_tracking_error_derivatives_match_finite_differences(tracking_flights, flight, axis):
    """E = nu_dot + nu on the tracking error eps = p - p_d (nu = eps_dot + k eps), its E_dot with
    the reference's jerk and E_ddot with its snap: each the derivative of the one before along
    tracking flights (E_ddot under the torque held over each tick)."""
    res = tracking_flights[flight]
    assert res.ok
    if axis == "x":
        assert np.max(np.abs(res.column("phi"))) == 0.0   # the flight the x model is exact on
    terms = _error_terms(res, axis)
    t = res.t
    # one tick apart against the trapezoidal mean of the derivative at its two ends: the sgn of
    # the reaching law flips the torque from tick to tick once sliding, so E_dot (through the
    # angle rate) zigzags at the tick, and a central difference over two ticks would average that
    assert _relative_mismatch(np.diff(terms[:, 0]) / np.diff(t),
                              0.5 * (terms[:-1, 1] + terms[1:, 1])) < 2e-3
    torque = res.column("tau_phi" if axis == "y" else "tau_theta")
    held_end = _error_terms(res, axis, torque=torque[:-1], states=res.states[1:])
    fd = np.diff(terms[:, 1]) / np.diff(t)
    assert _relative_mismatch(fd, 0.5 * (terms[:-1, 2] + held_end[:, 2])) < 2e-3
    np.testing.assert_array_equal(terms[:, 0], res.column(f"e_{axis}"))


def test_tracking_error_is_the_tracking_one(tracking_flights):
    """E is built from eps = y - y_d and the reference's acceleration: at a sample,
    E = ((g + r) tan(phi) - y_d_ddot) + (eps_dot + k eps) + k eps_dot, computed here from the
    record and the circle's closed form (y_d = sin(2 pi 0.2 t))."""
    res = tracking_flights["circle"]
    k, w = res.scenario.ftsmc.k_y, 2 * math.pi * 0.2
    t = res.t
    eps = res.column("y") - np.sin(w * t)
    eps_dot = res.column("y_dot") - w * np.cos(w * t)
    accel = (res.scenario.model.g + res.column("r")) * np.tan(res.column("phi"))
    expected = (accel + w * w * np.sin(w * t)) + (eps_dot + k * eps) + k * eps_dot
    np.testing.assert_allclose(res.column("e_y"), expected, rtol=0, atol=1e-12)
