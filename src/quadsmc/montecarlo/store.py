"""The --out directory of a Monte Carlo run: its lock, its manifest, its chunk files (each whole,
checked before it is trusted) and the streaming merge of the chunks.

    DIR/.quadsmc-lock          held (flock) by the run using DIR: its pid and command
    DIR/chunks/manifest.json   what the run is (its fingerprint)
    DIR/chunks/chunk-NNNNN.npz one chunk's results, written atomically
"""
from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import re
import shlex
import sys
import time
import zipfile
from typing import Callable, Dict, Iterator, List, Optional, Sequence

import numpy as np

from ..limits import check_memory
from ..output import atomic_path, write_json
from ..schema import ScenarioError
from .engine import ChunkResult, Layout, Spec, chunk_identity, chunk_shapes, metric_names

LOCK_NAME = ".quadsmc-lock"
OUTPUTS = ("runs.csv", "summary.json", "envelope.png", "distributions.png")
_CHUNK_FILE = re.compile(r"^chunk-(\d{5,})\.npz$")


def chunk_path(out_dir: str, chunk: int) -> str:
    return os.path.join(out_dir, "chunks", f"chunk-{chunk:05d}.npz")


def manifest_path(out_dir: str) -> str:
    return os.path.join(out_dir, "chunks", "manifest.json")


@contextlib.contextmanager
def writing(path: str, saved: str = "") -> Iterator[None]:
    """An OSError while writing `path` becomes one line naming it (and what is kept)."""
    try:
        yield
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise ScenarioError(f"cannot write {path}: {reason}" + (f"; {saved}" if saved else "")) \
            from None


def check_out_dir(out_dir: str) -> None:
    """Refuses an --out that cannot hold the results, before anything is written."""
    if not out_dir or not out_dir.strip():
        raise ScenarioError("--out '': must name a directory")
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        raise ScenarioError(f"--out {out_dir}: is a file, not a directory")
    probe = os.path.abspath(out_dir)
    while not os.path.exists(probe):
        parent = os.path.dirname(probe)
        if parent == probe:
            break
        probe = parent
    if not os.path.isdir(probe):
        raise ScenarioError(f"--out {out_dir}: {probe} is a file, not a directory")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise ScenarioError(f"--out {out_dir}: cannot write in {probe} (permission denied)")


@contextlib.contextmanager
def locked(out_dir: str) -> Iterator[None]:
    """Holds DIR/.quadsmc-lock (flock, released by the kernel when the process ends, however it
    ends) while a run uses DIR; a second run gets a one-line refusal naming the holder."""
    path = os.path.join(out_dir, LOCK_NAME)
    with writing(path):
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise ScenarioError(f"--out {out_dir}: cannot lock {path}: {exc.strerror}") \
                    from None
            raise ScenarioError(f"--out {out_dir}: in use by another Monte Carlo run "
                                f"({_holder(fd)}); wait for it to end or use another --out") \
                from None
        command = " ".join(shlex.quote(a) for a in sys.argv)
        holder = f"pid {os.getpid()}: {command[:300]}"
        with writing(path):
            os.ftruncate(fd, 0)
            os.pwrite(fd, holder.encode("utf-8", "replace"), 0)
        try:
            yield
        finally:
            with contextlib.suppress(OSError):
                os.ftruncate(fd, 0)
    finally:
        os.close(fd)   # releases the lock


def _holder(fd: int) -> str:
    for _ in range(20):   # the holder writes its name just after it takes the lock
        text = os.pread(fd, 1000, 0).decode("utf-8", "replace").strip()
        if text:
            return text
        time.sleep(0.01)
    return "holder unknown"


def read_manifest(out_dir: str) -> "tuple[str, Optional[dict]]":
    """('missing', None), ('damaged', None) or ('ok', the manifest)."""
    path = manifest_path(out_dir)
    try:
        with open(path, "rb") as f:
            data = json.loads(f.read().decode("utf-8"))
    except FileNotFoundError:
        return "missing", None
    except (OSError, ValueError):   # unreadable, not UTF-8, not JSON
        return "damaged", None
    if not isinstance(data, dict) or not isinstance(data.get("fingerprint"), str):
        return "damaged", None
    return "ok", data


def write_manifest(out_dir: str, spec: Spec) -> None:
    path = manifest_path(out_dir)
    with writing(path):
        write_json(path, {"fingerprint": spec.fingerprint(), "runs": spec.runs,
                          "seed": spec.seed, "chunk_size": spec.chunk_size, "chunks": spec.chunks,
                          "controllers": list(spec.controllers),
                          "varies": [v.text() for v in spec.varies], "keep_hz": spec.keep_hz})


def _member_header(zf: zipfile.ZipFile, name: str) -> "tuple[tuple, np.dtype]":
    with zf.open(name) as f:
        version = np.lib.format.read_magic(f)
        if version == (1, 0):
            shape, _, dtype = np.lib.format.read_array_header_1_0(f)
        else:
            shape, _, dtype = np.lib.format.read_array_header_2_0(f)
    return shape, dtype


def chunk_problem(path: str, spec: Spec, layout: Layout, chunk: int) -> Optional[str]:
    """None when the chunk file is whole (every array passes the zip's CRC-32 check) and belongs
    to this run (its identity, runs, seeds and array shapes); else what is wrong."""
    from .engine import run_seeds
    shapes = chunk_shapes(spec, layout, chunk)
    try:
        with zipfile.ZipFile(path) as zf:
            if sorted(zf.namelist()) != sorted(k + ".npy" for k in shapes):
                return "not a chunk of this run"
            bad = zf.testzip()
            if bad is not None:
                return f"{bad} fails its CRC-32 check"
            for key, (shape, kind) in shapes.items():
                got, dtype = _member_header(zf, key + ".npy")
                if tuple(got) != shape or dtype.kind != kind:
                    return f"{key} has shape {tuple(got)}, expected {shape}"
        with np.load(path) as data:
            if str(data["identity"]) != chunk_identity(spec, chunk):
                return "a chunk of another run"
            runs = spec.chunk_runs(chunk)
            if not np.array_equal(data["runs"], np.arange(runs.start, runs.stop)) or \
                    [int(s) for s in data["seeds"]] != run_seeds(spec.seed, runs):
                return "its runs or seeds are not this chunk's"
    except Exception as exc:  # noqa: BLE001 - whatever a damaged file raises, it is damaged
        return f"unreadable ({type(exc).__name__}: {exc})" if str(exc) else \
            f"unreadable ({type(exc).__name__})"
    return None


def _identity_fingerprint(path: str) -> Optional[str]:
    """The fingerprint a chunk file names, or None when it cannot be read."""
    try:
        with np.load(path) as data:
            return str(data["identity"]).split("/")[0]
    except Exception:  # noqa: BLE001 - an unreadable chunk names nothing
        return None


def _remove_temporaries(out_dir: str) -> None:
    """The temporary files of writes a killed run left (atomic_path names them .NAME.*): no
    other run writes here while we hold the lock."""
    chunks_dir = os.path.join(out_dir, "chunks")
    for directory, names in ((out_dir, OUTPUTS), (chunks_dir, ("manifest.json", "chunk-"))):
        if not os.path.isdir(directory):
            continue
        for entry in os.listdir(directory):
            if any(entry.startswith("." + name + ("" if name.endswith("-") else "."))
                   for name in names):
                path = os.path.join(directory, entry)
                with writing(path), contextlib.suppress(FileNotFoundError):
                    os.unlink(path)


def prepare(out_dir: str, spec: Spec, layout: Layout,
            log: Callable[[str], None]) -> List[int]:
    """The chunks still to compute. A directory holding another Monte Carlo run is refused; a
    damaged manifest is rewritten and damaged chunks are removed to be recomputed, said on one
    line."""
    chunks_dir = os.path.join(out_dir, "chunks")
    _remove_temporaries(out_dir)
    state, manifest = read_manifest(out_dir)
    refusal = (f"--out {out_dir}: holds chunks of a different Monte Carlo run (scenario, runs, "
               "seed, controllers, --vary, --keep-trajectories or --chunk-size differ); use "
               f"another --out or delete {chunks_dir}")
    notes = []
    if state == "ok" and manifest["fingerprint"] != spec.fingerprint():
        raise ScenarioError(refusal)
    if state != "ok":
        names = sorted(n for n in (os.listdir(chunks_dir) if os.path.isdir(chunks_dir) else ())
                       if _CHUNK_FILE.match(n))
        for name in names:
            found = _identity_fingerprint(os.path.join(chunks_dir, name))
            if found is not None and found != spec.fingerprint():
                raise ScenarioError(refusal + f" (and its manifest.json is {state})")
        if state == "damaged":
            notes.append(f"{manifest_path(out_dir)} was damaged and is rewritten")
        for name in OUTPUTS:   # results of an unknown run must not mix with this run's
            with writing(os.path.join(out_dir, name)), contextlib.suppress(FileNotFoundError):
                os.unlink(os.path.join(out_dir, name))
        write_manifest(out_dir, spec)
    missing, damaged = [], []
    for chunk in range(spec.chunks):
        path = chunk_path(out_dir, chunk)
        if not os.path.exists(path):
            missing.append(chunk)
            continue
        problem = chunk_problem(path, spec, layout, chunk)
        if problem is not None:
            damaged.append(f"{os.path.basename(path)}: {problem}")
            with writing(path):
                os.unlink(path)
            missing.append(chunk)
    if damaged:
        shown = "; ".join(damaged[:3]) + (f"; and {len(damaged) - 3} more"
                                          if len(damaged) > 3 else "")
        notes.append(f"recomputing {len(damaged)} damaged chunk"
                     f"{'s' if len(damaged) > 1 else ''} ({shown})")
    if notes:
        log("quadsmc montecarlo: " + "; ".join(notes))
    return missing


def save_chunk(out_dir: str, chunk: int, result: ChunkResult, saved: int, total: int) -> None:
    path = chunk_path(out_dir, chunk)
    with writing(path, f"the {saved} of {total} chunks saved so far are kept: make room and "
                 "run the same command again to resume"):
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as f:
                np.savez(f, **result.arrays)


def merge_chunks(out_dir: str, spec: Spec, layout: Layout,
                 advance: Callable[[int], None] = lambda n: None) -> Dict[str, np.ndarray]:
    """Every run's metrics, status, fail time, end and envelope, and each chunk's count of
    flights in lanes (in_lanes_C[chunk]), filled chunk by chunk (one chunk's arrays in memory at
    a time; kept trajectories are never read)."""
    n, m = spec.runs, len(metric_names())
    arrays: Dict[str, np.ndarray] = {"runs": np.empty(n, dtype=np.int64),
                                     "seeds": np.empty(n, dtype=np.uint64)}
    for c in spec.controllers:
        arrays.update({f"metrics_{c}": np.empty((n, m)), f"status_{c}": np.empty(n, np.int64),
                       f"fail_time_{c}": np.empty(n), f"n_records_{c}": np.empty(n, np.int64),
                       f"t_end_{c}": np.empty(n),
                       f"envelope_{c}": np.empty((n, layout.envelope_samples, 3), np.float32),
                       f"in_lanes_{c}": np.empty(spec.chunks, np.int64)})
    for chunk in range(spec.chunks):
        runs = spec.chunk_runs(chunk)
        path = chunk_path(out_dir, chunk)
        try:
            with np.load(path) as data:
                for key, target in arrays.items():
                    if key.startswith("in_lanes_"):   # one count per chunk
                        target[chunk:chunk + 1] = data[key]
                    else:
                        target[runs.start:runs.stop] = data[key]
        except Exception as exc:  # noqa: BLE001 - damaged after it was checked
            with contextlib.suppress(OSError):
                os.unlink(path)
            raise ScenarioError(f"{path} became unreadable during the merge ({type(exc).__name__}"
                                f"); it was removed: run the same command again to recompute "
                                "it") from None
        advance(1)
    return arrays


class Trajectories(Sequence):
    """The kept trajectories (--keep-trajectories) of one controller, chunk by chunk: item k is
    chunk k's float32 array [run, sample, column] (columns: quadsmc.core.RECORD_COLUMNS; NaN
    after a run's last record), read from its file when asked for, so that iterating holds one
    chunk at a time. `runs(k)` is the range of runs of chunk k."""

    def __init__(self, out_dir: str, controller: str) -> None:
        state, manifest = read_manifest(out_dir)
        if state != "ok":
            raise ScenarioError(f"{out_dir}: no Monte Carlo run here (its chunks/manifest.json "
                                f"is {state})")
        if controller not in manifest.get("controllers", ()):
            raise ScenarioError(f"{out_dir}: no runs of {controller!r} (controllers: "
                                + ", ".join(manifest.get("controllers", ())) + ")")
        if not manifest.get("keep_hz"):
            raise ScenarioError(f"{out_dir}: no trajectories kept for {controller} "
                                "(run with --keep-trajectories HZ)")
        self.out_dir, self.controller = out_dir, controller
        self.fingerprint = manifest["fingerprint"]
        self.chunk_size = int(manifest["chunk_size"])
        self.total_runs = int(manifest["runs"])
        self.chunks = -(-self.total_runs // self.chunk_size)

    def __len__(self) -> int:
        return self.chunks

    def runs(self, chunk: int) -> range:
        return range(chunk * self.chunk_size,
                     min(self.total_runs, (chunk + 1) * self.chunk_size))

    def __getitem__(self, chunk):  # type: ignore[override]
        if isinstance(chunk, slice):
            return [self[k] for k in range(*chunk.indices(self.chunks))]
        if chunk < 0:
            chunk += self.chunks
        if not 0 <= chunk < self.chunks:
            raise IndexError(f"chunk {chunk}: this run has {self.chunks} chunks")
        path = chunk_path(self.out_dir, chunk)
        key = f"trajectories_{self.controller}"
        try:
            with zipfile.ZipFile(path) as zf:
                shape, dtype = _member_header(zf, key + ".npy")
            check_memory(int(np.prod(shape)) * dtype.itemsize, f"{path}: {key}",
                         "read fewer chunks at a time")
            with np.load(path) as data:
                if str(data["identity"]) != f"{self.fingerprint}/{chunk}":
                    raise ScenarioError(f"{path}: not a chunk of this run")
                return data[key]
        except FileNotFoundError:
            raise ScenarioError(f"{path} is missing: the run is not complete; run its command "
                                "again to finish it") from None
        except ScenarioError:
            raise
        except Exception as exc:  # noqa: BLE001 - a damaged file, whatever it raises
            raise ScenarioError(f"{path} is damaged ({type(exc).__name__}); run the command "
                                "that made it again to recompute it") from None
