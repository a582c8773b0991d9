"""quadsmc compare: its files and columns, the leaderboard against the runs.csv it summarises,
the same files at any worker count and on Dask, resumption, gains files and refusals."""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from scipy.stats import wilcoxon

from quadsmc.compare import run_compare
from quadsmc.scenario import load_scenario

CLI = [sys.executable, "-m", "quadsmc.cli"]
COLUMNS = ["controller", "scenario", "runs", "domain_exits", "rms_position_median",
           "rms_position_p95", "max_position_error_p95", "rms_yaw_median", "effort_median",
           "saturated_fraction_median", "total_variation_per_s_median"]
CONTROLLERS = ["ftsmc", "se3", "sta"]


def _scenarios(duration=2.0):
    return [load_scenario("crazyflie-hover-wind", {"sim.duration": duration}),
            load_scenario("hummingbird-circle", {"sim.duration": duration})]


def _compare(out, **kw):
    args = dict(runs=6, seed=4, gains="defaults", workers=1)
    args.update(kw)
    return run_compare(CONTROLLERS, _scenarios(), out_dir=str(out), **args)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp") / "ref"
    _compare(out)
    return out


def _read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _outputs(out):
    names = ["leaderboard.csv", "leaderboard.md", "report.md"]
    names += [os.path.join(s, "runs.csv") for s in ("crazyflie-hover-wind", "hummingbird-circle")]
    return {n: (out / n).read_bytes() for n in names}


def test_files_and_columns(reference):
    with open(reference / "leaderboard.csv", newline="") as f:
        header = next(csv.reader(f))
    assert header[:len(COLUMNS)] == COLUMNS
    rows = _read(reference / "leaderboard.csv")
    assert [(r["controller"], r["scenario"]) for r in rows] == [
        (c, s) for s in ("crazyflie-hover-wind", "hummingbird-circle") for c in CONTROLLERS]
    for name in ("leaderboard.md", "report.md"):
        text = (reference / name).read_text()
        assert "(best)" in text and "crazyflie-hover-wind" in text
    assert "## Summary" in (reference / "report.md").read_text()
    for s in ("crazyflie-hover-wind", "hummingbird-circle"):
        for fig in ("paths", "error", "boxes"):
            assert (reference / "figures" / f"{s}-{fig}.png").stat().st_size > 10_000
        assert (reference / s / "runs.csv").exists()
    # exactly one best per scenario
    for s in ("crazyflie-hover-wind", "hummingbird-circle"):
        assert sum(r["best"] == "true" for r in rows if r["scenario"] == s) == 1


def test_leaderboard_values_are_those_of_runs_csv(reference):
    rows = _read(reference / "leaderboard.csv")
    for s in ("crazyflie-hover-wind", "hummingbird-circle"):
        runs = _read(reference / s / "runs.csv")
        per = {c: [r for r in runs if r["controller"] == c] for c in CONTROLLERS}
        board = {r["controller"]: r for r in rows if r["scenario"] == s}
        for c in CONTROLLERS:
            ok = [r for r in per[c] if r["status"] == "ok"]
            col = lambda k: np.array([float(r[k]) for r in ok])  # noqa: E731
            row = board[c]
            assert int(row["runs"]) == 6 and int(row["domain_exits"]) == 6 - len(ok)
            assert float(row["rms_position_median"]) == np.median(col("tracking.rms_position"))
            assert float(row["rms_position_p95"]) == np.percentile(col("tracking.rms_position"),
                                                                   95)
            assert float(row["max_position_error_p95"]) == np.percentile(
                col("tracking.max_position"), 95)
            assert float(row["rms_yaw_median"]) == np.median(col("tracking.rms_yaw"))
            assert float(row["effort_median"]) == np.median(col("controls.u.effort"))
            assert float(row["saturated_fraction_median"]) == np.median(
                col("tracking.saturated_fraction"))
            tv = (col("controls.tau_theta.total_variation") + col("controls.tau_phi."
                  "total_variation") + col("controls.tau_psi.total_variation")) / col("t_end")
            assert float(row["total_variation_per_s_median"]) == pytest.approx(np.median(tv),
                                                                               rel=1e-15)
            low, high = float(row["rms_position_ci_low"]), float(row["rms_position_ci_high"])
            assert low <= float(row["rms_position_median"]) <= high
        best = min(board.values(), key=lambda r: float(r["rms_position_median"]))
        assert best["best"] == "true" and best["wilcoxon_p"] == ""
        a = np.array([float(r["tracking.rms_position"]) for r in per[best["controller"]]])
        same = all(np.ptp([float(r["tracking.rms_position"]) for r in per[c]]) == 0
                   for c in CONTROLLERS)
        assert board[c]["same_flight_every_seed"] == ("true" if same else "false")
        assert same == (s == "hummingbird-circle")   # calm air, no noise: one flight per seed
        for c in CONTROLLERS:
            if same:
                assert board[c]["wilcoxon_p"] == ""
            elif c != best["controller"]:
                b = np.array([float(r["tracking.rms_position"]) for r in per[c]])
                assert float(board[c]["wilcoxon_p"]) == wilcoxon(b, a).pvalue


def test_identical_at_workers_1_and_2(reference, tmp_path):
    _compare(tmp_path / "w2", workers=2)
    assert _outputs(tmp_path / "w2") == _outputs(reference)


def test_identical_on_a_dask_local_cluster(reference, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        _compare(tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert _outputs(tmp_path / "dask") == _outputs(reference)


def _cli(out, *extra, duration="6"):
    return CLI + ["compare", "--controllers", ",".join(CONTROLLERS), "--scenarios",
                  "crazyflie-hover-wind,hummingbird-circle", "--set", f"sim.duration={duration}",
                  "--runs", "16", "--seed", "4", "--gains", "defaults", "--workers", "1",
                  "--out", str(out), *extra]


def test_resumable_after_ctrl_c(tmp_path):
    ref = tmp_path / "ref"
    assert subprocess.run(_cli(ref), capture_output=True, timeout=600).returncode == 0
    out = tmp_path / "run"
    proc = subprocess.Popen(_cli(out), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    chunks = out / "crazyflie-hover-wind" / "chunks"
    deadline = time.time() + 120
    while time.time() < deadline and not (chunks.exists() and any(
            n.startswith("chunk-") for n in os.listdir(chunks))):
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "run the same command again" in err and not (out / "leaderboard.csv").exists()
    done = subprocess.run(_cli(out), capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "resuming" in done.stdout
    for name in ("leaderboard.csv", "leaderboard.md", "report.md"):
        assert (out / name).read_bytes() == (ref / name).read_bytes()


def test_a_different_request_on_the_same_dir_is_refused(reference, tmp_path):
    out = tmp_path / "c"
    _compare(out, runs=4)
    before = (out / "leaderboard.csv").read_bytes()
    proc = subprocess.run(_cli(out, duration="2"), capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1
    assert "different Monte Carlo run" in proc.stderr
    assert (out / "leaderboard.csv").read_bytes() == before


def test_a_gains_directory_is_flown(tmp_path):
    gains = tmp_path / "gains"
    gains.mkdir()
    (gains / "crazyflie.toml").write_text(
        '[tuning]\nvehicle = "crazyflie"\nseed = 9\nruns = 4\nbudget = 10\n'
        '[se3.gains]\n"se3.kp_position" = [9.0, 9.0, 15.0]\n"se3.kd_position" = [5.0, 5.0, 9.0]\n'
        '[sta.gains]\n"sta.lambda_position" = 3.0\n')
    sc = load_scenario("crazyflie-hover-wind", {"sim.duration": 2.0})
    run_compare(["se3", "sta"], [sc], runs=3, seed=4, out_dir=str(tmp_path / "c"),
                gains=str(gains), workers=1)
    runs = _read(tmp_path / "c" / "crazyflie-hover-wind" / "runs.csv")
    first = [r for r in runs if r["controller"] == "se3"][0]
    out = tmp_path / "one"
    proc = subprocess.run(CLI + ["run", "crazyflie-hover-wind", "--controller", "se3",
                                 "--set", "sim.duration=2", "--set", f"sim.seed={first['seed']}",
                                 "--set", "se3.kp_position=[9.0, 9.0, 15.0]",
                                 "--set", "se3.kd_position=[5.0, 5.0, 9.0]",
                                 "--out", str(out)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["tracking"]["rms_position"] == float(first["tracking.rms_position"])
    applied = json.loads((tmp_path / "c" / "compare.json").read_text())["applied"]
    assert applied["crazyflie-hover-wind"]["sta"]["gains"] == {"sta.lambda_position": 3.0}


def test_shipped_tuned_gains_load_for_both_vehicles():
    from quadsmc.compare.gains import apply_gains, load_gains
    for vehicle in ("crazyflie", "hummingbird"):   # one budget for all, and kept to
        _, data = load_gains("tuned", vehicle)
        budget = data["tuning"]["budget"]
        for c in ("ftsmc", "ntsmc", "pid", "se3", "sta"):
            assert 0 < data[c]["evaluations"] <= budget and data[c]["holdout_domain_exits"] == 0
    for name in ("crazyflie-circle", "hummingbird-circle"):
        sc, applied = apply_gains(load_scenario(name), "tuned",
                                  ["ftsmc", "ntsmc", "pid", "se3", "sta"])
        for c, info in applied.items():
            assert info["gains"], c
            for key, value in info["gains"].items():
                table, _, field = key.partition(".")
                got = getattr(getattr(sc, table), field)
                assert got == (tuple(value) if isinstance(value, list) else value)


@pytest.mark.parametrize("extra,named", [
    (["--controllers", "ftsmc,lqr"], "lqr"),
    (["--controllers", "ftsmc,ftsmc"], "twice"),
    (["--scenarios", "no-such-preset"], "no-such-preset"),
    (["--scenarios", "paper", "--gains", "tuned"], "paper plant"),
    (["--gains", "/nonexistent/dir"], "--gains"),
    (["--runs", "0"], "--runs"),
    (["--workers", "0"], "--workers"),
    (["--scheduler", "nonsense"], "--scheduler"),
    (["--scenarios", "crazyflie-circle,crazyflie-circle"], "same name"),
])
def test_bad_input_exits_2_with_one_line_before_any_work(tmp_path, extra, named):
    out = tmp_path / "c"
    args = CLI + ["compare", "--scenarios", "crazyflie-circle", "--runs", "2", "--gains",
                  "defaults", "--out", str(out)]
    for k in range(0, len(extra), 2):   # the later option wins in argparse
        args += extra[k:k + 2]
    proc = subprocess.run(args, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("quadsmc: error:") and named in lines[0]
    assert not out.exists()
