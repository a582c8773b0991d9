"""quadsmc tune: the optimum it finds, determinism, penalised domain exits, disjoint seed sets,
resumption, the files it writes and the requests it refuses."""
from __future__ import annotations

import csv
import json
import math
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from quadsmc.montecarlo import run_montecarlo
from quadsmc.montecarlo.store import locked
from quadsmc.scenario import load_scenario
from quadsmc.tuning import PENALTY, run_tune
from quadsmc.tuning.cost import HOLDOUT, TRAINING, Evaluator, flight_seeds, study_seed
from quadsmc.tuning.search import best

CLI = [sys.executable, "-m", "quadsmc.cli"]


def _circle():
    return load_scenario("crazyflie-circle", {"sim.duration": 3.0})


def _wind():
    return load_scenario("crazyflie-hover-wind", {"sim.duration": 2.0})


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _kd(tmp_path, name="t", scenario=None, **kw):
    """se3 on one gain, kd_position.xy (an interior optimum on the circle)."""
    args = dict(runs=2, seed=3, budget=30, params=["kd_position.xy"],
                bounds=["kd_position.xy=2,40"], workers=1)
    args.update(kw)
    return run_tune(scenario or _circle(), "se3", out_dir=str(tmp_path / name), **args)


def test_finds_the_optimum_of_a_fine_grid_of_the_same_cost(tmp_path):
    data = _kd(tmp_path)
    grid = np.geomspace(2.0, 40.0, 121)
    ev = Evaluator(base=_circle(), controller="se3", runs=2, seed=3, which=TRAINING)
    costs = np.array([ev({"se3.kd_position": (float(k), float(k), 9.0)}).cost for k in grid])
    k_grid, k_tuned = grid[np.argmin(costs)], data["gains"]["kd_position.xy"]
    step = math.log(grid[1] / grid[0])
    assert 2.0 < k_grid < 40.0   # an interior optimum
    assert abs(math.log(k_tuned / k_grid)) <= 2 * step
    assert data["training"]["cost"] <= costs.min() * (1 + 1e-3)
    # the reported cost is the cost of the reported gains
    assert ev({"se3.kd_position": (k_tuned, k_tuned, 9.0)}).cost == data["training"]["cost"]


def test_deterministic_for_a_seed_and_at_any_worker_count(tmp_path):
    _kd(tmp_path, "a", scenario=_wind(), seed=5, budget=12)
    _kd(tmp_path, "b", scenario=_wind(), seed=5, budget=12, workers=2)
    for name in ("history.csv", "best.toml", "holdout.json"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    _kd(tmp_path, "c", scenario=_wind(), seed=6, budget=12)
    assert (tmp_path / "a" / "history.csv").read_bytes() != \
        (tmp_path / "c" / "history.csv").read_bytes()


def test_an_evaluation_is_the_median_of_the_monte_carlo_flights_it_names(tmp_path):
    data = _kd(tmp_path, scenario=_wind(), seed=5, budget=12, runs=3)
    first = _rows(tmp_path / "t" / "history.csv")[0]   # the scenario's own gains (x0)
    assert float(first["kd_position.xy"]) == 4.0
    mc = run_montecarlo(_wind(), runs=3, seed=study_seed(5, TRAINING),
                        out_dir=str(tmp_path / "mc"), controllers=["se3"])
    with open(tmp_path / "mc" / "runs.csv", newline="") as f:
        rms = [float(r["tracking.rms_position"]) for r in csv.DictReader(f)]
    assert float(first["cost"]) == float(np.median(rms))
    assert mc["se3"]["domain_exits"] == 0
    seeds = [int(s) for s in _col(tmp_path / "mc" / "runs.csv", "seed")]
    assert seeds == data["training"]["flight_seeds"]


def _col(path, name):
    return [r[name] for r in _rows(path)]


def test_holdout_seeds_never_overlap_the_training_seeds(tmp_path):
    data = _kd(tmp_path, scenario=_wind(), budget=12, runs=4, holdout_runs=16)
    train, hold = data["training"]["flight_seeds"], data["holdout"]["flight_seeds"]
    assert len(train) == 4 and len(hold) == 16 and not set(train) & set(hold)
    assert train == flight_seeds(3, TRAINING, 4) and hold == flight_seeds(3, HOLDOUT, 16)
    for s in range(200):   # by construction, for any seed: different seed sequences
        assert not set(flight_seeds(s, TRAINING, 64)) & set(flight_seeds(s, HOLDOUT, 64))
        assert study_seed(s, TRAINING) != study_seed(s, HOLDOUT)
    # the hold-out flights are really other flights: other turbulence, other costs
    assert data["holdout"]["scenario_gains"]["cost"] != float(_rows(
        tmp_path / "t" / "history.csv")[0]["cost"])


def _falling():
    """The paper's plant 1 m above its set-point with velocity noise: a stiffer altitude loop
    lowers the z error until g + r reaches 0 (eq. 2), at a gain that differs from seed to seed."""
    return load_scenario("paper", {"sim.duration": 2.0, "initial.z": 5.0, "initial.z_dot": 0.0,
                                   "noise.velocity_std": [0.0, 0.0, 0.5]})


def test_a_gain_set_with_a_domain_exit_is_never_reported_best(tmp_path):
    data = run_tune(_falling(), "ftsmc", runs=6, seed=1, out_dir=str(tmp_path / "t"),
                    budget=40, params=["altitude.k_z2"], bounds=["altitude.k_z2=2,12"],
                    metric="z.rmse", workers=1)
    rows = _rows(tmp_path / "t" / "history.csv")
    crashed = [r for r in rows if int(r["exits"]) > 0]
    kept = [r for r in rows if int(r["exits"]) == 0]
    assert crashed and kept and any(int(r["exits"]) < 6 for r in crashed)   # some seeds only
    assert min(float(r["cost"]) for r in crashed) >= PENALTY > max(float(r["cost"]) for r in kept)
    k = data["gains"]["altitude.k_z2"]
    assert data["training"]["domain_exits"] == 0
    assert k < min(float(r["altitude.k_z2"]) for r in crashed)
    assert float(data["training"]["cost"]) == min(float(r["cost"]) for r in kept)
    check = Evaluator(base=_falling(), controller="ftsmc", runs=6, seed=1, which=TRAINING,
                      metric="z.rmse")({"altitude.k_z2": k})
    assert check.exits == 0 and check.cost == data["training"]["cost"]


def test_best_skips_exits_even_when_their_cost_is_lower():
    from quadsmc.tuning.cost import Evaluation
    rows = [((1,), Evaluation(0.5, 0.5, 0, 0, "ok")), ((2,), Evaluation(0.1, 0.1, 0, 1, "ok")),
            ((3,), Evaluation(0.2, 0.2, 0, 0, "domain exit")),
            ((4,), Evaluation(0.4, 0.4, 0, 0, "ok")), ((5,), Evaluation(0.4, 0.4, 0, 0, "ok"))]
    assert best(rows) == 3
    assert best(rows[1:3]) is None


def test_best_toml_runs_as_is_and_flies_the_tuned_gains(tmp_path):
    data = _kd(tmp_path, runs=1, budget=12)
    out = tmp_path / "flight"
    proc = subprocess.run(CLI + ["run", str(tmp_path / "t" / "best.toml"), "--controller", "se3",
                                 "--set", f"sim.seed={data['training']['flight_seeds'][0]}",
                                 "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["tracking"]["rms_position"] == data["training"]["cost"]
    tuned = load_scenario(str(tmp_path / "t" / "best.toml"))
    assert tuned.se3.kd_position[:2] == (data["gains"]["kd_position.xy"],) * 2


def _cli_tune(out, *extra, budget="30"):
    return CLI + ["tune", "crazyflie-hover-wind", "--controller", "se3", "--set",
                  "sim.duration=2", "--params", "kp_position.xy,kd_position.xy", "--runs", "3",
                  "--seed", "2", "--budget", budget, "--workers", "1", "--out", str(out), *extra]


def test_resume_after_ctrl_c_gives_the_same_result(tmp_path):
    reference = tmp_path / "ref"
    assert subprocess.run(_cli_tune(reference), capture_output=True, timeout=300).returncode == 0
    out = tmp_path / "run"
    proc = subprocess.Popen(_cli_tune(out), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    deadline = time.time() + 120
    while time.time() < deadline:   # interrupt once a few evaluations are saved
        path = out / "history.csv"
        if path.exists() and len(path.read_text().splitlines()) >= 6:
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "run the same command again to resume" in err
    assert not (out / "best.toml").exists()
    saved = len((out / "history.csv").read_text().splitlines()) - 1
    assert 5 <= saved < 30
    # damage the last row: it is dropped and recomputed
    text = (out / "history.csv").read_text()
    (out / "history.csv").write_text(text[:-10])
    done = subprocess.run(_cli_tune(out), capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "resuming" in done.stdout and "damaged row" in done.stdout
    for name in ("history.csv", "best.toml", "holdout.json"):
        assert (out / name).read_bytes() == (reference / name).read_bytes()


def test_a_different_request_on_the_same_dir_is_refused(tmp_path):
    out = tmp_path / "t"
    assert subprocess.run(_cli_tune(out, budget="20"), capture_output=True).returncode == 0
    proc = subprocess.run(_cli_tune(out, budget="24"), capture_output=True, text=True)
    assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1
    assert "different tuning run" in proc.stderr


def test_a_locked_dir_is_refused(tmp_path):
    out = tmp_path / "t"
    out.mkdir()
    with locked(str(out)):
        proc = subprocess.run(_cli_tune(out), capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1
    assert "in use" in proc.stderr and not (out / "history.csv").exists()


def test_dask_local_cluster_gives_the_local_history(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    _kd(tmp_path, "local", scenario=_wind(), budget=12, runs=4)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        _kd(tmp_path, "dask", scenario=_wind(), budget=12, runs=4,
            scheduler=cluster.scheduler_address)
    for name in ("history.csv", "best.toml", "holdout.json"):
        assert (tmp_path / "local" / name).read_bytes() == (tmp_path / "dask" / name).read_bytes()


@pytest.mark.parametrize("extra,named", [
    (["--controller", "lqr"], "--controller"),
    (["--runs", "0"], "--runs"),
    (["--budget", "4"], "--budget"),
    (["--params", "k_x"], "se3.k_x"),
    (["--params", "kp_position.xy", "--bound", "kp_position.xy=5,1"], "below"),
    (["--params", "kp_position.xy", "--bound", "kp_position.xy=-1,5"], "kp_position"),
    (["--params", "kp_attitude", "--bound", "kd_attitude=1,2"], "--bound kd_attitude"),
    (["--params", "kp_position.xy,kp_position.xy"], "twice"),
    (["--metric", "tracking.rms"], "--metric"),
    (["--weight", "-1"], "--weight"),
    (["--workers", "0"], "--workers"),
    (["--scheduler", "nonsense"], "--scheduler"),
    (["--set", "sim.duration=-1"], "sim.duration"),
])
def test_bad_input_exits_2_with_one_line_before_any_work(tmp_path, extra, named):
    out = tmp_path / "t"
    args = CLI + ["tune", "crazyflie-circle", "--controller", "se3", "--out", str(out), *extra]
    proc = subprocess.run(args, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("quadsmc: error:") and named in lines[0]
    assert not out.exists()


def test_out_that_is_a_file_is_refused(tmp_path):
    path = tmp_path / "file"
    path.write_text("x")
    proc = subprocess.run(CLI + ["tune", "crazyflie-circle", "--controller", "se3", "--out",
                                 str(path)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "is a file" in proc.stderr


def test_no_gain_set_in_the_domain_exits_3(tmp_path):
    proc = subprocess.run(CLI + ["tune", "paper", "--controller", "ftsmc", "--set",
                                 "sim.duration=1", "--set", "initial.z=5", "--params",
                                 "altitude.k_z2", "--bound", "altitude.k_z2=20,40",
                                 "--budget", "10", "--runs", "2", "--out", str(tmp_path / "t")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 3, proc.stderr
    assert "no gain set" in proc.stderr and len(proc.stderr.splitlines()) == 1
    assert (tmp_path / "t" / "history.csv").exists() and not (tmp_path / "t" / "best.toml").exists()


def test_the_search_space_sets_tied_keys_vector_components_and_choices():
    from quadsmc.tuning.space import gains_for, values_of
    sc = load_scenario("crazyflie-circle")
    ftsmc = gains_for(sc, "ftsmc")
    assert [g.name for g in ftsmc] == ["k", "beta", "k_1", "switching", "width",
                                       "acceleration", "observer_bandwidth"]
    by = {g.name: g for g in ftsmc}
    assert by["acceleration"].choices == ("nominal", "measured", "observer")
    assert by["switching"].choices == ("sgn", "sat", "tanh")
    values = [2.0, 3.0, 4.0, "tanh", 0.5, "observer", 20.0]
    tuned = load_scenario(sc, values_of(sc, ftsmc, values))
    assert (tuned.ftsmc.k_x, tuned.ftsmc.k_y, tuned.ftsmc.beta_x, tuned.ftsmc.beta_y) == \
        (2.0, 2.0, 3.0, 3.0)
    assert (tuned.ftsmc.switching_x, tuned.ftsmc.switching_y) == ("tanh", "tanh")
    assert tuned.ftsmc.acceleration == "observer" and tuned.ftsmc.observer_bandwidth == 20.0
    se3 = {g.name: g for g in gains_for(sc, "se3")}
    over = values_of(sc, [se3["kp_position.xy"], se3["kd_position.z"]], [7.0, 11.0])
    assert over == {"se3.kp_position": (7.0, 7.0, 15.0), "se3.kd_position": (4.0, 4.0, 11.0)}
    # relative bounds: a factor of the vehicle's resolved value
    assert se3["kp_attitude"].low == pytest.approx(0.25 * sc.se3.kp_attitude)
    pid = {g.name: g for g in gains_for(sc, "pid")}
    assert pid["time_scale"].high == pytest.approx(2 * sc.pid.time_scale)
    # sta: every point of the box satisfies Levant's condition through the derived k1, k2
    sta = {g.name: g for g in gains_for(sc, "sta")}
    for L in (sta["L_position"].low, sta["L_position"].high):
        k1, k2 = load_scenario(sc, {"sta.L_position": L}).sta.gains("position")
        assert k2 > L and k1 ** 2 >= 4 * L * (k2 + L) / (k2 - L)
