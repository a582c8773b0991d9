"""What a request needs (memory for records, disk for files) against what this machine has,
checked before anything is allocated or written, so that a request that cannot finish is refused
up front with the remedy instead of dying half-way."""
from __future__ import annotations

import os
import re
import shutil
from typing import List, Optional

from .schema import ScenarioError

MEMORY_SHARE = 0.5   # a request may take at most half of the memory available when it starts
MEMORY_ENV = "QUADSMC_MEMORY_AVAILABLE"   # bytes (or with K, M, G, T: powers of 1024), overrides
_SUFFIX = {"": 1, "K": 2 ** 10, "M": 2 ** 20, "G": 2 ** 30, "T": 2 ** 40}
CSV_BYTES_PER_VALUE = 16   # "%.9g," is at most 16 characters: sign, 9 digits, point, e-XX, comma


def _meminfo_available() -> Optional[int]:
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _cgroup_headroom() -> Optional[int]:
    """memory.max - memory.current of this process's cgroup (v2), or the v1 equivalents."""
    paths = []
    try:
        with open("/proc/self/cgroup", encoding="ascii") as f:
            for line in f:
                parts = line.strip().split(":", 2)
                if len(parts) == 3 and parts[0] == "0":
                    paths.append(("/sys/fs/cgroup" + parts[2].rstrip("/"), "memory.max",
                                  "memory.current"))
    except OSError:
        pass
    paths += [("/sys/fs/cgroup", "memory.max", "memory.current"),
              ("/sys/fs/cgroup/memory", "memory.limit_in_bytes", "memory.usage_in_bytes")]
    for directory, limit_name, usage_name in paths:
        try:
            with open(os.path.join(directory, limit_name), encoding="ascii") as f:
                limit = f.read().strip()
            with open(os.path.join(directory, usage_name), encoding="ascii") as f:
                usage = int(f.read().strip())
        except (OSError, ValueError):
            continue
        if limit == "max" or not limit.isdigit() or int(limit) >= 1 << 60:
            return None
        return max(0, int(limit) - usage)
    return None


def _address_space_headroom() -> Optional[int]:
    """RLIMIT_AS (ulimit -v) minus the address space this process already holds."""
    try:
        import resource
        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    except (ImportError, OSError, ValueError, AttributeError):
        return None
    if soft == resource.RLIM_INFINITY or soft < 0:
        return None
    used = 0
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("VmSize:"):
                    used = int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return max(0, soft - used)


def available_memory() -> Optional[int]:
    """Bytes this process can still allocate: QUADSMC_MEMORY_AVAILABLE when set (to plan for
    another machine, or in tests), else the least of the system's available memory, its cgroup's
    headroom and its address-space limit; None when none of them can be read."""
    text = os.environ.get(MEMORY_ENV, "").strip()
    if text:
        match = re.fullmatch(r"(\d+(?:\.\d+)?)\s*([KMGT]?)(?:i?B)?", text, re.I)
        if not match:
            raise ScenarioError(f"{MEMORY_ENV} = {text!r}: expected a number of bytes, for "
                                "example 8G or 8589934592")
        return int(float(match.group(1)) * _SUFFIX[match.group(2).upper()])
    found: List[int] = [v for v in (_meminfo_available(), _cgroup_headroom(),
                                    _address_space_headroom()) if v is not None]
    if not found:
        try:
            found.append(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
        except (ValueError, OSError, AttributeError):
            return None
    return min(found)


def human_bytes(n: float) -> str:
    for unit in ("bytes", "KiB", "MiB", "GiB", "TiB"):
        if n < 1024 or unit == "TiB":
            return f"{n:.0f} {unit}" if unit == "bytes" else f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} TiB"  # pragma: no cover


def check_memory(need: int, what: str, remedy: str) -> None:
    """A ScenarioError naming the need, what is available and the remedy, when `need` bytes are
    more than MEMORY_SHARE of the memory available now."""
    available = available_memory()
    if available is not None and need > MEMORY_SHARE * available:
        raise ScenarioError(f"{what} needs {human_bytes(need)} of memory, more than "
                            f"{MEMORY_SHARE:.0%} of the {human_bytes(available)} available "
                            f"now; {remedy}")


def check_disk(need: int, directory: str, what: str, remedy: str) -> None:
    """A ScenarioError when the file system of `directory` (or of its nearest existing parent)
    has less than `need` bytes free."""
    probe = os.path.abspath(directory)
    while not os.path.isdir(probe) and os.path.dirname(probe) != probe:
        probe = os.path.dirname(probe)
    try:
        usage = shutil.disk_usage(probe)
    except OSError:
        return
    free = usage.free
    if usage.total > 0 and need > free:  # a size of 0: a pseudo file system that tells nothing
        raise ScenarioError(f"{what} needs up to {human_bytes(need)} of disk, and {probe} has "
                            f"{human_bytes(free)} free; {remedy}")


def csv_bytes(rows: int, columns: int) -> int:
    """An upper bound on the size of a CSV of `rows` x `columns` values written as %.9g."""
    return rows * columns * CSV_BYTES_PER_VALUE + columns * 24
