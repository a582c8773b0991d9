"""Instructions per vehicle-step of the batch kernel, for one flight at one ISA level: callgrind
(valgrind) counts what qs_batch_run_isa executes for FLIGHTS flights of DURATION seconds (seeds
1, 2, ...; one thread, metrics only), divided by their plant steps. A count does not move with the
machine's load, which timings on a shared VM do; valgrind has no AVX-512, so the levels are
scalar, sse2 and avx2. Prints the figure; asserts nothing; not part of the tests.

With --mix, also what those instructions are, per vehicle-step: callgrind's count of each
instruction of the extension (--dump-instr), its mnemonic from objdump, in classes: the
floating-point adds and subtractions, multiplies, divisions and square roots (an instruction
over W lanes serves W flights, so it counts 1/W per vehicle-step), the vector
moves, loads and stores, logic, comparisons, selects and conversions, and the integer and branch
rest. The arithmetic classes are the floor's operations as compiled (benchmarks/floor.py counts
them by hand for the paper flight); the rest is what the code spends around them.

    python benchmarks/lane_instructions.py paper ftsmc avx2 [--flights 16] [--duration 2] [--mix]
"""
from __future__ import annotations

import argparse
import collections
import os
import re
import shutil
import subprocess
import sys
import tempfile

# mnemonic patterns, first match wins (AT&T names as objdump prints them)
CLASSES = [
    ("fp add/sub", r"v?(add|sub)[sp]d$"),
    ("fp mul", r"v?mul[sp]d$"),
    ("fp div", r"v?div[sp]d$"),
    ("fp sqrt", r"v?sqrt[sp]d$"),
    ("fp fused multiply-add", r"vfn?m(add|sub)"),
    ("vector move, load, store, shuffle",
     r"v?(mov(ap|up|sd|q|dq|hp|lp|ddup)|movdq[au]|vmovdq|broadcast|unpck|perm|shuf|insert|"
     r"extract|vmov)"),
    ("vector logic, compare, select, convert",
     r"(v?(and|andn|or|xor)p[sd]|v?(cmp|blend|max|min|round|cvt|u?comi)|"
     r"v?p(and|or|xor|cmp|add|sub|mul|sll|srl|sra|shuf|unpck|blend|mov|ext|ins|test|max|min|"
     r"broadcast|perm|ternlog|alignr|abs)|k(mov|and|or|xor|not|test|ortest|shift|unpck))"),
]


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


def instruction_mix(callgrind_out: str, extension: str, steps: int) -> list:
    """[(class, instructions per vehicle-step)] of the extension's instructions that callgrind
    counted (run with --dump-instr=yes --compress-pos=no --compress-strings=no)."""
    executed = collections.Counter()
    obj, after_call = None, False
    with open(callgrind_out, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.startswith("ob="):
                obj = line[3:].strip()
            elif line.startswith("calls="):
                after_call = True   # the next cost line is the call's inclusive cost
            elif line.startswith("0x"):
                if not after_call and obj and os.path.basename(obj) == os.path.basename(extension):
                    address, *_, count = line.split()
                    executed[int(address, 16)] += int(count)
                after_call = False
    listing = subprocess.run(["objdump", "-d", "--no-show-raw-insn", extension],
                             capture_output=True, text=True, check=True).stdout
    mnemonic = {}
    for line in listing.splitlines():
        m = re.match(r"\s+([0-9a-f]+):\s+(\S+)", line)
        if m:
            mnemonic[int(m.group(1), 16)] = m.group(2)
    totals = collections.Counter()
    for address, count in executed.items():
        op = mnemonic.get(address, "?")
        name = next((c for c, pattern in CLASSES if re.match(pattern, op)),
                    "integer, branch, other")
        totals[name] += count
    order = [c for c, _ in CLASSES] + ["integer, branch, other"]
    return [(c, totals[c] / steps) for c in order]


class CountFailed(RuntimeError):
    """valgrind (or the flights under it) failed; the message says how."""


def count(scenario: str, controller: str, level: str, flights: int, duration: float,
          mix: bool = False):
    """(instructions per vehicle-step, [(class, per vehicle-step)] or None) of the flights at one
    level, counted under valgrind in a child process; needs valgrind (and objdump for mix)."""
    with tempfile.TemporaryDirectory(prefix="quadsmc-mix-") as work:
        out_file = os.path.join(work, "callgrind.out") if mix else "/dev/null"
        command = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out_file}",
                   "--toggle-collect=qs_batch_run_isa*", sys.executable,
                   os.path.abspath(__file__), scenario, controller, level, "--flights",
                   str(flights), "--duration", str(duration), "--child"]
        if mix:
            command[2:2] = ["--dump-instr=yes", "--compress-pos=no", "--compress-strings=no"]
        done = subprocess.run(command, capture_output=True, text=True)
        steps = re.search(r"steps=(\d+)", done.stdout)
        collected = re.search(r"Collected : ([\d,]+)", done.stderr)
        if done.returncode != 0 or not steps or not collected:
            raise CountFailed(f"the run under valgrind failed:\n{done.stderr[-2000:]}")
        n_steps = int(steps.group(1))
        per_step = int(collected.group(1).replace(",", "")) / n_steps
        if not mix:
            return per_step, None
        from quadsmc import _core
        return per_step, instruction_mix(out_file, _core.__file__, n_steps)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("controller")
    parser.add_argument("level", choices=("scalar", "sse2", "avx2"))
    parser.add_argument("--flights", type=int, default=16)
    parser.add_argument("--duration", type=float, default=2.0)
    parser.add_argument("--mix", action="store_true",
                        help="also the instructions by class (needs objdump)")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        steps = fly(args.scenario, args.controller, args.level, args.flights, args.duration)
        print(f"steps={steps}")
        return 0
    if shutil.which("valgrind") is None:
        print("lane_instructions: needs valgrind (apt-get install valgrind)", file=sys.stderr)
        return 2
    if args.mix and shutil.which("objdump") is None:
        print("lane_instructions: --mix needs objdump (apt-get install binutils)", file=sys.stderr)
        return 2
    try:
        per_step, classes = count(args.scenario, args.controller, args.level, args.flights,
                                  args.duration, args.mix)
    except CountFailed as failed:
        print(f"lane_instructions: {failed}", file=sys.stderr)
        return 1
    print(f"{args.scenario} {args.controller} {args.level}: "
          f"{per_step:.0f} instructions per vehicle-step "
          f"({args.flights} flights of {args.duration:g} s)")
    for name, per_vehicle_step in classes or []:
        print(f"  {name:40s} {per_vehicle_step:8.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
