"""leaderboard.md and report.md of `quadsmc compare`: the tables with the best per scenario
marked, the intervals and significance, and a plain-language summary."""
from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from ..plots import STYLE
from ..report import _table
from .leaderboard import SIGNIFICANCE, Runs, deterministic, paired_p


def _cm(v: Optional[float]) -> str:
    return "-" if v is None else f"{100 * v:.3g}"


def _g(v: Optional[float], scale: float = 1.0) -> str:
    return "-" if v is None else f"{scale * v:.3g}"


def _p(p: Optional[float], same: bool = False) -> str:
    if same:
        return "no test (same flight)"
    if p is None:
        return "-"
    return f"{p:.2g}" + (" (significant)" if p < SIGNIFICANCE else " (not significant)")


def scenario_table(rows: Sequence[Dict[str, Any]]) -> str:
    header = ["rank", "controller", "domain exits", "RMS position median [cm] (95 % CI)",
              "RMS p95 [cm]", "max error p95 [cm]", "RMS yaw median [mrad]",
              "thrust effort median [N^2 s]", "saturated median", "TV/s median [rad/s^3]",
              "p vs best (Wilcoxon)"]
    body = []
    for row in sorted(rows, key=lambda r: r["rank"]):
        name = STYLE[row["controller"]]["label"]
        ci = (f" ({_cm(row['rms_position_ci_low'])}-{_cm(row['rms_position_ci_high'])})"
              if row["rms_position_ci_low"] is not None else "")
        median = _cm(row["rms_position_median"]) + ci
        if row["best"]:
            name, median = f"**{name}** (best)", f"**{_cm(row['rms_position_median'])}**{ci}"
        body.append([str(row["rank"]), name, f"{row['domain_exits']} of {row['runs']}", median,
                     _cm(row["rms_position_p95"]), _cm(row["max_position_error_p95"]),
                     _g(row["rms_yaw_median"], 1000.0), _g(row["effort_median"]),
                     _g(row["saturated_fraction_median"]),
                     _g(row["total_variation_per_s_median"]),
                     "-" if row["best"] else _p(row["wilcoxon_p"],
                                                row["same_flight_every_seed"])])
    return _table(header, body)


SAME_FLIGHT = ("The seeds do not change this scenario's flights (no turbulence, no sensor noise): "
               "every controller flies the same flight on every seed, so each interval is a "
               "point, and a paired test can only say that the one difference has the same sign "
               "on every seed.")


def _scenario_block(s: str, rows: Sequence[Dict[str, Any]], runs: Dict[str, Dict[str, Runs]]
                    ) -> List[str]:
    note = [SAME_FLIGHT, ""] if deterministic(runs[s]) else []
    return note + [scenario_table([r for r in rows if r["scenario"] == s]), ""]


def leaderboard_md(rows: Sequence[Dict[str, Any]], runs: Dict[str, Dict[str, Runs]],
                   scenarios: Sequence[str], intro: str) -> str:
    parts = ["# Leaderboard", "", intro, ""]
    for s in scenarios:
        parts += [f"## {s}", "", *_scenario_block(s, rows, runs)]
    return "\n".join(parts)


def _sentence(rows: List[Dict[str, Any]], same_flight: bool) -> str:
    ranked = sorted(rows, key=lambda r: r["rank"])
    best = ranked[0]
    name = STYLE[best["controller"]]["label"]
    scenario = best["scenario"]
    if best["domain_exits"]:
        return (f"**{scenario}**: every controller lost runs to domain exits; "
                f"{name} lost the fewest ({best['domain_exits']} of {best['runs']}).")
    text = f"**{scenario}**: {name} wins with a median RMS error of " \
           f"{_cm(best['rms_position_median'])} cm"
    if len(ranked) > 1:
        second = ranked[1]
        other = STYLE[second["controller"]]["label"]
        if second["domain_exits"] and second["rms_position_median"] is None:
            text += f"; {other} lost all its runs"
        else:
            verdict = ("a significant difference" if second["wilcoxon_p"] is not None
                       and second["wilcoxon_p"] < SIGNIFICANCE else
                       "a difference the seeds do not show to be significant")
            if same_flight:
                text += (f", ahead of {other} ({_cm(second['rms_position_median'])} cm; the "
                         "same flight on every seed)")
            else:
                text += (f", ahead of {other} ({_cm(second['rms_position_median'])} cm, paired "
                         f"p = {second['wilcoxon_p']:.2g}: {verdict})")
            e1, e2 = best["effort_median"], second["effort_median"]
            v1, v2 = best["total_variation_per_s_median"], second["total_variation_per_s_median"]
            if e1 and e2 and v1 and v2:
                text += (f"; its thrust effort is {e1 / e2:.2g} times and its torque-command "
                         f"variation {v1 / v2:.2g} times the runner-up's")
    exits = [r for r in ranked if r["domain_exits"]]
    if exits:
        text += "; domain exits: " + ", ".join(
            f"{STYLE[r['controller']]['label']} {r['domain_exits']} of {r['runs']}"
            for r in exits)
    return text + "."


def paper_claim(rows: Sequence[Dict[str, Any]], runs: Dict[str, Dict[str, Runs]],
                scenarios: Sequence[str]) -> List[str]:
    """FTSMC against NTSMC per scenario (the paper's comparison), paired on the seeds."""
    lines = []
    for s in scenarios:
        if not {"ftsmc", "ntsmc"} <= set(runs[s]):
            return []
        f, n = runs[s]["ftsmc"], runs[s]["ntsmc"]
        both = f.ok & n.ok
        a = f.metric("tracking.rms_position")[both]
        b = n.metric("tracking.rms_position")[both]
        if not a.size:
            lines.append(f"- {s}: no seed on which both stayed in the domain.")
            continue
        p = paired_p(a, b)
        better = "FTSMC" if np.median(a - b) < 0 else "NTSMC"
        verdict = ("the same flight on every seed, so no test" if deterministic(runs[s]) else
                   f"p = {p:.2g}, " + ("significant" if p < SIGNIFICANCE else
                                       "not significant"))
        lines.append(f"- {s}: {better} is better on the median paired difference "
                     f"({100 * float(np.median(a - b)):+.3g} cm, FTSMC minus NTSMC, over "
                     f"{a.size} seeds; {verdict}).")
    return lines


def report_md(rows: Sequence[Dict[str, Any]], runs: Dict[str, Dict[str, Runs]],
              scenarios: Sequence[str], controllers: Sequence[str], setup: str) -> str:
    wins: Dict[str, int] = {}
    sentences = []
    for s in scenarios:
        these = [r for r in rows if r["scenario"] == s]
        sentences.append("- " + _sentence(these, deterministic(runs[s])))
        best = min(these, key=lambda r: r["rank"])
        if not best["domain_exits"]:
            wins[best["controller"]] = wins.get(best["controller"], 0) + 1
    tally = ", ".join(f"{STYLE[c]['label']} {wins[c]}" for c in sorted(wins, key=lambda c:
                                                                     -wins[c]))
    parts = ["# quadsmc compare", "", setup, "", "## Summary", "",
             f"Scenarios won (lowest median RMS position error with no domain exit): {tally}.",
             "", *sentences, ""]
    claim = paper_claim(rows, runs, scenarios)
    if claim:
        parts += ["## FTSMC against NTSMC (the paper's claim)", "",
                  "The paper claims the FTSMC tracks better than the NTSMC. Paired on the same "
                  "seeds (Wilcoxon signed-rank, two-sided):", "", *claim, ""]
    parts += ["## Leaderboard", "",
              "Best per scenario in bold. The interval is the 95 % bootstrap interval of the "
              "median over the seeds; p is the paired Wilcoxon signed-rank test of the RMS "
              f"position error against the best (significant below {SIGNIFICANCE}). Runs that "
              "left the model's domain are counted and left out of every metric; a controller "
              "with any exit ranks after every controller without.", ""]
    for s in scenarios:
        parts += [f"### {s}", "", *_scenario_block(s, rows, runs),
                  f"![{s} paths](figures/{s}-paths.png)", "",
                  f"![{s} error](figures/{s}-error.png)", "",
                  f"![{s} metrics](figures/{s}-boxes.png)", ""]
    return "\n".join(parts)
