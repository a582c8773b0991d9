"""`quadsmc montecarlo`: thousands of seeded flights, locally through the batch core or on a Dask
cluster, resumable, summarised in runs.csv, summary.json, envelope.png and distributions.png.

    from quadsmc.montecarlo import run_montecarlo
    run_montecarlo("paper-dryden", runs=1000, seed=1, out_dir="mc",
                   varies=["plant.m=uniform(0.8,1.2)"])
"""
from __future__ import annotations

import os
import sys
import time
from typing import Callable, List, Optional, Sequence

import numpy as np

from .. import __version__
from ..scenario import Scenario, ScenarioError, load_scenario
from .dists import parse_varies
from .engine import (ChunkResult, Spec, chunk_path, compute_chunk, draw_all, make_spec,
                     prepare, record_every, run_scenarios)
from .plots import distributions_figure, envelope_figure
from .summary import merge, summary, write_runs_csv, write_summary

__all__ = ["run_montecarlo", "compute_chunk", "load_trajectories"]


class Progress:
    """A one-line progress bar on a terminal; silent otherwise."""

    def __init__(self, total: int, stream=None) -> None:
        self.total, self.done = total, 0
        self.stream = stream if stream is not None else sys.stderr
        self.active = hasattr(self.stream, "isatty") and self.stream.isatty() and total > 0
        self.start = time.perf_counter()

    def advance(self, by: int = 1) -> None:
        self.done += by
        if not self.active:
            return
        width = 30
        filled = int(width * self.done / self.total)
        elapsed = time.perf_counter() - self.start
        eta = elapsed / self.done * (self.total - self.done) if self.done else 0.0
        self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total}"
                          f" chunks, {elapsed:.0f} s elapsed, ~{eta:.0f} s left ")
        self.stream.flush()
        if self.done >= self.total:
            self.stream.write("\n")


def _compute_local(out_dir: str, spec: Spec, missing: Sequence[int], threads: int,
                   progress: Progress) -> None:
    for chunk in missing:
        compute_chunk(spec, chunk, threads).save(chunk_path(out_dir, chunk))
        progress.advance()


def _compute_dask(out_dir: str, spec: Spec, missing: Sequence[int], address: str,
                  progress: Progress) -> None:
    """Each missing chunk a task on the cluster; the client writes each as it completes."""
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise ScenarioError("--scheduler needs Dask: pip install 'quadsmc[dask]'") from None
    try:
        client = Client(address, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise ScenarioError(f"--scheduler {address!r}: cannot connect ({exc})") from None
    with client:
        futures = {client.submit(compute_chunk, spec, chunk, 1, pure=False): chunk
                   for chunk in missing}
        for future in as_completed(futures):
            future.result().save(chunk_path(out_dir, futures[future]))
            progress.advance()


def run_montecarlo(scenario: "str | Scenario", runs: int, seed: int, out_dir: str,
                   controllers: Sequence[str] = ("ftsmc", "ntsmc"),
                   varies: Sequence[str] = (), workers: Optional[int] = None,
                   scheduler: Optional[str] = None, keep_hz: Optional[float] = None,
                   chunk_size: int = 0, log: Optional[Callable[[str], None]] = None) -> dict:
    """Runs (or resumes) a Monte Carlo study into out_dir and returns summary.json's content."""
    log = log or (lambda message: None)
    base = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    spec = make_spec(base, runs, seed, controllers, parse_varies(varies), keep_hz, chunk_size)
    workers = (os.cpu_count() or 1) if workers is None else workers
    if not 1 <= workers <= 256:
        raise ScenarioError(f"--workers = {workers!r}: must be an integer from 1 to 256")
    draws = draw_all(spec)
    run_scenarios(spec, base, draws, range(runs))   # every drawn value valid before any work
    os.makedirs(out_dir, exist_ok=True)
    missing = prepare(out_dir, spec)
    if len(missing) < spec.chunks:
        log(f"resuming: {spec.chunks - len(missing)} of {spec.chunks} chunks already done")
    progress = Progress(len(missing))
    if scheduler:
        _compute_dask(out_dir, spec, missing, scheduler, progress)
    else:
        _compute_local(out_dir, spec, missing, workers, progress)
    arrays = merge([ChunkResult.load(chunk_path(out_dir, c)).arrays
                    for c in range(spec.chunks)])
    every = record_every(base, keep_hz)
    dt = every / (base.sim.control_rate_hz * base.sim.substeps)
    t = np.arange(arrays[f"envelope_{spec.controllers[0]}"].shape[1]) * dt
    meta = {"quadsmc": __version__, "scenario": base.name, "runs": runs, "seed": seed,
            "controllers": list(spec.controllers), "varies": [v.text() for v in spec.varies],
            "chunk_size": spec.chunk_size, "chunks": spec.chunks}
    write_runs_csv(os.path.join(out_dir, "runs.csv"), spec.controllers, arrays["runs"],
                   arrays["seeds"], draws, arrays)
    data = summary(spec.controllers, arrays, meta)
    write_summary(os.path.join(out_dir, "summary.json"), data)
    title = f"{base.name}: {runs} runs, seed {seed}" + (
        "; " + ", ".join(v.text() for v in spec.varies) if spec.varies else "")
    envelope_figure(os.path.join(out_dir, "envelope.png"), base, spec.controllers, t, arrays,
                    title)
    distributions_figure(os.path.join(out_dir, "distributions.png"), spec.controllers, arrays,
                         title)
    log(f"wrote {out_dir}/runs.csv, summary.json, envelope.png and distributions.png")
    return data


def load_trajectories(out_dir: str, controller: str) -> List[np.ndarray]:
    """The kept trajectories (--keep-trajectories) of every chunk, in run order: arrays
    [run, sample, column] with the columns of quadsmc.core.RECORD_COLUMNS."""
    out = []
    chunk = 0
    while os.path.exists(chunk_path(out_dir, chunk)):
        arrays = ChunkResult.load(chunk_path(out_dir, chunk)).arrays
        key = f"trajectories_{controller}"
        if key not in arrays:
            raise ScenarioError(f"{out_dir}: no trajectories kept for {controller} "
                                "(run with --keep-trajectories HZ)")
        out.append(arrays[key])
        chunk += 1
    return out
