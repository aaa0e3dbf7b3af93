"""Atomic writes of one file or of several together (a ``.gltf`` and its ``.bin``).

A :class:`Transaction` first *prepares* every file: a journal ``.slerp-<id>.prepare`` in the
first target's folder lists the plan, then each file's bytes go to a temporary
``.<name>.slerp-<id>.tmp`` next to its target (mode as the target has, or ``0666 & ~umask``
for a new file, like any other file the user writes) and are flushed to disk. Only when all
are complete does the journal become ``.slerp-<id>.journal`` (the commit point); each target
that exists is hard-linked to ``.<name>.slerp-<id>.bak`` and the temporaries are renamed into
place (``os.replace``). Then the backups and the journal are removed.

Any failure before the commit point removes the temporaries and leaves every target as it
was; a failure while renaming puts the old targets back from their backups (and removes new
ones) — all files or none. A process killed in the middle (SIGKILL, power loss) leaves its
journal: the next transaction in that folder, and the next :func:`slerp.io.read` of a file
there, first *recovers* it (:func:`recover`) — a prepared write is removed, a committed one
is completed — so no temporary survives the next run and the targets are all old or all new.
The ``<id>`` holds the writer's process id; a journal of a process still running is left alone.
"""

from __future__ import annotations

import contextlib
import contextvars
import json
import os
import re
import secrets
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any, cast

_PREFIX = ".slerp-"
#: a journal's name: .slerp-<pid>-<8 hex digits>.<state>, or its temporary (-tmp)
_JOURNAL = re.compile(
    r"\.slerp-(?P<id>(?P<pid>[0-9]+)-[0-9a-f]{8})\.(?P<state>prepare|journal|rollback)(?P<tmp>-tmp)?"
)


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


def _fsync_dir(d: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(d, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # exists, owned by someone else
        return True
    return True


def _write_file(path: Path, data: bytes, mode: int) -> None:
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o600)
    try:
        with contextlib.suppress(OSError):
            os.fchmod(fd, mode)
        view = memoryview(data)
        while view:
            n = os.write(fd, view)
            view = view[n:]
        os.fsync(fd)
    finally:
        os.close(fd)


class Transaction:
    """Files to write together: :meth:`add` stages bytes in a temporary file next to the
    target; :meth:`commit` renames them all into place; :meth:`abort` removes them."""

    def __init__(self) -> None:
        self.id = f"{os.getpid()}-{secrets.token_hex(4)}"
        self._staged: list[dict[str, Any]] = []  # target, tmp, bak, existed
        self._journal: Path | None = None
        self.written: list[Path] = []

    def _entry(self, path: Path) -> dict[str, Any]:
        d = path.parent if str(path.parent) else Path(".")
        return {
            "target": str(path.absolute()),
            "tmp": str((d / f".{path.name}{_PREFIX}{self.id}.tmp").absolute()),
            "bak": str((d / f".{path.name}{_PREFIX}{self.id}.bak").absolute()),
            "existed": path.exists(),
        }

    def _write_journal(self, state: str) -> None:
        assert self._journal is not None
        new = self._journal.with_suffix("." + state)
        tmp = self._journal.with_suffix(f".{state}-tmp")
        _write_file(tmp, json.dumps(self._staged).encode("utf-8"), 0o600)
        os.replace(tmp, new)
        if new != self._journal:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self._journal)
        self._journal = new
        _fsync_dir(new.parent)

    def add(self, path: Path, data: bytes) -> None:
        path = Path(path)
        d = path.parent if str(path.parent) else Path(".")
        if self._journal is None:
            recover(d)
            self._journal = (d / f"{_PREFIX}{self.id}.prepare").absolute()
        e = self._entry(path)
        self._staged.append(e)
        try:
            self._write_journal("prepare")
            st = path.stat() if e["existed"] else None
            mode = (st.st_mode & 0o7777) if st is not None else (0o666 & ~_umask())
            _write_file(Path(e["tmp"]), data, mode)
        except OSError as err:  # name the file the user asked for, not the temporary one
            self.abort()
            raise OSError(err.errno, err.strerror, str(path)) from None
        except BaseException:
            self.abort()
            raise

    def commit(self) -> None:
        if not self._staged:
            return
        try:
            for e in self._staged:
                e["existed"] = os.path.lexists(e["target"])
            self._write_journal("journal")  # the commit point
        except BaseException:
            self.abort()
            raise
        done: list[dict[str, Any]] = []
        try:
            for e in self._staged:
                if e["existed"]:
                    _backup(e["target"], e["bak"])
            for e in self._staged:
                try:
                    os.replace(e["tmp"], e["target"])
                except OSError as err:
                    raise OSError(err.errno, err.strerror, e["target"]) from None
                done.append(e)
        except BaseException:
            self._write_journal("rollback")
            _roll_back(self._staged)
            self._finish()
            raise
        for d in {Path(e["target"]).parent for e in self._staged}:
            _fsync_dir(d)
        self.written = [Path(e["target"]) for e in self._staged]
        _clean(self._staged)
        self._finish()

    def _finish(self) -> None:
        if self._journal is not None:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self._journal)
        self._journal = None
        self._staged = []

    def abort(self) -> None:
        for e in self._staged:
            for k in ("tmp", "bak"):
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(e[k])
        self._finish()


def _backup(target: str, bak: str) -> None:
    """``bak``: the old ``target`` — a hard link, or a copy where links are not supported."""
    try:
        os.link(target, bak, follow_symlinks=False)
    except OSError:
        shutil.copy2(target, bak, follow_symlinks=False)


def _clean(entries: list[dict[str, Any]]) -> None:
    for e in entries:
        for k in ("tmp", "bak"):
            with contextlib.suppress(FileNotFoundError):
                os.unlink(e[k])


def _roll_back(entries: list[dict[str, Any]]) -> None:
    """Every target as it was: old ones back from their backups, new ones removed."""
    for e in entries:
        if os.path.lexists(e["tmp"]):  # never renamed
            os.unlink(e["tmp"])
            if e["existed"] and os.path.lexists(e["bak"]):
                os.unlink(e["bak"])
        elif e["existed"]:
            if os.path.lexists(e["bak"]):
                os.replace(e["bak"], e["target"])
        else:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(e["target"])


def _roll_forward(entries: list[dict[str, Any]]) -> None:
    """Finish a committed write: rename what is left, remove the backups."""
    for e in entries:
        if os.path.lexists(e["tmp"]):
            os.replace(e["tmp"], e["target"])
    _clean(entries)


def recover(folder: Path) -> None:
    """Finish or undo the writes whose journal is in ``folder`` and whose process died (see
    the module's text). Their temporaries and backups, which the journal lists (also those
    in other folders), are removed; nothing else is touched."""
    folder = Path(folder) if str(folder) else Path(".")
    try:
        names = os.listdir(folder)
    except OSError:
        return
    # the most advanced state of each dead writer's journal: a rollback was decided after the
    # commit, a commit after the prepare (a kill between writing one and removing the last
    # leaves two)
    rank = {"prepare": 0, "journal": 1, "rollback": 2}
    plans: dict[str, list[str]] = {}
    for name in names:
        m = _JOURNAL.fullmatch(name)
        if m is None or _alive(int(m.group("pid"))):
            continue
        stem, state = m.group("id"), m.group("state")
        if m.group("tmp"):
            with contextlib.suppress(OSError):
                os.unlink(folder / name)  # a journal's own temporary
            continue
        plans.setdefault(stem, []).append(state)
    for stem, states in plans.items():
        state = max(states, key=rank.__getitem__)
        try:
            entries = json.loads((folder / f"{_PREFIX}{stem}.{state}").read_bytes())
            if state == "journal":
                _roll_forward(entries)
            elif state == "rollback":
                _roll_back(entries)
            else:
                _clean(entries)
            for st in states:
                os.unlink(folder / f"{_PREFIX}{stem}.{st}")
        except (OSError, ValueError, KeyError, TypeError):
            continue  # left for a later run (a folder not writable now, a damaged journal)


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
    :func:`transaction` asks it."""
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
    (:class:`slerp.batch.outputs.OutputPlan`) and only then writes them, in one transaction.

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


@contextlib.contextmanager
def transaction() -> Iterator[Transaction]:
    """``with transaction() as tx: tx.add(path, data)`` — all files land, or none."""
    if (rec := capturing()) is not None:  # record the files instead of writing them
        yield cast(Transaction, rec)
        rec.commit()
        return
    tx = Transaction()
    try:
        yield tx
    except BaseException:
        tx.abort()
        raise
    tx.commit()


def write_atomic(path: Path, data: bytes) -> None:
    """One file, atomically, with the mode a plain write would give it."""
    with transaction() as tx:
        tx.add(Path(path), data)


__all__ = ["Transaction", "recover", "transaction", "write_atomic"]
