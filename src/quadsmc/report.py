"""report.md: the comparison table, the paper's claims beside the measured values, what the
literal readings do, and the NTSMC gain study. Every number comes from the runs passed in;
every verdict is computed from them by the rule stated beside it."""
from __future__ import annotations

from typing import Dict, List, Optional, Sequence, Tuple

from . import __version__
from .analysis import convergence_time, max_abs_after, steady_rms
from .scenario import Scenario
from .simulate import Result

ATTITUDE_TOLERANCE = 0.01   # rad: an angle has converged once |angle| stays below this
STEADY_FROM = 20.0          # s: start of the window for steady-state errors
HOLD_FROM = 15.0            # s: the check, x, y, z within 2 % of their steps from here on


def _f(v: Optional[float], digits: int = 3) -> str:
    if v is None:
        return "never"
    return f"{v:.{digits}g}" if abs(v) < 1e4 else f"{v:.3e}"


def _s(v: Optional[float]) -> str:
    return "never" if v is None else f"{v:.2f} s"


def comparison_table(results: Dict[str, Result]) -> str:
    names = list(results)
    lines = ["| axis | metric | " + " | ".join(n.upper() for n in names) + " |",
             "|---|---|" + "---|" * len(names)]
    for axis in ("x", "y", "z", "psi"):
        for key, label in (("settling_time_2pct", "settling 2 % [s]"),
                           ("settling_time_5pct", "settling 5 % [s]"),
                           ("overshoot_pct", "overshoot [%]"), ("iae", "IAE"),
                           ("itae", "ITAE"), ("rmse", "RMSE"),
                           ("final_error", "final error")):
            row = [_f(results[n].metrics[axis][key]) for n in names]
            lines.append(f"| {axis} | {label} | " + " | ".join(row) + " |")
    for control in ("u", "tau_theta", "tau_phi", "tau_psi"):
        for key, label in (("effort", "effort"), ("total_variation", "total variation"),
                           ("sign_changes_per_s", "sign changes per s")):
            row = [_f(results[n].metrics["controls"][control][key]) for n in names]
            lines.append(f"| {control} | {label} | " + " | ".join(row) + " |")
    return "\n".join(lines)


def _attitude_time(res: Result, name: str) -> Optional[float]:
    return convergence_time(res.t, res.column(name), 0.0, ATTITUDE_TOLERANCE)


def _about(measured: Optional[float], claimed: float) -> str:
    """'agrees' when within 25 % of the claimed time."""
    if measured is None:
        return "does not agree (never converges)"
    return "agrees" if abs(measured - claimed) <= 0.25 * claimed else "does not agree"


def claims_table(sc: Scenario, results: Dict[str, Result]) -> str:
    ft, nt = results["ftsmc"], results["ntsmc"]
    rows: List[Tuple[str, str, str]] = []
    roll = _attitude_time(ft, "phi")
    rows.append(("FTSMC roll converges in about 12 s (Fig. 3a)",
                 f"roll within {ATTITUDE_TOLERANCE} rad from {_s(roll)}; y within 2 % from "
                 f"{_s(ft.metrics['y']['settling_time_2pct'])}", _about(roll, 12.0)))
    pitch = _attitude_time(ft, "theta")
    rows.append(("FTSMC pitch converges in about 10 s (Fig. 3b)",
                 f"pitch within {ATTITUDE_TOLERANCE} rad from {_s(pitch)}; x within 2 % from "
                 f"{_s(ft.metrics['x']['settling_time_2pct'])}", _about(pitch, 10.0)))
    npitch = _attitude_time(nt, "theta")
    amp = max_abs_after(nt.t, nt.column("theta"), 0.0, STEADY_FROM)
    rows.append(("NTSMC pitch converges in about 18 s (Fig. 3b)",
                 f"pitch within {ATTITUDE_TOLERANCE} rad from {_s(npitch)}; |theta| <= "
                 f"{amp:.3g} rad after {STEADY_FROM:.0f} s", _about(npitch, 18.0)))
    lags = []
    for axis in ("x", "y"):
        a, b = ft.metrics[axis]["settling_time_2pct"], nt.metrics[axis]["settling_time_2pct"]
        lags.append(None if a is None or b is None else b - a)
    lag_text = ", ".join(f"{ax}: {_f(l)} s" for ax, l in zip("xy", lags))
    lag_ok = all(l is not None and l > 0 for l in lags)
    rows.append(("NTSMC position lags the FTSMC by a few seconds (Fig. 2)",
                 f"NTSMC minus FTSMC 2 % settling time, {lag_text}",
                 "agrees" if lag_ok else "does not agree (rule: both lags > 0)"))
    tv = {c: sum(r.metrics["controls"][k]["total_variation"] for k in ("tau_theta", "tau_phi"))
          for c, r in results.items()}
    rows.append(("FTSMC chatters less than the NTSMC (Fig. 4)",
                 f"total variation of tau_theta + tau_phi: FTSMC {tv['ftsmc']:.4g}, "
                 f"NTSMC {tv['ntsmc']:.4g} rad/s^2",
                 "agrees" if tv["ftsmc"] < tv["ntsmc"] else "does not agree"))
    rms = {c: max(steady_rms(r.t, r.column(a), getattr(sc.reference, a + "_d"), STEADY_FROM)
                  for a in ("x", "y")) for c, r in results.items()}
    rows.append(("FTSMC rejects the disturbances better than the NTSMC",
                 f"largest x/y RMS error after {STEADY_FROM:.0f} s: FTSMC {rms['ftsmc']:.3g} m, "
                 f"NTSMC {rms['ntsmc']:.3g} m",
                 "agrees" if rms["ftsmc"] < rms["ntsmc"] else "does not agree"))
    worst = max(max_abs_after(ft.t, ft.column(a), getattr(sc.reference, a + "_d"), HOLD_FROM)
                / abs(getattr(sc.reference, a + "_d") - getattr(sc.initial, a))
                for a in ("x", "y", "z"))
    rows.append((f"(this project) FTSMC keeps x, y, z within 2 % of their steps from "
                 f"t = {HOLD_FROM:.0f} s", f"largest error after {HOLD_FROM:.0f} s: "
                 f"{100 * worst:.3g} % of the step", "holds" if worst < 0.02 else "fails"))
    lines = ["| the paper says | measured here | verdict |", "|---|---|---|"]
    lines += [f"| {_cell(a)} | {_cell(b)} | {c} |" for a, b, c in rows]
    return "\n".join(lines)


def _cell(text: str) -> str:
    """Text safe inside a markdown table cell."""
    return text.replace("|", "\\|")


def _outcome(res: Result) -> str:
    if res.failure is not None:
        return _cell(f"leaves the domain at t = {res.failure.time:.3g} s ({res.failure.cause})")
    return "completes"


def readings_table(sc: Scenario, readings: Sequence[Tuple[object, Result]]) -> str:
    lines = ["| reading | outcome | x 2 % [s] | y 2 % [s] | psi 2 % [s] | final x error [m] | "
             "final y error [m] | TV tau_theta + tau_phi |", "|---|---|---|---|---|---|---|---|"]
    for variant, res in readings:
        m = res.metrics
        tv = m["controls"]["tau_theta"]["total_variation"] + \
            m["controls"]["tau_phi"]["total_variation"]
        lines.append(f"| {variant.label} | {_outcome(res)} | "
                     f"{_f(m['x']['settling_time_2pct'])} | {_f(m['y']['settling_time_2pct'])} | "
                     f"{_f(m['psi']['settling_time_2pct'])} | {_f(m['x']['final_error'])} | {_f(m['y']['final_error'])} | {_f(tv)} |")
    return "\n".join(lines)


def sensitivity_table(sensitivity: Sequence[Tuple[float, float, Result]]) -> str:
    lines = ["| beta_x = beta_y | beta_theta = beta_phi | outcome | x 2 % [s] | y 2 % [s] | "
             "IAE x + y | TV tau_theta + tau_phi |", "|---|---|---|---|---|---|---|"]
    for outer, inner, res in sensitivity:
        m = res.metrics
        tv = m["controls"]["tau_theta"]["total_variation"] + \
            m["controls"]["tau_phi"]["total_variation"]
        lines.append(f"| {outer:g} | {inner:g} | {_outcome(res)} | "
                     f"{_f(m['x']['settling_time_2pct'])} | {_f(m['y']['settling_time_2pct'])} | "
                     f"{_f(m['x']['iae'] + m['y']['iae'])} | {_f(tv)} |")
    return "\n".join(lines)


def render_report(sc: Scenario, results: Dict[str, Result],
                  readings: Sequence[Tuple[object, Result]],
                  sensitivity: Sequence[Tuple[float, float, Result]]) -> str:
    n = sc.ntsmc
    return f"""# FTSMC against NTSMC on `{sc.name}`

quadsmc {__version__}. Scenario: {sc.description}. {sc.sim.duration:g} s, controller at
{sc.sim.control_rate_hz:g} Hz with a zero-order hold, plant by RK4 with {sc.sim.substeps}
substep(s) per control period, m = {sc.plant.m:g} kg, g = {sc.plant.g:g} m/s^2. Both controllers
share the altitude law (eqs. 2-3) and the yaw law (eq. 4, `{sc.yaw.law}` form, beta_psi =
{sc.yaw.beta_psi:g}). Readings taken: FTSMC `{sc.ftsmc.reaching_linear_term}` in the linear term of
the reaching law, disturbances `{sc.ftsmc.disturbance}`, pitch law `{sc.ftsmc.pitch_law}`, x sign
`{sc.ftsmc.x_sign}`; NTSMC p/q = {n.p_y:g}/{n.q_y:g} (outer), {n.p_phi:g}/{n.q_phi:g} (inner),
l_g `{n.l_g_mode}` (= {n.l_gy:g}), betas {n.beta_x:g} (outer) and {n.beta_phi:g} (inner), command
filter {n.command_filter_omega:g} rad/s, boundary layer {n.boundary_layer:g}. See
docs/paper-notes.md for why.

Figures: `fig2.png` (x, y, z), `fig3.png` (roll, pitch, yaw), `fig4.png` (torques),
`fig5.png` (thrust). Time series: `ftsmc/timeseries.csv`, `ntsmc/timeseries.csv`; metrics:
`metrics.json`.

## Comparison

Errors are value minus reference; settling times are the first time after which the error stays
below 2 % (5 %) of the step; effort is the integral of the input squared (thrust: of u - m g);
total variation is the sum of |input changes| over the run.

{comparison_table(results)}

## The paper's claims beside the measured values

Attitude convergence: the angle stays within {ATTITUDE_TOLERANCE} rad from then on. "About T s"
agrees when the measured time is within 25 % of T.

{claims_table(sc, results)}

## What the printed readings do

Each row changes one reading (or all of them, the `literal` rows) of the default scenario.

{readings_table(sc, readings)}

## NTSMC gains

Table 1 gives no NTSMC beta. The defaults are beta = {n.beta_x:g} for the position loops and
{n.beta_phi:g} for the attitude loops (ten times faster, for time-scale separation of the
cascade). The grid below shows how the comparison depends on that choice.

{sensitivity_table(sensitivity)}
"""
