"""The paper's laws on paths (issue 9, items 1, 2 and 4): the set-point flights unchanged byte for
byte, hover an equilibrium and steps the right way on both plants, the circle against SE(3), the
yaw-aligned design frame and the wrapped yaw error, the offset a steady wind leaves and what the
measured and observed accelerations make of it, the observer's designed rate, and the chattering
remedies. The derivatives of the laws along tracking flights are in test_controllers.py."""
from __future__ import annotations

import hashlib
import math
import platform
import sys

import numpy as np
import pytest

import quadsmc
from quadsmc import core
from quadsmc._core import ffi, lib
from quadsmc.output import write_timeseries
from quadsmc.scenario import ScenarioError

# --- the set-point flights of today, byte for byte ------------------------------------------------

# sha256 of `quadsmc run PRESET --controller CONTROLLER`'s timeseries.csv before the laws took
# references (the round-2 baseline), on x86-64 Linux; taken again, once, when the core's own sin
# and cos replaced libm's (issue 10, docs/lanes.md: the last bits moved, at most 1e-12 of a
# column's range for FTSMC and 6e-11 for NTSMC, whose sgn flips with them). paper-dryden's taken
# again, once, when the turbulence's draws took the core's own log, sin and cos (2026-12-25,
# docs/lanes.md "The core's own atan2 and Box-Muller": at most 5e-13 of a column's range for
# FTSMC, 5e-11 for NTSMC); the other presets fly no turbulence and did not move.
BASELINE_SHA256 = {
    ("paper", "ftsmc"): "72c33a0fc9fc2f9d5af44d81ed0c7f1d5bf1044dc93dd955277599d48d189ee5",
    ("paper", "ntsmc"): "9ac43052e836618708d308247e7dd838ea3486920a3e6b724cb66bdb78a348c8",
    ("paper-nominal", "ftsmc"): "d4d74e445917cbc923cf93240c2ae37db39929b2fe870ace07a60cc487d47fb2",
    ("paper-nominal", "ntsmc"): "4b9c5f1b8fd5b9eda3ebff811953a63de12eb38298dddae413c53517b27428db",
    ("paper-dryden", "ftsmc"): "ea6e81c12016cc8a8157e2bde099f354a13aac26a1b2e8437c36724a96a71f29",
    ("paper-dryden", "ntsmc"): "731a62968163d2b42755af39709d794278a4db573ebd22dd70c64c918070c851",
    ("paper-gust", "ftsmc"): "d4765676d1e58b202eeb50ed33e56f6ac9d467563856be683b440cb25dd4c972",
    ("paper-gust", "ntsmc"): "bfa72ba969c9ca4e90ffaec723b241064516f4414a3d6b21c540a68858f3b453",
}


@pytest.mark.skipif(sys.platform != "linux" or platform.machine() != "x86_64",
                    reason="the baseline digests were taken with glibc's libm (exp, atan, ...) on x86-64")
@pytest.mark.parametrize("preset,controller", sorted(BASELINE_SHA256))
def test_set_point_flights_are_unchanged_byte_for_byte(tmp_path, preset, controller):
    """For a constant set-point the laws for references are today's laws, operation for
    operation, and the printed sgn is the default remedy: every paper* flight writes the same
    timeseries.csv as before."""
    path = tmp_path / "timeseries.csv"
    write_timeseries(str(path), quadsmc.simulate(preset, controller))
    assert hashlib.sha256(path.read_bytes()).hexdigest() == BASELINE_SHA256[preset, controller]


# --- scenarios ------------------------------------------------------------------------------------

VEHICLES = ("crazyflie", "hummingbird")
PLANTS = ("paper",) + VEHICLES
AT_REST = {f"initial.{k}": 0.0 for k in ("x", "y", "theta", "phi", "psi", "x_dot", "y_dot",
                                         "z_dot", "theta_dot", "phi_dot", "psi_dot")}


def _plant(plant: str) -> dict:
    if plant == "paper":
        return {"plant.model": "paper"}
    return {"plant.model": "rigid-body", "plant.vehicle": plant}


def _hover(plant: str, **overrides) -> quadsmc.Scenario:
    """Hover at (0, 0, 1), yaw 0, without disturbances."""
    values = {**AT_REST, "initial.z": 1.0, "reference.kind": "setpoint", "reference.x_d": 0.0,
              "reference.y_d": 0.0, "reference.z_d": 1.0, "reference.psi_d": 0.0, **_plant(plant)}
    values.update(overrides)
    return quadsmc.load_scenario("paper-nominal", values)


def _rms_position_error(res, t0: float) -> float:
    late = res.t >= t0
    e = np.stack([res.column(a)[late] - res.column(a + "_d")[late] for a in "xyz"])
    return float(np.sqrt(np.mean(np.sum(e ** 2, axis=0))))


# Gains a user would set on the real vehicles (docs/controllers.md): the FTSMC's cascade
# (D + beta)(D + 1)(D + k) eps = 0 at beta = k = 2, a switching gain that dominates the rotor
# drag's moments, the observed acceleration and a boundary layer; the NTSMC's inner loops slowed
# to the rotors' lag and boundary layers on every loop.
FTSMC_VEHICLE = {"ftsmc.k_x": 2.0, "ftsmc.k_y": 2.0, "ftsmc.beta_x": 2.0, "ftsmc.beta_y": 2.0,
                 "ftsmc.k_1x": 10.0, "ftsmc.k_1y": 10.0, "ftsmc.switching": "sat",
                 "ftsmc.acceleration": "observer", "ftsmc.observer_bandwidth": 20.0}
NTSMC_VEHICLE = {"ntsmc.switching": "sat", "yaw.switching": "sat", "ntsmc.beta_phi": 5.0,
                 "ntsmc.beta_theta": 5.0, "ntsmc.command_filter_omega": 10.0,
                 "ntsmc.width_x": 0.2, "ntsmc.width_y": 0.2}


def _gains(plant: str, controller: str) -> dict:
    """Table 1 on the paper's plant, the vehicle gains on the rigid bodies."""
    if plant == "paper":
        return {}
    return FTSMC_VEHICLE if controller == "ftsmc" else NTSMC_VEHICLE


# --- hover and steps ------------------------------------------------------------------------------

@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("controller,mode", [("ftsmc", "nominal"), ("ftsmc", "measured"),
                                             ("ftsmc", "observer"), ("ntsmc", None)])
def test_hover_is_an_equilibrium_on_both_plants(plant, controller, mode):
    """At the set-point, at rest, every variant of both laws commands hover and nothing moves."""
    extra = {"ftsmc.acceleration": mode} if mode else {}
    res = quadsmc.simulate(_hover(plant, **{"sim.duration": 3.0, **extra}), controller)
    assert res.ok
    hover = np.array([0.0, 0.0, 1.0] + [0.0] * 9)
    np.testing.assert_allclose(res.states, np.tile(hover, (len(res.t), 1)), atol=1e-9)
    np.testing.assert_allclose(res.inputs[:, 1:], 0.0, atol=1e-9)
    weight = res.scenario.model.m * res.scenario.model.g
    np.testing.assert_allclose(res.column("u"), weight, rtol=1e-9)


STEPS = {  # axis: (override, column, what shows the right way early, target)
    "x": ({"reference.x_d": 1.0}, "x", lambda r: -r.column("theta"), 1.0),
    "y": ({"reference.y_d": 1.0}, "y", lambda r: r.column("phi"), 1.0),
    "z": ({"reference.z_d": 2.0}, "z", lambda r: r.column("u") - r.column("u")[-1], 2.0),
    "psi": ({"reference.psi_d": 0.5}, "psi", lambda r: r.column("tau_psi"), 0.5),
}


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("controller", ["ftsmc", "ntsmc"])
@pytest.mark.parametrize("axis", sorted(STEPS))
def test_step_moves_the_right_way_on_every_axis(plant, controller, axis):
    """A step on x, y, z or yaw from hover: the first command goes the way that moves the vehicle
    toward the target (theta < 0 for +x, phi > 0 for +y, more thrust for +z, a positive yaw
    torque for +psi, the conventions of eq. 1 on both plants), the vehicle is on its way within
    2 s and ends near the target (its mean over the last 5 of 25 s). Table 1's gains on the
    paper's plant; the vehicle gains on the rigid bodies (with the printed NTSMC's limit cycle the
    Crazyflie's rotor lag turns the switching roll and pitch into a yaw moment it cannot hold)."""
    override, column, early_sign, target = STEPS[axis]
    res = quadsmc.simulate(_hover(plant, **{"sim.duration": 25.0, **_gains(plant, controller),
                                            **override}), controller)
    assert res.ok
    early = (res.t > 0) & (res.t <= 0.2)
    assert early_sign(res)[early].sum() > 0
    start = res.column(column)[0]
    assert (res.column(column)[res.t <= 2.0][-1] - start) / (target - start) > 0.02
    assert abs(np.mean(res.column(column)[res.t >= 20.0]) - target) < 0.05 * abs(target - start)


# --- the circle -----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def circle_se3():
    return quadsmc.simulate("crazyflie-circle", "se3")


def test_circle_se3_is_rotorpys(circle_se3):
    """The baseline: RotorPy's SE3Control flies this circle at about 1.25 cm RMS after 3 s."""
    assert _rms_position_error(circle_se3, 5.0) == pytest.approx(0.0125, abs=0.002)


@pytest.mark.parametrize("controller,gains,bound", [
    ("ftsmc", {}, 0.6), ("ntsmc", {}, 0.3),
    ("ftsmc", FTSMC_VEHICLE, None), ("ntsmc", NTSMC_VEHICLE, None)])
def test_circle_after_the_first_period(circle_se3, controller, gains, bound):
    """crazyflie-circle (1 m, 0.2 Hz, from rest on the circle), RMS position error after the first
    period (5 s). With Table 1's gains the FTSMC's sliding dynamics (D + 0.35)(D + 1)(D + 1) have
    a 2.9 s time constant, so the start (1.26 m/s and 1.58 m/s^2 behind the reference) and the rotor
    drag (about 0.34 m/s^2 at 1.26 m/s, circling at 1.26 rad/s) leave it about 0.5 m behind; the
    NTSMC with the printed sgn limit-cycles in attitude and stays about 0.2 m off. Those are bounds
    on what the paper's gains reach (0.6 m, 0.3 m). With the vehicle gains both must be comparable
    to SE(3): within twice its RMS."""
    res = quadsmc.simulate(quadsmc.load_scenario("crazyflie-circle", gains), controller)
    assert res.ok
    rms = _rms_position_error(res, 5.0)
    assert rms < (bound if bound else 2 * _rms_position_error(circle_se3, 5.0))


REFERENCE_KINDS = {
    "setpoint": {"reference.x_d": 1.0, "reference.y_d": -0.5, "reference.z_d": 1.5},
    "circle": {"reference.kind": "circle", "reference.center": [0.0, 0.0, 1.0],
               "reference.radius": [1.0, 1.0, 0.2], "reference.freq": [0.2, 0.2, 0.1],
               "initial.x": 1.0},
    "lissajous": {"reference.kind": "lissajous", "reference.A": 1.0, "reference.B": 0.5,
                  "reference.a": 1.0, "reference.b": 2.0},
    "polynomial": {"reference.kind": "polynomial",
                   "reference.waypoints": [[0.0, 0.0, 1.0], [1.0, 1.0, 1.5], [2.0, 0.0, 1.0]],
                   "reference.speed": 0.5},
    "file": {"reference.kind": "file"},
}


@pytest.mark.parametrize("plant", ["paper", "crazyflie"])
@pytest.mark.parametrize("controller", ["ftsmc", "ntsmc"])
@pytest.mark.parametrize("kind", sorted(REFERENCE_KINDS))
def test_both_laws_fly_every_reference_kind_on_both_plants(tmp_path, plant, controller, kind):
    """No reference kind is refused any more: each law, Table 1 gains, flies each kind on the
    paper's plant and on the Crazyflie for 20 s without leaving the domain, and stays within 50 cm
    of it over its last 5 s (Table 1 is slow, and the printed NTSMC limit-cycles: up to 30 cm on the
    Crazyflie's circle; the vehicle gains do better, test_circle_after_the_first_period)."""
    values = dict(REFERENCE_KINDS[kind])
    if kind == "file":
        t = np.linspace(0.0, 20.0, 401)
        rows = np.column_stack([t, 0.5 * np.sin(0.3 * t), 0.5 * (1 - np.cos(0.3 * t)),
                                1.0 + 0.2 * np.sin(0.2 * t)])
        path = tmp_path / "path.csv"
        np.savetxt(path, rows, delimiter=",", header="t,x,y,z", comments="")
        values["reference.file"] = str(path)
    res = quadsmc.simulate(_hover(plant, **{"sim.duration": 20.0, **values}), controller)
    assert res.ok
    late = res.t >= 15.0
    error = np.stack([res.column(a)[late] - res.column(a + "_d")[late] for a in "xyz"])
    assert np.max(np.linalg.norm(error, axis=0)) < 0.5


# --- the yaw-aligned design frame and the wrapped yaw error --------------------------------------

@pytest.mark.parametrize("controller,gains", [("ftsmc", FTSMC_VEHICLE), ("ntsmc", NTSMC_VEHICLE)])
def test_rigid_body_channels_are_designed_in_the_yaw_frame(controller, gains):
    """The rigid body's thrust tilts in the yaw-aligned frame: with the frame of the rigid body
    (auto = yaw) the circle is flown as well at a held yaw of 1 or 3 rad as at 0; designed in the
    world frame it is lost."""
    def rms(psi, frame):
        sc = quadsmc.load_scenario("crazyflie-circle", {**gains, "reference.psi_d": psi,
                                                        "initial.psi": psi,
                                                        f"{controller}.frame": frame})
        res = quadsmc.simulate(sc, controller)
        return _rms_position_error(res, 5.0) if res.ok else math.inf
    level = rms(0.0, "auto")
    for psi in (1.0, 3.0):
        assert rms(psi, "auto") < 1.5 * level
    assert rms(1.0, "world") > 10 * level


def test_paper_plant_ignores_yaw_in_its_translation():
    """On the paper's plant (Lozano's simplification: no yaw in the translational equations)
    auto is the world frame, and a held yaw changes nothing in x and y."""
    def flight(psi):
        sc = quadsmc.load_scenario("paper-nominal", {"reference.psi_d": psi, "initial.psi": psi})
        return quadsmc.simulate(sc, "ftsmc")
    a, b = flight(0.0), flight(2.5)
    np.testing.assert_array_equal(a.column("x"), b.column("x"))
    np.testing.assert_array_equal(a.column("y"), b.column("y"))


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("controller", ["ftsmc", "ntsmc"])
def test_yaw_turns_the_short_way_across_pi(plant, controller):
    """psi_d = 3.0 from psi = -3.0: the wrapped error psi - psi_d is +0.28 rad, so the vehicle
    turns by -0.28 rad through -pi (its wrapped error never grows), not by +6 rad the long way
    round. (Table 1 on the paper's plant, the vehicle gains on the rigid bodies: the printed
    NTSMC's limit cycle knocks the vehicles' yaw about by up to 1 rad.)"""
    res = quadsmc.simulate(_hover(plant, **{"reference.psi_d": 3.0, "initial.psi": -3.0,
                                            "sim.duration": 10.0, **_gains(plant, controller)}),
                           controller)
    assert res.ok
    error = np.angle(np.exp(1j * (res.column("psi") - 3.0)))
    assert error[0] == pytest.approx(2 * math.pi - 6.0)
    assert np.max(np.abs(error)) < error[0] + 1e-5
    assert np.abs(error[-1]) < 0.01
    assert np.all(res.column("psi_dot")[(res.t > 0) & (res.t <= 1.0)] < 0)


@pytest.mark.parametrize("plant", ["paper", "crazyflie"])
@pytest.mark.parametrize("controller,gains", [("ftsmc", FTSMC_VEHICLE), ("ntsmc", NTSMC_VEHICLE)])
def test_a_path_that_yaws_through_pi(plant, controller, gains):
    """A minimum-snap path whose yaw runs from 2.6 to 4.4 rad (through pi, at up to 0.67 rad/s):
    the yaw is followed within 0.03 rad (wrapped) and the position within 10 cm."""
    points = [[0.0, 0.0, 1.0, 2.6], [1.0, 1.0, 1.0, 3.6], [2.0, 0.0, 1.0, 4.4]]
    sc = _hover(plant, **gains, **{"reference.kind": "polynomial", "reference.waypoints": points,
                                   "reference.segment_times": [3.0, 3.0], "initial.psi": 2.6,
                                   "sim.duration": 10.0})
    res = quadsmc.simulate(sc, controller)
    assert res.ok
    error = np.angle(np.exp(1j * (res.column("psi") - res.column("psi_d"))))
    assert np.max(np.abs(error)) < 0.03
    assert res.metrics["tracking"]["max_position"] < 0.1


# --- item 2: the offset of a steady wind ----------------------------------------------------------

def _wind_hover(plant: str, **overrides) -> quadsmc.Scenario:
    """Hover in a 2 m/s mean wind toward 45 degrees (both channels), no turbulence; the paper's
    plant with rotor drag d_xy = 0.3 N s/m so that the wind acts."""
    extra = {"plant.d_xy": 0.3} if plant == "paper" else {}
    return _hover(plant, **{"wind.mean_speed": 2.0, "wind.mean_heading": math.pi / 4,
                            "sim.duration": 60.0, **extra, **overrides})


def _steady_offset(res, axis: str) -> float:
    return float(np.mean(res.column(axis)[res.t >= 50.0]))


@pytest.fixture(scope="module")
def nominal_in_wind():
    return quadsmc.simulate(_wind_hover("paper"), "ftsmc")


@pytest.mark.parametrize("axis", ["x", "y"])
def test_nominal_ftsmc_offset_is_the_predicted_one(nominal_in_wind, axis):
    """With the nominal acceleration the error E is blind to a constant disturbance d: at the
    equilibrium a = -d, E_dot = -(1 + k) d, E = (1 + k) d / beta, so the vehicle settles at
    (d / k)(1 + (1 + k)/beta) from the set-point (docs/paper-notes.md), d the drag at that
    steady state (computed here from the plant's drag at the final state)."""
    res = nominal_in_wind
    sc = res.scenario
    c = core.to_c(sc, "ftsmc")
    state = ffi.new("qs_real[12]", res.states[-1].tolist())
    wind = ffi.new("qs_real[3]", [res.column(f"wind_{a}")[-1] for a in "xyz"])
    drag = ffi.new("qs_real[3]")
    lib.qs_drag_accel(ffi.addressof(c.plant), state, wind, drag)
    d = drag[0 if axis == "x" else 1] / sc.plant.m
    k, beta = getattr(sc.ftsmc, f"k_{axis}"), getattr(sc.ftsmc, f"beta_{axis}")
    predicted = (d / k) * (1 + (1 + k) / beta)
    assert predicted > 1.0
    assert _steady_offset(res, axis) == pytest.approx(predicted, rel=0.05)


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("mode", ["measured", "observer"])
def test_measured_and_observed_acceleration_remove_the_offset(plant, mode):
    """The measured (accelerometer) or observed (model + disturbance estimate) acceleration makes
    E see the disturbance: the offset goes below 1 mm on the paper's plant and 5 mm on the
    vehicles, with the noise off (the nominal law's offset there is metres)."""
    res = quadsmc.simulate(_wind_hover(plant, **{"ftsmc.acceleration": mode}), "ftsmc")
    assert res.ok
    bound = 1e-3 if plant == "paper" else 5e-3
    assert math.hypot(_steady_offset(res, "x"), _steady_offset(res, "y")) < bound


@pytest.mark.parametrize("plant", PLANTS)
def test_measured_acceleration_under_accelerometer_noise(plant):
    """A MEMS accelerometer's white noise (0.03 m/s^2 per axis at 1 kHz, BMI088-like) on the
    measured acceleration: the vehicle stays within a centimetre of the set-point (measured: about
    1-3 mm of mean offset from the noise's rectification, 2-4 mm RMS; docs/paper-notes.md)."""
    res = quadsmc.simulate(_wind_hover(plant, **{"ftsmc.acceleration": "measured",
                                                 "noise.accel_std": [0.03] * 3}), "ftsmc")
    late = res.t >= 50.0
    radius = np.hypot(res.column("x")[late], res.column("y")[late])
    assert res.ok and np.sqrt(np.mean(radius ** 2)) < 0.01


def test_measured_mode_asks_the_loop_for_the_specific_force():
    for mode, wanted in (("nominal", 0), ("measured", 1), ("observer", 0)):
        sc = _hover("paper", **{"ftsmc.acceleration": mode})
        assert core.to_c(sc, "ftsmc").controller.wants_specific_force == wanted
        assert core.to_c(sc, "ntsmc").controller.wants_specific_force == 0


# --- the observer's designed rate -----------------------------------------------------------------

@pytest.mark.parametrize("omega", [5.0, 10.0])
def test_observer_converges_at_its_designed_rate(omega):
    """A known constant disturbance d = 0.5 m/s^2 on y (Gamma_y with omega 0 and phase pi/2) from
    hover: the observer starts from d_hat = 0 and its error must follow the closed form of its
    error dynamics (s + w)^3 from (v_tilde, d_tilde, delta_tilde) = (0, d, 0),
    d - d_hat = d (1 + w t - w^2 t^2) exp(-w t), to within the one-tick lag of the held velocity
    (0.80 d w dt) and the within-tick change of the thrust's tilt. d_hat is read back from the
    recorded E: E - ((g + r) tan(phi) + nu + k eps_dot)."""
    d = 0.5
    sc = _hover("paper", **{"disturbance.y.amplitude": d, "disturbance.y.omega": 0.0,
                            "disturbance.y.phase": math.pi / 2, "ftsmc.acceleration": "observer",
                            "ftsmc.observer_bandwidth": omega, "sim.duration": 3.0})
    res = quadsmc.simulate(sc, "ftsmc")
    assert res.ok
    k, g = sc.ftsmc.k_y, sc.model.g
    eps, eps_dot = res.column("y"), res.column("y_dot")
    accel = (g + res.column("r")) * np.tan(res.column("phi"))
    d_hat = res.column("e_y") - (accel + eps_dot + k * eps + k * eps_dot)
    x = omega * res.t
    expected = d - d * (1 + x - x * x) * np.exp(-x)
    dt = 1.0 / sc.sim.control_rate_hz
    assert np.max(np.abs(d_hat - expected)) < 0.80 * d * omega * dt + 2e-4
    assert abs(d_hat[-1] - d) < 1e-3 * d


# --- item 4: the chattering remedies --------------------------------------------------------------

def _total_variation(res, column):
    return float(np.sum(np.abs(np.diff(res.column(column)))))


@pytest.fixture(scope="module")
def ntsmc_paper():
    return quadsmc.simulate("paper", "ntsmc")


@pytest.mark.parametrize("remedy", ["sat", "tanh"])
def test_boundary_layers_end_the_ntsmcs_limit_cycle(ntsmc_paper, remedy):
    """The printed NTSMC on `paper` limit-cycles at +-0.2 rad in roll and pitch after its
    transient; with the remedy on every loop and on yaw, attitude stays within 0.01 rad from
    15 s (what is left is the sig^(1/3) term of Feng's law with the command filter's lag, about
    6 mrad), the total variation of the roll and pitch torques falls more than eightfold (what
    remains is the smooth rejection of Table 1's 40-45 rad/s sinusoids) and that of the yaw torque
    a hundredfold; the position still settles within 5 mm."""
    res = quadsmc.simulate(quadsmc.load_scenario("paper", {"ntsmc.switching": remedy,
                                                          "yaw.switching": remedy}), "ntsmc")
    assert res.ok
    late = res.t >= 15.0
    for angle in ("theta", "phi"):
        assert np.max(np.abs(ntsmc_paper.column(angle)[late])) > 0.15
        assert np.max(np.abs(res.column(angle)[late])) < 0.01
    for torque in ("tau_theta", "tau_phi"):
        assert _total_variation(ntsmc_paper, torque) > 8 * _total_variation(res, torque)
    assert _total_variation(ntsmc_paper, "tau_psi") > 100 * _total_variation(res, "tau_psi")
    for axis in ("x", "y"):
        assert np.max(np.abs(res.column(axis)[late] - 6.0)) < 5e-3


def test_boundary_layers_without_the_sinusoids():
    """On `paper-nominal` (no Table 1 sinusoids to reject) the remedies cut the total variation of
    the roll and pitch torques more than twentyfold and that of the yaw torque ten-thousandfold."""
    printed = quadsmc.simulate("paper-nominal", "ntsmc")
    layer = quadsmc.simulate(quadsmc.load_scenario("paper-nominal", {
        "ntsmc.switching": "sat", "yaw.switching": "sat"}), "ntsmc")
    for torque in ("tau_theta", "tau_phi"):
        assert _total_variation(printed, torque) > 20 * _total_variation(layer, torque)
    assert _total_variation(printed, "tau_psi") > 1e4 * _total_variation(layer, "tau_psi")


def test_boundary_layer_key_is_the_outer_loops_sat():
    """ntsmc.boundary_layer, the old key, still flies exactly what it flew: sat(s / layer) on
    the outer loops, i.e. switching_x = switching_y = "sat" with that width."""
    old = quadsmc.simulate(quadsmc.load_scenario("paper", {"ntsmc.boundary_layer": 0.05}), "ntsmc")
    new = quadsmc.simulate(quadsmc.load_scenario("paper", {
        "ntsmc.switching_x": "sat", "ntsmc.switching_y": "sat", "ntsmc.width_x": 0.05,
        "ntsmc.width_y": 0.05}), "ntsmc")
    assert old.records.tobytes() == new.records.tobytes()
    with pytest.raises(ScenarioError, match="ntsmc.boundary_layer"):
        quadsmc.load_scenario("paper", {"ntsmc.boundary_layer": 0.05,
                                        "ntsmc.switching_y": "tanh"})


@pytest.mark.parametrize("key,value", [("ftsmc.switching_y", "smooth"), ("ftsmc.width_x", 0.0),
                                       ("ntsmc.width_phi", -1.0), ("yaw.switching", 1),
                                       ("ftsmc.acceleration", "estimated"),
                                       ("ftsmc.observer_bandwidth", 0.0),
                                       ("ntsmc.frame", "body"), ("ftsmc.switching", "sign")])
def test_bad_remedy_and_mode_values_are_refused(key, value):
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        quadsmc.load_scenario("paper", {key: value})


def test_switching_shorthand_sets_every_loop():
    sc = quadsmc.load_scenario("paper", {"ntsmc.switching": "tanh", "ftsmc.switching": "sat"})
    assert (sc.ntsmc.switching_x, sc.ntsmc.switching_y, sc.ntsmc.switching_phi,
            sc.ntsmc.switching_theta) == ("tanh",) * 4
    assert (sc.ftsmc.switching_x, sc.ftsmc.switching_y) == ("sat", "sat")
    c = core.to_c(sc, "ntsmc").controller
    assert c.ntsmc.phi.switching.kind == lib.QS_SWITCH_TANH
    assert c.ntsmc.phi.switching.width == sc.ntsmc.width_phi
    assert c.ftsmc.y.switching.kind == lib.QS_SWITCH_SAT
    assert c.yaw.switching.kind == lib.QS_SWITCH_SGN


def test_ftsmc_remedy_costs_nothing_on_paper():
    """The FTSMC's k_1 sgn is small beside its other terms (k_1 / b = 0.25 rad/s^2): a boundary
    layer changes its settling on `paper` by less than 1 %."""
    printed = quadsmc.simulate("paper", "ftsmc").metrics
    layer = quadsmc.simulate(quadsmc.load_scenario("paper", {"ftsmc.switching": "sat"}),
                             "ftsmc").metrics
    for axis in ("x", "y"):
        assert layer[axis]["settling_time_2pct"] == pytest.approx(
            printed[axis]["settling_time_2pct"], rel=0.01)


# --- the paper's laws on paths inside RotorPy (quadsmc.rotorpy) -----------------------------------

def _rotorpy():
    return pytest.importorskip("rotorpy", reason="RotorPy is an optional extra")


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_rotorpy_controller_takes_the_vehicles_model(vehicle):
    """QuadsmcController's se3 commands what RotorPy's SE3Control commands at the same state, on
    either vehicle: its [model] (mass, inertia, SE(3) attitude gains) is the vehicle's, not the one
    the base scenario was resolved for (the paper's 1 kg)."""
    _rotorpy()
    import importlib
    from rotorpy.controllers.quadrotor_control import SE3Control
    from quadsmc.rotorpy import QuadsmcController
    params = importlib.import_module(f"rotorpy.vehicles.{vehicle}_params").quad_params
    q = np.array([0.005, -0.003, 0.002, 1.0])
    state = {"x": np.array([1.0, 0.0, 1.0]), "v": np.array([0.02, 0.27, 0.01]),
             "q": q / np.linalg.norm(q), "w": np.array([0.01, 0.005, -0.004]), "wind": np.zeros(3),
             "rotor_speeds": np.full(4, 1000.0)}
    flat = {"x": np.array([1.0, 0.01, 1.0]), "x_dot": np.array([0.0, 0.3, 0.0]),
            "x_ddot": np.array([-0.2, 0.1, 0.0]), "x_dddot": np.zeros(3),
            "x_ddddot": np.zeros(3), "yaw": 0.005, "yaw_dot": 0.0, "yaw_ddot": 0.0}
    theirs = SE3Control(params).update(0.0, state, flat)
    ours = QuadsmcController(params, controller="se3").update(0.0, state, flat)
    assert ours["cmd_thrust"] == pytest.approx(theirs["cmd_thrust"], rel=1e-9)
    np.testing.assert_allclose(ours["cmd_moment"], theirs["cmd_moment"], rtol=1e-9, atol=1e-15)
    speeds = theirs["cmd_motor_speeds"]   # unclipped in RotorPy: this state does not saturate
    assert np.all((speeds > params["rotor_speed_min"]) & (speeds < params["rotor_speed_max"]))
    np.testing.assert_allclose(ours["cmd_motor_speeds"], speeds, rtol=1e-9)


def test_rotorpy_flies_the_ftsmc_on_its_circle():
    """A RotorPy user flies the FTSMC (vehicle gains, observed acceleration) on RotorPy's own
    circle and Crazyflie at 100 Hz: within 5 cm RMS after the first period (measured 2.3 cm; SE(3)
    1.25 cm). The measured acceleration needs an accelerometer RotorPy's controller state does
    not give, and is refused."""
    _rotorpy()
    from rotorpy.environments import Environment
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor
    from quadsmc.rotorpy import QuadsmcController
    hover = math.sqrt(quad_params["mass"] * 9.81 / (4 * quad_params["k_eta"]))
    start = {"x": np.array([1.0, 0.0, 1.0]), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]),
             "w": np.zeros(3), "wind": np.zeros(3), "rotor_speeds": np.full(4, hover)}
    circle = ThreeDCircularTraj(center=np.array([0.0, 0.0, 1.0]), radius=np.array([1.0, 1.0, 0.0]),
                                freq=np.array([0.2, 0.2, 0.0]))
    env = Environment(vehicle=Multirotor(quad_params, initial_state=start,
                                         control_abstraction="cmd_motor_speeds", aero=True),
                      controller=QuadsmcController(quad_params, controller="ftsmc",
                                                   overrides=FTSMC_VEHICLE, rate_hz=100.0),
                      trajectory=circle, sim_rate=100.0)
    result = env.run(t_final=10.0, terminate=False, plot=False, animate_bool=False,
                     verbose=False)
    late = result["time"] >= 5.0
    error = result["state"]["x"][late] - result["flat"]["x"][late]
    assert np.sqrt(np.mean(np.sum(error ** 2, axis=1))) < 0.05
    with pytest.raises(ScenarioError, match="ftsmc.acceleration"):
        QuadsmcController(quad_params, controller="ftsmc",
                          overrides={"ftsmc.acceleration": "measured"})
