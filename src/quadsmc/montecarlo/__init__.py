"""`quadsmc montecarlo`: thousands of seeded flights, locally through the batch core or on a Dask
cluster, resumable, summarised in runs.csv, summary.json, envelope.png and distributions.png.

    from quadsmc.montecarlo import run_montecarlo
    run_montecarlo("paper-dryden", runs=1000, seed=1, out_dir="mc",
                   varies=["plant.m=uniform(0.8,1.2)"])

Everything that can be refused is refused before anything is written (the scenario, every run's
drawn values, the memory the chunks and the merge need, --out, the scheduler); then --out is
locked for the run, damaged files in it are recomputed, and the chunks are computed, each saved
whole as it completes, so that Ctrl-C (exit 130) or a crash loses at most the chunks in flight.
"""
from __future__ import annotations

import importlib
import os
import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Callable, Optional, Sequence

from .. import __version__, isa
from .._core import ffi
from ..progress import Progress
from ..scenario import Scenario, ScenarioError, load_scenario
from .cluster import check_worker_memory, compute_on_cluster, connect, parse_scheduler
from .dists import parse_varies
from .engine import (Cancelled, Layout, Spec, check_chunk_memory, check_merge_memory,
                     compute_chunk, draw_all, make_spec, plan)
from .store import (Trajectories, check_out_dir, chunk_path, locked, merge_chunks, prepare,
                    save_chunk, writing)
from .summary import summary, write_runs_csv, write_summary

__all__ = ["run_montecarlo", "compute_chunk", "load_trajectories", "Interrupted", "chunk_path",
           "run_cancellable"]

LABEL = "quadsmc montecarlo"


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a run; the message says what is saved and that rerunning resumes."""


def run_cancellable(work: Callable[[object], None]) -> None:
    """work(cancel) in a worker thread, so that the main thread takes Ctrl-C at once and sets
    `cancel` (a cffi int*, the batch core's cancel flag, read before each run): the runs in
    flight finish, work sees the flag (or Cancelled) and ends; then KeyboardInterrupt is raised
    here. An exception in work is raised here."""
    cancel = ffi.new("int *")
    failure: list = []
    # An Event, not Thread.join: Ctrl-C during a timed join can mark the running thread stopped
    # (CPython's bpo-45274 handler in threading.py), and the process would exit mid-save.
    finished = threading.Event()

    def body() -> None:
        try:
            work(cancel)
        except Cancelled:
            pass
        except BaseException as exc:  # noqa: BLE001 - handed to the main thread
            failure.append(exc)
        finally:
            finished.set()

    threading.Thread(target=body, name="quadsmc-batch", daemon=True).start()
    interrupted = False
    while True:
        try:
            if finished.wait(0.05):
                break
        except KeyboardInterrupt:
            cancel[0] = 1   # read by qs_batch_run before each run; the worker ends soon
            interrupted = True
    if failure:
        raise failure[0]
    if interrupted:
        raise KeyboardInterrupt


def _compute_local(out_dir: str, spec: Spec, layout: Layout, missing: Sequence[int],
                   threads: int, progress: Progress, saved: list) -> None:
    """The chunks in a worker thread (run_cancellable): Ctrl-C drops the chunk in flight."""
    def work(cancel) -> None:
        for chunk in missing:
            if cancel[0]:
                return
            result = compute_chunk(spec, chunk, threads, layout, cancel)
            save_chunk(out_dir, chunk, result, len(saved), spec.chunks)
            saved.append(chunk)
            progress.advance(len(spec.chunk_runs(chunk)))

    run_cancellable(work)


def run_montecarlo(scenario: "str | Scenario", runs: int, seed: int, out_dir: str,
                   controllers: Sequence[str] = ("ftsmc", "ntsmc"),
                   varies: Sequence[str] = (), workers: Optional[int] = None,
                   scheduler: Optional[str] = None, keep_hz: Optional[float] = None,
                   chunk_size: int = 0, log: Optional[Callable[[str], None]] = None) -> dict:
    """Runs (or resumes) a Monte Carlo study into out_dir and returns summary.json's content.
    Raises ScenarioError for anything refused (before the run starts: nothing is written),
    Interrupted on Ctrl-C."""
    log = log or (lambda message: None)
    base = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    spec = make_spec(base, runs, seed, controllers, parse_varies(varies), keep_hz, chunk_size)
    workers = (os.cpu_count() or 1) if workers is None else workers
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 256:
        raise ScenarioError(f"--workers = {workers!r}: must be an integer from 1 to 256")
    check_out_dir(out_dir)
    used = isa.chosen()   # an unknown or unavailable QUADSMC_ISA is refused before any work
    if scheduler is not None:
        parse_scheduler(scheduler)
    check_merge_memory(spec, None)   # a lower bound, before the runs are checked
    draws = draw_all(spec)
    with Progress(spec.runs if spec.varies else 1, "runs checked", LABEL) as checking:
        layout = plan(spec, base, draws, checking.advance)
    check_chunk_memory(spec, layout)
    check_merge_memory(spec, layout)
    client = connect(scheduler) if scheduler is not None else None
    try:
        if client is not None:
            check_worker_memory(client, spec, layout)
        with writing(out_dir):
            os.makedirs(out_dir, exist_ok=True)
        with locked(out_dir):
            return _run(out_dir, spec, base, layout, draws, workers, client, scheduler, log,
                        used)
    finally:
        if client is not None:
            client.close()


def _run(out_dir: str, spec: Spec, base: Scenario, layout: Layout, draws: dict, workers: int,
         client, scheduler: Optional[str], log: Callable[[str], None], used: isa.Level) -> dict:
    missing = prepare(out_dir, spec, layout, log)
    if len(missing) < spec.chunks:
        log(f"resuming: {spec.chunks - len(missing)} of {spec.chunks} chunks already done")
    saved = list(range(spec.chunks - len(missing)))
    todo = sum(len(spec.chunk_runs(c)) for c in missing)
    chunks_dir = os.path.join(out_dir, "chunks")
    # matplotlib (about 1 s to import) loads while the batch core flies, which holds no lock of
    # Python's; an import that fails there fails again, and is reported, where the figures need it
    threading.Thread(target=_import_quietly, args=(f"{__name__}.plots",), daemon=True).start()
    try:
        # the level is said on stderr with the progress (never in the outputs: they are the same
        # bits at every level); on a cluster each worker chooses its own
        header = None if client is not None else isa.progress_header(used)
        with Progress(todo, "runs", LABEL, header=header) as progress:
            if client is not None:
                def save(chunk, result):
                    save_chunk(out_dir, chunk, result, len(saved), spec.chunks)
                    saved.append(chunk)
                    progress.advance(len(spec.chunk_runs(chunk)))
                compute_on_cluster(client, scheduler, spec, layout, missing, save)
            else:
                _compute_local(out_dir, spec, layout, missing, workers, progress, saved)
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted: {len(saved)} of {spec.chunks} chunks are saved in "
                          f"{chunks_dir}; run the same command again to resume") from None
    try:
        with Progress(spec.chunks, "chunks merged", LABEL) as progress:
            arrays = merge_chunks(out_dir, spec, layout, progress.advance)
        return _write_outputs(out_dir, spec, base, layout, draws, arrays, log)
    except KeyboardInterrupt:
        raise Interrupted(f"interrupted while writing the results; all {spec.chunks} chunks "
                          f"are saved in {chunks_dir}: run the same command again to "
                          "finish") from None


def _import_quietly(name: str) -> None:
    try:
        importlib.import_module(name)
    except Exception:  # noqa: BLE001 - raised again by the import that needs the module
        pass


def _write_outputs(out_dir: str, spec: Spec, base: Scenario, layout: Layout, draws: dict,
                   arrays: dict, log: Callable[[str], None]) -> dict:
    from .plots import distributions_figure, envelope_figure
    meta = {"quadsmc": __version__, "scenario": base.name, "runs": spec.runs, "seed": spec.seed,
            "controllers": list(spec.controllers), "varies": [v.text() for v in spec.varies],
            "chunk_size": spec.chunk_size, "chunks": spec.chunks}
    kept = "the chunks are kept: run the same command again to finish"
    title = f"{base.name}: {spec.runs} runs, seed {spec.seed}" + (
        "; " + ", ".join(v.text() for v in spec.varies) if spec.varies else "")

    def figures() -> None:
        path = os.path.join(out_dir, "envelope.png")
        with writing(path, kept):
            envelope_figure(path, base, spec.controllers, layout.envelope_dt, arrays, title)
        path = os.path.join(out_dir, "distributions.png")
        with writing(path, kept):
            distributions_figure(path, spec.controllers, arrays, title,
                                 tracking=base.reference.kind != "setpoint")

    # the figures are drawn in a thread while runs.csv and summary.json are written: Agg's
    # rasterising lets go of Python's lock, so the two overlap (a quarter of this phase); an
    # error of either is raised here, the tables' first
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="quadsmc-figures") as pool:
        drawn = pool.submit(figures)
        path = os.path.join(out_dir, "runs.csv")
        with writing(path, kept):
            write_runs_csv(path, spec.controllers, arrays["runs"], arrays["seeds"], draws, arrays)
        data = summary(spec.controllers, arrays, meta)
        path = os.path.join(out_dir, "summary.json")
        with writing(path, kept):
            write_summary(path, data)
        drawn.result()
    log(f"wrote {out_dir}/runs.csv, summary.json, envelope.png and distributions.png")
    return data


def load_trajectories(out_dir: str, controller: str) -> Trajectories:
    """The kept trajectories (--keep-trajectories) of a complete run, chunk by chunk in run
    order: item k is chunk k's array [run, sample, column] with the columns of
    quadsmc.core.RECORD_COLUMNS, read from its file only when asked for (see Trajectories)."""
    return Trajectories(out_dir, controller)
