"""The `quadsmc` command line, run as a subprocess, against the CLI contract."""
from __future__ import annotations

import json
import math
import os
import re
import stat
import sys

import numpy as np
import pytest

import quadsmc
from conftest import run_cli, write_toml

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

CONTRACT_COLUMNS = ["t", "x", "y", "z", "theta", "phi", "psi", "x_dot", "y_dot", "z_dot",
                    "theta_dot", "phi_dot", "psi_dot", "u", "tau_theta", "tau_phi", "tau_psi"]
AXIS_KEYS = {"iae", "ise", "itae", "rmse", "settling_time_2pct", "settling_time_5pct",
             "overshoot_pct", "final_error"}
CONTROL_KEYS = {"effort", "total_variation", "sign_changes_per_s"}
TABLE1_INITIAL = [1.0, 1.0, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.0, 0.0, 0.0]
FULL_ROWS = 30001  # 30 s at 1 kHz, both ends included
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def read_csv(path):
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return header, data


def check_metrics_structure(m, controller, scenario):
    assert set(m) == {"controller", "scenario", "x", "y", "z", "psi", "controls"}
    assert m["controller"] == controller
    assert m["scenario"] == scenario
    for axis in ("x", "y", "z", "psi"):
        assert set(m[axis]) == AXIS_KEYS, axis
        for key, value in m[axis].items():
            if key.startswith("settling_time"):
                assert value is None or (isinstance(value, float) and value >= 0), (axis, key)
            else:
                assert isinstance(value, float) and math.isfinite(value), (axis, key)
    assert set(m["controls"]) == {"u", "tau_theta", "tau_phi", "tau_psi"}
    for name, entry in m["controls"].items():
        assert set(entry) == CONTROL_KEYS, name
        for key, value in entry.items():
            assert isinstance(value, float) and math.isfinite(value) and value >= 0, (name, key)


def one_line(stderr: str) -> str:
    """stderr must be exactly one line, without a traceback."""
    assert "Traceback" not in stderr
    lines = stderr.splitlines()
    assert len(lines) == 1, stderr
    assert stderr.endswith("\n")
    return lines[0]


# --------------------------------------------------------------------------- scenarios, show

def test_scenarios_lists_both_presets():
    proc = run_cli("scenarios")
    assert proc.returncode == 0, proc.stderr
    names = [line.split()[0] for line in proc.stdout.splitlines() if line.strip()]
    assert "paper" in names and "paper-nominal" in names
    assert set(names) == set(quadsmc.preset_names())


def test_show_paper_round_trips(tmp_path):
    proc = run_cli("show", "paper")
    assert proc.returncode == 0, proc.stderr
    parsed = tomllib.loads(proc.stdout)
    assert parsed["ftsmc"]["k_1y"] == 2.5
    assert parsed["plant"]["g"] == 9.81
    path = write_toml(tmp_path / "shown.toml", proc.stdout)
    back = quadsmc.load_scenario(str(path))
    paper = quadsmc.load_scenario("paper")
    assert back.replace(name=paper.name) == paper


def test_show_paper_nominal_round_trips(tmp_path):
    proc = run_cli("show", "paper-nominal")
    assert proc.returncode == 0, proc.stderr
    path = write_toml(tmp_path / "nominal.toml", proc.stdout)
    nominal = quadsmc.load_scenario("paper-nominal")
    assert quadsmc.load_scenario(str(path)).replace(name=nominal.name) == nominal


def test_show_applies_set():
    proc = run_cli("show", "paper", "--set", "ftsmc.k_1y=3")
    assert proc.returncode == 0, proc.stderr
    parsed = tomllib.loads(proc.stdout)
    assert parsed["ftsmc"]["k_1y"] == 3.0
    assert isinstance(parsed["ftsmc"]["k_1y"], float)
    assert parsed["ftsmc"]["k_1x"] == 2.5  # the others untouched


# --------------------------------------------------------------------------- run

@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run_paper")
    proc = run_cli("run", "paper", "--controller", "ftsmc", "--out", out)
    return proc, out


def test_run_exit_status_and_files(paper_run):
    proc, out = paper_run
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert (out / "timeseries.csv").is_file()
    assert (out / "metrics.json").is_file()


def test_run_timeseries_columns_rows_and_initial_state(paper_run):
    proc, out = paper_run
    assert proc.returncode == 0, proc.stderr
    header, data = read_csv(out / "timeseries.csv")
    assert header[:17] == CONTRACT_COLUMNS
    assert len(header) == len(set(header))
    assert data.shape == (FULL_ROWS, len(header))
    assert data[0, 0] == 0.0
    np.testing.assert_array_equal(data[0, 1:13], TABLE1_INITIAL)
    t = data[:, 0]
    np.testing.assert_allclose(np.diff(t), 1e-3, rtol=0, atol=1e-9)
    assert t[-1] == pytest.approx(30.0, abs=1e-12)
    assert np.all(np.isfinite(data))


def test_run_metrics_json_structure(paper_run):
    proc, out = paper_run
    assert proc.returncode == 0, proc.stderr
    metrics = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    check_metrics_structure(metrics, "ftsmc", "paper")
    # The paper scenario settles on every axis.
    for axis in ("x", "y", "z", "psi"):
        assert metrics[axis]["settling_time_2pct"] is not None
        assert metrics[axis]["settling_time_5pct"] <= metrics[axis]["settling_time_2pct"]


def test_run_metrics_json_matches_api(paper_run):
    proc, out = paper_run
    metrics = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    api = quadsmc.simulate("paper", "ftsmc").metrics
    assert metrics == api


def test_run_is_deterministic(paper_run, tmp_path):
    _, first = paper_run
    proc = run_cli("run", "paper", "--controller", "ftsmc", "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr
    for name in ("timeseries.csv", "metrics.json"):
        assert (tmp_path / name).read_bytes() == (first / name).read_bytes(), name


def test_run_ntsmc_and_set(tmp_path):
    proc = run_cli("run", "paper-nominal", "--controller", "ntsmc", "--set", "sim.duration=2",
                   "--set", "ntsmc.beta_x=0.5", "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr
    header, data = read_csv(tmp_path / "timeseries.csv")
    assert header[:17] == CONTRACT_COLUMNS
    assert data.shape[0] == 2001
    metrics = json.loads((tmp_path / "metrics.json").read_text(encoding="utf-8"))
    check_metrics_structure(metrics, "ntsmc", "paper-nominal")


def test_run_from_toml_path(tmp_path):
    path = write_toml(tmp_path / "short.toml", 'base = "paper"\n[sim]\nduration = 1.0\n')
    out = tmp_path / "out"
    proc = run_cli("run", path, "--controller", "ftsmc", "--out", out)
    assert proc.returncode == 0, proc.stderr
    _, data = read_csv(out / "timeseries.csv")
    assert data.shape[0] == 1001


def test_run_output_files_respect_umask(paper_run):
    _, out = paper_run
    umask = os.umask(0)
    os.umask(umask)
    for name in ("timeseries.csv", "metrics.json"):
        mode = stat.S_IMODE(os.stat(out / name).st_mode)
        assert mode == 0o666 & ~umask, (name, oct(mode))


# --------------------------------------------------------------------------- reproduce

@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    proc = run_cli("reproduce", "--out", out, timeout=300)
    return proc, out


def test_reproduce_exit_status(reproduced):
    proc, _ = reproduced
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr


def test_reproduce_timeseries(reproduced):
    _, out = reproduced
    for controller in ("ftsmc", "ntsmc"):
        header, data = read_csv(out / controller / "timeseries.csv")
        assert header[:17] == CONTRACT_COLUMNS
        assert data.shape[0] == FULL_ROWS
        np.testing.assert_array_equal(data[0, 1:13], TABLE1_INITIAL)


def test_reproduce_metrics(reproduced, paper_run):
    _, out = reproduced
    metrics = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    assert set(metrics) == {"ftsmc", "ntsmc"}
    for controller in ("ftsmc", "ntsmc"):
        check_metrics_structure(metrics[controller], controller, "paper")
    # The same run as `quadsmc run paper --controller ftsmc`.
    _, run_out = paper_run
    assert metrics["ftsmc"] == json.loads((run_out / "metrics.json").read_text("utf-8"))


def test_reproduce_figures(reproduced):
    _, out = reproduced
    for n in (2, 3, 4, 5):
        data = (out / f"fig{n}.png").read_bytes()
        assert data.startswith(PNG_SIGNATURE), n
        assert len(data) > 1000


def test_reproduce_report(reproduced):
    _, out = reproduced
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "## Comparison" in report
    assert ("| axis | metric | paper FTSMC | paper NTSMC | paper-dryden FTSMC | "
            "paper-dryden NTSMC | paper-gust FTSMC | paper-gust NTSMC |") in report
    assert "## Robustness under each disturbance case" in report
    for axis in ("x", "y", "z", "psi"):
        assert f"| {axis} | settling 2 % [s] |" in report
    assert "literal" in report


# --------------------------------------------------------------------------- bad input

def _value_forms(text):
    """The ways a message may print VALUE: as typed, or as Python prints the parsed number."""
    forms = {text}
    try:
        forms.add(repr(float(text)))
    except ValueError:
        pass
    return forms


def check_bad_input(proc, key, value):
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    line = one_line(proc.stderr)
    assert key in line, line
    assert any(v in line for v in _value_forms(value)), line
    return line


SET_CASES = [
    # (override, key named, value named)
    ("plant.m=heavy", "plant.m", "heavy"),
    ("plant.m=true", "plant.m", "True"),
    ("plant.m=nan", "plant.m", "nan"),
    ("plant.m=inf", "plant.m", "inf"),
    ("plant.m=-inf", "plant.m", "-inf"),
    ("plant.m=-1", "plant.m", "-1"),
    ("plant.m=0", "plant.m", "0"),
    ("ftsmc.alpha_y=0.5", "ftsmc.alpha_y", "0.5"),
    ("ftsmc.gamma_x=1", "ftsmc.gamma_x", "1"),
    ("initial.theta=2", "initial.theta", "2"),
    ("initial.phi=-1.5707963267948966", "initial.phi", "-1.5707963267948966"),
    ("sim.substeps=0", "sim.substeps", "0"),
    ("sim.substeps=1.5", "sim.substeps", "1.5"),
    ("ntsmc.p_y=1", "ntsmc.p_y", "1"),
    ("ntsmc.p_theta=7", "ntsmc.p_theta", "7"),
    ("disturbance.x.omega=-2", "disturbance.x.omega", "-2"),
    ("ftsmc.pitch_law=bogus", "ftsmc.pitch_law", "bogus"),
    ("ntsmc.l_g_mode=sometimes", "ntsmc.l_g_mode", "sometimes"),
    ("ftsmc.variant=bogus", "ftsmc.variant", "bogus"),
]


@pytest.mark.parametrize("override,key,value", SET_CASES, ids=[c[0] for c in SET_CASES])
def test_bad_set_value(tmp_path, override, key, value):
    proc = run_cli("run", "paper", "--controller", "ftsmc", "--set", override,
                   "--out", tmp_path / "out")
    check_bad_input(proc, key, value)
    assert not (tmp_path / "out").exists()  # nothing written on bad input


def test_bad_set_value_on_show():
    proc = run_cli("show", "paper", "--set", "plant.m=-1")
    check_bad_input(proc, "plant.m", "-1")
    assert proc.stdout == ""


def test_unknown_key_set(tmp_path):
    proc = run_cli("run", "paper", "--controller", "ftsmc", "--set", "ftsmc.k_9y=7.25",
                   "--out", tmp_path)
    check_bad_input(proc, "ftsmc.k_9y", "7.25")


def test_unknown_key_toml(tmp_path):
    path = write_toml(tmp_path / "unknown.toml", 'base = "paper"\n[ftsmc]\nk_9y = 7.25\n')
    proc = run_cli("run", path, "--controller", "ftsmc", "--out", tmp_path / "out")
    check_bad_input(proc, "ftsmc.k_9y", "7.25")


@pytest.mark.parametrize("where", ["set", "toml"])
def test_unknown_key_is_rejected_in_one_line(tmp_path, where):
    """What the current message does get right: exit 2, one line, the key's parts, allowed keys."""
    if where == "set":
        args = ("run", "paper", "--controller", "ftsmc", "--set", "ftsmc.k_9y=1")
    else:
        path = write_toml(tmp_path / "unknown.toml", 'base = "paper"\n[ftsmc]\nk_9y = 1\n')
        args = ("run", path, "--controller", "ftsmc")
    proc = run_cli(*args, "--out", tmp_path / "out")
    assert proc.returncode == 2, proc.stderr
    line = one_line(proc.stderr)
    assert "unknown key" in line and "ftsmc" in line and "k_9y" in line
    assert "k_1y" in line  # lists what is allowed


def test_wrong_type_in_toml(tmp_path):
    path = write_toml(tmp_path / "heavy.toml", 'base = "paper"\n[plant]\nm = "heavy"\n')
    proc = run_cli("run", path, "--controller", "ftsmc", "--out", tmp_path / "out")
    check_bad_input(proc, "plant.m", "heavy")


def test_out_of_range_in_toml(tmp_path):
    path = write_toml(tmp_path / "tilt.toml", '[initial]\ntheta = 2.0\n')
    proc = run_cli("run", path, "--controller", "ntsmc", "--out", tmp_path / "out")
    check_bad_input(proc, "initial.theta", "2.0")


def test_missing_scenario_file(tmp_path):
    missing = tmp_path / "nowhere.toml"
    proc = run_cli("run", missing, "--controller", "ftsmc", "--out", tmp_path / "out")
    line = check_bad_input(proc, "scenario", str(missing))
    assert "not exist" in line


def test_unknown_preset(tmp_path):
    proc = run_cli("run", "no-such-preset", "--controller", "ftsmc", "--out", tmp_path / "out")
    line = check_bad_input(proc, "scenario", "no-such-preset")
    assert "paper" in line  # lists the presets


def test_unknown_preset_on_show():
    proc = run_cli("show", "no-such-preset")
    check_bad_input(proc, "scenario", "no-such-preset")


def test_malformed_toml_file(tmp_path):
    path = write_toml(tmp_path / "broken.toml", "[plant\nm = 1.0\n")
    proc = run_cli("run", path, "--controller", "ftsmc", "--out", tmp_path / "out")
    line = check_bad_input(proc, "scenario", str(path))
    assert "line 1" in line


@pytest.mark.parametrize("item", ["ftsmc.k_1y", "=3", "ftsmc.k_1y:3"])
def test_malformed_set(tmp_path, item):
    proc = run_cli("run", "paper", "--controller", "ftsmc", "--set", item,
                   "--out", tmp_path / "out")
    line = check_bad_input(proc, "--set", item)
    assert "KEY=VALUE" in line


def test_unknown_controller(tmp_path):
    proc = run_cli("run", "paper", "--controller", "pid", "--out", tmp_path / "out")
    line = check_bad_input(proc, "--controller", "pid")
    assert "ftsmc" in line and "ntsmc" in line


def test_missing_controller(tmp_path):
    proc = run_cli("run", "paper", "--out", tmp_path / "out")
    check_bad_input(proc, "--controller", "--controller")


def test_unknown_command():
    proc = run_cli("fly")
    check_bad_input(proc, "command", "fly")


# --------------------------------------------------------------------------- domain exits

_TIME = re.compile(r"\bt = ([-+0-9.eE]+) s\b")


def check_domain_exit(proc, out, cause_words):
    assert proc.returncode == 3, (proc.returncode, proc.stderr)
    line = one_line(proc.stderr)
    for word in cause_words:
        assert word in line, line
    for name in ("x", "y", "z", "theta", "phi", "psi", "x_dot", "theta_dot", "psi_dot"):
        assert re.search(rf"\b{name}=[-+0-9.eE]+", line), (name, line)
    match = _TIME.search(line)
    assert match, line
    t_fail = float(match.group(1))
    header, data = read_csv(out / "timeseries.csv")
    assert header[:17] == CONTRACT_COLUMNS
    assert 1 <= data.shape[0] < FULL_ROWS
    assert data[-1, 0] == pytest.approx(t_fail, rel=1e-5, abs=1e-9)
    return line, t_fail, header, data


def test_domain_exit_tilt(tmp_path):
    proc = run_cli("run", "paper", "--controller", "ftsmc", "--set", "ftsmc.x_sign=printed",
                   "--out", tmp_path)
    line, t_fail, header, data = check_domain_exit(proc, tmp_path, ["pi/2", "theta"])
    assert 15.0 < t_fail < 19.0
    last = dict(zip(header, data[-1]))
    assert max(abs(last["theta"]), abs(last["phi"])) >= math.pi / 2
    # Every earlier row was inside the domain.
    assert np.all(np.maximum(abs(data[:-1, 4]), abs(data[:-1, 5])) < math.pi / 2)
    theta = float(re.search(r"\btheta=([-+0-9.eE]+)", line).group(1))
    assert theta == pytest.approx(last["theta"], rel=1e-5)


THRUST_SETS = ["altitude.k_z1=0.1", "reference.z_d=15", "reference.x_d=1", "reference.y_d=1",
               "initial.x_dot=0", "initial.y_dot=0", "initial.theta=0", "initial.phi=0"]


@pytest.mark.parametrize("controller", ["ftsmc", "ntsmc"])
def test_domain_exit_thrust(tmp_path, controller):
    """A lightly damped altitude loop asked to climb 15 m overshoots until r < -g."""
    args = [a for s in THRUST_SETS for a in ("--set", s)]
    proc = run_cli("run", "paper-nominal", "--controller", controller, *args, "--out", tmp_path)
    line, t_fail, header, data = check_domain_exit(proc, tmp_path, ["g + r"])
    assert 1.0 < t_fail < 5.0
    assert data.shape[0] > 100
    r = data[:, header.index("r")]
    g = quadsmc.load_scenario("paper").plant.g
    assert np.all(g + r[:-1] > 0)
    # z went far above the set-point before the thrust ran out.
    assert data[-1, header.index("z")] > 15.0


def test_domain_exit_thrust_at_start(tmp_path):
    proc = run_cli("run", "paper", "--controller", "ftsmc", "--set", "reference.z_d=-1000",
                   "--out", tmp_path)
    _, t_fail, _, data = check_domain_exit(proc, tmp_path, ["g + r"])
    assert t_fail == 0.0
    assert data.shape[0] == 1
    np.testing.assert_array_equal(data[0, 1:13], TABLE1_INITIAL)


def test_domain_exit_nonfinite(tmp_path):
    """A yaw gain of 1e308 overflows psi_dot to infinity in the first step."""
    proc = run_cli("run", "paper", "--controller", "ftsmc", "--set", "yaw.k_psi=1e308",
                   "--out", tmp_path)
    _, t_fail, header, data = check_domain_exit(proc, tmp_path, ["not finite"])
    assert 0.0 < t_fail < 0.01
    assert not np.all(np.isfinite(data[-1, 1:13]))
    assert np.all(np.isfinite(data[:-1, 1:13]))
