"""The `quadsmc` command line, run as a subprocess, against the CLI contract."""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import stat
import subprocess
import sys

import numpy as np
import pytest

import quadsmc
from quadsmc.simulate import TRACKING_METRICS, settled_and_held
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
STATE_NAMES = ["x", "y", "z", "theta", "phi", "psi", "x_dot", "y_dot", "z_dot", "theta_dot",
               "phi_dot", "psi_dot"]
TABLE1_INITIAL = [1.0, 1.0, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.0, 0.0, 0.0]
FULL_ROWS = 30001  # 30 s at 1 kHz, both ends included
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def read_csv(path):
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return header, data


STATUS_KEYS = {"status", "cause", "time", "state", "partial", "flown_s"}
SETTLED_KEYS = {"settled_2pct", "settled_5pct"}


def check_metrics_structure(m, controller, scenario, status="ok"):
    """metrics.json of one flight: exactly these keys (issue 7 added the status keys at the top
    and settled_2pct / settled_5pct per axis, issue 8 the tracking block; every earlier key is
    kept)."""
    assert set(m) == ({"controller", "scenario", "x", "y", "z", "psi", "controls", "tracking"}
                      | STATUS_KEYS)
    assert m["controller"] == controller
    assert m["scenario"] == scenario
    assert m["status"] == status
    if status == "ok":
        assert m["cause"] is None and m["time"] is None and m["state"] is None
        assert m["partial"] is False
    else:
        assert isinstance(m["cause"], str) and m["cause"]
        assert m["time"] == m["flown_s"]
        assert list(m["state"]) == STATE_NAMES
        assert m["partial"] is True
    assert isinstance(m["flown_s"], float) and m["flown_s"] >= 0
    for axis in ("x", "y", "z", "psi"):
        assert set(m[axis]) == AXIS_KEYS | SETTLED_KEYS, axis
        for key, value in m[axis].items():
            if key.startswith("settled_"):
                held = settled_and_held(m[axis]["settling_time_" + key[-4:]], m["flown_s"])
                assert value is held, (axis, key)
            elif key.startswith("settling_time"):
                assert value is None or (isinstance(value, float) and value >= 0), (axis, key)
                if status != "ok":
                    assert value is None, (axis, key)  # a partial flight did not settle
            elif status == "ok":
                assert isinstance(value, float) and math.isfinite(value), (axis, key)
    assert set(m["controls"]) == {"u", "tau_theta", "tau_phi", "tau_psi"}
    for name, entry in m["controls"].items():
        assert set(entry) == CONTROL_KEYS, name
        for key, value in entry.items():
            if status == "ok":
                assert isinstance(value, float) and math.isfinite(value) and value >= 0, (name,
                                                                                          key)
    assert tuple(m["tracking"]) == TRACKING_METRICS
    for key, value in m["tracking"].items():
        assert isinstance(value, float) and math.isfinite(value) and value >= 0, key
    assert m["tracking"]["max_position"] >= m["tracking"]["rms_position"]
    for axis in "xyz":   # per axis: the axis block's RMSE, and the largest error bounds it
        assert m["tracking"][f"rms_{axis}"] == m[axis]["rmse"]
        assert m["tracking"][f"max_{axis}"] >= abs(m[axis]["final_error"])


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


CASES = ("paper", "paper-dryden", "paper-gust", "paper-crazyflie", "paper-hummingbird")
CASE_FILES = ["ftsmc/timeseries.csv", "ntsmc/timeseries.csv", "metrics.json",
              "fig2.png", "fig3.png", "fig4.png", "fig5.png"]


def test_reproduce_layout_is_regular(reproduced):
    """Every case in its own folder with the same files; the paper case's also at the top (the
    contract paths), the same bytes; nothing else, no temporary file."""
    _, out = reproduced
    expected = {f"{case}/{name}" for case in CASES for name in CASE_FILES}
    expected |= set(CASE_FILES) | {"report.md"}
    found = {str(p.relative_to(out)) for p in out.rglob("*") if p.is_file()}
    assert found == expected
    for name in CASE_FILES:
        assert (out / name).read_bytes() == (out / "paper" / name).read_bytes(), name
    for case in CASES:
        metrics = json.loads((out / case / "metrics.json").read_text(encoding="utf-8"))
        for controller in ("ftsmc", "ntsmc"):
            check_metrics_structure(metrics[controller], controller, case)


def test_reproduce_figures_are_not_blank(reproduced):
    """Every figure of every case is an image with drawn content (not one flat colour, and with
    coloured pixels of both controllers' lines)."""
    import matplotlib.image
    _, out = reproduced
    for case in CASES:
        for n in (2, 3, 4, 5):
            path = out / case / f"fig{n}.png"
            assert path.read_bytes().startswith(PNG_SIGNATURE), path
            image = matplotlib.image.imread(path)[:, :, :3]
            assert image.shape[0] > 300 and image.shape[1] > 800, path
            assert image.std() > 0.05, path
            blue = np.all(np.abs(image - np.array([0x1f, 0x5f, 0xa8]) / 255) < 0.08, axis=2)
            red = np.all(np.abs(image - np.array([0xd1, 0x49, 0x5b]) / 255) < 0.08, axis=2)
            assert blue.sum() > 500 and red.sum() > 200, (path, blue.sum(), red.sum())


@pytest.fixture(scope="module")
def paper_results():
    return [quadsmc.simulate("paper", c) for c in ("ftsmc", "ntsmc")]


def _lines_by_label(ax):
    return {line.get_label(): line for line in ax.get_lines()}


def test_figure_2_panels_labels_and_line_data(paper_results):
    """The figure object before it is saved: the panels, their labels, the lines' data (the
    flights' samples), and panel (c), where the altitude law is shared, draws the NTSMC dashed
    on top of the FTSMC and says why they coincide."""
    import matplotlib.pyplot as plt
    from quadsmc.plots import envelope, figure
    fig = figure(2, paper_results)
    try:
        axes = fig.axes
        assert len(axes) == 3
        assert [ax.get_ylabel() for ax in axes] == ["y [m]", "x [m]", "z [m]"]
        assert axes[-1].get_xlabel() == "time [s]"
        assert fig._suptitle.get_text().startswith("Figure 2. Position")
        for ax, column in zip(axes, ("y", "x", "z")):
            lines = _lines_by_label(ax)
            assert {"FTSMC", "NTSMC", "reference"} <= set(lines)
            for res in paper_results:
                t, y = envelope(res.t, res.column(column))
                line = lines[res.controller.upper()]
                np.testing.assert_array_equal(line.get_xdata(), t)
                np.testing.assert_array_equal(line.get_ydata(), y)
            assert set(lines["reference"].get_ydata()) == {getattr(
                paper_results[0].scenario.reference, column + "_d")}
        ft, nt = (_lines_by_label(axes[2])[n] for n in ("FTSMC", "NTSMC"))
        assert nt.get_linestyle() == "--" and ft.get_linestyle() == "-"
        assert nt.get_zorder() > ft.get_zorder()
        title = axes[2].get_title(loc="left")
        assert "shared altitude law" in title and "NTSMC dashed on top" in title
        assert "dashed" not in axes[0].get_title(loc="left")  # y differs: no note
    finally:
        plt.close(fig)


def test_figure_3c_yaw_is_identical_and_says_so(paper_results):
    import matplotlib.pyplot as plt
    from quadsmc.plots import figure
    fig = figure(3, paper_results)
    try:
        ax = fig.axes[2]
        assert ax.get_ylabel() == r"yaw $\psi$ [rad]"
        title = ax.get_title(loc="left")
        assert "identical for both controllers (shared yaw law" in title
        nt = _lines_by_label(ax)["NTSMC"]
        assert nt.get_linestyle() == "--"
    finally:
        plt.close(fig)


def test_figure_4c_shows_the_switching(paper_results):
    """Fig. 4c: the yaw torque switches at the control rate. The panel draws its range as a band
    and its moving mean as lines (NTSMC dashed on top), and a labelled inset shows 20 ms of the
    switching itself, step by step."""
    import matplotlib.collections
    import matplotlib.pyplot as plt
    from quadsmc.plots import ZOOM_S, figure
    fig = figure(4, paper_results)
    try:
        assert len(fig.axes) == 3
        main = fig.axes[2]
        insets = main.child_axes
        assert len(insets) == 1 and not fig.axes[0].child_axes and not fig.axes[1].child_axes
        inset = insets[0]
        assert inset.get_xlabel().endswith("[ms]") and "tau" in inset.get_ylabel()
        assert "switching" in inset.get_title()
        bands = [c for c in main.collections
                 if isinstance(c, matplotlib.collections.PolyCollection)]
        assert len(bands) == 1 and "range of the switching" in bands[0].get_label()
        lo, hi = bands[0].get_paths()[0].vertices[:, 1].min(), \
            bands[0].get_paths()[0].vertices[:, 1].max()
        y = paper_results[0].column("tau_psi")
        assert lo == pytest.approx(y.min()) and hi == pytest.approx(y.max())
        means = _lines_by_label(main)
        assert {"FTSMC: mean over 1 s", "NTSMC: mean over 1 s"} <= set(means)
        assert np.all(np.abs(means["FTSMC: mean over 1 s"].get_ydata()) < 0.5 * (hi - lo))
        assert means["NTSMC: mean over 1 s"].get_linestyle() == "--"
        # the inset's steps are the samples of the 20 ms window
        res = paper_results[0]
        t0 = 0.5 * res.t[-1]
        mask = (res.t >= t0) & (res.t <= t0 + ZOOM_S)
        step = inset.get_lines()[0]
        np.testing.assert_allclose(step.get_xdata(), 1e3 * (res.t[mask] - t0))
        np.testing.assert_array_equal(step.get_ydata(), res.column("tau_psi")[mask])
        assert set(np.sign(step.get_ydata())) == {-1.0, 1.0}
        assert "identical for both controllers" in main.get_title(loc="left")
        # panels (a) and (b) differ between the controllers: plain lines, no note
        for ax in fig.axes[:2]:
            assert "identical" not in ax.get_title(loc="left")
            assert {"FTSMC", "NTSMC"} <= set(_lines_by_label(ax))
    finally:
        plt.close(fig)


def _cells(report, header_start):
    """The rows of the markdown table whose header starts with header_start, as lists."""
    lines = report.splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith(header_start))

    def split(line):  # cells are separated by | not escaped as \|
        return [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]

    header = split(lines[start])
    rows = []
    for line in lines[start + 2:]:
        if not line.startswith("|"):
            break
        rows.append(split(line))
    return header, rows


METRIC_LABELS = {"settling 2 % [s]": "settling_time_2pct", "settling 5 % [s]":
                 "settling_time_5pct", "overshoot [%]": "overshoot_pct", "IAE": "iae",
                 "ITAE": "itae", "RMSE": "rmse", "final error": "final_error",
                 "effort": "effort", "total variation": "total_variation",
                 "sign changes per s": "sign_changes_per_s"}


def test_report_numbers_are_those_of_metrics_json(reproduced):
    """Every cell of the comparison table is the metrics.json value of its case and controller
    (to the 3 digits printed); a settling time shows only when settled and held."""
    _, out = reproduced
    report = (out / "report.md").read_text(encoding="utf-8")
    header, rows = _cells(report, "| axis | metric |")
    metrics = {case: json.loads((out / case / "metrics.json").read_text("utf-8"))
               for case in CASES}
    assert len(rows) == 4 * 7 + 4 * 3
    checked = 0
    for row in rows:
        axis, key = row[0], METRIC_LABELS[row[1]]
        for column, cell in zip(header[2:], row[2:]):
            case, controller = column.rsplit(" ", 1)
            m = metrics[case][controller.lower()]
            entry = m["controls"][axis] if axis in m["controls"] else m[axis]
            value = entry[key]
            if key.startswith("settling_time"):
                if entry["settled_" + key[-4:]]:
                    assert float(cell) == pytest.approx(value, rel=5e-3), (row, column)
                else:
                    assert cell == ("never" if value is None else "not held"), (row, column)
            else:
                assert float(cell) == pytest.approx(value, rel=5e-3, abs=1e-12), (row, column)
            checked += 1
    assert checked == len(rows) * 2 * len(CASES)   # both controllers of every case


def test_report_readings_use_settled_and_held_times(reproduced):
    from quadsmc.report import settling_text
    _, out = reproduced
    report = (out / "report.md").read_text(encoding="utf-8")
    _, rows = _cells(report, "| reading | outcome |")
    assert len(rows) == 13
    for row in rows:
        if row[1].startswith("leaves the domain"):
            assert row[2:5] == ["never", "never", "never"], row  # a partial flight never settled
    paper = json.loads((out / "metrics.json").read_text("utf-8"))
    claims = _cells(report, "| the paper says |")[1]
    y = paper["ftsmc"]["y"]
    assert y["settled_2pct"] and settling_text(paper["ftsmc"], "y", "2pct") != "not held"
    assert f"y within 2 % from {y['settling_time_2pct']:.2f} s" in claims[0][1]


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
    proc = run_cli("run", "paper", "--controller", "lqr", "--out", tmp_path / "out")
    line = check_bad_input(proc, "--controller", "lqr")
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
    # metrics.json says what happened: status, cause, time and state of the exit, partial
    metrics = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    check_metrics_structure(metrics, metrics["controller"], metrics["scenario"],
                            status="domain_exit")
    assert metrics["cause"] in line
    assert metrics["time"] == pytest.approx(t_fail, rel=1e-5, abs=1e-9)
    assert metrics["time"] == pytest.approx(data[-1, 0], rel=1e-8, abs=1e-12)  # %.9g in the CSV
    for k, name in enumerate(STATE_NAMES):
        value = metrics["state"][name]
        if value is None:  # not finite: JSON has no infinity
            assert not np.isfinite(data[-1, 1 + k]), name
        else:
            assert value == pytest.approx(data[-1, 1 + k], rel=1e-8, abs=1e-12), name
    for axis in ("x", "y", "z", "psi"):
        assert metrics[axis]["settled_2pct"] is False and metrics[axis]["settled_5pct"] is False
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]  # no temporary file
    return line, t_fail, header, data


def test_domain_exit_metrics_are_marked_partial(tmp_path):
    """The issue's example: k_z2 = 1e3 leaves after 0.05 s; its IAE over 0.05 s must not pass
    for a good flight's."""
    proc = run_cli("run", "paper", "--controller", "ftsmc", "--set", "altitude.k_z2=1e3",
                   "--out", tmp_path)
    check_domain_exit(proc, tmp_path, ["g + r"])
    metrics = json.loads((tmp_path / "metrics.json").read_text(encoding="utf-8"))
    assert metrics["status"] == "domain_exit" and metrics["partial"] is True
    assert 0.0 < metrics["flown_s"] < 0.1
    assert metrics["x"]["settling_time_2pct"] is None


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


# --------------------------------------------------------------------------- issue 7: hardening
# One test (or one parametrised family) per class of the issue, through the CLI as a user meets
# it: the exit status, the one line naming the cause, no traceback, and nothing partial left.

def check_refused(proc, *words, out=None):
    """Exit 2, one line `quadsmc: error: ...` (no doubled prefix) holding every word, and (when
    `out` is given) nothing written there."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    line = one_line(proc.stderr)
    assert line.startswith("quadsmc: error: "), line
    assert line.count("error:") == 1 and "quadsmc: error: quadsmc" not in line, line
    for word in words:
        assert word in line, (word, line)
    if out is not None:
        assert not os.path.exists(out), sorted(os.listdir(out))
    return line


def run_in(cwd, *args, **kwargs):
    return run_cli(*args, cwd=cwd, **kwargs)


# class 1: scenario files that are not UTF-8 TOML ---------------------------------------------

def _write_binary(path):
    path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00")


def _write_utf16(path):
    path.write_text('base = "paper"\n[sim]\nduration = 1.0\n', encoding="utf-16")  # with BOM


def _write_utf16le(path):
    path.write_bytes('base = "paper"\n'.encode("utf-16-le"))  # no byte-order mark


def _write_latin1(path):
    path.write_bytes('base = "paper"\nname = "caf\xe9"\n'.encode("latin-1"))


def _write_huge(path):
    path.write_text("# padding\n" * 200_000, encoding="utf-8")  # 2 MB of valid TOML comments


NOT_UTF8_TOML = [
    ("binary", _write_binary, "binary"),
    ("utf16", _write_utf16, "UTF-16"),
    ("utf16-no-bom", _write_utf16le, "UTF-16"),
    ("latin1", _write_latin1, "not UTF-8"),
    ("directory", lambda p: p.mkdir(), "directory"),
    ("fifo", lambda p: os.mkfifo(p), "FIFO"),
    ("huge", _write_huge, "bytes"),
]


@pytest.mark.parametrize("kind,make,cause", NOT_UTF8_TOML, ids=[c[0] for c in NOT_UTF8_TOML])
@pytest.mark.parametrize("how", ["direct", "as-base"])
def test_scenario_file_that_is_not_utf8_toml(tmp_path, kind, make, cause, how):
    bad = tmp_path / f"{kind}.toml"
    make(bad)
    target = bad
    if how == "as-base":  # the same file reached through inheritance
        target = write_toml(tmp_path / "child.toml", f'base = "{bad}"\n[plant]\nm = 1.0\n')
    out = tmp_path / "out"
    proc = run_cli("run", target, "--controller", "ftsmc", "--out", out, timeout=60)
    check_refused(proc, str(bad), cause, out=out)


def test_scenario_file_that_cannot_be_read(tmp_path):
    """Unreadable: /proc/self/mem fails to read even for root; a chmod 000 file too when the
    tests do not run as root."""
    out = tmp_path / "out"
    if os.path.exists("/proc/self/mem"):
        proc = run_cli("run", "/proc/self/mem", "--controller", "ftsmc", "--out", out)
        check_refused(proc, "/proc/self/mem", "cannot be read", out=out)
    if hasattr(os, "geteuid") and os.geteuid() != 0:
        locked = write_toml(tmp_path / "locked.toml", 'base = "paper"\n')
        locked.chmod(0)
        proc = run_cli("run", locked, "--controller", "ftsmc", "--out", out)
        check_refused(proc, str(locked), "Permission denied", out=out)


def test_output_folder_named_like_a_preset_does_not_hide_it(tmp_path):
    (tmp_path / "paper").mkdir()  # e.g. left by `quadsmc reproduce --out paper`
    proc = run_in(tmp_path, "show", "paper")
    assert proc.returncode == 0, proc.stderr
    assert tomllib.loads(proc.stdout)["name"] == "paper"


# class 2: an empty scenario file, or one without keys ------------------------------------------

@pytest.mark.parametrize("text,cause", [("", "is empty"),
                                        ("\n# only a comment\n\n", "sets no value"),
                                        ("[plant]\n[ftsmc]\n", "sets no value")],
                         ids=["empty", "comments", "empty-tables"])
def test_scenario_file_without_values_is_refused(tmp_path, text, cause):
    path = write_toml(tmp_path / "my.toml", text)
    out = tmp_path / "out"
    proc = run_cli("run", path, "--controller", "ftsmc", "--out", out)
    check_refused(proc, str(path), cause, out=out)


def test_the_issues_empty_file_from_a_failed_show(tmp_path):
    """`quadsmc show paper-dryed > my.toml` fails and leaves my.toml empty; running it must not
    fly the defaults."""
    proc = subprocess.run(f"'{sys.executable}' -m quadsmc.cli show paper-dryed > my.toml",
                          shell=True, cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 2 and (tmp_path / "my.toml").read_text() == ""
    proc = run_in(tmp_path, "run", "my.toml", "--controller", "ftsmc", "--out", "out")
    check_refused(proc, "my.toml", "empty", out=tmp_path / "out")


def test_partial_file_inherits_the_defaults(tmp_path):
    """What the docs promise: the keys a file does not set are Table 1's (the defaults)."""
    path = write_toml(tmp_path / "lean.toml", "[ftsmc]\nk_1y = 3.0\n")
    shown = tomllib.loads(run_cli("show", path).stdout)
    paper = tomllib.loads(run_cli("show", "paper").stdout)
    assert shown["ftsmc"].pop("k_1y") == 3.0 and paper["ftsmc"].pop("k_1y") == 2.5
    assert shown["name"] == "lean"
    for key in ("name", "description"):
        shown.pop(key), paper.pop(key)
    assert shown == paper


# class 4: memory known before allocating; decimation --------------------------------------------

def _address_space_limit(gib):
    def apply():
        import resource
        _, hard = resource.getrlimit(resource.RLIMIT_AS)
        limit = gib << 30
        if hard != resource.RLIM_INFINITY:
            limit = min(limit, hard)
        resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    return apply


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS and /proc")
@pytest.mark.parametrize("args,words", [
    # the issue's example: 1e5 s at 1 kHz, 100000001 records x 52 x 8 bytes = 38.7 GiB
    (["run", "paper", "--controller", "ftsmc", "--set", "sim.duration=1e5"],
     ["100000001 records", "38.7 GiB of memory", "--record-every", "--record-hz"]),
    (["wind", "--runs", "800", "--duration", "600"], ["800 run(s) of 60001 samples", "memory",
                                                     "fewer --runs"]),
], ids=["run", "wind"])
def test_request_that_would_not_fit_in_memory_is_refused(tmp_path, args, words):
    """Refused before anything is allocated or written, with the remedy. Under an 8 GiB
    address-space limit, so that the test does not depend on this machine's memory."""
    out = tmp_path / "out"
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, "-m", "quadsmc.cli", *args, "--out", str(out)],
                          capture_output=True, text=True, timeout=60, env=env,
                          preexec_fn=_address_space_limit(8))
    check_refused(proc, "available", *words, out=out)


@pytest.mark.parametrize("flags", [["--record-every", "10"], ["--record-hz", "100"]],
                         ids=["every", "hz"])
def test_run_decimates_the_series_not_the_metrics(tmp_path, flags):
    full, thin = tmp_path / "full", tmp_path / "thin"
    base = ["run", "paper", "--controller", "ntsmc", "--set", "sim.duration=2"]
    assert run_cli(*base, "--out", full).returncode == 0
    proc = run_cli(*base, *flags, "--out", thin)
    assert proc.returncode == 0, proc.stderr
    header, data = read_csv(thin / "timeseries.csv")
    _, every = read_csv(full / "timeseries.csv")
    assert data.shape == (201, len(header))
    np.testing.assert_array_equal(data, every[::10])
    # the metrics are computed at every step, whatever is recorded
    assert (thin / "metrics.json").read_bytes() == (full / "metrics.json").read_bytes()


@pytest.mark.parametrize("flags,words", [
    (["--record-hz", "300"], ["--record-hz 300", "250 Hz", "333.333333333 Hz"]),
    (["--record-hz", "2000"], ["--record-hz 2000", "plant rate 1000 Hz"]),
    (["--record-hz", "0"], ["--record-hz 0"]),
    (["--record-every", "0"], ["--record-every 0", ">= 1"]),
    (["--record-every", "5", "--record-hz", "10"], ["not allowed with"]),
], ids=["hz-not-whole", "hz-too-high", "hz-zero", "every-zero", "both"])
def test_bad_decimation_is_refused(tmp_path, flags, words):
    out = tmp_path / "out"
    proc = run_cli("run", "paper", "--controller", "ftsmc", *flags, "--out", out)
    check_refused(proc, *words, out=out)


# class 9: what the loop would round is refused ------------------------------------------------

@pytest.mark.parametrize("sets,words", [
    (["sim.control_rate_hz=10", "sim.duration=1.05"],
     ["sim.duration = 1.05", "control periods", "1 s or 1.1 s"]),
    (["sim.duration=30.0004"], ["sim.duration = 30.0004", "30 s or 30.001 s"]),
    (["wind.turbulence.update_hz=300"],
     ["wind.turbulence.update_hz = 300.0", "plant steps", "250 Hz or 333.333333333 Hz"]),
    (["wind.turbulence.update_hz=150", "sim.substeps=2"],
     ["wind.turbulence.update_hz = 150.0", "plant rate 2000 Hz",
      "142.857142857 Hz or 153.846153846 Hz"]),
], ids=["duration", "duration-1kHz", "turbulence", "turbulence-substeps"])
def test_values_the_loop_would_round_are_refused(tmp_path, sets, words):
    out = tmp_path / "out"
    args = [a for s in sets for a in ("--set", s)]
    proc = run_cli("run", "paper-dryden", "--controller", "ftsmc", *args, "--out", out)
    check_refused(proc, *words, out=out)


def test_whole_periods_fly_exactly_what_was_asked(tmp_path):
    proc = run_cli("run", "paper", "--controller", "ftsmc", "--set", "sim.control_rate_hz=10",
                   "--set", "sim.duration=0.3", "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr
    _, data = read_csv(tmp_path / "timeseries.csv")
    np.testing.assert_allclose(data[:, 0], [0.0, 0.1, 0.2, 0.3], atol=1e-12)
    assert json.loads((tmp_path / "metrics.json").read_text())["flown_s"] == pytest.approx(0.3)


def test_wind_duration_not_a_whole_number_of_steps(tmp_path):
    out = tmp_path / "wind"
    proc = run_cli("wind", "--duration", "1.05", "--dt", "0.1", "--out", out)
    check_refused(proc, "--duration = 1.05", "--dt = 0.1", "1 s or 1.1 s", out=out)


# class 10: settling at the very end ---------------------------------------------------------

def test_settling_just_before_the_end_is_not_held(tmp_path):
    """x enters the 2 % band at 11.355 s: in an 11.5 s flight that is 0.145 s before the end;
    the standard settling time is kept, and settled_2pct says it was not held for 1 s."""
    proc = run_cli("run", "paper", "--controller", "ftsmc", "--set", "sim.duration=11.5",
                   "--out", tmp_path)
    assert proc.returncode == 0, proc.stderr
    m = json.loads((tmp_path / "metrics.json").read_text(encoding="utf-8"))
    check_metrics_structure(m, "ftsmc", "paper")
    assert m["x"]["settling_time_2pct"] == pytest.approx(11.355)
    assert m["x"]["settled_2pct"] is False
    assert m["x"]["settling_time_5pct"] == pytest.approx(9.488)
    assert m["x"]["settled_5pct"] is True
    from quadsmc.report import settling_text
    assert settling_text(m, "x", "2pct") == "not held"
    assert settling_text(m, "x", "5pct") == "9.49"


# class 12: terminal conventions -------------------------------------------------------------

@pytest.mark.parametrize("args", [["scenarios"], ["show", "paper"], ["--help"]],
                         ids=["scenarios", "show", "help"])
def test_closed_pipe_ends_quietly(args):
    """`quadsmc scenarios | head -1`: the reader has gone before anything is written (the read
    end closed up front, so that the test does not race the pipe buffer)."""
    read, write = os.pipe()
    os.close(read)
    try:
        proc = subprocess.run([sys.executable, "-m", "quadsmc.cli", *args], stdout=write,
                              stderr=subprocess.PIPE, text=True, timeout=60)
    finally:
        os.close(write)
    # 128 + SIGPIPE, as the shell reports a tool killed by it (argparse's own --help: 0)
    assert proc.returncode == (0 if args == ["--help"] else 141), proc.stderr
    assert proc.stderr == ""


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("args", [["scenarios"], ["show", "paper"]], ids=["scenarios", "show"])
def test_full_standard_output_is_one_line(args):
    with open("/dev/full", "w") as full:
        proc = subprocess.run([sys.executable, "-m", "quadsmc.cli", *args], stdout=full,
                              stderr=subprocess.PIPE, text=True, timeout=60)
    check_refused(proc, "standard output: No space left on device")


def test_closed_standard_output_is_refused():
    proc = subprocess.run([sys.executable, "-m", "quadsmc.cli", "show", "paper"],
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          timeout=60, close_fds=True, preexec_fn=lambda: os.close(1))
    check_refused(proc, "standard output is closed")


def test_closed_pipe_through_head():
    proc = subprocess.run(f"set -o pipefail; '{sys.executable}' -m quadsmc.cli scenarios | head -1",
                          shell=True, executable="/bin/bash", capture_output=True, text=True)
    assert proc.stdout.startswith(quadsmc.preset_names()[0] + " ")
    assert proc.stderr == ""
    assert proc.returncode in (0, 141)


def test_empty_out_is_refused(tmp_path):
    for command in (["run", "paper", "--controller", "ftsmc"], ["reproduce"], ["wind"]):
        proc = run_in(tmp_path, *command, "--out", "")
        check_refused(proc, "--out", "must name a directory", "empty")
    assert list(tmp_path.iterdir()) == []


def test_out_that_is_a_file_is_refused(tmp_path):
    target = tmp_path / "taken"
    target.write_text("mine\n")
    proc = run_cli("run", "paper", "--controller", "ftsmc", "--out", target)
    check_refused(proc, "--out", str(target), "not a directory")
    assert target.read_text() == "mine\n"


def _read_only_dir(tmp_path):
    """A directory this process cannot write in: chmod 555 for a normal user, /sys for root
    (root ignores permission bits)."""
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        if not os.path.isdir("/sys"):
            pytest.skip("root without /sys: no read-only directory to try")
        return "/sys"
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    return str(ro)


@pytest.mark.parametrize("command", [["run", "paper", "--controller", "ftsmc"], ["reproduce"],
                                     ["wind", "--duration", "10"]],
                         ids=["run", "reproduce", "wind"])
def test_read_only_out_names_the_users_path(tmp_path, command):
    ro = _read_only_dir(tmp_path)
    proc = run_cli(*command, "--out", ro)
    line = check_refused(proc, f"--out '{ro}'", "cannot write there")
    assert "tmp" not in line.replace(str(tmp_path), "") and ".quadsmc" not in line


def test_unwritable_result_file_names_it_not_the_temporary(tmp_path):
    """A result path taken by a directory: the error names DIR/metrics.json, no temporary file
    is left, and the files already written are whole."""
    (tmp_path / "metrics.json").mkdir()
    proc = run_cli("run", "paper", "--controller", "ftsmc", "--set", "sim.duration=1",
                   "--out", tmp_path)
    line = check_refused(proc, str(tmp_path / "metrics.json"))
    assert ".metrics.json." not in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["metrics.json", "timeseries.csv"]
    _, data = read_csv(tmp_path / "timeseries.csv")
    assert data.shape[0] == 1001


@pytest.mark.parametrize("how", ["toml", "set"])
def test_table_given_a_value(tmp_path, how):
    if how == "toml":
        args = (write_toml(tmp_path / "p.toml", "plant = 5\n"),)
    else:
        args = ("paper", "--set", "plant=5")
    proc = run_cli("run", *args, "--controller", "ftsmc", "--out", tmp_path / "out")
    line = check_refused(proc, "plant = 5: must be a table", out=tmp_path / "out")
    assert "plant." not in line


@pytest.mark.parametrize("args,words", [
    (["run", "paper", "--out", "x"], ["the following arguments are required: --controller",
                                      "quadsmc run --help"]),
    (["run", "paper", "--controller", "ftsmc", "--out", "x", "--bogus"],
     ["unrecognized arguments: --bogus"]),
    (["bench", "--threads", "many"], ["argument --threads", "'many'"]),
    ([], ["required: command"]),
], ids=["missing", "unknown-flag", "bad-type", "no-command"])
def test_argparse_errors_have_one_prefix(tmp_path, args, words):
    proc = run_in(tmp_path, *args)
    check_refused(proc, *words, out=tmp_path / "x")


# class 13: --version, help, progress --------------------------------------------------------

def test_version():
    proc = run_cli("--version")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == f"quadsmc {quadsmc.__version__}"


def _subparsers():
    from quadsmc.cli import build_parser
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return parser, action.choices


# The Monte Carlo sub-parser is being reworked beside this one (issue 7, Monte Carlo part); its
# help gets the same epilog (cli._epilog) there. Remove it from here when it has.
HELP_PENDING = set()


def _examples(help_text):
    lines = help_text.split("examples:\n", 1)[1].split("\n\n", 1)[0].splitlines()
    return [line.strip() for line in lines if line.strip()]


def test_every_subcommand_documents_options_examples_and_exit_codes():
    parser, subs = _subparsers()
    for name, sub in subs.items():
        if name in HELP_PENDING:
            continue
        for action in sub._actions:
            assert action.help and action.help.strip(), (name, action.option_strings or
                                                         action.dest)
        text = sub.format_help()
        assert 2 <= len(_examples(text)) <= 3, (name, text)
        assert "exit status:" in text and "0    success" in text and "2    bad input" in text
        for example in _examples(text):
            assert example.startswith("quadsmc " + name), (name, example)
    assert "quadsmc reproduce --out out" in parser.format_help()


# examples that take long (the study, batches of thousands) are parsed rather than run
PARSE_ONLY = {"reproduce", "bench"}


def _help_examples():
    _, subs = _subparsers()
    return [(name, ex) for name, sub in subs.items() if name not in HELP_PENDING
            for ex in _examples(sub.format_help())]


@pytest.mark.parametrize("name,example", _help_examples(), ids=lambda v: str(v)[:60])
def test_help_example_works_when_pasted_into_a_shell(tmp_path, name, example):
    import shlex
    from quadsmc.cli import build_parser
    if name in PARSE_ONLY:
        words = shlex.split(example)
        for stop in ("|", ">", "2>", "&&", ";"):
            if stop in words:
                words = words[:words.index(stop)]
        assert words[0] == "quadsmc"
        build_parser().parse_args(words[1:])
        return
    script = (f'quadsmc() {{ "{sys.executable}" -m quadsmc.cli "$@"; }}\n'
              f"set -e -o pipefail\n{example}\n")
    proc = subprocess.run(["bash", "-c", script], cwd=tmp_path, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, (example, proc.stderr)
    assert "Traceback" not in proc.stderr


def test_bench_says_what_it_measures_on_stderr():
    proc = run_cli("bench", "--sizes", "4", "--threads", "1", "--json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["batches"][0]["runs"] == 4   # stdout stays clean JSON
    lines = proc.stderr.splitlines()
    assert any("measuring one paper run" in line for line in lines), proc.stderr
    assert any("measuring one crazyflie-circle run" in line for line in lines), proc.stderr
    assert any("measuring each controller" in line for line in lines), proc.stderr
    assert any("measuring a batch of 4 paper runs (ftsmc) on 1 thread" in line for line in lines)
    result = json.loads(proc.stdout)
    from quadsmc.controllers import CONTROLLER_NAMES
    assert [c["controller"] for c in result["controllers"]] == list(CONTROLLER_NAMES)
    assert all(c["ns_per_step"] > 0 for c in result["controllers"])
    assert lines.index(next(l for l in lines if "measuring a batch" in l)) > 0


def test_reproduce_shows_progress_per_case(reproduced):
    proc, _ = reproduced
    lines = proc.stderr.splitlines()
    total = len(CASES) + 2   # the cases, the reading studies, the vehicle study
    for name in CASES:
        assert any(re.search(rf"reproduce: \[\d/{total}\] {name} \(", line)
                   for line in lines), name
    assert [int(m.group(1)) for m in map(re.compile(rf"\[(\d)/{total}\]").search, lines)
            if m] == list(range(1, total + 1))


# class 14: no C compiler --------------------------------------------------------------------

def test_build_without_a_c_compiler_says_so_in_one_line(tmp_path):
    build = os.path.join(os.path.dirname(quadsmc.__file__), "_build.py")
    if not os.path.exists(build):
        pytest.skip("installed without the build script")
    empty = tmp_path / "bin"
    empty.mkdir()
    for cc in ("/nonexistent/bin/cc", None):
        env = {"PATH": str(empty), "HOME": str(tmp_path)}
        if cc:
            env["CC"] = cc
        proc = subprocess.run([sys.executable, build], cwd=tmp_path, env=env,
                              capture_output=True, text=True, timeout=60)
        assert proc.returncode == 1, proc.stderr
        line = one_line(proc.stderr)
        assert line.startswith("quadsmc: error: building quadsmc needs a C compiler")
        assert "apt-get install gcc" in line and "xcode-select --install" in line
        assert "Build Tools" in line
        if cc:
            assert repr(cc) in line
        assert not list(tmp_path.glob("*.so")) and not list(tmp_path.glob("*.c"))


# interruption ---------------------------------------------------------------------------------

def test_ctrl_c_during_reproduce_stops_cleanly(tmp_path):
    import signal
    import time
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "quadsmc.cli", "reproduce", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not out.exists() and time.monotonic() < deadline:  # started: its folder is there
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    if proc.returncode == 0:
        pytest.skip("the study finished before the interrupt")
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr
    last = stderr.splitlines()[-1]
    assert last.startswith("quadsmc: interrupted") and "again" in last
    leftovers = [p for p in out.rglob(".*")]
    assert leftovers == [], leftovers
