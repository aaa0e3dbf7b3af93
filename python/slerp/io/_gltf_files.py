"""The files beside a written glTF: its external buffers' names and the input's images copied
next to an output in another folder, under one rule — **a buffer is named after the glTF it
belongs to**, and **no buffer or image replaces a file the write did not plan** (see
:mod:`slerp.io._gltf_write`, "Containers")."""

from __future__ import annotations

import json
import os
import struct
import urllib.parse
import warnings
from pathlib import Path
from typing import Any, TypeGuard

from slerp.io._files import read_regular, uri_problem
from slerp.io._gltf_source import GLB_MAGIC, GltfSource
from slerp.io._model import FormatError, FormatWarning

__all__ = ["buffer_uris", "companions", "resolve", "safe_relative"]

#: a glTF JSON object
Json = dict[str, Any]


def _dicts(x: Any) -> list[Json]:
    return [v for v in x if isinstance(v, dict)] if isinstance(x, list) else []


def safe_relative(uri: Any, base: Path | None = None) -> TypeGuard[str]:
    """Whether ``uri`` may name a file next to the glTF: the reader's rule
    (:func:`slerp.io._files.uri_problem`), so the writer never writes what the reader refuses."""
    return uri_problem(uri, base) is None


def resolve(p: Path) -> Path:
    try:
        return Path(p).resolve()
    except OSError:
        return Path(p).absolute()


def buffer_uris(
    j: Json,
    storage: list[str],
    out: Path,
    container: str,
    protect: set[Path],
    src: GltfSource | None,
) -> list[str | None]:
    """The uri each buffer gets in the output (None: in the GLB BIN chunk). An external
    buffer is named after the output (``<output stem>.bin``, ``<output stem>_<i>.bin`` for
    several), skipping names an input file or another buffer of this write has (``-1``,
    ``-2`` ...); written over its own ``.gltf`` (in place), a buffer keeps its name."""
    res: list[str | None] = []
    taken: set[Path] = set()
    bufs = _dicts(j.get("buffers"))
    in_place = src is not None and resolve(src.path) == resolve(out)
    for i, b in enumerate(bufs):
        st = storage[i] if i < len(storage) else "new"
        if container == "glb" and i == 0:
            res.append(None)
            continue
        if st == "data":
            res.append(b.get("uri"))
            continue
        if st == "fallback":  # a meshopt fallback buffer holds no data
            res.append(None)
            continue
        uri = b.get("uri") if st == "external" else None
        if in_place and uri is not None and safe_relative(uri, out.parent):
            target = resolve(out.parent / urllib.parse.unquote(uri))
            if target not in taken and target != resolve(out):
                taken.add(target)
                res.append(uri)
                continue
        base = out.stem if len(bufs) == 1 else f"{out.stem}_{i}"
        k = 0
        while True:
            name = f"{base}.bin" if k == 0 else f"{base}-{k}.bin"
            target = resolve(out.parent / name)
            if target not in protect and target not in taken:
                break
            k += 1
        taken.add(target)
        res.append(urllib.parse.quote(name))
    return res


def _referenced(gltf: Path) -> set[Path]:
    """The files (resolved) that the glTF now at ``gltf`` refers to — its external buffers
    and images —, or nothing when there is no such file or it is not a glTF."""
    try:
        data = read_regular(gltf, None, "the output")
    except (OSError, FormatError):
        return set()
    if data[:4] == struct.pack("<I", GLB_MAGIC):
        if len(data) < 20:
            return set()
        n = struct.unpack_from("<I", data, 12)[0]
        data = data[20 : 20 + n]
    try:
        j = json.loads(data)
    except (ValueError, RecursionError):
        return set()
    out: set[Path] = set()
    for key in ("buffers", "images"):
        items = j.get(key) if isinstance(j, dict) else None
        for b in _dicts(items):
            uri = b.get("uri")
            if safe_relative(uri, gltf.parent):
                out.add(resolve(gltf.parent / urllib.parse.unquote(uri)))
    return out


def _check_companion(target: Path, data: bytes, out: Path, what: str, owned: set[Path]) -> None:
    """Refuse to write ``target`` (a buffer or image of the glTF written at ``out``) over a
    file the write did not plan: an existing file may be replaced only when the glTF that
    ``out`` replaces refers to it (``owned``), or when it holds these very bytes."""
    t = resolve(target)
    if t in owned or not os.path.lexists(t) or (t.is_dir() and not t.is_symlink()):
        return  # (a folder in the way: the write fails as it renames, and replaces nothing)
    try:
        same = t.is_file() and t.stat().st_size == len(data) and t.read_bytes() == data
    except OSError:
        same = False
    if not same:
        raise FormatError(
            f"{what} would be written to {target}, which exists and is not a file of the "
            f"{out.name} being replaced; move it away or write {out.name} to another folder",
            out,
        )


def companions(
    j: Json,
    buffers: list[bytearray],
    storage: list[str],
    original: list[bytes | None],
    out: Path,
    container: str,
    protect: set[Path],
    src: GltfSource | None,
) -> list[tuple[Path, bytes]]:
    """The files beside the output: its external buffers and, for an output in another
    folder than its input's, the input's external images (under their own uri). None
    replaces a file the write did not plan (:func:`_check_companion`)."""
    files = []
    owned: set[Path] | None = None
    for i, b in enumerate(_dicts(j.get("buffers"))):
        uri = b.get("uri")
        if uri is None or str(uri).startswith("data:"):
            continue
        target = out.parent / urllib.parse.unquote(uri)
        if resolve(target) in protect:  # pragma: no cover - _buffer_uris avoids it
            raise FormatError(f"buffer {i} would overwrite the input {target}")
        owned = _referenced(out) if owned is None else owned
        _check_companion(target, bytes(buffers[i]), out, f"buffers[{i}]", owned)
        files.append((target, bytes(buffers[i])))
    if src is not None and resolve(out.parent) != resolve(src.path.parent):
        for k, im in enumerate(_dicts(j.get("images"))):
            uri = im.get("uri")
            if not safe_relative(uri, src.path.parent) or not safe_relative(uri, out.parent):
                continue
            p = src.path.parent / urllib.parse.unquote(uri)
            try:
                data = read_regular(p, None, f"image {uri!r}")
            except (OSError, FormatError) as e:
                warnings.warn(
                    FormatWarning(f"images[{k}]: cannot copy {uri!r} next to the output: {e}"),
                    stacklevel=4,
                )
                continue
            target = out.parent / urllib.parse.unquote(uri)
            owned = _referenced(out) if owned is None else owned
            _check_companion(target, data, out, f"images[{k}] ({uri})", owned)
            files.append((target, data))
    return files
