"""Instructions per vehicle-step of the batch kernel, for one flight at one ISA level: callgrind
(valgrind) counts what qs_batch_run_isa executes for FLIGHTS flights of DURATION seconds (seeds
1, 2, ...; one thread, metrics only), divided by their plant steps. A count does not move with the
machine's load, which timings on a shared VM do; valgrind has no AVX-512, so the levels are
scalar, sse2 and avx2. Prints the figure; asserts nothing; not part of the tests.

    python benchmarks/lane_instructions.py paper ftsmc avx2 [--flights 16] [--duration 2]
"""
from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys


def fly(scenario: str, controller: str, level: str, flights: int, duration: float) -> int:
    """The batch itself (run under valgrind): returns its plant steps."""
    from quadsmc import core, isa
    from quadsmc._core import ffi
    from quadsmc.scenario import load_scenario, with_values
    base = load_scenario(scenario, {"sim.duration": duration})
    c_array = core.to_c_array([with_values(base, {"sim.seed": 1 + i}) for i in range(flights)],
                              controller)
    summaries = ffi.new("qs_run_summary[]", flights)
    used = next(lv for lv in isa.available() if lv.name == level)
    code, _ = isa.batch_run(c_array, flights, 1, summaries, at=used)
    if code != 0:
        raise SystemExit(f"lane_instructions: the batch returned {code}")
    return sum(int(summaries[i].n_steps) for i in range(flights))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("controller")
    parser.add_argument("level", choices=("scalar", "sse2", "avx2"))
    parser.add_argument("--flights", type=int, default=16)
    parser.add_argument("--duration", type=float, default=2.0)
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        steps = fly(args.scenario, args.controller, args.level, args.flights, args.duration)
        print(f"steps={steps}")
        return 0
    if shutil.which("valgrind") is None:
        print("lane_instructions: needs valgrind (apt-get install valgrind)", file=sys.stderr)
        return 2
    command = ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
               "--toggle-collect=qs_batch_run_isa*", sys.executable, __file__, args.scenario,
               args.controller, args.level, "--flights", str(args.flights), "--duration",
               str(args.duration), "--child"]
    done = subprocess.run(command, capture_output=True, text=True)
    steps = re.search(r"steps=(\d+)", done.stdout)
    collected = re.search(r"Collected : ([\d,]+)", done.stderr)
    if done.returncode != 0 or not steps or not collected:
        print(f"lane_instructions: the run under valgrind failed:\n{done.stderr[-2000:]}",
              file=sys.stderr)
        return 1
    instructions = int(collected.group(1).replace(",", ""))
    print(f"{args.scenario} {args.controller} {args.level}: "
          f"{instructions / int(steps.group(1)):.0f} instructions per vehicle-step "
          f"({args.flights} flights of {args.duration:g} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
