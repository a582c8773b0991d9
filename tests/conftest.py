"""Shared helpers for the quadsmc tests."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def run_cli(*args: str, cwd: "Path | str | None" = None,
            timeout: float = 120) -> subprocess.CompletedProcess:
    """`python -m quadsmc.cli ARGS` as a subprocess, text output captured."""
    return subprocess.run([sys.executable, "-m", "quadsmc.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=timeout)


@pytest.fixture
def cli():
    return run_cli


def write_toml(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path
