"""The leaderboard of `quadsmc compare`, computed from the runs.csv of each scenario's Monte Carlo
run: a row per controller and scenario, over the runs that stayed in the model's domain (as
summary.json), with bootstrap intervals and paired significance against the best.

Columns (SI units), from the runs.csv columns named:

    rms_position_median        median of tracking.rms_position, m
    rms_position_p95           its 95th percentile (linear interpolation, numpy.percentile), m
    max_position_error_p95     95th percentile of tracking.max_position, m
    rms_yaw_median             median of tracking.rms_yaw, rad
    effort_median              median of controls.u.effort, the integral of (u - m g)^2, N^2 s
    saturated_fraction_median  median of tracking.saturated_fraction (0 on the paper's plant)
    total_variation_per_s_median  median of (TV tau_theta + TV tau_phi + TV tau_psi) / t_end:
                               the commanded angular accelerations' total variation per second,
                               rad/s^2 per s (every controller's torque command is recorded as
                               Euler-angle accelerations, so the figure compares across them)

then, after these: rms_position_ci_low, rms_position_ci_high (the 95 % bootstrap percentile
interval of the median, BOOTSTRAP resamples of the runs, seeded by the study's seed), rank (by
rms_position_median among the controllers with no domain exit, then the others by exits), best,
and wilcoxon_p (the paired Wilcoxon signed-rank test, two-sided, of tracking.rms_position against
the best on the seeds both kept in the domain: same seeds, same turbulence, so the pairs differ
by the controller only; empty for the best itself, and empty where every controller flies the same
flight on every seed, calm air without sensor noise, where the pairs are copies of one pair and
no test applies), and same_flight_every_seed (true there).
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence

import numpy as np
from scipy.stats import wilcoxon

COLUMNS = ("controller", "scenario", "runs", "domain_exits", "rms_position_median",
           "rms_position_p95", "max_position_error_p95", "rms_yaw_median", "effort_median",
           "saturated_fraction_median", "total_variation_per_s_median")
EXTRA = ("rms_position_ci_low", "rms_position_ci_high", "rank", "best", "wilcoxon_p",
         "same_flight_every_seed")
BOOTSTRAP = 2000
SIGNIFICANCE = 0.05
TORQUES = ("controls.tau_theta.total_variation", "controls.tau_phi.total_variation",
           "controls.tau_psi.total_variation")


@dataclass
class Runs:
    """One controller's runs of one scenario, from runs.csv, in run order."""
    run: np.ndarray
    ok: np.ndarray
    columns: Dict[str, np.ndarray]

    def metric(self, name: str) -> np.ndarray:
        return self.columns[name]

    def tv_per_s(self) -> np.ndarray:
        return sum(self.columns[k] for k in TORQUES) / self.columns["t_end"]


NEEDED = ("tracking.rms_position", "tracking.max_position", "tracking.rms_yaw",
          "controls.u.effort", "tracking.saturated_fraction", *TORQUES, "t_end")


def read_runs(path: str) -> Dict[str, Runs]:
    """Per controller, the columns the leaderboard needs (empty cells are NaN)."""
    rows: Dict[str, List[Dict[str, str]]] = {}
    with open(path, newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            rows.setdefault(row["controller"], []).append(row)

    def number(text: str) -> float:
        return float(text) if text else math.nan

    out = {}
    for controller, items in rows.items():
        out[controller] = Runs(
            run=np.array([int(r["run"]) for r in items]),
            ok=np.array([r["status"] == "ok" for r in items]),
            columns={k: np.array([number(r[k]) for r in items]) for k in NEEDED})
    return out


def _median(values: np.ndarray) -> Optional[float]:
    return float(np.median(values)) if values.size else None


def _p95(values: np.ndarray) -> Optional[float]:
    return float(np.percentile(values, 95)) if values.size else None


def bootstrap_median(values: np.ndarray, seed: int, salt: int) -> "tuple[Optional[float], ...]":
    """The 95 % percentile interval of the median over BOOTSTRAP resamples with replacement."""
    if values.size == 0:
        return None, None
    rng = np.random.default_rng([seed, 4, salt])
    picks = rng.integers(0, values.size, size=(BOOTSTRAP, values.size))
    medians = np.median(values[picks], axis=1)
    low, high = np.percentile(medians, [2.5, 97.5])
    return float(low), float(high)


def paired_p(a: np.ndarray, b: np.ndarray) -> Optional[float]:
    """Two-sided Wilcoxon signed-rank p of paired samples; 1 when they do not differ at all."""
    if a.size == 0:
        return None
    if np.all(a == b):
        return 1.0
    return float(wilcoxon(a, b).pvalue)


def deterministic(runs: Dict[str, Runs]) -> bool:
    """Whether every controller flew the same flight on every seed (calm air, no noise)."""
    for r in runs.values():
        values = r.metric("tracking.rms_position")[r.ok]
        if values.size > 1 and np.ptp(values) != 0:
            return False
    return True


def rows_for(scenario: str, runs: Dict[str, Runs], controllers: Sequence[str],
             seed: int) -> List[Dict[str, Any]]:
    """The leaderboard rows of one scenario, in the order of `controllers`."""
    rows = []
    for k, c in enumerate(controllers):
        r = runs[c]
        ok = r.ok
        rms = r.metric("tracking.rms_position")[ok]
        low, high = bootstrap_median(rms, seed, k)
        rows.append({
            "controller": c, "scenario": scenario, "runs": int(ok.size),
            "domain_exits": int((~ok).sum()),
            "rms_position_median": _median(rms), "rms_position_p95": _p95(rms),
            "max_position_error_p95": _p95(r.metric("tracking.max_position")[ok]),
            "rms_yaw_median": _median(r.metric("tracking.rms_yaw")[ok]),
            "effort_median": _median(r.metric("controls.u.effort")[ok]),
            "saturated_fraction_median": _median(r.metric("tracking.saturated_fraction")[ok]),
            "total_variation_per_s_median": _median(r.tv_per_s()[ok]),
            "rms_position_ci_low": low, "rms_position_ci_high": high})
    ranked = sorted(range(len(rows)), key=lambda i: (
        rows[i]["domain_exits"] > 0, rows[i]["domain_exits"],
        math.inf if rows[i]["rms_position_median"] is None else rows[i]["rms_position_median"],
        i))
    for rank, i in enumerate(ranked, start=1):
        rows[i]["rank"] = rank
        rows[i]["best"] = rank == 1
    best = controllers[ranked[0]]
    same = deterministic({c: runs[c] for c in controllers})
    for row in rows:
        c = row["controller"]
        both = runs[c].ok & runs[best].ok
        row["same_flight_every_seed"] = same
        row["wilcoxon_p"] = None if c == best or same else paired_p(
            runs[c].metric("tracking.rms_position")[both],
            runs[best].metric("tracking.rms_position")[both])
    return rows


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def leaderboard_csv(rows: Sequence[Dict[str, Any]]) -> str:
    lines = [",".join(COLUMNS + EXTRA)]
    lines += [",".join(_cell(row[k]) for k in COLUMNS + EXTRA) for row in rows]
    return "\n".join(lines) + "\n"
