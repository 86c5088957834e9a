"""Writing result files safely: to a temporary name beside the target, then renamed into place, so an
interrupted command never leaves a half-written file, and never over an existing result unless asked."""

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path


class OutputExists(Exception):
    """The target exists and overwriting was not allowed."""


def check_free(path, force: bool) -> Path:
    """``path`` as a Path, after checking that it may be written (raises OutputExists)."""
    path = Path(path)
    if path.exists() and not force:
        raise OutputExists(f"{path} exists; pass --force to overwrite it")
    return path


@contextmanager
def atomic_path(path, force: bool = False):
    """Yield a temporary path in the target's folder; on success it is renamed to ``path``."""
    path = check_free(path, force)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text(path, text: str, force: bool = False) -> Path:
    with atomic_path(path, force) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_json(path, data, force: bool = False) -> Path:
    """JSON with non-finite numbers refused (they must have been turned into null before)."""
    return write_text(path, json.dumps(data, indent=2, allow_nan=False) + "\n", force)
