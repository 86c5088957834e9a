"""Reading a configuration file: at most ``MAX_FILE_BYTES`` of UTF-8 TOML, refused in one line
(``ConfigFileError``) when it cannot be read as such."""

import json
import math
import re
import tomllib
from pathlib import Path

from .schema import Config

MAX_FILE_BYTES = 1 << 20
"""Largest configuration file read (1 MiB); anything bigger is not a configuration."""
PATH_KEYS = (("disturbance", "file"),)
"""The keys whose value is a file's path: a relative one is taken from the configuration file's folder."""


class ConfigFileError(Exception):
    """A configuration file that cannot be read as TOML (missing, a folder, unreadable, not UTF-8, ...)."""


def load(path) -> Config:
    """Read and validate a TOML configuration file (ConfigFileError if it cannot be read as TOML)."""
    return Config.model_validate(read(path))


def read(path) -> dict:
    """The tables of a TOML configuration file, not yet validated (ConfigFileError if it cannot be
    read as TOML); commands whose files carry more sections than ``Config`` take theirs out first."""
    path = Path(path)
    try:
        if path.is_dir():
            raise ConfigFileError(f"{path}: is a folder, not a configuration file")
        if path.exists() and not path.is_file():
            raise ConfigFileError(f"{path}: not a regular file")
        with open(path, "rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
        if len(raw) > MAX_FILE_BYTES:
            raise ConfigFileError(f"{path}: too large for a configuration file (more than {MAX_FILE_BYTES} bytes)")
        text = raw.decode("utf-8")
        _shallow(path, text)
        data = tomllib.loads(text)
    except OSError as exc:
        raise ConfigFileError(unreadable(path, exc)) from None
    except UnicodeDecodeError as exc:
        raise ConfigFileError(f"{path}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigFileError(f"{path}: not valid TOML: {exc}") from None
    except RecursionError:
        raise ConfigFileError(f"{path}: not valid TOML: nested too deeply") from None
    for table, key in PATH_KEYS:
        section = data.get(table)
        if isinstance(section, dict) and isinstance(section.get(key), str):
            section[key] = str(path.parent / section[key])  # an absolute path stays as it is
    return data


MAX_DEPTH = 32
"""Deepest nesting of tables, arrays and dotted keys read (the schema's is 5); a deeper file is refused
before it is parsed (tomllib's time and memory grow with the square of a dotted key's depth)."""

_KEY_LINE = re.compile(r"^\s*(\[\[?[^\]]*|[^=\n]*=)", re.MULTILINE)
"""A table header or the key part of a key = value line (what a dotted key nests)."""


def _shallow(path, text: str) -> None:
    """ConfigFileError when a table header or key of ``text`` has more than ``MAX_DEPTH`` parts, or its
    brackets and braces nest deeper than that."""
    deepest = max((m.group(1).count(".") + 1 for m in _KEY_LINE.finditer(text)), default=0)
    depth = level = 0
    for c in text if text.count("[") + text.count("{") > MAX_DEPTH else "":
        if c in "[{":
            level += 1
            depth = max(depth, level)
        elif c in "]}":
            level -= 1
    if max(deepest, depth) > MAX_DEPTH:
        raise ConfigFileError(f"{path}: nested too deeply (more than {MAX_DEPTH} levels of tables, arrays or keys)")


def unreadable(path, exc: OSError) -> str:
    """Why the input file ``path`` cannot be read, in the same words for every command's inputs."""
    if isinstance(exc, FileNotFoundError):
        return f"{path}: no such file"
    if isinstance(exc, IsADirectoryError):
        return f"{path}: is a folder, not a file"
    if isinstance(exc, PermissionError):
        return f"{path}: not readable (permission denied)"
    return f"{path}: cannot be read ({exc.strerror or exc})"


def dumps(data: dict) -> str:
    """TOML text of ``data`` (tables of strings, numbers, booleans and lists of them; None values are
    left out, a field's default), which ``read`` reads back exactly (floats by repr)."""
    lines: list = []
    _table(lines, (), data)
    return "\n".join(lines).lstrip("\n") + "\n"


def _table(lines: list, path: tuple, table: dict) -> None:
    scalars = {k: v for k, v in table.items() if v is not None and not isinstance(v, dict)}
    if scalars or not path:
        if path:
            lines += ["", f"[{'.'.join(path)}]"]
        lines += [f"{k} = {_value(v)}" for k, v in scalars.items()]
    for k, v in table.items():
        if isinstance(v, dict):
            _table(lines, (*path, k), v)


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        return repr(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf")
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {type(v).__name__}")
