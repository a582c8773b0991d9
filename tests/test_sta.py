"""The super-twisting controller `sta` (native/src/flight/sta.c, docs/controllers.md) against
theory and against the SE(3) baseline: the scalar algorithm s_dot = u + d(t), |d_dot| <= L, reaches
s = 0 in finite time within Moreno and Osorio's Lyapunov bound, with the homogeneity of a
finite-time law, holds it to the O(h^2) accuracy of a sampled 2-sliding mode, and fails as the
theory says when Levant's condition is broken; the condition is enforced on load; hover is an
equilibrium; the integrator cancels a constant disturbance that SE(3) leaves as an exact offset;
the step response moves the right way on every axis; every reference on both plants; tracking on
RotorPy's circle; the boundary layer's effect on the moments."""
from __future__ import annotations

import math

import numpy as np
import pytest

import quadsmc
from quadsmc import ScenarioError
from quadsmc._core import ffi, lib
from quadsmc.params import STA_BOUNDS, Sta

from conftest import run_cli

AT_REST = {"initial.theta": 0.0, "initial.phi": 0.0, "initial.psi": 0.0, "initial.x_dot": 0.0,
           "initial.y_dot": 0.0, "initial.z_dot": 0.0}
PLANTS = {"paper": {}, "crazyflie": {"plant.model": "rigid-body", "plant.vehicle": "crazyflie"},
          "hummingbird": {"plant.model": "rigid-body", "plant.vehicle": "hummingbird"}}


def _hover_at(x, y, z, **more):
    """paper-nominal at rest at (x, y, z), the reference there unless `more` moves it."""
    keys = {**AT_REST, "initial.x": x, "initial.y": y, "initial.z": z, "reference.x_d": x,
            "reference.y_d": y, "reference.z_d": z, "reference.psi_d": 0.0}
    keys.update(more)
    return keys


def _fly(preset, controller="sta", **keys):
    return quadsmc.simulate(quadsmc.load_scenario(preset, keys), controller)


def _position_error(res):
    return np.stack([res.column(a) - res.column(a + "_d") for a in "xyz"], axis=1)


def _rms_after(res, t0):
    e = _position_error(res)[res.t >= t0]
    return float(np.sqrt(np.mean(np.sum(e ** 2, axis=1))))


def _moment_variation(res, t0=0.0):
    """Total variation of the commanded body moment (rigid body) after t0, N m."""
    keep = res.t >= t0
    return sum(float(np.abs(np.diff(res.column(c)[keep])).sum()) for c in ("M_x", "M_y", "M_z"))


# ---------------------------------------------------------------- the scalar algorithm

def _loop(k1, k2, kind=lib.QS_SWITCH_SGN, width=0.1):
    loop = ffi.new("qs_sta_loop *")
    loop.k1, loop.k2 = k1, k2
    loop.switching.kind, loop.switching.width = kind, width
    return loop


def _scalar_flight(loop, s0, h, t_end, d=None, D=None, v0=0.0):
    """s_dot = u + d(t) with the core's qs_super_twisting, u held over each step h, d integrated
    exactly by its antiderivative D: the samples t, s, v."""
    n = int(round(t_end / h))
    t = np.arange(n + 1) * h
    s, v = np.empty(n + 1), np.empty(n + 1)
    s[0], v[0] = s0, v0
    vc = ffi.new("qs_real *", v0)
    dD = np.diff(D(t)) if D is not None else np.zeros(n)
    for k in range(n):
        u = lib.qs_super_twisting(loop, s[k], h, vc)
        s[k + 1] = s[k] + u * h + dD[k]
        v[k + 1] = vc[0]
    return t, s, v


def _lyapunov(k1, k2):
    """Moreno and Osorio (2012): V = z^T P z, z = (|s|^(1/2) sgn s, v), for the unperturbed
    algorithm V_dot = -|z_1|^-1 z^T Q z <= -gamma V^(1/2), so s = v = 0 is reached by
    T = 2 V(0)^(1/2) / gamma. P and Q as derived in docs/controllers.md."""
    P = 0.5 * np.array([[4 * k2 + k1 ** 2, -k1], [-k1, 2.0]])
    Q = 0.5 * k1 * np.array([[2 * k2 + k1 ** 2, -k1], [-k1, 1.0]])
    p, q = np.linalg.eigvalsh(P), np.linalg.eigvalsh(Q)
    return P, q[0] * math.sqrt(p[0]) / p[-1]


def _lyapunov_value(P, s, v):
    z = np.stack([np.sqrt(np.abs(s)) * np.sign(s), v])
    return np.einsum("i...,ij,j...->...", z, P, z)


def _reaching_time(t, s, v, P, fraction):
    """First time V falls below fraction * V(0)."""
    V = _lyapunov_value(P, s, v)
    below = np.nonzero(V <= fraction * V[0])[0]
    return t[below[0]] if below.size else math.inf


@pytest.mark.parametrize("s0", [0.5, 2.0, -8.0])
def test_unperturbed_reaching_within_the_lyapunov_bound(s0):
    """From (s0, 0) the algorithm reaches V <= 1e-8 V(0) before Moreno and Osorio's bound
    2 V(0)^(1/2) / gamma on the time to reach s = v = 0 (a conservative bound: 139 s for s0 = 0.5,
    reached in 0.57 s), and holds s there."""
    L = 1.0
    k1, k2 = Sta.K1_PER_ROOT_L * math.sqrt(L), Sta.K2_PER_L * L
    P, gamma = _lyapunov(k1, k2)
    bound = 2 * math.sqrt(_lyapunov_value(P, np.array(s0), np.array(0.0))) / gamma
    t, s, v = _scalar_flight(_loop(k1, k2), s0, 1e-4, 10.0)
    reached = _reaching_time(t, s, v, P, 1e-8)
    assert reached < min(bound, 5.0)
    assert np.max(np.abs(s[t >= reached])) < 1e-6     # and holds it


def test_reaching_time_scales_as_a_finite_time_law():
    """The algorithm is homogeneous of degree -1 (s ~ c^2, v ~ c, t ~ c): from 4 s0 the time to
    reach the same fraction of V(0) doubles, T(4 s0) = 2 T(s0); an asymptotic (linear) law would
    add a constant instead."""
    k1, k2 = Sta.K1_PER_ROOT_L, Sta.K2_PER_L
    P, _ = _lyapunov(k1, k2)
    times = []
    for s0 in (1.0, 4.0, 16.0):
        t, s, v = _scalar_flight(_loop(k1, k2), s0, 1e-4, 30.0)
        times.append(_reaching_time(t, s, v, P, 1e-6))
    assert times[1] / times[0] == pytest.approx(2.0, rel=0.01)
    assert times[2] / times[1] == pytest.approx(2.0, rel=0.01)


def _bounded_disturbance(L, omega=2.0, bias=0.3):
    """d = bias + (L / omega) sin(omega t): |d_dot| <= L; and its antiderivative."""
    return (lambda t: bias + L / omega * np.sin(omega * t),
            lambda t: bias * t - L / omega ** 2 * np.cos(omega * t))


def test_perturbed_sliding_is_held_to_second_order_accuracy():
    """With |d_dot| <= L and the derived gains (Levant's condition holds) s reaches 0 and holds
    it: the sampled 2-sliding mode keeps |s| = O(h^2) and v = -d + O(h) (Levant 1993), so halving
    the step quarters the worst |s| after convergence."""
    L = 1.0
    k1, k2 = Sta.K1_PER_ROOT_L * math.sqrt(L), Sta.K2_PER_L * L
    d, D = _bounded_disturbance(L)
    worst, worst_v = [], []
    for h in (2e-3, 1e-3, 5e-4):
        t, s, v = _scalar_flight(_loop(k1, k2), 1.0, h, 12.0, D=D)
        after = t >= 8.0
        worst.append(np.max(np.abs(s[after])))
        worst_v.append(np.max(np.abs(v[after] + d(t[after]))))
        assert worst[-1] < 10 * h * h
        assert worst_v[-1] < 10 * h
    ratios = np.array(worst[:-1]) / np.array(worst[1:])
    assert np.all((ratios > 2.5) & (ratios < 6.5)), ratios


def test_a_disturbance_slope_above_k2_breaks_the_sliding_mode():
    """Levant's condition needs k2 > L: with d = L t and k2 = L / 2 the integrator cannot follow
    the disturbance, z = v + d grows as (L - k2) t, and s with it, as the quasi-steady
    (z / k1)^2 ~ t^2: no sliding mode at all."""
    L = 1.0
    k2 = 0.5 * L
    k1 = 3.0
    t, s, v = _scalar_flight(_loop(k1, k2), 0.0, 1e-3, 20.0, D=lambda t: 0.5 * L * t * t)
    assert np.all(np.diff(s[t > 1]) > 0)
    assert s[-1] / s[t <= 10][-1] > 3.0
    assert s[-1] == pytest.approx(((L - k2) * t[-1] / k1) ** 2, rel=0.25)
    assert (v[-1] + L * t[-1]) == pytest.approx((L - k2) * t[-1], rel=1e-3)


def test_a_fast_disturbance_beyond_the_bound_leaves_chattering():
    """d = A sin(w t) with A w = 4 k2 (the bound four times too small): s never settles to the
    O(h^2) band the satisfied condition gives; it oscillates with an amplitude thousands of times
    larger."""
    k1, k2, h = Sta.K1_PER_ROOT_L, Sta.K2_PER_L, 1e-3
    A, w = 2.0, 4.0          # A w = 8 = 4 k2
    t, s, v = _scalar_flight(_loop(k1, k2), 0.0, h, 20.0,
                             D=lambda t: -A / w * np.cos(w * t))
    assert np.max(np.abs(s[t > 10])) > 1e3 * 10 * h * h


# ---------------------------------------------------------------- gains and the condition

def test_defaults_are_derived_from_L_and_satisfy_levants_condition():
    for plant, keys in PLANTS.items():
        sta = quadsmc.load_scenario("paper-nominal", keys).sta
        for loop, L in zip(Sta.LOOPS, STA_BOUNDS[plant]):
            k1, k2 = sta.gains(loop)
            assert getattr(sta, f"L_{loop}") == L
            assert (k1, k2) == (3.5 * math.sqrt(L), 2 * L)
            assert k2 > L and k1 ** 2 >= 4 * L * (k2 + L) / (k2 - L)


def test_a_given_L_derives_the_gains_left_at_zero():
    sta = quadsmc.load_scenario("crazyflie-circle", {"sta.L_position": 4.0}).sta
    assert sta.gains("position") == (7.0, 8.0)
    varied = quadsmc.scenario.with_values(quadsmc.load_scenario("crazyflie-circle"),
                                          {"sta.L_position": 9.0})   # as Monte Carlo varies it
    assert varied.sta.gains("position") == (10.5, 18.0)


@pytest.mark.parametrize("keys,named", [
    ({"sta.k1_position": 0.5}, ("sta.k1_position = 0.5", "sta.k2_position = 1.0 (0: derived",
                                "sta.L_position = 0.5", "= 6")),
    ({"sta.k2_attitude": 20.0}, ("sta.k2_attitude = 20.0", "k2 > L = 20.0",
                                 "sta.L_attitude")),
    # the "practical" choice k1 = 1.5 sqrt(L), k2 = 1.1 L does not satisfy the condition:
    # it needs k1^2 >= 4 L (2.1 L) / (0.1 L) = 84 L
    ({"sta.L_attitude": 1.0, "sta.k1_attitude": 1.5, "sta.k2_attitude": 1.1},
     ("sta.k1_attitude = 1.5", "= 84", "sta.k2_attitude = 1.1", "sta.L_attitude = 1.0")),
])
def test_levants_condition_is_an_exit_2_error_naming_the_gains(tmp_path, keys, named):
    args = [a for k, v in keys.items() for a in ("--set", f"{k}={v}")]
    done = run_cli("run", "crazyflie-circle", "--controller", "sta", *args,
                   "--out", tmp_path / "out")
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Levant's condition" in lines[0]
    for text in named:
        assert text in lines[0]
    assert not (tmp_path / "out").exists()
    with pytest.raises(ScenarioError):   # and in the API, Monte Carlo's path included
        quadsmc.scenario.with_values(quadsmc.load_scenario("crazyflie-circle"), keys)


# ---------------------------------------------------------------- flights

@pytest.mark.parametrize("plant", PLANTS)
def test_hover_is_an_equilibrium(plant):
    """At rest at its reference the vehicle stays there: exactly on the paper plant and the
    Crazyflie; on the Hummingbird within 2 micrometres (its hover rotor speed is rounded; sgn
    answers the rounding's 1e-16 m/s^2 with its k2 dt discretisation)."""
    res = _fly("paper-nominal", **PLANTS[plant], **_hover_at(0.0, 0.0, 1.0),
               **{"sim.duration": 5.0})
    assert res.ok
    drift = np.max(np.abs(res.states[:, :6] - res.states[0, :6]))
    assert drift <= (0.0 if plant != "hummingbird" else 2e-6)


def test_recorded_sliding_variable_is_e_v_plus_lambda_e_p():
    res = _fly("paper-nominal", **_hover_at(0.0, 0.0, 1.0, **{"reference.x_d": 0.3}),
               **{"sim.duration": 2.0})
    lam = res.scenario.sta.lambda_position
    expected = res.column("x_dot") + lam * (res.column("x") - 0.3)
    np.testing.assert_allclose(res.column("s_x"), expected, rtol=0, atol=1e-12)


def test_integrator_cancels_a_constant_disturbance_that_se3_leaves_as_an_offset():
    """A constant 0.5 m/s^2 along x (Gamma_x = 0.5 sin(pi/2)) on the paper plant: SE(3)'s PD holds
    the exact offset d / kp = 0.5 / 6.5 m; the super-twisting integrator converges to -d and
    removes it: what remains is its sampled chattering about x_d (0.2 mm, mean 1e-6 m)."""
    keys = {**_hover_at(0.0, 0.0, 1.0), "disturbance.x.amplitude": 0.5,
            "disturbance.x.omega": 0.0, "disturbance.x.phase": math.pi / 2,
            "sim.duration": 15.0}
    se3, sta = _fly("paper-nominal", "se3", **keys), _fly("paper-nominal", **keys)
    assert se3.column("x")[-1] == pytest.approx(0.5 / 6.5, rel=1e-4)
    x = sta.column("x")[sta.t >= 10.0]
    assert abs(np.mean(x)) < 1e-5 and np.max(np.abs(x)) < 1e-3


STEPS = [("x", 0.3), ("x", -0.3), ("y", 0.3), ("y", -0.3), ("z", 0.3), ("z", -0.3),
         ("psi", 0.5), ("psi", -0.5)]


@pytest.mark.parametrize("plant", ["paper", "crazyflie", "hummingbird"])
@pytest.mark.parametrize("axis,step", STEPS)
def test_step_moves_the_right_way_on_every_axis(plant, axis, step):
    """A step on one axis: within 0.5 s the axis has moved a tenth of the way and in the step's
    direction, by 6 s it is within 2 % of the step (yaw 5 %), and the other positions stay within
    2 cm."""
    keys = _hover_at(0.0, 0.0, 1.0, **{f"reference.{axis}_d": ({"z": 1.0}.get(axis, 0.0) + step)},
                     **{"sim.duration": 8.0})
    res = _fly("paper-nominal", **PLANTS[plant], **keys)
    assert res.ok
    value = res.column(axis) - res.column(axis)[0]
    early, late = value[res.t <= 0.5], value[res.t >= 6.0]
    assert early[-1] / step > 0.1
    assert np.min(early / step) > -0.02          # never first the wrong way
    assert np.max(np.abs(late - step)) < (0.05 if axis == "psi" else 0.02) * abs(step)
    for other in "xyz":
        if other != axis:
            assert np.max(np.abs(res.column(other) - res.column(other)[0])) < 0.02


def _write_path(path):
    t = np.linspace(0.0, 20.0, 201)
    rows = np.column_stack([t, np.sin(0.3 * t), 0.5 * np.cos(0.2 * t) - 0.5,
                            1 + 0.2 * np.sin(0.5 * t)])
    np.savetxt(path, rows, delimiter=",", header="t,x,y,z", comments="")
    return path


REFERENCES = {
    "setpoint": {"reference.x_d": 0.5, "reference.y_d": -0.5, "reference.z_d": 1.5},
    "circle": {"reference.kind": "circle", "reference.center": [0.0, 0.0, 1.0],
               "reference.radius": [1.0, 1.0, 0.0], "reference.freq": [0.2, 0.2, 0.0],
               "initial.x": 1.0},
    "lissajous": {"reference.kind": "lissajous", "reference.B": 0.5, "reference.b": 2.0},
    "polynomial": {"reference.kind": "polynomial",
                   "reference.waypoints": [[0.0, 0.0, 1.0], [1.0, 0.0, 1.5], [1.0, 1.0, 1.0],
                                           [0.0, 1.0, 1.2], [0.0, 0.0, 1.0]]},
    "file": {"reference.kind": "file"},
}


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("kind", REFERENCES)
def test_every_reference_on_both_plants_stays_in_the_domain(tmp_path, plant, kind):
    """Each reference kind on the paper plant and both vehicles: no domain exit, and within 3 cm
    RMS after the first 3 s (measured: 0.02 to 1.9 cm)."""
    keys = {**_hover_at(0.0, 0.0, 1.0), **REFERENCES[kind], "sim.duration": 15.0}
    if kind == "file":
        keys["reference.file"] = str(_write_path(tmp_path / "path.csv"))
    res = _fly("paper-nominal", **PLANTS[plant], **keys)
    assert res.ok, res.failure.message()
    assert _rms_after(res, 3.0) < 0.03


def test_every_preset_flies():
    for name in quadsmc.preset_names():
        res = _fly(name)
        assert res.ok, (name, res.failure.message() if res.failure else "")


# ---------------------------------------------------------------- tracking and chattering

CIRCLE_PERIOD = 5.0   # s: crazyflie-circle's 0.2 Hz
SE3_ROTORPY_RMS = 0.0125   # m: RotorPy's SE3Control on this circle, RMS after 3 s (facts)


@pytest.fixture(scope="module")
def circle():
    return {c: _fly("crazyflie-circle", c) for c in ("se3", "sta")}


def test_circle_tracking_beats_se3(circle):
    """crazyflie-circle after the first period: the super-twisting controller within RotorPy's
    SE(3) figure (1.25 cm) and below quadsmc's SE(3) on the same flight. Justified: both share the
    thrust-vector geometry and the acceleration feed-forward; the integrator of the position loop
    also cancels the slowly turning rotor drag (0.245 1/s x 1.26 m/s) that SE(3)'s PD leaves as a
    lag. Measured: 0.59 cm against 1.25 cm."""
    sta, se3 = (_rms_after(circle[c], CIRCLE_PERIOD) for c in ("sta", "se3"))
    assert circle["sta"].ok
    assert sta < SE3_ROTORPY_RMS
    assert sta < 0.6 * se3


@pytest.mark.parametrize("switching", ["sat", "tanh"])
def test_boundary_layer_keeps_the_circle_and_calms_the_moments(circle, switching):
    res = _fly("crazyflie-circle", **{"sta.switching_position": switching,
                                      "sta.switching_attitude": switching})
    assert _rms_after(res, CIRCLE_PERIOD) < SE3_ROTORPY_RMS
    assert _moment_variation(res, 1.0) < 0.8 * _moment_variation(circle["sta"], 1.0)


@pytest.mark.parametrize("switching", ["sat", "tanh"])
def test_boundary_layer_cuts_the_moment_variation_on_the_hummingbird(switching):
    """hummingbird-lissajous: with sgn the moments chatter (total variation 145 N m after the
    first second); the boundary layer cuts that more than tenfold (measured 220 and 290 fold) at a
    tracking cost that stays under 5 mm RMS (measured 0.9 mm with sgn, 3 mm with the layer)."""
    sgn = _fly("hummingbird-lissajous")
    smooth = _fly("hummingbird-lissajous", **{"sta.switching_position": switching,
                                              "sta.switching_attitude": switching})
    assert _moment_variation(smooth, 1.0) < 0.1 * _moment_variation(sgn, 1.0)
    assert _rms_after(smooth, 2 * math.pi) < 0.005


def test_boundary_layer_removes_the_limit_cycle_after_a_step():
    """After a step the Crazyflie's motor lag (72 ms) turns the sgn law into a limit cycle of
    about 0.08 rad in roll and pitch; the boundary layer brings it below 0.02 rad."""
    keys = _hover_at(0.0, 0.0, 1.0, **{"reference.x_d": 0.5, "reference.y_d": -0.5,
                                       "reference.z_d": 1.5}, **{"sim.duration": 10.0})
    tilts = {}
    for switching in ("sgn", "sat"):
        res = _fly("paper-nominal", **PLANTS["crazyflie"], **keys,
                   **{"sta.switching_position": switching, "sta.switching_attitude": switching})
        tilts[switching] = np.max(np.abs(res.states[res.t >= 5.0, 3:5]))
    assert tilts["sgn"] > 0.04
    assert tilts["sat"] < 0.02


def test_rotorpy_flies_sta_through_the_adapter():
    """quadsmc.rotorpy runs sta inside RotorPy 3.0.0 (its Multirotor, circle and Environment at
    500 Hz): the circle is tracked within 2 cm RMS after the first period."""
    pytest.importorskip("rotorpy")
    from rotorpy.environments import Environment
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor
    from rotorpy.wind.default_winds import NoWind

    from quadsmc.rotorpy import QuadsmcController
    rate = 500.0
    trajectory = ThreeDCircularTraj(center=np.array([0, 0, 1.0]), radius=np.array([1, 1, 0.0]),
                                    freq=np.array([0.2, 0.2, 0.0]))
    hover = math.sqrt(quad_params["mass"] * 9.81 / (4 * quad_params["k_eta"]))
    start = {"x": np.array([1.0, 0.0, 1.0]), "v": np.zeros(3), "q": np.array([0, 0, 0, 1.0]),
             "w": np.zeros(3), "wind": np.zeros(3), "rotor_speeds": np.full(4, hover)}
    vehicle = Multirotor(quad_params, initial_state=start, control_abstraction="cmd_motor_speeds")
    controller = QuadsmcController(quad_params, controller="sta", scenario="crazyflie-circle",
                                   rate_hz=rate)
    env = Environment(vehicle=vehicle, controller=controller, trajectory=trajectory,
                      wind_profile=NoWind(), sim_rate=rate)
    np.random.seed(0)
    out = env.run(t_final=8.0, terminate=False, plot=False, animate_bool=False, verbose=False)
    t, x, x_d = out["time"], out["state"]["x"], out["flat"]["x"]
    keep = t >= CIRCLE_PERIOD
    assert np.sqrt(np.mean(np.sum((x[keep] - x_d[keep]) ** 2, axis=1))) < 0.02
