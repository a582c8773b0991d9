"""Monte Carlo: the same files at any thread count, on a Dask cluster and after an interruption;
each run equal to the single run with the same values and seed; bad --vary input rejected; and
every failure (Ctrl-C, a second run on --out, damaged files, a bad scheduler, memory, a full disk)
ends in exit 2 or 130 with one line, nothing half-written or mixed."""
from __future__ import annotations

import csv
import errno
import io
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

import quadsmc
from quadsmc import cli
from quadsmc.montecarlo import load_trajectories, parse_varies, plots as mc_plots, run_montecarlo
from quadsmc.montecarlo.engine import compute_chunk, make_spec, metric_names, plan, run_seeds
from quadsmc.montecarlo.store import LOCK_NAME, chunk_path
from quadsmc.progress import Progress
from quadsmc.scenario import ScenarioError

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
    assert header[8:-1] == metric_names() and header[-1] == "t_end"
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
    # a SIGKILL can land inside a chunk's write: its temporary file (never a chunk's name) may
    # stay until the rerun, which removes it under the lock
    rerun = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert "resuming" in rerun.stdout
    left = [d for d in os.listdir(out / "chunks") if d.startswith(".")]
    assert not left, f"temporary files left after the rerun: {left}"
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


# --- hardening: every failure ends in exit 2 (or 130) and one line, nothing half-written ---

SHORT_ARGS = ["paper-dryden", "--set", "sim.duration=6", "--runs", "12", "--seed", "7"] + \
    [a for v in VARY for a in ("--vary", v)]


def _main(capsys, *args):
    """quadsmc ARGS in this process: (exit status, stdout, stderr)."""
    code = cli.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def _same_results(out, reference):
    """runs.csv byte for byte, summary.json but for the chunking it names."""
    assert (out / "runs.csv").read_bytes() == (reference / "runs.csv").read_bytes()
    mine, theirs = (json.loads((d / "summary.json").read_text()) for d in (out, reference))
    for data in (mine, theirs):
        del data["meta"]["chunk_size"], data["meta"]["chunks"]
    assert mine == theirs


def _one_error_line(err, *named):
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("quadsmc: error: "), err
    assert "Traceback" not in err
    for text in named:
        assert text in lines[0], (text, lines[0])
    return lines[0]


def _no_temporaries(out):
    left = [os.path.join(d, f) for d, _, files in os.walk(out) for f in files
            if f.startswith(".") and f != LOCK_NAME]
    assert not left, f"half-written files left: {left}"


def test_sigint_stops_within_a_second_and_the_rerun_resumes(tmp_path):
    out = tmp_path / "mc"
    args = [a if a != "sim.duration=6" else "sim.duration=30" for a in SHORT_ARGS]
    cmd = [sys.executable, "-m", "quadsmc.cli", "montecarlo"] + args + \
        ["--workers", "1", "--chunk-size", "1", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline and not os.path.exists(chunk_path(str(out), 0)):
        time.sleep(0.005)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert time.monotonic() - sent < 2.0
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert "run the same command again to resume" in err and str(out / "chunks") in err
    done = [f for f in os.listdir(out / "chunks") if f.endswith(".npz")]
    assert "chunk-00000.npz" in done and len(done) < 12
    assert not (out / "runs.csv").exists()
    _no_temporaries(out)
    rerun = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert rerun.returncode == 0, rerun.stderr
    assert f"resuming: {len(done)} of 12 chunks already done" in rerun.stdout
    # the results of an uninterrupted run (with 4 runs a chunk: chunking changes nothing)
    reference = tmp_path / "reference"
    run_montecarlo(_short(**{"sim.duration": 30.0}), runs=12, seed=7, out_dir=str(reference),
                   varies=VARY, chunk_size=4)
    _same_results(out, reference)


def test_two_runs_on_one_out_at_once(tmp_path):
    out = tmp_path / "mc"

    def command(seed):
        return [sys.executable, "-m", "quadsmc.cli", "montecarlo", "paper-dryden", "--set",
                "sim.duration=15", "--runs", "160", "--seed", str(seed), "--workers", "1",
                "--chunk-size", "4", "--controller", "ftsmc", "--out", str(out)]
    first = subprocess.Popen(command(7), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env={**os.environ, "QUADSMC_PROGRESS_INTERVAL": "0.2"})
    deadline = time.time() + 60
    while time.time() < deadline and not (out / "chunks" / "manifest.json").exists():
        time.sleep(0.002)
    first.send_signal(signal.SIGSTOP)   # it holds the lock (the manifest is written under it)
    try:
        second = subprocess.run(command(8), capture_output=True, text=True, timeout=60)
    finally:
        first.send_signal(signal.SIGCONT)
    _, first_err = first.communicate(timeout=120)
    assert first.returncode == 0, first_err
    # not a terminal: a progress line every interval, then the closing line
    assert re.search(r"^quadsmc montecarlo: \d+/160 runs \(\d+ %\), [\d.]+ runs/s, about "
                     r"\d+ s left$", first_err, re.M), first_err
    assert re.search(r"^quadsmc montecarlo: 160/160 runs in \d+ s$", first_err, re.M)
    assert second.returncode == 2
    _one_error_line(second.stderr, f"--out {out}", "in use", f"pid {first.pid}", "--seed 7")
    rows = list(csv.DictReader(open(out / "runs.csv")))
    summary = json.loads((out / "summary.json").read_text())
    assert summary["meta"]["seed"] == 7 and summary["ftsmc"]["runs"] == 160
    assert [int(r["seed"]) for r in rows] == run_seeds(7, range(160))
    _no_temporaries(out)


def test_a_crashed_holder_does_not_keep_the_lock(tmp_path, capsys):
    out = tmp_path / "mc"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", (
        "import fcntl, os, sys, time\n"
        f"fd = os.open({str(out / LOCK_NAME)!r}, os.O_RDWR | os.O_CREAT)\n"
        "fcntl.flock(fd, fcntl.LOCK_EX)\n"
        "os.write(fd, b'pid %d: a holder' % os.getpid())\n"
        "print('locked', flush=True)\n"
        "time.sleep(60)\n")], stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "locked"
    args = ["montecarlo", "paper", "--set", "sim.duration=1", "--runs", "2", "--seed", "1",
            "--out", out]
    code, _, err = _main(capsys, *args)
    assert code == 2
    _one_error_line(err, str(out), f"pid {holder.pid}")
    holder.kill()   # a crash: the kernel releases its flock
    holder.wait()
    code, _, err = _main(capsys, *args)
    assert code == 0, err


def test_damaged_chunks_are_detected_and_recomputed(reference, tmp_path, capsys):
    out = tmp_path / "mc"
    shutil.copytree(reference, out)
    for f in OUTPUTS:
        (out / f).unlink()
    truncated = out / "chunks" / "chunk-00000.npz"
    truncated.write_bytes(truncated.read_bytes()[:1000])
    (out / "chunks" / "chunk-00001.npz").write_bytes(b"garbage")
    flipped = out / "chunks" / "chunk-00002.npz"
    data = bytearray(flipped.read_bytes())
    data[len(data) // 2] ^= 0xFF
    flipped.write_bytes(bytes(data))
    code, stdout, err = _main(capsys, "montecarlo", *SHORT_ARGS, "--chunk-size", "4",
                              "--out", out)
    assert code == 0, err
    notes = [line for line in stdout.splitlines() if "recomputing" in line]
    assert len(notes) == 1 and "recomputing 3 damaged chunks" in notes[0]
    for name in ("chunk-00000", "chunk-00001", "chunk-00002"):
        assert name in notes[0]
    assert _files(out) == _files(reference)


@pytest.mark.parametrize("garbage", [b"{\"fingerprint\": ", b"\xff\xfe\x00", b"[1, 2]"])
def test_a_garbage_manifest_is_rewritten(reference, tmp_path, capsys, garbage):
    out = tmp_path / "mc"
    shutil.copytree(reference, out)
    (out / "chunks" / "manifest.json").write_bytes(garbage)
    code, stdout, err = _main(capsys, "montecarlo", *SHORT_ARGS, "--chunk-size", "4",
                              "--out", out)
    assert code == 0, err
    assert "manifest.json was damaged and is rewritten" in stdout
    assert "resuming: 3 of 3 chunks already done" in stdout   # its chunks are whole: kept
    assert _files(out) == _files(reference)


def test_a_garbage_manifest_over_another_runs_chunks_is_refused(reference, tmp_path, capsys):
    out = tmp_path / "mc"
    shutil.copytree(reference, out)
    (out / "chunks" / "manifest.json").write_text("not json")
    before = {p: p.read_bytes() for p in (out / "chunks").iterdir()}
    code, _, err = _main(capsys, "montecarlo", *SHORT_ARGS[:-6], "--chunk-size", "4",
                         "--out", out)   # no --vary: another run
    assert code == 2
    _one_error_line(err, "different Monte Carlo run", "damaged")
    assert {p: p.read_bytes() for p in (out / "chunks").iterdir()} == before


def _closed_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("address,named", [
    ("notaurl", "'notaurl'"), ("tcp://127.0.0.1", "tcp://HOST:PORT"),
    ("tcp://127.0.0.1:99999", "99999"), ("http://127.0.0.1:8786", "http"),
    ("tcp://bad host:8786", "bad host"), ("", "--scheduler"),
    ("closed", "cannot connect"),
])
def test_scheduler_address_checked_before_anything_is_written(tmp_path, capsys, address,
                                                              named):
    if address == "closed":
        address = f"tcp://127.0.0.1:{_closed_port()}"
    out = tmp_path / "mc"
    out.mkdir()
    code, _, err = _main(capsys, "montecarlo", "paper", "--runs", "4", "--seed", "1",
                         "--scheduler", address, "--out", out)
    assert code == 2
    _one_error_line(err, "--scheduler", named)
    assert os.listdir(out) == []
    if named == "cannot connect":   # nothing was left: a different request on --out runs
        code, _, err = _main(capsys, "montecarlo", "paper", "--set", "sim.duration=1",
                             "--runs", "3", "--seed", "2", "--out", out)
        assert code == 0, err


def test_missing_dask_names_the_install_that_works(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)   # import fails
    code, _, err = _main(capsys, "montecarlo", "paper", "--runs", "4", "--seed", "1",
                         "--scheduler", "tcp://127.0.0.1:8786", "--out", tmp_path / "mc")
    assert code == 2
    _one_error_line(err, 'pip install ".[dask]"', 'pip install "dask[distributed]"')
    assert not (tmp_path / "mc").exists()


def test_varied_length_and_rate_are_supported(tmp_path, capsys, figures):
    """--vary on sim.duration, sim.control_rate_hz and sim.substeps: every run is the single run
    with its values; the envelope samples each run on one grid over the span all runs share."""
    out = tmp_path / "mc"
    # paper (no turbulence): a plant rate of 1003 Hz has no whole number of steps per turbulence
    # period, which paper-dryden's 100 Hz turbulence would refuse
    code, _, err = _main(capsys, "montecarlo", "paper", "--runs", "12", "--seed", "3",
                         "--controller", "ftsmc", "--vary", "sim.duration=choice(2,3)",
                         "--vary", "sim.control_rate_hz=choice(500,1000,1003)",
                         "--vary", "sim.substeps=choice(1,2)", "--out", out)
    assert code == 0, err
    rows = list(csv.DictReader(open(out / "runs.csv")))
    base = quadsmc.load_scenario("paper")
    for row in rows:
        values = {"sim.duration": float(row["sim.duration"]),
                  "sim.control_rate_hz": float(row["sim.control_rate_hz"]),
                  "sim.substeps": int(row["sim.substeps"]), "sim.seed": int(row["seed"])}
        single = quadsmc.simulate(quadsmc.load_scenario(base, values), "ftsmc", 0)
        assert float(row["x.iae"]) == single.metrics["x"]["iae"]
        assert float(row["t_end"]) == pytest.approx(values["sim.duration"], abs=1e-9)
    assert {r["sim.duration"] for r in rows} == {"2", "3"}
    # the envelope of each run: its own records on the 5 Hz grid, or interpolated between them
    spec = make_spec(base, 12, 3, ["ftsmc"], parse_varies(
        ["sim.duration=choice(2,3)", "sim.control_rate_hz=choice(500,1000,1003)",
         "sim.substeps=choice(1,2)"]), None, 12)
    layout = plan(spec, spec.base())
    assert layout.varied_length and layout.varied_spacing
    chunk = compute_chunk(spec, 0, 1, layout).arrays
    for i, row in enumerate(rows):
        sc = quadsmc.load_scenario(base, {"sim.duration": float(row["sim.duration"]),
                                          "sim.control_rate_hz": float(
                                              row["sim.control_rate_hz"]),
                                          "sim.substeps": int(row["sim.substeps"]),
                                          "sim.seed": int(row["seed"])})
        plant_hz = sc.sim.control_rate_hz * sc.sim.substeps
        every = int(round(plant_hz / 5))
        single = quadsmc.simulate(sc, "ftsmc", every)
        grid = np.arange(layout.envelope_samples) * layout.envelope_dt
        grid = grid[grid <= single.t[-1] + 1e-9]
        expected = np.interp(grid, single.t, single.column("x"))
        got = chunk["envelope_ftsmc"][i, :grid.size, 0]
        np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-6)
        assert np.isnan(chunk["envelope_ftsmc"][i, grid.size:, 0]).all()
    # drawn over the span every run covers: up to the shortest run's last sample on the grid
    common = np.isfinite(chunk["envelope_ftsmc"][:, :, 0]).sum(axis=1).min()
    envelope = figures["envelope.png"]
    assert envelope.axes[0].get_xlim()[1] == pytest.approx((common - 1) * layout.envelope_dt)
    assert 1.6 <= envelope.axes[0].get_xlim()[1] <= 2.0
    assert "drawn over the span all runs share" in envelope._suptitle.get_text()
    assert "(runs last 2-3 s)" in envelope._suptitle.get_text()


@pytest.fixture
def figures(monkeypatch):
    """The figure objects run_montecarlo draws, by file name, as they are before saving."""
    captured = {}

    def save(fig, path):
        captured[os.path.basename(path)] = fig
        with open(path, "wb") as f:
            f.write(b"\x89PNG\r\n\x1a\n")
    monkeypatch.setattr(mc_plots, "_save", save)
    yield captured
    for fig in captured.values():
        mc_plots.plt.close(fig)


def test_figures_say_how_many_runs_left_the_domain(tmp_path, figures):
    data = run_montecarlo(quadsmc.load_scenario("paper", {"sim.duration": 2.0}), runs=20,
                          seed=5, out_dir=str(tmp_path), varies=["altitude.k_z2=choice(1,1e3)"])
    exits = {c: data[c]["domain_exits"] for c in ("ftsmc", "ntsmc")}
    assert 0 < exits["ftsmc"] < 20 and 0 < exits["ntsmc"] < 20
    for name in ("envelope.png", "distributions.png"):
        title = figures[name]._suptitle.get_text()
        for c, label in (("ftsmc", "FTSMC"), ("ntsmc", "NTSMC")):
            assert f"{label}: {exits[c]} of 20 runs left the model's domain, left out" in title
    envelope = figures["envelope.png"]
    legend = [t.get_text() for t in envelope.axes[0].get_legend().get_texts()]
    assert f"FTSMC median (n={20 - exits['ftsmc']})" in legend
    # the band is drawn from the runs that stayed only: its median is theirs
    rows = [r for r in csv.DictReader(open(tmp_path / "runs.csv")) if r["controller"] == "ftsmc"]
    assert sum(r["status"] != "ok" for r in rows) == exits["ftsmc"]
    boxes = figures["distributions.png"].axes[2]   # x RMSE
    ticks = [t.get_text() for t in boxes.get_xticklabels()]
    assert ticks == [f"FTSMC\nn={20 - exits['ftsmc']}", f"NTSMC\nn={20 - exits['ntsmc']}"]
    ok = [float(r["x.rmse"]) for r in rows if r["status"] == "ok"]
    median_line = boxes.lines[4]   # whiskers 2, caps 2, then the median of the first box
    assert median_line.get_ydata()[0] == pytest.approx(np.median(ok), rel=1e-12)


def test_figures_when_every_run_left_the_domain(tmp_path, figures):
    data = run_montecarlo(quadsmc.load_scenario("paper", {"sim.duration": 1.0,
                                                          "altitude.k_z2": 1e3}),
                          runs=6, seed=5, out_dir=str(tmp_path))
    assert data["ftsmc"]["domain_exits"] == 6 and data["ftsmc"]["included_runs"] == 0
    assert data["ftsmc"]["metrics"]["x.rmse"]["n"] == 0
    envelope = figures["envelope.png"]
    for ax in envelope.axes:
        texts = " ".join(t.get_text() for t in ax.texts)
        assert "FTSMC: all 6 runs left the model's domain; nothing to draw" in texts
        assert "NTSMC: all 6 runs" in texts
        assert not ax.collections   # no bands
    assert "all 6 runs left the model's domain" in envelope._suptitle.get_text()
    for ax in figures["distributions.png"].axes:
        assert [t.get_text() for t in ax.texts] == ["no value", "no value"]
        assert [t.get_text() for t in ax.get_xticklabels()] == ["FTSMC\nn=0", "NTSMC\nn=0"]


def test_summary_counts_settling_times_only_when_held(tmp_path):
    """Runs of 8 to 16 s: some settle less than SETTLING_HOLD_S before their end; summary.json
    leaves them out (not_held), runs.csv keeps the raw standard values. (Durations are drawn
    from whole numbers of control periods: the scenario refuses any other.)"""
    from quadsmc.simulate import SETTLING_HOLD_S
    durations = ",".join(f"{8 + 0.25 * k:g}" for k in range(33))
    data = run_montecarlo(quadsmc.load_scenario("paper-nominal"), runs=30, seed=1,
                          out_dir=str(tmp_path), controllers=["ftsmc"],
                          varies=[f"sim.duration=choice({durations})"])
    rows = list(csv.DictReader(open(tmp_path / "runs.csv")))
    checked = 0
    for metric in ("x.settling_time_2pct", "y.settling_time_2pct", "z.settling_time_2pct"):
        raw = [(float(r[metric]), float(r["t_end"])) for r in rows if r[metric]]
        held = [s for s, t in raw if s <= t - SETTLING_HOLD_S]
        stats = data["ftsmc"]["metrics"][metric]
        assert stats["n"] == len(held) and stats["not_held"] == len(raw) - len(held)
        assert stats["missing"] == 30 - len(held)
        assert stats["mean"] == pytest.approx(np.mean(held), rel=1e-12)
        checked += len(raw) > len(held) > 0
    assert checked >= 2   # the case is exercised: held and not held values both present
    assert data["meta"]["settling_hold_s"] == SETTLING_HOLD_S


def test_keep_trajectories_refused_when_a_chunk_would_not_fit(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("QUADSMC_MEMORY_AVAILABLE", "100M")
    code, _, err = _main(capsys, "montecarlo", "paper", "--runs", "400", "--seed", "1",
                         "--keep-trajectories", "1000", "--out", tmp_path / "mc")
    line = _one_error_line(err, "a chunk of 50 runs", "100 MiB", "--chunk-size")
    assert code == 2 and "--keep-trajectories" in line
    assert not (tmp_path / "mc").exists()
    # the size it names fits
    fit = int(line.split("--chunk-size ")[1].split()[0])
    code, _, err = _main(capsys, "montecarlo", "paper", "--set", "sim.duration=0.5",
                         "--runs", "4", "--seed", "1", "--keep-trajectories", "1000",
                         "--chunk-size", fit, "--out", tmp_path / "mc")
    assert code == 0, err


def test_huge_runs_refused_before_any_work(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("QUADSMC_MEMORY_AVAILABLE", "1G")
    start = time.monotonic()
    code, _, err = _main(capsys, "montecarlo", "paper-dryden", "--runs", "10000000", "--seed",
                         "1", "--vary", "plant.m=uniform(0.9,1.1)", "--out", tmp_path / "mc")
    assert code == 2 and time.monotonic() - start < 10
    _one_error_line(err, "--runs 10000000", "merge", "fewer --runs")
    assert not (tmp_path / "mc").exists()


def test_kept_trajectories_are_read_one_chunk_at_a_time(tmp_path, monkeypatch):
    scenario = quadsmc.load_scenario("paper", {"sim.duration": 0.5})
    run_montecarlo(scenario, runs=5, seed=2, out_dir=str(tmp_path), controllers=["ftsmc"],
                   keep_hz=100.0, chunk_size=2)
    trajectories = load_trajectories(str(tmp_path), "ftsmc")
    assert len(trajectories) == 3 and trajectories.runs(2) == range(4, 5)
    last = trajectories[-1]
    assert last.shape == (1, 51, len(quadsmc.core.RECORD_COLUMNS)) and last.dtype == np.float32
    rows = list(csv.DictReader(open(tmp_path / "runs.csv")))
    single = quadsmc.simulate(quadsmc.load_scenario(scenario, {"sim.seed": int(rows[4]["seed"])}),
                              "ftsmc", 10)
    np.testing.assert_allclose(last[0], single.records.astype(np.float32), rtol=0, atol=0)
    monkeypatch.setenv("QUADSMC_MEMORY_AVAILABLE", "10K")   # one chunk would not fit
    with pytest.raises(ScenarioError, match="needs .* of memory"):
        trajectories[0]
    monkeypatch.delenv("QUADSMC_MEMORY_AVAILABLE")
    os.unlink(chunk_path(str(tmp_path), 1))
    with pytest.raises(ScenarioError, match="is missing"):
        trajectories[1]


@pytest.mark.parametrize("args,named", [
    (["--runs", "0"], "--runs"),
    (["--runs", "10000001"], "--runs"),
    (["--runs", "4", "--chunk-size", "-3"], "--chunk-size"),
    (["--runs", "4", "--workers", "0"], "--workers"),
    (["--runs", "4", "--keep-trajectories", "nan"], "--keep-trajectories"),
    (["--runs", "4", "--set", "sim.duration=-1"], "sim.duration"),
    (["--runs", "40", "--vary", "sim.duration=normal(0.5,1)"], "sim.duration"),
    (["--runs", "4", "--vary", "sim.substeps=choice(1,2.5)"], "sim.substeps"),
    (["--runs", "4", "--out", ""], "--out ''"),
])
def test_bad_requests_exit_2_before_anything_is_written(tmp_path, capsys, args, named):
    if "--out" not in args:
        args = args + ["--out", str(tmp_path / "mc")]
    code, _, err = _main(capsys, "montecarlo", "paper", "--seed", "1", *args)
    assert code == 2
    _one_error_line(err, named)
    assert not (tmp_path / "mc").exists()


def test_an_out_that_is_a_file_is_refused(tmp_path, capsys):
    target = tmp_path / "results"
    target.write_text("mine")
    for out in (target, target / "sub"):
        code, _, err = _main(capsys, "montecarlo", "paper", "--runs", "2", "--seed", "1",
                             "--out", out)
        assert code == 2
        _one_error_line(err, "is a file, not a directory")
    assert target.read_text() == "mine"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes in read-only directories")
def test_a_read_only_out_is_refused(tmp_path, capsys):
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o555)
    try:
        code, _, err = _main(capsys, "montecarlo", "paper", "--runs", "2", "--seed", "1",
                             "--out", out)
    finally:
        out.chmod(0o755)
    assert code == 2
    _one_error_line(err, str(out), "permission denied")


def test_disk_full_keeps_the_chunks_done_and_resumes(reference, tmp_path, capsys,
                                                     monkeypatch):
    saves = []
    real_savez = np.savez

    def savez(f, **arrays):
        if len(saves) == 1:
            raise OSError(errno.ENOSPC, "No space left on device")
        saves.append(1)
        real_savez(f, **arrays)
    monkeypatch.setattr(np, "savez", savez)
    out = tmp_path / "mc"
    args = ["montecarlo", *SHORT_ARGS, "--chunk-size", "4", "--workers", "2", "--out", out]
    code, _, err = _main(capsys, *args)
    assert code == 2
    _one_error_line(err, str(out / "chunks" / "chunk-00001.npz"), "No space left on device",
                    "run the same command again to resume")
    assert sorted(f for f in os.listdir(out / "chunks") if f.endswith(".npz")) == \
        ["chunk-00000.npz"]
    assert not (out / "runs.csv").exists()
    _no_temporaries(out)
    monkeypatch.setattr(np, "savez", real_savez)
    code, _, err = _main(capsys, *args)
    assert code == 0, err
    assert _files(out) == _files(reference)


def test_a_figure_that_cannot_be_written_is_one_error_after_the_tables(tmp_path, monkeypatch):
    """The figures are drawn in a thread beside runs.csv and summary.json: a disk full under
    one of them is the one-line error naming it, raised once the tables are whole."""
    def full(fig, path):
        mc_plots.plt.close(fig)
        if "distributions.png" in path:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        with open(path, "wb") as f:
            f.write(b"\x89PNG\r\n\x1a\n")
    monkeypatch.setattr(mc_plots, "_save", full)
    out = tmp_path / "mc"
    with pytest.raises(quadsmc.ScenarioError) as caught:
        run_montecarlo(quadsmc.load_scenario("paper", {"sim.duration": 1.0}), runs=3, seed=2,
                       out_dir=str(out))
    message = str(caught.value)
    assert message.startswith(f"cannot write {out / 'distributions.png'}: ")
    assert os.strerror(errno.ENOSPC) in message and "run the same command again" in message
    with open(out / "runs.csv", encoding="utf-8") as f:
        assert len(list(csv.DictReader(f))) == 6
    assert json.loads((out / "summary.json").read_text())["meta"]["runs"] == 3


def test_an_interrupted_merge_leaves_no_mixed_file(reference, tmp_path, capsys, monkeypatch):
    import quadsmc.montecarlo as mc

    def interrupted(path, data):
        raise KeyboardInterrupt
    monkeypatch.setattr(mc, "write_summary", interrupted)
    out = tmp_path / "mc"
    args = ["montecarlo", *SHORT_ARGS, "--chunk-size", "4", "--out", out]
    code, _, err = _main(capsys, *args)
    assert code == 130
    assert len(err.strip().splitlines()) == 1 and "run the same command again" in err
    assert not (out / "summary.json").exists()
    _no_temporaries(out)
    monkeypatch.undo()
    code, _, err = _main(capsys, *args)
    assert code == 0, err
    assert _files(out) == _files(reference)


def test_progress_lines_when_not_a_terminal():
    now = [0.0]
    stream = io.StringIO()
    progress = Progress(100, "runs", "quadsmc montecarlo", stream=stream, interval=5.0,
                        clock=lambda: now[0])
    for _ in range(10):
        now[0] += 1.0
        progress.advance(5)
    now[0] += 2.0
    progress.advance(50)
    progress.close()
    lines = stream.getvalue().splitlines()
    # at 5 s: 25 runs, 5 runs/s, 75 left: 15 s; at 10 s: 50 runs, 10 s left; then the close
    assert lines == ["quadsmc montecarlo: 25/100 runs (25 %), 5 runs/s, about 15 s left",
                     "quadsmc montecarlo: 50/100 runs (50 %), 5 runs/s, about 10 s left",
                     "quadsmc montecarlo: 100/100 runs in 12 s"]


def test_progress_bar_on_a_terminal_and_silence_for_quick_work():

    class Terminal(io.StringIO):
        def isatty(self):
            return True
    now = [0.0]
    quick = Terminal()
    with Progress(10, stream=quick, clock=lambda: now[0]) as progress:
        progress.advance(10)
    assert quick.getvalue() == ""
    bar = Terminal()
    with Progress(4, "chunks", "mc", stream=bar, clock=lambda: now[0]) as progress:
        for _ in range(4):
            now[0] += 1.0
            progress.advance()
    frames = [f.strip() for f in bar.getvalue().split("\r") if f.strip()]
    assert frames[0].startswith("mc: [") and "1/4 chunks, 1 chunks/s, 3 s left" in frames[0]
    assert "4/4 chunks" in frames[-1] and "#" * 10 in frames[-1]
    assert bar.getvalue().endswith("\n")


def test_a_worker_too_small_for_a_chunk_is_refused(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None, memory_limit="64MiB") as cluster:
        with pytest.raises(ScenarioError,
                           match=r"worker .* memory limit 64 MiB\) cannot hold 2 chunks"):
            run_montecarlo(_short(), runs=400, seed=1, out_dir=str(tmp_path / "mc"),
                           keep_hz=1000.0, scheduler=cluster.scheduler_address)
    assert not (tmp_path / "mc").exists()
