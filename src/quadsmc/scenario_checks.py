"""The scenario rules that tie several keys together, checked once the scenario is built: NTSMC
powers, whole periods, step counts, gusts, the rigid body's geometry and inertia, the PID's thrust
ceiling, Levant's condition for the super-twisting gains, and the polynomial and file references
(built here once, so that their errors are load errors)."""
from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import numpy as np

from .params import Ntsmc, Reference, Sim, Sta
from .schema import ScenarioError, nearest_whole, whole_number

if TYPE_CHECKING:  # annotations only: scenario.py imports this module
    from .scenario import Scenario


def check_cross_fields(sc: Scenario) -> None:
    """Rules that tie several keys together."""
    for loop in Ntsmc.LOOPS:
        p, q = getattr(sc.ntsmc, f"p_{loop}"), getattr(sc.ntsmc, f"q_{loop}")
        if not 1.0 < p / q <= 2.0:
            raise ScenarioError(
                f"ntsmc.p_{loop} / ntsmc.q_{loop} = {p!r}/{q!r}: must satisfy 1 < p/q <= 2 "
                "(Feng et al. need 1 < p/q < 2; 2 is the literal Table 1 value)")
    if sc.ntsmc.boundary_layer > 0 and (sc.ntsmc.switching_y, sc.ntsmc.switching_x) != ("sgn",
                                                                                  "sgn"):
        raise ScenarioError(
            f"ntsmc.boundary_layer = {sc.ntsmc.boundary_layer!r}: it is the old name of "
            "ntsmc.switching_y = ntsmc.switching_x = \"sat\" with that width, and "
            f"ntsmc.switching_y, ntsmc.switching_x = {sc.ntsmc.switching_y!r}, "
            f"{sc.ntsmc.switching_x!r} set them too; set one or the other (boundary_layer = 0)")
    _check_periods(sc)
    steps = sc.sim.duration * sc.sim.control_rate_hz * sc.sim.substeps
    if steps > Sim.MAX_STEPS:
        raise ScenarioError(f"sim.duration * sim.control_rate_hz * sim.substeps = {steps:.3g}: "
                            f"must be <= {Sim.MAX_STEPS:.0e} plant steps")
    plant_hz = sc.sim.control_rate_hz * sc.sim.substeps
    if sc.wind.turbulence.update_hz > plant_hz:
        raise ScenarioError(f"wind.turbulence.update_hz = {sc.wind.turbulence.update_hz!r}: "
                            f"must not exceed the plant rate {plant_hz:g} Hz")
    gust = sc.wind.gust
    if gust.duration > 0 and gust.t_start + gust.duration > sc.sim.duration:
        raise ScenarioError(f"wind.gust.duration = {gust.duration!r}: the gust (from t_start = "
                            f"{gust.t_start!r} s) must end within sim.duration = "
                            f"{sc.sim.duration!r} s")
    if round(sc.sim.duration * sc.sim.control_rate_hz) < 1:
        raise ScenarioError(f"sim.duration = {sc.sim.duration!r}: shorter than one control period")
    _check_vehicle(sc)
    _check_reference(sc)
    _check_pid(sc)
    _check_sta(sc)


def _check_periods(sc: Scenario) -> None:
    """What the loop flies in whole steps must be asked for in whole steps: the duration is a
    whole number of control periods, and the turbulence period a whole number of plant steps.
    Anything else would silently fly a rounded value."""
    rate, duration = sc.sim.control_rate_hz, sc.sim.duration
    ticks = duration * rate
    if whole_number(ticks) is None:
        raise ScenarioError(
            f"sim.duration = {duration!r}: not a whole number of control periods (1/"
            f"sim.control_rate_hz = {1 / rate:.6g} s; it is {ticks:.6g} periods); nearest valid "
            f"durations: {nearest_whole(ticks, 1 / rate, 's')}")
    turbulence = sc.wind.turbulence
    plant_hz = rate * sc.sim.substeps
    if turbulence.enabled and 0 < turbulence.update_hz <= plant_hz:
        ratio = plant_hz / turbulence.update_hz
        if whole_number(ratio) is None:
            raise ScenarioError(
                f"wind.turbulence.update_hz = {turbulence.update_hz!r}: its period is not a "
                f"whole number of plant steps (plant rate {plant_hz:g} Hz = "
                f"sim.control_rate_hz * sim.substeps, {ratio:.6g} steps); nearest valid rates: "
                f"{nearest_whole(ratio, plant_hz, 'Hz', invert=True)} (0 = every plant step)")


def _check_sta(sc: Scenario) -> None:
    """Levant's sufficient condition for the super-twisting algorithm on s_dot = u + d with
    |d_dot| <= L (Levant 1993, 1998): k2 > L and k1^2 >= 4 L (k2 + L) / (k2 - L), per loop."""
    for loop in Sta.LOOPS:
        (k1, k2), L = sc.sta.gains(loop), getattr(sc.sta, f"L_{loop}")
        named = {name: f"sta.{name}_{loop} = {value!r}"
                 + (" (0: derived from L)" if not getattr(sc.sta, f"{name}_{loop}") else "")
                 for name, value in (("k1", k1), ("k2", k2))}
        if not k2 > L:
            raise ScenarioError(f"{named['k2']}: Levant's condition needs k2 > L = {L!r} "
                                f"(sta.L_{loop})")
        need = 4 * L * (k2 + L) / (k2 - L)
        if k1 * k1 < need * (1 - 1e-12):
            raise ScenarioError(f"{named['k1']}: Levant's condition needs k1^2 >= "
                                f"4 L (k2 + L)/(k2 - L) = {need:.6g} with {named['k2']}, "
                                f"sta.L_{loop} = {L!r}")


def _check_vehicle(sc: Scenario) -> None:
    """The rigid body's rules that tie keys together (checked whatever the plant, so that a
    scenario switched to the rigid body later is sound)."""
    v = sc.vehicle
    n = len(v.rotor_pos)
    if len(v.rotor_directions) != n:
        raise ScenarioError(f"vehicle.rotor_directions = {list(v.rotor_directions)!r}: must have "
                            f"one entry per rotor of vehicle.rotor_pos ({n})")
    if any(d not in (-1.0, 1.0) for d in v.rotor_directions):
        raise ScenarioError(f"vehicle.rotor_directions = {list(v.rotor_directions)!r}: each "
                            "must be +1 or -1")
    if not v.rotor_speed_max > v.rotor_speed_min:
        raise ScenarioError(f"vehicle.rotor_speed_max = {v.rotor_speed_max!r}: must exceed "
                            f"vehicle.rotor_speed_min = {v.rotor_speed_min!r}")
    inertia = np.array([[v.Ixx, v.Ixy, v.Ixz], [v.Ixy, v.Iyy, v.Iyz], [v.Ixz, v.Iyz, v.Izz]])
    if np.linalg.eigvalsh(inertia).min() <= 0:
        raise ScenarioError("vehicle.Ixx .. vehicle.Iyz: the inertia matrix must be positive "
                            "definite")
    ratio = v.k_m / v.k_eta
    allocation = np.array([[1.0] * n, [r[1] for r in v.rotor_pos], [-r[0] for r in v.rotor_pos],
                           [d * ratio for d in v.rotor_directions]])
    if np.linalg.matrix_rank(allocation) < 4:
        raise ScenarioError("vehicle.rotor_pos, vehicle.rotor_directions: the rotors cannot "
                            "produce every thrust and moment (the allocation matrix has rank "
                            f"{np.linalg.matrix_rank(allocation)} < 4)")
    speeds = sc.initial.rotor_speeds
    if speeds and (len(speeds) != n
                   or any(not v.rotor_speed_min <= w <= v.rotor_speed_max for w in speeds)):
        raise ScenarioError(f"initial.rotor_speeds = {list(speeds)!r}: must be empty (hover) or "
                            f"{n} speeds within [vehicle.rotor_speed_min, "
                            "vehicle.rotor_speed_max]")


def _check_pid(sc: Scenario) -> None:
    """On the rigid body the PID's thrust ceiling, pid.thrust_max times the rotors' full thrust,
    must hold the vehicle up (then it also lies above the floor pid.thrust_min m g, as
    thrust_min < 1)."""
    if sc.plant.model != "rigid-body":
        return
    v, m, pid = sc.vehicle, sc.model, sc.pid
    ceiling = pid.thrust_max * len(v.rotor_pos) * m.k_eta * v.rotor_speed_max ** 2
    weight = m.m * m.g
    if not ceiling > weight:
        raise ScenarioError(f"pid.thrust_max = {pid.thrust_max!r}: the thrust ceiling "
                            f"{ceiling:.6g} N (of the rotors' full thrust) does not exceed the "
                            f"weight m g = {weight:.6g} N; the vehicle could not hover")


def _check_reference(sc: Scenario) -> None:
    """A polynomial or file reference is built here once, so that its errors are load errors."""
    ref = sc.reference
    if ref.kind == "polynomial":
        widths = {len(p) for p in ref.waypoints}
        if len(widths) > 1:
            raise ScenarioError("reference.waypoints: every waypoint must have the same length "
                                "(3: x, y, z; 4: x, y, z, psi)")
        if ref.segment_times and len(ref.segment_times) != len(ref.waypoints) - 1:
            raise ScenarioError(f"reference.segment_times: must have {len(ref.waypoints) - 1} "
                                f"entries (one per segment), got {len(ref.segment_times)}")
    if ref.kind == "file" and not ref.file:
        raise ScenarioError('reference.file = "": must name a CSV of t,x,y,z[,psi] when '
                            'reference.kind = "file"')
    if ref.kind in ("polynomial", "file"):
        reference_piecewise(ref)


@functools.lru_cache(maxsize=256)
def reference_piecewise(ref: Reference):
    """The piecewise polynomial of a polynomial or file reference (cached: Monte Carlo builds the
    same one for every run)."""
    from .trajectory import fit_file, minimum_snap
    try:
        if ref.kind == "polynomial":
            points = np.array(ref.waypoints, dtype=float)
            yaw = points[:, 3] if points.shape[1] == 4 else ref.psi_d
            return minimum_snap(points[:, :3], segment_times=ref.segment_times or None,
                                speed=None if ref.segment_times else ref.speed, yaw=yaw)
        return fit_file(ref.file, smoothing=ref.smoothing)
    except ScenarioError as exc:
        raise ScenarioError(f"reference.{exc}") from None
