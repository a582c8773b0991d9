"""DIR/history.csv and DIR/tune.json: every evaluation of a tuning run, kept so that a rerun of
the same command resumes it, and checked before it is trusted.

Each row carries the first 16 hex digits of the run's fingerprint (`run`) and a CRC-32 (`check`)
of the fingerprint and the row's other fields: a row that fails it (a truncated or edited line) is
dropped and recomputed; a row that passes with another run's fingerprint means the directory holds
another tuning run, and the request is refused. The file is rewritten whole (temporary file and
rename) after every evaluation, so that it is never half-written.
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import zlib
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from ..output import atomic_path, write_json
from ..schema import ScenarioError
from ..montecarlo.store import writing
from .cost import Evaluation

FIELDS = ("cost", "metric", "effort", "exits", "status")
MANIFEST = "tune.json"
HISTORY = "history.csv"


def fmt(value: Any) -> str:
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def _number(text: str) -> float:
    return float(text) if text else float("nan")


class History:
    """The evaluations of one tuning run, in order, with a cache keyed by the gain values (the
    deterministic optimiser asks for the same points in the same order on a rerun)."""

    def __init__(self, out_dir: str, fingerprint: str, names: Sequence[str]) -> None:
        self.path = os.path.join(out_dir, HISTORY)
        self.fingerprint = fingerprint
        self.names = list(names)
        self.header = ["eval", *self.names, *FIELDS, "run", "check"]
        self.rows: List[Tuple[List[str], Evaluation]] = []
        self.cache: Dict[Tuple[str, ...], Evaluation] = {}

    def _check(self, fields: Sequence[str]) -> str:
        return f"{zlib.crc32((self.fingerprint + '|' + ','.join(fields)).encode()):08x}"

    def load(self, log: Callable[[str], None]) -> int:
        """Reads the cache from an earlier run's history.csv; returns the rows kept."""
        try:
            with open(self.path, encoding="utf-8", newline="") as f:
                lines = list(csv.reader(f))
        except FileNotFoundError:
            return 0
        except (OSError, UnicodeDecodeError, csv.Error):
            log(f"quadsmc tune: {self.path} is unreadable; it is rewritten")
            return 0
        if not lines or lines[0] != self.header:
            if lines and "run" in lines[0] and lines[0][-1] == "check":
                raise ScenarioError(f"--out {os.path.dirname(self.path)}: holds the history of a "
                                    "different tuning run (scenario, controller, gains or bounds "
                                    f"differ); use another --out or delete {self.path}")
            log(f"quadsmc tune: {self.path} has no valid header; it is rewritten")
            return 0
        damaged = 0
        for row in lines[1:]:
            if len(row) == len(self.header) and len(row[-2]) == 16 and \
                    row[-2] != self.fingerprint[:16]:
                raise ScenarioError(f"--out {os.path.dirname(self.path)}: holds the history of a "
                                    f"different tuning run; use another --out or delete "
                                    f"{self.path}")
            if len(row) != len(self.header) or self._check(row[:-1]) != row[-1]:
                damaged += 1
                continue
            values = row[1:1 + len(self.names)]
            cost, metric, effort, exits, status = row[1 + len(self.names):-2]
            try:
                ev = Evaluation(float(cost), _number(metric), _number(effort), int(exits), status)
            except ValueError:
                damaged += 1
                continue
            self.cache.setdefault(tuple(values), ev)
        if damaged:
            log(f"quadsmc tune: {damaged} damaged row{'s' if damaged > 1 else ''} of "
                f"{self.path} dropped (recomputed if the search needs them)")
        return len(self.cache)

    def lookup(self, values: Sequence[Any]) -> Optional[Evaluation]:
        return self.cache.get(tuple(fmt(v) for v in values))

    def add(self, values: Sequence[Any], ev: Evaluation) -> None:
        key = [fmt(v) for v in values]
        self.cache.setdefault(tuple(key), ev)
        self.rows.append((key, ev))
        self.write()

    def write(self) -> None:
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(self.header)
        for i, (key, ev) in enumerate(self.rows):
            fields = [str(i), *key, fmt(ev.cost), fmt(ev.metric), fmt(ev.effort), str(ev.exits),
                      ev.status, self.fingerprint[:16]]
            writer.writerow(fields + [self._check(fields)])
        with writing(self.path, "the evaluations written before are kept: run the same "
                     "command again to resume"):
            with atomic_path(self.path) as tmp:
                with open(tmp, "w", encoding="utf-8", newline="") as f:
                    f.write(buffer.getvalue())


def check_manifest(out_dir: str, fingerprint: str, request: Dict[str, Any],
                   log: Callable[[str], None]) -> None:
    """DIR/tune.json names the run using DIR: another run's is refused; a damaged one is
    rewritten (the rows of history.csv then say whose they are)."""
    path = os.path.join(out_dir, MANIFEST)
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
        found = data.get("fingerprint") if isinstance(data, dict) else None
    except FileNotFoundError:
        found = ""
    except (OSError, ValueError):
        found = None
    if found and found != fingerprint:
        raise ScenarioError(f"--out {out_dir}: holds a different tuning run (scenario, "
                            "controller, gains, bounds, runs, seed, budget or cost differ); use "
                            f"another --out or delete {out_dir}")
    if found is None:
        log(f"quadsmc tune: {path} was damaged and is rewritten")
    if found != fingerprint:
        with writing(path):
            write_json(path, {"fingerprint": fingerprint, **request})
