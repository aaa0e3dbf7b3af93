"""Where a write may go: the files a document came from, and the check that an output does
not overwrite one of them by accident.

A document read from a file depends on that file and, for a ``.gltf``, on its external
buffers. :func:`input_files` lists them; :func:`check_output` refuses an output that is one
of them (after resolving symbolic links and ``..``) unless the caller allows it, which the
command line does only with ``--in-place``. (Which URIs a glTF may refer to is the glTF
modules' own rule.)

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
the input; pass --in-place (in_place=True) to overwrite it
>>> paths.check_output(d / "hip.json", doc).name
'hip.json'
>>> import shutil; shutil.rmtree(d)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from slerp.errors import InvalidArgumentError
from slerp.io._model import Document, as_path

__all__ = ["check_output", "input_files", "output_for", "resolve", "same_file"]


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
            raise InvalidArgumentError(
                f"{out} is {what}; pass --in-place (in_place=True) to overwrite it"
            )
    return p


def output_for(
    source: Any, output: Any = None, doc: Document | None = None, *, in_place: bool = False
) -> Path:
    """Where a command that rewrites ``source`` writes: ``output``, checked with
    :func:`check_output`, or ``source`` itself when no output is given and ``in_place``.

    Raises
    ------
    InvalidArgumentError
        No output and not ``in_place``, or an output that is one of ``doc``'s files.
    """
    if output is None:
        if not in_place:
            raise InvalidArgumentError(
                "no output: give -o OUT (output=...), or --in-place (in_place=True) to "
                "overwrite the input"
            )
        return as_path(source)
    return check_output(output, doc, in_place=in_place)
