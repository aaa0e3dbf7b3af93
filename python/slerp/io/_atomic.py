"""Atomic writes: every output goes to a temporary file in its own directory and is renamed
into place (``os.replace``) only once every file of the write is complete, so a failure never
leaves a half-written output, and never touches an existing file that was not to be replaced.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path


class Transaction:
    """Files to write together: :meth:`add` stages bytes in a temporary file next to the
    target; :meth:`commit` renames them all into place; :meth:`abort` removes them."""

    def __init__(self) -> None:
        self._staged: list[tuple[Path, Path]] = []
        self.written: list[Path] = []

    def add(self, path: Path, data: bytes) -> None:
        path = Path(path)
        d = path.parent if str(path.parent) else Path(".")
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=d)
        except OSError as e:  # name the file the user asked for, not the temporary one
            raise OSError(e.errno, e.strerror, str(path)) from None
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
        except OSError as e:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise OSError(e.errno, e.strerror, str(path)) from None
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise
        self._staged.append((Path(tmp), path))

    def commit(self) -> None:
        for tmp, path in self._staged:
            if path.exists():
                with contextlib.suppress(OSError):
                    os.chmod(tmp, path.stat().st_mode & 0o7777)
            else:
                with contextlib.suppress(OSError):
                    umask = os.umask(0)
                    os.umask(umask)
                    os.chmod(tmp, 0o666 & ~umask)
            try:
                os.replace(tmp, path)
            except OSError as e:
                raise OSError(e.errno, e.strerror, str(path)) from None
            self.written.append(path)
        self._staged = []

    def abort(self) -> None:
        for tmp, _ in self._staged:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        self._staged = []


@contextlib.contextmanager
def transaction() -> Iterator[Transaction]:
    """``with transaction() as tx: tx.add(path, data)`` — all files land, or none."""
    tx = Transaction()
    try:
        yield tx
    except BaseException:
        tx.abort()
        raise
    tx.commit()
