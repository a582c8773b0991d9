"""Figures 2-5 of the paper from simulated flights, controllers overlaid, SI units."""
from __future__ import annotations

import os
from typing import Dict, Sequence, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .output import atomic_path  # noqa: E402
from .simulate import Result  # noqa: E402

STYLE = {"ftsmc": {"color": "#1f5fa8", "label": "FTSMC", "lw": 1.1, "zorder": 3},
         "ntsmc": {"color": "#d1495b", "label": "NTSMC", "lw": 0.9, "zorder": 2},
         "se3": {"color": "#2a9d55", "label": "SE(3)", "lw": 1.0, "zorder": 2.5},
         "pid": {"color": "#e9a03b", "label": "PID (PX4)", "lw": 1.0, "zorder": 2.4},
         "sta": {"color": "#8e5bb5", "label": "super-twisting", "lw": 0.9, "zorder": 2.3}}
REFERENCE_STYLE = {"color": "0.25", "ls": "--", "lw": 1.0, "label": "reference"}

# figure number -> (file stem, panels: (column, axis label, reference attribute or None), caption)
FIGURES: Dict[int, Tuple[str, Sequence[Tuple[str, str, str]], str]] = {
    2: ("fig2", (("y", "y [m]", "y_d"), ("x", "x [m]", "x_d"), ("z", "z [m]", "z_d")),
        "Position: (a) y, (b) x, (c) altitude z"),
    3: ("fig3", (("phi", r"roll $\phi$ [rad]", None), ("theta", r"pitch $\theta$ [rad]", None),
                 ("psi", r"yaw $\psi$ [rad]", "psi_d")),
        "Attitude: (a) roll, (b) pitch, (c) yaw"),
    4: ("fig4", (("tau_phi", r"$\tau_\phi$ [rad/s$^2$]", None),
                 ("tau_theta", r"$\tau_\theta$ [rad/s$^2$]", None),
                 ("tau_psi", r"$\tau_\psi$ [rad/s$^2$]", None)),
        "Torque inputs: (a) roll, (b) pitch, (c) yaw"),
    5: ("fig5", (("u", "thrust u [N]", None),), "Total thrust u"),
}


def envelope(t: np.ndarray, y: np.ndarray, buckets: int = 1500) -> Tuple[np.ndarray, np.ndarray]:
    """Min-max decimation for drawing: per bucket of consecutive samples, its minimum and maximum
    in time order. At the figure's resolution (under 1000 px wide) the drawn envelope of a
    chattering signal is the same as with every sample, at a fraction of the rendering time."""
    n = len(t)
    if n <= 4 * buckets:
        return t, y
    size = n // buckets
    m = size * buckets
    tb, yb = t[:m].reshape(buckets, size), y[:m].reshape(buckets, size)
    i_min, i_max = yb.argmin(axis=1), yb.argmax(axis=1)
    first = np.minimum(i_min, i_max)
    second = np.maximum(i_min, i_max)
    rows = np.arange(buckets)
    td = np.column_stack((tb[rows, first], tb[rows, second])).ravel()
    yd = np.column_stack((yb[rows, first], yb[rows, second])).ravel()
    return np.concatenate((td, t[m:])), np.concatenate((yd, y[m:]))


CHATTER_RATE = 100.0   # sign changes per second above which a series is drawn as a band
DENSE_CHANGES = 300    # ... or this many over the panel: an oscillation the width cannot show
ZOOM_S = 0.02          # s: the inset's window of a series switching at the control rate
ZOOM_CHANGES = 12      # a slower oscillation's inset shows about this many sign changes
# what makes a panel the same for both controllers: the laws they share (docs/paper-notes.md)
SHARED_LAW = {"z": "altitude law, eqs. (2)-(3)", "psi": "yaw law, eq. (4)",
              "tau_psi": "yaw law, eq. (4)", "u": "altitude law, eqs. (2)-(3)"}


def _offset(res: Result, column: str) -> float:
    """What a series switches about: the hover thrust m g for the thrust (the true plant's mass,
    as the core's input metrics take it), else 0."""
    if column != "u":
        return 0.0
    sc = res.scenario
    mass = sc.vehicle.mass if sc.plant.model == "rigid-body" else sc.plant.m
    return mass * sc.plant.g


def sign_change_rate(res: Result, column: str) -> float:
    """Sign changes per second of a series (about m g for the thrust)."""
    y = res.column(column) - _offset(res, column)
    duration = max(float(res.t[-1] - res.t[0]), 1e-9)
    return np.count_nonzero(np.diff(np.sign(y)) != 0) / duration


def switches(res: Result, column: str) -> bool:
    """Whether a series switches sign faster than a line can show: faster than CHATTER_RATE per
    second (sliding-mode switching at the control rate) or more than DENSE_CHANGES times over
    the flight (a limit cycle of a few hertz over 30 s); either would draw as a block."""
    rate = sign_change_rate(res, column)
    return rate > CHATTER_RATE or rate * float(res.t[-1] - res.t[0]) > DENSE_CHANGES


def zoom_window(results: Sequence[Result], column: str) -> float:
    """The inset's window: ZOOM_S for switching at the control rate, else about ZOOM_CHANGES sign
    changes of the fastest switching series (at most 2 s)."""
    rate = max(sign_change_rate(res, column) for res in results)
    return ZOOM_S if rate > CHATTER_RATE else float(min(2.0, ZOOM_CHANGES / max(rate, 1e-9)))


def band(t: np.ndarray, y: np.ndarray, buckets: int = 1500, mean_windows: int = 30):
    """What a switching series is made of, for drawing: per bucket of consecutive samples its
    mid time, minimum and maximum (the range the switching spans), and the moving mean of y
    over 1/mean_windows of the series (1 s of a 30 s flight) at the same times: the average
    input the switching produces, without the ripple at the disturbances' frequencies."""
    n = len(t)
    size = max(1, n // buckets)
    m = (n // size) * size
    tb, yb = t[:m].reshape(-1, size), y[:m].reshape(-1, size)
    window = max(1, n // mean_windows)
    cumulative = np.concatenate(([0.0], np.cumsum(y, dtype=np.float64)))
    centre = np.arange(m).reshape(-1, size)[:, size // 2]
    lo = np.clip(centre - window // 2, 0, n - window)
    mean = (cumulative[lo + window] - cumulative[lo]) / window
    return tb.mean(axis=1), yb.min(axis=1), yb.max(axis=1), mean


COINCIDE = 0.02   # series closer than this fraction of the panel's span hide each other


def _coincide(results: Sequence[Result], column: str) -> "float | None":
    """The largest difference between the first controller's series and the others' when they
    are so close that one line would hide the other (within COINCIDE of the span), else None.
    0.0 means identical sample for sample."""
    first = results[0]
    if len(results) < 2 or any(r.t.shape != first.t.shape or not np.array_equal(r.t, first.t)
                               for r in results[1:]):
        return None
    y0 = first.column(column)
    diff = max(float(np.max(np.abs(r.column(column) - y0))) for r in results[1:])
    span = max(float(np.ptp(r.column(column))) for r in results)
    return diff if diff <= COINCIDE * span or diff == 0.0 else None


def _coincide_note(column: str, ylabel: str, diff: float) -> str:
    law = SHARED_LAW.get(column, "")
    shared = f" (shared {law})" if law else ""
    if diff == 0.0:
        return f"identical for both controllers{shared}: NTSMC dashed on top of FTSMC"
    unit = ylabel.split("[", 1)[1].split("]", 1)[0] if "[" in ylabel else ""
    return (f"FTSMC and NTSMC within {diff:.2g} {unit} of each other{shared}: NTSMC dashed "
            "on top").replace("$", "").replace("^", "").replace("\\", "")


def _draw_series(ax, results: Sequence[Result], column: str, identical: bool,
                 chattering: Sequence[bool]) -> None:
    """Each controller's line; a switching series (chattering[k]) as its range (a band) and its
    moving mean; a series identical to the first drawn dashed on top of it, so that both show."""
    for k, (res, chatter) in enumerate(zip(results, chattering)):
        style = dict(STYLE[res.controller])
        duplicate = identical and k > 0
        if duplicate:
            style.update(ls=(0, (4, 3)), lw=1.4, zorder=4)
        y = res.column(column)
        if chatter:
            tc, lo, hi, mean = band(res.t, y, buckets=300)
            window = (res.t[-1] - res.t[0]) / 30
            if not duplicate:
                ax.fill_between(tc, lo, hi, color=style["color"], alpha=0.18, lw=0,
                                label=f"{style['label']}: range of the switching", zorder=1)
            ax.plot(tc, mean, **{**style, "label": f"{style['label']}: mean over {window:.3g} s"})
        else:
            ax.plot(*envelope(res.t, y), **style)


def _chatter_inset(ax, results: Sequence[Result], column: str, ylabel: str,
                   identical: bool) -> None:
    """A zoom_window at mid-run, step-drawn and labelled, so that the switching shows."""
    t0 = 0.5 * results[0].t[-1]
    zoom = zoom_window(results, column)
    inset = ax.inset_axes([0.57, 0.56, 0.41, 0.33])
    for k, res in enumerate(results):
        mask = (res.t >= t0) & (res.t <= t0 + zoom)
        extra = {"ls": (0, (3, 2)), "lw": 1.1} if identical and k > 0 else {"lw": 0.8}
        inset.step(1e3 * (res.t[mask] - t0), res.column(column)[mask], where="post",
                   color=STYLE[res.controller]["color"], **extra)
    window = f"{1e3 * zoom:.3g} ms" if zoom < 0.1 else f"{zoom:.2g} s"
    inset.set_title(f"the switching, {window} from t = {t0:g} s", fontsize=7, pad=2)
    inset.set_xlabel(f"t - {t0:g} s [ms]", fontsize=6, labelpad=1)
    inset.set_ylabel(ylabel, fontsize=6, labelpad=1)
    inset.tick_params(labelsize=6, pad=1)
    inset.grid(True, lw=0.3, alpha=0.5)


def _robust_limits(values: Sequence[np.ndarray]) -> Tuple[float, float]:
    """Axis limits that show the bulk of a chattering signal: the 0.2-99.8 percentile range of
    every series, padded. Spikes beyond are clipped and the panel says so."""
    lo = min(np.percentile(v, 0.2) for v in values)
    hi = max(np.percentile(v, 99.8) for v in values)
    pad = 0.08 * (hi - lo if hi > lo else max(abs(hi), 1.0))
    return lo - pad, hi + pad


def figure(number: int, results: Sequence[Result], title_suffix: str = ""):
    """One of Figures 2-5 as a matplotlib Figure."""
    stem, panels, caption = FIGURES[number]
    height = 2.3 * len(panels) + 0.6
    fig, axes = plt.subplots(len(panels), 1, figsize=(7.2, height), sharex=True, squeeze=False)
    for k, (ax, (column, ylabel, ref)) in enumerate(zip(axes[:, 0], panels)):
        series = [res.column(column) for res in results]
        coincide = _coincide(results, column)
        identical = coincide is not None
        scales = [float(np.percentile(np.abs(y), 99.5)) for y in series]
        symlog = len(series) > 1 and min(scales) > 0 and max(scales) > 20 * min(scales)
        # a block of switching becomes a band and its mean, except beside a series orders of
        # magnitude larger (symlog), where the smaller one shows as a line
        chattering = [column != "u" and not symlog and switches(res, column) for res in results]
        chatter = any(chattering)
        _draw_series(ax, results, column, identical, chattering)
        if ref is not None:   # the recorded reference: a line for a set-point, else the path
            first = results[0]
            ax.plot(*envelope(first.t, first.column(ref)), **REFERENCE_STYLE)
        if symlog:
            # series of very different size (a chattering cascade beside a smooth law): symlog
            # keeps both readable, linear up to the smaller one's scale
            ax.set_yscale("symlog", linthresh=10.0 ** np.ceil(np.log10(min(scales))))
            ylabel += " (symlog)"
        elif chatter:  # room above the band for the inset that shows the switching
            lo = min(float(y.min()) for y in series)
            hi = max(float(y.max()) for y in series)
            span = hi - lo if hi > lo else 1.0
            ax.set_ylim(lo - 0.08 * span, hi + 1.3 * span)
        else:
            full = (min(float(y.min()) for y in series), max(float(y.max()) for y in series))
            lo, hi = _robust_limits(series)
            if full[0] < lo or full[1] > hi:
                ax.set_ylim(lo, hi)
                ax.text(0.99, 0.03, f"clipped; full range [{full[0]:.3g}, {full[1]:.3g}]",
                        transform=ax.transAxes, ha="right", va="bottom", fontsize=7,
                        color="0.35")
        if chatter:
            _chatter_inset(ax, results, column, ylabel, identical)
        ax.set_ylabel(ylabel)
        ax.grid(True, lw=0.4, alpha=0.6)
        title = f"({'abc'[k]})" if len(panels) > 1 else ""
        if identical:
            title += "  " + _coincide_note(column, ylabel, coincide)
        if title:
            ax.set_title(title.strip(), loc="left", fontsize=9 if len(title) < 5 else 8)
        ax.legend(loc="upper left" if chatter else "best", fontsize=7 if chatter else 8,
                  framealpha=0.85)
    axes[-1, 0].set_xlabel("time [s]")
    axes[-1, 0].set_xlim(results[0].t[0], max(r.t[-1] for r in results))
    fig.suptitle(f"Figure {number}. {caption}{title_suffix}", fontsize=10)
    # fixed margins in inches (tight_layout costs more than the drawing itself)
    fig.subplots_adjust(left=0.95 / 7.2, right=1 - 0.15 / 7.2, bottom=0.55 / height,
                        top=1 - 0.6 / height, hspace=0.3)
    return fig


def save_figures(results: Sequence[Result], out_dir: str, suffix: str = "",
                 title_suffix: str = "") -> Dict[int, str]:
    """Figures 2-5 as PNG files figN{suffix}.png in out_dir; returns their paths."""
    paths = {}
    for number, (stem, _, _) in FIGURES.items():
        fig = figure(number, results, title_suffix)
        path = os.path.join(out_dir, f"{stem}{suffix}.png")
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=130, format="png")
        plt.close(fig)
        paths[number] = path
    return paths
