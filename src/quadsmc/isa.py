"""The ISA level the batch core's lane kernels fly at (docs/lanes.md, "Choosing the level").

    QUADSMC_ISA=scalar|sse2|avx2|avx512   forces a level
    unset or empty                        the best this processor (and this build) runs

A flight's results are the same bits at every level (the lanes are one source at every width), so
the level changes only the speed. An unknown value, or a level this processor or build lacks, is
a ScenarioError (the CLI's one line and exit status 2) naming the cause and what the processor
has. The choice is made once for each value of QUADSMC_ISA in a process.
"""
from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from typing import List, Optional, Tuple

from ._core import ffi, lib
from .schema import ScenarioError

ENV = "QUADSMC_ISA"
NAMES: Tuple[str, ...] = ("scalar", "sse2", "avx2", "avx512")   # QS_ISA_SCALAR .. QS_ISA_AVX512
NO_LEVEL = -3   # qs_batch_run_isa: the level is not available here


@dataclass(frozen=True)
class Level:
    """One ISA level: its QS_ISA_* index, its name and its lane width W."""
    index: int
    name: str
    width: int

    def describe(self) -> str:
        return f"{self.name}, {self.width} lane{'s' if self.width > 1 else ''}"


def processor_mask() -> int:
    """Bit (1 << level) for each level this build has and this processor runs
    (qs_isa_available). Tests replace this function to stand for a smaller processor."""
    return int(lib.qs_isa_available())


def level(index: int) -> Level:
    return Level(index, NAMES[index], int(lib.qs_isa_lane_width(index)))


def available() -> List[Level]:
    """The levels this processor runs, lowest first (scalar is always there)."""
    mask = processor_mask()
    return [level(i) for i in range(len(NAMES)) if mask & (1 << i)]


def _has(mask: int) -> str:
    return ", ".join(n for i, n in enumerate(NAMES) if mask & (1 << i))


def unavailable_message(name: str, mask: int) -> str:
    return f"{ENV}={name} is not available on this processor; it has: {_has(mask)}"


@functools.lru_cache(maxsize=16)
def _choose(text: str, mask: int) -> Level:
    value = text.strip().lower()
    if not value:
        best = max(i for i in range(len(NAMES)) if mask & (1 << i) or i == 0)
        return level(best)
    if value not in NAMES:
        raise ScenarioError(f"{ENV}={text!r}: not an ISA level; expected one of "
                            f"{', '.join(NAMES)} or unset (the best); this processor has: "
                            f"{_has(mask)}")
    index = NAMES.index(value)
    if not mask & (1 << index):
        raise ScenarioError(unavailable_message(value, mask))
    return level(index)


def chosen() -> Level:
    """The level batches fly at: QUADSMC_ISA, else the best available. ScenarioError for an
    unknown or unavailable level."""
    return _choose(os.environ.get(ENV, ""), processor_mask())


def progress_header(used: Level) -> str:
    """What the progress report says first (stderr only: the outputs are the same bits at every
    level)."""
    return f"batches at ISA level {used.describe()} ({ENV}, docs/lanes.md)"


def refused(used: Level) -> ScenarioError:
    """The error for qs_batch_run_isa's NO_LEVEL: the level is not available where the batch
    ran (a Dask worker on another processor, or a processor_mask that claims too much)."""
    return ScenarioError(unavailable_message(used.name, int(lib.qs_isa_available())))


def batch_run(scenarios, n: int, threads: int, summaries, records=None, records_per_run: int = 0,
              record_every: int = 0, cancel=None, at: Optional[Level] = None) -> Tuple[int, int]:
    """qs_batch_run_isa at level `at` (default: chosen()): (its return code, the number of
    flights flown in lanes). Its NO_LEVEL code is raised as the ScenarioError naming what the
    processor has; the other codes are the caller's (qs_batch_run's meaning)."""
    used = chosen() if at is None else at
    in_lanes = ffi.new("size_t *")
    code = lib.qs_batch_run_isa(scenarios, n, threads, used.index,
                                ffi.NULL if records is None else records, records_per_run,
                                record_every, summaries, ffi.NULL if cancel is None else cancel,
                                in_lanes)
    if code == NO_LEVEL:
        raise refused(used)
    return int(code), int(in_lanes[0])
