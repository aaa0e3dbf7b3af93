"""Many files at once: the readable files of folders (:func:`expand`), and :func:`read_many`,
which reads them in parallel processes and yields each document (or its error) as it is done.

>>> import os, pathlib, tempfile, slerp.io
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> (d / "legs").mkdir()
>>> row = "time,x,y,z,w" + chr(10) + "0,0,0,0,1" + chr(10)
>>> _ = (d / "hip.csv").write_text(row)
>>> _ = (d / "legs" / "knee.csv").write_text(row)
>>> _ = (d / "legs" / "bad.csv").write_text("time,x" + chr(10))
>>> _ = (d / "notes.txt").write_text("not an animation")
>>> [p.relative_to(d).as_posix() for p in slerp.io.expand([d])]
['hip.csv', 'legs/bad.csv', 'legs/knee.csv']
>>> for path, doc in slerp.io.read_many([d], jobs=1):
...     print(path.name, doc.names if isinstance(doc, slerp.io.Document) else type(doc).__name__)
hip.csv ['hip']
bad.csv FormatError
knee.csv ['knee']
>>> import shutil; shutil.rmtree(d)
"""

from __future__ import annotations

import concurrent.futures as cf
import fnmatch
import multiprocessing
import os
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

from slerp.errors import InvalidArgumentError, SlerpError
from slerp.io import formats
from slerp.io._dispatch import read
from slerp.io._model import Document, as_path

__all__ = ["READABLE", "default_jobs", "expand", "read_many"]


def readable() -> tuple[str, ...]:
    """The file names a folder is searched for by default (``READABLE``): one pattern per
    extension of the format table (:func:`slerp.io.formats.readable_extensions`: ``*.gltf``,
    ``*.glb``, ``*.bvh``, ``*.csv``, ``*.json``, ``*.npz`` and those of formats registered
    since; a ``.bin`` or a texture is part of a ``.gltf``, not a file of its own)."""
    return tuple(f"*{e}" for e in formats.readable_extensions())


def __getattr__(name: str) -> Any:
    if name == "READABLE":  # a view of the format table, as it is when read
        return readable()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


if TYPE_CHECKING:
    READABLE: tuple[str, ...]


def default_jobs() -> int:
    """The processes to use by default: the cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def _real(p: Path) -> Path:
    """``p`` absolute, with symbolic links and ``..`` resolved (as far as they exist)."""
    try:
        return p.resolve()
    except OSError:
        return Path(os.path.abspath(p))


def _matches(name: str, patterns: tuple[str, ...]) -> bool:
    low = name.lower()
    return any(fnmatch.fnmatchcase(low, p.lower()) for p in patterns)


def expand(
    inputs: Iterable[Any],
    glob: str | Iterable[str] | None = None,
    *,
    exclude: Iterable[Any] = (),
) -> list[Path]:
    """The files named by ``inputs``: each file as given, and each folder's files whose name
    matches ``glob`` (default :data:`READABLE`), recursively, sorted by path; every file
    once.

    Parameters
    ----------
    inputs : str, os.PathLike or an iterable of them
        Files and folders. A file is taken whatever its name (``glob`` filters folders only).
    glob : str or iterable of str, optional
        Shell patterns matched against file names, case-insensitively (``"*.bvh"``).
    exclude : iterable of str or os.PathLike
        Folders whose files are left out (an output folder inside an input folder), symbolic
        links resolved on both sides: a file reached through a link into such a folder is
        left out too.

    Raises
    ------
    FileNotFoundError
        An input does not exist.
    InvalidArgumentError
        No input at all.
    """
    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    patterns = readable() if glob is None else ((glob,) if isinstance(glob, str) else tuple(glob))
    skip = [_real(as_path(e)) for e in exclude]
    out: list[Path] = []
    seen: set[Path] = set()
    given = 0

    def add(p: Path) -> None:
        key = Path(os.path.abspath(p))
        if key not in seen and not (skip and any(_real(p).is_relative_to(s) for s in skip)):
            seen.add(key)
            out.append(p)

    for item in inputs:
        given += 1
        p = as_path(item)
        if p.is_dir():
            found = []
            for root, dirs, files in os.walk(p):
                dirs.sort()
                found += [Path(root) / f for f in files if _matches(f, patterns)]
            for f in sorted(found):
                add(f)
        elif p.exists():
            add(p)
        else:
            raise FileNotFoundError(2, "No such file or directory", str(p))
    if not given:
        raise InvalidArgumentError("no input: name files or folders")
    return out


def _read(path: Path, format: str | None) -> Document | SlerpError | OSError:
    try:
        return read(path, format=format)
    except (SlerpError, OSError) as e:
        return e


def read_many(
    paths: Iterable[Any],
    *,
    jobs: int | None = None,
    format: str | None = None,
    glob: str | Iterable[str] | None = None,
) -> Iterator[tuple[Path, Document | SlerpError | OSError]]:
    """Read many files in parallel processes, yielding ``(path, document)`` as each is done —
    or ``(path, error)`` for a file that cannot be read, so that one bad file does not stop
    the others.

    Parameters
    ----------
    paths : iterable of str or os.PathLike
        Files and folders (searched recursively, see :func:`expand`).
    jobs : int, optional
        Processes to read in (default: the cores, :func:`default_jobs`); ``1`` reads here,
        in order, one file at a time.
    format : str, optional
        The format of every file (default: each file's extension).
    glob : str or iterable of str, optional
        The file names looked for in folders (default :data:`READABLE`).

    Yields
    ------
    (Path, Document or error)
        In the order the files finish (the order of ``paths`` when ``jobs=1``). The error is
        what :func:`slerp.io.read` raised: a :class:`~slerp.io.FormatError` (or another
        :class:`~slerp.errors.SlerpError`) or an :class:`OSError`; anything else is a bug and
        is raised. Warnings of the readers (:class:`~slerp.io.FormatWarning`) are in each
        document's ``warnings``; with ``jobs > 1`` they are not issued again here.

    Examples
    --------
    >>> import pathlib, tempfile, slerp.io
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> for name in ("a.csv", "b.csv", "c.csv"):
    ...     _ = (d / name).write_text("time,x,y,z,w" + chr(10) + "0,0,0,0,1" + chr(10))
    >>> sorted((p.name, len(doc.tracks)) for p, doc in slerp.io.read_many([d], jobs=2))
    [('a.csv', 1), ('b.csv', 1), ('c.csv', 1)]
    >>> import shutil; shutil.rmtree(d)
    """
    files = expand(paths, glob)
    n = default_jobs() if jobs is None else int(jobs)
    if n < 1:
        raise InvalidArgumentError(f"jobs must be at least 1, got {jobs!r}")
    if n == 1 or len(files) <= 1:
        for p in files:
            yield p, _read(p, format)
        return
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=min(n, len(files)), mp_context=ctx) as pool:
        futures = {pool.submit(_quiet_read, p, format): p for p in files}
        try:
            for f in cf.as_completed(futures):
                yield futures[f], f.result()
        finally:
            for f in futures:
                f.cancel()


def _quiet_read(path: Path, format: str | None) -> Document | SlerpError | OSError:
    import warnings

    from slerp.io._model import FormatWarning

    with warnings.catch_warnings():  # a worker process runs one file at a time
        warnings.simplefilter("ignore", FormatWarning)
        return _read(path, format)
