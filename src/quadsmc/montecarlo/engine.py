"""The Monte Carlo engine: runs drawn and validated up front, computed chunk by chunk through the
batch core (or as Dask tasks), each chunk written atomically so an interrupted run resumes."""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .. import core
from .._core import ffi, lib
from ..output import atomic_path
from ..scenario import Scenario, ScenarioError, load_scenario, scenario_to_toml, with_values
from ..simulate import metrics_dict
from .dists import Vary

ENVELOPE_HZ = 5.0      # x, y, z kept at this rate for envelope.png when no trajectories are kept
ENVELOPE_COLUMNS = (1, 2, 3)   # x, y, z in a record
AXES = ("x", "y", "z", "psi")
CONTROLS = ("u", "tau_theta", "tau_phi", "tau_psi")


def metric_names() -> List[str]:
    """Every metric of a run's metrics.json, flattened: x.iae, ..., controls.u.effort, ..."""
    from ..simulate import AXIS_METRICS, CONTROL_METRICS
    return ([f"{a}.{m}" for a in AXES for m in AXIS_METRICS]
            + [f"controls.{c}.{m}" for c in CONTROLS for m in CONTROL_METRICS])


def flatten_metrics(metrics: Dict[str, Any]) -> List[float]:
    """A metrics.json dict as the row of metric_names(); None becomes NaN."""
    out = []
    for name in metric_names():
        node: Any = metrics
        for part in name.split("."):
            node = node[part]
        out.append(np.nan if node is None else float(node))
    return out


@dataclass(frozen=True)
class Spec:
    """Everything that determines a Monte Carlo run's results."""
    scenario_toml: str
    runs: int
    seed: int
    controllers: Tuple[str, ...]
    varies: Tuple[Vary, ...]
    keep_hz: Optional[float]
    chunk_size: int

    def fingerprint(self) -> str:
        text = json.dumps({"scenario": self.scenario_toml, "runs": self.runs, "seed": self.seed,
                           "controllers": self.controllers,
                           "varies": [v.text() for v in self.varies], "keep_hz": self.keep_hz,
                           "chunk_size": self.chunk_size}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()

    @property
    def chunks(self) -> int:
        return -(-self.runs // self.chunk_size)

    def chunk_runs(self, chunk: int) -> range:
        return range(chunk * self.chunk_size, min(self.runs, (chunk + 1) * self.chunk_size))

    def base(self) -> Scenario:
        return load_scenario(self.scenario_toml)


def run_seeds(seed: int, runs: Sequence[int]) -> List[int]:
    """The sim.seed of each run: a 64-bit word from the seed sequence (seed, 0, run)."""
    out = []
    for r in runs:
        words = np.random.SeedSequence([seed, 0, r]).generate_state(2, np.uint32)
        out.append(int(words[0]) | (int(words[1]) << 32))
    return out


def draw_all(spec: Spec) -> Dict[str, np.ndarray]:
    return {v.key: v.draw(spec.seed, k, spec.runs) for k, v in enumerate(spec.varies)}


def _plain(value: Any) -> Any:
    return value.item() if isinstance(value, np.generic) else value


def run_scenarios(spec: Spec, base: Scenario, draws: Dict[str, np.ndarray],
                  runs: Sequence[int]) -> List[Scenario]:
    """The validated scenario of each run: base + its drawn values + its seed. A value the
    scenario rules reject is reported with the run and the --vary it came from."""
    seeds = run_seeds(spec.seed, runs)
    out = []
    for r, s in zip(runs, seeds):
        overrides = {k: _plain(v[r]) for k, v in draws.items()}
        overrides["sim.seed"] = s
        try:
            out.append(with_values(base, overrides))
        except ScenarioError as exc:
            raise ScenarioError(f"--vary: run {r} drew a value the scenario rejects: {exc}") \
                from None
    return out


def record_every(sc: Scenario, keep_hz: Optional[float]) -> int:
    plant_hz = sc.sim.control_rate_hz * sc.sim.substeps
    return max(1, int(round(plant_hz / (keep_hz or ENVELOPE_HZ))))


@dataclass
class ChunkResult:
    """Per controller: metrics[run, metric], status[run], fail_time[run], envelope[run, k, xyz]
    and, with --keep-trajectories, trajectories[run, k, record column]."""
    arrays: Dict[str, np.ndarray]

    def save(self, path: str) -> None:
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as f:
                np.savez(f, **self.arrays)

    @classmethod
    def load(cls, path: str) -> "ChunkResult":
        with np.load(path) as data:
            return cls({k: data[k] for k in data.files})


def compute_chunk(spec: Spec, chunk: int, threads: int = 1) -> ChunkResult:
    """One chunk: its runs for every controller through the batch core (qs_batch_run)."""
    base = spec.base()
    runs = spec.chunk_runs(chunk)
    scenarios = run_scenarios(spec, base, draw_all(spec), runs)
    every = record_every(base, spec.keep_hz)
    arrays: Dict[str, np.ndarray] = {}
    for controller in spec.controllers:
        n = len(scenarios)
        c_array = ffi.new("qs_scenario[]", n)
        for i, sc in enumerate(scenarios):
            c_array[i] = core.to_c(sc, controller)[0]
        per_run = lib.qs_record_count(ffi.addressof(c_array[0].sim), every)
        records = np.zeros((n, per_run, lib.QS_NRECORD))
        summaries = ffi.new("qs_run_summary[]", n)
        status = lib.qs_batch_run(c_array, n, threads,
                                  ffi.cast("qs_record *", ffi.from_buffer(records)), per_run,
                                  every, summaries)
        if status != 0:
            raise RuntimeError(f"batch core failed (status {status}) on chunk {chunk}")
        metrics = np.array([flatten_metrics(metrics_dict(summaries[i], controller, base.name))
                            for i in range(n)])
        arrays[f"metrics_{controller}"] = metrics
        arrays[f"status_{controller}"] = np.array([summaries[i].status for i in range(n)])
        arrays[f"fail_time_{controller}"] = np.array([summaries[i].fail_time for i in range(n)])
        arrays[f"n_records_{controller}"] = np.array([summaries[i].n_records for i in range(n)])
        envelope = records[:, :, ENVELOPE_COLUMNS].astype(np.float32)
        for i in range(n):  # after a domain exit there are no samples
            envelope[i, summaries[i].n_records:] = np.nan
        arrays[f"envelope_{controller}"] = envelope
        if spec.keep_hz:
            arrays[f"trajectories_{controller}"] = records.astype(np.float32)
    arrays["runs"] = np.array(list(runs))
    arrays["seeds"] = np.array(run_seeds(spec.seed, runs), dtype=np.uint64)
    return ChunkResult(arrays)


def chunk_path(out_dir: str, chunk: int) -> str:
    return os.path.join(out_dir, "chunks", f"chunk-{chunk:05d}.npz")


def prepare(out_dir: str, spec: Spec) -> List[int]:
    """The chunks still to compute. A directory holding another Monte Carlo run is refused."""
    manifest = os.path.join(out_dir, "chunks", "manifest.json")
    if os.path.exists(manifest):
        with open(manifest, encoding="utf-8") as f:
            previous = json.load(f).get("fingerprint")
        if previous != spec.fingerprint():
            raise ScenarioError(f"--out {out_dir}: holds chunks of a different Monte Carlo run "
                                "(scenario, runs, seed, controllers, --vary or "
                                "--keep-trajectories differ); use another --out or delete "
                                f"{os.path.join(out_dir, 'chunks')}")
    else:
        from ..output import write_json
        write_json(manifest, {"fingerprint": spec.fingerprint(), "runs": spec.runs,
                              "seed": spec.seed, "chunk_size": spec.chunk_size,
                              "controllers": list(spec.controllers),
                              "varies": [v.text() for v in spec.varies]})
    return [c for c in range(spec.chunks) if not os.path.exists(chunk_path(out_dir, c))]


def make_spec(scenario: Scenario, runs: int, seed: int, controllers: Sequence[str],
              varies: Sequence[Vary], keep_hz: Optional[float], chunk_size: int = 0) -> Spec:
    if not 1 <= runs <= 10_000_000:
        raise ScenarioError(f"--runs = {runs!r}: must be an integer from 1 to 10000000")
    if not 0 <= seed < 2 ** 63:
        raise ScenarioError(f"--seed = {seed!r}: must be an integer from 0 to 2^63 - 1")
    for c in controllers:
        if c not in core.CONTROLLERS:
            raise ScenarioError(f"--controller = {c!r}: must be one of "
                                + ", ".join(core.CONTROLLERS))
    if keep_hz is not None:
        plant_hz = scenario.sim.control_rate_hz * scenario.sim.substeps
        if not (np.isfinite(keep_hz) and 0 < keep_hz <= plant_hz):
            raise ScenarioError(f"--keep-trajectories = {keep_hz!r}: must be a rate in Hz "
                                f"> 0 and <= the plant rate {plant_hz:g} Hz")
    chunk_size = chunk_size or max(1, min(250, -(-runs // 8)))
    return Spec(scenario_toml=scenario_to_toml(scenario), runs=runs, seed=seed,
                controllers=tuple(dict.fromkeys(controllers)), varies=tuple(varies),
                keep_hz=keep_hz, chunk_size=chunk_size)
