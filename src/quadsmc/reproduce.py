"""`quadsmc reproduce`: the simulation study of the paper (FTSMC against NTSMC on `paper`), its
Figures 2-5, and the studies of the printed readings and of the NTSMC gains that report.md
discusses."""
from __future__ import annotations

import os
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


def write_run(out_dir: str, result: Result) -> None:
    directory = os.path.join(out_dir, result.controller)
    write_timeseries(os.path.join(directory, "timeseries.csv"), result)


def reproduce(out_dir: str, scenario: "str | Scenario" = "paper",
              log: Optional[Callable[[str], None]] = None) -> List[str]:
    """Writes the study into out_dir; returns one message per main run that left the domain."""
    log = log or (lambda message: None)
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    os.makedirs(out_dir, exist_ok=True)
    results = {c: simulate(sc, c) for c in CONTROLLERS}
    for res in results.values():
        write_run(out_dir, res)
    write_json(os.path.join(out_dir, "metrics.json"),
               {c: r.metrics for c, r in results.items()})
    save_figures(list(results.values()), out_dir)
    log(f"wrote {out_dir}/ftsmc/timeseries.csv, {out_dir}/ntsmc/timeseries.csv, "
        f"{out_dir}/metrics.json and {out_dir}/fig2.png ... fig5.png")
    readings = run_readings(sc)
    sensitivity = ntsmc_sensitivity(sc)
    write_text(os.path.join(out_dir, "report.md"), render_report(sc, results, readings,
                                                                 sensitivity))
    log(f"wrote {out_dir}/report.md")
    return [f"{c} on {sc.name}: {r.failure.message()}" for c, r in results.items()
            if r.failure is not None]
