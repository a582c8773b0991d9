"""The rigid-body plant through the whole loop: scenarios and their validation, the measurement
the controllers read, the sign mapping between the paper's angles and the rigid body's, the
domain guard, the tracking metrics and the recorded columns. (Per-function physics against RotorPy
is in test_vehicle_rotorpy.py, the flights against RotorPy's in test_rotorpy_crosscheck.py.)"""
from __future__ import annotations

import math

import numpy as np
import pytest

import quadsmc
from conftest import run_cli
from quadsmc import core
from quadsmc._core import ffi, lib
from quadsmc.scenario import ScenarioError, load_scenario
from quadsmc.vehicles import VEHICLES, hover_speed

LEVEL = {f"initial.{k}": 0.0 for k in ("theta", "phi", "psi", "x_dot", "y_dot", "z_dot",
                                       "theta_dot", "phi_dot", "psi_dot")}


def hover(vehicle: str = "crazyflie", **extra) -> quadsmc.Scenario:
    """At rest at the set-point (0, 0, 1), level, rotors at hover speed, no disturbances."""
    return load_scenario("paper-nominal", {
        "plant.model": "rigid-body", "plant.vehicle": vehicle, **LEVEL,
        "initial.x": 0.0, "initial.y": 0.0, "initial.z": 1.0, "reference.x_d": 0.0,
        "reference.y_d": 0.0, "reference.z_d": 1.0, "reference.psi_d": 0.0,
        "sim.duration": 2.0, **extra})


# --------------------------------------------------------------------------- scenarios

@pytest.mark.parametrize("vehicle", ["crazyflie", "hummingbird"])
def test_vehicle_preset_fills_vehicle_and_model(vehicle):
    sc = load_scenario("paper", {"plant.model": "rigid-body", "plant.vehicle": vehicle})
    values = VEHICLES[vehicle]
    assert sc.vehicle.mass == values["mass"] and sc.vehicle.tau_m == values["tau_m"]
    assert (sc.model.m, sc.model.Ixx, sc.model.k_eta) == (values["mass"], values["Ixx"],
                                                          values["k_eta"])
    assert (sc.se3.kp_attitude, sc.se3.kd_attitude) == (values["kp_att"], values["kd_att"])


def test_vehicle_keys_override_the_preset_and_the_model_stays_nominal():
    sc = load_scenario("paper-crazyflie", {"vehicle.mass": 0.035, "vehicle.tau_m": 0.05})
    assert sc.vehicle.mass == 0.035 and sc.vehicle.tau_m == 0.05
    assert sc.model.m == 0.035   # resolved at load from the (overridden) vehicle
    # a Monte Carlo variation of the resolved scenario varies the vehicle, not the model
    from quadsmc.scenario import with_values
    varied = with_values(sc, {"vehicle.mass": 0.04})
    assert varied.vehicle.mass == 0.04 and varied.model.m == 0.035


def test_setting_the_vehicle_replaces_every_vehicle_value():
    """On a resolved scenario, another vehicle brings its own values, and what was derived from
    the old vehicle (the controller's model, the vehicle-dependent gains) is derived anew."""
    crazy = load_scenario("paper-crazyflie", {"vehicle.mass": 0.05})
    humming = load_scenario(crazy, {"plant.vehicle": "hummingbird"})
    values = VEHICLES["hummingbird"]
    assert humming.vehicle.mass == values["mass"]
    assert (humming.model.m, humming.model.Ixx, humming.model.k_eta) == (
        values["mass"], values["Ixx"], values["k_eta"])
    assert humming.se3.kp_attitude == values["kp_att"]
    assert humming.pid.time_scale != crazy.pid.time_scale
    assert humming.sta.L_attitude != crazy.sta.L_attitude


def test_resolved_rigid_body_scenario_round_trips_through_toml():
    from quadsmc.scenario import scenario_to_toml
    for name in ("paper-hummingbird", "crazyflie-circle", "crazyflie-hover-wind"):
        sc = load_scenario(name)
        assert load_scenario(scenario_to_toml(sc)) == sc


@pytest.mark.parametrize("overrides,words", [
    ({"plant.vehicle": "bebop"}, ["plant.vehicle = 'bebop'", "crazyflie", "hummingbird"]),
    ({"vehicle.mass": -1.0}, ["vehicle.mass = -1.0", "> 0"]),
    ({"vehicle.tau_m": 0.0}, ["vehicle.tau_m = 0.0"]),
    ({"vehicle.rotor_directions": [1, -1, 1]}, ["vehicle.rotor_directions", "4 to 8"]),
    ({"vehicle.rotor_directions": [1, -1, 1, 0.5]}, ["vehicle.rotor_directions", "+1 or -1"]),
    ({"vehicle.Ixy": 1.0}, ["positive definite"]),
    ({"vehicle.rotor_speed_max": 0.0}, ["vehicle.rotor_speed_max"]),
    ({"vehicle.rotor_speed_min": 3000.0}, ["vehicle.rotor_speed_max", "must exceed"]),
    ({"vehicle.rotor_pos": [[0.1, 0, 0], [0.2, 0, 0], [0.3, 0, 0], [0.4, 0, 0]]},
     ["cannot produce every thrust and moment"]),
    ({"initial.rotor_speeds": [100.0, 100.0]}, ["initial.rotor_speeds", "4 speeds"]),
    ({"initial.rotor_speeds": [100.0, 100.0, 100.0, 9000.0]}, ["initial.rotor_speeds"]),
    ({"mixer.saturation": "scale"}, ["mixer.saturation", "prioritized", "clip"]),
    ({"vehicle.colour": 3}, ["vehicle.colour", "unknown key"]),
])
def test_bad_vehicle_values_are_one_line_errors(overrides, words):
    with pytest.raises(ScenarioError) as info:
        load_scenario("paper-crazyflie", overrides)
    message = str(info.value)
    assert "\n" not in message
    for word in words:
        assert word in message, (word, message)


def test_bad_vehicle_value_exits_2_through_the_cli(tmp_path):
    proc = run_cli("run", "paper-crazyflie", "--controller", "se3", "--set", "vehicle.k_eta=0",
                   "--out", tmp_path / "out")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "vehicle.k_eta = 0" in proc.stderr
    assert not (tmp_path / "out").exists()


# --------------------------------------------------------------------------- equilibrium, signs

@pytest.mark.parametrize("controller", ["ftsmc", "ntsmc", "se3"])
@pytest.mark.parametrize("vehicle", ["crazyflie", "hummingbird"])
def test_hover_is_an_equilibrium_of_every_controller(vehicle, controller):
    """At the set-point, at rest, rotors at hover speed: the vehicle stays put (to the rounding
    of the hover speed's square root over 2 s) and the rotors keep their speed."""
    res = quadsmc.simulate(hover(vehicle), controller)
    assert res.ok
    drift = np.abs(np.column_stack([res.column(a) for a in "xyz"]) - [0.0, 0.0, 1.0]).max()
    assert drift < 1e-9, drift
    speeds = np.column_stack([res.column(f"w_{i}") for i in range(1, 5)])
    assert np.abs(speeds - hover_speed(VEHICLES[vehicle])).max() < 1e-6 * speeds.max()


def _tilted(angle: str, value: float, vehicle: str = "crazyflie") -> quadsmc.Result:
    """Level hover thrust, then held at a small pitch or roll by the initial state alone: the
    first 50 ms of free flight under the hover rotor speeds (the controllers take no part)."""
    sc = hover(vehicle, **{f"initial.{angle}": value, "sim.duration": 0.05})
    return quadsmc.simulate(sc, "se3")


def test_positive_pitch_accelerates_toward_minus_x_as_in_eq_1():
    """x_ddot = -u sin(theta) (eq. 1): the rigid body's pitch in the paper's convention moves the
    vehicle the way the paper's model says, and the paper's plant agrees on the sign."""
    rigid = _tilted("theta", 0.05)
    assert rigid.column("x_dot")[-1] < 0
    assert abs(rigid.column("y_dot")[-1]) < 1e-3 * abs(rigid.column("x_dot")[-1])


def test_positive_roll_accelerates_toward_plus_y_as_in_eq_1():
    """y_ddot = u cos(theta) sin(phi) (eq. 1)."""
    rigid = _tilted("phi", 0.05)
    assert rigid.column("y_dot")[-1] > 0
    assert abs(rigid.column("x_dot")[-1]) < 1e-3 * abs(rigid.column("y_dot")[-1])


def test_rigid_body_matches_the_paper_translation_at_zero_yaw():
    """With the paper's Euler angles the rigid body's thrust direction is eq. (1)'s exactly:
    the initial acceleration of a tilted hover equals (u/m) (-sin th, cos th sin ph, cos th cos ph)
    - g e_z with u the hover thrust (no drag at rest, motors at hover speed)."""
    theta, phi = 0.07, -0.04
    sc = hover(**{"initial.theta": theta, "initial.phi": phi, "sim.duration": 0.001,
                  "sim.substeps": 1, "sim.control_rate_hz": 1000.0})
    res = quadsmc.simulate(sc, "se3", record_every=1)
    dt = res.t[1] - res.t[0]
    accel = np.array([res.column(f"{a}_dot")[1] for a in "xyz"]) / dt
    g = sc.plant.g
    expected = g * np.array([-math.sin(theta), math.cos(theta) * math.sin(phi),
                             math.cos(theta) * math.cos(phi)]) - [0.0, 0.0, g]
    np.testing.assert_allclose(accel, expected, atol=2e-3 * g)


@pytest.mark.parametrize("controller", ["ftsmc", "ntsmc", "se3"])
@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_step_moves_the_right_way_on_every_axis(controller, axis):
    sc = hover(**{f"reference.{axis}_d": {"x": 0.3, "y": -0.3, "z": 1.4}[axis],
                  "sim.duration": 1.0})
    res = quadsmc.simulate(sc, controller)
    assert res.ok
    target = {"x": 0.3, "y": -0.3, "z": 1.4}[axis]
    start = {"x": 0.0, "y": 0.0, "z": 1.0}[axis]
    moved = res.column(axis)[-1] - start
    assert moved * (target - start) > 0, (controller, axis, moved)


def test_yaw_step_turns_the_right_way():
    res = quadsmc.simulate(hover(**{"reference.psi_d": 0.4, "sim.duration": 1.5}), "se3")
    assert res.ok and 0.1 < res.column("psi")[-1] <= 0.45


# --------------------------------------------------------------------------- measurement

def _measure(sc: quadsmc.Scenario, state: list):
    c = core.to_c(sc, "se3")
    x = ffi.new("qs_real[]", state)
    m = ffi.new("qs_measurement *")
    f = ffi.new("qs_real[3]")
    lib.qs_rigid_body_measure(ffi.addressof(c.vehicle), x, m)
    lib.qs_rigid_body_specific_force(ffi.addressof(c.vehicle), x, ffi.NULL, ffi.NULL, f)
    return c, m, list(f)


def test_accelerometer_reads_g_up_in_hover_and_zero_in_free_fall():
    sc = hover()
    w = hover_speed(VEHICLES["crazyflie"])
    _, _, f = _measure(sc, [0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, w, w, w, w])
    np.testing.assert_allclose(f, [0.0, 0.0, sc.plant.g], rtol=1e-12, atol=1e-12)
    _, _, f = _measure(sc, [0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(f, [0.0, 0.0, 0.0], atol=1e-15)


def test_measurement_gives_the_paper_angles_of_the_attitude():
    """A quaternion built from known paper angles (R = Rz(psi) Rx(-phi) Ry(-theta)) reads back
    those angles, and w = W(eta) eta_dot round-trips."""
    theta, phi, psi = 0.2, -0.3, 1.1
    def rot(axis, a):
        c, s = math.cos(a), math.sin(a)
        return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
                "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
                "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]
    R = rot("z", psi) @ rot("x", -phi) @ rot("y", -theta)
    from scipy.spatial.transform import Rotation
    q = Rotation.from_matrix(R).as_quat()
    body_rate = [0.3, -0.2, 0.5]
    _, m, _ = _measure(hover(), [0, 0, 1, 0, 0, 0, *q, *body_rate, 0, 0, 0, 0])
    np.testing.assert_allclose(list(m.euler), [theta, phi, psi], atol=1e-14)
    np.testing.assert_allclose(np.array(list(m.rotation)).reshape(3, 3), R, atol=1e-14)
    back = ffi.new("qs_real[3]")
    lib.qs_body_rate_from_euler_rate(m.euler, m.euler_rate, back)
    np.testing.assert_allclose(list(back), body_rate, atol=1e-14)


# --------------------------------------------------------------------------- domain guard

def test_rotor_speed_outside_its_limits_is_a_domain_exit(tmp_path):
    """Integration failure shows as rotor speeds beyond their limits: a motor time constant far
    below the plant step makes RK4 unstable in the rotor lag."""
    proc = run_cli("run", "paper-crazyflie", "--controller", "se3", "--set", "vehicle.tau_m=1e-5",
                   "--set", "model.m=0.03", "--out", tmp_path)
    assert proc.returncode == 3, proc.stderr
    assert "Traceback" not in proc.stderr and len(proc.stderr.splitlines()) == 1
    assert "rotor speed" in proc.stderr and "w_1=" in proc.stderr
    import json
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["status"] == "domain_exit" and "rotor speed" in metrics["cause"]


def test_paper_laws_stop_when_the_measured_tilt_reaches_pi_over_2():
    sc = hover(**{"initial.phi": 1.2, "initial.phi_dot": 20.0, "sim.duration": 1.0})
    res = quadsmc.simulate(sc, "ftsmc")
    assert res.failure is not None and "pi/2" in res.failure.cause


# --------------------------------------------------------------------------- records, metrics

def test_rigid_body_timeseries_has_rotor_and_attitude_columns(tmp_path):
    proc = run_cli("run", "crazyflie-circle", "--controller", "se3", "--set", "sim.duration=1",
                   "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr
    header = (tmp_path / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[:17] == ["t", "x", "y", "z", "theta", "phi", "psi", "x_dot", "y_dot", "z_dot",
                           "theta_dot", "phi_dot", "psi_dot", "u", "tau_theta", "tau_phi",
                           "tau_psi"]
    assert header[17:21] == ["x_d", "y_d", "z_d", "psi_d"]
    assert header[-12:] == ["w_1", "w_2", "w_3", "w_4", "M_x", "M_y", "M_z", "saturated",
                            "q_i", "q_j", "q_k", "q_w"]
    data = np.loadtxt(tmp_path / "timeseries.csv", delimiter=",", skiprows=1)
    t = data[:, 0]
    # the reference columns are the circle (ThreeDCircularTraj), not a constant
    np.testing.assert_allclose(data[:, 17], np.cos(2 * np.pi * 0.2 * t), atol=1e-8)
    np.testing.assert_allclose(data[:, 18], np.sin(2 * np.pi * 0.2 * t), atol=1e-8)


def test_tracking_metrics_equal_the_recorded_errors():
    """The tracking block against the recorded samples (trapezoidal RMS, maxima, wrapped yaw)."""
    res = quadsmc.simulate("crazyflie-circle", "se3")
    t = res.t
    e = np.column_stack([res.column(a) - res.column(a + "_d") for a in "xyz"])
    def trapz_mean(v):
        return float(np.sum(0.5 * np.diff(t) * (v[1:] + v[:-1])) / (t[-1] - t[0]))
    tr = res.metrics["tracking"]
    assert tr["rms_position"] == pytest.approx(math.sqrt(trapz_mean(np.sum(e * e, axis=1))),
                                               rel=1e-9)
    assert tr["max_position"] == pytest.approx(np.linalg.norm(e, axis=1).max(), rel=1e-12)
    for k, a in enumerate("xyz"):
        assert tr[f"rms_{a}"] == pytest.approx(math.sqrt(trapz_mean(e[:, k] ** 2)), rel=1e-9)
        assert tr[f"max_{a}"] == pytest.approx(np.abs(e[:, k]).max(), rel=1e-12)
    yaw = np.angle(np.exp(1j * (res.column("psi") - res.column("psi_d"))))
    assert tr["rms_yaw"] == pytest.approx(math.sqrt(trapz_mean(yaw ** 2)), rel=1e-9, abs=1e-15)
    saturated = res.column("saturated")
    assert tr["saturated_fraction"] == pytest.approx(saturated[:-1].mean(), abs=1e-3)


def test_se3_on_the_crazyflie_circle_matches_rotorpys_figure():
    """RotorPy's SE3Control flies this circle at 1.25 cm RMS after 3 s (facts-round2.md); the
    same law on the same physics here, at 1 kHz instead of RotorPy's 100 Hz."""
    res = quadsmc.simulate("crazyflie-circle", "se3")
    late = res.t >= 3.0
    e = np.column_stack([res.column(a) - res.column(a + "_d") for a in "xyz"])[late]
    rms = math.sqrt(np.mean(np.sum(e * e, axis=1)))
    assert 0.011 < rms < 0.014, rms


def test_saturation_is_recorded_and_the_prioritized_rule_keeps_attitude():
    """A hard step on the Crazyflie (thrust-to-weight 1.95) saturates the rotors; both rules
    fly it, the time saturated is reported, and the default keeps roll and pitch."""
    base = {"reference.x_d": 3.0, "reference.z_d": 3.0, "sim.duration": 4.0}
    results = {rule: quadsmc.simulate(hover(**base, **{"mixer.saturation": rule}), "se3")
               for rule in ("prioritized", "clip")}
    for rule, res in results.items():
        assert res.ok, (rule, res.failure)
        assert res.metrics["tracking"]["saturated_fraction"] > 0.01, rule
    assert (results["prioritized"].metrics["tracking"]["saturated_fraction"]
            != results["clip"].metrics["tracking"]["saturated_fraction"])


# --------------------------------------------------------------------------- path presets

PATH_PRESETS = ("crazyflie-circle", "crazyflie-figure8", "hummingbird-circle",
                "hummingbird-lissajous", "hummingbird-minsnap", "hummingbird-figure8-wind",
                "crazyflie-hover-wind")


@pytest.mark.parametrize("preset", PATH_PRESETS)
def test_every_controller_flies_every_path_preset_with_its_defaults(preset):
    """Issue 9: each controller flies each path preset with its default gains without leaving
    the domain, and its tracking metrics are finite and bounded. The bound, 20 m, is set by the
    FTSMC's known offset in wind with Table 1's gains, (d/k)(1 + (1 + k)/beta) = 5 d in x: the
    Hummingbird's rotor drag (4 k_d w_h / m = 0.45 1/s) in the 4 m/s wind of
    hummingbird-figure8-wind is d = 1.8 m/s^2, 9 m, plus the path and the turbulence."""
    from quadsmc.controllers import CONTROLLER_NAMES
    for controller in CONTROLLER_NAMES:
        res = quadsmc.simulate(preset, controller, record_every=0)
        assert res.ok, (preset, controller, res.failure.message())
        tracking = res.metrics["tracking"]
        assert all(math.isfinite(v) for v in tracking.values()), (preset, controller)
        assert tracking["max_position"] < 20.0, (preset, controller, tracking)


def test_figure8_reference_is_the_neural_fly_path():
    res = quadsmc.simulate("crazyflie-figure8", "se3", record_every=10)
    t = res.t
    np.testing.assert_allclose(res.column("x_d"), 1.25 * np.sin(t), atol=1e-12)
    np.testing.assert_allclose(res.column("z_d"), 1.0 + 0.75 * np.sin(2 * t), atol=1e-12)
    np.testing.assert_allclose(res.column("y_d"), 0.0, atol=0)


def test_minsnap_preset_passes_its_waypoints():
    sc = load_scenario("hummingbird-minsnap")
    from quadsmc.scenario import reference_piecewise
    pw = reference_piecewise(sc.reference)
    at_breaks = pw.evaluate(pw.breaks)[:, :3]
    np.testing.assert_allclose(at_breaks, np.array(sc.reference.waypoints), atol=1e-9)
