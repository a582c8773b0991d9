"""Piecewise polynomial references: minimum snap through waypoints, and splines fitted to files.

Both give a `Piecewise` in the form of quadsmc_reference.h: breaks t_0 < ... < t_n and, on piece
i, each of x, y, z, psi as sum_k c_k (t - t_i)^k (ascending local powers). The core evaluates it
at every step (qs_reference_eval, kind QS_REFERENCE_PIECEWISE); `Piecewise.evaluate` is an
independent NumPy evaluation, for tests. Formulations and choices: docs/references.md.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any, List, Optional, Sequence, Tuple

import numpy as np
import scipy.interpolate
import scipy.sparse
import scipy.sparse.linalg

from .schema import ScenarioError

AXES = ("x", "y", "z", "psi")
MAX_DEGREE = 15                 # the header's limit
MINIMUM_SNAP_DEGREE = 7
MIN_SEGMENT_TIME = 0.1          # s: the shortest segment time derived from a speed
DEFAULT_SMOOTHING = 1e-3        # m (and rad): the noise standard deviation assumed in a file
FILE_DEGREE = 5                 # quintic: continuous derivatives up to snap
FILE_COLUMNS = (("t", "x", "y", "z"), ("t", "x", "y", "z", "psi"))


# --------------------------------------------------------------------------------------------
# The piecewise polynomial
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Piecewise:
    """Breaks (n + 1,) strictly increasing, coefficients (n, 4, degree + 1): piece i, axis a
    (x, y, z, psi) is sum_k coefficients[i, a, k] (t - breaks[i])^k. Before breaks[0] and after
    breaks[n] the nearer end point is held with zero derivatives. The arrays are read-only copies."""

    breaks: np.ndarray
    coefficients: np.ndarray
    degree: int

    def __post_init__(self) -> None:
        breaks = np.array(self.breaks, dtype=float)
        coefficients = np.array(self.coefficients, dtype=float)
        degree = self.degree
        if not isinstance(degree, (int, np.integer)) or isinstance(degree, bool) \
                or not 0 <= degree <= MAX_DEGREE:
            raise ScenarioError(f"degree = {degree!r}: must be an integer 0 .. {MAX_DEGREE}")
        if breaks.ndim != 1 or breaks.size < 2:
            raise ScenarioError(f"breaks: must be a 1-D array of at least 2 times, got shape "
                                f"{breaks.shape}")
        n = breaks.size - 1
        if coefficients.shape != (n, 4, degree + 1):
            raise ScenarioError(f"coefficients: shape {coefficients.shape}, expected "
                                f"({n}, 4, {degree + 1}) for {n} pieces of degree {degree}")
        if not np.all(np.isfinite(breaks)) or not np.all(np.isfinite(coefficients)):
            raise ScenarioError("breaks and coefficients must be finite")
        if not np.all(np.diff(breaks) > 0):
            raise ScenarioError("breaks must increase strictly")
        breaks.flags.writeable = False
        coefficients.flags.writeable = False
        object.__setattr__(self, "breaks", breaks)
        object.__setattr__(self, "coefficients", coefficients)
        object.__setattr__(self, "degree", int(degree))

    @property
    def n_segments(self) -> int:
        return self.breaks.size - 1

    def evaluate(self, t: Any, order: int = 0) -> np.ndarray:
        """The order-th time derivative of x, y, z, psi at the times t: shape t.shape + (4,).
        Outside [t_0, t_n] the end point is held (order 0) with zero derivatives (order >= 1)."""
        if not isinstance(order, (int, np.integer)) or order < 0:
            raise ValueError(f"order = {order!r}: must be an integer >= 0")
        t = np.asarray(t, dtype=float)
        flat = t.reshape(-1)
        n, d = self.n_segments, self.degree
        before, after = flat < self.breaks[0], flat > self.breaks[-1]
        piece = np.clip(np.searchsorted(self.breaks, flat, side="right") - 1, 0, n - 1)
        tau = flat - self.breaks[piece]
        tau = np.where(before, 0.0, np.where(after, self.breaks[-1] - self.breaks[-2], tau))
        k = np.arange(order, d + 1)
        falling = np.array([math.perm(int(j), order) for j in k], dtype=float)
        c = self.coefficients[piece][:, :, order:] * falling          # (N, 4, d + 1 - order)
        value = np.zeros((flat.size, 4))
        for j in range(c.shape[2] - 1, -1, -1):                       # Horner in tau
            value = value * tau[:, None] + c[:, :, j]
        if order > 0:
            value[before | after] = 0.0
        return value.reshape(t.shape + (4,))

    def to_c(self, ffi: Any = None, reference: Any = None) -> "CPiecewise":
        """This polynomial in C memory as a qs_reference of kind QS_REFERENCE_PIECEWISE: fills
        `reference` (a cdata qs_reference, e.g. a field of a scenario struct) in place, or a new
        one. See CPiecewise for how long the returned object must live."""
        return CPiecewise(self, ffi, reference)


class CPiecewise:
    """A Piecewise copied into C arrays, with the qs_reference that points at them.

    `reference` is the cdata qs_reference (kind QS_REFERENCE_PIECEWISE); its `breaks` and
    `coefficients` point into the arrays this object owns, which cffi frees when this object is
    garbage-collected. Keep this object alive (hold it beside the struct that holds the
    reference, e.g. as an attribute of the object that owns the scenario struct) for as long as the
    core may evaluate the reference or any copy of it: copying the qs_reference by value copies
    the pointers, not the arrays."""

    __slots__ = ("piecewise", "reference", "breaks", "coefficients")

    def __init__(self, piecewise: Piecewise, ffi: Any = None, reference: Any = None) -> None:
        if ffi is None:
            from ._core import ffi
        self.piecewise = piecewise
        self.breaks = ffi.new("qs_real[]", piecewise.breaks.tolist())
        self.coefficients = ffi.new("qs_real[]", piecewise.coefficients.reshape(-1).tolist())
        self.reference = ffi.new("qs_reference *") if reference is None else reference
        self.reference.kind = ffi.integer_const("QS_REFERENCE_PIECEWISE")
        self.reference.n_segments = piecewise.n_segments
        self.reference.degree = piecewise.degree
        self.reference.breaks = self.breaks
        self.reference.coefficients = self.coefficients


# --------------------------------------------------------------------------------------------
# Minimum snap through waypoints (Mellinger and Kumar 2011)
# --------------------------------------------------------------------------------------------

def _finite_array(name: str, value: Any) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ScenarioError(f"{name} = {value!r}: must be numbers") from None
    if not np.all(np.isfinite(array)):
        raise ScenarioError(f"{name} = {value!r}: must be finite")
    return array


def _falling(k: np.ndarray, r: int) -> np.ndarray:
    """k! / (k - r)! for each k (0 where k < r)."""
    out = np.ones(k.shape)
    for j in range(r):
        out = out * (k - j)
    return np.where(k >= r, out, 0.0)


def _snap_cost_matrix(degree: int) -> np.ndarray:
    """Q with a^T Q a = integral_0^1 (d^4/ds^4 sum_k a_k s^k)^2 ds."""
    k = np.arange(degree + 1)
    f = _falling(k, 4)
    power = k[:, None] + k[None, :] - 7
    with np.errstate(divide="ignore", invalid="ignore"):
        q = np.where((k[:, None] >= 4) & (k[None, :] >= 4), np.outer(f, f) / power, 0.0)
    return q


def _segment_times(waypoints: np.ndarray, segment_times: Any, speed: Any) -> np.ndarray:
    n = waypoints.shape[0] - 1
    if (segment_times is None) == (speed is None):
        raise ScenarioError("minimum snap: give exactly one of segment_times and speed")
    if segment_times is not None:
        times = _finite_array("segment_times", segment_times)
        if times.shape != (n,):
            raise ScenarioError(f"segment_times: {times.size} values for {n} segments "
                                f"(one per pair of consecutive waypoints)")
        if not np.all(times > 0):
            raise ScenarioError(f"segment_times = {times.tolist()}: must all be > 0")
        return times
    if isinstance(speed, bool) or not isinstance(speed, (int, float, np.floating, np.integer)):
        raise ScenarioError(f"speed = {speed!r}: must be a number > 0")
    speed = float(speed)
    if not math.isfinite(speed) or speed <= 0:
        raise ScenarioError(f"speed = {speed!r}: must be a finite number > 0")
    distance = np.linalg.norm(np.diff(waypoints, axis=0), axis=1)
    repeated = np.flatnonzero(distance == 0)
    if repeated.size:
        i = int(repeated[0])
        raise ScenarioError(f"waypoints {i} and {i + 1} are the same point: a speed gives that "
                            f"segment no time; remove the repeat or give segment_times")
    return np.maximum(distance / speed, MIN_SEGMENT_TIME)


def _minimum_snap_normalised(values: np.ndarray, times: np.ndarray) -> np.ndarray:
    """The minimum-snap coefficients on the normalised time s = (t - t_i) / T_i of each segment:
    returns a (n, 8, columns) with piece i, column c = sum_k a[i, k, c] s^k.

    Minimises sum_i integral (d^4 p_i / dt^4)^2 dt = sum_i T_i^-7 a_i^T Q a_i subject to p_i(0) =
    w_i, p_i(1) = w_(i+1), derivatives 1 .. 4 continuous at interior waypoints and 1 .. 3 zero at
    both ends, solved through the KKT system [H A^T; A 0] [a; lambda] = [0; b]."""
    n, columns = times.size, values.shape[1]
    size = MINIMUM_SNAP_DEGREE + 1
    k = np.arange(size)
    reference_time = float(np.exp(np.mean(np.log(times))))
    q = _snap_cost_matrix(MINIMUM_SNAP_DEGREE)
    hessian = scipy.sparse.block_diag([(reference_time / T) ** 7 * q for T in times])
    at_start = [_falling(k, r) * (k == r) for r in range(5)]          # d^r/ds^r s^k at s = 0
    at_end = [_falling(k, r) for r in range(5)]                        # at s = 1
    rows: List[Tuple[int, np.ndarray]] = []     # (first column, 8 or 16 entries)
    rhs: List[np.ndarray] = []
    for i in range(n):                           # positions at both ends of each segment
        rows.append((i * size, at_start[0]))
        rhs.append(values[i])
        rows.append((i * size, at_end[0]))
        rhs.append(values[i + 1])
    for i in range(1, n):                        # continuity of derivatives 1 .. 4
        for r in range(1, 5):
            scale = min(times[i - 1], times[i]) ** r
            rows.append(((i - 1) * size, np.concatenate(
                [at_end[r] * scale / times[i - 1] ** r, -at_start[r] * scale / times[i] ** r])))
            rhs.append(np.zeros(columns))
    for r in range(1, 4):                        # at rest at both ends
        rows.append((0, at_start[r]))
        rhs.append(np.zeros(columns))
        rows.append(((n - 1) * size, at_end[r]))
        rhs.append(np.zeros(columns))
    data, row_index, column_index = [], [], []
    for row, (first, entries) in enumerate(rows):
        nonzero = np.flatnonzero(entries)
        data.extend(entries[nonzero])
        row_index.extend([row] * nonzero.size)
        column_index.extend(first + nonzero)
    unknowns = n * size
    constraints = scipy.sparse.csc_matrix((data, (row_index, column_index)),
                                          shape=(len(rows), unknowns))
    kkt = scipy.sparse.bmat([[hessian, constraints.T], [constraints, None]], format="csc")
    b = np.vstack([np.zeros((unknowns, columns)), np.array(rhs)])
    # Equilibrated (symmetric scaling by the rows' largest entries, a few Ruiz sweeps), factored
    # once, refined twice against the unscaled system.
    scaling = np.ones(kkt.shape[0])
    for _ in range(4):
        largest = abs(scipy.sparse.diags(scaling) @ kkt @ scipy.sparse.diags(scaling)).max(axis=1)
        scaling /= np.sqrt(largest.toarray().ravel())
    d = scipy.sparse.diags(scaling)
    try:
        lu = scipy.sparse.linalg.splu((d @ kkt @ d).tocsc())
    except RuntimeError as exc:   # "Factor is exactly singular"
        raise ScenarioError(f"minimum snap: the KKT system is singular ({exc})") from None
    solution = np.zeros_like(b)
    for _ in range(3):
        solution += scaling[:, None] * lu.solve(scaling[:, None] * (b - kkt @ solution))
    a = solution[:unknowns].reshape(n, size, columns)
    # The solution must hit its waypoints when evaluated (it misses them only when the times are so
    # disparate that the pieces' coefficients cancel beyond double precision).
    miss = max(float(np.max(np.abs(a[:, 0, :] - values[:-1]))),
               float(np.max(np.abs(a.sum(axis=1) - values[1:]))))
    scale = max(1.0, float(np.max(np.abs(values))))
    if not np.all(np.isfinite(a)) or miss > 1e-9 * scale:
        raise ScenarioError(f"minimum snap: the polynomial misses its waypoints by {miss:.3g} "
                            f"(segment times {times.min():.3g} .. {times.max():.3g} s are too "
                            f"disparate; give times in proportion to the distances)")
    return a


def minimum_snap(waypoints: Any, segment_times: Any = None, speed: Any = None,
                 yaw: Any = None) -> Piecewise:
    """The minimum-snap polynomial through waypoints (m, 3), m >= 2: degree-7 pieces between
    consecutive waypoints, position at every waypoint, velocity .. snap continuous at the interior
    waypoints (5th and 6th derivatives come out continuous as the optimum's natural conditions),
    velocity, acceleration and jerk zero at both ends.

    segment_times: the m - 1 durations (s), or speed (m/s): each segment takes distance / speed
    (speed is the average along a segment), at least MIN_SEGMENT_TIME. yaw: None (0), one number
    (constant), or m waypoint yaws (rad, taken as given, not wrapped) interpolated by the same
    minimum-snap problem with the same times (yaw rate, acceleration, jerk zero at both ends)."""
    points = _finite_array("waypoints", waypoints)
    if points.ndim != 2 or points.shape[1] != 3 or points.shape[0] < 2:
        raise ScenarioError(f"waypoints: must be m >= 2 points of x, y, z (an (m, 3) array), "
                            f"got shape {points.shape}")
    m = points.shape[0]
    times = _segment_times(points, segment_times, speed)
    yaw_waypoints = None
    constant_yaw = 0.0
    if yaw is not None:
        yaws = _finite_array("yaw", yaw)
        if yaws.ndim == 0:
            constant_yaw = float(yaws)
        elif yaws.shape == (m,):
            yaw_waypoints = yaws
        else:
            raise ScenarioError(f"yaw: one number or one per waypoint ({m}), got shape "
                                f"{yaws.shape}")
    values = points if yaw_waypoints is None else np.column_stack([points, yaw_waypoints])
    a = _minimum_snap_normalised(values, times)
    n, size = times.size, MINIMUM_SNAP_DEGREE + 1
    local = a / (times[:, None, None] ** np.arange(size)[None, :, None])   # c_k = a_k / T^k
    coefficients = np.zeros((n, 4, size))
    coefficients[:, :3, :] = np.transpose(local[:, :, :3], (0, 2, 1))
    if yaw_waypoints is not None:
        coefficients[:, 3, :] = local[:, :, 3]
    else:
        coefficients[:, 3, 0] = constant_yaw
    breaks = np.concatenate([[0.0], np.cumsum(times)])
    return Piecewise(breaks, coefficients, MINIMUM_SNAP_DEGREE)


# --------------------------------------------------------------------------------------------
# A spline fitted to a file of samples
# --------------------------------------------------------------------------------------------

def _read_samples(path: str) -> Tuple[np.ndarray, np.ndarray, List[int]]:
    """t (m,), values (m, 3 or 4) and the line of each row, or a one-line ScenarioError."""
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise ScenarioError(f"{path}:{line}: not UTF-8 text (byte {exc.start})") from None
    lines = [(number, line.strip()) for number, line in enumerate(text.splitlines(), 1)
             if line.strip()]
    if not lines:
        raise ScenarioError(f"{path}: empty; expected a header 't,x,y,z' (or 't,x,y,z,psi') "
                            f"and rows")
    header_line, header = lines[0]
    columns = tuple(cell.strip() for cell in header.split(","))
    if columns not in FILE_COLUMNS:
        try:
            [float(cell) for cell in columns]
            what = "missing header"
        except ValueError:
            what = "wrong header"
        raise ScenarioError(f"{path}:{header_line}: {what}: the first line must be 't,x,y,z' or "
                            f"'t,x,y,z,psi', got {header!r}")
    rows, numbers = [], []
    for number, line in lines[1:]:
        cells = [cell.strip() for cell in line.split(",")]
        if len(cells) != len(columns):
            raise ScenarioError(f"{path}:{number}: {len(cells)} cells, expected {len(columns)} "
                                f"({','.join(columns)})")
        row = []
        for name, cell in zip(columns, cells):
            try:
                value = float(cell)
            except ValueError:
                raise ScenarioError(f"{path}:{number}: column {name}: {cell!r} is not a "
                                    f"number") from None
            if not math.isfinite(value):
                raise ScenarioError(f"{path}:{number}: column {name}: {cell!r} is not finite")
            row.append(value)
        if rows and not row[0] > rows[-1][0]:
            raise ScenarioError(f"{path}:{number}: t = {cells[0]} does not increase (line "
                                f"{numbers[-1]} has t = {rows[-1][0]!r})")
        rows.append(row)
        numbers.append(number)
    if len(rows) < FILE_DEGREE + 1:
        raise ScenarioError(f"{path}: {len(rows)} data rows; a quintic spline needs at least "
                            f"{FILE_DEGREE + 1}")
    data = np.array(rows)
    return data[:, 0], data[:, 1:], numbers


def fit_file(path: str, smoothing: float = DEFAULT_SMOOTHING) -> Piecewise:
    """A quintic spline (continuous derivatives up to snap) through the samples of a CSV file
    't,x,y,z[,psi]' (a header line naming the columns, then one row per sample, t strictly
    increasing, at least 6 rows).

    The times are shifted so that the first row is t = 0 (the path starts with the flight; a file
    with absolute times needs no editing). psi is unwrapped (a yaw that crosses +-pi in the file is
    one smooth turn) and is 0 when the file has no psi column. smoothing: the standard deviation of
    the noise in the samples (m for x, y, z and rad for psi); the spline is FITPACK's smoothing
    spline (scipy.interpolate.splprep, one knot vector for all axes) with a residual sum of
    squares of rows * axes * smoothing^2. smoothing = 0 interpolates every sample exactly
    (scipy.interpolate.make_interp_spline, k = 5). After the last sample the reference holds the
    last point, so a file that does not end at rest steps its velocity to zero there."""
    if isinstance(smoothing, bool) or not isinstance(smoothing, (int, float, np.floating,
                                                                   np.integer)) \
            or not math.isfinite(float(smoothing)) or smoothing < 0:
        raise ScenarioError(f"smoothing = {smoothing!r}: must be a finite number >= 0 (the "
                            f"noise standard deviation of the samples, m)")
    t, values, _ = _read_samples(os.fspath(path))
    t = t - t[0]
    has_yaw = values.shape[1] == 4
    if has_yaw:
        values = values.copy()
        values[:, 3] = np.unwrap(values[:, 3])
    k = FILE_DEGREE
    if smoothing == 0:
        spline = scipy.interpolate.make_interp_spline(t, values, k=k)
        knots, control = spline.t, [spline.c[:, j] for j in range(values.shape[1])]
    else:
        m, dims = values.shape
        ((knots, control, _), _), _, ier, message = scipy.interpolate.splprep(
            [values[:, j] for j in range(dims)], u=t, k=k, s=m * dims * float(smoothing) ** 2,
            nest=m + k + 1, full_output=True, quiet=True)
        if ier > 0:
            raise ScenarioError(f"{path}: the smoothing spline failed (FITPACK: "
                                f"{' '.join(str(message).split())}); try another smoothing")
        control = [np.asarray(c) for c in control]
    pieces = []
    for c in control:
        ppoly = scipy.interpolate.PPoly.from_spline((knots, c, k))
        keep = np.flatnonzero((np.diff(ppoly.x) > 0) & (ppoly.x[:-1] >= t[0])
                              & (ppoly.x[1:] <= t[-1]))
        pieces.append((ppoly.x[np.append(keep, keep[-1] + 1)], ppoly.c[::-1, keep].T))
    breaks = pieces[0][0]
    coefficients = np.zeros((breaks.size - 1, 4, k + 1))
    for j, (_, c) in enumerate(pieces):
        coefficients[:, j, :] = c
    return Piecewise(breaks, coefficients, k)
