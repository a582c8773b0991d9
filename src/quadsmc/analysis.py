"""Post-run quantities the report needs beyond the streaming metrics: when an attitude angle
converges, how large the steady-state error is. Both work on recorded samples."""
from __future__ import annotations

from typing import Optional

import numpy as np


def convergence_time(t: np.ndarray, signal: np.ndarray, target: float,
                     tolerance: float) -> Optional[float]:
    """First time after which |signal - target| stays below tolerance (None if it never does)."""
    outside = np.nonzero(np.abs(signal - target) >= tolerance)[0]
    if outside.size == 0:
        return float(t[0])
    if outside[-1] + 1 >= len(t):
        return None
    return float(t[outside[-1] + 1])


def steady_rms(t: np.ndarray, signal: np.ndarray, target: float, t_from: float) -> float:
    """Root mean square of signal - target over the samples with t >= t_from."""
    mask = t >= t_from
    return float(np.sqrt(np.mean((signal[mask] - target) ** 2)))


def max_abs_after(t: np.ndarray, signal: np.ndarray, target: float, t_from: float) -> float:
    """Largest |signal - target| over the samples with t >= t_from."""
    mask = t >= t_from
    return float(np.max(np.abs(signal[mask] - target)))
