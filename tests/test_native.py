"""The C tests of the core (native/tests), built strict (-std=c99 -Wall -Wextra -Werror
-pedantic), under AddressSanitizer and UndefinedBehaviorSanitizer, and in single precision."""
from __future__ import annotations

import os
import shutil
import subprocess

import pytest

NATIVE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "native")


@pytest.mark.skipif(shutil.which("make") is None or shutil.which("cc") is None,
                    reason="needs make and a C compiler")
def test_c_unit_tests_pass_strict_sanitized_and_in_float():
    proc = subprocess.run(["make", "-s", "-C", NATIVE, "test"], capture_output=True, text=True,
                          timeout=600)
    summary = [line for line in proc.stdout.splitlines() if " passed, " in line]
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    assert summary and all(line.endswith(" 0 failed") for line in summary), summary
