"""cffi build script: compiles native/src/*/*.c (flight and sim) into the extension quadsmc._core.

The C declarations are read from the CFFI-BEGIN/CFFI-END regions of the public headers, so the
header stays the single description of the API.
"""
from __future__ import annotations

import glob
import os
import re
import shlex
import shutil
import sys

COMPILER_HELP = ("install one (Debian/Ubuntu: apt-get install gcc; Fedora/RHEL: dnf install gcc; "
                 "Alpine: apk add build-base; macOS: xcode-select --install; Windows: the "
                 "Microsoft C++ Build Tools) or point CC at one")


def _compiler_command() -> list:
    """The command setuptools will compile C with (CC, else the compiler Python was built
    with), split into words; ["msvc"] or [] on Windows, by whether Visual C++ is installed."""
    try:
        import setuptools  # noqa: F401  (provides distutils where the standard library has none)
        from distutils import ccompiler, sysconfig as distutils_sysconfig
    except ImportError:  # pragma: no cover
        import sysconfig
        return shlex.split(os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc")
    compiler = ccompiler.new_compiler()
    if compiler.compiler_type == "msvc":  # pragma: no cover (Windows)
        try:
            compiler.initialize()
        except Exception:  # DistutilsPlatformError: no Visual C++ found
            return []
        return ["msvc"]
    distutils_sysconfig.customize_compiler(compiler)
    return list(compiler.compiler_so)


def require_c_compiler() -> None:
    """Stop the build with one line when its C compiler cannot be found, before cffi runs it."""
    command = _compiler_command()
    if command == ["msvc"] or (command and shutil.which(command[0])):
        return
    wanted = f"{command[0]!r} was not found" if command else "none was found"
    sys.stderr.write(f"quadsmc: error: building quadsmc needs a C compiler, and {wanted}; "
                     f"{COMPILER_HELP}\n")
    raise SystemExit(1)


require_c_compiler()

from cffi import FFI  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
NATIVE = os.path.join(ROOT, "native")
INCLUDE = os.path.join(NATIVE, "include")
HEADERS = ["quadsmc_wind.h", "quadsmc_reference.h", "quadsmc_flight.h", "quadsmc_controller.h",
           "quadsmc_rigid_body.h", "quadsmc.h"]  # dependency order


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
    # -fno-semantic-interposition: a call inside the extension may be inlined (nothing outside
    # replaces its functions), as the wind's random numbers are
    extra_compile_args=["-std=c99", "-O3", "-fno-math-errno", "-ffp-contract=off",
                        "-fno-semantic-interposition", "-pthread"],
    extra_link_args=["-pthread"],
    libraries=["m"],
)

if __name__ == "__main__":
    ffibuilder.compile(verbose=True)
