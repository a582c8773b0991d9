"""`quadsmc bench`: how fast the core is on this machine. Figures only; nothing is asserted."""
from __future__ import annotations

import json
import os
import platform
import statistics
import time
from typing import Any, Callable, Dict, Optional, Sequence

from . import __version__, core, isa
from ._core import ffi
from .scenario import load_scenario


def package_version(name: str, missing: str = "?") -> str:
    """The installed version of a distribution, or `missing`."""
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version(name)
    except PackageNotFoundError:
        return missing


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


def single_run(repeats: int = 20, controller: str = "ftsmc", record_every: int = 1,
               scenario: str = "paper") -> Dict[str, Any]:
    """One run of a preset (every plant step recorded unless record_every = 0): median, min and
    max of `repeats` after a warm-up run."""
    c = core.to_c(load_scenario(scenario), controller)
    core.run(c, record_every)  # warm-up: page in the code and the record buffer
    times = []
    steps = 0
    for _ in range(repeats):
        start = time.perf_counter()
        _, summary = core.run(c, record_every)
        times.append(time.perf_counter() - start)
        steps = summary.n_steps
    median = statistics.median(times)
    return {"scenario": scenario, "controller": controller, "record_every": record_every,
            "steps": int(steps), "repeats": repeats, "seconds": median,
            "seconds_min": min(times), "seconds_max": max(times), "steps_per_s": steps / median,
            "ns_per_step": 1e9 * median / max(int(steps), 1)}


def batch(runs: int, threads: int, scenario: str = "paper", controller: str = "ftsmc",
          level: Optional[isa.Level] = None) -> Dict[str, Any]:
    """`runs` copies of a scenario through qs_batch_run_isa on `threads` threads at an ISA level
    (default: quadsmc.isa.chosen()), metrics only."""
    used = isa.chosen() if level is None else level
    scenarios = core.to_c_array([load_scenario(scenario)] * runs, controller)
    summaries = ffi.new("qs_run_summary[]", runs)
    start = time.perf_counter()
    _, in_lanes = isa.batch_run(scenarios, runs, threads, summaries, at=used)
    seconds = time.perf_counter() - start
    steps = sum(summaries[i].n_steps for i in range(runs))
    return {"scenario": scenario, "controller": controller, "runs": runs, "threads": threads,
            "seconds": seconds, "vehicle_steps_per_s": steps / seconds,
            "vehicle_steps_per_s_per_thread": steps / seconds / threads,
            "isa": used.name, "lane_width": used.width, "flights_in_lanes": in_lanes}


# Each controller's cost per plant step, flown on the rigid body where every one of them flies
# (the paper's 6 m step on the Crazyflie), metrics only, and the recorded flights of the two
# plants the figures of the README quote.
CONTROLLER_SCENARIO = "paper-crazyflie"
RECORDED = (("paper", "ftsmc"), ("crazyflie-circle", "se3"))
# The batch measured at every ISA level the processor has, side by side, on one thread.
LEVELS_BATCH = ("paper", "ftsmc")


def run_bench(sizes: Sequence[int] = (1000, 10000), threads: int = 0,
              log: Optional[Callable[[str], None]] = None) -> Dict[str, Any]:
    """The measurements; `log` hears what is being measured before each one starts."""
    from .controllers import CONTROLLER_NAMES
    log = log or (lambda message: None)
    used = isa.chosen()
    threads = threads or os.cpu_count() or 1
    log(f"bench: batches fly at ISA level {used.describe()} ({isa.ENV} "
        f"{'unset: the best' if not os.environ.get(isa.ENV, '').strip() else 'forces it'}); "
        f"this processor has: {', '.join(level.name for level in isa.available())}")
    recorded = []
    for scenario, controller in RECORDED:
        sc = load_scenario(scenario)
        log(f"bench: measuring one {scenario} run ({controller}, {sc.sim.duration:g} s at "
            f"{sc.sim.control_rate_hz * sc.sim.substeps:g} Hz, {sc.plant.model} plant, every "
            "step recorded): 20 repeats after a warm-up")
        recorded.append(single_run(20, controller, 1, scenario))
        log(f"bench:   {1e3 * recorded[-1]['seconds']:.2f} ms per run")
    log(f"bench: measuring each controller on {CONTROLLER_SCENARIO} (metrics only): "
        f"{', '.join(CONTROLLER_NAMES)}")
    controllers = [single_run(10, c, 0, CONTROLLER_SCENARIO) for c in CONTROLLER_NAMES]
    batches = []
    for scenario, controller in (("paper", "ftsmc"), (CONTROLLER_SCENARIO, "se3")):
        for n in sizes:
            steps = load_scenario(scenario).sim.duration * 1000.0 * n
            log(f"bench: measuring a batch of {n} {scenario} runs ({controller}) on {threads} "
                f"thread(s), metrics only ({steps:.3g} plant steps)")
            batches.append(batch(n, threads, scenario, controller, used))
            log(f"bench:   {batches[-1]['seconds']:.2f} s")
    scenario, controller = LEVELS_BATCH
    n = min(sizes)
    levels = []
    for level in isa.available():
        log(f"bench: measuring a batch of {n} {scenario} runs ({controller}) at {level.name} "
            f"({level.width} lane{'s' if level.width > 1 else ''}) on 1 thread, metrics only")
        levels.append(batch(n, 1, scenario, controller, level))
        log(f"bench:   {levels[-1]['seconds']:.2f} s")
    return {"machine": machine(), "isa": used.name, "lane_width": used.width,
            "single_run": recorded[0], "recorded": recorded, "controllers": controllers,
            "batches": batches, "levels": levels}


def format_bench(result: Dict[str, Any]) -> str:
    m = result["machine"]
    lines = [f"machine: {m['processor']}, {m['cores']} cores, {m['system']} {m['machine']}, "
             f"Python {m['python']}, quadsmc {m['quadsmc']}"]
    for s in result["recorded"]:
        lines.append(f"one {s['scenario']} run ({s['controller']}, every step recorded): "
                     f"{1e3 * s['seconds']:.2f} ms, {s['steps_per_s'] / 1e6:.2f} M plant "
                     "steps/s")
    for s in result["controllers"]:
        lines.append(f"{s['controller']:6s} on {s['scenario']} (metrics only): "
                     f"{s['ns_per_step']:.0f} ns per plant step "
                     f"({s['steps_per_s'] / 1e6:.2f} M steps/s)")
    for b in result["batches"]:
        lines.append(f"batch of {b['runs']} {b['scenario']} runs ({b['controller']}) on "
                     f"{b['threads']} threads (metrics only, {b['isa']}): {b['seconds']:.2f} s, "
                     f"{b['vehicle_steps_per_s'] / 1e6:.2f} M vehicle-steps/s "
                     f"({b['vehicle_steps_per_s_per_thread'] / 1e6:.2f} M per thread; "
                     f"{b['flights_in_lanes']} of {b['runs']} in lanes)")
    levels = result.get("levels") or []
    if levels:
        first = levels[0]
        lines.append(f"ISA levels (batch of {first['runs']} {first['scenario']} runs, "
                     f"{first['controller']}, 1 thread, metrics only; batches above at "
                     f"{result['isa']}):")
        lines.append(f"  {'level':8s} {'lanes':>5s} {'M vehicle-steps/s':>18s} {'x scalar':>9s} "
                     f"{'in lanes':>9s}")
        scalar = next((v for v in levels if v["isa"] == "scalar"), first)
        for v in levels:
            lines.append(f"  {v['isa']:8s} {v['lane_width']:5d} "
                         f"{v['vehicle_steps_per_s'] / 1e6:18.2f} "
                         f"{v['vehicle_steps_per_s'] / scalar['vehicle_steps_per_s']:9.2f} "
                         f"{v['flights_in_lanes']:>9d}")
    return "\n".join(lines)
def main_bench(as_json: bool, sizes: Sequence[int], threads: int,
               log: Optional[Callable[[str], None]] = None) -> str:
    result = run_bench(sizes, threads, log)
    return json.dumps(result, indent=2) if as_json else format_bench(result)
