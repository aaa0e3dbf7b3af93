"""glTF 2.0 reading: the .gltf (JSON, with external or embedded ``data:`` buffers) and .glb
(binary) containers, accessors, and the rotation channels of every animation.

* Containers: a ``.glb``'s header, JSON chunk and BIN chunk are checked against their
  declared lengths (a truncated file names the byte counts); unknown chunks are kept.
  Buffers are loaded when the file is read: ``data:`` URIs (base64) or files relative to
  the ``.gltf``. A file URI that is absolute, has a ``..`` segment (also percent-encoded), a
  NUL, a scheme, or leads out of the ``.gltf``'s folder through a symbolic link is refused
  before anything is opened (one rule with the writer: :func:`slerp.io._files.uri_problem`);
  a buffer file must be a regular file, and at most ``byteLength`` bytes of it are read.
* Limits (memory bounded by the file): every buffer view and accessor is checked on read
  (types, indices, extents within their buffer); an accessor without a ``bufferView`` holds
  at most :data:`MAX_ZERO_COMPONENTS` components and any accessor at most :data:`MAX_COUNT`
  elements; JSON at most 128 levels deep, without ``NaN`` / ``Infinity``.
* Accessors: FLOAT and the normalised integer types, decoded with the specification's
  formulas (``f = max(c / 127, −1)`` for BYTE, ``c / 255`` for UNSIGNED_BYTE,
  ``max(c / 32767, −1)`` for SHORT, ``c / 65535`` for UNSIGNED_SHORT); ``byteStride``;
  sparse accessors; an accessor without a ``bufferView`` is zeros (as the specification
  says). An accessor whose bytes lie outside its ``bufferView``, or a view outside its
  buffer, is an error naming both.
* Animations: every sampler's input (times) is checked — FLOAT SCALAR, finite,
  non-negative, strictly increasing, within the accessor's ``min`` / ``max`` when they are
  given; every sampler that a ``rotation`` channel uses is checked too — VEC4, FLOAT or a
  normalised integer type, as many keys as times (three per time for ``CUBICSPLINE``, which
  needs at least two), finite, unit within :data:`slerp.io.UNIT_ERROR`. All the problems of one
  sampler are reported together, in one line.
* Track names: the node's name (``"node 3"`` for an unnamed node), prefixed with the
  animation's name (``"Survey/b_Hip_01"``) when the file has more than one animation; repeats
  get ``#2``, ``#3``.
"""

from __future__ import annotations

import base64
import json
import struct
import urllib.parse
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeGuard, cast

import numpy as np

from slerp.errors import SlerpError
from slerp.io import _gltf_meshopt
from slerp.io._files import (
    check_key_budget,
    check_uri,
    load_json,
    quiet_nans,
    read_regular,
    uri_problem,
)
from slerp.io._model import (
    Document,
    FormatError,
    Origin,
    RotationTrack,
    Storage,
    VectorTrack,
    normalise_keys,
    unique_names,
)
from slerp.skeleton import Skeleton

GLB_MAGIC = 0x46546C67
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942

COMPONENTS: dict[int, np.dtype[Any]] = {
    5120: np.dtype("<i1"),
    5121: np.dtype("<u1"),
    5122: np.dtype("<i2"),
    5123: np.dtype("<u2"),
    5125: np.dtype("<u4"),
    5126: np.dtype("<f4"),
}
#: keyed by ``object``: looked up with whatever a file's componentType is
COMPONENT_NAMES: dict[object, str] = {
    5120: "BYTE",
    5121: "UNSIGNED_BYTE",
    5122: "SHORT",
    5123: "UNSIGNED_SHORT",
    5125: "UNSIGNED_INT",
    5126: "FLOAT",
}
#: the top-level arrays of objects of a glTF (checked on read: the writer relies on them)
TOP_ARRAYS = (
    "accessors",
    "animations",
    "buffers",
    "bufferViews",
    "cameras",
    "images",
    "materials",
    "meshes",
    "nodes",
    "samplers",
    "scenes",
    "skins",
    "textures",
)
NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
#: glTF interpolation names → slerp method names
INTERPOLATIONS = {"LINEAR": "slerp", "STEP": "step", "CUBICSPLINE": "cubicspline"}
#: glTF sampler interpolations → :class:`slerp.Channel` interpolations (translation, scale)
VECTOR_INTERPOLATIONS = {"LINEAR": "linear", "STEP": "step", "CUBICSPLINE": "cubicspline"}
#: the vector paths a clip holds
VECTOR_PATHS = ("translation", "scale")
#: normalised integer decode: divisor, and whether the result is clamped at -1 (signed)
NORMALIZED = {
    5120: (127.0, True),
    5121: (255.0, False),
    5122: (32767.0, True),
    5123: (65535.0, False),
}


F32_MAX = float(np.finfo(np.float32).max)
#: Accessor counts above this are refused (2**32 elements is beyond any real animation).
MAX_COUNT = 1 << 32
#: An accessor without a ``bufferView`` (zeros, perhaps with sparse values) may have at most
#: this many components (count × components per element): its size is not bounded by the file.
MAX_ZERO_COMPONENTS = 1 << 24


def _is_int(x: Any) -> TypeGuard[int]:
    return isinstance(x, int) and not isinstance(x, bool)


def _short(x: Any) -> str:
    """``repr(x)``, cut to 60 characters (a 400-digit number, a huge list)."""
    r = repr(x)
    return r if len(r) <= 60 else r[:57] + "..."


def decode_normalized(c: np.ndarray, component_type: int) -> np.ndarray:
    """Floats of normalised integers, with the glTF specification's formulas."""
    div, signed = NORMALIZED[component_type]
    f = np.asarray(c, dtype=np.float64) / div
    return np.maximum(f, -1.0) if signed else f


@dataclass(frozen=True, eq=False)
class GltfChannel(Origin):
    """Where a channel lives in a glTF (``file``: its :class:`GltfSource`): channel
    ``channel`` of ``animations[animation]``, targeting ``nodes[node]``; ``channel`` is None
    for a channel :func:`slerp.io.with_clips` adds to that animation. ``had_minmax``: the
    rotation output accessor had ``min`` / ``max`` (a re-encoded one gets them too)."""

    animation: int
    node: int
    channel: int | None = None
    had_minmax: bool = False


@dataclass
class GltfSource:
    """A parsed glTF file: its JSON, its buffers (loaded on demand), and how they are stored."""

    path: Path
    container: str  # "gltf" or "glb"
    json: dict[str, Any]
    raw: bytes
    glb_bin: bytes | None = None
    glb_extra_chunks: list[tuple[int, bytes]] = field(default_factory=list)
    #: skeleton joint name → node index (set by :func:`read`)
    joint_nodes: dict[str, int] = field(default_factory=dict)
    _buffers: dict[int, bytes] = field(default_factory=dict)
    #: decoded meshopt buffer views (:mod:`slerp.io._gltf_meshopt`)
    _decoded: dict[int, bytes] = field(default_factory=dict)

    def err(self, detail: str, where: str | None = None) -> FormatError:
        return FormatError(detail, self.path, where)

    # --- JSON helpers ----------------------------------------------------------------------

    def items(self, key: str) -> list[Any]:
        v = self.json.get(key, [])
        if not isinstance(v, list):
            raise self.err(f"'{key}' must be an array", key)
        return v

    def item(self, key: str, i: Any, where: str) -> dict[str, Any]:
        lst = self.items(key)
        if not isinstance(i, int) or isinstance(i, bool) or not 0 <= i < len(lst):
            raise self.err(f"{key} {i!r} does not exist (the file has {len(lst)})", where)
        v = lst[i]
        if not isinstance(v, dict):
            raise self.err("must be an object", f"{key}[{i}]")
        return v

    # --- buffers --------------------------------------------------------------------------

    def storage(self, i: int) -> str:
        """``"glb"``, ``"data"``, ``"external"`` or ``"fallback"`` (a meshopt fallback
        buffer without data)."""
        b = self.item("buffers", i, f"buffers[{i}]")
        if _gltf_meshopt.is_fallback(b) and not (i == 0 and self.glb_bin is not None):
            return "fallback"
        uri = b.get("uri")
        if uri is None:
            return "glb"
        return "data" if isinstance(uri, str) and uri.startswith("data:") else "external"

    def check_references(self) -> None:
        """What every writer relies on, checked for the whole file when it is read: each
        buffer's ``byteLength`` and ``uri``, each image's ``uri`` (an unsafe file URI is refused
        here, before anything is opened), and the shape of the top level (arrays of objects)."""
        for key in TOP_ARRAYS:
            for i, v in enumerate(self.items(key)):
                if not isinstance(v, dict):
                    raise self.err("must be an object", f"{key}[{i}]")
        for key in ("extensionsUsed", "extensionsRequired"):
            if not all(isinstance(v, str) for v in self.items(key)):
                raise self.err("must be an array of strings", key)
        sc = self.json.get("scene")
        if sc is not None and not (_is_int(sc) and 0 <= sc < len(self.items("scenes"))):
            raise self.err(f"scene {_short(sc)} does not exist", "scene")
        for i, b in enumerate(self.items("buffers")):
            where = f"buffers[{i}]"
            if not isinstance(b, dict):
                raise self.err("must be an object", where)
            n = b.get("byteLength")
            if not _is_int(n) or n < 0:
                raise self.err(f"byteLength must be a non-negative integer, got {n!r}", where)
            uri = b.get("uri")
            if uri is not None and not (isinstance(uri, str) and uri.startswith("data:")):
                check_uri(uri, self.path.parent, self.path, where)
        for i, im in enumerate(self.items("images")):
            if not isinstance(im, dict):
                raise self.err("must be an object", f"images[{i}]")
            uri = im.get("uri")
            if uri is not None and not (isinstance(uri, str) and uri.startswith("data:")):
                check_uri(uri, self.path.parent, self.path, f"images[{i}]")
            v = im.get("bufferView")
            if v is not None and not (_is_int(v) and 0 <= v < len(self.items("bufferViews"))):
                raise self.err(f"bufferView {_short(v)} does not exist", f"images[{i}]")
        self._check_views_and_accessors()
        _gltf_meshopt.check_required(self)
        for i, sc in enumerate(self.items("scenes")):
            ns = sc.get("nodes", [])
            if not isinstance(ns, list) or not all(_is_int(n) for n in ns):
                raise self.err("nodes must be an array of node indices", f"scenes[{i}].nodes")

    def _check_views_and_accessors(self) -> None:
        """Every buffer view and accessor well-formed (types and indices; the bytes are
        checked when an accessor is read): the writer renumbers and compacts them all."""
        nbuf = len(self.items("buffers"))
        nview = len(self.items("bufferViews"))

        def nonneg(d: dict[str, Any], key: str, where: str, default: Any = 0) -> None:
            v = d.get(key, default)
            if not _is_int(v) or v < 0:
                raise self.err(f"{key} must be a non-negative integer, got {_short(v)}", where)

        def ref(d: dict[str, Any], key: str, n: int, what: str, where: str) -> None:
            v = d.get(key)
            if not _is_int(v) or not 0 <= v < n:
                raise self.err(f"{key} {_short(v)} does not exist (the file has {n} {what})", where)

        for i, v in enumerate(self.items("bufferViews")):
            w = f"bufferViews[{i}]"
            ref(v, "buffer", nbuf, "buffers", w)
            nonneg(v, "byteOffset", w)
            nonneg(v, "byteLength", w, None)
            blen = self.items("buffers")[v["buffer"]].get("byteLength")
            end = v.get("byteOffset", 0) + v["byteLength"]
            if _is_int(blen) and end > blen:
                raise self.err(
                    f"bytes {v.get('byteOffset', 0)}..{end} lie outside buffer {v['buffer']} "
                    f"(byteLength {blen})",
                    w,
                )
            st = v.get("byteStride")
            if st is not None and (not _is_int(st) or not 4 <= st <= 252):
                raise self.err(f"byteStride {_short(st)} must be an integer in 4..252", w)
        for i, a in enumerate(self.items("accessors")):
            w = f"accessors[{i}]"
            ct, typ, count = a.get("componentType"), a.get("type"), a.get("count")
            if not _is_int(ct) or ct not in COMPONENTS:
                raise self.err(f"componentType {_short(ct)} is not a glTF component type", w)
            if not isinstance(typ, str) or typ not in NCOMP:
                raise self.err(f"type {_short(typ)} is not a glTF accessor type", w)
            if not _is_int(count) or count < 1:
                raise self.err(f"count must be a positive integer, got {_short(count)}", w)
            nonneg(a, "byteOffset", w)
            if "bufferView" in a:
                ref(a, "bufferView", nview, "bufferViews", w)
            sp = a.get("sparse")
            if sp is None:
                continue
            sw = w + ".sparse"
            if not isinstance(sp, dict):
                raise self.err("must be an object", sw)
            if not _is_int(sp.get("count")) or sp["count"] < 1:
                raise self.err(
                    f"count must be a positive integer, got {_short(sp.get('count'))}", sw
                )
            for part in ("indices", "values"):
                d = sp.get(part)
                if not isinstance(d, dict):
                    raise self.err("must be an object", f"{sw}.{part}")
                ref(d, "bufferView", nview, "bufferViews", f"{sw}.{part}")
                nonneg(d, "byteOffset", f"{sw}.{part}")

    def buffer(self, i: int) -> bytes:
        if i in self._buffers:
            return self._buffers[i]
        where = f"buffers[{i}]"
        b = self.item("buffers", i, where)
        n = b.get("byteLength")
        if not _is_int(n) or n < 0:
            raise self.err("byteLength must be a non-negative integer", where)
        uri = b.get("uri")
        if uri is None and self.storage(i) == "fallback":
            raise self.err(
                "is a meshopt fallback buffer, which holds no data (only buffer views with the "
                "meshopt extension may use it)",
                where,
            )
        if uri is None:
            if self.container != "glb" or i != 0 or self.glb_bin is None:
                raise self.err("has no uri and there is no GLB BIN chunk to hold it", where)
            data = self.glb_bin
        elif not isinstance(uri, str):
            raise self.err("uri must be a string", where)
        elif uri.startswith("data:"):
            head, sep, payload = uri.partition(",")
            if not sep or not head.endswith(";base64"):
                raise self.err("only base64 data URIs are supported", where)
            try:
                data = base64.b64decode(payload, validate=True)
            except ValueError as e:
                raise self.err(f"data URI is not valid base64 ({e})", where) from None
        else:
            p = check_uri(uri, self.path.parent, self.path, where)
            try:
                data = read_regular(p, n, f"buffer file {uri!r}")
            except FormatError as e:
                raise self.err(e.detail, where) from None
            except OSError as e:
                raise self.err(f"cannot read {uri!r}: {e.strerror or e}", where) from None
        if len(data) > n:
            data = data[:n]  # a GLB's BIN chunk is padded to 4 bytes
        if len(data) < n:
            raise self.err(
                f"holds {len(data)} bytes but byteLength says {n} (truncated?)",
                where + (f" ({uri})" if uri and not uri.startswith("data:") else ""),
            )
        self._buffers[i] = data
        return data

    def external_files(self) -> list[Path]:
        """The files next to the glTF that it refers to (buffers and images with a safe URI)."""
        out = []
        for key in ("buffers", "images"):
            for b in self.items(key):
                uri = b.get("uri") if isinstance(b, dict) else None
                if uri_problem(uri, self.path.parent) is None:  # so uri is a safe str
                    out.append(self.path.parent / urllib.parse.unquote(cast(str, uri)))
        return out

    # --- accessors ------------------------------------------------------------------------

    def _view_bytes(self, v: int, where: str) -> tuple[bytes, int, int, int | None]:
        bv = self.item("bufferViews", v, where)
        vw = f"bufferViews[{v}]"
        buf = bv.get("buffer")
        off = bv.get("byteOffset", 0)
        length = bv.get("byteLength")
        stride = bv.get("byteStride")
        for name, val in (("byteOffset", off), ("byteLength", length)):
            if not _is_int(val) or val < 0:
                raise self.err(f"{name} must be a non-negative integer, got {_short(val)}", vw)
        if _gltf_meshopt.view_extension(bv) is not None:
            if v not in self._decoded:
                self._decoded[v] = _gltf_meshopt.decode_view(self, v, bv)
            dec = self._decoded[v]
            return dec, 0, len(dec), stride
        data = self.buffer(self._index(buf, "buffers", vw + ".buffer"))
        if off + length > len(data):
            raise self.err(
                f"bytes {off}..{off + length} lie outside buffer {buf} ({len(data)} bytes)", vw
            )
        # off and length passed the non-negative integer check above
        return data, cast(int, off), cast(int, length), stride

    def _index(self, i: Any, key: str, where: str) -> int:
        self.item(key, i, where)
        return int(i)

    def accessor_raw(self, i: int, where: str) -> tuple[np.ndarray, dict[str, Any]]:
        """The stored values of accessor ``i``, shape (count, components), stored dtype."""
        aw = f"accessors[{i}]"
        a = self.item("accessors", i, where)
        ct = a.get("componentType")
        typ = a.get("type")
        count = a.get("count")
        if not _is_int(ct) or ct not in COMPONENTS:
            raise self.err(f"componentType {_short(ct)} is not a glTF component type", aw)
        if not isinstance(typ, str) or typ not in NCOMP:
            raise self.err(f"type {_short(typ)} is not a glTF accessor type", aw)
        if not _is_int(count) or count < 1:
            raise self.err(f"count must be a positive integer, got {_short(count)}", aw)
        if count > MAX_COUNT:
            raise self.err(
                f"count {_short(count)} is more than slerp reads ({MAX_COUNT})", aw + ".count"
            )
        dt = COMPONENTS[ct]
        nc = NCOMP[typ]
        csize = dt.itemsize
        elem = nc * csize
        if typ.startswith("MAT") and csize < 4:
            raise self.err("matrices of 1- or 2-byte components are not supported", aw)
        v = a.get("bufferView")
        if v is None:
            if count * nc > MAX_ZERO_COMPONENTS:
                raise self.err(
                    f"count {count} of {typ} without a bufferView is {count * nc} components, "
                    f"more than slerp's limit of {MAX_ZERO_COMPONENTS} for data the file does "
                    f"not hold",
                    aw + ".count",
                )
            out = np.zeros((count, nc), dtype=dt)
        else:
            data, voff, vlen, stride = self._view_bytes(
                self._index(v, "bufferViews", aw + ".bufferView"), aw
            )
            aoff = a.get("byteOffset", 0)
            if not _is_int(aoff) or aoff < 0:
                raise self.err(f"byteOffset must be a non-negative integer, got {_short(aoff)}", aw)
            if (voff + aoff) % csize:
                raise self.err(
                    f"data at byte {voff + aoff} is not aligned to its {csize}-byte components",
                    aw,
                )
            step = elem if stride is None else stride
            if not _is_int(step) or step < elem:
                raise self.err(
                    f"bufferView byteStride {_short(stride)} is not an integer of at least the "
                    f"element size {elem}",
                    aw,
                )
            need = aoff + (count - 1) * step + elem
            if need > vlen:
                raise self.err(
                    f"{count} {typ} elements need bytes {aoff}..{need} of bufferView {v}, "
                    f"which has {vlen} (accessor out of range)",
                    aw,
                )
            out = np.ndarray(
                (count, nc), dtype=dt, buffer=data, offset=voff + aoff, strides=(step, csize)
            ).copy()
        sp = a.get("sparse")
        if sp is not None:
            self._apply_sparse(out, sp, aw, nc, dt)
        return quiet_nans(out), a

    def _apply_sparse(self, out: np.ndarray, sp: Any, aw: str, nc: int, dt: np.dtype) -> None:
        sw = aw + ".sparse"
        if not isinstance(sp, dict):
            raise self.err("must be an object", sw)
        n = sp.get("count")
        if not _is_int(n) or n < 1:
            raise self.err(f"count must be a positive integer, got {_short(n)}", sw)
        if n > out.shape[0]:
            raise self.err(f"count {n} is more than the accessor's count {out.shape[0]}", sw)
        idx, val = sp.get("indices"), sp.get("values")
        if not isinstance(idx, dict) or not isinstance(val, dict):
            raise self.err("needs 'indices' and 'values'", sw)
        ict = idx.get("componentType")
        if not _is_int(ict) or ict not in (5121, 5123, 5125):
            raise self.err(
                f"indices componentType {_short(ict)} must be an unsigned integer type", sw
            )
        ind = self._sparse_part(idx, n, 1, COMPONENTS[ict], sw + ".indices").reshape(-1)
        vals = self._sparse_part(val, n, nc, dt, sw + ".values")
        if (ind >= out.shape[0]).any():
            raise self.err(f"index {int(ind.max())} is beyond count {out.shape[0]}", sw)
        if n > 1 and not (np.diff(ind.astype(np.int64)) > 0).all():
            raise self.err("indices must strictly increase", sw)
        out[ind] = vals

    def _sparse_part(
        self, p: dict[str, Any], n: int, nc: int, dt: np.dtype, where: str
    ) -> np.ndarray:
        v = self._index(p.get("bufferView"), "bufferViews", where + ".bufferView")
        data, voff, vlen, _ = self._view_bytes(v, where)
        off = p.get("byteOffset", 0)
        if not _is_int(off) or off < 0:
            raise self.err(f"byteOffset must be a non-negative integer, got {_short(off)}", where)
        if (voff + off) % dt.itemsize:
            raise self.err(f"data at byte {voff + off} is not aligned to its components", where)
        need = off + n * nc * dt.itemsize
        if need > vlen:
            raise self.err(f"needs bytes {off}..{need} of bufferView {v}, which has {vlen}", where)
        part: np.ndarray = (
            np.frombuffer(data, dtype=dt, count=n * nc, offset=voff + off).reshape(n, nc).copy()
        )
        return part


# --- containers ----------------------------------------------------------------------------


def _parse_json(text: bytes, path: Path, where: str | None = None) -> dict[str, Any]:
    try:
        decoded = text.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise FormatError(
            f"the JSON is not UTF-8 ({e.reason} at byte {e.start})", path, where
        ) from None

    def fail(msg: str, e: json.JSONDecodeError | None) -> FormatError:
        loc = "" if e is None else f" at line {e.lineno} column {e.colno}"
        return FormatError(f"invalid JSON{loc}: {msg}", path, where)

    j = load_json(decoded, fail)
    if not isinstance(j, dict):
        raise FormatError("the top level of a glTF must be a JSON object", path, where)
    asset = j.get("asset")
    if not isinstance(asset, dict) or not str(asset.get("version", "")).startswith("2."):
        version = asset.get("version") if isinstance(asset, dict) else None
        raise FormatError(
            f"not a glTF 2.0 asset (asset.version is {version!r})",
            path,
            "asset",
        )
    return j


def load(path: Path, data: bytes, container: str) -> GltfSource:
    """Parse a .gltf or .glb file's bytes (buffers are loaded when needed)."""
    if container == "gltf":
        src = GltfSource(path, "gltf", _parse_json(data, path), data)
        src.check_references()
        return src
    if len(data) < 12:
        raise FormatError(f"a GLB needs a 12-byte header, the file has {len(data)} bytes", path)
    magic, version, length = struct.unpack_from("<III", data, 0)
    if magic != GLB_MAGIC:
        raise FormatError("not a GLB file (the first 4 bytes are not 'glTF')", path)
    if version != 2:
        raise FormatError(f"GLB version {version}; only version 2 is supported", path)
    if length != len(data):
        raise FormatError(
            f"the GLB header says {length} bytes but the file has {len(data)}"
            + (" (truncated)" if length > len(data) else ""),
            path,
        )
    chunks = []
    pos = 12
    while pos < len(data):
        if pos + 8 > len(data):
            raise FormatError(f"chunk header at byte {pos} is cut off", path)
        clen, ctype = struct.unpack_from("<II", data, pos)
        if pos + 8 + clen > len(data):
            raise FormatError(
                f"chunk at byte {pos} declares {clen} bytes, only {len(data) - pos - 8} follow",
                path,
            )
        chunks.append((ctype, data[pos + 8 : pos + 8 + clen]))
        pos += 8 + clen
    if not chunks or chunks[0][0] != CHUNK_JSON:
        raise FormatError("the first GLB chunk must be JSON", path)
    src = GltfSource(path, "glb", _parse_json(chunks[0][1], path, "JSON chunk"), data)
    rest = chunks[1:]
    if rest and rest[0][0] == CHUNK_BIN:
        src.glb_bin = rest[0][1]
        rest = rest[1:]
    src.glb_extra_chunks = rest
    src.check_references()
    return src


# --- animations ----------------------------------------------------------------------------


def _join(msgs: list[str]) -> str:
    return "; ".join(dict.fromkeys(msgs))


class _Problems:
    def __init__(self) -> None:
        self.items: list[str] = []

    def add(self, s: str) -> None:
        if s not in self.items:
            self.items.append(s)


#: accessor -> (its times or None, the problems found): each input accessor is checked once
_TimeCache = dict[int, tuple["np.ndarray | None", list[str]]]


def _check_times(
    src: GltfSource, acc: int, where: str, probs: _Problems, cache: _TimeCache
) -> np.ndarray | None:
    if acc in cache:
        t, msgs = cache[acc]
        for m in msgs:
            probs.add(m)
        return t
    msgs = []
    t = None
    try:
        raw, a = src.accessor_raw(acc, where + ".input")
    except FormatError as e:
        msgs.append(e.detail if e.where is None else f"{e.where}: {e.detail}")
        raw = None
    if raw is not None:
        name = f"input accessor {acc}"
        if a.get("type") != "SCALAR" or a.get("componentType") != 5126:
            ct = a.get("componentType")
            msgs.append(
                f"{name} must be FLOAT SCALAR (times), is "
                f"{COMPONENT_NAMES.get(ct, ct)} {a.get('type')}"
            )
        else:
            t = raw[:, 0].astype(np.float64)
            fin = np.isfinite(t)
            if not fin.all():
                i = int(np.argmax(~fin))
                msgs.append(f"{name}: time {i} is {t[i]} (not finite)")
            else:
                neg = t < 0
                if neg.any():
                    i = int(np.argmax(neg))
                    msgs.append(f"{name}: time {i} is negative ({t[i]:g})")
                d = np.diff(t)
                if (d <= 0).any():
                    i = int(np.argmax(d <= 0)) + 1
                    msgs.append(
                        f"{name}: times must strictly increase, but time {i} ({t[i]:g}) <= "
                        f"time {i - 1} ({t[i - 1]:g})"
                    )
                for key in ("min", "max"):
                    lim = a.get(key)
                    if isinstance(lim, list) and len(lim) == 1 and isinstance(lim[0], (int, float)):
                        if not abs(lim[0]) <= F32_MAX:
                            msgs.append(f"{name}: {key} {_short(lim[0])} is not a float32 number")
                            continue
                        b = float(np.float32(lim[0]))
                        tol = 1e-6 * max(1.0, abs(b))
                        out = t < b - tol if key == "min" else t > b + tol
                        if out.any():
                            i = int(np.argmax(out))
                            msgs.append(
                                f"{name}: time {i} ({t[i]:g}) is outside its {key} {lim[0]:g}"
                            )
            if msgs:
                t = None
    cache[acc] = (t, msgs)
    for m in msgs:
        probs.add(m)
    return t


def _rotation_keys(
    src: GltfSource, acc: int, n_times: int | None, interp: str, where: str, probs: _Problems
) -> tuple[np.ndarray, dict[str, Any]] | None:
    try:
        raw, a = src.accessor_raw(acc, where + ".output")
    except FormatError as e:
        probs.add(e.detail if e.where is None else f"{e.where}: {e.detail}")
        return None
    name = f"output accessor {acc}"
    ct = a.get("componentType")
    if a.get("type") != "VEC4":
        probs.add(f"{name} must be VEC4 (quaternions) for a rotation, is {a.get('type')}")
        return None
    norm = bool(a.get("normalized", False))
    if ct == 5126:
        if norm:
            probs.add(f"{name}: a FLOAT accessor cannot be normalized")
            return None
        vals = raw.astype(np.float64)
    elif ct in NORMALIZED:
        if not norm:
            probs.add(
                f"{name}: {COMPONENT_NAMES[ct]} rotations must be normalized (normalized: true)"
            )
            return None
        vals = decode_normalized(raw, ct)
    else:
        probs.add(f"{name}: componentType {COMPONENT_NAMES.get(ct, ct)} cannot hold rotations")
        return None
    per = 3 if interp == "CUBICSPLINE" else 1
    if n_times is not None:
        if interp == "CUBICSPLINE" and n_times < 2:
            probs.add(f"CUBICSPLINE needs at least 2 keys, the input has {n_times}")
            return None
        if vals.shape[0] != per * n_times:
            what = "3 × " if per == 3 else ""
            probs.add(
                f"{name} has {vals.shape[0]} elements, {what}the {n_times} times need "
                f"{per * n_times}"
            )
            return None
    return vals, a


def read(src: GltfSource, fmt: str) -> Document:
    """The rotation tracks of every animation of a parsed glTF."""
    for i in range(len(src.items("buffers"))):  # every buffer, as a writer needs them all
        if src.storage(i) != "fallback":  # (a meshopt fallback buffer holds nothing)
            src.buffer(i)
    check_key_budget(src.json, len(src.raw) + sum(map(len, src._buffers.values())), src.path)
    anims = src.items("animations")
    tracks: list[RotationTrack] = []
    names: list[str] = []
    vectors: list[VectorTrack] = []
    vnames: list[str] = []
    anim_names: list[str] = []
    time_cache: _TimeCache = {}
    for ai, anim in enumerate(anims):
        aw = f"animations[{ai}]"
        if not isinstance(anim, dict):
            raise src.err("must be an object", aw)
        samplers = anim.get("samplers", [])
        channels = anim.get("channels", [])
        if not isinstance(samplers, list) or not isinstance(channels, list):
            raise src.err("samplers and channels must be arrays", aw)
        # every sampler's times (problems are reported with the sampler's other problems)
        times: dict[int, np.ndarray | None] = {}
        tprobs: dict[int, _Problems] = {}
        for si, s in enumerate(samplers):
            sw = f"{aw}.samplers[{si}]"
            if not isinstance(s, dict):
                raise src.err("must be an object", sw)
            interp = s.get("interpolation", "LINEAR")
            if not isinstance(interp, str) or interp not in INTERPOLATIONS:
                raise src.err(
                    f"interpolation {_short(interp)} is not LINEAR, STEP or CUBICSPLINE", sw
                )
            probs = _Problems()
            inp = s.get("input")
            try:
                src.item("accessors", inp, sw + ".input")
            except FormatError as e:
                raise src.err(f"input: {e.detail}", sw) from None
            # src.item just checked that inp is the index of an accessor
            times[si] = _check_times(src, cast(int, inp), sw, probs, time_cache)
            tprobs[si] = probs
        aname = anim.get("name")
        if aname is not None and not isinstance(aname, str):
            raise src.err(f"name must be a string, got {_short(aname)}", aw + ".name")
        aname = aname or f"animation {ai}"
        anim_names.append(aname)
        for ci, ch in enumerate(channels):
            cw = f"{aw}.channels[{ci}]"
            if not isinstance(ch, dict) or not isinstance(ch.get("target"), dict):
                raise src.err("must be an object with a target", cw)
            tgt = ch["target"]
            if tgt.get("node") is None or tgt.get("path") not in ("rotation", *VECTOR_PATHS):
                continue  # weights, KHR_animation_pointer: carried untouched
            node = tgt["node"]
            nd = src.item("nodes", node, cw + ".target.node")
            if tgt["path"] in VECTOR_PATHS:
                vectors.append(_vector_track(src, anim, ai, ci, ch, node, times, tprobs, aname))
                vnames.append(vectors[-1].name if len(anims) < 2 else f"{aname}/{vectors[-1].name}")
                continue
            sampler = ch.get("sampler")
            if not isinstance(sampler, int) or not 0 <= sampler < len(samplers):
                raise src.err(
                    f"sampler {sampler!r} does not exist (the animation has {len(samplers)})", cw
                )
            si = sampler
            s = samplers[si]
            sw = f"{aw}.samplers[{si}]"
            interp = s.get("interpolation", "LINEAR")
            probs = _Problems()
            t = times[si]
            n_times = None if t is None else len(t)
            if t is None:  # the count is still known when the values are bad
                n_times = None
                try:
                    c = src.item("accessors", s["input"], sw).get("count")
                    n_times = c if _is_int(c) else None
                except FormatError:
                    pass
            out = s.get("output")
            try:
                src.item("accessors", out, sw + ".output")
            except FormatError as e:
                raise src.err(f"output: {e.detail}", sw) from None
            got = _rotation_keys(src, out, n_times, interp, sw, probs)
            if got is None:
                raise src.err(_join(probs.items + tprobs[si].items), sw)
            vals, oacc = got
            label = nd.get("name")
            if label is not None and not isinstance(label, str):
                raise src.err(f"name must be a string, got {_short(label)}", f"nodes[{node}].name")
            label = label or f"node {node}"
            a_t: np.ndarray | None
            b_t: np.ndarray | None
            if interp == "CUBICSPLINE":
                a_t, v, b_t = vals[0::3], vals[1::3], vals[2::3]
            else:
                a_t = b_t = None
                v = vals

            def bad(
                i: int,
                norm: float | None,
                _sw: str = sw,
                _out: Any = out,
                _per: int = 3 if a_t is not None else 1,
            ) -> FormatError:
                e = _per * i + (1 if _per == 3 else 0)
                what = "not finite" if norm is None else f"not a unit quaternion (norm {norm:.6g})"
                return src.err(
                    f"output accessor {_out}: key {i} (elements {4 * e}..{4 * e + 3}) is {what}",
                    _sw,
                )

            try:
                q, n_off, max_err = normalise_keys(v, bad)
            except FormatError as e:
                raise src.err(_join([e.detail] + tprobs[si].items), sw) from None
            if (
                a_t is not None
                and b_t is not None  # set with a_t
                and not (np.isfinite(a_t).all() and np.isfinite(b_t).all())
            ):
                probs.add(f"output accessor {out}: a tangent is not finite")
            if probs.items or tprobs[si].items or t is None:
                raise src.err(_join(probs.items + tprobs[si].items), sw)
            tr = RotationTrack(
                name=label,
                times=t,
                rotations=q,
                method=INTERPOLATIONS[interp],
                target=label,
                in_tangents=a_t,
                out_tangents=b_t,
                non_unit_keys=n_off,
                max_norm_error=max_err,
                animation=aname,
                storage=Storage(oacc["componentType"], bool(oacc.get("normalized", False))),
                origin=GltfChannel(src, ai, node, ci, "min" in oacc and "max" in oacc),
            )
            tracks.append(tr)
            names.append(f"{aname}/{label}" if len(anims) > 1 else label)
        for si, p in tprobs.items():
            if p.items:
                raise src.err("; ".join(p.items), f"{aw}.samplers[{si}]")
    for tr, n in zip(tracks, unique_names(names)):
        tr.name = n
        tr._remember()
    for vt, n in zip(vectors, unique_names(vnames)):
        vt.name = n
        vt._remember()
    animated: list[RotationTrack | VectorTrack] = [*tracks, *vectors]
    nodes = [cast(GltfChannel, trk.origin).node for trk in animated]
    skeleton, joint_names = gltf_skeleton(src, nodes)
    src.joint_nodes = {name: n for n, name in joint_names.items()}
    for trk, node in zip(animated, nodes):
        trk.joint = joint_names[node]
    return Document(
        tracks=tracks,
        format=fmt,
        path=src.path,
        source=src,
        skeleton=skeleton,
        vectors=vectors,
        animations=anim_names,
    )


def _vector_track(
    src: GltfSource,
    anim: dict[str, Any],
    ai: int,
    ci: int,
    ch: dict[str, Any],
    node: int,
    times: dict[int, np.ndarray | None],
    tprobs: dict[int, _Problems],
    aname: str,
) -> VectorTrack:
    """The translation or scale channel ``ci`` of animation ``ai`` (checked: VEC3, FLOAT or a
    normalised integer type, as many keys as times, three per time for CUBICSPLINE, finite)."""
    aw = f"animations[{ai}]"
    cw = f"{aw}.channels[{ci}]"
    samplers = anim.get("samplers", [])
    si = ch.get("sampler")
    if not _is_int(si) or not 0 <= si < len(samplers):
        raise src.err(f"sampler {si!r} does not exist (the animation has {len(samplers)})", cw)
    s = samplers[si]
    sw = f"{aw}.samplers[{si}]"
    path = ch["target"]["path"]
    interp = s.get("interpolation", "LINEAR")
    t = times[si]
    if t is None:
        raise src.err(_join(tprobs[si].items) or "the input times are unreadable", sw)
    out = s.get("output")
    try:
        raw, a = src.accessor_raw(out, sw + ".output")
    except FormatError as e:
        raise src.err(f"output: {e.detail}", sw) from None
    name = f"output accessor {out}"
    ct = a.get("componentType")
    if a.get("type") != "VEC3":
        raise src.err(f"{name} must be VEC3 for a {path}, is {a.get('type')}", sw)
    if ct == 5126:
        vals = raw.astype(np.float64)
    elif ct in NORMALIZED and a.get("normalized", False):
        vals = decode_normalized(raw, ct)
    else:
        raise src.err(
            f"{name}: {COMPONENT_NAMES.get(ct, ct)} {path}s must be FLOAT or normalized", sw
        )
    per = 3 if interp == "CUBICSPLINE" else 1
    if interp == "CUBICSPLINE" and len(t) < 2:
        raise src.err(f"CUBICSPLINE needs at least 2 keys, the input has {len(t)}", sw)
    if vals.shape[0] != per * len(t):
        what = "3 × " if per == 3 else ""
        raise src.err(
            f"{name} has {vals.shape[0]} elements, {what}the {len(t)} times need {per * len(t)}",
            sw,
        )
    if not np.isfinite(vals).all():
        i = int(np.argmax(~np.isfinite(vals).all(axis=1)))
        raise src.err(f"{name}: element {i} is not finite", sw)
    nd = src.item("nodes", node, cw + ".target.node")
    label = nd.get("name")
    if label is not None and not isinstance(label, str):
        raise src.err(f"name must be a string, got {_short(label)}", f"nodes[{node}].name")
    label = label or f"node {node}"
    a_t = b_t = None
    v = vals
    if per == 3:
        a_t, v, b_t = vals[0::3], vals[1::3], vals[2::3]
    return VectorTrack(
        name=label,
        times=t,
        values=v,
        path=path,
        interpolation=VECTOR_INTERPOLATIONS[interp],
        target=label,
        in_tangents=a_t,
        out_tangents=b_t,
        animation=aname,
        origin=GltfChannel(src, ai, node, ci),
    )


def _node_trs(src: GltfSource, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Node ``i``'s rest translation, rotation (unit, x y z w) and scale; a ``matrix`` is
    decomposed (translation, column norms as scales, the sign of a mirroring on x, the
    rotation of the normalised columns)."""
    nd = src.item("nodes", i, f"nodes[{i}]")
    w = f"nodes[{i}]"

    def vec(key: str, n: int, default: list[float]) -> np.ndarray:
        v = nd.get(key, default)
        if (
            not isinstance(v, list)
            or len(v) != n
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
            or not all(abs(x) <= F32_MAX for x in v)
        ):
            raise src.err(
                f"{key} must be {n} finite float32 numbers, got {_short(v)}", f"{w}.{key}"
            )
        return np.array([float(x) for x in v], dtype=np.float64)

    if "matrix" in nd:
        m = vec("matrix", 16, []).reshape(4, 4).T  # column-major in the file
        t = m[:3, 3].copy()
        a = m[:3, :3]
        s = np.linalg.norm(a, axis=0)
        if (s == 0).any():
            raise src.err("matrix has a zero column (a zero scale)", f"{w}.matrix")
        if np.linalg.det(a) < 0:
            s[0] = -s[0]
        rm = a / s
        from slerp.convert import from_matrix

        try:
            q = np.asarray(from_matrix(rm), dtype=np.float64)
        except SlerpError as e:
            raise src.err(f"matrix is not translation × rotation × scale ({e})", w) from None
        return t, q, s
    t = vec("translation", 3, [0.0, 0.0, 0.0])
    q = vec("rotation", 4, [0.0, 0.0, 0.0, 1.0])
    n = float(np.linalg.norm(q))
    if abs(n - 1.0) > 0.00769:
        raise src.err(f"rotation is not a unit quaternion (norm {n:.6g})", f"{w}.rotation")
    return t, q / n, vec("scale", 3, [1.0, 1.0, 1.0])


def gltf_skeleton(src: GltfSource, animated: list[int]) -> tuple[Skeleton | None, dict[int, str]]:
    """The skeleton of a glTF: the joints of every skin, the animated nodes and their
    descendants (the nodes an animation moves, such as a BVH's End Sites), and all their
    ancestors, ordered parents first (:meth:`slerp.Skeleton.ordered`), with the nodes' rest
    transforms. Joint names are the node names (``"node 3"`` unnamed), made unique with ``#2``;
    the map from node index to joint name is returned with it."""
    nodes = src.items("nodes")
    parent: dict[int, int] = {}
    for i, nd in enumerate(nodes):
        ch = nd.get("children", [])
        if not isinstance(ch, list):
            raise src.err("children must be an array", f"nodes[{i}].children")
        for c in ch:
            if not _is_int(c) or not 0 <= c < len(nodes):
                raise src.err(f"child {_short(c)} does not exist", f"nodes[{i}].children")
            if c in parent:
                raise src.err(
                    f"node {c} is a child of nodes {parent[c]} and {i} (a node has one parent)",
                    f"nodes[{i}].children",
                )
            parent[c] = i
    want: set[int] = set(animated)
    children: dict[int, list[int]] = {}
    for c, p in parent.items():
        children.setdefault(p, []).append(c)
    stack = list(want)
    while stack:  # the nodes an animation moves: the animated nodes' descendants
        for c in children.get(stack.pop(), []):
            if c not in want:
                want.add(c)
                stack.append(c)
    for k, skin in enumerate(src.items("skins")):
        js = skin.get("joints", [])
        if not isinstance(js, list) or not all(_is_int(j) and 0 <= j < len(nodes) for j in js):
            raise src.err("joints must be an array of node indices", f"skins[{k}].joints")
        want.update(js)
    chosen: set[int] = set()
    for n in want:
        seen = 0
        while n not in chosen and seen <= len(nodes):
            chosen.add(n)
            seen += 1
            if n not in parent:
                break
            n = parent[n]
        if seen > len(nodes):
            raise src.err("the node hierarchy has a cycle", f"nodes[{n}]")
    if not chosen:
        return None, {}
    idx = sorted(chosen)
    pos = {n: k for k, n in enumerate(idx)}
    labels = []
    for n in idx:
        lab = nodes[n].get("name")
        if lab is not None and not isinstance(lab, str):
            raise src.err(f"name must be a string, got {_short(lab)}", f"nodes[{n}].name")
        labels.append(lab or f"node {n}")
    labels = unique_names(labels)
    trs = [_node_trs(src, n) for n in idx]
    parents = [pos[parent[n]] if n in parent else -1 for n in idx]
    try:
        sk, _perm = Skeleton.ordered(
            labels,
            np.array(parents, dtype=np.int64),
            np.array([x[0] for x in trs]),
            np.array([x[1] for x in trs]),
            np.array([x[2] for x in trs]),
        )
    except SlerpError as e:
        raise src.err(f"the node hierarchy cannot be a skeleton: {e}", "nodes") from None
    return sk, {n: labels[pos[n]] for n in idx}
