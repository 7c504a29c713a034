"""Loading the parameters: TOML text and files (refused before opening anything that is not a regular
file, or too large), ``--set section.key=value`` overrides, and nested dicts."""
from __future__ import annotations

import os
import stat
import tomllib
from pathlib import Path

from .drive import DriveParameters
from .errors import ConfigError, ConfigTypeError
from .tables import build_sections, layered

MAX_CONFIG_BYTES = 10_000_000


def from_dict(data: dict) -> DriveParameters:
    """Build validated parameters from a nested dict ``{section: {key: value}}``."""
    if not isinstance(data, dict):
        raise ConfigError(f"config must be a table of sections, got {type(data).__name__}")
    return DriveParameters(**build_sections(data))


def loads_config(text: str, overrides=(), source="config") -> DriveParameters:
    """Parse TOML ``text`` and apply ``overrides`` (``"section.key=value"`` strings, TOML values)."""
    if not isinstance(text, str):
        raise ConfigTypeError(f"loads_config(text={text!r:.60}): text is a {type(text).__name__}; must be a str "
                              f"of TOML (for a file use load_config)")
    check_overrides(overrides, "loads_config")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: not valid TOML: {exc}{_toml_line(text, exc)}") from None
    layers = {}
    for item in overrides:
        section, key, value = parse_override(item)
        if not isinstance(data.get(section, {}), dict):
            raise ConfigError(f"--set {item!r}: [{section}] is not a table")
        layers.setdefault(section, {})[key] = value
    for section, layer in layers.items():  # --set over the file, as one layer (the speed's rule: tables.layered)
        data[section] = layered(section, data.get(section, {}), layer)
    return from_dict(data)


def _toml_line(text, exc) -> str:
    """The line a TOML error points at ("(at line 3, column 7)"), quoted, and what a repeated key means."""
    import re
    found = re.search(r"at line (\d+)", str(exc))
    lines = text.splitlines()
    if not found or not 1 <= int(found.group(1)) <= len(lines):
        return ""
    line = lines[int(found.group(1)) - 1].strip()
    shown = f": line {found.group(1)} reads {line[:80]!r}"
    if str(exc).startswith("Cannot overwrite a value") or str(exc).startswith("Cannot declare"):
        shown += " (a key or table given twice: give each once)"
    return shown


def check_overrides(overrides, where):
    if isinstance(overrides, (str, bytes)) or not isinstance(overrides, (list, tuple)):
        raise ConfigTypeError(f"{where}: overrides = {overrides!r} ({type(overrides).__name__}): must be a list of "
                              f"\"section.key=value\" strings, e.g. [\"drivetrain.k2=2e7\"]")
    for item in overrides:
        if not isinstance(item, str):
            raise ConfigTypeError(f"{where}: override {item!r} ({type(item).__name__}): each must be a string "
                                  f"\"section.key=value\", e.g. \"drivetrain.k2=2e7\"")


def load_config(path, overrides=()) -> DriveParameters:
    """Load a TOML config file, apply ``--set`` style overrides, validate."""
    if not isinstance(path, (str, os.PathLike)):
        raise ConfigTypeError(f"load_config(path={path!r}): path is a {type(path).__name__}; must be a str or "
                              f"pathlib.Path of a TOML file (for TOML text use loads_config)")
    check_overrides(overrides, "load_config")
    path = Path(path)
    raw = read_input_file(path)
    if raw.startswith(b"\xef\xbb\xbf"):
        raise ConfigError(f"config file {str(path)!r} starts with a UTF-8 byte-order mark (BOM, bytes EF BB BF), "
                          f"which TOML does not allow: save it as UTF-8 without BOM")
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise ConfigError(f"config file {str(path)!r} is UTF-16 (it starts with a byte-order mark): TOML must be "
                          f"UTF-8; save it as UTF-8 without BOM")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ConfigError(f"config file {str(path)!r} is not UTF-8: byte {raw[exc.start:exc.start + 1]!r} at offset "
                          f"{exc.start} (line {line}); TOML must be UTF-8, save it with that encoding") from None
    return loads_config(text, overrides, source=str(path))


def parse_override(item: str):
    """``"section.key=value"`` → (section, key, value); the value is read as TOML, else as a string.
    ``none`` unsets the optional keys track.V / track.s0."""
    if "=" not in item or "." not in item.split("=", 1)[0]:
        raise ConfigError(f"--set {item!r}: expected section.key=value, e.g. drivetrain.k2=2e7")
    lhs, rhs = item.split("=", 1)
    section, key = lhs.strip().split(".", 1)
    rhs = rhs.strip()
    if rhs.lower() == "none":
        return section, key, None
    try:
        value = tomllib.loads(f"v = {rhs}")["v"]
    except tomllib.TOMLDecodeError:
        value = rhs  # a bare word, e.g. --set track.adhesion=wet
    return section, key, value


def read_input_file(path, what="config file") -> bytes:
    """The bytes of an input file, refusing before opening anything that is not a regular file (a FIFO or
    a device would block or never end)."""
    path = Path(path)
    check_input_file(path, what)
    try:
        with open(path, "rb") as fh:
            return fh.read()
    except OSError as exc:
        raise ConfigError(f"{what} {str(path)!r} cannot be read: {exc.strerror}") from None


def check_input_file(path, what="config file") -> None:
    """Refuse, from ``stat`` alone (nothing is opened), an input that is missing, a folder, a FIFO, a device
    or a socket, or a config larger than ``MAX_CONFIG_BYTES``."""
    path = Path(path)
    try:
        st = os.stat(path)
    except OSError as exc:
        raise ConfigError(f"{what} {str(path)!r} cannot be read: {exc.strerror}") from None
    if stat.S_ISDIR(st.st_mode):
        raise ConfigError(f"{what} {str(path)!r} is a folder: give a file")
    if not stat.S_ISREG(st.st_mode):
        kind = ("a FIFO (named pipe)" if stat.S_ISFIFO(st.st_mode) else "a device" if
                stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) else "a socket" if stat.S_ISSOCK(st.st_mode)
                else "not a regular file")
        raise ConfigError(f"{what} {str(path)!r} is {kind}: give a regular file")
    if st.st_size > MAX_CONFIG_BYTES and what == "config file":
        raise ConfigError(f"{what} {str(path)!r} has {st.st_size} bytes: a drive config is a few kB; allowed: "
                          f"at most {MAX_CONFIG_BYTES} bytes")
