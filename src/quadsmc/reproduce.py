"""`quadsmc reproduce`: the simulation study of the paper (FTSMC against NTSMC on `paper`), its
Figures 2-5, and the studies of the printed readings and of the NTSMC gains that report.md
discusses."""
from __future__ import annotations

import functools
import multiprocessing
import os
import shutil
import signal
import sys
import time
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from .output import atomic_path, write_json, write_text, write_timeseries
from .plots import FIGURES, save_figures
from .report import render_report
from .scenario import Scenario, load_scenario
from .simulate import Result, simulate

CONTROLLERS = ("ftsmc", "ntsmc")


@dataclass(frozen=True)
class Variant:
    """One reading of the paper, run beside the default."""
    controller: str
    label: str
    overrides: Dict[str, object]


READINGS: Sequence[Variant] = (
    Variant("ftsmc", "FTSMC literal: all four printed choices below together",
            {"ftsmc.variant": "literal"}),
    Variant("ftsmc", "FTSMC reaching law ends in -k4 y, eqs. (26)/(41) as printed",
            {"ftsmc.reaching_linear_term": "position"}),
    Variant("ftsmc", "FTSMC with Gamma where eqs. (17)-(19), (28) print it",
            {"ftsmc.disturbance": "printed"}),
    Variant("ftsmc", "FTSMC pitch law of eq. (42) as printed (cos^2 phi, -e_dot_x)",
            {"ftsmc.pitch_law": "printed"}),
    Variant("ftsmc", "FTSMC designed on the + sign of eq. (5a)", {"ftsmc.x_sign": "printed"}),
    Variant("ftsmc", "FTSMC with exact feed-forward of the known disturbances (option)",
            {"ftsmc.disturbance": "feedforward"}),
    Variant("ftsmc", "yaw law of eq. (4) as printed (+psi_dot)", {"yaw.law": "literal"}),
    Variant("ntsmc", "NTSMC literal Table 1: p = 2, q = 1 and l_g = Gamma(t)",
            {"ntsmc.variant": "literal"}),
    Variant("ntsmc", "NTSMC with p/q = 2/1 only",
            {f"ntsmc.{k}_{l}": v for l in ("x", "y", "phi", "theta")
             for k, v in (("p", 2.0), ("q", 1.0))}),
    Variant("ntsmc", "NTSMC with l_g = Gamma(t) only", {"ntsmc.l_g_mode": "disturbance"}),
    Variant("ntsmc", "NTSMC with p/q = 7/5",
            {f"ntsmc.{k}_{l}": v for l in ("x", "y", "phi", "theta")
             for k, v in (("p", 7.0), ("q", 5.0))}),
    Variant("ntsmc", "NTSMC with the outer switching smoothed (boundary layer 0.05)",
            {"ntsmc.boundary_layer": 0.05}),
    Variant("ntsmc", "NTSMC without the command filter (phi_d derivatives dropped)",
            {"ntsmc.command_filter_omega": 0.0}),
)

NTSMC_BETA_OUTER = (0.25, 0.5, 1.0, 2.0)
NTSMC_BETA_INNER = (5.0, 10.0, 20.0)


def run_readings(scenario: Scenario) -> List[Tuple[Variant, Result]]:
    return [(v, simulate(load_scenario(scenario, v.overrides), v.controller))
            for v in READINGS]


def ntsmc_sensitivity(scenario: Scenario) -> List[Tuple[float, float, Result]]:
    """The NTSMC on the paper scenario over a grid of outer and inner betas (metrics only)."""
    out = []
    for outer in NTSMC_BETA_OUTER:
        for inner in NTSMC_BETA_INNER:
            sc = load_scenario(scenario, {"ntsmc.beta_x": outer, "ntsmc.beta_y": outer,
                                          "ntsmc.beta_theta": inner, "ntsmc.beta_phi": inner})
            out.append((outer, inner, simulate(sc, "ntsmc", record_every=0)))
    return out


@dataclass(frozen=True)
class Case:
    """One scenario of the study. Each case has its own folder DIR/PRESET with the same files:
    ftsmc/timeseries.csv, ntsmc/timeseries.csv, metrics.json and fig2.png ... fig5.png."""
    preset: str
    label: str


CASES: Sequence[Case] = (
    Case("paper", "sinusoidal disturbances of Table 1"),
    Case("paper-dryden", "Table 1 plus light Dryden turbulence"),
    Case("paper-gust", "Table 1 plus a 1-cosine gust"),
    Case("paper-crazyflie", "Table 1 flown by RotorPy's Crazyflie"),
    Case("paper-hummingbird", "Table 1 flown by RotorPy's Hummingbird"),
)
VEHICLE_CASES = ("paper-crazyflie", "paper-hummingbird")   # the report's real-vehicle section

# What the real vehicle adds to the paper's model, taken away one piece at a time: the rotor and
# airframe aerodynamics (rotor drag, lift, parasitic drag), and the motor lag (tau_m = 1 ms is
# all but instant at the 1 kHz controller). Flown metrics only, for the report.
VEHICLE_ABLATIONS: Sequence[Tuple[str, Dict[str, object]]] = (
    ("the vehicle as it is", {}),
    ("aerodynamics off (vehicle.aero = false)", {"vehicle.aero": False}),
    ("motors almost instant (vehicle.tau_m = 0.001)", {"vehicle.tau_m": 0.001}),
    ("both", {"vehicle.aero": False, "vehicle.tau_m": 0.001}),
)
REFERENCE_CONTROLLER = "se3"   # RotorPy's SE3Control with its gains, flown beside the paper's
CONTRACT_CASE = "paper"   # its files are also at the top of DIR, where they always were


def case_files(case: Case) -> List[str]:
    """The files of one case, relative to its folder."""
    return ([f"{c}/timeseries.csv" for c in CONTROLLERS] + ["metrics.json"]
            + [f"{stem}.png" for stem, _, _ in FIGURES.values()])


def run_case(out_dir: str, case: Case, scenario: Scenario) -> Dict[str, Result]:
    """Both controllers on one scenario; their time series, metrics and figures in
    out_dir/PRESET."""
    directory = os.path.join(out_dir, case.preset)
    results = {c: simulate(scenario, c) for c in CONTROLLERS}
    for controller, res in results.items():
        write_timeseries(os.path.join(directory, controller, "timeseries.csv"), res)
    write_json(os.path.join(directory, "metrics.json"),
               {c: r.metrics for c, r in results.items()})
    save_figures(list(results.values()), directory,
                 title_suffix="" if case.preset == CONTRACT_CASE else f" ({case.preset})")
    return results


def _case_task(out_dir: str, case: Case) -> Tuple[Case, Scenario, Dict[str, Result]]:
    sc = load_scenario(case.preset)
    return case, sc, run_case(out_dir, case, sc)


def _study_task() -> Tuple[list, list]:
    paper = load_scenario("paper")
    return run_readings(paper), ntsmc_sensitivity(paper)


def vehicle_study() -> Dict[str, List[Tuple[str, str, Result]]]:
    """Per real-vehicle preset: the paper's controllers under each ablation, and the reference
    controller on the vehicle as it is (recorded at a tenth of the plant rate)."""
    out: Dict[str, List[Tuple[str, str, Result]]] = {}
    for preset in VEHICLE_CASES:
        base = load_scenario(preset)
        rows = [(label, c, simulate(load_scenario(base, overrides), c, record_every=10))
                for label, overrides in VEHICLE_ABLATIONS for c in CONTROLLERS]
        rows.append((VEHICLE_ABLATIONS[0][0], REFERENCE_CONTROLLER,
                     simulate(base, REFERENCE_CONTROLLER, record_every=10)))
        out[preset] = rows
    return out


STUDIES = 2   # the reading studies, the vehicle study


def _task(out_dir: str, index: int):
    """Task `index` of the study: a case (0 .. len(CASES) - 1), then the reading studies, then
    the vehicle study."""
    if index < len(CASES):
        return index, _case_task(out_dir, CASES[index])
    if index == len(CASES):
        return index, _study_task()
    return index, vehicle_study()


def _worker_init() -> None:
    """Ctrl-C is the parent's to handle; a terminated worker unwinds, so that atomic_path
    removes its temporary file."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(EXIT_TERMINATED))


EXIT_TERMINATED = 143


def _pool(workers: int):
    """Worker processes (forked where the platform can, so nothing is imported twice)."""
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else None)
    return context.Pool(workers, initializer=_worker_init)


def _run_tasks(out_dir: str, workers: int, done: Callable[[int, object], None]) -> None:
    """Every task, on `workers` processes where there can be several, else in this one; done(i,
    value) hears each as it finishes. On Ctrl-C the workers are stopped before it propagates."""
    indices = list(range(len(CASES) + STUDIES))
    if workers > 1:
        try:
            pool = _pool(workers)
        except OSError:  # no worker processes here: do it in this one
            pool = None
        if pool is not None:
            try:
                for index, value in pool.imap_unordered(functools.partial(_task, out_dir),
                                                        indices[::-1]):
                    done(index, value)
            except BaseException:
                pool.terminate()
                pool.join()
                raise
            pool.close()
            pool.join()
            return
    for index in indices:
        done(*_task(out_dir, index))


def link_or_copy(source: str, target: str) -> None:
    """`target` becomes the same file as `source` (a hard link, else a copy), atomically."""
    with atomic_path(target) as tmp:
        os.unlink(tmp)
        try:
            os.link(source, tmp)
        except OSError:
            shutil.copyfile(source, tmp)


def reproduce(out_dir: str, log: Optional[Callable[[str], None]] = None,
              workers: Optional[int] = None) -> List[str]:
    """Writes the study into out_dir; returns one message per main run that left the domain.
    The cases and the reading studies are independent and run on `workers` processes (default:
    the cores, at most 4); the files are the same for any number. `log` hears one line per task
    as it finishes."""
    log = log or (lambda message: None)
    workers = workers or min(4, os.cpu_count() or 1)
    os.makedirs(out_dir, exist_ok=True)
    start = time.perf_counter()
    results: Dict[int, object] = {}
    total = len(CASES) + STUDIES

    def done(index: int, value: object) -> None:
        results[index] = value
        elapsed = time.perf_counter() - start
        if index < len(CASES):
            case = CASES[index]
            where = os.path.join(out_dir, case.preset)
            log(f"reproduce: [{len(results)}/{total}] {case.preset} ({case.label}): wrote "
                f"{where}/ ({', '.join(case_files(case)[:3])}, figures) [{elapsed:.1f} s]")
        elif index == len(CASES):
            log(f"reproduce: [{len(results)}/{total}] the printed readings and the NTSMC gain "
                f"grid ({len(READINGS)} + {len(NTSMC_BETA_OUTER) * len(NTSMC_BETA_INNER)} "
                f"flights) [{elapsed:.1f} s]")
        else:
            log(f"reproduce: [{len(results)}/{total}] the paper's laws on the real vehicles, "
                f"piece by piece ({len(VEHICLE_CASES) * (len(VEHICLE_ABLATIONS) * 2 + 1)} "
                f"flights) [{elapsed:.1f} s]")

    _run_tasks(out_dir, workers, done)
    done_cases = [results[i] for i in range(len(CASES))]
    readings, sensitivity = results[len(CASES)]
    vehicles = results[len(CASES) + 1]
    contract = os.path.join(out_dir, CONTRACT_CASE)
    for name in case_files(Case(CONTRACT_CASE, "")):
        link_or_copy(os.path.join(contract, name), os.path.join(out_dir, name))
    cases = {case.preset: (case, sc, res) for case, sc, res in done_cases}
    write_text(os.path.join(out_dir, "report.md"),
               render_report(cases, readings, sensitivity, vehicles))
    log(f"reproduce: wrote {out_dir}/report.md, and the {CONTRACT_CASE} case's files at the top "
        f"of {out_dir} [{time.perf_counter() - start:.1f} s]")
    return [f"{c} on {sc.name}: {r.failure.message()}" for _, sc, res in cases.values()
            for c, r in res.items() if r.failure is not None]
