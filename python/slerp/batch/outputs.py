"""Every file a run writes, planned before any is written: :class:`OutputPlan` checks what each
input's work would write (its writes captured by :func:`slerp.io.paths.capture`) against the
inputs, the files they refer to and every other output of the run, and refuses a collision
(:class:`Collision`) before anything is written."""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from slerp.errors import InvalidArgumentError
from slerp.io import read
from slerp.io.paths import as_path, input_files, resolve, too_long

__all__ = ["Collision", "OutputPlan"]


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
            why = self._input_clash(key, p, src) or too_long(p)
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
            why = self._input_clash(key, p, src) or too_long(p)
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
