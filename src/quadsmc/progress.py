"""Progress of long work on stderr: a bar redrawn in place on a terminal; elsewhere (a log file, a
pipe, CI) one line every few seconds with the units done, the rate and the time left.

    with Progress(total=1000, unit="runs", label="quadsmc montecarlo") as progress:
        for chunk in chunks:
            ...
            progress.advance(len(chunk))

Nothing is printed for work that ends quickly: the bar appears after SHOW_AFTER_S, the first line
after the interval (QUADSMC_PROGRESS_INTERVAL seconds, default 5). `advance` may be called from
any thread.
"""
from __future__ import annotations

import math
import os
import shutil
import sys
import threading
import time
from typing import Callable, Optional, TextIO

INTERVAL_ENV = "QUADSMC_PROGRESS_INTERVAL"
DEFAULT_INTERVAL_S = 5.0
SHOW_AFTER_S = 0.5     # a terminal bar appears once the work has lasted this long
REDRAW_S = 0.2         # and is redrawn at most this often

__all__ = ["Progress", "format_duration"]


def format_duration(seconds: float) -> str:
    """12 s, 3 min 05 s, 2 h 07 min."""
    seconds = max(0, int(round(seconds)))
    if seconds < 60:
        return f"{seconds} s"
    if seconds < 3600:
        return f"{seconds // 60} min {seconds % 60:02d} s"
    return f"{seconds // 3600} h {seconds % 3600 // 60:02d} min"


def _interval() -> float:
    text = os.environ.get(INTERVAL_ENV, "")
    try:
        value = float(text) if text else DEFAULT_INTERVAL_S
    except ValueError:
        return DEFAULT_INTERVAL_S
    return value if math.isfinite(value) and value > 0 else DEFAULT_INTERVAL_S


class Progress:
    """Units done out of `total`, reported on `stream` (default stderr).

    On a terminal: `label: [#####.....] 120/1000 runs, 35.2 runs/s, 25 s left`, redrawn in place.
    Otherwise: `label: 120/1000 runs (12 %), 35.2 runs/s, about 25 s left` every `interval`
    seconds, and a closing `label: 1000/1000 runs in 42 s` if any line was printed. `header`,
    when given, is a line written once just before the first bar or line (never for quick
    work), e.g. how the work is done."""

    def __init__(self, total: int, unit: str = "runs", label: str = "quadsmc",
                 stream: Optional[TextIO] = None, interval: Optional[float] = None,
                 clock: Callable[[], float] = time.monotonic,
                 header: Optional[str] = None) -> None:
        self.total = max(0, int(total))
        self.unit, self.label, self.header = unit, label, header
        self.stream = stream if stream is not None else sys.stderr
        self.interval = _interval() if interval is None else interval
        self.clock = clock
        self.start = clock()
        self.done = 0
        isatty = getattr(self.stream, "isatty", None)
        try:
            self.terminal = bool(isatty and isatty())
        except (ValueError, OSError):  # a closed stream
            self.terminal = False
        self._lock = threading.Lock()
        self._last = self.start          # when we last wrote
        self._drawn = False              # a bar is on the screen
        self._lines = 0                  # periodic lines written
        self._closed = False

    def advance(self, by: int = 1) -> None:
        """`by` more units are done."""
        with self._lock:
            self.done = min(self.total, self.done + by) if self.total else self.done + by
            now = self.clock()
            if self._closed:
                return
            if self.terminal:
                due = now - self.start >= SHOW_AFTER_S and now - self._last >= REDRAW_S
                if due or (self._drawn and self.done >= self.total):
                    self._bar(now)
            elif now - self._last >= self.interval and self.done < self.total:
                self._line(now)

    def close(self) -> None:
        """Ends the report: the bar's line is finished; the closing line if any was printed."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            now = self.clock()
            if self.terminal and self._drawn:
                self._bar(now)
                self._write("\n")
            elif not self.terminal and self._lines:
                self._write(f"{self.label}: {self.done}/{self.total} {self.unit} in "
                            f"{format_duration(now - self.start)}\n")

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- reporting ---
    def _rate_and_left(self, now: float) -> "tuple[str, str]":
        elapsed = now - self.start
        if self.done <= 0 or elapsed <= 0:
            return "", ""
        rate = self.done / elapsed
        left = (self.total - self.done) / rate
        return f"{rate:.3g} {self.unit}/s", format_duration(left)

    def _bar(self, now: float) -> None:
        rate, left = self._rate_and_left(now)
        tail = f" {self.done}/{self.total} {self.unit}" + (f", {rate}, {left} left" if rate
                                                              else "")
        columns = shutil.get_terminal_size((80, 24)).columns
        width = max(10, min(40, columns - len(self.label) - len(tail) - 6))
        filled = int(width * self.done / self.total) if self.total else width
        text = f"{self.label}: [{'#' * filled}{'.' * (width - filled)}]{tail}"
        if self.header and not self._drawn:
            self._write(f"{self.label}: {self.header}\n")
        self._write("\r" + text[: columns - 1].ljust(columns - 1))
        self._drawn = True
        self._last = now

    def _line(self, now: float) -> None:
        rate, left = self._rate_and_left(now)
        percent = f" ({100 * self.done // self.total} %)" if self.total else ""
        if self.header and not self._lines:
            self._write(f"{self.label}: {self.header}\n")
        self._write(f"{self.label}: {self.done}/{self.total} {self.unit}{percent}"
                    + (f", {rate}, about {left} left" if rate else "") + "\n")
        self._lines += 1
        self._last = now

    def _write(self, text: str) -> None:
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):  # stderr closed or gone: progress is never an error
            pass
