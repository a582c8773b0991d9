"""References: the core's circle and Lissajous against RotorPy 3.0.0, minimum snap (waypoints,
continuity, rest at the ends, optimality), splines fitted to files (derivatives, bad files), and the
core's evaluation of a Piecewise against the NumPy one."""
from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.interpolate
import scipy.linalg

from quadsmc import trajectory
from quadsmc._core import ffi, lib
from quadsmc.schema import ScenarioError
from quadsmc.trajectory import Piecewise, fit_file, minimum_snap

OUTPUTS = ("x", "x_dot", "x_ddot", "x_dddot", "x_ddddot", "yaw", "yaw_dot", "yaw_ddot")


def core_eval(reference, times):
    """The core's setpoints at the times, as RotorPy's flat-output names -> arrays."""
    out = {name: [] for name in OUTPUTS}
    s = ffi.new("qs_setpoint *")
    for t in np.atleast_1d(times):
        lib.qs_reference_eval(reference, float(t), s)
        out["x"].append(list(s.position))
        out["x_dot"].append(list(s.velocity))
        out["x_ddot"].append(list(s.acceleration))
        out["x_dddot"].append(list(s.jerk))
        out["x_ddddot"].append(list(s.snap))
        out["yaw"].append(s.yaw)
        out["yaw_dot"].append(s.yaw_rate)
        out["yaw_ddot"].append(s.yaw_acceleration)
    return {k: np.array(v) for k, v in out.items()}


def circle(center, radius, freq, yaw=0.0):
    r = ffi.new("qs_reference *")
    r.kind = lib.QS_REFERENCE_CIRCLE
    r.center, r.radius, r.frequency, r.yaw = list(center), list(radius), list(freq), yaw
    return r


def lissajous(A, B, a, b, delta, x_offset, y_offset, height, yaw=0.0):
    r = ffi.new("qs_reference *")
    r.kind = lib.QS_REFERENCE_LISSAJOUS
    r.A, r.B, r.a, r.b, r.delta = A, B, a, b, delta
    r.x_offset, r.y_offset, r.height, r.yaw = x_offset, y_offset, height, yaw
    return r


# ---------------------------------------------------------------------------------------------
# Circle and Lissajous against RotorPy 3.0.0
# ---------------------------------------------------------------------------------------------

CIRCLES = [
    (np.array([0.0, 0.0, 0.0]), np.array([1.0, 1.0, 1.0]), np.array([0.2, 0.2, 0.2])),
    (np.array([0.5, -1.0, 1.0]), np.array([1.0, 0.8, 0.0]), np.array([0.2, 0.25, 0.0])),
    (np.array([-2.0, 3.0, 1.5]), np.array([0.3, 2.0, 0.4]), np.array([1.3, 0.07, 0.5])),
]
LISSAJOUS = [
    dict(A=1, B=0.5, a=1, b=2, delta=0, x_offset=0, y_offset=0, height=1),
    dict(A=1.5, B=1.0, a=0.7, b=2.3, delta=0.9, x_offset=-0.3, y_offset=0.4, height=2.0),
]
TIMES = np.concatenate([[0.0], np.linspace(0.013, 47.9, 211)])


def assert_flat_outputs_match(ours, theirs, tolerance):
    for name in OUTPUTS:
        want = np.array([np.asarray(flat[name], dtype=float) for flat in theirs])
        scale = max(1.0, float(np.max(np.abs(want))))
        np.testing.assert_allclose(ours[name], want, rtol=0, atol=tolerance * scale,
                                   err_msg=name)


@pytest.mark.parametrize("center,radius,freq", CIRCLES)
def test_circle_matches_rotorpy(center, radius, freq):
    rotorpy = pytest.importorskip("rotorpy.trajectories.circular_traj",
                                  reason="rotorpy not installed (pip install rotorpy==3.0.0)")
    theirs = rotorpy.ThreeDCircularTraj(center=center, radius=radius, freq=freq)
    ours = core_eval(circle(center, radius, freq), TIMES)
    flats = [theirs.update(t) for t in TIMES]
    # RotorPy 3.0.0 writes the jerk of z = cz + rz sin(w t) as +rz w^3 cos(w t); it is -rz w^3
    # cos(w t) (the core's, checked by finite differences in native/tests/test_reference.c). Every
    # other output agrees; this one agrees up to that sign.
    for flat in flats:
        flat["x_dddot"] = flat["x_dddot"] * np.array([1.0, 1.0, -1.0])
    assert_flat_outputs_match(ours, flats, 1e-12)


@pytest.mark.parametrize("params", LISSAJOUS)
def test_lissajous_matches_rotorpy(params):
    rotorpy = pytest.importorskip("rotorpy.trajectories.lissajous_traj",
                                  reason="rotorpy not installed (pip install rotorpy==3.0.0)")
    theirs = rotorpy.TwoDLissajous(**params)
    ours = core_eval(lissajous(**params), TIMES)
    assert_flat_outputs_match(ours, [theirs.update(t) for t in TIMES], 1e-12)


def test_circle_and_lissajous_keep_their_constant_yaw():
    for r in (circle(*CIRCLES[1], yaw=0.7),
              lissajous(**LISSAJOUS[1], yaw=-1.1)):
        out = core_eval(r, TIMES)
        assert np.all(out["yaw"] == r.yaw)
        assert np.all(out["yaw_dot"] == 0) and np.all(out["yaw_ddot"] == 0)
        assert lib.qs_reference_check(r) == ffi.NULL


def test_setpoint_is_constant():
    r = ffi.new("qs_reference *")
    r.kind = lib.QS_REFERENCE_SETPOINT
    r.position, r.yaw = [1.0, -2.0, 3.0], 0.25
    out = core_eval(r, [0.0, 3.7, 1e4])
    assert np.all(out["x"] == [1.0, -2.0, 3.0]) and np.all(out["yaw"] == 0.25)
    for name in ("x_dot", "x_ddot", "x_dddot", "x_ddddot", "yaw_dot", "yaw_ddot"):
        assert np.all(out[name] == 0)


def test_check_names_the_fault():
    r = ffi.new("qs_reference *")
    r.kind = 9
    assert ffi.string(lib.qs_reference_check(r)) == b"unknown reference kind"


# ---------------------------------------------------------------------------------------------
# Minimum snap
# ---------------------------------------------------------------------------------------------

WAYPOINTS = np.array([[0.0, 0.0, 1.0], [1.0, 0.5, 1.2], [2.0, 2.0, 1.0], [0.5, 3.0, 1.5],
                      [-1.0, 1.0, 1.0]])
TIMES_GIVEN = np.array([1.2, 2.0, 1.5, 2.5])


def local_derivative(p: Piecewise, piece: int, order: int, tau: float) -> np.ndarray:
    """d^order/dt^order of piece `piece` at local time tau, for the 4 axes (a second oracle)."""
    return np.array([np.polynomial.polynomial.polyval(
        tau, np.polynomial.polynomial.polyder(p.coefficients[piece, a], order)) for a in range(4)])


def snap_integral(coefficients: np.ndarray, times: np.ndarray) -> float:
    """sum over pieces of integral_0^T (p'''')^2 dt, exactly, for one axis's local coefficients."""
    P = np.polynomial.polynomial
    total = 0.0
    for c, T in zip(coefficients, times):
        snap = P.polyder(c, 4)
        total += P.polyval(T, P.polyint(P.polymul(snap, snap)))
    return total


def test_minimum_snap_passes_its_waypoints_at_the_breaks():
    p = minimum_snap(WAYPOINTS, segment_times=TIMES_GIVEN, yaw=[0.0, 0.5, 1.5, 1.0, -0.5])
    assert p.degree == 7 and p.coefficients.shape == (4, 4, 8)
    np.testing.assert_allclose(p.breaks, np.concatenate([[0], np.cumsum(TIMES_GIVEN)]))
    at = p.evaluate(p.breaks)
    np.testing.assert_allclose(at[:, :3], WAYPOINTS, atol=1e-12)
    np.testing.assert_allclose(at[:, 3], [0.0, 0.5, 1.5, 1.0, -0.5], atol=1e-12)
    # the left limits too (each piece at its own end)
    for i in range(4):
        np.testing.assert_allclose(local_derivative(p, i, 0, TIMES_GIVEN[i])[:3], WAYPOINTS[i + 1],
                                   atol=1e-12)


def test_minimum_snap_is_continuous_to_the_sixth_derivative():
    """Velocity .. snap continuity is imposed; the 5th and 6th derivatives come out continuous,
    as the minimum's natural (Euler-Lagrange) conditions say: a test of optimality as well."""
    p = minimum_snap(WAYPOINTS, segment_times=TIMES_GIVEN, yaw=[0.0, 0.5, 1.5, 1.0, -0.5])
    for order in range(1, 7):
        scale = max(1.0, float(np.max(np.abs(p.evaluate(np.linspace(0, p.breaks[-1], 400),
                                                        order)))))
        for i in range(1, 4):
            left = local_derivative(p, i - 1, order, TIMES_GIVEN[i - 1])
            right = local_derivative(p, i, order, 0.0)
            np.testing.assert_allclose(left, right, rtol=0, atol=1e-9 * scale,
                                       err_msg=f"derivative {order} at break {i}")


def test_minimum_snap_starts_and_ends_at_rest():
    p = minimum_snap(WAYPOINTS, segment_times=TIMES_GIVEN, yaw=[0.0, 0.5, 1.5, 1.0, -0.5])
    for order in (1, 2, 3):
        np.testing.assert_allclose(local_derivative(p, 0, order, 0.0), 0, atol=1e-11)
        np.testing.assert_allclose(local_derivative(p, 3, order, TIMES_GIVEN[3]), 0, atol=1e-11)


def constraint_matrix(times: np.ndarray) -> np.ndarray:
    """The QP's constraints on one axis's local coefficients (8 per piece), built independently of
    the solver: position at both ends, derivatives 1 .. 4 continuous, 1 .. 3 zero at the ends."""
    n = times.size
    k = np.arange(8)

    def row(order, tau):
        fall = np.array([math.perm(int(j), order) if j >= order else 0 for j in k], dtype=float)
        power = np.where(k >= order, k - order, 0)
        return fall * tau ** power

    rows = []
    for i in range(n):
        for tau in (0.0, times[i]):
            r = np.zeros(8 * n)
            r[8 * i:8 * i + 8] = row(0, tau)
            rows.append(r)
    for i in range(1, n):
        for order in range(1, 5):
            r = np.zeros(8 * n)
            r[8 * (i - 1):8 * i] = row(order, times[i - 1])
            r[8 * i:8 * i + 8] = -row(order, 0.0)
            rows.append(r)
    for order in (1, 2, 3):
        r = np.zeros(8 * n)
        r[:8] = row(order, 0.0)
        rows.append(r)
        r = np.zeros(8 * n)
        r[8 * (n - 1):] = row(order, times[-1])
        rows.append(r)
    return np.array(rows)


def test_minimum_snap_is_the_minimum():
    """Moving along the null space of the constraints (feasible directions) never lowers the snap
    integral: the first-order change vanishes and the second-order one is positive."""
    p = minimum_snap(WAYPOINTS, segment_times=TIMES_GIVEN)
    null = scipy.linalg.null_space(constraint_matrix(TIMES_GIVEN))
    assert null.shape[1] == 2 * 4 - 2                  # 2n - 2 free directions per axis
    rng = np.random.default_rng(8)
    for axis in range(3):
        c = p.coefficients[:, axis, :].reshape(-1)
        base = snap_integral(c.reshape(4, 8), TIMES_GIVEN)
        for _ in range(20):
            d = null @ rng.standard_normal(null.shape[1])
            d *= 0.01 / np.max(np.abs(d))
            up = snap_integral((c + d).reshape(4, 8), TIMES_GIVEN)
            down = snap_integral((c - d).reshape(4, 8), TIMES_GIVEN)
            assert up > base and down > base
            assert abs(up - down) <= 1e-7 * (up + down - 2 * base) + 1e-12 * base


def test_minimum_snap_equals_the_complete_septic_spline():
    """The minimiser of the snap integral through the waypoints with velocity, acceleration and jerk
    given at the ends is the complete interpolating spline of degree 7 (de Boor): an independent
    solver (B-splines) gives the same curve."""
    p = minimum_snap(WAYPOINTS, segment_times=TIMES_GIVEN)
    rest = [(1, np.zeros(3)), (2, np.zeros(3)), (3, np.zeros(3))]
    spline = scipy.interpolate.make_interp_spline(p.breaks, WAYPOINTS, k=7, bc_type=(rest, rest))
    t = np.linspace(0, p.breaks[-1], 777)
    for order in range(5):
        want = spline(t, order)
        scale = max(1.0, float(np.max(np.abs(want))))
        np.testing.assert_allclose(p.evaluate(t, order)[:, :3], want, rtol=0, atol=1e-9 * scale)


def test_minimum_snap_times_from_speed():
    p = minimum_snap(WAYPOINTS, speed=2.0, yaw=0.4)
    distance = np.linalg.norm(np.diff(WAYPOINTS, axis=0), axis=1)
    np.testing.assert_allclose(np.diff(p.breaks), distance / 2.0)
    np.testing.assert_allclose(p.evaluate(p.breaks)[:, :3], WAYPOINTS, atol=1e-12)
    assert np.all(p.coefficients[:, 3, 0] == 0.4) and np.all(p.coefficients[:, 3, 1:] == 0)
    # a short hop gets the stated minimum time
    short = minimum_snap([[0, 0, 0], [0.001, 0, 0], [1, 0, 0]], speed=1.0)
    np.testing.assert_allclose(np.diff(short.breaks), [trajectory.MIN_SEGMENT_TIME, 0.999])


def test_minimum_snap_two_waypoints_is_the_rest_to_rest_septic():
    """One segment: the polynomial with p(0) = 0, p(T) = 1 and derivatives 1 .. 3 zero at both ends,
    p(s) = 35 s^4 - 84 s^5 + 70 s^6 - 20 s^7 on s = t / T."""
    p = minimum_snap([[0, 0, 0], [2, -1, 0.5]], segment_times=[2.0])
    s = np.linspace(0, 1, 51)
    shape = 35 * s ** 4 - 84 * s ** 5 + 70 * s ** 6 - 20 * s ** 7
    np.testing.assert_allclose(p.evaluate(2.0 * s)[:, :3], np.outer(shape, [2, -1, 0.5]),
                               atol=1e-13)


@pytest.mark.parametrize("kwargs,needle", [
    (dict(waypoints=[[0, 0, 0]], speed=1.0), "m >= 2"),
    (dict(waypoints=[[0, 0], [1, 1]], speed=1.0), "shape (2, 2)"),
    (dict(waypoints=[[0, 0, 0], [1, np.nan, 0]], speed=1.0), "finite"),
    (dict(waypoints=[[0, 0, 0], [1, "a", 0]], speed=1.0), "numbers"),
    (dict(waypoints=WAYPOINTS), "exactly one of segment_times and speed"),
    (dict(waypoints=WAYPOINTS, segment_times=TIMES_GIVEN, speed=1.0), "exactly one"),
    (dict(waypoints=WAYPOINTS, segment_times=[1, 2, 3]), "3 values for 4 segments"),
    (dict(waypoints=WAYPOINTS, segment_times=[1, 2, 0, 3]), "> 0"),
    (dict(waypoints=WAYPOINTS, segment_times=[1, 2, -1, 3]), "> 0"),
    (dict(waypoints=WAYPOINTS, segment_times=[1, 2, np.inf, 3]), "finite"),
    (dict(waypoints=WAYPOINTS, speed=0.0), "speed = 0.0"),
    (dict(waypoints=WAYPOINTS, speed=-1.0), "speed"),
    (dict(waypoints=WAYPOINTS, speed=np.nan), "speed"),
    (dict(waypoints=WAYPOINTS, speed="fast"), "speed"),
    (dict(waypoints=[[0, 0, 0], [1, 0, 0], [1, 0, 0]], speed=1.0), "waypoints 1 and 2 are the same"),
    (dict(waypoints=WAYPOINTS, speed=1.0, yaw=[0, 1]), "one per waypoint (5)"),
    (dict(waypoints=WAYPOINTS, speed=1.0, yaw=np.inf), "finite"),
    (dict(waypoints=[[0, 0, 0], [1, 0, 0], [2, 0, 0]], segment_times=[1e-4, 1e4]), "disparate"),
])
def test_minimum_snap_rejects_bad_input(kwargs, needle):
    with pytest.raises(ScenarioError) as info:
        minimum_snap(**kwargs)
    message = str(info.value)
    assert needle in message and "\n" not in message


def test_repeated_waypoints_are_fine_with_given_times():
    p = minimum_snap([[0, 0, 0], [1, 0, 0], [1, 0, 0], [2, 0, 0]], segment_times=[1, 1, 1])
    np.testing.assert_allclose(p.evaluate(p.breaks)[:, 0], [0, 1, 1, 2], atol=1e-12)


# ---------------------------------------------------------------------------------------------
# Files
# ---------------------------------------------------------------------------------------------

W_CIRCLE = 2 * np.pi * 0.2


def circle_truth(t, order):
    """RotorPy's circle (r 1 m, 0.2 Hz, z = 1 + 0.3 sin(2 w t)) with psi = 0.5 sin(w t)."""
    w, w2 = W_CIRCLE, 2 * W_CIRCLE
    c = [np.cos, lambda a: -np.sin(a), lambda a: -np.cos(a), np.sin, np.cos][order]
    s = [np.sin, np.cos, lambda a: -np.sin(a), lambda a: -np.cos(a), np.sin][order]
    return np.stack([w ** order * c(w * t), w ** order * s(w * t),
                     (order == 0) + 0.3 * w2 ** order * s(w2 * t),
                     0.5 * w ** order * s(w * t)], axis=-1)


def write_csv(path, t, values, header="t,x,y,z,psi"):
    lines = [header] + [",".join(repr(float(v)) for v in (ti, *row)) for ti, row in zip(t, values)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_fit_file_interpolates_exact_samples(tmp_path):
    """Exact samples at 100 Hz, interpolated (smoothing = 0): derivatives within these tolerances
    relative to each's amplitude (2 w)^order: 1e-12, 1e-10, 1e-8, 1e-6, 1e-4 for orders 0 .. 4."""
    t = np.arange(0, 1001) * 0.01 + 5.0             # starts at 5 s: shifted to 0
    path = write_csv(tmp_path / "circle.csv", t, circle_truth(t - 5.0, 0))
    p = fit_file(path, smoothing=0)
    assert p.degree == 5 and p.breaks[0] == 0 and abs(p.breaks[-1] - 10.0) < 1e-12
    tt = np.linspace(0.5, 9.5, 601)
    for order, tol in enumerate((1e-12, 1e-10, 1e-8, 1e-6, 1e-4)):
        err = np.max(np.abs(p.evaluate(tt, order) - circle_truth(tt, order)))
        assert err <= tol * (2 * W_CIRCLE) ** order, (order, err)


def test_fit_file_smooths_noisy_samples(tmp_path):
    """Samples with 1 mm (1 mrad) noise at 100 Hz, the default smoothing (1e-3): over the inner 8 s,
    position within 2 mm, velocity 1 cm/s, acceleration 6 cm/s^2, jerk 0.5 m/s^3 (the worst of ten
    seeds: 0.9 mm, 5.4 mm/s, 3.6 cm/s^2, 0.27 m/s^3); the interpolation of the same samples is off
    by more than 1 m/s^2 (last line)."""
    rng = np.random.default_rng(12)
    t = np.arange(0, 1001) * 0.01
    noisy = circle_truth(t, 0) + 1e-3 * rng.standard_normal((t.size, 4))
    path = write_csv(tmp_path / "noisy.csv", t, noisy)
    p = fit_file(path)
    tt = np.linspace(1.0, 9.0, 801)
    for order, tol in enumerate((2e-3, 1e-2, 6e-2, 0.5)):
        err = np.max(np.abs(p.evaluate(tt, order) - circle_truth(tt, order)))
        assert err <= tol, (order, err)
    rough = fit_file(path, smoothing=0)
    assert np.max(np.abs(rough.evaluate(tt, 2) - circle_truth(tt, 2))) > 1.0


def test_fit_file_unwraps_yaw_and_defaults_it(tmp_path):
    t = np.arange(0, 301) * 0.01
    yaw = 3.0 + 0.5 * t                               # crosses pi: written wrapped to (-pi, pi]
    wrapped = np.angle(np.exp(1j * yaw))
    values = np.column_stack([t, 0 * t, 0 * t + 1, wrapped])
    p = fit_file(write_csv(tmp_path / "yaw.csv", t, values), smoothing=0)
    np.testing.assert_allclose(p.evaluate(t)[:, 3], yaw, atol=1e-9)
    np.testing.assert_allclose(p.evaluate(t[5:-5], 1)[:, 3], 0.5, atol=1e-6)
    p = fit_file(write_csv(tmp_path / "noyaw.csv", t, values[:, :3], header="t,x,y,z"))
    assert np.all(p.coefficients[:, 3, :] == 0)


BAD_FILES = [
    (b"t,x,y,z\n0,0,0,0\n1,1,\xff,0\n", ":3: not UTF-8"),
    (b"", ": empty"),
    (b"0,0,0,0\n1,1,1,1\n", ":1: missing header"),
    (b"time,x,y,z\n0,0,0,0\n", ":1: wrong header"),
    (b"t,x,y\n0,0,0\n", ":1: wrong header"),
    (b"t,x,y,z\n0,0,0,0\n0.1,0,abc,0\n", ":3: column y: 'abc' is not a number"),
    (b"t,x,y,z\n0,0,0,0\n0.1,0,nan,0\n", ":3: column y: 'nan' is not finite"),
    (b"t,x,y,z\n0,0,0,0\n0.1,inf,0,0\n", ":3: column x: 'inf' is not finite"),
    (b"t,x,y,z\n0,0,0,0\n0.1,0,0\n", ":3: 3 cells, expected 4"),
    (b"t,x,y,z\n0,0,0,0\n0.2,0,0,0\n0.2,0,0,0\n", ":4: t = 0.2 does not increase"),
    (b"t,x,y,z\n0,0,0,0\n0.2,0,0,0\n0.1,0,0,0\n", ":4: t = 0.1 does not increase"),
    (b"t,x,y,z\n" + b"".join(b"%d,0,0,0\n" % i for i in range(5)), ": 5 data rows"),
]


@pytest.mark.parametrize("content,needle", BAD_FILES)
def test_fit_file_rejects_bad_files(tmp_path, content, needle):
    path = tmp_path / "bad.csv"
    path.write_bytes(content)
    with pytest.raises(ScenarioError) as info:
        fit_file(path)
    message = str(info.value)
    assert message.startswith(str(path)) and needle in message and "\n" not in message


def test_fit_file_rejects_a_missing_file_and_bad_smoothing(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read"):
        fit_file(tmp_path / "absent.csv")
    path = write_csv(tmp_path / "ok.csv", np.arange(10.0), np.zeros((10, 3)), header="t,x,y,z")
    for bad in (-1.0, np.nan, "much", True):
        with pytest.raises(ScenarioError, match="smoothing"):
            fit_file(path, smoothing=bad)


def test_fit_file_accepts_blank_lines_spaces_and_a_bom(tmp_path):
    rows = "\n".join(f" {i * 0.1:.1f} , {i},0, 1 " for i in range(8))
    path = tmp_path / "loose.csv"
    path.write_bytes(("\ufefft, x ,y,z\n\n" + rows + "\n\n").encode("utf-8"))
    p = fit_file(path, smoothing=0)
    np.testing.assert_allclose(p.evaluate(np.arange(8) * 0.1)[:, 0], np.arange(8), atol=1e-9)


# ---------------------------------------------------------------------------------------------
# The core evaluates a Piecewise as NumPy does
# ---------------------------------------------------------------------------------------------

def piecewise_cases(tmp_path):
    t = np.arange(0, 401) * 0.01
    values = circle_truth(t, 0)
    yield minimum_snap(WAYPOINTS, segment_times=TIMES_GIVEN, yaw=[0.0, 0.5, 1.5, 1.0, -0.5])
    yield minimum_snap(WAYPOINTS, speed=1.5, yaw=0.3)
    yield fit_file(write_csv(tmp_path / "c.csv", t, values), smoothing=0)
    yield fit_file(write_csv(tmp_path / "c.csv", t, values))


def test_core_evaluates_piecewise_as_numpy(tmp_path):
    for p in piecewise_cases(tmp_path):
        handle = p.to_c()
        assert lib.qs_reference_check(handle.reference) == ffi.NULL
        t = np.concatenate([np.linspace(-1.0, p.breaks[-1] + 1.0, 997), p.breaks,
                            p.breaks[1:-1] - 1e-9])
        ours = core_eval(handle.reference, t)
        for name, axes, order in (("x", slice(0, 3), 0), ("x_dot", slice(0, 3), 1),
                                  ("x_ddot", slice(0, 3), 2), ("x_dddot", slice(0, 3), 3),
                                  ("x_ddddot", slice(0, 3), 4), ("yaw", 3, 0), ("yaw_dot", 3, 1),
                                  ("yaw_ddot", 3, 2)):
            want = p.evaluate(t, order)[:, axes]
            scale = max(1.0, float(np.max(np.abs(want))))
            np.testing.assert_allclose(ours[name], want, rtol=0, atol=1e-12 * scale,
                                       err_msg=name)


def test_to_c_fills_a_struct_in_place_and_holds_the_arrays():
    p = minimum_snap(WAYPOINTS, segment_times=TIMES_GIVEN)
    target = ffi.new("qs_reference *")
    handle = p.to_c(ffi, target)
    assert handle.reference is target and target.kind == lib.QS_REFERENCE_PIECEWISE
    assert target.n_segments == 4 and target.degree == 7
    assert target.breaks == handle.breaks and target.coefficients == handle.coefficients
    assert [target.breaks[i] for i in range(5)] == p.breaks.tolist()
    assert target.coefficients[1 * 4 * 8 + 2 * 8 + 3] == p.coefficients[1, 2, 3]


def test_piecewise_validates_its_arrays():
    good = np.zeros((2, 4, 3))
    for breaks, coefficients, degree, needle in (
            ([0, 1, 2], np.zeros((2, 4, 4)), 2, "shape (2, 4, 4)"),
            ([0, 1], np.zeros((2, 4, 3)), 2, "expected (1, 4, 3)"),
            ([0], np.zeros((0, 4, 3)), 2, "at least 2"),
            ([0, 1, 1], good, 2, "increase"),
            ([0, 1, np.nan], good, 2, "finite"),
            ([0, 1, 2], good, 16, "0 .. 15"),
            ([0, 1, 2], good, 2.0, "integer")):
        with pytest.raises(ScenarioError, match=None) as info:
            Piecewise(np.array(breaks, dtype=float), coefficients, degree)
        assert needle in str(info.value)
    p = Piecewise([0.0, 1.0], np.ones((1, 4, 1)), 0)
    with pytest.raises(ValueError):
        p.breaks[0] = 3.0                                # read-only copies
    np.testing.assert_array_equal(p.evaluate([-1.0, 0.5, 2.0]), np.ones((3, 4)))
    np.testing.assert_array_equal(p.evaluate([-1.0, 0.5, 2.0], 1), np.zeros((3, 4)))
