"""A study's folder on disk: ``study.json`` (the manifest), ``chunks/`` (one Parquet file per finished
chunk) and, once every chunk is done, the ``RESULT_FILES``.

The folder is untrusted input when a study is resumed: each chunk carries the study's identity (a
digest of the manifest), its run range and a digest of its rows, and is used only when all three
match and it holds one row per run and controller; anything else is refused by name before any
simulation starts. One process at a time writes a study: ``Folder.lock`` holds an advisory lock
(``fcntl.flock``) on ``.lock`` in the folder for the whole command.
"""

import fcntl
import hashlib
import json
import os
import re
import shutil
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import pyarrow as pa
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq

from ..results.output import OutputExists, atomic_path, check_folder_free, claim, counted, write_json
from .plan import FORMAT, Chunks
from .rows import csv_text, table

DEFAULT_CHUNK_SIZE = 50
"""Runs per chunk (times the number of controllers per compiled batch)."""
RESULT_FILES = ("runs.csv", "runs.parquet", "summary.json", "summary.md")
"""The folder's results; summary.md is the caller's rendering of summary.json (``reports.montecarlo``)."""
LOCK = ".lock"
CHUNK_NAME = re.compile(r"chunk-(\d{6,})\.parquet")
CHUNK_KEY = b"quadtrack-chunk"
"""Key of a chunk's Parquet metadata: the study identity, the run range [start, stop) and the rows' digest."""
BYTES_PER_ROW = 4096
"""Disk a table row (one run of one controller) takes at most: its chunk, runs.parquet and runs.csv
(about 1,500, 1,200 and 800 bytes with the paper's metrics and chunks of 7 runs)."""
ROW_GROUP = 2**14
"""Rows per row group of runs.parquet. A row group is gathered in memory from the chunks (about 10 MB of
columns, 50 MB of process memory), and the writer keeps the metadata of every row group until it
closes (about 90 kB each, twice that while closing; 610 row groups at ``plan.MAX_ROWS`` rows)."""
REDO = "remove it to compute its runs again, or pass --force to start over"


class StudyFolderError(ValueError):
    """A study folder that cannot be used as it is (damaged, foreign, or being written by another process)."""


def _identity(manifest: dict) -> str:
    return hashlib.sha256(json.dumps(manifest, sort_keys=True, allow_nan=False).encode()).hexdigest()


def _digest(rows: list) -> str:
    return hashlib.sha256(csv_text(rows, header=True).encode()).hexdigest()


def check_space(path, rows: int) -> None:
    """Refuse a study whose table cannot be stored.

    Parameters
    ----------
    path : path
        Where the study's folder goes (its nearest existing folder is asked for its free space).
    rows : int
        Rows of the table: runs x controllers (``BYTES_PER_ROW`` each).

    Raises
    ------
    StudyFolderError
        With the size needed and the size free.
    """
    where = next(p for p in (Path(path).absolute(), *Path(path).absolute().parents) if p.exists())
    need, free = rows * BYTES_PER_ROW, shutil.disk_usage(where if where.is_dir() else where.parent).free
    if need > free:
        raise StudyFolderError(
            f"{path}: the study's table needs about {_size(need)} and only {_size(free)} "
            f"are free there; ask for fewer --runs or --controllers"
        )


def _size(n: float) -> str:
    for unit in ("bytes", "KiB", "MiB", "GiB", "TiB"):
        if n < 1024 or unit == "TiB":
            break
        n /= 1024
    return f"{n:.0f} {unit}" if unit == "bytes" else f"{n:.1f} {unit}"


@dataclass
class Folder:
    """A study's folder (see the module docstring); ``open`` it before reading or writing chunks."""

    path: Path
    identity: str = field(default="", init=False)

    @property
    def manifest_path(self) -> Path:
        return self.path / "study.json"

    @property
    def chunk_folder(self) -> Path:
        return self.path / "chunks"

    def chunk_path(self, c: int) -> Path:
        return self.chunk_folder / f"chunk-{c:06d}.parquet"

    @contextmanager
    def lock(self):
        """Hold the folder's lock (created with the folder); a second writer is refused at once."""
        check_folder_free(self.path, (LOCK, self.chunk_folder.name, self.manifest_path.name), force=True)
        self.path.mkdir(parents=True, exist_ok=True)
        # O_NOFOLLOW: a link planted as the lock between the check and here fails instead of being followed
        fd = os.open(self.path / LOCK, os.O_WRONLY | os.O_CREAT | os.O_APPEND | os.O_NOFOLLOW, 0o666)
        with os.fdopen(fd, "a") as f:
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise StudyFolderError(
                    f"{self.path}: another process is writing this study (it holds "
                    f"{self.path / LOCK}); wait for it to end, or stop it first"
                ) from None
            yield

    def open(self, manifest: dict, resume: bool, force: bool) -> dict:
        """Claim the folder for ``manifest`` and return it as stored, with its chunk size (which may be
        None on resumption: the stored one is kept). A folder holding another study, or this one
        without ``resume``, is refused unless ``force``, which clears its chunks."""
        old = None if force else self._stored_manifest()
        if old is not None and resume:
            wanted = json.loads(json.dumps({**manifest, "chunk_size": manifest["chunk_size"] or old["chunk_size"]}))
            if wanted != old:
                diff = sorted(k for k in set(wanted) | set(old) if wanted.get(k) != old.get(k))
                what = " and ".join(filter(None, (", ".join(diff[:-1]), diff[-1])))  # "a, b and c"
                raise OutputExists(
                    f"{self.path} holds a different study (it differs in {what}); resume "
                    f"with the same file and options, or pass --force to start over"
                )
            claim([self.path / name for name in RESULT_FILES], True)
            manifest = old
        elif old is not None:
            raise OutputExists(f"{self.path} holds a study; pass --resume to continue it or --force to start over")
        else:
            claim([self.path / name for name in RESULT_FILES], force or resume)
            for stale in self.chunk_folder.glob("chunk-*.parquet"):
                stale.unlink()
            manifest = json.loads(json.dumps({**manifest, "chunk_size": manifest["chunk_size"] or DEFAULT_CHUNK_SIZE}))
            write_json(self.manifest_path, manifest, force=True)
        for part in self.chunk_folder.glob(".chunk-*.part"):  # left by a killed writer; the lock is ours
            part.unlink()
        self.identity = _identity(manifest)
        return manifest

    def _stored_manifest(self) -> dict | None:
        path = self.manifest_path
        if not path.exists() and not path.is_symlink():
            return None
        problem = None if path.is_file() or path.is_dir() else "not a regular file"  # a FIFO would wait
        try:
            data = json.loads(path.read_bytes()) if problem is None else None
        except IsADirectoryError:
            problem = "a folder"
        except (OSError, ValueError) as exc:  # unreadable, not UTF-8, not JSON
            problem = f"not JSON ({type(exc).__name__})" if isinstance(exc, ValueError) else exc.strerror
        if problem is None:
            if not isinstance(data, dict) or data.get("format") != FORMAT:
                problem = f"not a {FORMAT} manifest"
            elif type(data.get("chunk_size")) is not int or data["chunk_size"] < 1:
                problem = "its chunk_size is not a whole number >= 1"
        if problem is not None:
            raise StudyFolderError(f"{path}: {problem}; this is not a study to resume, pass --force to start over")
        return data

    def done(self, chunks: Chunks, controllers) -> list:
        """The chunks already in the folder, each verified (``read_chunk``), in order."""
        found = []
        if self.chunk_folder.exists() and not self.chunk_folder.is_dir():
            raise StudyFolderError(f"{self.chunk_folder}: not a folder; {REDO}")
        if self.chunk_folder.is_dir():
            for path in self.chunk_folder.iterdir():
                match = CHUNK_NAME.fullmatch(path.name)
                if match is None:
                    continue
                c = int(match.group(1))
                if c >= len(chunks) or path != self.chunk_path(c):
                    of = counted(len(chunks), "chunk")
                    raise StudyFolderError(f"{path}: not a chunk of this study of {of}; {REDO}")
                self.read_chunk(c, chunks[c], controllers)
                found.append(c)
        return sorted(found)

    def write_chunk(self, c: int, runs: range, rows: list) -> None:
        meta = {"study": self.identity, "runs": [runs.start, runs.stop], "digest": _digest(rows)}
        t = table(rows).replace_schema_metadata({CHUNK_KEY: json.dumps(meta)})
        with atomic_path(self.chunk_path(c), force=True) as tmp:
            pq.write_table(t, tmp, write_page_checksum=True)

    def read_chunk(self, c: int, runs: range, controllers) -> list:
        """The rows of chunk c, once it has proved to be chunk c of this study (raises StudyFolderError)."""
        path = self.chunk_path(c)
        if not path.is_file():
            raise StudyFolderError(f"{path}: not a file; {REDO}")
        try:
            t = pq.read_table(path, page_checksum_verification=True)
            meta = json.loads((t.schema.metadata or {}).get(CHUNK_KEY, b"null"))
            rows = t.to_pylist()
        except (OSError, ValueError, pa.ArrowException) as exc:
            raise StudyFolderError(f"{path}: not a readable chunk ({type(exc).__name__}); {REDO}") from None
        if not isinstance(meta, dict) or meta.get("study") != self.identity:
            raise StudyFolderError(f"{path}: belongs to another study (its identity is not this study's); {REDO}")
        if meta.get("runs") != [runs.start, runs.stop]:
            raise StudyFolderError(
                f"{path}: holds the runs {meta.get('runs')} and chunk {c} holds [{runs.start}, {runs.stop}); {REDO}"
            )
        if not rows or meta.get("digest") != _digest(rows):
            raise StudyFolderError(f"{path}: damaged (its rows do not match their digest); {REDO}")
        if [(r.get("run"), r.get("controller")) for r in rows] != [(i, n) for i in runs for n in controllers]:
            raise StudyFolderError(f"{path}: does not hold one row per run and controller; {REDO}")
        return rows

    def merge(self, chunks: Chunks, controllers, csv: bool) -> pq.ParquetFile:
        """Write runs.parquet (and runs.csv when ``csv``, by Arrow's CSV writer: a missing figure as an
        empty field, flags as true/false, floats in the shortest form that reads back exactly) from the
        chunks, each verified again (so the table holds every run once), one chunk's rows and at most
        ``ROW_GROUP`` rows of the table in memory at a time; returns runs.parquet opened."""
        target = self.path / "runs.parquet"
        with (
            atomic_path(target, force=True) as tmp,
            open(tmp, "wb") as sink,
            _csv_sink(self.path / "runs.csv" if csv else None) as csv_file,
        ):
            writer = text = None
            group: list = []
            for c in range(len(chunks)):
                rows = self.read_chunk(c, chunks[c], controllers)
                if writer is None:  # every column typed by the first row, as one table of all the rows would be
                    schema = table(rows[:1]).schema
                    writer = pq.ParquetWriter(sink, schema)
                    if csv_file is not None:
                        text = pa_csv.CSVWriter(
                            csv_file, schema, write_options=pa_csv.WriteOptions(quoting_style="needed")
                        )
                group.append(pa.Table.from_pylist(rows, schema=schema))
                if text is not None:
                    text.write_table(group[-1])
                if sum(t.num_rows for t in group) >= ROW_GROUP or c == len(chunks) - 1:
                    writer.write_table(pa.concat_tables(group), row_group_size=ROW_GROUP)
                    group = []
            for done in (writer, text):
                if done is not None:
                    done.close()
        return pq.ParquetFile(target)

    def write_summary(self, summary: dict) -> None:
        write_json(self.path / "summary.json", summary, force=True)


@contextmanager
def _csv_sink(path):
    """A binary file written atomically at ``path``, or None when ``path`` is None."""
    if path is None:
        yield None
        return
    with atomic_path(path, force=True) as tmp, open(tmp, "wb") as f:
        yield f


def read_rows(path) -> list:
    """The rows of a finished study's table.

    Parameters
    ----------
    path : path
        The study's folder (``run_study``'s ``out``).

    Returns
    -------
    list of dict
        One per run and controller, ordered by run then controller, as ``runs.parquet`` holds them.
    """
    return pq.read_table(Path(path) / "runs.parquet").to_pylist()
