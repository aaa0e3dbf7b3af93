"""glTF 2.0 containers and accessors: the .gltf (JSON, with external or embedded ``data:``
buffers) and .glb (binary) containers, buffer views and accessors, as :class:`GltfSource`
(read by :mod:`slerp.io._gltf_read`, written anew by :mod:`slerp.io._gltf_write`).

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

from slerp.io import _gltf_meshopt
from slerp.io._files import (
    check_uri,
    load_json,
    quiet_nans,
    read_regular,
    uri_problem,
)
from slerp.io._model import (
    FormatError,
)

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


def is_int(x: Any) -> TypeGuard[int]:
    return isinstance(x, int) and not isinstance(x, bool)


def brief(x: Any) -> str:
    """``repr(x)``, cut to 60 characters (a 400-digit number, a huge list)."""
    r = repr(x)
    return r if len(r) <= 60 else r[:57] + "..."


def decode_normalized(c: np.ndarray, component_type: int) -> np.ndarray:
    """Floats of normalised integers, with the glTF specification's formulas."""
    div, signed = NORMALIZED[component_type]
    f = np.asarray(c, dtype=np.float64) / div
    return np.maximum(f, -1.0) if signed else f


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
        if sc is not None and not (is_int(sc) and 0 <= sc < len(self.items("scenes"))):
            raise self.err(f"scene {brief(sc)} does not exist", "scene")
        for i, b in enumerate(self.items("buffers")):
            where = f"buffers[{i}]"
            if not isinstance(b, dict):
                raise self.err("must be an object", where)
            n = b.get("byteLength")
            if not is_int(n) or n < 0:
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
            if v is not None and not (is_int(v) and 0 <= v < len(self.items("bufferViews"))):
                raise self.err(f"bufferView {brief(v)} does not exist", f"images[{i}]")
        self._check_views_and_accessors()
        _gltf_meshopt.check_required(self)
        for i, sc in enumerate(self.items("scenes")):
            ns = sc.get("nodes", [])
            if not isinstance(ns, list) or not all(is_int(n) for n in ns):
                raise self.err("nodes must be an array of node indices", f"scenes[{i}].nodes")

    def _check_views_and_accessors(self) -> None:
        """Every buffer view and accessor well-formed (types and indices; the bytes are
        checked when an accessor is read): the writer renumbers and compacts them all."""
        nbuf = len(self.items("buffers"))
        nview = len(self.items("bufferViews"))

        def nonneg(d: dict[str, Any], key: str, where: str, default: Any = 0) -> None:
            v = d.get(key, default)
            if not is_int(v) or v < 0:
                raise self.err(f"{key} must be a non-negative integer, got {brief(v)}", where)

        def ref(d: dict[str, Any], key: str, n: int, what: str, where: str) -> None:
            v = d.get(key)
            if not is_int(v) or not 0 <= v < n:
                raise self.err(f"{key} {brief(v)} does not exist (the file has {n} {what})", where)

        for i, v in enumerate(self.items("bufferViews")):
            w = f"bufferViews[{i}]"
            ref(v, "buffer", nbuf, "buffers", w)
            nonneg(v, "byteOffset", w)
            nonneg(v, "byteLength", w, None)
            blen = self.items("buffers")[v["buffer"]].get("byteLength")
            end = v.get("byteOffset", 0) + v["byteLength"]
            if is_int(blen) and end > blen:
                raise self.err(
                    f"bytes {v.get('byteOffset', 0)}..{end} lie outside buffer {v['buffer']} "
                    f"(byteLength {blen})",
                    w,
                )
            st = v.get("byteStride")
            if st is not None and (not is_int(st) or not 4 <= st <= 252):
                raise self.err(f"byteStride {brief(st)} must be an integer in 4..252", w)
        for i, a in enumerate(self.items("accessors")):
            w = f"accessors[{i}]"
            ct, typ, count = a.get("componentType"), a.get("type"), a.get("count")
            if not is_int(ct) or ct not in COMPONENTS:
                raise self.err(f"componentType {brief(ct)} is not a glTF component type", w)
            if not isinstance(typ, str) or typ not in NCOMP:
                raise self.err(f"type {brief(typ)} is not a glTF accessor type", w)
            if not is_int(count) or count < 1:
                raise self.err(f"count must be a positive integer, got {brief(count)}", w)
            nonneg(a, "byteOffset", w)
            if "bufferView" in a:
                ref(a, "bufferView", nview, "bufferViews", w)
            sp = a.get("sparse")
            if sp is None:
                continue
            sw = w + ".sparse"
            if not isinstance(sp, dict):
                raise self.err("must be an object", sw)
            if not is_int(sp.get("count")) or sp["count"] < 1:
                raise self.err(
                    f"count must be a positive integer, got {brief(sp.get('count'))}", sw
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
        if not is_int(n) or n < 0:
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
            if not is_int(val) or val < 0:
                raise self.err(f"{name} must be a non-negative integer, got {brief(val)}", vw)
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
        if not is_int(ct) or ct not in COMPONENTS:
            raise self.err(f"componentType {brief(ct)} is not a glTF component type", aw)
        if not isinstance(typ, str) or typ not in NCOMP:
            raise self.err(f"type {brief(typ)} is not a glTF accessor type", aw)
        if not is_int(count) or count < 1:
            raise self.err(f"count must be a positive integer, got {brief(count)}", aw)
        if count > MAX_COUNT:
            raise self.err(
                f"count {brief(count)} is more than slerp reads ({MAX_COUNT})", aw + ".count"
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
            if not is_int(aoff) or aoff < 0:
                raise self.err(f"byteOffset must be a non-negative integer, got {brief(aoff)}", aw)
            if (voff + aoff) % csize:
                raise self.err(
                    f"data at byte {voff + aoff} is not aligned to its {csize}-byte components",
                    aw,
                )
            step = elem if stride is None else stride
            if not is_int(step) or step < elem:
                raise self.err(
                    f"bufferView byteStride {brief(stride)} is not an integer of at least the "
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
        if not is_int(n) or n < 1:
            raise self.err(f"count must be a positive integer, got {brief(n)}", sw)
        if n > out.shape[0]:
            raise self.err(f"count {n} is more than the accessor's count {out.shape[0]}", sw)
        idx, val = sp.get("indices"), sp.get("values")
        if not isinstance(idx, dict) or not isinstance(val, dict):
            raise self.err("needs 'indices' and 'values'", sw)
        ict = idx.get("componentType")
        if not is_int(ict) or ict not in (5121, 5123, 5125):
            raise self.err(
                f"indices componentType {brief(ict)} must be an unsigned integer type", sw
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
        if not is_int(off) or off < 0:
            raise self.err(f"byteOffset must be a non-negative integer, got {brief(off)}", where)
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
