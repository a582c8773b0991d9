"""cffi build script: compiles native/src/*/*.c (flight and sim) into the extension quadsmc._core.

The C declarations are read from the CFFI-BEGIN/CFFI-END regions of the public headers, so the
header stays the single description of the API.
"""
from __future__ import annotations

import glob
import os
import re

from cffi import FFI

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
NATIVE = os.path.join(ROOT, "native")
INCLUDE = os.path.join(NATIVE, "include")
HEADERS = ["quadsmc_wind.h", "quadsmc.h"]  # dependency order


def cffi_declarations(path: str) -> str:
    """The text between /* CFFI-BEGIN */ and /* CFFI-END */ of one header."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    match = re.search(r"/\* CFFI-BEGIN \*/(.*?)/\* CFFI-END \*/", text, re.S)
    if not match:
        raise RuntimeError(f"{path}: no CFFI-BEGIN/CFFI-END region")
    return match.group(1)


ffibuilder = FFI()
ffibuilder.cdef("typedef double qs_real;\n" + "".join(
    cffi_declarations(os.path.join(INCLUDE, h)) for h in HEADERS))
ffibuilder.set_source(
    "quadsmc._core",
    '#include "quadsmc.h"\n',
    sources=sorted(os.path.relpath(p, ROOT)
                   for p in glob.glob(os.path.join(NATIVE, "src", "*", "*.c"))),
    include_dirs=[os.path.relpath(INCLUDE, ROOT)],
    extra_compile_args=["-std=c99", "-O2", "-fno-math-errno", "-pthread"],
    extra_link_args=["-pthread"],
    libraries=["m"],
)

if __name__ == "__main__":
    ffibuilder.compile(verbose=True)
