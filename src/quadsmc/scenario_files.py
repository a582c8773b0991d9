"""Scenario files: the presets shipped in quadsmc.scenarios, and the reading of a TOML file into a
dict, refusing with one line whatever is not a readable UTF-8 TOML file that sets a value (binary
data, UTF-16, a directory or device, an oversized or empty file)."""
from __future__ import annotations

import os
import stat
import sys
from importlib import resources
from typing import Any, Dict, List, Mapping

from .schema import ScenarioError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


PRESET_PACKAGE = "quadsmc.scenarios"


def preset_names() -> List[str]:
    """The built-in presets, sorted."""
    files = resources.files(PRESET_PACKAGE).iterdir()
    return sorted(f.name[:-5] for f in files if f.name.endswith(".toml"))


MAX_SCENARIO_BYTES = 1 << 20   # a scenario is a few kB of TOML; anything larger is not one


def _is_scenario_file(name_or_path: str) -> bool:
    """Whether a scenario argument names a file: a path that exists (a directory only when no
    preset has that name, so that an output folder called `paper` does not hide the preset) or
    one that ends in .toml."""
    if name_or_path.endswith(".toml"):
        return True
    if not os.path.lexists(name_or_path):
        return False
    return not (os.path.isdir(name_or_path) and name_or_path in preset_names())


def _file_kind(mode: int) -> str:
    for test, what in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device")):
        if test(mode):
            return what
    return "not a regular file"


def _decode_toml_text(data: bytes, where: str) -> str:
    """The bytes of a scenario file as text: UTF-8 (a leading byte-order mark is dropped), or a
    ScenarioError saying what the bytes are instead."""
    if data.startswith((b"\xff\xfe", b"\xfe\xff")) or _looks_utf16(data):
        raise ScenarioError(f"{where}: is UTF-16 text; TOML must be UTF-8 (save it as UTF-8)")
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    nul = data.find(b"\x00")
    if nul >= 0:
        raise ScenarioError(f"{where}: holds binary data (a NUL byte at offset {nul}), "
                            "not TOML text")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise ScenarioError(f"{where}: is not UTF-8 text (byte 0x{data[exc.start]:02x} on "
                            f"line {line}); TOML must be UTF-8") from None


def _looks_utf16(data: bytes) -> bool:
    """UTF-16 without a byte-order mark: ASCII text with a NUL beside every character."""
    half = len(data) // 2
    return half >= 2 and len(data) % 2 == 0 and any(
        data[k::2].count(0) == half and data[1 - k::2].count(0) == 0 for k in (0, 1))


def parse_toml(text: str, where: str) -> Dict[str, Any]:
    """TOML text to a dict; an empty file, or one that sets no value, is refused: it would
    silently fly the defaults."""
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{where}: {exc}") from None
    if not _has_values(raw):
        raise ScenarioError(f"{where}: {'is empty' if not text.strip() else 'sets no value'}; "
                            'a scenario file sets at least one key (e.g. base = "paper")')
    return raw


def _has_values(raw: Mapping[str, Any]) -> bool:
    return any(not isinstance(v, dict) or _has_values(v) for v in raw.values())


def _read_file(path: str) -> str:
    """A scenario file's text. Everything that is not a readable UTF-8 file of at most
    MAX_SCENARIO_BYTES is a ScenarioError naming the file and what it is instead; nothing that
    could block (a FIFO, a device) is opened."""
    where = f"scenario file {path!r}"
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise ScenarioError(f"{where} does not exist") from None
    except OSError as exc:
        raise ScenarioError(f"{where}: cannot be read: {exc.strerror or exc}") from None
    if not stat.S_ISREG(info.st_mode):
        raise ScenarioError(f"{where}: is {_file_kind(info.st_mode)}, not a TOML file")
    if info.st_size > MAX_SCENARIO_BYTES:
        raise ScenarioError(f"{where}: is {info.st_size} bytes; a scenario file is at most "
                            f"{MAX_SCENARIO_BYTES} bytes of TOML text")
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_SCENARIO_BYTES + 1)
    except OSError as exc:
        raise ScenarioError(f"{where}: cannot be read: {exc.strerror or exc}") from None
    if len(data) > MAX_SCENARIO_BYTES:  # grew, or a file whose size stat does not tell
        raise ScenarioError(f"{where}: is over {MAX_SCENARIO_BYTES} bytes; a scenario file is "
                            f"at most {MAX_SCENARIO_BYTES} bytes of TOML text")
    return _decode_toml_text(data, where)


def read_toml(name_or_path: str) -> Dict[str, Any]:
    if _is_scenario_file(name_or_path):
        return parse_toml(_read_file(name_or_path), f"scenario file {name_or_path!r}")
    if name_or_path in preset_names():
        text = resources.files(PRESET_PACKAGE).joinpath(name_or_path + ".toml").read_text("utf-8")
        return tomllib.loads(text)
    raise ScenarioError(f"scenario {name_or_path!r} is neither a file nor a preset; presets: "
                        + ", ".join(preset_names()))
