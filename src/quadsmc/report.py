"""report.md: the comparison table, the paper's claims beside the measured values, what the
literal readings do, and the NTSMC gain study. Every number comes from the runs passed in;
every verdict is computed from them by the rule stated beside it."""
from __future__ import annotations

from typing import Dict, List, Optional, Sequence, Tuple

from . import __version__
from .analysis import convergence_time, max_abs_after, steady_rms
from .controllers import CONTROLLER_LABELS
from .scenario import Scenario
from .simulate import SETTLING_HOLD_S, Result

ATTITUDE_TOLERANCE = 0.01   # rad: an angle has converged once |angle| stays below this
STEADY_FROM = 20.0          # s: start of the window for steady-state errors
HOLD_FROM = 15.0            # s: the check, x, y, z within 2 % of their steps from here on


def _f(v: Optional[float], digits: int = 3) -> str:
    if v is None:
        return "never"
    return f"{v:.{digits}g}" if abs(v) < 1e4 else f"{v:.3e}"


def _s(v: Optional[float]) -> str:
    return "never" if v is None else f"{v:.2f} s"


def held(metrics: Dict, axis: str, pct: str) -> Optional[float]:
    """The settling time of an axis ("2pct" or "5pct") when it was settled and held (the flag
    settled_PCT of metrics.json), else None: the only settling times the report uses."""
    entry = metrics[axis]
    return entry[f"settling_time_{pct}"] if entry[f"settled_{pct}"] else None


def settling_text(metrics: Dict, axis: str, pct: str, digits: int = 3) -> str:
    """A settling time as the report prints it: the number when settled and held, "not held"
    when the band was entered less than SETTLING_HOLD_S before the end, "never" otherwise."""
    value = held(metrics, axis, pct)
    if value is not None:
        return _f(value, digits)
    return "not held" if metrics[axis][f"settling_time_{pct}"] is not None else "never"


def comparison_table(cases: Dict[str, Dict[str, Result]]) -> str:
    """Every metric, one column per (scenario, controller)."""
    columns = [(case, c) for case, results in cases.items() for c in results]
    rows = []
    for axis in ("x", "y", "z", "psi"):
        for key, label in (("settling_time_2pct", "settling 2 % [s]"),
                           ("settling_time_5pct", "settling 5 % [s]"),
                           ("overshoot_pct", "overshoot [%]"), ("iae", "IAE"),
                           ("itae", "ITAE"), ("rmse", "RMSE"),
                           ("final_error", "final error")):
            rows.append([axis, label] + [
                settling_text(cases[case][c].metrics, axis, key[-4:])
                if key.startswith("settling_time") else _f(cases[case][c].metrics[axis][key])
                for case, c in columns])
    for control in ("u", "tau_theta", "tau_phi", "tau_psi"):
        for key, label in (("effort", "effort"), ("total_variation", "total variation"),
                           ("sign_changes_per_s", "sign changes per s")):
            rows.append([control, label] + [_f(cases[case][c].metrics["controls"][control][key])
                                            for case, c in columns])
    return _table(["axis", "metric"] + [f"{case} {c.upper()}" for case, c in columns], rows)


def _worst_late_error(sc: Scenario, res: Result, t_from: float) -> float:
    """Largest |error| of x, y, z after t_from, as a fraction of each axis's step."""
    return max(max_abs_after(res.t, res.column(a), getattr(sc.reference, a + "_d"), t_from)
               / abs(getattr(sc.reference, a + "_d") - getattr(sc.initial, a))
               for a in ("x", "y", "z"))


def _steady_xy_rms(sc: Scenario, res: Result) -> float:
    return max(steady_rms(res.t, res.column(a), getattr(sc.reference, a + "_d"), STEADY_FROM)
               for a in ("x", "y"))


def _torque_variation(res: Result) -> float:
    return sum(res.metrics["controls"][k]["total_variation"] for k in ("tau_theta", "tau_phi"))


def robustness_table(cases: Dict[str, Tuple[Scenario, Dict[str, Result]]]) -> str:
    """The paper's robustness claims under each disturbance case."""
    rows = []
    for name, (sc, results) in cases.items():
        ft, nt = results["ftsmc"], results["ntsmc"]
        rms = (_steady_xy_rms(sc, ft), _steady_xy_rms(sc, nt))
        late = (_worst_late_error(sc, ft, HOLD_FROM), _worst_late_error(sc, nt, HOLD_FROM))
        tv = (_torque_variation(ft), _torque_variation(nt))
        rows.append([name, f"{rms[0]:.3g} / {rms[1]:.3g}", "yes" if rms[0] < rms[1] else "no",
                     f"{100 * late[0]:.3g} / {100 * late[1]:.3g}", f"{tv[0]:.4g} / {tv[1]:.4g}",
                     "yes" if tv[0] < tv[1] else "no"])
    return _table(["scenario", f"largest x/y RMS error after {STEADY_FROM:.0f} s, FTSMC / NTSMC"
                   " [m]", "FTSMC rejects better?", f"largest x, y, z error after "
                   f"{HOLD_FROM:.0f} s, FTSMC / NTSMC [% of step]",
                   "TV tau_theta + tau_phi, FTSMC / NTSMC", "FTSMC chatters less?"], rows)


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
                 f"{_s(held(ft.metrics, 'y', '2pct'))}", _about(roll, 12.0)))
    pitch = _attitude_time(ft, "theta")
    rows.append(("FTSMC pitch converges in about 10 s (Fig. 3b)",
                 f"pitch within {ATTITUDE_TOLERANCE} rad from {_s(pitch)}; x within 2 % from "
                 f"{_s(held(ft.metrics, 'x', '2pct'))}", _about(pitch, 10.0)))
    npitch = _attitude_time(nt, "theta")
    amp = max_abs_after(nt.t, nt.column("theta"), 0.0, STEADY_FROM)
    rows.append(("NTSMC pitch converges in about 18 s (Fig. 3b)",
                 f"pitch within {ATTITUDE_TOLERANCE} rad from {_s(npitch)}; |theta| <= "
                 f"{amp:.3g} rad after {STEADY_FROM:.0f} s", _about(npitch, 18.0)))
    lags = []
    for axis in ("x", "y"):
        a, b = held(ft.metrics, axis, "2pct"), held(nt.metrics, axis, "2pct")
        lags.append(None if a is None or b is None else b - a)
    lag_text = ", ".join(f"{ax}: {_f(l)} s" for ax, l in zip("xy", lags))
    lag_ok = all(l is not None and l > 0 for l in lags)
    rows.append(("NTSMC position lags the FTSMC by a few seconds (Fig. 2)",
                 f"NTSMC minus FTSMC 2 % settling time, {lag_text}",
                 "agrees" if lag_ok else "does not agree (rule: both lags > 0)"))
    tv = {c: _torque_variation(r) for c, r in results.items()}
    rows.append(("FTSMC chatters less than the NTSMC (Fig. 4)",
                 f"total variation of tau_theta + tau_phi: FTSMC {tv['ftsmc']:.4g}, "
                 f"NTSMC {tv['ntsmc']:.4g} rad/s^2",
                 "agrees" if tv["ftsmc"] < tv["ntsmc"] else "does not agree"))
    rms = {c: _steady_xy_rms(sc, r) for c, r in results.items()}
    rows.append(("FTSMC rejects the disturbances better than the NTSMC",
                 f"largest x/y RMS error after {STEADY_FROM:.0f} s: FTSMC {rms['ftsmc']:.3g} m, "
                 f"NTSMC {rms['ntsmc']:.3g} m",
                 "agrees" if rms["ftsmc"] < rms["ntsmc"] else "does not agree"))
    worst = _worst_late_error(sc, ft, HOLD_FROM)
    rows.append((f"(this project) FTSMC keeps x, y, z within 2 % of their steps from "
                 f"t = {HOLD_FROM:.0f} s", f"largest error after {HOLD_FROM:.0f} s: "
                 f"{100 * worst:.3g} % of the step", "holds" if worst < 0.02 else "fails"))
    return _table(["the paper says", "measured here", "verdict"],
                  [[_cell(a), _cell(b), c] for a, b, c in rows])


def _cell(text: str) -> str:
    """Text safe inside a markdown table cell."""
    return text.replace("|", "\\|")


def _outcome(res: Result) -> str:
    if res.failure is not None:
        return _cell(f"leaves the domain at t = {res.failure.time:.3g} s ({res.failure.cause})")
    return "completes"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def readings_table(sc: Scenario, readings: Sequence[Tuple[object, Result]]) -> str:
    rows = []
    for variant, res in readings:
        m = res.metrics
        rows.append([variant.label, _outcome(res), settling_text(m, "x", "2pct"),
                     settling_text(m, "y", "2pct"), settling_text(m, "psi", "2pct"),
                     _f(m["x"]["final_error"]), _f(m["y"]["final_error"]),
                     _f(_torque_variation(res))])
    return _table(["reading", "outcome", "x 2 % [s]", "y 2 % [s]", "psi 2 % [s]",
                   "final x error [m]", "final y error [m]", "TV tau_theta + tau_phi"], rows)


def sensitivity_table(sensitivity: Sequence[Tuple[float, float, Result]]) -> str:
    rows = []
    for outer, inner, res in sensitivity:
        m = res.metrics
        rows.append([f"{outer:g}", f"{inner:g}", _outcome(res),
                     settling_text(m, "x", "2pct"), settling_text(m, "y", "2pct"),
                     _f(m["x"]["iae"] + m["y"]["iae"]), _f(_torque_variation(res))])
    return _table(["beta_x = beta_y", "beta_theta = beta_phi", "outcome", "x 2 % [s]",
                   "y 2 % [s]", "IAE x + y", "TV tau_theta + tau_phi"], rows)


def _turbulence_text(sc: Scenario) -> str:
    t = sc.wind.turbulence
    if not t.enabled:
        return "no turbulence"
    from .core import dryden_params
    p = dryden_params(t)
    return (f"{t.standard.upper()} Dryden turbulence at h = {t.altitude:g} m, W20 = {t.w20:g} m/s"
            f" (sigma_u = sigma_v = {p.sigma_u:.3g}, sigma_w = {p.sigma_w:.3g} m/s, L_u = L_v = "
            f"{p.L_u:.3g} m, L_w = {p.L_w:.3g} m), mean wind {sc.wind.mean_speed:g} m/s, airspeed "
            f"{t.airspeed_rule} (v_min {t.v_min:g} m/s), seed {sc.sim.seed}")


def _wind_text(sc: Scenario) -> str:
    g = sc.wind.gust
    parts = [_turbulence_text(sc)]
    if g.duration > 0:
        parts.append(f"1-cosine gust from t = {g.t_start:g} s for {g.duration:g} s, peak "
                     f"({g.amplitude_x:g}, {g.amplitude_y:g}, {g.amplitude_z:g}) m/s")
    parts.append(f"rotor drag d_xy = {sc.plant.d_xy:g}, d_z = {sc.plant.d_z:g} N s/m")
    return "; ".join(parts)


def _late_attitude(res: Result) -> float:
    """Largest |theta| or |phi| after STEADY_FROM (rad): the size of a limit cycle."""
    return max(max_abs_after(res.t, res.column(a), 0.0, STEADY_FROM) for a in ("theta", "phi"))


def vehicle_table(vehicles: Dict[str, List[Tuple[str, str, Result]]]) -> str:
    """The paper's laws on each vehicle, the pieces of the real vehicle taken away one at a time,
    and the reference controller."""
    rows = []
    for preset, flights in vehicles.items():
        for label, controller, res in flights:
            sc = res.scenario
            m = res.metrics
            done = res.failure is None
            rows.append([f"`{preset}`", _cell(label), controller.upper(),
                         settling_text(m, "x", "2pct"), settling_text(m, "y", "2pct"),
                         settling_text(m, "z", "2pct"),
                         _f(1e3 * _steady_xy_rms(sc, res)) if done else _outcome(res),
                         _f(_late_attitude(res)) if done else "",
                         _f(_torque_variation(res) / sc.sim.duration),
                         _f(100 * m["tracking"]["saturated_fraction"])])
    return _table(["vehicle", "flown", "law", "x 2 % [s]", "y 2 % [s]", "z 2 % [s]",
                   f"x/y RMS error after {STEADY_FROM:.0f} s [mm]",
                   f"largest tilt after {STEADY_FROM:.0f} s [rad]",
                   "TV tau_theta + tau_phi per s [rad/s^3]", "saturated [% of ticks]"], rows)


UNCHANGED = 0.1   # a law behaves as on the paper's plant when within 10 % of it


def _what_changes(paper: Dict[str, Result],
                  vehicles: Dict[str, List[Tuple[str, str, Result]]]) -> str:
    """Which piece of the real vehicle changes each law's behaviour, by a stated rule: a law
    within UNCHANGED of its flight on the paper's plant is unchanged; otherwise the piece whose
    removal (alone) brings it closest to that flight is named. The measure is the x settling time
    for the FTSMC and the late tilt (its limit cycle) for the NTSMC."""
    def x_settling(res: Result) -> float:
        value = held(res.metrics, "x", "2pct")
        return res.scenario.sim.duration * 2 if value is None else value
    measures = {"ftsmc": ("x settling time", x_settling, "s"),
                "ntsmc": ("largest tilt after 20 s", _late_attitude, "rad")}
    lines = []
    for preset, flights in vehicles.items():
        for controller, (what, measure, unit) in measures.items():
            runs = {label: res for label, c, res in flights if c == controller}
            labels = list(runs)
            target, as_is = measure(paper[controller]), measure(runs[labels[0]])
            line = (f"- `{preset}`, {controller.upper()}: {what} {_f(as_is)} {unit}, against "
                    f"{_f(target)} {unit} on the paper's plant")
            if abs(as_is - target) <= UNCHANGED * abs(target):
                line += " (within 10 %: the vehicle does not change it)"
            else:
                single = labels[1:3]
                best = min(single, key=lambda k: abs(measure(runs[k]) - target))
                other = [k for k in single if k != best][0]
                line += (f"; with {best} {_f(measure(runs[best]))} {unit}, with {other} "
                         f"{_f(measure(runs[other]))} {unit}: what changes it is what the "
                         "first takes away")
            saturated = runs[labels[0]].metrics["tracking"]["saturated_fraction"]
            if saturated > 0.01:
                m = runs[labels[0]].metrics
                line += (f"; its commands saturate the rotors on {100 * saturated:.3g} % of the "
                         "ticks, which the mixer pays for with yaw first, then collective thrust "
                         f"(largest yaw error {_f(m['tracking']['max_yaw'])} rad; z within 2 %: "
                         f"{settling_text(m, 'z', '2pct')})")
            lines.append(line + ".")
    return "\n".join(lines)


def vehicle_section(cases, vehicles: Dict[str, List[Tuple[str, str, Result]]]) -> str:
    if not vehicles:
        return ""
    paper = cases["paper"][2]
    names = ", ".join(f"`{p}`" for p in vehicles)
    reference = {c for flights in vehicles.values() for _, c, _ in flights} - set(paper)
    return f"""## The paper's laws on real vehicles ({names})

The same study (Table 1: gains, initial conditions, set-points, sinusoidal disturbances) flown by
RotorPy 3.0.0's vehicles (docs/vehicles.md): their inertia, four rotors with a first-order motor
lag and speed limits, rotor drag, translational lift and parasitic drag. The paper's laws command
the thrust and the Euler-angle accelerations of eq. (1); the moment M = J (W eta_ddot + W_dot
eta_dot) + w x J w and the mixer (roll and pitch first, yaw given up first) turn them into rotor
speeds, with the vehicle's own m, J and rotor coefficients as the controller's model. Each law is
flown on the vehicle as it is and with the pieces the paper's model leaves out taken away one at a
time; {", ".join(CONTROLLER_LABELS[c] for c in sorted(reference))} (RotorPy's SE3Control with its
gains)
is flown beside them for scale (it settles x within 2 % in {", ".join(
_f(held(r.metrics, "x", "2pct")) + " s" for flights in vehicles.values()
for _, c, r in flights if c in reference)}). Figures 2-5 of each vehicle are in its folder.

{vehicle_table(vehicles)}

What changes, and why (rule: the piece whose removal alone brings the law closest to its flight
on the paper's plant is the one that changes it):

{_what_changes(paper, vehicles)}

Reading: the FTSMC is slowed by the rotor drag, a translational force proportional to the
velocity that the error of eq. (17), built from the nominal acceleration, does not see: the
sliding dynamics then converge more slowly and hold the small offset of any slow disturbance. The
NTSMC's cascade needs an attitude loop faster than its switching outer loop; a motor lag of tens
of milliseconds (the Crazyflie's 72 ms, against the Hummingbird's 5 ms) breaks that separation,
and the limit cycle the paper's plant already shows grows. SE(3), designed on the rigid body with
gains far faster than Table 1's, settles in a few seconds at the price of large tilts and
saturated rotors during the step.
"""


def render_report(cases, readings: Sequence[Tuple[object, Result]],
                  sensitivity: Sequence[Tuple[float, float, Result]],
                  vehicles: Optional[Dict[str, List[Tuple[str, str, Result]]]] = None) -> str:
    """cases: preset -> (Case, Scenario, {controller: Result}), the paper case first; vehicles:
    the real-vehicle study (reproduce.vehicle_study), when there is one."""
    vehicles = vehicles or {}
    case, sc, results = cases["paper"]
    n = sc.ntsmc
    by_name = {name: r for name, (_, _, r) in cases.items()}
    on_paper = {name: entry for name, entry in cases.items()
                if entry[1].plant.model == "paper"}
    scenarios = {name: (s, r) for name, (_, s, r) in on_paper.items()}
    wind_lines = "\n".join(f"- `{name}`: {_wind_text(s)}." for name, (_, s, _) in on_paper.items()
                           if name != "paper")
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

The wind cases add to Table 1:
{wind_lines}

Files: each case has its own folder with the same files: `CASE/ftsmc/timeseries.csv`,
`CASE/ntsmc/timeseries.csv`, `CASE/metrics.json` and `CASE/fig2.png` (x, y, z), `CASE/fig3.png`
(roll, pitch, yaw), `CASE/fig4.png` (torques), `CASE/fig5.png` (thrust), for CASE = {", ".join(
f"`{name}`" for name in cases)}. The `paper` case's files are also at the top of this folder
(`ftsmc/timeseries.csv`, `ntsmc/timeseries.csv`, `metrics.json`, `fig2.png` ... `fig5.png`).

## Comparison

Errors are value minus reference; settling times are the first time after which the error stays
below 2 % (5 %) of the step, shown only when the band was then held for at least
{SETTLING_HOLD_S:g} s before the end of the flight ("not held" when it was entered later; "never"
when it was not entered for good, or the flight left the domain); effort is the integral of the
input squared (thrust: of u - m g); total variation is the sum of |input changes| over the run.

{comparison_table(by_name)}

## The paper's claims beside the measured values (`paper`)

Attitude convergence: the angle stays within {ATTITUDE_TOLERANCE} rad from then on. "About T s"
agrees when the measured time is within 25 % of T.

{claims_table(sc, results)}

## Robustness under each disturbance case

{robustness_table(scenarios)}

The FTSMC slides on the nonlinear error e, built from the *nominal* acceleration (eq. 17). A
translational disturbance d that varies slowly (drag from the low-frequency part of the
turbulence, a gust, a mean wind) is not in e, and it is not matched by the torque: with d
constant, the equilibrium on the surface has `a = -d`, `e_dot = -(1 + k) d`, so `e = (1 + k) d /
beta` and the position settles at `(d / k) (1 + (1 + k) / beta)` from the set-point: 5 d for x and
6.7 d for y with the Table 1 gains. The sinusoids of Table 1 (30-45 rad/s) are filtered by that
loop and barely show; turbulence and gusts are not. The NTSMC's outer loop slides on the position
error itself and rejects any d below l_g + eta.

## What the printed readings do (`paper`)

Each row changes one reading (or all of them, the `literal` rows) of the default scenario.

{readings_table(sc, readings)}

## NTSMC gains

Table 1 gives no NTSMC beta. The defaults are beta = {n.beta_x:g} for the position loops and
{n.beta_phi:g} for the attitude loops (ten times faster, for time-scale separation of the
cascade). The grid below shows how the comparison depends on that choice (`paper`).

{sensitivity_table(sensitivity)}

{vehicle_section(cases, vehicles)}"""
