"""Monte Carlo: the same files at any thread count, on a Dask cluster and after an interruption;
each run equal to the single run with the same values and seed; bad --vary input rejected."""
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

import quadsmc
from quadsmc.montecarlo import run_montecarlo
from quadsmc.montecarlo.engine import chunk_path, metric_names

VARY = ["plant.m=uniform(0.9,1.1)", "wind.turbulence.w20=normal(7.7,1)",
        "ftsmc.k_1y=choice(2.0,2.5,3.0)"]
OUTPUTS = ("runs.csv", "summary.json")


def _short(name="paper-dryden", **over):
    """A 6 s version of a preset, so that batches stay quick."""
    return quadsmc.load_scenario(name, {"sim.duration": 6.0, **over})


def _files(out):
    return {f: (out / f).read_bytes() for f in OUTPUTS}


def _mc(out, workers=2, runs=12, **kw):
    return run_montecarlo(_short(), runs=runs, seed=7, out_dir=str(out), varies=VARY,
                          workers=workers, chunk_size=kw.pop("chunk_size", 4), **kw)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("mc-ref")
    _mc(out, workers=1)
    return out


def test_outputs_exist_and_have_the_contract_shape(reference):
    rows = list(csv.DictReader(open(reference / "runs.csv")))
    assert len(rows) == 12 * 2
    header = list(rows[0])
    assert header[:3] == ["run", "seed", "controller"]
    assert header[3:6] == ["plant.m", "wind.turbulence.w20", "ftsmc.k_1y"]
    assert header[8:] == metric_names()
    assert "y.settling_time_2pct" in header and "controls.u.effort" in header
    summary = json.loads((reference / "summary.json").read_text())
    for controller in ("ftsmc", "ntsmc"):
        entry = summary[controller]
        assert entry["runs"] == 12 and entry["domain_exits"] == 0
        stats = entry["metrics"]["x.rmse"]
        assert set(stats) == {"n", "missing", "mean", "std", "p5", "p50", "p95", "worst"}
        values = np.array([float(r["x.rmse"]) for r in rows if r["controller"] == controller])
        assert stats["mean"] == pytest.approx(values.mean(), rel=1e-12)
        assert stats["p95"] == pytest.approx(np.percentile(values, 95), rel=1e-12)
    for png in ("envelope.png", "distributions.png"):
        assert (reference / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("workers", [2, 3])
def test_thread_count_does_not_change_the_files(reference, tmp_path, workers):
    _mc(tmp_path, workers=workers)
    assert _files(tmp_path) == _files(reference)


def test_chunking_does_not_change_the_files(reference, tmp_path):
    _mc(tmp_path, workers=2, chunk_size=5)
    ref = (reference / "runs.csv").read_text()
    assert (tmp_path / "runs.csv").read_text() == ref


def test_each_run_equals_the_single_run_with_its_values_and_seed(reference):
    rows = list(csv.DictReader(open(reference / "runs.csv")))
    base = _short()
    for row in rows[::5]:
        overrides = {"plant.m": float(row["plant.m"]),
                     "wind.turbulence.w20": float(row["wind.turbulence.w20"]),
                     "ftsmc.k_1y": float(row["ftsmc.k_1y"]), "sim.seed": int(row["seed"])}
        single = quadsmc.simulate(quadsmc.load_scenario(base, overrides), row["controller"])
        flat = {}
        for name in metric_names():
            node = single.metrics
            for part in name.split("."):
                node = node[part]
            flat[name] = "" if node is None else repr(float(node))
        assert {k: row[k] for k in metric_names()} == flat, row["run"]


def test_draws_follow_the_distributions(tmp_path):
    run_montecarlo(_short("paper-nominal", **{"sim.duration": 0.5}), runs=400, seed=1,
                   out_dir=str(tmp_path), controllers=["ftsmc"],
                   varies=["plant.m=uniform(0.8,1.2)", "initial.x=normal(1,0.1)",
                           "yaw.law=choice(corrected,literal)", "altitude.k_z1=2"])
    rows = list(csv.DictReader(open(tmp_path / "runs.csv")))
    m = np.array([float(r["plant.m"]) for r in rows])
    x0 = np.array([float(r["initial.x"]) for r in rows])
    assert m.min() >= 0.8 and m.max() <= 1.2 and abs(m.mean() - 1.0) < 0.02
    assert abs(x0.mean() - 1.0) < 0.02 and abs(x0.std() - 0.1) < 0.015
    laws = [r["yaw.law"] for r in rows]
    assert set(laws) == {"corrected", "literal"} and 150 < laws.count("literal") < 250
    assert {r["altitude.k_z1"] for r in rows} == {"2"}


def test_resumes_after_a_killed_run(reference, tmp_path):
    """Kill the command after its first chunk, run it again: the same files as uninterrupted."""
    out = tmp_path / "mc"
    scenario = tmp_path / "short.toml"
    scenario.write_text(quadsmc.scenario.scenario_to_toml(_short()))
    cmd = [sys.executable, "-m", "quadsmc.cli", "montecarlo", str(scenario), "--runs", "12",
           "--seed", "7", "--workers", "1", "--out", str(out)] + \
        [a for v in VARY for a in ("--vary", v)]
    # chunk size: the command's default for 12 runs is 2 runs a chunk (6 chunks)
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline and not os.path.exists(chunk_path(str(out), 0)):
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = sorted(os.listdir(out / "chunks"))
    assert "chunk-00000.npz" in done and len([d for d in done if d.endswith(".npz")]) < 6
    assert not (out / "runs.csv").exists()
    assert not [d for d in done if d.startswith(".")], "a half-written chunk was left behind"
    rerun = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert "resuming" in rerun.stdout
    fresh = tmp_path / "fresh"
    subprocess.run([a if a != str(out) else str(fresh) for a in cmd], check=True,
                   capture_output=True, timeout=300)
    for f in OUTPUTS + ("envelope.png", "distributions.png"):
        assert (out / f).read_bytes() == (fresh / f).read_bytes(), f


def test_dask_local_cluster_gives_the_local_files(reference, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        _mc(tmp_path, scheduler=cluster.scheduler_address)
    assert _files(tmp_path) == _files(reference)


def test_a_different_run_in_the_same_directory_is_refused(reference, tmp_path):
    _mc(tmp_path, runs=8)
    proc = subprocess.run([sys.executable, "-m", "quadsmc.cli", "montecarlo", "paper",
                           "--runs", "9", "--seed", "7", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "different Monte Carlo run" in proc.stderr and len(proc.stderr.splitlines()) == 1


@pytest.mark.parametrize("vary,named", [
    ("plant.mass=uniform(1,2)", "plant.mass"),
    ("plants.m=uniform(1,2)", "plants.m"),
    ("plant.m=uniform(2,1)", "uniform"),
    ("plant.m=normal(1,-1)", "normal"),
    ("plant.m=normal(1)", "normal"),
    ("plant.m=gamma(1,2)", "distribution"),
    ("plant.m=uniform(a,b)", "uniform"),
    ("plant.m", "KEY=DIST"),
    ("plant.m=normal(0,1)", "plant.m"),
    ("sim.seed=uniform(1,2)", "sim.seed"),
    ("ftsmc.pitch_law=choice(corrected,bogus)", "ftsmc.pitch_law"),
    ("plant=uniform(1,2)", "plant"),
])
def test_bad_vary_exits_2_naming_it(tmp_path, vary, named):
    proc = subprocess.run([sys.executable, "-m", "quadsmc.cli", "montecarlo", "paper",
                           "--runs", "50", "--seed", "1", "--vary", vary, "--out",
                           str(tmp_path / "mc")], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr
    assert named in lines[0]
    assert not (tmp_path / "mc" / "runs.csv").exists()


def test_domain_exits_are_counted(tmp_path):
    data = run_montecarlo(_short("paper", **{"sim.duration": 20.0}), runs=6, seed=2,
                          out_dir=str(tmp_path), controllers=["ftsmc"],
                          varies=["ftsmc.x_sign=choice(model,printed)"])
    rows = list(csv.DictReader(open(tmp_path / "runs.csv")))
    printed = [r for r in rows if r["ftsmc.x_sign"] == "printed"]
    assert printed and all("pi/2" in r["status"] and float(r["fail_time"]) > 1 for r in printed)
    assert data["ftsmc"]["domain_exits"] == len(printed)
    assert data["ftsmc"]["metrics"]["x.rmse"]["n"] == 6 - len(printed)
