"""glTF 2.0 writing that re-encodes only the rotation channels that changed.

A document read from a glTF is written back from its own JSON and buffers:

* **Nothing changed** (same container, buffers not renamed): the input bytes, as they were.
* **Some tracks changed**: each changed track gets new accessors (its times as FLOAT, its keys
  in the componentType its output accessor had — FLOAT or a normalised integer type, encoded
  with the specification's ``c = round(f · 127)`` etc., rounding halves away from zero; an
  unsigned type that cannot hold negative components, or tangents beyond ±1, fall back to
  FLOAT), and its sampler points at them with the new interpolation (``"slerp"`` → LINEAR,
  ``"step"`` → STEP, ``"cubicspline"`` → CUBICSPLINE with the [in-tangent, value,
  out-tangent] layout; other methods have no glTF form and are refused). Changed tracks with
  equal times share one input accessor; a track whose times did not change keeps its input
  accessor. A sampler shared with another channel is copied, not changed. The new data of a
  buffer is pooled in two new buffer views, one for key times and one for outputs, each
  accessor at a ``byteOffset`` aligned to 4 bytes (a multiple of every component size, as
  the specification requires), instead of one view per accessor.
* Accessors and buffer views that only the rewritten samplers used are dropped and their
  bytes removed from the buffer; their index slots are reused by the new accessors first, so
  the indices of everything else move as little as possible (references are renumbered in
  meshes, skins, animations, images, sparse accessors and the known extensions). When the file
  uses an extension slerp does not know (which might hold indices), nothing is dropped.
* Everything else — meshes, materials, other channels, extensions, extras, unknown fields,
  and the bytes of every accessor that was not rewritten — is kept. A buffer view that loses
  only some of its accessors (Fox packs all its outputs in one) is cut down to the bytes the
  others use, their ``byteOffset`` updated. A track taken out of ``Document.tracks`` keeps
  its channel as it was; a track that was not read from this file gets a new channel (and a
  node named after its target, unless one exists) in a new animation named "slerp".

A document with no glTF source and a skeleton — a BVH, or a clip table (csv-wide, json-clip,
npz) — gets the skeleton's node hierarchy (:func:`slerp.io._rig.hierarchy_nodes`: children,
rest TRS, roots in the scene) and one animation per clip with its rotation, translation and
scale channels (a BVH's lengths converted with ``bvh_unit``; a table's are metres already).

Containers: ``.glb`` keeps buffer 0 in its BIN chunk and unknown chunks after it;
``.gltf`` keeps ``data:`` buffers embedded (re-encoded if they changed) and external buffers
external. **An external buffer is named after the glTF it belongs to**: ``<output
stem>.bin`` (``<output stem>_<i>.bin`` for several; ``-1``, ``-2`` appended where an input
file has the name), so two outputs in one folder never share one; written in place over its
own ``.gltf``, a buffer keeps its name. Converting ``.glb`` → ``.gltf`` puts buffer 0 in
``<output stem>.bin``; ``.gltf`` → ``.glb`` moves buffer 0 into the BIN chunk. External
images are copied next to an output in another directory, under their own uri. **A buffer or
image never replaces a file the write did not plan**: a file already at its path may be
replaced only when the glTF that the output replaces refers to it (its own old buffer), or
when it holds the very bytes to be written; otherwise the write is refused
(:class:`FormatError` naming the file) before anything is written. :func:`write` returns
every file, so a caller plans all of them (:func:`slerp.io.encode`).
"""

from __future__ import annotations

import base64
import copy
import json
import struct
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from slerp.io import _gltf_meshopt, formats
from slerp.io._checks import F32_MAX, check_tracks
from slerp.io._gltf_files import buffer_uris, companions, resolve
from slerp.io._gltf_read import GltfChannel
from slerp.io._gltf_source import CHUNK_BIN, CHUNK_JSON, GLB_MAGIC, NORMALIZED, GltfSource
from slerp.io._model import (
    Document,
    FormatError,
    FormatWarning,
    RotationTrack,
    VectorTrack,
    origin_in,
)
from slerp.io._rig import bvh_translations, hierarchy_nodes
from slerp.io._units import DEFAULT_BVH_UNIT, describe, metres_per_unit

METHOD_TO_GLTF = {"slerp": "LINEAR", "step": "STEP", "cubicspline": "CUBICSPLINE"}
INT_RANGE = {5120: (-128, 127), 5121: (0, 255), 5122: (-32768, 32767), 5123: (0, 65535)}
INT_DTYPE = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2"}


def encode_normalized(f: np.ndarray, component_type: int) -> np.ndarray:
    """Normalised integers of floats with the specification's ``c = round(f · k)`` (halves
    away from zero), clipped to the type's range."""
    div, _ = NORMALIZED[component_type]
    x = np.asarray(f, dtype=np.float64) * div
    c = np.trunc(x + np.copysign(0.5, x))
    lo, hi = INT_RANGE[component_type]
    return np.clip(c, lo, hi).astype(INT_DTYPE[component_type])


# --- references ------------------------------------------------------------------------------


#: a glTF JSON object
Json = dict[str, Any]
#: rewrites one reference (an index, or whatever value a file holds there)
RefFn = Callable[[Any], Any]
#: applies a RefFn to every reference of one kind in a glTF JSON
RefMapper = Callable[[Json, RefFn], None]


def short32(x: Any) -> float | int:
    """The shortest JSON number that reads back as the float32 ``x`` (``2.2666645`` for the
    float32 nearest it, not its 17-digit double; ``0`` for zero): accessor bounds, which
    readers and the glTF-Validator take as float32.

    >>> short32(np.float32(2.2666645)), short32(0.0), np.float32(short32(np.float32(0.1)))
    (2.2666645, 0, np.float32(0.1))
    """
    f = np.float32(x)
    if f == 0:
        return 0
    return float(np.format_float_positional(f, unique=True, trim="-"))


def _dicts(x: Any) -> list[Json]:
    return [v for v in x if isinstance(v, dict)] if isinstance(x, list) else []


def _map_accessor_refs(j: Json, fn: RefFn) -> None:
    for m in _dicts(j.get("meshes")):
        for p in _dicts(m.get("primitives")):
            at = p.get("attributes")
            if isinstance(at, dict):
                for k in list(at):
                    at[k] = fn(at[k])
            if "indices" in p:
                p["indices"] = fn(p["indices"])
            for tg in _dicts(p.get("targets")):
                for k in list(tg):
                    tg[k] = fn(tg[k])
    for s in _dicts(j.get("skins")):
        if "inverseBindMatrices" in s:
            s["inverseBindMatrices"] = fn(s["inverseBindMatrices"])
    for a in _dicts(j.get("animations")):
        for s in _dicts(a.get("samplers")):
            for k in ("input", "output"):
                if k in s:
                    s[k] = fn(s[k])
    for n in _dicts(j.get("nodes")):
        ext = n.get("extensions")
        inst = ext.get("EXT_mesh_gpu_instancing") if isinstance(ext, dict) else None
        if isinstance(inst, dict) and isinstance(inst.get("attributes"), dict):
            at = inst["attributes"]
            for k in list(at):
                at[k] = fn(at[k])


def _map_view_refs(j: Json, fn: RefFn) -> None:
    for a in _dicts(j.get("accessors")):
        if "bufferView" in a:
            a["bufferView"] = fn(a["bufferView"])
        sp = a.get("sparse")
        if isinstance(sp, dict):
            for part in ("indices", "values"):
                p = sp.get(part)
                if isinstance(p, dict) and "bufferView" in p:
                    p["bufferView"] = fn(p["bufferView"])
    for im in _dicts(j.get("images")):
        if "bufferView" in im:
            im["bufferView"] = fn(im["bufferView"])
    for m in _dicts(j.get("meshes")):
        for p in _dicts(m.get("primitives")):
            ext = p.get("extensions")
            d = ext.get("KHR_draco_mesh_compression") if isinstance(ext, dict) else None
            if isinstance(d, dict) and "bufferView" in d:
                d["bufferView"] = fn(d["bufferView"])


def _collect(mapper: RefMapper, j: Json) -> set[int]:
    seen: set[int] = set()

    def f(x: Any) -> Any:
        if isinstance(x, int) and not isinstance(x, bool):  # an index (other values are kept)
            seen.add(x)
        return x

    mapper(j, f)
    return seen


def _extension_names(x: Any, out: set[str]) -> None:
    if isinstance(x, dict):
        for k, v in x.items():
            if k == "extensions" and isinstance(v, dict):
                out.update(v.keys())
            _extension_names(v, out)
    elif isinstance(x, list):
        for v in x:
            _extension_names(v, out)


def _gc_allowed(j: Json) -> bool:
    names: set[str] = set()
    _extension_names(j, names)
    for k in ("extensionsUsed", "extensionsRequired"):
        if isinstance(j.get(k), list):
            names.update(str(n) for n in j[k])
    # extensions known to hold no accessor / bufferView / buffer indices beyond those handled
    return all(_gltf_meshopt.handled(n) for n in names)


# --- encoding ----------------------------------------------------------------------------------


def _times32(name: str, times: np.ndarray, interp: str) -> np.ndarray:
    """A channel's key times as glTF stores them (float32), checked."""
    if len(times) < 1:
        raise FormatError(f"{name} has no keys")
    if interp == "CUBICSPLINE" and len(times) < 2:
        raise FormatError(f"{name}: CUBICSPLINE needs at least 2 keys")
    if not np.isfinite(times).all() or (times < 0).any() or (np.abs(times) > F32_MAX).any():
        raise FormatError(f"{name}: glTF times must be finite, non-negative float32 numbers")
    t32 = times.astype(np.float32)
    d = np.diff(t32.astype(np.float64))
    if (d <= 0).any():
        i = int(np.argmax(d <= 0)) + 1
        raise FormatError(
            f"{name}: times {i - 1} and {i} ({times[i - 1]!r}, {times[i]!r}) "
            f"are not increasing once rounded to float32, glTF's time type"
        )
    return t32


#: glTF's sampler interpolation of each translation / scale interpolation
VECTOR_TO_GLTF = {"step": "STEP", "linear": "LINEAR", "cubicspline": "CUBICSPLINE"}


def _encode_vector(v: VectorTrack) -> tuple[np.ndarray, np.ndarray, str]:
    """(float32 times, float32 VEC3 outputs, interpolation) of a translation / scale."""
    name = f"{v.path} channel {v.name!r}"
    interp = VECTOR_TO_GLTF.get(v.interpolation or "linear")
    if interp is None:
        raise FormatError(
            f"{name}: glTF has no interpolation {v.interpolation!r} (step, linear, cubicspline)"
        )
    t32 = _times32(name, v.times, interp)
    if interp == "CUBICSPLINE":
        if v.in_tangents is None or v.out_tangents is None:
            raise FormatError(f"{name}: CUBICSPLINE needs in- and out-tangents")
        vals = np.stack([v.in_tangents, v.values, v.out_tangents], axis=1).reshape(-1, 3)
    else:
        vals = np.asarray(v.values, dtype=np.float64).reshape(-1, 3)
    if not np.isfinite(vals).all() or (np.abs(vals) > F32_MAX).any():
        i = int(np.argmax(~(np.isfinite(vals) & (np.abs(vals) <= F32_MAX)).all(axis=1)))
        raise FormatError(f"{name}: output element {i} is not a finite float32 ({vals[i]})")
    return t32.astype("<f4"), np.ascontiguousarray(vals, dtype="<f4"), interp


def _encode_track(t: RotationTrack) -> tuple[np.ndarray, np.ndarray, str, int, bool]:
    """(float32 times, output values as stored, interpolation, componentType, normalized)."""
    interp = METHOD_TO_GLTF.get(t.method)
    if interp is None:
        raise FormatError(
            f"track {t.name!r}: glTF cannot store method {t.method!r} (it has LINEAR = slerp, "
            f"STEP and CUBICSPLINE); resample it first"
        )
    t32 = _times32(f"track {t.name!r}", t.times, interp)
    if interp == "CUBICSPLINE":
        assert t.in_tangents is not None and t.out_tangents is not None
        vals = np.stack([t.in_tangents, t.rotations, t.out_tangents], axis=1).reshape(-1, 4)
    else:
        vals = t.rotations
    if not np.isfinite(vals).all():
        raise FormatError(f"track {t.name!r}: a key is not finite")
    ct = t.storage.component_type
    norm = t.storage.normalized
    if ct in NORMALIZED and norm:
        lo = -1.0 if ct in (5120, 5122) else 0.0
        if (vals < lo).any() or (vals > 1.0).any():
            if t.storage.quantize:
                warnings.warn(
                    FormatWarning(
                        f"track {t.name!r}: its CUBICSPLINE tangents leave [-1, 1], which "
                        f"quantize={t.storage.quantize!r} cannot store: written as FLOAT"
                    ),
                    stacklevel=5,
                )
            ct, norm = 5126, False
    else:
        ct, norm = 5126, False
    stored = vals.astype("<f4") if ct == 5126 else encode_normalized(vals, ct)
    return t32.astype("<f4"), stored, interp, ct, norm


# --- the writer ----------------------------------------------------------------------------------


def _align(n: int, a: int) -> int:
    return (n + a - 1) // a * a


class _Plan:
    """New accessors and buffer views, referred to by negative placeholders until placed.

    The new data of one buffer is pooled: one buffer view holds every new key-time array
    (``kind`` "input") and one every new output array, each at a ``byteOffset`` aligned to 4
    bytes (a multiple of every component size), instead of a buffer view per accessor."""

    def __init__(self) -> None:
        self.accessors: list[Json] = []
        self.views: list[tuple[Json, bytearray, int]] = []  # (view dict, data, buffer)
        self._pool: dict[tuple[int, str], int] = {}

    def view(self, data: bytes, buffer: int, kind: str) -> Json:
        """Place ``data`` in the pooled view of ``(buffer, kind)``: the accessor fields that
        point at it (``bufferView`` placeholder and, past the start, ``byteOffset``)."""
        key = (buffer, kind)
        if key not in self._pool:
            self.views.append(({"buffer": buffer, "byteLength": 0}, bytearray(), buffer))
            self._pool[key] = len(self.views) - 1
        k = self._pool[key]
        vd, pool, _ = self.views[k]
        off = _align(len(pool), 4)
        pool.extend(b"\0" * (off - len(pool)))
        pool.extend(data)
        vd["byteLength"] = len(pool)
        return {"bufferView": -(k + 1), "byteOffset": off} if off else {"bufferView": -(k + 1)}

    def accessor(self, acc: Json) -> int:
        self.accessors.append(acc)
        return -len(self.accessors)

    def pools(self) -> list[tuple[tuple[int, str], int]]:
        """Each pool's (buffer, kind) and its view's place in :attr:`views`."""
        return list(self._pool.items())


def _place(
    items: list[Json], orphans: list[int], new: list[Json], refs_mapper: RefMapper, j: Json
) -> tuple[dict[int, int], dict[int, int]]:
    """Put ``new`` items into orphan slots of ``items`` first, append the rest, delete left-over
    orphans, renumber references with ``refs_mapper``; return placeholder → final index, and
    old index → final index."""
    slots = sorted(orphans)
    final: dict[int, int] = {}
    for k, obj in enumerate(new):
        if slots:
            i = slots.pop(0)
            items[i] = obj
        else:
            i = len(items)
            items.append(obj)
        final[-(k + 1)] = i
    dead = set(slots)
    remap: dict[int, int] = {}
    shift = 0
    for i in range(len(items)):
        if i in dead:
            shift += 1
        else:
            remap[i] = i - shift

    def fn(x: Any) -> Any:
        if isinstance(x, int) and not isinstance(x, bool):
            x = final.get(x, x)
            return remap.get(x, x)
        return x

    refs_mapper(j, fn)
    items[:] = [o for i, o in enumerate(items) if i not in dead]
    return {p: remap[i] for p, i in final.items()}, remap


def write(
    doc: Document,
    out: Path,
    container: str,
    *,
    tracks: list[RotationTrack] | None = None,
    protect: set[Path] | frozenset[Path] = frozenset(),
    bvh_unit: Any = DEFAULT_BVH_UNIT,
    compress: str | None = None,
    compress_bits: int = _gltf_meshopt.DEFAULT_BITS,
) -> list[tuple[Path, bytes]]:
    """The files (path, bytes) that hold ``doc`` as a glTF at ``out`` (``container`` "gltf"
    or "glb"). ``protect``: files that must not be written (the inputs). ``bvh_unit``: the
    length unit of a BVH document (:mod:`slerp.io._units`). ``compress="meshopt"``: every
    modelled channel re-encoded into ``EXT_meshopt_compression`` streams
    (:mod:`slerp.io._gltf_meshopt`), LINEAR / STEP rotations through the quaternion filter at
    ``compress_bits`` bits."""
    mo = compress == "meshopt"
    src = doc.source if isinstance(doc.source, GltfSource) else None
    # a node hierarchy from the skeleton of a document of a format that holds translations:
    # a BVH's (its unit converted to metres) or a clip table's (metres already, translation /
    # scale channels in doc.vectors)
    row = formats.find(doc.format)
    hier = src is None and doc.skeleton is not None and row is not None and row.holds("translation")
    table = hier and row is not None and row.metres
    tracks = list(doc.tracks if tracks is None else tracks)
    # each channel of this file with its place; a channel to add has no channel index
    mine = [(t, o) for t in tracks if (o := origin_in(t, GltfChannel, src)) is not None]
    check_tracks(tracks, "gltf")
    # channels added to the file's animations (slerp.io.with_clips) and channels changed
    added = [(t, o) for t, o in mine if o.channel is None]
    changed = [(t, o, o.channel) for t, o in mine if o.channel is not None and (t.changed or mo)]
    new = [t for t in tracks if origin_in(t, GltfChannel, src) is None]
    vmine = [(v, o) for v in doc.vectors if (o := origin_in(v, GltfChannel, src)) is not None]
    vadded = [(v, o) for v, o in vmine if o.channel is None]
    vchanged = [(v, o, o.channel) for v, o in vmine if o.channel is not None and (v.changed or mo)]
    dropped = sorted(set(doc.dropped_channels)) if src is not None else []
    edits = bool(changed or added or vchanged or vadded or dropped)
    protect = {resolve(p) for p in protect}

    if src is None:
        j: dict[str, Any] = {"asset": {"version": "2.0", "generator": "slerp"}}
        buffers: list[bytearray] = []
        storage: list[str] = []
        original: list[bytes | None] = []
    else:
        j = json.loads(json.dumps(src.json))  # a copy (parsed JSON: ~3x deepcopy's speed)
        n_buf = len(src.items("buffers"))
        storage = [src.storage(i) for i in range(n_buf)]
        read_bufs = [b"" if storage[i] == "fallback" else src.buffer(i) for i in range(n_buf)]
        original = list(read_bufs)
        buffers = [bytearray(b) for b in read_bufs]

    if src is not None and not edits and not new and container == src.container:
        uris = buffer_uris(j, storage, out, container, protect, src)
        if all(uris[i] == b.get("uri") for i, b in enumerate(_dicts(j.get("buffers")))):
            files = [(out, src.raw)]
            files += companions(j, buffers, storage, original, out, container, protect, src)
            return files

    plan = _Plan()
    candidates: set[int] = set()
    in_cache: dict[bytes, int] = {}
    # (a hierarchy's clips may hold translations and scales only: no rotation track is new)
    anims = j.setdefault("animations", []) if (edits or new or table) else j.get("animations", [])

    def new_accessors(
        t: RotationTrack, s: Json, buf: int, keep_input: int | None, minmax: bool
    ) -> None:
        t32, stored, interp, ct, norm = _encode_track(t)
        out_kind, in_kind, shown = "output", "input", stored
        if mo:
            in_kind = _gltf_meshopt.stream_key("input", 4, False)
            if interp != "CUBICSPLINE":
                bits = _gltf_meshopt.track_bits(t.storage.quantize, compress_bits)
                stored, shown = _gltf_meshopt.quaternion_stream(t.rotations, bits)
                ct, norm = 5122, True
            out_kind = _gltf_meshopt.stream_key(
                "output", stored.itemsize * 4, interp != "CUBICSPLINE"
            )
        if keep_input is not None:
            s_in = keep_input
        else:
            key = t32.tobytes()
            if key not in in_cache:
                in_cache[key] = plan.accessor(
                    {
                        **plan.view(key, buf, in_kind),
                        "componentType": 5126,
                        "count": int(t32.shape[0]),
                        "type": "SCALAR",
                        "min": [short32(t32.min())],
                        "max": [short32(t32.max())],
                    }
                )
            s_in = in_cache[key]
        acc: dict[str, Any] = {**plan.view(stored.tobytes(), buf, out_kind), "componentType": ct}
        if norm:
            acc["normalized"] = True
        acc.update({"count": int(stored.shape[0]), "type": "VEC4"})
        if minmax:
            conv = float if ct == 5126 else int
            acc["min"] = [conv(x) for x in shown.min(axis=0)]
            acc["max"] = [conv(x) for x in shown.max(axis=0)]
        s["input"] = s_in
        s["output"] = plan.accessor(acc)
        if interp != "LINEAR" or "interpolation" in s:
            s["interpolation"] = interp

    def vector_accessors(
        times: np.ndarray,
        values: np.ndarray,
        s: Json,
        buf: int = 0,
        keep_input: int | None = None,
        interp: str = "LINEAR",
    ) -> None:
        t32 = np.asarray(times, dtype="<f4")
        key = t32.tobytes()
        if keep_input is None and key not in in_cache:
            in_cache[key] = plan.accessor(
                {
                    **plan.view(
                        key, buf, _gltf_meshopt.stream_key("input", 4, False) if mo else "input"
                    ),
                    "componentType": 5126,
                    "count": int(t32.shape[0]),
                    "type": "SCALAR",
                    "min": [short32(t32.min())],
                    "max": [short32(t32.max())],
                }
            )
        v32 = np.ascontiguousarray(values, dtype="<f4")
        s["input"] = in_cache[key] if keep_input is None else keep_input
        raw, out_kind = v32, "output"
        if mo:  # the exponential filter where it holds the values exactly
            words = _gltf_meshopt.exponential_stream(v32.reshape(len(v32), -1))
            if words is not None:
                raw = np.ascontiguousarray(words, dtype="<u4")
            out_kind = _gltf_meshopt.stream_key(
                "output", 12, False, None if words is None else "EXPONENTIAL"
            )
        s["output"] = plan.accessor(
            {
                **plan.view(raw.tobytes(), buf, out_kind),
                "componentType": 5126,
                "count": int(v32.shape[0]),
                "type": "VEC3",
            }
        )
        if interp != "LINEAR" or "interpolation" in s:
            s["interpolation"] = interp

    def own_sampler(anim: Json, ci: int) -> tuple[Json, Any, Any]:
        """Channel ``ci``'s sampler, copied first when another channel shares it; with its
        old input and output (now candidates for removal)."""
        ch = anim["channels"][ci]
        si = ch["sampler"]
        s = anim["samplers"][si]
        old_in, old_out = s.get("input"), s.get("output")
        if sum(1 for c in _dicts(anim.get("channels")) if c.get("sampler") == si) > 1:
            s = copy.deepcopy(s)
            anim["samplers"].append(s)
            ch["sampler"] = len(anim["samplers"]) - 1
        candidates.update(x for x in (old_in, old_out) if isinstance(x, int))
        return s, old_in, old_out

    for t, o, ci in changed:
        s, old_in, old_out = own_sampler(anims[o.animation], ci)
        assert t.as_read is not None  # read from this file
        keep = old_in if not mo and np.array_equal(t.as_read.times, t.times) else None
        buf = _view_buffer(j, old_out)
        new_accessors(t, s, buf, keep, o.had_minmax)
    for vt, o, ci in vchanged:
        t32, v32, interp = _encode_vector(vt)
        s, old_in, old_out = own_sampler(anims[o.animation], ci)
        assert vt.as_read is not None  # read from this file
        keep = old_in if not mo and np.array_equal(vt.as_read.times, vt.times) else None
        vector_accessors(t32, v32, s, _view_buffer(j, old_out), keep, interp)
    if (added or vadded) and not buffers:  # pragma: no cover - a file with animations has one
        raise FormatError("the glTF has no buffer to add channels to", doc.path)
    taken = {
        (ai, c.get("target", {}).get("node"), c.get("target", {}).get("path"))
        for ai, a in enumerate(_dicts(anims))
        for ci, c in enumerate(_dicts(a.get("channels")))
        if (ai, ci) not in set(dropped)
        and all(  # (a channel carried untouched may hold any JSON there)
            isinstance(c.get("target", {}).get(k), (int, str, type(None))) for k in ("node", "path")
        )
    }
    extra: list[tuple[RotationTrack | VectorTrack, GltfChannel]] = [*added, *vadded]
    # animations added (slerp.io.with_clips(..., add=True)): after the file's, in the order of
    # doc.animations, each named by it (one with no channel to add is not made: glTF needs one)
    wanted = {o.animation for _, o in extra}
    first_new = len(anims)
    for ai in range(first_new, max(wanted, default=-1) + 1):
        if ai not in wanted:
            raise FormatError(f"animation {ai} to be added has no channel")  # pragma: no cover
        anims.append({"name": doc.animations[ai], "channels": [], "samplers": []})
    for item, o in extra:
        ai, node = o.animation, o.node
        path = item.path if isinstance(item, VectorTrack) else "rotation"
        if (ai, node, path) in taken:
            raise FormatError(
                f"animations[{ai}] already has a {path} channel on node {node}: {item.name!r} "
                f"cannot be added beside it"
            )
        taken.add((ai, node, path))
        anim = anims[ai]
        s = {}
        anim.setdefault("samplers", []).append(s)
        anim.setdefault("channels", []).append(
            {"sampler": len(anim["samplers"]) - 1, "target": {"node": node, "path": path}}
        )
        if isinstance(item, VectorTrack):
            t32, v32, interp = _encode_vector(item)
            vector_accessors(t32, v32, s, 0, None, interp)
        else:
            new_accessors(item, s, 0, None, False)
    _drop_channels(anims, dropped, candidates)

    if new or table:
        if not buffers and (new or doc.vectors):
            j.setdefault("buffers", []).append({"byteLength": 0})
            buffers.append(bytearray())
            storage.append("new")
            original.append(None)
        nodes = j.setdefault("nodes", [])
        # node name (whatever the file holds: a str, or None) -> node
        by_name: dict[Any, int] = {}
        for i, n in enumerate(_dicts(nodes)):
            by_name.setdefault(n.get("name"), i)
        scenes = j.setdefault("scenes", [])
        if not scenes:
            scenes.append({"nodes": []})
            j.setdefault("scene", 0)
        scene = scenes[j.get("scene", 0) if isinstance(j.get("scene", 0), int) else 0]
        groups: dict[str, Json] = {}  # one new animation per animation name
        users: dict[tuple[str, int], str] = {}
        default_group = "slerp"
        if hier:
            default_group = doc.path.stem if doc.path is not None else "slerp"
            metres = 1.0 if table else metres_per_unit(bvh_unit)
            # a copy typed as by_name (keys looked up with a track's joint, str | None)
            by_name = {**hierarchy_nodes(doc, nodes, scene, metres)}
            if not table:
                j["asset"]["extras"] = {"slerp": {"bvh_unit": describe(bvh_unit)}}
            for pt in doc.positions:
                group = default_group
                if group not in groups:
                    groups[group] = {"name": group, "channels": [], "samplers": []}
                    anims.append(groups[group])
                vs = bvh_translations(doc, pt) * metres_per_unit(bvh_unit)
                s = {}
                groups[group]["samplers"].append(s)
                groups[group]["channels"].append(
                    {
                        "sampler": len(groups[group]["samplers"]) - 1,
                        "target": {"node": by_name[pt.joint], "path": "translation"},
                    }
                )
                vector_accessors(pt.times, vs, s)
        if table:  # one animation per clip, in the document's order (those with channels)
            named = {t.animation or default_group for t in new}
            named |= {v.animation or default_group for v in doc.vectors}
            for group in getattr(doc, "animations", None) or []:
                if group in named and group not in groups:
                    groups[group] = {"name": group, "channels": [], "samplers": []}
                    anims.append(groups[group])
        for t in new:
            group = t.animation or default_group
            if group not in groups:
                groups[group] = {"name": group, "channels": [], "samplers": []}
                anims.append(groups[group])
            anim = groups[group]
            label = (t.joint if hier else None) or t.target or t.name
            if label in by_name:
                node = by_name[label]
            else:
                nodes.append({"name": label})
                node = by_name[label] = len(nodes) - 1
                scene.setdefault("nodes", []).append(node)
            if (group, node) in users:
                raise FormatError(
                    f"tracks {users[group, node]!r} and {t.name!r} both rotate node {label!r} "
                    f"in animation {group!r}; glTF allows one rotation channel per node and "
                    f"animation (give them different targets or animations)"
                )
            users[group, node] = t.name
            s = {}
            anim["samplers"].append(s)
            anim["channels"].append(
                {"sampler": len(anim["samplers"]) - 1, "target": {"node": node, "path": "rotation"}}
            )
            new_accessors(t, s, 0, None, False)
        for vt in doc.vectors if table else []:  # a clip table's translations and scales
            group = vt.animation or default_group
            if group not in groups:
                groups[group] = {"name": group, "channels": [], "samplers": []}
                anims.append(groups[group])
            t32, v32, interp = _encode_vector(vt)
            s = {}
            groups[group]["samplers"].append(s)
            groups[group]["channels"].append(
                {
                    "sampler": len(groups[group]["samplers"]) - 1,
                    "target": {"node": by_name[vt.joint], "path": vt.path},
                }
            )
            vector_accessors(t32, v32, s, 0, None, interp)

    gc = _gc_allowed(j)
    accessors = j.setdefault("accessors", [])
    views = j.setdefault("bufferViews", [])
    refs = _collect(_map_accessor_refs, j)
    orphans = (
        sorted(c for c in candidates if c not in refs and 0 <= c < len(accessors)) if gc else []
    )
    view_candidates: set[Any] = set()  # bufferView values of orphans (JSON values)
    for c in orphans:
        a = accessors[c]
        if isinstance(a, dict):
            view_candidates.add(a.get("bufferView"))
            sp = a.get("sparse")
            if isinstance(sp, dict):
                for part in ("indices", "values"):
                    if isinstance(sp.get(part), dict):
                        view_candidates.add(sp[part].get("bufferView"))
    _place(accessors, orphans, plan.accessors, _map_accessor_refs, j)

    vrefs = _collect(_map_view_refs, j)
    vorph = sorted(
        v for v in view_candidates if isinstance(v, int) and v not in vrefs and 0 <= v < len(views)
    )
    compact = {views[v].get("buffer") for v in vorph if isinstance(views[v], dict)}
    for v in vorph:  # a meshopt view's stream lies in its extension's buffer
        found = _gltf_meshopt.view_extension(views[v])
        if found is not None and isinstance(found[1], dict):
            compact.add(found[1].get("buffer"))
    trimmed = _trim_views(j, view_candidates, set(vorph), buffers, compact)
    placed, remap = _place(views, vorph, [v for v, _, _ in plan.views], _map_view_refs, j)
    new_view_index: dict[int, tuple[Json, bytes, int, int | None]] = {
        placed[-(k + 1)]: (vd, bytes(data), b, None) for k, (vd, data, b) in enumerate(plan.views)
    }
    kinds = {placed[-(k + 1)]: kind for (_, kind), k in plan.pools()}
    streams = {
        vi: (vd, data, b, kinds[vi])
        for vi, (vd, data, b, res) in new_view_index.items()
        if res is None and kinds.get(vi, "").startswith("meshopt:")
    }
    for v, (tdata, tb, tres) in trimmed.items():
        new_view_index[remap[v]] = (views[remap[v]], tdata, tb, tres)
    new_idx = set(new_view_index)

    for b in sorted(x for x in compact if isinstance(x, int) and 0 <= x < len(buffers)):
        if storage[b] != "fallback":
            _compact(views, new_idx, b, buffers)
    for vi in sorted(new_view_index):
        if vi in streams:
            continue
        vd, data, b, residue = new_view_index[vi]
        bbuf = buffers[b]
        if residue is None:
            off = _align(len(bbuf), 4)
        else:  # a trimmed old view keeps its offset modulo 16 (its accessors' alignment)
            off = len(bbuf) + ((residue - len(bbuf)) % 16)
        bbuf.extend(b"\0" * (off - len(bbuf)))
        bbuf.extend(data)
        vd["byteOffset"] = off
    if streams:
        _gltf_meshopt.compress(j, streams, buffers, storage, original)
    for bj, bd, st in zip(_dicts(j.get("buffers")), buffers, storage):
        if st != "fallback":
            bj["byteLength"] = len(bd)

    uris = buffer_uris(j, storage, out, container, protect, src)
    for i, bj in enumerate(_dicts(j.get("buffers"))):
        if uris[i] is None:
            bj.pop("uri", None)
        elif storage[i] == "data" and original[i] is not None and bytes(buffers[i]) != original[i]:
            head = bj["uri"].partition(",")[0]
            bj["uri"] = head + "," + base64.b64encode(bytes(buffers[i])).decode("ascii")
        elif storage[i] != "data":
            bj["uri"] = uris[i]
    if container == "glb" and buffers and "uri" in j["buffers"][0]:
        del j["buffers"][0]["uri"]
    if table:  # a skeleton without channels: no empty lists (glTF forbids them)
        for k in ("animations", "accessors", "bufferViews"):
            if j.get(k) == []:
                del j[k]
    files = [(out, _serialise(j, buffers, container, src))]
    files += companions(j, buffers, storage, original, out, container, protect, src)
    return files


def _drop_channels(anims: list[Any], dropped: list[tuple[int, int]], candidates: set[int]) -> None:
    """Remove the channels ``dropped`` ((animation, channel) indices), and the samplers only
    they used (their accessors become ``candidates`` for removal); renumber the samplers."""
    for ai in sorted({a for a, _ in dropped}):
        anim = anims[ai]
        chans = anim["channels"]
        gone = {ci for a, ci in dropped if a == ai}
        keep = [c for k, c in enumerate(chans) if k not in gone]
        if not any(isinstance(c, dict) for c in keep):
            raise FormatError(
                f"animations[{ai}] ({anim.get('name', '')!r}) would have no channel left; a glTF "
                f"animation needs at least one"
            )
        used = {c.get("sampler") for c in _dicts(keep)}
        samplers = anim["samplers"]
        dead = {chans[k].get("sampler") for k in gone if isinstance(chans[k], dict)} - used
        dead = {d for d in dead if isinstance(d, int) and 0 <= d < len(samplers)}
        for d in dead:
            if isinstance(samplers[d], dict):
                candidates.update(
                    x
                    for x in (samplers[d].get("input"), samplers[d].get("output"))
                    if isinstance(x, int)
                )
        renum: dict[int, int] = {}
        for i in range(len(samplers)):
            if i not in dead:
                renum[i] = len(renum)
        for c in _dicts(keep):
            if c.get("sampler") in renum:
                c["sampler"] = renum[c["sampler"]]
        anim["samplers"] = [x for i, x in enumerate(samplers) if i not in dead]
        anim["channels"] = keep


def _special_view_refs(j: Json) -> set[int]:
    """Buffer views used other than as an accessor's base view (images, sparse parts, Draco):
    their bytes are not laid out by accessors, so they are never trimmed."""
    out: set[int | None] = set()
    for a in _dicts(j.get("accessors")):
        sp = a.get("sparse")
        if isinstance(sp, dict):
            for part in ("indices", "values"):
                if isinstance(sp.get(part), dict):
                    v = sp[part].get("bufferView")
                    out.add(v if isinstance(v, int) else None)
    for im in _dicts(j.get("images")):
        v = im.get("bufferView")
        out.add(v if isinstance(v, int) else None)
    for m in _dicts(j.get("meshes")):
        for p in _dicts(m.get("primitives")):
            ext = p.get("extensions")
            d = ext.get("KHR_draco_mesh_compression") if isinstance(ext, dict) else None
            if isinstance(d, dict):
                v = d.get("bufferView")
                out.add(v if isinstance(v, int) else None)
    return {x for x in out if isinstance(x, int) and not isinstance(x, bool)}


def _trim_views(
    j: Json, candidates: set[Any], dead: set[int], buffers: list[bytearray], compact: set[Any]
) -> dict[int, tuple[bytes, int, int]]:
    """Shrink the buffer views that lost some of their accessors (a file that packs many
    outputs in one view) to the bytes their remaining accessors use. Returns, per trimmed view
    (old index), its new bytes, its buffer, and its old offset modulo 16."""
    views = j["bufferViews"]
    special = _special_view_refs(j)
    out: dict[int, tuple[bytes, int, int]] = {}
    for v in sorted(x for x in candidates if isinstance(x, int) and x not in dead):
        vd = views[v] if 0 <= v < len(views) else None
        if (
            not isinstance(vd, dict)
            or v in special
            or vd.get("byteStride") is not None
            or _gltf_meshopt.view_extension(vd) is not None
        ):
            continue
        b, base, length = vd.get("buffer"), vd.get("byteOffset", 0), vd.get("byteLength", 0)
        if not (isinstance(b, int) and 0 <= b < len(buffers)):
            continue
        users, ok = [], True
        for a in _dicts(j.get("accessors")):
            if a.get("bufferView") != v:
                continue
            ct, typ, n = a.get("componentType"), a.get("type"), a.get("count")
            size = _ELEM.get(ct, 0) * _NCOMP.get(typ, 0)
            if not size or not isinstance(n, int) or (str(typ).startswith("MAT") and _ELEM[ct] < 4):
                ok = False
                break
            off = a.get("byteOffset", 0)
            users.append((off, off + size * n, a))
        if not ok or not users:
            continue
        extents: list[list[int]] = []
        for s, e, _ in sorted(users, key=lambda u: u[0]):
            if extents and s <= extents[-1][1]:
                extents[-1][1] = max(extents[-1][1], e)
            else:
                extents.append([s, e])
        if sum(e - s for s, e in extents) >= length:
            continue
        src = bytes(buffers[b][base : base + length])
        data = bytearray()
        shifts = []
        for s, e in extents:
            ns = len(data) + ((s - len(data)) % 16)
            data.extend(b"\0" * (ns - len(data)))
            data.extend(src[s:e])
            shifts.append((s, e, ns - s))
        for off, _, a in users:
            sh = next(x for s, e, x in shifts if s <= off <= e)
            if sh:
                a["byteOffset"] = off + sh
        vd["byteLength"] = len(data)
        out[v] = (bytes(data), b, base % 16)
        compact.add(b)
    return out


_ELEM: dict[object, int] = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
_NCOMP: dict[object, int] = {
    "SCALAR": 1,
    "VEC2": 2,
    "VEC3": 3,
    "VEC4": 4,
    "MAT2": 4,
    "MAT3": 9,
    "MAT4": 16,
}


def _view_buffer(j: Json, acc: Any) -> int:
    try:
        v = j["accessors"][acc]["bufferView"]
        found = _gltf_meshopt.view_extension(j["bufferViews"][v])
        # a meshopt view's data lies in its extension's buffer (its own is the fallback)
        b = j["bufferViews"][v]["buffer"] if found is None else found[1]["buffer"]
        return b if isinstance(b, int) and 0 <= b < len(j["buffers"]) else 0
    except (KeyError, IndexError, TypeError):
        return 0


def _compact(views: list[Any], new_idx: set[int], b: int, buffers: list[bytearray]) -> None:
    """Rebuild buffer ``b`` from the byte ranges its remaining (old) views use, keeping each
    range's offset modulo 16 so every alignment is preserved."""
    # (the dict holding the range's byteOffset, offset, length): views in ``b``, and meshopt
    # views whose compressed stream lies in ``b`` (their own buffer being the fallback, which
    # may hold the plain data too)
    old: list[tuple[Json, int, int]] = []
    for i, v in enumerate(views):
        if i in new_idx or not isinstance(v, dict):
            continue
        found = _gltf_meshopt.view_extension(v)
        for d in (v,) if found is None else (v, found[1]):
            if isinstance(d, dict) and d.get("buffer") == b:
                old.append((d, d.get("byteOffset", 0), d.get("byteLength", 0)))
    old.sort(key=lambda x: x[1])
    extents: list[list[int]] = []
    for _, off, ln in old:
        if extents and off <= extents[-1][1]:
            extents[-1][1] = max(extents[-1][1], off + ln)
        else:
            extents.append([off, off + ln])
    src = bytes(buffers[b])
    out = bytearray()
    shift_of: list[tuple[int, int, int]] = []
    for s, e in extents:
        pos = len(out)
        ns = pos + ((s - pos) % 16)
        out.extend(b"\0" * (ns - pos))
        out.extend(src[s:e])
        shift_of.append((s, e, ns - s))
    for d, off, _ in old:
        for s, e, sh in shift_of:
            if s <= off <= e:
                if sh or "byteOffset" in d:
                    d["byteOffset"] = off + sh
                break
    buffers[b] = out


def _serialise(j: Json, buffers: list[bytearray], container: str, src: GltfSource | None) -> bytes:
    # (backslashreplace: a lone surrogate in a name, legal JSON, is written as its JSON escape)
    if container == "gltf":
        return (json.dumps(j, indent=2, ensure_ascii=False) + "\n").encode(
            "utf-8", "backslashreplace"
        )
    text = json.dumps(j, separators=(",", ":"), ensure_ascii=False).encode(
        "utf-8", "backslashreplace"
    )
    text += b" " * (_align(len(text), 4) - len(text))
    chunks = [(CHUNK_JSON, text)]
    if buffers and "uri" not in j["buffers"][0]:
        data = bytes(buffers[0])
        data += b"\0" * (_align(len(data), 4) - len(data))
        chunks.append((CHUNK_BIN, data))
    if src is not None and src.container == "glb":
        chunks += src.glb_extra_chunks
    body = b"".join(struct.pack("<II", len(c), t) + c for t, c in chunks)
    return struct.pack("<III", GLB_MAGIC, 2, 12 + len(body)) + body
