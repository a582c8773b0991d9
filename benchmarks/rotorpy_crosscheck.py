"""RotorPy 3.0.0 reference flights for quadsmc's rigid-body cross-check (issue 8, item 7).

Flies RotorPy exactly as a RotorPy user does: Multirotor(quad_params,
control_abstraction='cmd_motor_speeds', aero=True) with the vehicle's own parameter dictionary,
SE3Control(quad_params), a RotorPy trajectory and wind profile, through Environment(...).run()
at sim_rate (the controller runs every step on the true state; its command is held over the
step). Every case is integrated with tight tolerances (REFERENCE_INTEGRATOR) and stored in
tests/data/rotorpy/ as one compressed .npz per case plus metadata.json; tests/data/rotorpy/
README.md describes the cases and RotorPy's loop.

    pip install rotorpy==3.0.0
    python benchmarks/rotorpy_crosscheck.py --check [--cases NAME,...]    compare with live RotorPy
    python benchmarks/rotorpy_crosscheck.py --write [--cases NAME,...]    regenerate the data
    python benchmarks/rotorpy_crosscheck.py --profile [--json]            steps/s, where time goes
    python benchmarks/rotorpy_crosscheck.py --list                        the cases

--check exits 1 when any stored array differs from the live run by more than
CHECK_TOLERANCE * max(1, max|stored array|), 2 on bad input or a missing RotorPy.
"""
from __future__ import annotations

import argparse
import cProfile
import hashlib
import io
import json
import os
import platform
import pstats
import statistics
import sys
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from quadsmc.bench import machine, package_version

REPO = Path(__file__).resolve().parents[1]
DATA_DIR = REPO / "tests" / "data" / "rotorpy"
METADATA = "metadata.json"
FORMAT = "quadsmc-rotorpy-reference/1"
ROTORPY_VERSION = "3.0.0"
INSTALL_HINT = "pip install rotorpy==3.0.0"

# The reference data: RotorPy's own integrator (solve_ivp RK45 from 0 to 1/sim_rate every step)
# with tolerances tight enough that its error (~1e-12 m, measured against DOP853_CHECK below) is
# far under any physics difference the cross-check looks for.
REFERENCE_INTEGRATOR = {"method": "RK45", "rtol": 1e-10, "atol": 1e-12}
# What a RotorPy user gets when integrator_kwargs is None.
DEFAULT_INTEGRATOR = {"method": "RK45"}
# Used only at --write, to measure the reference's own integration error.
DOP853_CHECK = {"method": "DOP853", "rtol": 1e-13, "atol": 1e-15}
CHECK_TOLERANCE = 1e-9
G = 9.81  # RotorPy's gravity (Multirotor.g, SE3Control.g)

VEHICLES = ("crazyflie", "hummingbird")
STEP_SET_POINT = (0.5, -0.3, 0.4)
CIRCLE = {"center": (0.0, 0.0, 1.0), "radius": (1.0, 1.0, 0.0), "freq": (0.2, 0.2, 0.0)}
LISSAJOUS = {"A": 1.0, "B": 0.5, "a": 1.0, "b": 2.0, "delta": 0.0, "x_offset": 0.0,
             "y_offset": 0.0, "height": 1.0}
WIND = (2.0, 0.0, 0.0)
WIND_SET_POINT = (0.0, 0.0, 1.0)
YAW_SET_POINT = 0.5  # rad

# Arrays stored per case: name -> (description, unit). All float64, one row per recorded time.
ARRAYS = {
    "t": ("time, accumulated as t_{k+1} = t_k + 1/sim_rate", "s"),
    "x": ("position, world (z up)", "m"),
    "v": ("velocity, world", "m/s"),
    "q": ("attitude quaternion [i, j, k, w] (scalar last), body to world", "1"),
    "w": ("body rates, body frame", "rad/s"),
    "rotor_speeds": ("rotor speeds", "rad/s"),
    "wind": ("wind held over the step from this row to the next (see README)", "m/s"),
    "cmd_motor_speeds": ("SE3Control's motor-speed command from this row's state, before "
                         "Multirotor clips it to [rotor_speed_min, rotor_speed_max]", "rad/s"),
    "cmd_thrust": ("SE3Control's collective thrust u1 = F_des . b3", "N"),
    "cmd_moment": ("SE3Control's body moment u2", "N m"),
    "flat_x": ("reference position", "m"),
    "flat_x_dot": ("reference velocity", "m/s"),
    "flat_x_ddot": ("reference acceleration", "m/s^2"),
    "flat_yaw": ("reference yaw", "rad"),
    "flat_yaw_dot": ("reference yaw rate", "rad/s"),
}


class CrossCheckError(Exception):
    """Bad input or a missing dependency: reported as one line, exit status 2."""


@dataclass(frozen=True)
class Case:
    name: str
    vehicle: str
    kind: str                 # "setpoint" | "circle" | "lissajous"
    description: str
    sim_rate: float = 100.0   # Hz; the controller runs at this rate too
    t_final: float = 8.0      # s, Environment.run(t_final=...)
    set_point: tuple = (0.0, 0.0, 0.0)
    yaw: float = 0.0
    start: tuple | None = None  # None: the trajectory's position at t = 0
    wind: tuple = (0.0, 0.0, 0.0)
    trajectory: dict = field(default_factory=dict)


def _cases() -> list[Case]:
    cases = []
    for v in VEHICLES:
        cases += [
            Case(f"{v}-step", v, "setpoint",
                 f"{v}: at rest at the origin, level, rotors at hover speed; HoverTraj at "
                 f"{STEP_SET_POINT} m, yaw 0",
                 set_point=STEP_SET_POINT, start=(0.0, 0.0, 0.0)),
            Case(f"{v}-step-yaw", v, "setpoint",
                 f"{v}: as {v}-step with the set-point's yaw {YAW_SET_POINT} rad (from yaw 0)",
                 set_point=STEP_SET_POINT, yaw=YAW_SET_POINT, start=(0.0, 0.0, 0.0)),
            Case(f"{v}-circle", v, "circle",
                 f"{v}: ThreeDCircularTraj(center (0, 0, 1) m, radius (1, 1, 0) m, freq "
                 "(0.2, 0.2, 0) Hz), starting at rest on the path at (1, 0, 1) m (the "
                 "reference moves at 1.26 m/s from t = 0)",
                 trajectory=CIRCLE),
            Case(f"{v}-lissajous", v, "lissajous",
                 f"{v}: TwoDLissajous(A 1, B 0.5, a 1, b 2, delta 0, offsets 0, height 1), "
                 "starting at rest at the path's t = 0 point (0, 0, 1) m",
                 trajectory=LISSAJOUS),
            Case(f"{v}-wind", v, "setpoint",
                 f"{v}: ConstantWind{WIND} m/s, HoverTraj at {WIND_SET_POINT} m, starting "
                 "there at rest", set_point=WIND_SET_POINT, start=WIND_SET_POINT, wind=WIND),
        ]
    cases.append(Case("crazyflie-circle-500hz", "crazyflie", "circle",
                      "crazyflie-circle at sim_rate 500 Hz (controller and step), for rate "
                      "independence", sim_rate=500.0, trajectory=CIRCLE))
    return cases


CASES = {c.name: c for c in _cases()}


# ---------------------------------------------------------------- RotorPy

def import_rotorpy():
    """RotorPy's modules, or CrossCheckError with how to install it."""
    try:
        from rotorpy.controllers.quadrotor_control import SE3Control
        from rotorpy.environments import Environment
        from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
        from rotorpy.trajectories.hover_traj import HoverTraj
        from rotorpy.trajectories.lissajous_traj import TwoDLissajous
        from rotorpy.vehicles import crazyflie_params, hummingbird_params
        from rotorpy.vehicles.multirotor import Multirotor
        from rotorpy.wind.default_winds import ConstantWind, NoWind
    except ImportError as exc:
        raise CrossCheckError(f"rotorpy is not installed ({exc}); install it with: "
                              f"{INSTALL_HINT}") from None
    return {"SE3Control": SE3Control, "Environment": Environment,
            "ThreeDCircularTraj": ThreeDCircularTraj, "HoverTraj": HoverTraj,
            "TwoDLissajous": TwoDLissajous, "Multirotor": Multirotor,
            "ConstantWind": ConstantWind, "NoWind": NoWind,
            "params": {"crazyflie": crazyflie_params.quad_params,
                       "hummingbird": hummingbird_params.quad_params}}


def rotorpy_version() -> str:
    return package_version("rotorpy", "not installed")


class ConstantYaw:
    """A yaw_traj for RotorPy's HoverTraj (its update(t, x_dot) interface): a constant yaw."""

    def __init__(self, yaw: float):
        self.yaw = float(yaw)

    def update(self, t, x_dot=None):
        return {"yaw": self.yaw, "yaw_dot": 0.0, "yaw_ddot": 0.0}


def hover_rotor_speed(params: dict) -> float:
    """sqrt(m g / (4 k_eta)) with RotorPy's g: each of the 4 rotors carries a quarter of m g."""
    return float(np.sqrt(params["mass"] * G / (params["num_rotors"] * params["k_eta"])))


def make_trajectory(case: Case, rp: dict):
    if case.kind == "setpoint":
        yaw_traj = ConstantYaw(case.yaw) if case.yaw != 0.0 else None
        return rp["HoverTraj"](x0=np.array(case.set_point, dtype=float), yaw_traj=yaw_traj)
    if case.kind == "circle":
        p = case.trajectory
        return rp["ThreeDCircularTraj"](center=np.array(p["center"], dtype=float),
                                        radius=np.array(p["radius"], dtype=float),
                                        freq=np.array(p["freq"], dtype=float))
    if case.kind == "lissajous":
        return rp["TwoDLissajous"](**case.trajectory)
    raise CrossCheckError(f"case {case.name}: unknown kind {case.kind!r}")


def make_wind(case: Case, rp: dict):
    if any(case.wind):
        return rp["ConstantWind"](*case.wind)
    return rp["NoWind"]()


def initial_state(case: Case, params: dict, trajectory) -> dict:
    """At rest, level, yaw 0, rotors at hover speed, at `start` (or the path's t = 0 point)."""
    start = (np.array(case.start, dtype=float) if case.start is not None
             else np.array(trajectory.update(0.0)["x"], dtype=float))
    return {"x": start, "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]),
            "w": np.zeros(3), "wind": np.zeros(3),
            "rotor_speeds": np.full(params["num_rotors"], hover_rotor_speed(params))}


def build_environment(case: Case, integrator_kwargs: dict | None, rp: dict | None = None):
    """The Environment a RotorPy user would build for `case`; integrator_kwargs None is
    RotorPy's default (RK45, rtol 1e-3, atol 1e-6)."""
    rp = rp or import_rotorpy()
    params = rp["params"][case.vehicle]
    trajectory = make_trajectory(case, rp)
    vehicle = rp["Multirotor"](params, initial_state=initial_state(case, params, trajectory),
                               control_abstraction="cmd_motor_speeds", aero=True,
                               integrator_kwargs=(dict(integrator_kwargs)
                                                  if integrator_kwargs else None))
    return rp["Environment"](vehicle=vehicle, controller=rp["SE3Control"](params),
                             trajectory=trajectory, wind_profile=make_wind(case, rp),
                             sim_rate=case.sim_rate)


def fly(case: Case, integrator_kwargs: dict | None = None, t_final: float | None = None,
        rp: dict | None = None) -> dict:
    """One RotorPy flight of `case`: the stored arrays (ARRAYS), float64."""
    env = build_environment(case, integrator_kwargs, rp)
    np.random.seed(0)  # the default IMU and mocap draw noise; nothing here feeds back from them
    result = env.run(t_final=case.t_final if t_final is None else t_final, terminate=False,
                     plot=False, animate_bool=False, verbose=False)
    status = result["exit"].name
    if status != "TIMEOUT":
        raise CrossCheckError(f"case {case.name}: RotorPy stopped early ({result['exit'].value})")
    s, c, f = result["state"], result["control"], result["flat"]
    out = {"t": result["time"], "x": s["x"], "v": s["v"], "q": s["q"], "w": s["w"],
           "rotor_speeds": s["rotor_speeds"], "wind": s["wind"],
           "cmd_motor_speeds": c["cmd_motor_speeds"], "cmd_thrust": c["cmd_thrust"],
           "cmd_moment": c["cmd_moment"], "flat_x": f["x"], "flat_x_dot": f["x_dot"],
           "flat_x_ddot": f["x_ddot"], "flat_yaw": f["yaw"], "flat_yaw_dot": f["yaw_dot"]}
    return {k: np.ascontiguousarray(np.asarray(v, dtype=np.float64)) for k, v in out.items()}


# ---------------------------------------------------------------- comparisons

def attitude_angle(q_a: np.ndarray, q_b: np.ndarray) -> np.ndarray:
    """Angle of the rotation between two unit quaternions [i, j, k, w], row by row, rad:
    2 atan2(|vec(q_a^-1 q_b)|, |scalar|), accurate for tiny angles."""
    dot = np.abs(np.sum(q_a * q_b, axis=1))
    cross = np.linalg.norm(q_a[:, 3:4] * q_b[:, :3] - q_b[:, 3:4] * q_a[:, :3]
                           - np.cross(q_a[:, :3], q_b[:, :3]), axis=1)
    return 2.0 * np.arctan2(cross, dot)


def flight_difference(a: dict, b: dict) -> dict:
    """How far flight a is from flight b (same time grid): max position (3-D) and attitude
    differences, and the max rotor-speed and velocity differences."""
    if a["t"].shape != b["t"].shape or not np.array_equal(a["t"], b["t"]):
        raise CrossCheckError("the two flights have different time grids")
    dx = np.linalg.norm(a["x"] - b["x"], axis=1)
    da = attitude_angle(a["q"], b["q"])
    return {"position_max_m": float(dx.max()), "position_final_m": float(dx[-1]),
            "attitude_max_rad": float(da.max()),
            "velocity_max_m_s": float(np.abs(a["v"] - b["v"]).max()),
            "rotor_speed_max_rad_s": float(np.abs(a["rotor_speeds"]
                                                  - b["rotor_speeds"]).max())}


def compare_arrays(stored: dict, live: dict, tolerance: float = CHECK_TOLERANCE) -> dict:
    """Per array: max |stored - live| and the allowed tolerance * max(1, max|stored|)."""
    report = {}
    for name in ARRAYS:
        a, b = stored[name], live[name]
        if a.shape != b.shape:
            report[name] = {"shape_stored": list(a.shape), "shape_live": list(b.shape),
                            "ok": False, "max_abs": float("inf"), "allowed": 0.0}
            continue
        diff = float(np.abs(a - b).max()) if a.size else 0.0
        allowed = tolerance * max(1.0, float(np.abs(a).max()) if a.size else 1.0)
        report[name] = {"max_abs": diff, "allowed": allowed, "ok": bool(diff <= allowed)}
    report["attitude_rad"] = {"max_abs": float(attitude_angle(stored["q"], live["q"]).max()),
                              "allowed": tolerance}
    report["attitude_rad"]["ok"] = report["attitude_rad"]["max_abs"] <= tolerance
    return report


def tracking_summary(case: Case, d: dict) -> dict:
    """Figures the sanity tests and the README quote: position error against the reference."""
    e = np.linalg.norm(d["x"] - d["flat_x"], axis=1)
    late = d["t"] >= 3.0
    cmd = d["cmd_motor_speeds"]
    return {"final_position_error_m": float(e[-1]), "max_position_error_m": float(e.max()),
            "rms_position_error_after_3s_m": float(np.sqrt(np.mean(e[late] ** 2))),
            "final_speed_m_s": float(np.linalg.norm(d["v"][-1])),
            "min_cmd_motor_speed_rad_s": float(cmd.min()),
            "max_cmd_motor_speed_rad_s": float(cmd.max())}


# ---------------------------------------------------------------- files

def write_npz(path: Path, arrays: dict) -> None:
    """A compressed .npz whose bytes depend only on the arrays (fixed zip timestamps), written
    atomically."""
    from quadsmc.output import atomic_path
    with atomic_path(str(path)) as tmp:
        with zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=9) as z:
            for name, array in arrays.items():
                buffer = io.BytesIO()
                np.lib.format.write_array(buffer, np.ascontiguousarray(array),
                                          allow_pickle=False)
                info = zipfile.ZipInfo(name + ".npy", date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                z.writestr(info, buffer.getvalue(), compresslevel=9)


def read_npz(path: Path) -> dict:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def load_metadata(data_dir: Path = DATA_DIR) -> dict:
    path = Path(data_dir) / METADATA
    if not path.is_file():
        raise CrossCheckError(f"no stored data: {path} is missing (run with --write)")
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise CrossCheckError(f"{path}: not valid JSON ({exc})") from None
    if meta.get("format") != FORMAT:
        raise CrossCheckError(f"{path}: format {meta.get('format')!r}, expected {FORMAT!r}")
    return meta


def load_case(name: str, data_dir: Path = DATA_DIR, meta: dict | None = None) -> dict:
    """The stored arrays of one case, after checking the file's sha256 against the metadata."""
    meta = meta or load_metadata(data_dir)
    if name not in meta["cases"]:
        raise CrossCheckError(f"case {name!r} is not in the stored data "
                              f"(stored: {', '.join(meta['cases'])})")
    entry = meta["cases"][name]
    path = Path(data_dir) / entry["file"]
    if not path.is_file():
        raise CrossCheckError(f"{path} is missing")
    if sha256(path) != entry["sha256"]:
        raise CrossCheckError(f"{path}: sha256 differs from {METADATA}")
    return read_npz(path)


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    return value


def vehicle_record(vehicle: str, rp: dict) -> dict:
    params = rp["params"][vehicle]
    se3 = rp["SE3Control"](params)
    multirotor = rp["Multirotor"](params)
    return {"module": f"rotorpy.vehicles.{vehicle}_params.quad_params",
            "quad_params": _jsonable(params),
            "hover_rotor_speed_rad_s": hover_rotor_speed(params),
            "se3_gains": {"kp_pos": _jsonable(se3.kp_pos), "kd_pos": _jsonable(se3.kd_pos),
                          "kp_att": float(se3.kp_att), "kd_att": float(se3.kd_att)},
            "f_to_TM": _jsonable(se3.f_to_TM),
            "multirotor_g": float(multirotor.g), "se3_g": float(se3.g)}


def case_record(case: Case, rp: dict) -> dict:
    params = rp["params"][case.vehicle]
    trajectory = make_trajectory(case, rp)
    x0 = initial_state(case, params, trajectory)
    if case.kind == "setpoint":
        traj = {"class": "rotorpy.trajectories.hover_traj.HoverTraj",
                "x0": list(case.set_point),
                "yaw_traj": (f"ConstantYaw({case.yaw}) (benchmarks/rotorpy_crosscheck.py)"
                             if case.yaw else None), "yaw": case.yaw}
    elif case.kind == "circle":
        traj = {"class": "rotorpy.trajectories.circular_traj.ThreeDCircularTraj",
                **{k: list(v) for k, v in case.trajectory.items()}, "yaw_bool": False}
    else:
        traj = {"class": "rotorpy.trajectories.lissajous_traj.TwoDLissajous",
                **case.trajectory, "yaw_bool": False}
    wind = ({"class": "rotorpy.wind.default_winds.ConstantWind", "wx_wy_wz": list(case.wind)}
            if any(case.wind) else {"class": "rotorpy.wind.default_winds.NoWind"})
    return {"description": case.description, "vehicle": case.vehicle,
            "sim_rate_hz": case.sim_rate, "t_final_s": case.t_final, "trajectory": traj,
            "wind": wind, "initial_state": _jsonable(x0)}


# ---------------------------------------------------------------- modes

def select(names: str | None) -> list[Case]:
    if not names:
        return list(CASES.values())
    chosen = []
    for name in (n.strip() for n in names.split(",")):
        if name not in CASES:
            raise CrossCheckError(f"unknown case {name!r} (known: {', '.join(CASES)})")
        chosen.append(CASES[name])
    return chosen


def write(cases: list[Case], data_dir: Path = DATA_DIR, log=print) -> dict:
    from quadsmc.output import write_json
    rp = import_rotorpy()
    data_dir = Path(data_dir)
    old = None
    if (data_dir / METADATA).is_file() and len(cases) < len(CASES):
        old = load_metadata(data_dir)
    meta = {
        "format": FORMAT,
        "generated_by": "benchmarks/rotorpy_crosscheck.py --write",
        "versions": {"rotorpy": rotorpy_version(), "python": platform.python_version(),
                     "numpy": np.__version__, "scipy": package_version("scipy"),
                     "platform": platform.platform()},
        "integrator": {"reference": REFERENCE_INTEGRATOR, "default": DEFAULT_INTEGRATOR,
                       "self_check": DOP853_CHECK,
                       "note": "solve_ivp from 0 to 1/sim_rate every step, quaternion "
                               "renormalised after each step"},
        "check_tolerance": CHECK_TOLERANCE,
        "check_rule": "|stored - live| <= check_tolerance * max(1, max|stored array|) per "
                      "array, and attitude angle <= check_tolerance rad",
        "arrays": {k: {"description": d, "unit": u} for k, (d, u) in ARRAYS.items()},
        "vehicles": {v: vehicle_record(v, rp) for v in VEHICLES},
        "cases": dict(old["cases"]) if old else {},
    }
    for case in cases:
        started = time.perf_counter()
        ref = fly(case, REFERENCE_INTEGRATOR, rp=rp)
        default = fly(case, DEFAULT_INTEGRATOR, rp=rp)
        tighter = fly(case, DOP853_CHECK, rp=rp)
        path = data_dir / f"{case.name}.npz"
        write_npz(path, ref)
        params = rp["params"][case.vehicle]
        clipped = ((ref["cmd_motor_speeds"] < params["rotor_speed_min"])
                   | (ref["cmd_motor_speeds"] > params["rotor_speed_max"])).any(axis=1)
        entry = case_record(case, rp)
        entry.update({
            "file": path.name, "sha256": sha256(path),
            "rows": int(ref["t"].shape[0]), "steps": int(ref["t"].shape[0] - 1),
            "shapes": {k: list(v.shape) for k, v in ref.items()},
            "steps_with_a_clipped_command": int(clipped[:-1].sum()),
            "default_vs_reference": flight_difference(default, ref),
            "reference_vs_dop853": flight_difference(ref, tighter),
            "tracking": tracking_summary(case, ref),
        })
        meta["cases"][case.name] = entry
        dvr = entry["default_vs_reference"]
        log(f"{case.name:24s} {entry['steps']:5d} steps  default-vs-reference: position "
            f"{dvr['position_max_m']:.2e} m, attitude {dvr['attitude_max_rad']:.2e} rad; "
            f"reference-vs-DOP853 {entry['reference_vs_dop853']['position_max_m']:.1e} m  "
            f"({time.perf_counter() - started:.1f} s)")
    meta["cases"] = {name: meta["cases"][name] for name in CASES if name in meta["cases"]}
    write_json(str(data_dir / METADATA), meta)
    return meta


def check(cases: list[Case], data_dir: Path = DATA_DIR, log=print) -> bool:
    rp = import_rotorpy()
    meta = load_metadata(data_dir)
    version = rotorpy_version()
    if version != meta["versions"]["rotorpy"]:
        log(f"warning: installed rotorpy {version}, the data was made with "
            f"{meta['versions']['rotorpy']}")
    ok_all = True
    log(f"{'case':24s} {'position m':>11s} {'attitude rad':>12s}  worst array: diff / allowed")
    for case in cases:
        stored = load_case(case.name, data_dir, meta)
        live = fly(case, meta["integrator"]["reference"], rp=rp)
        report = compare_arrays(stored, live, meta["check_tolerance"])
        ok = all(r["ok"] for r in report.values())
        ok_all &= ok
        worst = max((k for k in report if k != "attitude_rad"),
                    key=lambda k: report[k]["max_abs"] / report[k]["allowed"])
        pos = (float(np.linalg.norm(stored["x"] - live["x"], axis=1).max())
               if stored["x"].shape == live["x"].shape else float("inf"))
        log(f"{case.name:24s} {pos:11.2e} {report['attitude_rad']['max_abs']:12.2e}  "
            f"{worst}: {report[worst]['max_abs']:.2e} / {report[worst]['allowed']:.1e}  "
            f"{'ok' if ok else 'DIFFERS'}")
    log(f"tolerance {meta['check_tolerance']:g} (x max(1, max|array|)): "
        f"{'all cases agree' if ok_all else 'SOME CASES DIFFER'}")
    return ok_all


PROFILE_PARTS = (  # label, file suffix, function name, only the calls from this caller
    ("Environment.run (whole flight)", "rotorpy/environments.py", "run", None),
    ("Multirotor.step", "rotorpy/vehicles/multirotor.py", "step", None),
    ("  scipy solve_ivp", "scipy/integrate/_ivp/ivp.py", "solve_ivp", None),
    ("    Multirotor._s_dot_fn (RHS, incl. 1/step for the IMU)",
     "rotorpy/vehicles/multirotor.py", "_s_dot_fn", None),
    ("      Multirotor.compute_body_wrench", "rotorpy/vehicles/multirotor.py",
     "compute_body_wrench", None),
    ("      Rotation.from_quat in the RHS", "scipy/spatial/transform/_rotation.py", "from_quat",
     "_s_dot_fn"),
    ("SE3Control.update", "rotorpy/controllers/quadrotor_control.py", "update", None),
    ("Rotation.from_quat (all callers)", "scipy/spatial/transform/_rotation.py", "from_quat",
     None),
    ("Rotation.from_matrix (SE3's cmd_q, IMU)", "scipy/spatial/transform/_rotation.py",
     "from_matrix", None),
    ("Multirotor.statedot (for the IMU)", "rotorpy/vehicles/multirotor.py", "statedot", None),
    ("Imu.measurement (x2 per step)", "rotorpy/sensors/imu.py", "measurement", None),
    ("MotionCapture.measurement", "rotorpy/sensors/external_mocap.py", "measurement", None),
    ("trajectory.update", "rotorpy/trajectories/", "update", None),
)


def _profile_flight(case: Case, rp: dict) -> tuple[int, list]:
    """cProfile of one default-integrator flight: per PROFILE_PARTS row, calls per step,
    cumulative microseconds per step and share of Environment.run."""
    env = build_environment(case, DEFAULT_INTEGRATOR, rp)
    np.random.seed(0)
    profiler = cProfile.Profile()
    profiler.enable()
    result = env.run(t_final=case.t_final, terminate=False)
    profiler.disable()
    steps = len(result["time"]) - 1
    stats = pstats.Stats(profiler).stats
    rows, total = [], None
    for label, suffix, function, caller in PROFILE_PARTS:
        calls, cumulative = 0, 0.0
        for (filename, _line, name), (_cc, nc, _tt, ct, callers) in stats.items():
            if name != function or suffix not in filename.replace(os.sep, "/"):
                continue
            if caller is None:
                calls, cumulative = calls + nc, cumulative + ct
            else:
                for (_f, _l, caller_name), (_c, c_nc, _t, c_ct) in callers.items():
                    if caller_name == caller:
                        calls, cumulative = calls + c_nc, cumulative + c_ct
        total = cumulative if total is None else total
        rows.append({"part": label, "calls_per_step": calls / steps,
                     "us_per_step": 1e6 * cumulative / steps,
                     "share": cumulative / total if total else 0.0})
    return steps, rows


def profile(case_name: str = "crazyflie-circle", repeats: int = 3, log=print) -> dict:
    """Steps per second of RotorPy (default and reference integrators, no profiler), and a
    cProfile of default-integrator flights at 100 Hz and 1 kHz: where the time goes."""
    rp = import_rotorpy()
    case = CASES[case_name]
    at_1khz = Case(**{**case.__dict__, "sim_rate": 1000.0, "t_final": 2.0})
    steps_per_s = {}
    for label, kwargs, flight_case in (
            (f"default RK45, {case.sim_rate:g} Hz", DEFAULT_INTEGRATOR, case),
            (f"reference RK45 rtol 1e-10, {case.sim_rate:g} Hz", REFERENCE_INTEGRATOR, case),
            ("default RK45, 1 kHz (2 s)", DEFAULT_INTEGRATOR, at_1khz)):
        walls, steps = [], 0
        for _ in range(repeats):
            env = build_environment(flight_case, kwargs, rp)
            np.random.seed(0)
            t0 = time.perf_counter()
            result = env.run(t_final=flight_case.t_final, terminate=False)
            walls.append(time.perf_counter() - t0)
            steps = len(result["time"]) - 1
        wall = statistics.median(walls)
        steps_per_s[label] = {"steps": steps, "wall_s": wall, "steps_per_s": steps / wall,
                              "repeats": repeats}
    profiles = {}
    for label, flight_case in ((f"{case.sim_rate:g} Hz", case), ("1 kHz", at_1khz)):
        steps, rows = _profile_flight(flight_case, rp)
        profiles[label] = {"steps": steps, "parts": rows}
    out = {"case": case_name, "rotorpy": rotorpy_version(), "python": platform.python_version(),
           "numpy": np.__version__, "scipy": package_version("scipy"),
           "processor": machine()["processor"],
           "steps_per_s": steps_per_s, "profiles": profiles,
           "note": "cProfile inflates every Python call, so its microseconds are larger than "
                   "an unprofiled run's; the shares carry over. Rows are cumulative and nest "
                   "(an indented row is inside the row above it)."}
    log(f"RotorPy {out['rotorpy']} on {out['processor']}, Python {out['python']}, NumPy "
        f"{out['numpy']}, SciPy {out['scipy']}; case {case_name}, median of {repeats}, "
        "no profiler:")
    for label, r in steps_per_s.items():
        log(f"  {label:36s} {r['steps']:6d} steps {r['wall_s']:7.3f} s "
            f"{r['steps_per_s']:9.1f} steps/s")
    heads = list(profiles)
    log("cProfile, default integrator: " + "; ".join(
        f"{h}: {profiles[h]['steps']} steps" for h in heads))
    log(f"  {'part':56s}" + "".join(f" {h + ' calls/step':>17s} {'us/step':>8s} {'share':>6s}"
                                     for h in heads))
    for i, (label, *_rest) in enumerate(PROFILE_PARTS):
        line = f"  {label:56s}"
        for h in heads:
            p = profiles[h]["parts"][i]
            calls = "-" if i == 0 else f"{p['calls_per_step']:.2f}"
            line += f" {calls:>17s} {p['us_per_step']:8.1f} {100 * p['share']:5.1f}%"
        log(line)
    log("  (" + out["note"] + ")")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--check", action="store_true",
                      help="regenerate the cases with the installed RotorPy and compare")
    mode.add_argument("--write", action="store_true", help="regenerate and store the data")
    mode.add_argument("--profile", action="store_true",
                      help="RotorPy's steps per second and where its time goes")
    mode.add_argument("--list", action="store_true", help="list the cases")
    ap.add_argument("--cases", help="comma-separated case names (default: all)")
    ap.add_argument("--data-dir", default=str(DATA_DIR), help="where the data lives")
    ap.add_argument("--json", action="store_true", help="--profile: print one JSON object")
    args = ap.parse_args(argv)
    try:
        cases = select(args.cases)
        if args.list:
            for c in cases:
                print(f"{c.name:24s} {c.sim_rate:5g} Hz {c.t_final:4g} s  {c.description}")
            return 0
        if args.write:
            write(cases, Path(args.data_dir))
            return 0
        if args.check:
            return 0 if check(cases, Path(args.data_dir)) else 1
        names = args.cases.split(",") if args.cases else ["crazyflie-circle"]
        if len(names) != 1:
            raise CrossCheckError("--profile takes one case")
        if args.json:
            print(json.dumps(profile(names[0].strip(), log=lambda *_: None), indent=2))
        else:
            profile(names[0].strip())
        return 0
    except CrossCheckError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
