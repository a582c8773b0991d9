"""`quadsmc reproduce`: the simulation study of the paper (FTSMC against NTSMC on `paper`), its
Figures 2-5, and the studies of the printed readings and of the NTSMC gains that report.md
discusses."""
from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence, Tuple

from .output import write_json, write_text, write_timeseries
from .plots import save_figures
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
    """One scenario of the study: where its files go and whether it gets Figures 2-5."""
    preset: str
    label: str
    directory: str      # "" for the paper case, whose files are at the top (the contract)
    figures: bool


CASES: Sequence[Case] = (
    Case("paper", "sinusoidal disturbances of Table 1", "", True),
    Case("paper-dryden", "Table 1 plus light Dryden turbulence", "paper-dryden", True),
    Case("paper-gust", "Table 1 plus a 1-cosine gust", "paper-gust", False),
)


def run_case(out_dir: str, case: Case, scenario: Scenario) -> Dict[str, Result]:
    """Both controllers on one scenario; their time series, metrics and figures."""
    directory = os.path.join(out_dir, case.directory)
    results = {c: simulate(scenario, c) for c in CONTROLLERS}
    for controller, res in results.items():
        write_timeseries(os.path.join(directory, controller, "timeseries.csv"), res)
    write_json(os.path.join(directory, "metrics.json"),
               {c: r.metrics for c, r in results.items()})
    if case.figures:
        suffix = "" if not case.directory else "-" + case.directory.replace("paper-", "")
        save_figures(list(results.values()), out_dir, suffix=suffix,
                     title_suffix="" if not case.directory else f" ({case.preset})")
    return results


def _case_task(out_dir: str, case: Case) -> Tuple[Case, Scenario, Dict[str, Result]]:
    sc = load_scenario(case.preset)
    return case, sc, run_case(out_dir, case, sc)


def _study_task() -> Tuple[list, list]:
    paper = load_scenario("paper")
    return run_readings(paper), ntsmc_sensitivity(paper)


def _pool(workers: int):
    """Worker processes (forked where the platform can, so nothing is imported twice)."""
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else None)
    return ProcessPoolExecutor(max_workers=workers, mp_context=context)


def reproduce(out_dir: str, log: Optional[Callable[[str], None]] = None,
              workers: Optional[int] = None) -> List[str]:
    """Writes the study into out_dir; returns one message per main run that left the domain.
    The cases and the reading studies are independent and run on `workers` processes (default:
    the cores, at most 4); the files are the same for any number."""
    log = log or (lambda message: None)
    workers = workers or min(4, os.cpu_count() or 1)
    os.makedirs(out_dir, exist_ok=True)
    done = None
    if workers > 1:
        try:
            with _pool(workers) as pool:
                study = pool.submit(_study_task)
                futures = [pool.submit(_case_task, out_dir, case) for case in CASES]
                done = [f.result() for f in futures]
                readings, sensitivity = study.result()
        except (OSError, BrokenProcessPool):  # no worker processes here: do it in this one
            done = None
    if done is None:
        done = [_case_task(out_dir, case) for case in CASES]
        readings, sensitivity = _study_task()
    cases = {case.preset: (case, sc, results) for case, sc, results in done}
    for case, _, _ in done:
        where = os.path.join(out_dir, case.directory) if case.directory else out_dir
        log(f"{case.preset}: wrote {where}/ftsmc/timeseries.csv, {where}/ntsmc/timeseries.csv, "
            f"{where}/metrics.json" + (", figures" if case.figures else ""))
    write_text(os.path.join(out_dir, "report.md"), render_report(cases, readings, sensitivity))
    log(f"wrote {out_dir}/report.md")
    return [f"{c} on {sc.name}: {r.failure.message()}" for _, sc, results in cases.values()
            for c, r in results.items() if r.failure is not None]
