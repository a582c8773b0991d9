"""Speed of the paper study (issue: one 30 s run at 1 kHz in the core under 50 ms; `quadsmc
reproduce` end to end under 5 s on the 2-core machine). Prints figures; asserts nothing.

    python benchmarks/bench_paper.py
"""
from __future__ import annotations

import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

from quadsmc.bench import single_run


def time_reproduce(repeats: int = 3) -> float:
    samples = []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as out:
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "quadsmc.cli", "reproduce", "--out", out],
                           check=True, stdout=subprocess.DEVNULL)
            samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def main() -> None:
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    for controller in ("ftsmc", "ntsmc"):
        for record_every, label in ((1, "recording every step"), (0, "metrics only")):
            run = single_run(20, controller, record_every)
            print(f"core, {controller}, 30 s at 1 kHz, {label}: {1e3 * run['seconds']:.2f} ms "
                  f"({run['steps_per_s'] / 1e6:.2f} M plant steps/s)")
    print(f"quadsmc reproduce end to end (figures and report included): {time_reproduce():.2f} s")


if __name__ == "__main__":
    main()
