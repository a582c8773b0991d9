"""`quadsmc bench`: how fast the core is on this machine. Figures only; nothing is asserted."""
from __future__ import annotations

import json
import os
import platform
import statistics
import time
from typing import Any, Dict, Sequence

from . import __version__, core
from ._core import ffi, lib
from .scenario import load_scenario


def machine() -> Dict[str, Any]:
    """What this machine is: processor model, cores, Python."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"processor": model, "cores": os.cpu_count(), "machine": platform.machine(),
            "system": platform.system(), "python": platform.python_version(),
            "quadsmc": __version__}


def single_run(repeats: int = 20, controller: str = "ftsmc",
               record_every: int = 1) -> Dict[str, Any]:
    """One paper run (30 s at 1 kHz; every step recorded unless record_every = 0): median, min
    and max of `repeats` after a warm-up run."""
    c = core.to_c(load_scenario("paper"), controller)
    core.run(c, record_every)  # warm-up: page in the code and the record buffer
    times = []
    steps = 0
    for _ in range(repeats):
        start = time.perf_counter()
        _, summary = core.run(c, record_every)
        times.append(time.perf_counter() - start)
        steps = summary.n_steps
    median = statistics.median(times)
    return {"scenario": "paper", "controller": controller, "record_every": record_every,
            "steps": int(steps), "repeats": repeats, "seconds": median,
            "seconds_min": min(times), "seconds_max": max(times), "steps_per_s": steps / median}


def batch(runs: int, threads: int, scenario: str = "paper") -> Dict[str, Any]:
    """`runs` copies of a scenario through qs_batch_run on `threads` threads, metrics only."""
    one = core.to_c(load_scenario(scenario), "ftsmc")
    scenarios = ffi.new("qs_scenario[]", runs)
    for i in range(runs):
        scenarios[i] = one[0]
    summaries = ffi.new("qs_run_summary[]", runs)
    start = time.perf_counter()
    lib.qs_batch_run(scenarios, runs, threads, ffi.NULL, 0, 0, summaries)
    seconds = time.perf_counter() - start
    steps = sum(summaries[i].n_steps for i in range(runs))
    return {"scenario": scenario, "runs": runs, "threads": threads, "seconds": seconds,
            "vehicle_steps_per_s": steps / seconds,
            "vehicle_steps_per_s_per_thread": steps / seconds / threads}


def run_bench(sizes: Sequence[int] = (1000, 10000), threads: int = 0) -> Dict[str, Any]:
    threads = threads or os.cpu_count() or 1
    return {"machine": machine(), "single_run": single_run(),
            "batches": [batch(n, threads) for n in sizes]}


def format_bench(result: Dict[str, Any]) -> str:
    m, s = result["machine"], result["single_run"]
    lines = [f"machine: {m['processor']}, {m['cores']} cores, {m['system']} {m['machine']}, "
             f"Python {m['python']}, quadsmc {m['quadsmc']}",
             f"one paper run (FTSMC, 30 s at 1 kHz, recorded): {1e3 * s['seconds']:.2f} ms, "
             f"{s['steps_per_s'] / 1e6:.2f} M plant steps/s"]
    for b in result["batches"]:
        lines.append(f"batch of {b['runs']} paper runs on {b['threads']} threads (metrics only):"
                     f" {b['seconds']:.2f} s, {b['vehicle_steps_per_s'] / 1e6:.2f} M vehicle-"
                     f"steps/s ({b['vehicle_steps_per_s_per_thread'] / 1e6:.2f} M per thread)")
    return "\n".join(lines)


def main_bench(as_json: bool, sizes: Sequence[int], threads: int) -> str:
    result = run_bench(sizes, threads)
    return json.dumps(result, indent=2) if as_json else format_bench(result)
