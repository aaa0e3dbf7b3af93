"""Where a write may go: the files a document came from, the check that an output does not
overwrite one of them by accident, and the plan of every file a command writes.

A document read from a file depends on that file and, for a ``.gltf``, on its external
buffers. :func:`input_files` lists them; :func:`check_output` refuses an output that is one
of them (after resolving symbolic links and ``..``) unless the caller allows it, which the
command line does only with ``--in-place``. (Which URIs a glTF may refer to is the glTF
modules' own rule.)

A command plans its writes before making any (:mod:`slerp.batch`): inside :func:`capture`,
every write of :mod:`slerp.io` records its files, as bytes, instead of writing them; an
:class:`OutputPlan` of the run's inputs and planned outputs checks them (never over an input,
never one file for two outputs, never over an existing companion the command did not make,
never a name longer than the folder takes) before they are written in one transaction.

>>> import pathlib, tempfile, slerp, slerp.io
>>> from slerp.io import paths
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> _ = (d / "hip.csv").write_text("time,x,y,z,w" + chr(10) + "0,0,0,0,1" + chr(10))
>>> doc = slerp.io.read(d / "hip.csv")
>>> paths.input_files(doc) == {paths.resolve(d / "hip.csv")}
True
>>> try:
...     paths.check_output(d / "sub" / ".." / "hip.csv", doc)
... except slerp.InvalidArgumentError as e:
...     print(str(e).split(" is ", 1)[1])
the input; pass in_place=True to overwrite it
>>> paths.check_output(d / "hip.json", doc).name
'hip.json'
>>> import shutil; shutil.rmtree(d)
"""

from __future__ import annotations

import contextlib
import contextvars
import os
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

from slerp.errors import InvalidArgumentError
from slerp.io._model import Document, as_path

__all__ = [
    "TEMPORARY_NAME_ROOM",
    "Collision",
    "OutputPlan",
    "capture",
    "capturing",
    "check_output",
    "input_files",
    "name_limit",
    "resolve",
    "same_file",
    "spelled",
]


def resolve(path: Any) -> Path:
    """``path`` made absolute with symbolic links and ``..`` resolved (as far as they exist:
    a path that cannot be resolved is made absolute as it is)."""
    p = as_path(path)
    try:
        return p.resolve()
    except OSError:
        return p.absolute()


def same_file(a: Any, b: Any) -> bool:
    """Whether ``a`` and ``b`` name the same file once resolved."""
    return resolve(a) == resolve(b)


def input_files(doc: Document) -> set[Path]:
    """The files ``doc`` was read from (resolved): the file itself and, for a ``.gltf``, its
    external buffers. Empty for a document made in memory."""
    from slerp.io._gltf_read import GltfSource

    files: set[Path] = set()
    if doc.path is not None:
        files.add(resolve(doc.path))
    src = doc.source
    if isinstance(src, GltfSource):
        files.update(resolve(f) for f in src.external_files())
    return files


#: How messages name options: as Python keywords, or as the command line's flags
#: (:func:`spelled`).
_SPELLING: contextvars.ContextVar[str] = contextvars.ContextVar(
    "slerp_io_spelling", default="python"
)


@contextlib.contextmanager
def spelled(spelling: str) -> Iterator[None]:
    """Inside ``with spelled("cli"):``, the output checks' messages name the command line's
    flags (``--in-place``) instead of Python keywords (``in_place=True``)."""
    token = _SPELLING.set(spelling)
    try:
        yield
    finally:
        _SPELLING.reset(token)


def check_output(out: Any, doc: Document | None = None, *, in_place: bool = False) -> Path:
    """``out`` as a :class:`~pathlib.Path`, after checking that it is not one of the files
    ``doc`` was read from (:func:`input_files`), unless ``in_place``.

    Raises
    ------
    InvalidArgumentError
        ``out`` is an input file and ``in_place`` is false: the message names it.
    """
    p = as_path(out)
    if not in_place and doc is not None:
        inputs = input_files(doc)
        if resolve(p) in inputs:
            what = (
                "the input"
                if doc.path is not None and same_file(p, doc.path)
                else ("a file the input refers to (a buffer)")
            )
            flag = "--in-place" if _SPELLING.get() == "cli" else "in_place=True"
            raise InvalidArgumentError(f"{out} is {what}; pass {flag} to overwrite it")
    return p


# --- what a command will write: captured, then checked before anything is written ----------


class _Recorder:
    """A transaction that records its files instead of writing them (see :func:`capture`):
    they join the capture when it commits, so a write that fails midway records nothing."""

    def __init__(self, into: list[tuple[Path, bytes]]) -> None:
        self._into = into
        self._files: list[tuple[Path, bytes]] = []
        self.written: list[Path] = []

    def add(self, path: Path, data: bytes) -> None:
        p = Path(path)
        self._files.append((p, bytes(data)))
        self.written.append(p)

    def commit(self) -> None:
        self._into.extend(self._files)
        self._files = []


_CAPTURE: contextvars.ContextVar[list[tuple[Path, bytes]] | None] = contextvars.ContextVar(
    "slerp_io_capture", default=None
)


def capturing() -> _Recorder | None:
    """The recorder a write made now must use instead of writing (:func:`capture`), or None.
    :func:`slerp.io.transaction` asks it."""
    into = _CAPTURE.get()
    return None if into is None else _Recorder(into)


@contextlib.contextmanager
def capture() -> Iterator[list[tuple[Path, bytes]]]:
    """Inside ``with capture() as files:``, every write of :mod:`slerp.io` in this thread
    (:func:`slerp.io.write`, :func:`slerp.io.write_positions`, :func:`slerp.io.transaction`)
    records its files, ``(path, bytes)`` in the order they would be written, in ``files``
    instead of writing them; the writers return the paths as if written. Nothing on disk
    changes (but for a companion's folder a writer may create). The batch runner
    (:mod:`slerp.batch`) runs each file's operation so, checks every file it would write
    (:class:`OutputPlan`) and only then writes them, in one transaction.

    >>> import os, tempfile, numpy as np, slerp.io
    >>> t = slerp.io.RotationTrack("hip", [0.0, 1.0], np.array([[0, 0, 0, 1.0]] * 2))
    >>> d = tempfile.mkdtemp()
    >>> with capture() as files:
    ...     written = slerp.io.write(os.path.join(d, "hip.json"), [t])
    >>> [p.name for p in written], [p.name for p, _ in files], os.listdir(d)
    (['hip.json'], ['hip.json'], [])
    >>> os.rmdir(d)
    """
    files: list[tuple[Path, bytes]] = []
    token = _CAPTURE.set(files)
    try:
        yield files
    finally:
        _CAPTURE.reset(token)


#: Bytes left, below the longest name a folder takes, for the temporary file an atomic write
#: makes beside its target (``.<name>.slerp-<id>.tmp``).
TEMPORARY_NAME_ROOM = 40


def name_limit(folder: Any) -> int:
    """The longest file name (bytes) a write may give a file in ``folder``: the file
    system's own limit (``NAME_MAX`` of the nearest existing folder, 255 where it cannot be
    asked) less :data:`TEMPORARY_NAME_ROOM`."""
    d = as_path(folder).absolute()
    while not d.is_dir() and d != d.parent:
        d = d.parent
    try:
        limit = os.pathconf(d, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):  # pragma: no cover - not POSIX
        limit = 255
    return max(1, int(limit) - TEMPORARY_NAME_ROOM)


def _too_long(path: Path) -> str | None:
    n = len(os.fsencode(path.name))
    limit = name_limit(path.parent)
    if n <= limit:
        return None
    shown = path.name if len(path.name) <= 60 else path.name[:40] + "..." + path.name[-12:]
    return (
        f"the file name {shown!r} is {n} bytes long, and {path.parent} takes names of at "
        f"most {limit} bytes (its file system's limit, less room for the temporary file of "
        f"the write)"
    )


class Collision(InvalidArgumentError):
    """A file a command would write is an input, another output of the run, or an existing
    file the command did not make: nothing of that output is written."""


class OutputPlan:
    """Every file a run writes, checked before any of it is written.

    A run names its inputs; :meth:`reserve` plans each input's output (the file the user
    named, or its place in a mirrored output folder) before anything is done; once an
    input's work is done, :meth:`check` checks every file it would write — the output, the
    files per clip beside it (``<stem>_<clip>`` with the output's extension), its companions
    (a ``.gltf``'s buffers and images) and the extra files the user named (``--report``) —
    and :meth:`record` notes them once written. A file is refused (:class:`Collision`, the
    paths named) when it is

    * an input of the run, or a file an input refers to (a ``.gltf``'s buffer) — unless
      ``in_place`` and it is one of its own input's files;
    * planned or written for another input, or named twice for one;
    * an existing companion that is not one of the files the existing output it replaces
      refers to (an unrelated ``x.bin`` beside a new ``x.gltf``): a file the command did not
      make. The output itself, its files per clip and the extra files the user named replace
      what is there, as any write to a name the user gave does;
    * a name longer than the folder takes (:func:`name_limit`).

    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> plan = OutputPlan([d / "a.bvh", d / "b.bvh"])
    >>> plan.reserve(d / "out" / "a.json", d / "a.bvh")
    >>> for owner, files in [("a.bvh", ["out/a.json", "b.bvh"]), ("b.bvh", ["out/a.json"])]:
    ...     try:
    ...         plan.check(d / owner, [d / f for f in files])
    ...     except Collision as e:
    ...         print(str(e).replace(str(d), "d"))
    d/b.bvh would be written over the input d/b.bvh
    d/out/a.json is the output of d/a.bvh too
    >>> import shutil; shutil.rmtree(d)
    """

    def __init__(self, inputs: Iterable[Any] = (), *, in_place: bool = False) -> None:
        self.in_place = in_place
        self._inputs: dict[Path, Path] = {}  # resolved -> the input it is (or belongs to)
        self._own: dict[Path, set[Path]] = {}  # input -> its own files (resolved)
        self._outputs: dict[Path, Path] = {}  # resolved -> the input it is planned for
        self._main: dict[Path, Path] = {}  # input -> its planned output
        self._named: dict[Path, set[Path]] = {}  # input -> the extra files the user named
        for p in inputs:
            self.add_input(p)

    def add_input(self, path: Any, files: Iterable[Any] = ()) -> None:
        """An input of the run and, once it has been read, the files it refers to
        (:func:`input_files`)."""
        src = as_path(path)
        own = self._own.setdefault(src, set())
        for f in [src, *files]:
            key = resolve(f)
            own.add(key)
            self._inputs.setdefault(key, src)

    def _input_clash(self, key: Path, path: Path, owner: Path) -> str | None:
        src = self._inputs.get(key)
        if src is None:
            return None
        if self.in_place and key in self._own.get(owner, set()):
            return None
        if resolve(src) == key:
            return f"{path} would be written over the input {src}"
        return f"{path} would be written over {key}, a file the input {src} refers to"

    def reserve(self, path: Any, owner: Any, named: Iterable[Any] = ()) -> None:
        """Plan ``path`` as the output of the input ``owner`` (and ``named``: the other
        files the user named for it, such as a report), before anything is done.

        Raises
        ------
        Collision
            It is an input, or the output of another input, or too long a name.
        """
        src = as_path(owner)
        out = as_path(path)
        self._main[src] = out
        extra = [as_path(p) for p in named]
        self._named[src] = {resolve(p) for p in extra}
        seen: dict[Path, Path] = {}
        for p in [out, *extra]:
            key = resolve(p)
            if key in seen:
                raise Collision(f"{p} would be written twice for {src}")
            seen[key] = p
            why = self._input_clash(key, p, src) or _too_long(p)
            other = self._outputs.get(key)
            if why is None and other is not None and other != src:
                why = f"{p} is the output of {other} too"
            if why is not None:
                raise Collision(why)
            self._outputs[key] = src

    def _mine(self, path: Path, owner: Path) -> bool:
        """Whether ``path`` is a name the user gave for ``owner``'s output: the output, its
        files per clip (``<stem>_<clip>`` with its extension, beside it), a named extra."""
        key = resolve(path)
        if key in self._named.get(owner, set()):
            return True
        main = self._main.get(owner)
        if main is None:
            return False
        m = resolve(main)
        return key == m or (
            key.parent == m.parent
            and key.suffix.lower() == m.suffix.lower()
            and key.stem.startswith(m.stem + "_")
        )

    def _belongs_to_replaced(self, path: Path, owner: Path) -> bool:
        """Whether the existing ``path`` is one of the files that the existing output it
        replaces refers to (so it is that output's, not a stranger's)."""
        main = self._main.get(owner)
        if main is None or not main.is_file():
            return False
        import warnings

        from slerp.errors import SlerpError
        from slerp.io import read  # the package imports this module

        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                old = read(main)
        except (SlerpError, OSError):
            return False
        return resolve(path) in input_files(old)

    def check(self, owner: Any, files: Sequence[Any]) -> None:
        """Check every file the input ``owner``'s work would write, before any is written.

        Raises
        ------
        Collision
            The first file that may not be written, with the reason and the paths.
        """
        src = as_path(owner)
        seen: set[Path] = set()
        for f in files:
            p = as_path(f)
            key = resolve(p)
            if key in seen:
                raise Collision(f"{p} would be written twice for {src}")
            seen.add(key)
            why = self._input_clash(key, p, src) or _too_long(p)
            other = self._outputs.get(key)
            if why is None and other is not None and other != src:
                why = f"{p} is the output of {other} too"
            if (
                why is None
                and other is None
                and os.path.lexists(key)
                and not self._mine(p, src)
                and not (self.in_place and key in self._own.get(src, set()))
                and not self._belongs_to_replaced(p, src)
            ):
                why = (
                    f"{p} exists, and this command did not make it (it is not a file of the "
                    f"output it replaces); move it or write elsewhere"
                )
            if why is not None:
                raise Collision(why)

    def record(self, owner: Any, files: Iterable[Any]) -> None:
        """``files`` were written for ``owner``: no other input's work may write them."""
        src = as_path(owner)
        for f in files:
            self._outputs.setdefault(resolve(f), src)
