"""The Monte Carlo engine: every run drawn and validated up front (plan), then computed chunk by
chunk through the batch core (compute_chunk), here or as a Dask task.

Runs may differ in length and in plant rate (--vary sim.duration, sim.control_rate_hz,
sim.substeps, or anything else that changes a run's record count or spacing): each run is recorded
at its own steps, arrays are padded with NaN to the longest run, and the envelope samples every
run on one time grid (docs/montecarlo.md)."""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .. import core, isa
from .._core import ffi, lib
from ..limits import MEMORY_SHARE, available_memory, check_memory, human_bytes
from ..scenario import Scenario, ScenarioError, load_scenario, scenario_to_toml, with_values
from ..simulate import metric_fields, metric_table
from .dists import Vary

ENVELOPE_HZ = 5.0      # x, y, z kept at about this rate for envelope.png
ENVELOPE_COLUMNS = (1, 2, 3)   # x, y, z in a record
BATCH_CANCELLED = -2   # qs_batch_run_isa: the cancel flag stopped the batch
TRAJECTORY_DTYPE = np.float32
ENVELOPE_DTYPE = np.float32


class Cancelled(Exception):
    """The caller's cancel flag stopped a chunk; nothing of it is kept."""


def metric_names() -> List[str]:
    """Every metric of a run's metrics.json, flattened: x.iae, ..., controls.u.effort, ...,
    tracking.rms_position, ... (simulate.metric_fields)."""
    return [name for name, _ in metric_fields()]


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
        return _base(self.scenario_toml)


@functools.lru_cache(maxsize=4)
def _base(scenario_toml: str) -> Scenario:
    return load_scenario(scenario_toml)


def run_seeds(seed: int, runs: Sequence[int]) -> List[int]:
    """The sim.seed of each run: a 64-bit word from the seed sequence (seed, 0, run)."""
    out = []
    for r in runs:
        words = np.random.SeedSequence([seed, 0, r]).generate_state(2, np.uint32)
        out.append(int(words[0]) | (int(words[1]) << 32))
    return out


@functools.lru_cache(maxsize=4)
def draw_all(spec: Spec) -> Dict[str, np.ndarray]:
    """Every run's value of every --vary (drawn once per process: chunks take their slices)."""
    return {v.key: v.draw(spec.seed, k, spec.runs) for k, v in enumerate(spec.varies)}


def _plain(value: Any) -> Any:
    return value.item() if isinstance(value, np.generic) else value


def run_scenario(base: Scenario, draws: Dict[str, np.ndarray], run: int, seed: int) -> Scenario:
    """The validated scenario of one run: base + its drawn values + its seed. A value the
    scenario rules reject is reported with the run and the --vary it came from."""
    overrides = {k: _plain(v[run]) for k, v in draws.items()}
    overrides["sim.seed"] = seed
    try:
        return with_values(base, overrides)
    except ScenarioError as exc:
        raise ScenarioError(f"--vary: run {run} drew a value the scenario rejects: {exc}") \
            from None


def run_scenarios(spec: Spec, base: Scenario, draws: Dict[str, np.ndarray],
                  runs: Sequence[int]) -> List[Scenario]:
    return [run_scenario(base, draws, r, s) for r, s in zip(runs, run_seeds(spec.seed, runs))]


def record_every(sc: Scenario, keep_hz: Optional[float]) -> int:
    """Plant steps between kept records: the --keep-trajectories rate, else ENVELOPE_HZ."""
    plant_hz = sc.sim.control_rate_hz * sc.sim.substeps
    return max(1, int(round(plant_hz / (keep_hz or ENVELOPE_HZ))))


@dataclass(frozen=True)
class Recording:
    """How one run is recorded: every `every`-th of its `steps` plant steps of `h` seconds,
    `count` records (qs_record_count)."""
    every: int
    count: int
    steps: int
    h: float

    @property
    def spacing(self) -> float:
        return self.every * self.h

    @property
    def t_end(self) -> float:
        return self.steps * self.h


def recording(sc: Scenario, keep_hz: Optional[float]) -> Recording:
    config = ffi.new("qs_sim_config *")
    config.duration = sc.sim.duration
    config.control_rate_hz = sc.sim.control_rate_hz
    config.substeps = sc.sim.substeps
    every = record_every(sc, keep_hz)
    return Recording(every=every, count=int(lib.qs_record_count(config, every)),
                     steps=int(lib.qs_record_count(config, 1)) - 1,
                     h=(1.0 / sc.sim.control_rate_hz) / sc.sim.substeps)


@dataclass(frozen=True)
class Layout:
    """The shape of every chunk's arrays, the same for all chunks: records_per_run (the longest
    run's records), the envelope's grid (envelope_dt apart, envelope_samples for the longest
    run) and whether runs differ in length or record spacing."""
    records_per_run: int
    envelope_dt: float
    envelope_samples: int
    varied_length: bool
    varied_spacing: bool


def _envelope_dt(base: Scenario, keep_hz: Optional[float]) -> float:
    rec = recording(base, keep_hz)
    stride = 1 if keep_hz is None else max(1, int(round(1.0 / ENVELOPE_HZ / rec.spacing)))
    return rec.spacing * stride


def _envelope_samples(t_end: float, dt: float) -> int:
    return int(np.floor(t_end / dt + 1e-9)) + 1


def _stride(dt: float, spacing: float) -> int:
    """Records per envelope sample when the envelope grid is on the run's records, else 0."""
    ratio = dt / spacing
    stride = int(round(ratio))
    return stride if stride >= 1 and abs(ratio - stride) <= 1e-9 * ratio else 0


def plan(spec: Spec, base: Scenario, draws: Optional[Dict[str, np.ndarray]] = None,
         advance: Callable[[int], None] = lambda n: None) -> Layout:
    """Validates every run's scenario before any work (a rejected value stops the command, naming
    the run and the key) and returns the chunks' layout. Without --vary the runs differ in their
    seed only, so one run stands for all."""
    draws = draw_all(spec) if draws is None else draws
    dt = _envelope_dt(base, spec.keep_hz)
    first = recording(base, spec.keep_hz)
    longest, samples = first.count, _envelope_samples(first.t_end, dt)
    lengths, spacings = {first.t_end}, {first.spacing}
    runs = range(spec.runs) if spec.varies else range(1)
    step = 4096
    for start in range(0, len(runs), step):
        block = runs[start:start + step]
        for r, s in zip(block, run_seeds(spec.seed, block)):
            rec = recording(run_scenario(base, draws, r, s), spec.keep_hz)
            longest = max(longest, rec.count)
            samples = max(samples, _envelope_samples(rec.t_end, dt))
            lengths.add(rec.t_end)
            spacings.add(rec.spacing)
        advance(len(block))
    return Layout(records_per_run=longest, envelope_dt=dt, envelope_samples=samples,
                  varied_length=len(lengths) > 1,
                  varied_spacing=max(spacings) - min(spacings) > 1e-12 * max(spacings))


def chunk_bytes(spec: Spec, layout: Layout, runs: int) -> int:
    """Memory one chunk of `runs` runs needs while computed (compute_chunk): the core's float64
    records of one controller at a time, the kept float32 trajectories and envelopes of all
    controllers, metrics and the C scenarios."""
    record = lib.QS_NRECORD * layout.records_per_run
    per_controller = (layout.envelope_samples * 3 * 4 + (len(metric_names()) + 5) * 8
                      + (record * 4 if spec.keep_hz else 0))
    per_run = (record * 8 + len(spec.controllers) * per_controller
               + 2 * ffi.sizeof("qs_scenario") + ffi.sizeof("qs_run_summary"))
    return runs * per_run


def merge_bytes(spec: Spec, layout: Optional[Layout]) -> int:
    """Memory the merge and the figures need: every run's metrics (and a copy with settling
    times held), status and envelope, and the figures' float64 working copies of one axis."""
    samples = layout.envelope_samples if layout else 0
    per_controller = (2 * len(metric_names()) + 4) * 8 + samples * 3 * 4
    per_run = len(spec.controllers) * per_controller + 16 + 8 * len(spec.varies) + 2 * samples * 8
    return spec.runs * per_run


def check_chunk_memory(spec: Spec, layout: Layout, where: str = "") -> None:
    need = chunk_bytes(spec, layout, spec.chunk_size)
    per_run = chunk_bytes(spec, layout, 1)
    available = available_memory() or 0
    fit = int(MEMORY_SHARE * available // per_run) if per_run else 0
    remedy = ("keep fewer samples (a lower --keep-trajectories HZ or a shorter sim.duration) or "
              f"put fewer runs in a chunk (--chunk-size {max(1, fit)} fits)" if spec.keep_hz
              else f"use a shorter sim.duration or --chunk-size {max(1, fit)}")
    check_memory(need, f"a chunk of {spec.chunk_size} runs{where} "
                 f"({human_bytes(per_run)} a run)", remedy)


def check_merge_memory(spec: Spec, layout: Optional[Layout]) -> None:
    per_run = merge_bytes(dataclasses.replace(spec, runs=1), layout)
    fit = int(MEMORY_SHARE * (available_memory() or 0) // per_run)
    check_memory(merge_bytes(spec, layout), f"--runs {spec.runs}: the merge of every run's "
                 "metrics and envelope", f"use fewer --runs (about {fit} fit)")


@dataclass
class ChunkResult:
    """Per controller: metrics[run, metric], status[run], fail_time[run], n_records[run],
    t_end[run] (the run's end: its last step, or its fail time), envelope[run, k, xyz] on the
    layout's grid, in_lanes[1] (how many of the chunk's flights flew in lanes) and, with
    --keep-trajectories, trajectories[run, k, record column]; runs, seeds and identity (the
    run's fingerprint and the chunk index)."""
    arrays: Dict[str, np.ndarray]


def _envelope(records: np.ndarray, n: int, rec: Recording, ok: bool, dt: float,
              out: np.ndarray) -> None:
    """One run's x, y, z on the envelope grid: its own records when the grid falls on them,
    else linear interpolation between them (runs whose record spacing differs)."""
    if n == 0:
        return
    stride = _stride(dt, rec.spacing)
    if ok and stride:
        samples = records[:n:stride][:, ENVELOPE_COLUMNS]
        out[: len(samples)] = samples
        return
    t = records[:n, 0]
    grid = np.arange(_envelope_samples(float(t[-1]), dt)) * dt
    for k, column in enumerate(ENVELOPE_COLUMNS):
        out[: len(grid), k] = np.interp(grid, t, records[:n, column])


def _check_cancel(cancel) -> None:
    if cancel is not None and cancel[0]:
        raise Cancelled()


def compute_chunk(spec: Spec, chunk: int, threads: int = 1, layout: Optional[Layout] = None,
                  cancel=None) -> ChunkResult:
    """One chunk: its runs for every controller through the batch core (qs_batch_run_isa at the
    level quadsmc.isa.chosen(); the results are the same bits at every level). `cancel` (a cffi
    int*, or None) stops it between runs when set: Cancelled is raised. in_lanes_C holds how
    many of the chunk's flights of controller C flew in lanes (shape (1,))."""
    used = isa.chosen()
    base = spec.base()
    layout = layout if layout is not None else plan(spec, base)
    check_chunk_memory(spec, layout)
    runs = spec.chunk_runs(chunk)
    seeds = run_seeds(spec.seed, runs)
    if spec.varies:
        scenarios = run_scenarios(spec, base, draw_all(spec), runs)
        recordings = [recording(sc, spec.keep_hz) for sc in scenarios]

        def c_array(members: List[int], controller: str):
            return core.to_c_array([scenarios[i] for i in members], controller)
    else:   # the runs differ in their seed only (plan): one conversion, copied with each seed
        recordings = [recording(base, spec.keep_hz)] * len(runs)

        def c_array(members: List[int], controller: str):
            return core.seeded_array(base, controller, [seeds[i] for i in members])
    groups: Dict[int, List[int]] = {}
    for i, rec in enumerate(recordings):   # one batch per record spacing
        groups.setdefault(rec.every, []).append(i)
    n, names = len(runs), metric_names()
    arrays: Dict[str, np.ndarray] = {}
    for controller in spec.controllers:
        metrics = np.empty((n, len(names)))
        status = np.empty(n, dtype=np.int64)
        fail_time = np.empty(n)
        n_records = np.empty(n, dtype=np.int64)
        t_end = np.empty(n)
        envelope = np.full((n, layout.envelope_samples, 3), np.nan, dtype=ENVELOPE_DTYPE)
        trajectories = (np.full((n, layout.records_per_run, lib.QS_NRECORD), np.nan,
                                dtype=TRAJECTORY_DTYPE) if spec.keep_hz else None)
        in_lanes = 0
        for every, members in groups.items():
            _check_cancel(cancel)
            capacity = max(recordings[i].count for i in members)
            flights = c_array(members, controller)
            records = np.full((len(members), capacity, lib.QS_NRECORD), np.nan)
            summaries = ffi.new("qs_run_summary[]", len(members))
            code, lanes = isa.batch_run(flights, len(members), threads, summaries,
                                        ffi.cast("qs_record *", ffi.from_buffer(records)),
                                        capacity, every, cancel, at=used)
            in_lanes += lanes
            if code == BATCH_CANCELLED:
                raise Cancelled()
            if code != 0:
                raise ScenarioError(f"chunk {chunk}: the batch core refused {code} of its runs "
                                    "(status {}); the runs passed validation, so this is a bug"
                                    .format(code if code < 0 else "configuration or capacity"))
            metrics[members] = metric_table(summaries, len(members))
            for k, i in enumerate(members):
                s = summaries[k]
                status[i], fail_time[i], n_records[i] = s.status, s.fail_time, s.n_records
                t_end[i] = recordings[i].t_end if s.status == 0 else s.fail_time
                _envelope(records[k], int(s.n_records), recordings[i], s.status == 0,
                          layout.envelope_dt, envelope[i])
                if trajectories is not None:
                    trajectories[i, :capacity] = records[k]
            del records
        arrays[f"metrics_{controller}"] = metrics
        arrays[f"status_{controller}"] = status
        arrays[f"fail_time_{controller}"] = fail_time
        arrays[f"n_records_{controller}"] = n_records
        arrays[f"t_end_{controller}"] = t_end
        arrays[f"envelope_{controller}"] = envelope
        arrays[f"in_lanes_{controller}"] = np.array([in_lanes], dtype=np.int64)
        if trajectories is not None:
            arrays[f"trajectories_{controller}"] = trajectories
    arrays["runs"] = np.array(list(runs), dtype=np.int64)
    arrays["seeds"] = np.array(seeds, dtype=np.uint64)
    arrays["identity"] = np.array(chunk_identity(spec, chunk))
    return ChunkResult(arrays)


def chunk_identity(spec: Spec, chunk: int) -> str:
    """What a chunk file is a part of: the run's fingerprint and the chunk's index."""
    return f"{spec.fingerprint()}/{chunk}"


def chunk_shapes(spec: Spec, layout: Layout, chunk: int) -> Dict[str, Tuple[Tuple[int, ...], str]]:
    """Each array of a chunk file: its shape and dtype kind ('f', 'i', 'u', 'U')."""
    n = len(spec.chunk_runs(chunk))
    shapes: Dict[str, Tuple[Tuple[int, ...], str]] = {
        "runs": ((n,), "i"), "seeds": ((n,), "u"), "identity": ((), "U")}
    for c in spec.controllers:
        shapes.update({f"metrics_{c}": ((n, len(metric_names())), "f"),
                       f"status_{c}": ((n,), "i"), f"fail_time_{c}": ((n,), "f"),
                       f"n_records_{c}": ((n,), "i"), f"t_end_{c}": ((n,), "f"),
                       f"envelope_{c}": ((n, layout.envelope_samples, 3), "f"),
                       f"in_lanes_{c}": ((1,), "i")})
        if spec.keep_hz:
            shapes[f"trajectories_{c}"] = ((n, layout.records_per_run, lib.QS_NRECORD), "f")
    return shapes


def check_controllers(controllers: Sequence[str], option: str) -> None:
    """Refuses an empty list or a name that is not a controller, naming the option."""
    if not controllers:
        raise ScenarioError(f"{option}: name at least one controller")
    for c in controllers:
        if c not in core.CONTROLLERS:
            raise ScenarioError(f"{option} = {c!r}: must be one of " + ", ".join(core.CONTROLLERS))


def make_spec(scenario: Scenario, runs: int, seed: int, controllers: Sequence[str],
              varies: Sequence[Vary], keep_hz: Optional[float], chunk_size: int = 0) -> Spec:
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) \
            or not 1 <= runs <= 10_000_000:
        raise ScenarioError(f"--runs = {runs!r}: must be an integer from 1 to 10000000")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) \
            or not 0 <= seed < 2 ** 63:
        raise ScenarioError(f"--seed = {seed!r}: must be an integer from 0 to 2^63 - 1")
    check_controllers(controllers, "--controller")
    if keep_hz is not None:
        plant_hz = scenario.sim.control_rate_hz * scenario.sim.substeps
        if not (np.isfinite(keep_hz) and 0 < keep_hz <= plant_hz):
            raise ScenarioError(f"--keep-trajectories = {keep_hz!r}: must be a rate in Hz "
                                f"> 0 and <= the plant rate {plant_hz:g} Hz")
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) \
            or not 0 <= chunk_size <= 1_000_000:
        raise ScenarioError(f"--chunk-size = {chunk_size!r}: must be an integer from 1 to "
                            "1000000 (0: the default)")
    chunk_size = int(chunk_size) or max(1, min(250, -(-runs // 8)))
    return Spec(scenario_toml=scenario_to_toml(scenario), runs=int(runs), seed=int(seed),
                controllers=tuple(dict.fromkeys(controllers)), varies=tuple(varies),
                keep_hz=None if keep_hz is None else float(keep_hz), chunk_size=chunk_size)
