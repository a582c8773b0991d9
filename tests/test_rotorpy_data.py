"""The RotorPy 3.0.0 reference flights in tests/data/rotorpy (made by
benchmarks/rotorpy_crosscheck.py; README.md there describes them).

(a) Without RotorPy: the files are whole (sha256, shapes, dtypes) and obey oracles written here
    from the model's equations, not from RotorPy's code: unit quaternions; the stated initial
    state and time grid; the analytic paths; the rotor speeds are the exact solution of the
    first-order lag under the held, clipped command; each command is SE(3) of the same row's
    state; each row follows from the previous one by the rigid-body equations integrated here;
    the step cases settle at their set-points and the circles stay near the circle.
(b) With RotorPy installed: the first 2 s of crazyflie-circle, flown live, match the stored rows.
"""
from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / "benchmarks" / "rotorpy_crosscheck.py"


def _load_script():
    spec = importlib.util.spec_from_file_location("rotorpy_crosscheck", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("rotorpy_crosscheck", module)
    spec.loader.exec_module(module)
    return module


rc = _load_script()
META = rc.load_metadata()
NAMES = list(META["cases"])
G = 9.81
E3 = np.array([0.0, 0.0, 1.0])


@pytest.fixture(scope="module")
def data():
    return {name: rc.load_case(name, meta=META) for name in NAMES}  # checks each sha256


def _case(name):
    entry = META["cases"][name]
    return entry, META["vehicles"][entry["vehicle"]]


# ---------------------------------------------------------------- the model, from its equations

def _rotation(q):
    """R(q) for q = [i, j, k, w], normalised first (as scipy's Rotation.from_quat does)."""
    x, y, z, w = np.asarray(q) / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


class _Vehicle:
    """A RotorPy parameter dictionary (as stored in the metadata) and its SE(3) gains."""

    def __init__(self, record):
        p = record["quad_params"]
        self.p = p
        self.m = p["mass"]
        self.J = np.array([[p["Ixx"], p["Ixy"], p["Ixz"]], [p["Ixy"], p["Iyy"], p["Iyz"]],
                           [p["Ixz"], p["Iyz"], p["Izz"]]])
        self.J_inv = np.linalg.inv(self.J)
        self.r = np.array(list(p["rotor_pos"].values()))            # rotor i at r[i], body
        self.dir = np.array(p["rotor_directions"], dtype=float)
        self.rotor_drag = np.array([p["k_d"], p["k_d"], p["k_z"]])
        self.c_d = np.array([p["c_Dx"], p["c_Dy"], p["c_Dz"]])
        # allocation: (thrust, M_x, M_y, M_z) = A f, f_i = k_eta w_i^2
        self.A = np.vstack([np.ones(len(self.r)), self.r[:, 1], -self.r[:, 0],
                            p["k_m"] / p["k_eta"] * self.dir])
        g = record["se3_gains"]
        self.kp, self.kd = np.array(g["kp_pos"]), np.array(g["kd_pos"])
        self.kp_att, self.kd_att = g["kp_att"], g["kd_att"]

    def clip(self, speeds):
        return np.clip(speeds, self.p["rotor_speed_min"], self.p["rotor_speed_max"])

    def derivative(self, s, speed_command, wind):
        """RotorPy's Multirotor with aero on (docs: quadsmc_rigid_body.h): s = x, v, q, w, rotors."""
        p = self.p
        v, q, w, rotor = s[3:6], s[6:10], s[10:13], s[13:]
        R = _rotation(q)
        v_body = R.T @ (v - wind)
        v_rotor = v_body + _cross(w, self.r)                       # each rotor's airspeed
        force = -rotor[:, None] * self.rotor_drag * v_rotor          # rotor drag H_i
        force[:, 2] += p["k_eta"] * rotor ** 2 + p["k_h"] * (v_rotor[:, 0] ** 2
                                                              + v_rotor[:, 1] ** 2)
        force_body = force.sum(axis=0) - np.linalg.norm(v_body) * self.c_d * v_body
        moment = (_cross(self.r, force).sum(axis=0)
                  + E3 * np.sum(self.dir * p["k_m"] * rotor ** 2)
                  - p["k_flap"] * np.sum(rotor[:, None] * _cross(v_rotor, E3), axis=0))
        qx, qy, qz, qw = q
        q_dot = 0.5 * np.array([qw * w[0] - qz * w[1] + qy * w[2],     # 1/2 q (x) (w, 0)
                                qz * w[0] + qw * w[1] - qx * w[2],
                                -qy * w[0] + qx * w[1] + qw * w[2],
                                -qx * w[0] - qy * w[1] - qz * w[2]])
        return np.concatenate([v, R @ force_body / self.m - G * E3, q_dot,
                               self.J_inv @ (moment - _cross(w, self.J @ w)),
                               (speed_command - rotor) / p["tau_m"]])

    def step(self, s, speed_command, wind, dt, substeps):
        """One held command over dt by RK4, then the quaternion renormalised."""
        c, h = self.clip(speed_command), dt / substeps
        for _ in range(substeps):
            k1 = self.derivative(s, c, wind)
            k2 = self.derivative(s + 0.5 * h * k1, c, wind)
            k3 = self.derivative(s + 0.5 * h * k2, c, wind)
            k4 = self.derivative(s + h * k3, c, wind)
            s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        s[6:10] /= np.linalg.norm(s[6:10])
        return s

    def se3(self, x, v, q, w, x_d, v_d, a_d, yaw, yaw_dot):
        """Lee et al. 2010 in SE3Control's form: thrust, moment, motor-speed command."""
        R = _rotation(q)
        force = self.m * (-self.kp * (x - x_d) - self.kd * (v - v_d) + a_d + G * E3)
        thrust = force @ R[:, 2]
        b3 = force / np.linalg.norm(force)
        b2 = _cross(b3, [np.cos(yaw), np.sin(yaw), 0.0])
        b2 /= np.linalg.norm(b2)
        R_d = np.column_stack([_cross(b2, b3), b2, b3])
        S = 0.5 * (R_d.T @ R - R.T @ R_d)
        e_R = np.array([-S[1, 2], S[0, 2], -S[0, 1]])
        e_w = w - np.array([0.0, 0.0, yaw_dot])
        moment = self.J @ (-self.kp_att * e_R - self.kd_att * e_w) + _cross(w, self.J @ w)
        f = np.linalg.solve(self.A, np.concatenate([[thrust], moment])) / self.p["k_eta"]
        return thrust, moment, np.sign(f) * np.sqrt(np.abs(f))


def _cross(a, b):
    """a x b over the last axis (np.cross costs more than the rest of a derivative)."""
    a, b = np.asarray(a), np.asarray(b)
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def _state_row(d, k):
    return np.concatenate([d["x"][k], d["v"][k], d["q"][k], d["w"][k], d["rotor_speeds"][k]])


def _yaw(q):
    x, y, z, w = q
    return np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


# ---------------------------------------------------------------- (a) the files

def test_every_case_is_stored_and_the_data_is_small():
    assert NAMES == list(rc.CASES)
    assert META["versions"]["rotorpy"] == rc.ROTORPY_VERSION
    assert META["integrator"]["reference"] == rc.REFERENCE_INTEGRATOR
    files = [rc.DATA_DIR / META["cases"][n]["file"] for n in NAMES]
    assert all(f.is_file() for f in files)
    total = sum(f.stat().st_size for f in rc.DATA_DIR.iterdir())
    assert total < 3.2e6, f"tests/data/rotorpy is {total / 1e6:.2f} MB"


def test_a_changed_file_is_refused(tmp_path):
    name = NAMES[0]
    (tmp_path / rc.METADATA).write_bytes((rc.DATA_DIR / rc.METADATA).read_bytes())
    raw = bytearray((rc.DATA_DIR / META["cases"][name]["file"]).read_bytes())
    raw[-100] ^= 1
    (tmp_path / META["cases"][name]["file"]).write_bytes(bytes(raw))
    with pytest.raises(rc.CrossCheckError, match="sha256"):
        rc.load_case(name, tmp_path)


@pytest.mark.parametrize("name", NAMES)
def test_shapes_time_grid_and_initial_state(data, name):
    entry, vehicle = _case(name)
    d = data[name]
    assert set(d) == set(rc.ARRAYS)
    for key, array in d.items():
        assert array.dtype == np.float64 and list(array.shape) == entry["shapes"][key], key
        assert array.shape[0] == entry["rows"] == entry["steps"] + 1, key
        assert np.all(np.isfinite(array)), key
    # RotorPy's clock: t_{k+1} = t_k + 1/sim_rate in floating point, until t >= t_final
    t, dt = d["t"], 1.0 / entry["sim_rate_hz"]
    assert t[0] == 0.0 and np.array_equal(t[1:], t[:-1] + dt)
    assert t[-2] < entry["t_final_s"] <= t[-1]
    x0 = entry["initial_state"]
    for key in ("x", "v", "q", "w", "rotor_speeds"):
        assert np.array_equal(d[key][0], x0[key]), key
    p = vehicle["quad_params"]
    hover = np.sqrt(p["mass"] * G / (4 * p["k_eta"]))
    assert np.allclose(x0["rotor_speeds"], hover, rtol=1e-15)
    assert 4 * p["k_eta"] * hover ** 2 == pytest.approx(p["mass"] * G, rel=1e-14)


@pytest.mark.parametrize("name", NAMES)
def test_quaternions_are_unit_and_rotor_speeds_in_range(data, name):
    d, p = data[name], _case(name)[1]["quad_params"]
    assert np.abs(np.linalg.norm(d["q"], axis=1) - 1.0).max() < 1e-9
    assert d["rotor_speeds"].min() >= p["rotor_speed_min"]
    assert d["rotor_speeds"].max() <= p["rotor_speed_max"]


@pytest.mark.parametrize("name", NAMES)
def test_reference_and_wind_columns_are_the_stated_ones(data, name):
    entry, _ = _case(name)
    d, traj, t = data[name], entry["trajectory"], data[name]["t"]
    if traj["class"].endswith("HoverTraj"):
        x_d = np.tile(traj["x0"], (len(t), 1))
        v_d = a_d = np.zeros_like(x_d)
        yaw = np.full(len(t), traj["yaw"])
    elif traj["class"].endswith("ThreeDCircularTraj"):
        c, r, om = (np.array(traj[k]) for k in ("center", "radius", "freq"))
        om = 2 * np.pi * om
        wt = np.outer(t, om)
        x_d = c + r * np.column_stack([np.cos(wt[:, 0]), np.sin(wt[:, 1]), np.sin(wt[:, 2])])
        v_d = r * om * np.column_stack([-np.sin(wt[:, 0]), np.cos(wt[:, 1]), np.cos(wt[:, 2])])
        a_d = -r * om ** 2 * np.column_stack([np.cos(wt[:, 0]), np.sin(wt[:, 1]),
                                              np.sin(wt[:, 2])])
        yaw = np.zeros(len(t))
    else:  # TwoDLissajous
        A, B, a, b, delta = (traj[k] for k in ("A", "B", "a", "b", "delta"))
        z = np.zeros(len(t))
        x_d = np.column_stack([traj["x_offset"] + A * np.sin(a * t + delta),
                               traj["y_offset"] + B * np.sin(b * t), z + traj["height"]])
        v_d = np.column_stack([a * A * np.cos(a * t + delta), b * B * np.cos(b * t), z])
        a_d = np.column_stack([-a * a * A * np.sin(a * t + delta), -b * b * B * np.sin(b * t),
                               z])
        yaw = z
    np.testing.assert_allclose(d["flat_x"], x_d, rtol=0, atol=1e-13)
    np.testing.assert_allclose(d["flat_x_dot"], v_d, rtol=0, atol=1e-13)
    np.testing.assert_allclose(d["flat_x_ddot"], a_d, rtol=0, atol=1e-13)
    assert np.array_equal(d["flat_yaw"], yaw) and not d["flat_yaw_dot"].any()
    wind = entry["wind"].get("wx_wy_wz", [0.0, 0.0, 0.0])
    assert np.array_equal(d["wind"], np.tile(wind, (len(t), 1)))
    if not traj["class"].endswith("HoverTraj"):  # the path cases start on the path
        assert np.array_equal(d["x"][0], d["flat_x"][0])


@pytest.mark.parametrize("name", NAMES)
def test_rotor_speeds_are_the_exact_lag_of_the_held_clipped_command(data, name):
    """w_i_dot = (c_i - w_i)/tau_m with c = clip(cmd_k) held over [t_k, t_k+1] has the exact
    solution w_k+1 = c + (w_k - c) exp(-dt/tau_m): this pins the zero-order hold, the clip and
    which row's command drives which step."""
    entry, vehicle = _case(name)
    d, p = data[name], vehicle["quad_params"]
    c = np.clip(d["cmd_motor_speeds"][:-1], p["rotor_speed_min"], p["rotor_speed_max"])
    decay = np.exp(-1.0 / (entry["sim_rate_hz"] * p["tau_m"]))
    predicted = c + (d["rotor_speeds"][:-1] - c) * decay
    assert np.abs(predicted - d["rotor_speeds"][1:]).max() < 1e-6  # rad/s


@pytest.mark.parametrize("name", NAMES)
def test_each_command_is_se3_of_the_same_rows_state(data, name):
    d, vehicle = data[name], _Vehicle(_case(name)[1])
    weight = vehicle.m * G
    for k in range(len(d["t"])):
        thrust, moment, speeds = vehicle.se3(
            d["x"][k], d["v"][k], d["q"][k], d["w"][k], d["flat_x"][k], d["flat_x_dot"][k],
            d["flat_x_ddot"][k], d["flat_yaw"][k], d["flat_yaw_dot"][k])
        assert abs(thrust - d["cmd_thrust"][k]) <= 1e-13 * weight
        assert np.abs(moment - d["cmd_moment"][k]).max() <= 1e-13 * weight * np.abs(
            vehicle.r).max()
        assert np.abs(speeds - d["cmd_motor_speeds"][k]).max() <= 1e-10 * np.abs(speeds).max()


@pytest.mark.parametrize("name", NAMES)
def test_each_row_follows_from_the_previous_by_the_rigid_body_equations(data, name):
    """From row k, the held clipped command k and the wind of row k, 40 RK4 substeps of the
    model as written above (then the quaternion renormalised) land on row k+1. The tolerances
    are this RK4's own error (largest for the hummingbird's 5 ms motors)."""
    entry, record = _case(name)
    d, vehicle = data[name], _Vehicle(record)
    dt = 1.0 / entry["sim_rate_hz"]
    n = len(d["t"]) - 1
    clipped = np.flatnonzero((vehicle.clip(d["cmd_motor_speeds"][:-1])
                              != d["cmd_motor_speeds"][:-1]).any(axis=1))
    rows = sorted(set(range(8)) | set(clipped[:6].tolist())
                  | set(np.linspace(0, n - 1, 12).astype(int).tolist()))
    for k in rows:
        s = vehicle.step(_state_row(d, k), d["cmd_motor_speeds"][k], d["wind"][k], dt, 40)
        nxt = _state_row(d, k + 1)
        assert np.abs(s[0:3] - nxt[0:3]).max() < 1e-9, ("x", k)
        assert np.abs(s[3:6] - nxt[3:6]).max() < 1e-7, ("v", k)
        assert rc.attitude_angle(s[None, 6:10], nxt[None, 6:10])[0] < 1e-8, ("q", k)
        assert np.abs(s[10:13] - nxt[10:13]).max() < 1e-6, ("w", k)
        assert np.abs(s[13:] - nxt[13:]).max() < 1e-4, ("rotor speeds", k)


@pytest.mark.parametrize("name,substeps,position_tol,attitude_tol", [
    ("hummingbird-step-yaw", 10, 1e-4, 1e-4),   # the case with the most clipped commands
    ("crazyflie-lissajous", 10, 1e-9, 1e-9),
])
def test_the_loop_as_the_readme_states_it_reproduces_the_flight(
        data, name, substeps, position_tol, attitude_tol):
    """The first 3 s (every clipped command of the hummingbird's case is in its first 0.45 s),
    closed loop from the initial state only: SE(3) on row k's state and reference, held over
    the step, the plant by RK4 at sim_rate * substeps (what quadsmc's cross-check does), the
    quaternion renormalised. The hummingbird's error is this RK4's (1.7e-5 m over the whole
    flight; 0.9 m with one substep, where dt / tau_m = 2)."""
    entry, record = _case(name)
    d, vehicle = data[name], _Vehicle(record)
    dt = 1.0 / entry["sim_rate_hz"]
    s = _state_row(d, 0)
    position_error = attitude_error = 0.0
    for k in range(int(3.0 * entry["sim_rate_hz"])):
        _, _, command = vehicle.se3(s[0:3], s[3:6], s[6:10], s[10:13], d["flat_x"][k],
                                    d["flat_x_dot"][k], d["flat_x_ddot"][k], d["flat_yaw"][k],
                                    d["flat_yaw_dot"][k])
        s = vehicle.step(s, command, d["wind"][k], dt, substeps)
        position_error = max(position_error, np.linalg.norm(s[0:3] - d["x"][k + 1]))
        attitude_error = max(attitude_error,
                             rc.attitude_angle(s[None, 6:10], d["q"][k + 1][None])[0])
    assert position_error < position_tol and attitude_error < attitude_tol


@pytest.mark.parametrize("name", [n for n in NAMES if "-step" in n])
def test_step_cases_settle_at_the_set_point(data, name):
    entry, _ = _case(name)
    d = data[name]
    assert np.linalg.norm(d["x"][-1] - entry["trajectory"]["x0"]) < 2e-3
    assert np.linalg.norm(d["v"][-1]) < 1e-3
    assert abs(_yaw(d["q"][-1]) - entry["trajectory"]["yaw"]) < 1e-3
    assert np.linalg.norm(d["x"][0] - entry["trajectory"]["x0"]) > 0.7  # it did step


@pytest.mark.parametrize("name", [n for n in NAMES if "-circle" in n])
def test_circle_cases_stay_near_the_circle(data, name):
    entry, _ = _case(name)
    d = data[name]
    late = d["t"] >= 3.0  # past the start from rest
    x = d["x"][late] - np.array(entry["trajectory"]["center"])
    assert np.abs(np.hypot(x[:, 0], x[:, 1]) - 1.0).max() < 0.05
    assert np.abs(x[:, 2]).max() < 0.01
    angle = np.unwrap(np.arctan2(x[:, 1], x[:, 0]))  # goes round at 0.2 Hz
    assert (angle[-1] - angle[0]) / (d["t"][late][-1] - d["t"][late][0]) == pytest.approx(
        2 * np.pi * 0.2, rel=0.02)


@pytest.mark.parametrize("name", [n for n in NAMES if n.endswith("-wind")])
def test_wind_cases_hold_still_downwind_of_the_set_point(data, name):
    entry, _ = _case(name)
    d = data[name]
    offset = d["x"][-1] - entry["trajectory"]["x0"]
    assert np.linalg.norm(d["v"][-1]) < 1e-4
    assert 0.01 < offset[0] < 0.5 and abs(offset[1]) < 1e-6  # pushed along +x by the wind


def test_npz_writer_is_deterministic(tmp_path):
    arrays = {"t": np.linspace(0, 1, 11), "x": np.random.default_rng(1).normal(size=(11, 3))}
    rc.write_npz(tmp_path / "a.npz", arrays)
    rc.write_npz(tmp_path / "b.npz", arrays)
    assert rc.sha256(tmp_path / "a.npz") == rc.sha256(tmp_path / "b.npz")
    back = rc.read_npz(tmp_path / "a.npz")
    assert all(np.array_equal(back[k], arrays[k]) for k in arrays)


def _script(*args, block_rotorpy=False):
    prelude = "import sys; sys.modules['rotorpy'] = None; " if block_rotorpy else "import sys; "
    code = (prelude + f"sys.argv = ['rotorpy_crosscheck.py', *{list(args)!r}]; import runpy; "
            f"runpy.run_path({str(SCRIPT)!r}, run_name='__main__')")
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)


def test_script_errors_are_one_line():
    r = _script("--check", "--cases", "nope")
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "unknown case 'nope'" in r.stderr
    r = _script("--check", "--cases", "crazyflie-step", block_rotorpy=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "rotorpy is not installed" in r.stderr and "pip install rotorpy==3.0.0" in r.stderr


# ---------------------------------------------------------------- (b) against a live RotorPy

def test_live_rotorpy_reproduces_the_first_two_seconds(data):
    pytest.importorskip("rotorpy", reason="rotorpy is not installed (pip install "
                                          "rotorpy==3.0.0); the stored data is checked above")
    name = "crazyflie-circle"
    live = rc.fly(rc.CASES[name], META["integrator"]["reference"], t_final=2.0)
    rows = len(live["t"])
    assert live["t"][-1] >= 2.0 and rows < len(data[name]["t"])
    stored = {k: v[:rows] for k, v in data[name].items()}
    report = rc.compare_arrays(stored, live, META["check_tolerance"])
    bad = {k: r for k, r in report.items() if not r["ok"]}
    assert not bad, bad
