"""Files written atomically: a result either appears whole or not at all."""
from __future__ import annotations

import contextlib
import json
import os
import tempfile
from typing import Any, Iterator, Sequence

import numpy as np

from .simulate import Result


@contextlib.contextmanager
def atomic_path(path: str) -> Iterator[str]:
    """Yields a temporary path beside `path`; renames it over `path` on success only."""
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=directory, prefix="." + os.path.basename(path) + ".")
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; results are for other tools too
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text(path: str, text: str) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)


def write_json(path: str, data: Any) -> None:
    write_text(path, json.dumps(data, indent=2, allow_nan=False) + "\n")


def timeseries_columns(result: Result) -> Sequence[str]:
    """The contract columns t, states, inputs, then references and the controller's sliding
    variables and commands."""
    extra = list(result.sliding) + ["e_x", "e_y", "theta_d", "phi_d", "r"]
    extra += list(result.columns[-3:])  # wind_x, wind_y, wind_z
    return list(result.columns[:17]) + ["x_d", "y_d", "z_d", "psi_d"] + extra


def write_timeseries(path: str, result: Result) -> None:
    """timeseries.csv: one row per recorded step, SI units, radians."""
    ref = result.scenario.reference
    columns = timeseries_columns(result)
    n = len(result.t)
    data = np.empty((n, len(columns)))
    for j, name in enumerate(columns):
        if name in ("x_d", "y_d", "z_d", "psi_d"):
            data[:, j] = getattr(ref, name)
        else:
            data[:, j] = result.column(name)
    with atomic_path(path) as tmp:
        np.savetxt(tmp, data, delimiter=",", header=",".join(columns), comments="", fmt="%.9g")
