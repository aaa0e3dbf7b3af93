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
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from slerp.errors import InvalidArgumentError
from slerp.io._atomic import capture, capturing
from slerp.io._model import Document, as_path, require_document

__all__ = [
    "TEMPORARY_NAME_ROOM",
    "as_path",
    "capture",
    "capturing",
    "check_output",
    "input_files",
    "name_limit",
    "option_name",
    "require_document",
    "too_long",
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
    from slerp.io._gltf_source import GltfSource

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


def option_name(keyword: str) -> str:
    """How a message names the option ``keyword`` now: its flag (``--in-place``) inside
    ``spelled("cli")``, else the keyword (``in_place=``)."""
    return "--" + keyword.replace("_", "-") if _SPELLING.get() == "cli" else keyword + "="


def check_output(out: Any, doc: Document | None = None, *, in_place: bool = False) -> Path:
    """``out`` as a :class:`~pathlib.Path`, after checking that it is not one of the files
    ``doc`` was read from (:func:`input_files`), unless ``in_place``.

    Raises
    ------
    InvalidArgumentError
        ``out`` is an input file and ``in_place`` is false: the message names it.
    """
    if doc is not None:
        require_document(doc, "doc")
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


# --- the names a write may give ---------------------------------------------------------------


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


def too_long(path: Path) -> str | None:
    """Why ``path``'s name is too long for its folder (:func:`name_limit`), or None."""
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
