"""Writing result files safely: to a temporary name beside the target, then renamed into place, so an
interrupted command never leaves a half-written file, and never over an existing result unless asked.

A command claims its outputs (``claim``, ``check_folder_free``) before it computes anything, so a
refused run costs nothing; ``written()`` lists what this process has completed, for the message of an
interrupted command.
"""

import json
import os
import shutil
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path

_written: list = []  # complete results written by this process, in order


def counted(n: int, noun: str) -> str:
    """``n`` and ``noun`` for a message, in the plural unless n is 1: "1 controller", "2 controllers"."""
    return f"{n} {noun}{'s' * (n != 1)}"


class OutputExists(Exception):
    """The target exists and overwriting was not allowed, or it cannot be a result file."""


def refuse_link(path) -> Path:
    """``path`` as a Path when it is not a symbolic link; OutputExists when it is, so that no result,
    chunk, lock or state is written through a link planted where quadtrack writes."""
    path = Path(path)
    if path.is_symlink():
        raise OutputExists(f"{path} is a symbolic link; quadtrack does not write through links, remove it")
    return path


def check_free(path, force: bool) -> Path:
    """``path`` as a Path, after checking that it may be written (raises OutputExists): not a folder,
    a device or a FIFO, not a symbolic link, in a folder, and new unless ``force``."""
    path = refuse_link(path)
    if path.is_dir():
        raise OutputExists(f"{path} is a folder; give the name of a file to write")
    if path.exists() and not path.is_file():  # a device or a FIFO: the rename would replace it, even /dev/null
        raise OutputExists(f"{path}: not a regular file; give the name of a file to write (- for standard output)")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise OutputExists(f"{path}: {parent} is not a folder")
            break
    _refuse_existing(path, force)
    return path


def _refuse_existing(path: Path, force: bool) -> None:
    if path.exists() and not force:
        raise OutputExists(f"{path} exists; pass --force to overwrite it")


STDOUT = "-"
"""The output path that means standard output (``--json -``), as Unix tools have it."""


def claim(paths, force: bool) -> list:
    """Check every output path of a command before it starts (raises OutputExists); None and standard
    output (``STDOUT``) are skipped."""
    return [check_free(p, force) for p in paths if p is not None and str(p) != STDOUT]


def written() -> tuple:
    """The results this process has written completely so far."""
    return tuple(_written)


@contextmanager
def atomic_path(path, force: bool = False):
    """Yield a temporary path in the target's folder; on success it is renamed to ``path``."""
    path = check_free(path, force)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes the file private; a result is an ordinary file
    try:
        yield Path(tmp)
        os.replace(tmp, path)
        _written.append(path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text(path, text: str, force: bool = False) -> Path:
    with atomic_path(path, force) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_json(path, data, force: bool = False) -> Path | None:
    """JSON with non-finite numbers refused (they must have been turned into null before), into the file
    ``path`` or, for ``STDOUT``, onto standard output (returns None then)."""
    text = json.dumps(data, indent=2, allow_nan=False) + "\n"
    if str(path) == STDOUT:
        sys.stdout.write(text)
        sys.stdout.flush()
        return None
    return write_text(path, text, force)


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextmanager
def atomic_folder(path, entries, force: bool = False):
    """Write a folder of results: yield an empty staging folder beside ``path``; when the body succeeds,
    what it wrote there is moved into ``path`` (checked first by ``check_folder_free``).

    ``entries`` are the top-level names the body may write. Without ``force``, any of them already in
    ``path`` is refused before the body runs (and checked again before the move). A new ``path`` is the
    staging folder renamed, one atomic step; into an existing folder each entry replaces its namesake
    whole, and files that are not entries are left alone. A failed body leaves nothing behind."""
    path = check_folder_free(path, entries, force)
    parent = path.absolute().parent
    parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{path.absolute().name}.", suffix=".part", dir=parent))
    try:
        yield stage
        written = sorted(p.name for p in stage.iterdir())
        undeclared = set(written) - set(entries)
        if undeclared:
            raise ValueError(f"atomic_folder: {sorted(undeclared)} written but not declared as entries")
        for name in written:
            _refuse_existing(path / name, force)
        os.chmod(stage, 0o777 & ~_umask())  # mkdtemp makes the folder private
        if not path.exists():
            os.replace(stage, path)
            _written.append(path)
            return
        for name in written:
            target = path / name
            if target.is_dir() and not target.is_symlink():
                old = Path(tempfile.mkdtemp(prefix=f".{name}.", suffix=".old", dir=path))
                os.replace(target, old / name)
                os.replace(stage / name, target)
                shutil.rmtree(old)
            else:
                os.replace(stage / name, target)
        _written.append(path)
    finally:
        _written[:] = [p for p in _written if stage not in p.absolute().parents]
        shutil.rmtree(stage, ignore_errors=True)


def check_folder_free(path, entries, force: bool) -> Path:
    """``path`` as a Path, after checking that a result folder with ``entries`` may be written there."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputExists(f"{path} exists and is not a folder")
    for name in entries:
        _refuse_existing(refuse_link(path / name), force)
    return path
