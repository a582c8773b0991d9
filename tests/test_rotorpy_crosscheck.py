"""quadsmc's rigid body with its SE(3) controller against RotorPy 3.0.0 on the same flights.

tests/data/rotorpy holds RotorPy's own flights (Multirotor with cmd_motor_speeds, SE3Control, the
simulate loop at its controller rate, integrated to rtol 1e-10; benchmarks/rotorpy_crosscheck.py
makes them, and their README gives the loop's semantics). Here quadsmc flies each case with the
controller at RotorPy's rate under a zero-order hold, the plant by RK4 at 1 kHz or faster (an
integer number of substeps), the mixer clipping each rotor as RotorPy does, and the result must
agree within 1 mm in position and 1 mrad in attitude over the whole flight."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import quadsmc
from quadsmc.vehicles import VEHICLES

DATA = Path(__file__).resolve().parent / "data" / "rotorpy"
METADATA = json.loads((DATA / "metadata.json").read_text(encoding="utf-8"))
CASES = sorted(METADATA["cases"])
POSITION_TOLERANCE = 1e-3   # m
ATTITUDE_TOLERANCE = 1e-3   # rad
PLANT_HZ = 1000.0           # the plant's RK4 rate (at least; a multiple of the controller's)


def _reference_overrides(trajectory: dict) -> dict:
    kind = trajectory["class"].rsplit(".", 1)[-1]
    if kind == "HoverTraj":
        x, y, z = trajectory["x0"]
        return {"reference.kind": "setpoint", "reference.x_d": x, "reference.y_d": y,
                "reference.z_d": z, "reference.psi_d": trajectory["yaw"]}
    if kind == "ThreeDCircularTraj":
        return {"reference.kind": "circle", "reference.center": trajectory["center"],
                "reference.radius": trajectory["radius"], "reference.freq": trajectory["freq"]}
    assert kind == "TwoDLissajous", kind
    return {"reference.kind": "lissajous",
            **{f"reference.{k}": trajectory[k] for k in ("A", "B", "a", "b", "delta",
                                                          "x_offset", "y_offset", "height")}}


def scenario_of(name: str) -> quadsmc.Scenario:
    """The quadsmc scenario of one RotorPy case."""
    case = METADATA["cases"][name]
    rate = case["sim_rate_hz"]
    start = case["initial_state"]
    assert start["q"] == [0.0, 0.0, 0.0, 1.0] and start["v"] == [0.0, 0.0, 0.0]
    overrides = {"plant.model": "rigid-body", "plant.vehicle": case["vehicle"],
                 "mixer.saturation": "clip", "sim.control_rate_hz": rate,
                 "sim.substeps": max(1, int(round(PLANT_HZ / rate))),
                 "sim.duration": case["steps"] / rate,
                 "initial.x": start["x"][0], "initial.y": start["x"][1],
                 "initial.z": start["x"][2], "initial.rotor_speeds": start["rotor_speeds"],
                 **{f"initial.{k}": 0.0 for k in ("theta", "phi", "psi", "x_dot", "y_dot",
                                                  "z_dot", "theta_dot", "phi_dot",
                                                  "psi_dot")},
                 **_reference_overrides(case["trajectory"])}
    wind = case["wind"]
    if wind["class"].endswith("ConstantWind"):
        wx, wy, wz = wind["wx_wy_wz"]
        assert wz == 0.0
        overrides["wind.mean_speed"] = float(np.hypot(wx, wy))
        overrides["wind.mean_heading"] = float(np.arctan2(wy, wx))
    return quadsmc.load_scenario("paper-nominal", overrides)


def attitude_difference(q_a: np.ndarray, q_b: np.ndarray) -> np.ndarray:
    """The angle of the rotation between attitudes given as quaternions (i, j, k, w), (n, 4):
    2 atan2(|v|, |w|) of the relative quaternion q_a^-1 q_b (accurate at small angles, where the
    arccos of a trace is not)."""
    va, wa = -q_a[:, :3], q_a[:, 3:]          # the conjugate of q_a (unit quaternions)
    vb, wb = q_b[:, :3], q_b[:, 3:]
    w = wa[:, 0] * wb[:, 0] - np.sum(va * vb, axis=1)
    v = wa * vb + wb * va + np.cross(va, vb)
    return 2 * np.arctan2(np.linalg.norm(v, axis=1), np.abs(w))


def fly(name: str):
    """quadsmc's flight of a case, recorded at RotorPy's sample times (every control tick)."""
    sc = scenario_of(name)
    result = quadsmc.simulate(sc, "se3", record_every=sc.sim.substeps)
    assert result.ok, result.failure.message()
    return result


@pytest.fixture(scope="module", params=CASES)
def case(request):
    name = request.param
    data = np.load(DATA / METADATA["cases"][name]["file"])
    return name, {k: data[k] for k in data.files}, fly(name)


def test_attitude_difference_measures_the_angle():
    """The oracle's own check: a rotation by a known angle about a tilted axis."""
    axis = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
    base = np.array([[0.1, 0.2, -0.3, 0.9]]) / np.linalg.norm([0.1, 0.2, -0.3, 0.9])
    for angle in (1e-9, 1e-4, 0.3, 2.5):
        turn = np.concatenate([axis * np.sin(angle / 2), [np.cos(angle / 2)]])
        v1, w1 = base[0, :3], base[0, 3]           # base * turn
        v2, w2 = turn[:3], turn[3]
        product = np.concatenate([w1 * v2 + w2 * v1 + np.cross(v1, v2),
                                  [w1 * w2 - v1 @ v2]])[None, :]
        assert attitude_difference(base, product)[0] == pytest.approx(angle, rel=1e-9)


def test_vehicle_presets_are_rotorpys_parameters():
    """The crazyflie and hummingbird presets hold RotorPy 3.0.0's values, as stored with the
    data (rotor positions to RotorPy's 11 digits of cos 45 deg)."""
    for name, vehicle in METADATA["vehicles"].items():
        ours, theirs = VEHICLES[name], vehicle["quad_params"]
        for key in ("mass", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", "c_Dx", "c_Dy", "c_Dz",
                    "k_eta", "k_m", "k_d", "k_z", "k_h", "k_flap", "tau_m", "rotor_speed_min",
                    "rotor_speed_max", "kp_att", "kd_att"):
            assert ours[key] == pytest.approx(theirs[key], rel=1e-15, abs=0), (name, key)
        positions = [theirs["rotor_pos"][k] for k in sorted(theirs["rotor_pos"])]
        np.testing.assert_allclose(ours["rotor_pos"], positions, rtol=0, atol=1e-15)
        assert list(ours["rotor_directions"]) == list(theirs["rotor_directions"])


def test_same_sample_times(case):
    name, data, result = case
    assert len(result.t) == len(data["t"]), name
    np.testing.assert_allclose(result.t, data["t"], rtol=0, atol=1e-9)


def test_position_agrees_within_a_millimetre(case):
    name, data, result = case
    position = np.column_stack([result.column(a) for a in ("x", "y", "z")])
    error = np.abs(position - data["x"]).max()
    assert error < POSITION_TOLERANCE, f"{name}: max position difference {error:.3g} m"


def test_attitude_agrees_within_a_milliradian(case):
    name, data, result = case
    quaternion = np.column_stack([result.column(c) for c in ("q_i", "q_j", "q_k", "q_w")])
    error = attitude_difference(quaternion, data["q"]).max()
    assert error < ATTITUDE_TOLERANCE, f"{name}: max attitude difference {error:.3g} rad"


def test_rotor_speeds_agree(case):
    """The rotor speeds (the motor lag under the same clipped commands) within 1 % of the hover
    speed over the whole flight."""
    name, data, result = case
    speeds = np.column_stack([result.column(f"w_{i}") for i in range(1, 5)])
    hover = METADATA["vehicles"][METADATA["cases"][name]["vehicle"]]["hover_rotor_speed_rad_s"]
    assert np.abs(speeds - data["rotor_speeds"]).max() < 0.01 * hover, name
