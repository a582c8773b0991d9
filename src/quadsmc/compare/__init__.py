"""`quadsmc compare`: every controller on every scenario over the same N seeds, one Monte Carlo
run per scenario (DIR/SCENARIO, resumable and locked as `quadsmc montecarlo`), summarised in
DIR/leaderboard.csv, DIR/leaderboard.md, DIR/report.md and DIR/figures/ (docs/comparison.md).

    from quadsmc.compare import run_compare
    run_compare(["ftsmc", "se3"], ["crazyflie-circle"], runs=20, seed=1, out_dir="cmp")
"""
from __future__ import annotations

import os
from typing import Any, Callable, Dict, List, Optional, Sequence

from .. import isa
from ..montecarlo import Interrupted, run_montecarlo
from ..montecarlo.cluster import parse_scheduler
from ..montecarlo.engine import (check_chunk_memory, check_controllers, check_merge_memory,
                                 make_spec, plan, run_seeds)
from ..montecarlo.store import check_out_dir, locked, merge_chunks, read_manifest, writing
from ..output import write_json, write_text
from ..scenario import Scenario, ScenarioError, load_scenario
from .figures import boxes_figure, error_figure, paths_figure
from .gains import apply_gains, check_source
from .leaderboard import leaderboard_csv, read_runs, rows_for
from .report import leaderboard_md, report_md

__all__ = ["run_compare", "Interrupted"]


def _check_names(controllers: Sequence[str], scenarios: Sequence[Any]) -> None:
    check_controllers(controllers, "--controllers")
    if len(set(controllers)) != len(controllers):
        raise ScenarioError("--controllers: a controller is named twice")
    if not scenarios:
        raise ScenarioError("--scenarios: name at least one scenario")


def run_compare(controllers: Sequence[str], scenarios: Sequence["str | Scenario"], runs: int,
                seed: int, out_dir: str, gains: str = "defaults",
                workers: Optional[int] = None, scheduler: Optional[str] = None,
                log: Optional[Callable[[str], None]] = None) -> List[Dict[str, Any]]:
    """Runs (or resumes) the comparison into out_dir and returns the leaderboard rows. Raises
    ScenarioError for anything refused (before anything is written), Interrupted on Ctrl-C."""
    log = log or (lambda message: None)
    controllers = list(controllers)
    _check_names(controllers, scenarios)
    check_source(gains)
    isa.chosen()   # an unknown or unavailable QUADSMC_ISA is refused before any work
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or not 1 <= workers <= 256):
        raise ScenarioError(f"--workers = {workers!r}: must be an integer from 1 to 256")
    loaded = [s if isinstance(s, Scenario) else load_scenario(s) for s in scenarios]
    names = [s.name for s in loaded]
    if len(set(names)) != len(names):
        raise ScenarioError("--scenarios: two scenarios have the same name "
                            f"({sorted(n for n in names if names.count(n) > 1)[0]})")
    check_out_dir(out_dir)
    if scheduler is not None:
        parse_scheduler(scheduler)
    plans = []
    for sc0 in loaded:
        sc, applied = apply_gains(sc0, gains, controllers)
        spec = make_spec(sc, runs, seed, controllers, (), None, 0)
        seeds = set(run_seeds(spec.seed, range(spec.runs)))
        for c, info in applied.items():
            if seeds & set(info.get("training_seeds", ())):
                raise ScenarioError(f"--seed {seed}: a flight seed of {sc.name} was a training "
                                    f"seed of the tuned {c} gains; use another --seed")
        sub = os.path.join(out_dir, sc.name)
        state, manifest = read_manifest(sub)
        if state == "ok" and manifest["fingerprint"] != spec.fingerprint():
            raise ScenarioError(f"--out {out_dir}: {sub} holds a different Monte Carlo run "
                                "(runs, seed, controllers or gains differ); use another --out")
        check_merge_memory(spec, None)
        layout = plan(spec, sc)
        check_chunk_memory(spec, layout)
        check_merge_memory(spec, layout)
        plans.append((sc, applied, spec, layout, sub))
    with writing(out_dir):
        os.makedirs(out_dir, exist_ok=True)
    with locked(out_dir):
        for k, (sc, _, _, _, sub) in enumerate(plans):
            log(f"quadsmc compare: {sc.name} ({k + 1} of {len(plans)})")
            try:
                run_montecarlo(sc, runs=runs, seed=seed, out_dir=sub, controllers=controllers,
                               workers=workers, scheduler=scheduler, log=log)
            except Interrupted as exc:
                raise Interrupted(f"{k} of {len(plans)} scenarios are done; {sc.name}: {exc}") \
                    from None
        try:
            return _write(out_dir, controllers, plans, runs, seed, gains, log)
        except KeyboardInterrupt:
            raise Interrupted("interrupted while writing the leaderboard; every Monte Carlo run "
                              "is saved: run the same command again to finish") from None


def _write(out_dir: str, controllers: List[str], plans: list, runs: int, seed: int, gains: str,
           log: Callable[[str], None]) -> List[Dict[str, Any]]:
    rows: List[Dict[str, Any]] = []
    all_runs = {}
    figures = os.path.join(out_dir, "figures")
    for sc, _, spec, layout, sub in plans:
        runs_by = read_runs(os.path.join(sub, "runs.csv"))
        all_runs[sc.name] = runs_by
        rows += rows_for(sc.name, runs_by, controllers, seed)
        arrays = merge_chunks(sub, spec, layout)
        title = f"{sc.name}: {runs} seeds, seed {seed}, gains: {gains}"
        for name, draw in (("paths", paths_figure), ("error", error_figure)):
            path = os.path.join(figures, f"{sc.name}-{name}.png")
            with writing(path):
                draw(path, sc, controllers, arrays, layout.envelope_dt, title)
        path = os.path.join(figures, f"{sc.name}-boxes.png")
        with writing(path):
            boxes_figure(path, controllers, runs_by, title)
    scenarios = [p[0].name for p in plans]
    sources = sorted({info["source"] for p in plans for info in p[1].values()})
    setup = (f"{len(controllers)} controllers ({', '.join(controllers)}) on {len(scenarios)} "
             f"scenarios ({', '.join(scenarios)}), {runs} seeded flights each (Monte Carlo seed "
             f"{seed}: flight i flies sim.seed = SeedSequence([{seed}, 0, i]), the same seeds "
             f"for every controller). Gains: {gains} ({', '.join(sources)})."
             + (" None of these seeds was a training seed of the tuning." if gains != "defaults"
                else ""))
    outputs = {"leaderboard.csv": leaderboard_csv(rows),
               "leaderboard.md": leaderboard_md(rows, all_runs, scenarios, setup),
               "report.md": report_md(rows, all_runs, scenarios, controllers, setup)}
    for name, text in outputs.items():
        path = os.path.join(out_dir, name)
        with writing(path, "the Monte Carlo runs are kept: run the same command again"):
            write_text(path, text)
    path = os.path.join(out_dir, "compare.json")
    with writing(path):
        write_json(path, {"controllers": controllers, "scenarios": scenarios, "runs": runs,
                          "seed": seed, "gains": gains,
                          "applied": {p[0].name: p[1] for p in plans}})
    log(f"wrote {out_dir}/leaderboard.csv, leaderboard.md, report.md and figures/")
    return rows
