"""What every reader shares to stay inside its input and within memory bounded by the file.

* :func:`read_regular` reads a path only if it is a regular file (a FIFO, a device such as
  ``/dev/zero``, a directory: a :class:`FormatError`, found without blocking), and at most
  ``limit`` bytes of it.
* :func:`uri_problem` is the one rule for a glTF's relative URIs, used by the reader (before
  anything is opened) and by the writer (which keeps only URIs that pass): no scheme, not
  absolute, no ``..`` segment (also percent-encoded), no NUL, not empty, and — with a base
  folder — no symlink on the way that leads outside that folder.
* :func:`load_json` parses JSON strictly (``NaN``, ``Infinity`` are not JSON) and refuses
  nesting deeper than :data:`MAX_JSON_DEPTH`, so that no reader or writer recurses past
  Python's limit.
* :func:`parse_float` / :func:`parse_int` accept the ASCII number syntax only (no ``1_000``,
  no Arabic-Indic or other Unicode digits, which Python's ``float`` would take).
* :func:`check_key_budget` bounds what a glTF's animation channels unpack to by the bytes the
  file holds: a channel costs a few dozen bytes of JSON yet may reuse an accessor of any size
  (legal, and common for key times), so that thousands of channels over one large accessor
  would unpack to gigabytes — memory quadratic in the file's size.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import stat
import urllib.parse
from collections.abc import Callable
from pathlib import Path, PurePosixPath, PureWindowsPath
from typing import Any, TypeGuard

import numpy as np

from slerp.io._model import FormatError

#: JSON deeper than this (objects and arrays inside each other) is refused; glTF files nest
#: about 6 levels, slerp's JSON layout 4.
MAX_JSON_DEPTH = 128

_FLOAT = re.compile(
    r"[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf|infinity|nan)",
    re.IGNORECASE | re.ASCII,
)
_INT = re.compile(r"[+-]?[0-9]+", re.ASCII)


def parse_float(s: str) -> float:
    """``float(s)`` for ASCII decimal syntax only; ``ValueError`` otherwise."""
    if len(s) > 1000 or not _FLOAT.fullmatch(s):
        raise ValueError(s)
    return float(s)


def parse_int(s: str) -> int:
    """``int(s)`` for ASCII digits only (at most 18 of them); ``ValueError`` otherwise."""
    if len(s) > 19 or not _INT.fullmatch(s):
        raise ValueError(s)
    return int(s)


def read_regular(path: Path, limit: int | None = None, what: str = "the input") -> bytes:
    """The bytes of ``path`` (at most ``limit``), which must be a regular file.

    Opened without following a FIFO's open handshake (``O_NONBLOCK``), then checked with
    ``fstat``: nothing but a regular file is read.
    """
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    fd = os.open(path, flags)
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = (
                "a directory"
                if stat.S_ISDIR(st.st_mode)
                else "a FIFO"
                if stat.S_ISFIFO(st.st_mode)
                else "a device"
                if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode)
                else "a socket"
                if stat.S_ISSOCK(st.st_mode)
                else "not a regular file"
            )
            raise FormatError(f"{what} is {kind}, not a regular file", path)
        with contextlib.suppress(AttributeError, OSError):
            os.set_blocking(fd, True)
        n = st.st_size if limit is None else min(limit, st.st_size)
        chunks, got = [], 0
        while got < n:
            b = os.read(fd, min(n - got, 1 << 24))
            if not b:
                break
            chunks.append(b)
            got += len(b)
        return b"".join(chunks)
    finally:
        os.close(fd)


def uri_problem(uri: Any, base: Path | None = None) -> str | None:
    """Why a glTF URI may not be used as a file next to its glTF (``None``: it may).

    ``base`` is the glTF's folder: given, a path whose symlinks lead outside it is refused
    too (found with ``lstat`` / ``readlink``; the target is never opened).
    """
    if not isinstance(uri, str):
        return f"must be a string, got {type(uri).__name__}"
    if "\0" in uri:
        return "contains a NUL character"
    if uri.startswith("data:"):
        return "is a data: URI, not a file"
    if re.match(r"^[A-Za-z]:", uri):
        return "is an absolute path (a drive letter)"
    if re.match(r"^[A-Za-z][A-Za-z0-9+.-]*:", uri) or uri.startswith("//"):
        return "has a scheme or authority; only relative paths are read"
    try:
        dec = urllib.parse.unquote(uri, errors="strict")
    except UnicodeDecodeError:
        return "percent-encodes bytes that are not UTF-8"
    if "\0" in dec:
        return "contains a NUL character (percent-encoded)"
    if dec in ("", "."):
        return "is empty"
    for form, text in (("", uri), (" (percent-encoded)", dec)):
        if PurePosixPath(text).is_absolute() or PureWindowsPath(text).is_absolute():
            return f"is an absolute path{form}"
        if re.match(r"^[A-Za-z]:", text) or text.startswith("\\"):
            return f"is an absolute path{form}"
        if ".." in re.split(r"[/\\]", text):
            return f"has a '..' segment{form}"
    if base is not None:
        root = os.path.realpath(base)
        target = os.path.realpath(os.path.join(base, dec))
        if os.path.commonpath([root, target]) != root:
            return "leads outside the glTF's folder through a symbolic link"
    return None


def check_uri(uri: Any, base: Path, path: Path, where: str) -> Path:
    """The file a URI names, or a :class:`FormatError` naming the URI and why not."""
    why = uri_problem(uri, base)
    if why is not None:
        shown = repr(uri if not isinstance(uri, str) or len(uri) <= 200 else uri[:200] + "...")
        raise FormatError(f"uri {shown} {why}; refused", path, where)
    return base / urllib.parse.unquote(uri)


def quiet_nans(a: np.ndarray) -> np.ndarray:
    """``a`` (float32 or float64, changed in place) with its signalling NaNs made quiet: a
    file may hold any bit pattern, and converting a signalling NaN raises numpy's "invalid
    value" (a warning, or an error under ``np.errstate``) where a quiet one is just NaN, which
    the readers then refuse by name."""
    if a.dtype.kind != "f" or a.dtype.itemsize not in (4, 8):
        return a
    bits = a.view(np.uint32 if a.dtype.itemsize == 4 else np.uint64)
    exp, frac, quiet = (
        (0x7F800000, 0x007FFFFF, 0x00400000)
        if a.dtype.itemsize == 4
        else (0x7FF0000000000000, 0x000FFFFFFFFFFFFF, 0x0008000000000000)
    )
    snan = ((bits & exp) == exp) & ((bits & frac) != 0) & ((bits & quiet) == 0)
    if snan.any():
        bits[snan] |= bits.dtype.type(quiet)
    return a


def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a JSON number")


def _depth(x: Any) -> int:
    """The nesting depth of parsed JSON, without recursion."""
    best, stack = 0, [(x, 1)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, dict):
            v = list(v.values())
        if isinstance(v, list):
            best = max(best, d)
            if d > MAX_JSON_DEPTH:
                return d
            stack.extend((c, d + 1) for c in v if isinstance(c, (list, dict)))
    return best


def load_json(text: str, fail: Callable[[str, json.JSONDecodeError | None], FormatError]) -> Any:
    """Strict JSON. ``fail(message, decode_error)`` makes the caller's :class:`FormatError`
    for a syntax error (``decode_error`` has the line and column), a non-JSON constant
    (``NaN``, ``Infinity``) or nesting deeper than :data:`MAX_JSON_DEPTH` (``None``)."""
    deep = f"JSON nested deeper than {MAX_JSON_DEPTH} levels"
    try:
        j = json.loads(text, parse_constant=_reject_constant)
    except RecursionError:
        raise fail(deep, None) from None
    except json.JSONDecodeError as e:
        raise fail(e.msg, e) from None
    except ValueError as e:  # a constant, or an integer of more digits than Python converts
        raise fail(str(e), None) from None
    if _depth(j) > MAX_JSON_DEPTH:
        raise fail(deep, None)
    return j


#: The key data a glTF's channels may unpack to: this many times the bytes the file (and its
#: buffers) holds, plus :data:`KEY_SLACK`.
KEY_RATIO = 16
KEY_SLACK = 1 << 26


def _is_index(i: Any, n: int) -> TypeGuard[int]:
    return not isinstance(i, bool) and isinstance(i, int) and 0 <= i < n


def check_key_budget(gltf: Any, held: int, path: Path) -> None:
    """Refuse a glTF whose animation channels, each counted with its sampler's input and
    output accessors (``count`` × element size, as stored), unpack to more than
    ``KEY_RATIO × held + KEY_SLACK`` bytes. Malformed parts are skipped: the reader names
    them."""
    elem = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
    ncomp = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
    if not isinstance(gltf, dict):
        return
    accessors, views = gltf.get("accessors"), gltf.get("bufferViews")
    anims = gltf.get("animations")
    if not isinstance(accessors, list) or not isinstance(anims, list):
        return
    if not isinstance(views, list):
        views = []

    def size(i: Any) -> int:
        """An accessor's bytes as stored, 0 for one the reader refuses by itself (it names
        the accessor then: too large for its view, or zeros beyond its limit)."""
        a = accessors[i] if _is_index(i, len(accessors)) else None
        if not isinstance(a, dict):
            return 0
        n, typ, ct = a.get("count"), a.get("type"), a.get("componentType")
        if not _is_index(n, 1 << 63) or not isinstance(typ, str) or not _is_index(ct, 1 << 16):
            return 0
        nc = ncomp.get(typ, 0)
        nbytes = n * elem.get(ct, 0) * nc
        v = a.get("bufferView")
        if v is None:
            return nbytes if n * nc <= 1 << 24 else 0  # _gltf_source.MAX_ZERO_COMPONENTS
        view = views[v] if _is_index(v, len(views)) else None
        length = view.get("byteLength") if isinstance(view, dict) else None
        return nbytes if _is_index(length, 1 << 63) and nbytes <= length else 0

    limit = KEY_RATIO * held + KEY_SLACK
    total = 0
    for ai, anim in enumerate(anims):
        if not isinstance(anim, dict):
            continue
        samplers, channels = anim.get("samplers"), anim.get("channels")
        if not isinstance(samplers, list) or not isinstance(channels, list):
            continue
        for ch in channels:
            si = ch.get("sampler") if isinstance(ch, dict) else None
            if not _is_index(si, len(samplers)):
                continue
            s = samplers[si]
            if isinstance(s, dict):
                total += size(s.get("input")) + size(s.get("output"))
        if total > limit:
            raise FormatError(
                f"the animation channels (through animations[{ai}]) reuse accessors for "
                f"{total} bytes of keys, more than {KEY_RATIO} times the {held} bytes the file "
                f"holds; refused",
                path,
                "animations",
            )
