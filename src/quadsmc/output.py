"""Files written atomically: a result either appears whole or not at all."""
from __future__ import annotations

import contextlib
import json
import os
import tempfile
from typing import Any, Iterator, List, Sequence

import numpy as np

from .core import RECORD_COLUMNS
from .scenario import Scenario
from .simulate import SLIDING, Result


@contextlib.contextmanager
def atomic_path(path: str) -> Iterator[str]:
    """Yields a temporary path beside `path`; renames it over `path` on success only. An OSError
    about the temporary file (making, writing, renaming it) is raised about `path`, the file the
    user asked for; one about a directory on the way names that directory."""
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    try:
        fd, tmp = tempfile.mkstemp(dir=directory, prefix="." + os.path.basename(path) + ".")
    except OSError as exc:
        raise _about(exc, path) from None
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    try:
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; results are for other tools too
        yield tmp
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and exc.filename in (tmp, None):
            raise _about(exc, path) from None
        raise


def _about(exc: OSError, path: str) -> OSError:
    """The same error (same class and errno), about `path`."""
    if exc.errno is None:
        return OSError(f"{path}: {exc}")
    return type(exc)(exc.errno, exc.strerror, path)


def write_text(path: str, text: str) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)


def write_json(path: str, data: Any) -> None:
    write_text(path, json.dumps(data, indent=2, allow_nan=False) + "\n")


def timeseries_names(controller: str, scenario: Scenario) -> List[str]:
    """The columns of timeseries.csv: the contract's t, states and inputs, then the references,
    the controller's sliding variables and commands, the wind, and on the rigid body the rotor
    speeds, the commanded moment, the mixer's saturation and the attitude quaternion."""
    extra = list(SLIDING[controller]) + ["e_x", "e_y", "theta_d", "phi_d", "r"]
    extra += ["wind_x", "wind_y", "wind_z"]
    if scenario.plant.model == "rigid-body":
        rotors = len(scenario.vehicle.rotor_pos)
        extra += [f"w_{i}" for i in range(1, rotors + 1)] + ["M_x", "M_y", "M_z", "saturated",
                                                            "q_i", "q_j", "q_k", "q_w"]
    return list(RECORD_COLUMNS[:17]) + ["x_d", "y_d", "z_d", "psi_d"] + extra


def timeseries_columns(result: Result) -> Sequence[str]:
    """The columns of a flight's timeseries.csv."""
    return timeseries_names(result.controller, result.scenario)


TIMESERIES_BLOCK_ROWS = 65536   # rows formatted at a time: memory stays small at any length


def timeseries_width(controller: str, scenario: Scenario) -> int:
    """The number of columns of a controller's timeseries.csv."""
    return len(timeseries_names(controller, scenario))


def write_timeseries(path: str, result: Result) -> None:
    """timeseries.csv: one row per recorded step, SI units, radians. Written in blocks of rows,
    so that it takes no second copy of the records."""
    columns = timeseries_columns(result)
    n = len(result.t)
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="ascii", newline="") as f:
            f.write(",".join(columns) + "\n")
            for start in range(0, n, TIMESERIES_BLOCK_ROWS):
                stop = min(n, start + TIMESERIES_BLOCK_ROWS)
                block = np.empty((stop - start, len(columns)))
                for j, name in enumerate(columns):
                    block[:, j] = result.column(name)[start:stop]
                np.savetxt(f, block, delimiter=",", fmt="%.9g")
