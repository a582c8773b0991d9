"""--scheduler: the address checked before anything is written, the connection made before the
run starts, and the chunks computed as tasks on that Dask cluster."""
from __future__ import annotations

import re
import socket
from typing import Callable, Optional, Sequence, Tuple

from ..limits import MEMORY_SHARE, human_bytes
from ..schema import ScenarioError
from .engine import Layout, Spec, chunk_bytes, compute_chunk

DASK_HINT = ('pip install ".[dask]" in the quadsmc checkout, or pip install '
             '"dask[distributed]"')
CONNECT_TIMEOUT_S = 10.0
_HOST_PORT_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")
_HOST = re.compile(r"^(?:[A-Za-z0-9](?:[A-Za-z0-9-]*[A-Za-z0-9])?)(?:\.[A-Za-z0-9]"
                   r"(?:[A-Za-z0-9-]*[A-Za-z0-9])?)*$")


def parse_scheduler(address: str) -> Optional[Tuple[str, int]]:
    """The (host, port) of a Dask scheduler address (`tcp://HOST:PORT`, `tls://`, `ws://`,
    `wss://`, `ucx://`, or `HOST:PORT`), None for an in-process `inproc://` address; a
    ScenarioError naming the address when it is malformed."""
    text = address.strip() if isinstance(address, str) else ""
    usage = (f"--scheduler {address!r}: not a Dask scheduler address; expected "
             "tcp://HOST:PORT (or tls://, ws://, wss://, ucx://), e.g. tcp://127.0.0.1:8786")
    scheme, sep, location = text.partition("://")
    if not sep:
        scheme, location = "tcp", text
    scheme = scheme.lower()
    if scheme == "inproc":
        if not location:
            raise ScenarioError(usage)
        return None
    if scheme not in _HOST_PORT_SCHEMES:
        raise ScenarioError(usage)
    if location.startswith("["):
        host, close, rest = location[1:].partition("]")
        if not close or not rest.startswith(":") or not host or \
                not re.fullmatch(r"[0-9A-Fa-f:.]+", host):
            raise ScenarioError(usage)
        port_text = rest[1:]
    else:
        host, colon, port_text = location.rpartition(":")
        if not colon or not _HOST.match(host):
            raise ScenarioError(usage)
    if not port_text.isdigit() or not 1 <= int(port_text) <= 65535:
        raise ScenarioError(usage)
    return host, int(port_text)


def connect(address: str):
    """A dask.distributed Client on the scheduler, or a one-line ScenarioError: Dask missing
    (with the install that works), or the scheduler unreachable."""
    host_port = parse_scheduler(address)
    try:
        from dask.distributed import Client
    except ImportError:
        raise ScenarioError(f"--scheduler needs Dask: {DASK_HINT}") from None
    if host_port is not None:
        try:   # fails fast where the scheduler is down, before Dask's retries
            socket.create_connection(host_port, timeout=CONNECT_TIMEOUT_S / 2).close()
        except OSError as exc:
            reason = exc.strerror or str(exc) or type(exc).__name__
            raise ScenarioError(f"--scheduler {address}: cannot connect ({reason})") from None
    try:
        return Client(address, timeout=f"{CONNECT_TIMEOUT_S:g}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise ScenarioError(f"--scheduler {address}: cannot connect "
                            f"({str(exc).splitlines()[0] if str(exc) else type(exc).__name__})") \
            from None


def check_worker_memory(client, spec: Spec, layout: Layout) -> None:
    """Refuses when a worker's memory limit cannot hold its threads' chunks at once."""
    need = chunk_bytes(spec, layout, spec.chunk_size)
    workers = client.scheduler_info().get("workers", {})
    for address, info in workers.items():
        limit, threads = info.get("memory_limit") or 0, info.get("nthreads") or 1
        if limit and threads * need > MEMORY_SHARE * limit:
            raise ScenarioError(
                f"--scheduler: worker {address} ({threads} threads, memory limit "
                f"{human_bytes(limit)}) cannot hold {threads} chunks of {spec.chunk_size} runs "
                f"({human_bytes(need)} each); use --chunk-size or a lower "
                "--keep-trajectories HZ")


def compute_on_cluster(client, address: str, spec: Spec, layout: Layout,
                       missing: Sequence[int], save: Callable[[int, object], None]) -> None:
    """Each missing chunk a task; the client saves each as it completes and releases it. On any
    interruption the tasks still pending are cancelled."""
    from dask.distributed import as_completed
    futures = {client.submit(compute_chunk, spec, chunk, 1, layout, pure=False): chunk
               for chunk in missing}
    try:
        for future in as_completed(list(futures)):
            chunk = futures.pop(future)
            try:
                result = future.result()
            except ScenarioError:
                raise
            except Exception as exc:  # noqa: BLE001 - a task's failure, reported in one line
                raise ScenarioError(f"--scheduler {address}: chunk {chunk} failed on the "
                                    f"cluster ({type(exc).__name__}: {exc})") from None
            future.release()
            save(chunk, result)
    finally:
        if futures:
            client.cancel(list(futures))
