"""Flights in SIMD lanes (issue 10) from Python: the ISA level chosen by QUADSMC_ISA, the batch
core's results the same bits at every level, thread count and group, and equal to single flights;
the count of flights in lanes in summary.json; bench's figures per level (docs/lanes.md)."""
from __future__ import annotations

import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import quadsmc
from quadsmc import cli, core, isa
from quadsmc._core import ffi, lib
from quadsmc.montecarlo.engine import metric_names
from quadsmc.montecarlo.store import chunk_path
from quadsmc.scenario import with_values

AVAILABLE = [level.name for level in isa.available()]
BEST = isa.level(int(lib.qs_isa_best()))
SUMMARY_SIZE = ffi.sizeof("qs_run_summary")


def _cli(args, timeout=120, **env):
    """`python -m quadsmc.cli ARGS` as a subprocess with these environment variables set."""
    return subprocess.run([sys.executable, "-m", "quadsmc.cli", *map(str, args)],
                          capture_output=True, text=True, env={**os.environ, **env},
                          timeout=timeout)


def _level_or_skip(name):
    if name not in AVAILABLE:
        pytest.skip(f"{name} is not available on this processor (it has: "
                    f"{', '.join(AVAILABLE)})")
    return isa.level(isa.NAMES.index(name))


# --- the choice of the level --------------------------------------------------------------------

def test_the_best_level_is_the_processors_and_quadsmc_isa_forces_one(monkeypatch):
    monkeypatch.delenv(isa.ENV, raising=False)
    assert isa.chosen() == BEST
    assert AVAILABLE[0] == "scalar" and AVAILABLE[-1] == BEST.name
    assert [level.width for level in isa.available()] == \
        [[1, 2, 4, 8][isa.NAMES.index(n)] for n in AVAILABLE]
    monkeypatch.setenv(isa.ENV, "")
    assert isa.chosen() == BEST
    for name in AVAILABLE:
        monkeypatch.setenv(isa.ENV, name)
        assert isa.chosen().name == name


def _one_error_line(err, *named):
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("quadsmc: error: "), err
    assert "Traceback" not in err
    for text in named:
        assert text in lines[0], (text, lines[0])


MC_ARGS = ["montecarlo", "paper", "--set", "sim.duration=1", "--runs", "2", "--seed", "1"]
BATCHING = {
    "montecarlo": MC_ARGS,
    "tune": ["tune", "paper", "--controller", "ftsmc", "--runs", "1", "--budget", "14",
             "--set", "sim.duration=1"],
    "compare": ["compare", "--controllers", "ftsmc", "--scenarios", "paper", "--runs", "2",
                "--gains", "defaults", "--set", "sim.duration=1"],
    "bench": ["bench", "--sizes", "2", "--threads", "1"],
}


@pytest.mark.parametrize("command", sorted(BATCHING))
def test_an_unknown_level_is_one_line_and_exit_2(tmp_path, command):
    out = [] if command == "bench" else ["--out", str(tmp_path / "out")]
    proc = _cli([*BATCHING[command], *out], QUADSMC_ISA="bogus")
    assert proc.returncode == 2, proc.stderr
    _one_error_line(proc.stderr, "QUADSMC_ISA='bogus'", "not an ISA level",
                    "this processor has: " + ", ".join(AVAILABLE))
    assert not (tmp_path / "out").exists()   # refused before anything is written


@pytest.mark.parametrize("command", sorted(BATCHING))
def test_an_unavailable_level_names_what_the_processor_has(tmp_path, capsys, monkeypatch,
                                                            command):
    # a processor without AVX-512 (the mask is the only thing replaced)
    monkeypatch.setattr(isa, "processor_mask", lambda: 0b0111)
    monkeypatch.setenv(isa.ENV, "avx512")
    out = [] if command == "bench" else ["--out", str(tmp_path / "out")]
    code = cli.main([*BATCHING[command], *out])
    _, err = capsys.readouterr()
    assert code == 2
    _one_error_line(err, "QUADSMC_ISA=avx512 is not available on this processor; it has: "
                    "scalar, sse2, avx2")
    assert not (tmp_path / "out").exists()
    monkeypatch.delenv(isa.ENV)
    assert isa.chosen().name == "avx2"   # unset: the best the (smaller) processor has


def test_a_level_the_core_refuses_is_the_one_line_error_not_a_bug(tmp_path, capsys,
                                                                   monkeypatch):
    """qs_batch_run_isa's -3 (a level not there where the batch runs, e.g. a Dask worker on
    another processor) reaches the user as the unavailable-level line."""
    missing = isa.Level(len(isa.NAMES), "future", 16)
    monkeypatch.setattr(isa, "chosen", lambda: missing)
    code = cli.main([*MC_ARGS, "--out", str(tmp_path / "out")])
    _, err = capsys.readouterr()
    assert code == 2
    _one_error_line(err, "QUADSMC_ISA=future is not available on this processor; it has: "
                    + ", ".join(AVAILABLE))
    assert "bug" not in err


# --- the C API: batches against single flights, byte for byte ---------------------------------

def _varied(i, base):
    """Flight i: every parameter of the flight its own (plant, initial state, reference,
    disturbances, wind, gains of every controller, noise, seed)."""
    f = 1.0 + 0.037 * i
    return with_values(base, {
        "plant.m": 1.0 * f, "plant.d_xy": 0.3 * f, "plant.d_z": 0.05 * f,
        "plant.cd_area": 0.01 * i, "plant.g": 9.81 + 0.01 * i,
        "initial.x": 1.0 + 0.1 * i, "initial.y": 1.0 - 0.05 * i, "initial.z": 0.1 * f,
        "initial.theta": 0.1 - 0.02 * i, "initial.phi": 0.1 + 0.01 * i, "initial.psi": 0.1 * f,
        "initial.x_dot": 0.1 * f, "initial.y_dot": -0.1 * f, "initial.z_dot": 0.1 + 0.02 * i,
        "initial.theta_dot": 0.01 * i, "initial.phi_dot": -0.01 * i,
        "initial.psi_dot": 0.02 * i,
        "reference.x_d": 6.0 - 0.2 * i, "reference.y_d": 6.0 + 0.1 * i,
        "reference.z_d": 4.0 * f, "reference.psi_d": 0.05 * i,
        "disturbance.x.amplitude": 1.0 * f, "disturbance.x.omega": 40.0 + i,
        "disturbance.x.phase": 0.1 * i, "disturbance.y.amplitude": 0.9 * f,
        "disturbance.z.omega": 30.0 - i, "disturbance.theta.amplitude": 1.1 * f,
        "disturbance.phi.phase": 0.2 * i, "disturbance.psi.amplitude": 0.5 * f,
        "wind.mean_speed": 0.3 * i, "wind.mean_heading": 0.4 * i,
        "wind.turbulence.w20": 7.717 * f,
        "ftsmc.k_1y": 2.5 * f, "ftsmc.k_1x": 2.5 / f, "ftsmc.beta_y": 0.35 * f,
        "ftsmc.alpha_x": 1.5 * f, "ntsmc.beta_x": 1.0 * f, "ntsmc.eta_y": 1.0 / f,
        "ntsmc.beta_theta": 10.0 * f, "altitude.k_z1": 1.0 * f, "yaw.k_psi": 1.0 / f,
        "se3.kp_position": [6.5 + 0.1 * i, 6.5, 15.0 - 0.2 * i], "se3.kd_attitude": 57.0 * f,
        "pid.position_p": [0.95 + 0.01 * i, 0.95, 1.0], "pid.rate_p": [0.15, 0.15 * f, 0.2],
        "sta.lambda_position": 2.0 + 0.05 * i, "sta.L_attitude": 50.0 * f,
        "noise.position_std": [0.001 * i, 0.0, 0.002 * i],
        "sim.seed": 1000 + 17 * i})


def _singles(c_array, n, capacity, every):
    """qs_simulate of each flight: (summaries, records[n, capacity, QS_NRECORD])."""
    summaries = ffi.new("qs_run_summary[]", n)
    records = np.full((n, capacity, lib.QS_NRECORD), np.nan)
    for i in range(n):
        pointer = ffi.cast("qs_record *", ffi.from_buffer(records[i])) if capacity else ffi.NULL
        lib.qs_simulate_ticks(ffi.addressof(c_array[i]), pointer, capacity, every, ffi.NULL, 0,
                              ffi.addressof(summaries[i]))
    return summaries, records


def _batch(c_array, n, level, capacity, every, threads=1):
    """qs_batch_run_isa: (return code, flights in lanes, summaries, records)."""
    summaries = ffi.new("qs_run_summary[]", n)
    records = np.full((n, capacity, lib.QS_NRECORD), np.nan)
    pointer = ffi.cast("qs_record *", ffi.from_buffer(records)) if capacity else ffi.NULL
    in_lanes = ffi.new("size_t *")
    code = lib.qs_batch_run_isa(c_array, n, threads, level.index, pointer, capacity, every,
                                summaries, ffi.NULL, in_lanes)
    return code, int(in_lanes[0]), summaries, records


def _same_bytes(a, b, n):
    return ffi.buffer(a, SUMMARY_SIZE * n)[:] == ffi.buffer(b, SUMMARY_SIZE * n)[:]


def _sizes(width):
    return sorted({1, max(1, width - 1), width, width + 1, 2 * width + 1})


@pytest.mark.parametrize("controller", core.CONTROLLERS)
@pytest.mark.parametrize("name", isa.NAMES)
def test_batches_of_1_w_minus_1_w_plus_1_equal_single_flights(name, controller):
    level = _level_or_skip(name)
    base = quadsmc.load_scenario("paper-dryden", {"sim.duration": 0.6})
    every = 7
    for n in _sizes(max(level.width, BEST.width)):
        scenarios = [_varied(i, base) for i in range(n)]
        c_array = core.to_c_array(scenarios, controller)
        capacity = int(lib.qs_record_count(ffi.addressof(c_array[0].sim), every))
        ref, ref_records = _singles(c_array, n, capacity, every)
        for threads in (1, 2):
            code, in_lanes, got, records = _batch(c_array, n, level, capacity, every, threads)
            assert code == 0 and in_lanes == n, (n, code, in_lanes)
            assert _same_bytes(got, ref, n), (name, n, threads)
            assert records.tobytes() == ref_records.tobytes(), (name, n, threads)
        # metrics only (no record buffer): the summaries of qs_simulate without records
        ref, _ = _singles(c_array, n, 0, 0)
        code, in_lanes, got, _ = _batch(c_array, n, level, 0, 0)
        assert code == 0 and in_lanes == n
        assert _same_bytes(got, ref, n), (name, n, "metrics only")


TURBULENCE_CASES = {
    # the turbulence in lanes (lanes/dryden_lane.h), every flight its own seed, mean wind,
    # intensity, airspeed rule, floor and tolerance; some flights without turbulence
    "in lanes": lambda i: {"wind.turbulence.airspeed_rule": "fixed" if i % 3 == 1 else "relative",
                           "wind.turbulence.airspeed": 2.0 + i,
                           "wind.turbulence.v_min": 0.5 + 0.1 * i,
                           "wind.turbulence.airspeed_tolerance": 0.02 * (i % 4),
                           "wind.turbulence.enabled": i % 5 != 3},
    # a gust in the group: every flight's winds of a step one by one
    "with a gust": lambda i: {"wind.gust.t_start": 0.1 + 0.02 * (i % 8), "wind.gust.duration": 0.2,
                              "wind.gust.amplitude_x": 1.0 + 0.1 * i},
    # flight by flight (qs_wind_step): gust rates, and update rates that differ in the group
    "gust rates": lambda i: {"wind.turbulence.rates": True, "wind.turbulence.span": 0.3 + 0.01 * i},
    "update rates": lambda i: {"wind.turbulence.update_hz": 100.0 if i % 2 else 50.0},
}


@pytest.mark.parametrize("case", sorted(TURBULENCE_CASES))
@pytest.mark.parametrize("name", isa.NAMES)
def test_turbulence_in_lanes_and_flight_by_flight_equals_single_flights(name, case):
    level = _level_or_skip(name)
    base = quadsmc.load_scenario("paper-dryden", {"sim.duration": 0.8})
    n, every = 2 * max(level.width, 2) + 1, 5
    scenarios = [with_values(_varied(i, base), TURBULENCE_CASES[case](i)) for i in range(n)]
    for controller in ("ftsmc", "ntsmc"):
        c_array = core.to_c_array(scenarios, controller)
        capacity = int(lib.qs_record_count(ffi.addressof(c_array[0].sim), every))
        ref, ref_records = _singles(c_array, n, capacity, every)
        code, in_lanes, got, records = _batch(c_array, n, level, capacity, every)
        assert code == 0 and in_lanes == n
        assert _same_bytes(got, ref, n), (name, case, controller)
        assert records.tobytes() == ref_records.tobytes(), (name, case, controller)
        wind = records[:, :, list(core.RECORD_COLUMNS).index("wind_x")]
        assert np.nanstd(wind) > 0   # the turbulence blew


@pytest.mark.parametrize("name", isa.NAMES)
def test_flights_leaving_the_domain_at_different_steps(name):
    """Mixed in one batch: flights that leave at the first step (z_dot so large that g + r
    reaches 0), at different later steps (a spin that tips the NTSMC over), and that do not."""
    level = _level_or_skip(name)
    base = quadsmc.load_scenario("paper-dryden", {"sim.duration": 0.5})
    spins = [0.0, 100.0, 0.0, 10.0, 30.0, 0.0, 60.0, 0.0, 20.0, 45.0, 0.0]
    scenarios = []
    for i, spin in enumerate(spins):
        over = {"initial.theta_dot": spin, "sim.seed": 50 + i}
        if i in (2, 7):
            over["initial.z_dot"] = 1000.0   # out of the domain at the first step
        scenarios.append(with_values(base, over))
    for controller in ("ftsmc", "ntsmc"):
        c_array = core.to_c_array(scenarios, controller)
        n, every = len(scenarios), 3
        capacity = int(lib.qs_record_count(ffi.addressof(c_array[0].sim), every))
        ref, ref_records = _singles(c_array, n, capacity, every)
        code, in_lanes, got, records = _batch(c_array, n, level, capacity, every)
        assert code == 0 and in_lanes == n
        for i in range(n):
            assert (got[i].status, got[i].fail_time, got[i].n_steps, got[i].n_records) == \
                (ref[i].status, ref[i].fail_time, ref[i].n_steps, ref[i].n_records), (i, spins)
        assert _same_bytes(got, ref, n)
        assert records.tobytes() == ref_records.tobytes()
        steps = {int(ref[i].n_steps) for i in range(n)}
        assert 0 in steps and 500 in steps   # the first step, and the whole flight
        if controller == "ntsmc":
            assert len(steps) >= 5, steps   # exits at several different steps
        assert {int(ref[i].status) for i in range(n)} >= {0, lib.QS_DOMAIN_THRUST}


def test_a_batch_mixing_covered_flights_with_the_rest(monkeypatch):
    """Rigid-body flights (not covered by the lane kernels today) and paper flights of two
    lengths in one batch: every flight equals its single run, and the count in lanes is that of
    the paper flights (each level)."""
    paper = quadsmc.load_scenario("paper", {"sim.duration": 0.4})
    longer = quadsmc.load_scenario("paper", {"sim.duration": 0.5})
    rigid = quadsmc.load_scenario("crazyflie-circle", {"sim.duration": 0.4})
    scenarios = []
    for i in range(13):
        base = (paper, rigid, longer, paper)[i % 4]
        scenarios.append(with_values(base, {"sim.seed": i + 3, "initial.x": 0.05 * i}))
    c_array = core.to_c_array(scenarios, "ftsmc")
    n = len(scenarios)
    ref, _ = _singles(c_array, n, 0, 0)
    counts = set()
    for level in isa.available():
        code, in_lanes, got, _ = _batch(c_array, n, level, 0, 0, threads=2)
        assert code == 0 and _same_bytes(got, ref, n), level.name
        counts.add(in_lanes)
    paper_flights = sum(sc.plant.model == "paper" for sc in scenarios)
    assert counts == {paper_flights} or counts == {n}, counts   # the same at every level


# --- Monte Carlo: the same files at every level and thread count, equal to single flights -------

MC_VARY = ["plant.m=uniform(0.8,1.2)", "wind.turbulence.w20=normal(7.7,1)",
           "ftsmc.k_1y=choice(2.0,2.5,3.0)", "ntsmc.beta_x=uniform(0.5,1.5)",
           "initial.theta_dot=choice(0,0,0,30,60)", "initial.z_dot=choice(0.1,0.1,0.1,0.1,1000)",
           "disturbance.x.amplitude=uniform(0.5,1.5)"]
MC = ["montecarlo", "paper-dryden", "--set", "sim.duration=2", "--runs", "13", "--seed", "5",
      "--chunk-size", "6"] + [a for v in MC_VARY for a in ("--vary", v)]
OUTPUTS = ("runs.csv", "summary.json")


def _montecarlo(out, level, workers):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(isa.ENV, level)
        code = cli.main(MC + ["--workers", str(workers), "--out", str(out)])
    assert code == 0
    return {f: (out / f).read_bytes() for f in OUTPUTS}


@pytest.fixture(scope="module")
def mc_reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("lanes-mc-scalar")
    return out, _montecarlo(out, "scalar", 1)


@pytest.mark.parametrize("workers", [1, 2])
@pytest.mark.parametrize("name", isa.NAMES)
def test_montecarlo_files_are_the_same_at_every_level_and_thread_count(mc_reference, tmp_path,
                                                                       name, workers):
    _level_or_skip(name)
    if name == "scalar" and workers == 1:
        pytest.skip("the reference itself")
    files = _montecarlo(tmp_path, name, workers)
    assert files["runs.csv"] == mc_reference[1]["runs.csv"]
    assert files["summary.json"] == mc_reference[1]["summary.json"]


def test_the_reference_request_has_domain_exits_and_counts_every_flight_in_lanes(mc_reference):
    out, files = mc_reference
    data = json.loads(files["summary.json"])
    assert data["meta"]["flights"] == 26 and data["meta"]["flights_in_lanes"] == 26
    for controller in ("ftsmc", "ntsmc"):
        assert data[controller]["runs"] == 13 and data[controller]["flights_in_lanes"] == 13
    assert data["ntsmc"]["domain_exits"] > data["ftsmc"]["domain_exits"] > 0
    assert "scalar" not in files["summary.json"].decode() and \
        "lane_width" not in files["summary.json"].decode()


def test_montecarlo_runs_equal_single_flights(mc_reference, tmp_path, monkeypatch):
    """Each runs.csv row at the best level equals quadsmc.simulate of its scenario and seed."""
    monkeypatch.delenv(isa.ENV, raising=False)
    _montecarlo(tmp_path, BEST.name, 2)
    rows = list(csv.DictReader(open(tmp_path / "runs.csv")))
    base = quadsmc.load_scenario("paper-dryden", {"sim.duration": 2.0})
    keys = [v.split("=")[0] for v in MC_VARY]
    exits = 0
    for row in rows:
        overrides = {k: float(row[k]) for k in keys}
        overrides["sim.seed"] = int(row["seed"])
        single = quadsmc.simulate(quadsmc.load_scenario(base, overrides), row["controller"])
        flat = {}
        for name in metric_names():
            node = single.metrics
            for part in name.split("."):
                node = node[part]
            flat[name] = "" if node is None else repr(float(node))
        assert {k: row[k] for k in metric_names()} == flat, (row["run"], row["controller"])
        if single.metrics["status"] == "ok":
            assert row["status"] == "ok" and row["fail_time"] == ""
        else:
            exits += 1
            assert row["status"] == single.metrics["cause"]
            assert float(row["fail_time"]) == single.metrics["time"]
    assert exits > 0


def test_the_level_is_said_on_stderr_with_the_progress(tmp_path):
    name = AVAILABLE[min(1, len(AVAILABLE) - 1)]
    level = isa.level(isa.NAMES.index(name))
    proc = _cli([*MC_ARGS, "--out", tmp_path / "mc"], QUADSMC_ISA=name,
                QUADSMC_PROGRESS_INTERVAL="0.000001")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stderr.splitlines()
    assert lines[0] == f"quadsmc montecarlo: batches at ISA level {level.describe()} " \
        "(QUADSMC_ISA, docs/lanes.md)", proc.stderr
    assert lines[1].startswith("quadsmc montecarlo: 1/2 runs (50 %)"), proc.stderr
    assert "quadsmc montecarlo: 2/2 runs in 0 s" in lines, proc.stderr
    proc = _cli([*BATCHING["tune"], "--out", tmp_path / "tune"], QUADSMC_ISA=name,
                QUADSMC_PROGRESS_INTERVAL="0.000001")
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.splitlines()[0] == f"quadsmc tune: {isa.progress_header(level)}"


def test_a_rigid_body_study_counts_what_the_core_flies_in_lanes(tmp_path, monkeypatch):
    """crazyflie-circle (the rigid body): the count follows the lane kernels' coverage, read
    from the C core on the same flights (every flight, now that the kernel flies the rigid body)."""
    from quadsmc.montecarlo import run_montecarlo
    from quadsmc.montecarlo.engine import make_spec, run_scenarios, draw_all
    monkeypatch.delenv(isa.ENV, raising=False)
    sc = quadsmc.load_scenario("crazyflie-circle", {"sim.duration": 1.0})
    data = run_montecarlo(sc, runs=3, seed=4, out_dir=str(tmp_path), controllers=["se3"],
                          workers=1)
    spec = make_spec(sc, 3, 4, ["se3"], (), None)
    flights = run_scenarios(spec, sc, draw_all(spec), range(3))
    c_array = core.to_c_array(flights, "se3")
    _, in_lanes = isa.batch_run(c_array, 3, 1, ffi.new("qs_run_summary[]", 3))
    assert data["se3"]["runs"] == 3
    assert data["se3"]["flights_in_lanes"] == in_lanes == data["meta"]["flights_in_lanes"]


def test_a_resumed_run_totals_the_flights_in_lanes(mc_reference, tmp_path, monkeypatch):
    """Chunks carry their own count: removing one and rerunning gives the same files; a chunk
    written without the count (an older file) is recomputed, not trusted."""
    monkeypatch.setenv(isa.ENV, "scalar")
    out = tmp_path / "mc"
    _montecarlo(out, "scalar", 1)
    os.unlink(chunk_path(str(out), 1))
    with np.load(chunk_path(str(out), 0)) as data:   # an older chunk: no in_lanes
        arrays = {k: data[k] for k in data.files if not k.startswith("in_lanes_")}
    with open(chunk_path(str(out), 0), "wb") as f:
        np.savez(f, **arrays)
    files = _montecarlo(out, BEST.name, 2)
    assert files == mc_reference[1]


# --- bench ---------------------------------------------------------------------------------

def test_bench_json_reports_the_level_and_every_level_side_by_side():
    env_level = AVAILABLE[0] if len(AVAILABLE) == 1 else AVAILABLE[-2]
    proc = _cli(["bench", "--sizes", "3", "--threads", "1", "--json"], timeout=300,
                QUADSMC_ISA=env_level)
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    used = isa.level(isa.NAMES.index(env_level))
    assert result["isa"] == used.name and result["lane_width"] == used.width
    # the keys of before are kept
    assert {"machine", "single_run", "recorded", "controllers", "batches"} <= set(result)
    for b in result["batches"]:
        assert {"scenario", "controller", "runs", "threads", "seconds", "vehicle_steps_per_s",
                "vehicle_steps_per_s_per_thread"} <= set(b)
        assert b["isa"] == used.name and b["lane_width"] == used.width
    assert result["batches"][0]["flights_in_lanes"] == 3   # the paper batch
    levels = result["levels"]
    assert [v["isa"] for v in levels] == AVAILABLE
    assert [v["lane_width"] for v in levels] == [level.width for level in isa.available()]
    for v in levels:
        assert v["scenario"] == "paper" and v["threads"] == 1 and v["runs"] == 3
        assert v["vehicle_steps_per_s"] > 0 and v["flights_in_lanes"] == 3
    assert f"ISA level {used.describe()}" in proc.stderr


def test_bench_text_has_a_table_of_the_levels():
    from quadsmc.bench import format_bench
    result = {"machine": {"processor": "p", "cores": 2, "system": "Linux", "machine": "x86_64",
                          "python": "3", "quadsmc": "0"},
              "isa": "avx2", "lane_width": 4, "recorded": [], "controllers": [], "batches": [],
              "levels": [{"isa": n, "lane_width": w, "runs": 10, "scenario": "paper",
                          "controller": "ftsmc", "vehicle_steps_per_s": r * 1e6,
                          "flights_in_lanes": 10}
                         for n, w, r in (("scalar", 1, 5.0), ("sse2", 2, 10.0),
                                         ("avx2", 4, 20.0))]}
    lines = format_bench(result).splitlines()
    table = lines[lines.index(next(l for l in lines if l.startswith("ISA levels"))):]
    assert "batches above at avx2" in table[0]
    assert table[2].split() == ["scalar", "1", "5.00", "1.00", "10"]
    assert table[4].split() == ["avx2", "4", "20.00", "4.00", "10"]


# The forms the lanes keep as branches (one form per group), each on a moving reference with
# several plant steps per control tick: the set-point lanes between ticks, the observer, the
# measured acceleration, the remedies, the printed forms and the NTSMC's command filter and
# literal l_g, every flight with its own gains.
FORMS = [
    ("ftsmc", {"ftsmc.acceleration": "observer", "ftsmc.switching_y": "tanh",
               "ftsmc.switching_x": "sat", "yaw.switching": "tanh"}),
    ("ftsmc", {"ftsmc.acceleration": "measured", "ftsmc.disturbance": "feedforward",
               "ftsmc.reaching_linear_term": "position"}),
    ("ftsmc", {"ftsmc.disturbance": "printed", "ftsmc.pitch_law": "printed",
               "ftsmc.x_sign": "printed", "ftsmc.frame": "yaw", "yaw.law": "literal"}),
    ("ntsmc", {"ntsmc.command_filter_omega": 40.0, "ntsmc.disturbance": "feedforward"}),
    ("ntsmc", {"ntsmc.variant": "literal", "ntsmc.switching_y": "sat"}),
]


@pytest.mark.parametrize("controller,form", FORMS)
def test_every_form_of_the_paper_laws_on_a_path_with_substeps(controller, form):
    base = quadsmc.load_scenario("paper", {
        "sim.duration": 0.8, "sim.substeps": 3, "reference.kind": "circle",
        "reference.center": [0.0, 0.0, 1.0], "reference.freq": [0.3, 0.3, 0.0],
        "reference.radius": [1.0, 1.0, 0.0], **form})
    n = BEST.width + 3
    scenarios = [with_values(base, {"reference.radius": [1.0 + 0.1 * i, 0.8, 0.0],
                                    "altitude.k_z2": 1.0 + 0.05 * i, "sim.seed": 7 + i,
                                    f"{controller}.beta_y": 1.0 + 0.03 * i})
                 for i in range(n)]
    c_array = core.to_c_array(scenarios, controller)
    every = 5
    capacity = int(lib.qs_record_count(ffi.addressof(c_array[0].sim), every))
    ref, ref_records = _singles(c_array, n, capacity, every)
    assert all(ref[i].status == 0 for i in range(n))
    for level in isa.available():
        name = level.name
        for cap, ev in ((capacity, every), (0, 0)):
            code, in_lanes, got, records = _batch(c_array, n, level, cap, ev)
            want, want_records = (ref, ref_records) if cap else _singles(c_array, n, 0, 0)
            assert code == 0 and in_lanes == n
            assert _same_bytes(got, want, n), (name, cap)
            if cap:
                assert records.tobytes() == want_records.tobytes(), name
