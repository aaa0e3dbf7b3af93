"""glTF's meshopt-compressed buffer views (``EXT_meshopt_compression``, and the draft
``KHR_meshopt_compression`` it became): reading and writing them, the codec itself being
meshoptimizer's in the core (``_core.meshopt_*``).

* Reading (:func:`decode_view`): a buffer view with either extension is the decoded stream
  of the extension's ``buffer`` / ``byteOffset`` / ``byteLength`` (``count`` elements of
  ``byteStride`` bytes, ``mode`` ATTRIBUTES / TRIANGLES / INDICES, ``filter`` NONE /
  OCTAHEDRAL / QUATERNION / EXPONENTIAL, and KHR's COLOR), checked against the extension's
  rules (the parent view's ``byteLength`` is ``count × byteStride``, its ``byteStride`` if
  any the extension's); the parent view's own buffer (the *fallback*) is not read. A fallback
  buffer without a ``uri`` (:func:`is_fallback`) holds no bytes in the file.
* What slerp can read (:func:`check_required`): a file whose ``extensionsRequired`` names an
  extension slerp neither decodes (these two) nor carries untouched without reading it
  (:data:`CARRIED`: materials, textures, lights, mesh compression and quantisation, which
  only change what slerp keeps byte for byte) is refused, naming it.
* Writing (:class:`Streams`, :func:`compress`): slerp's new animation data in one stream per
  (buffer, element size, filter) — key times (4 bytes, no filter), LINEAR / STEP rotation
  outputs through the quaternion filter (SHORT normalised VEC4, 8 bytes), everything else
  (CUBICSPLINE rotations with their tangents, translations, scales) unfiltered — each
  encoded with the vertex codec at **version 0** (first byte ``0xa0``, the only version
  ``EXT_meshopt_compression`` allows; meshoptimizer ≥ 0.23 defaults to 1). The parent views
  point into one new fallback buffer without data (``"fallback": true``), so the extension
  is then required.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, TypeGuard

import numpy as np

from slerp import _core
from slerp.errors import SlerpError

if TYPE_CHECKING:
    from slerp.io._gltf_source import GltfSource

EXT = "EXT_meshopt_compression"
KHR = "KHR_meshopt_compression"
#: the buffer-view extensions slerp decodes
DECODED = (EXT, KHR)
#: extensions a file may require that only change what slerp keeps untouched (meshes,
#: materials, textures, lights, instancing, pointer channels): slerp reads such a file
#: (``KHR_materials_*`` too)
CARRIED = frozenset(
    {
        "KHR_texture_transform",
        "KHR_lights_punctual",
        "KHR_texture_basisu",
        "KHR_mesh_quantization",
        "KHR_draco_mesh_compression",
        "KHR_materials_variants",
        "KHR_xmp_json_ld",
        "KHR_animation_pointer",
        "EXT_mesh_gpu_instancing",
        "EXT_texture_webp",
        "EXT_texture_avif",
        "KHR_lights_image_based",
    }
)
#: the quaternion filter's default bits per component (meshoptimizer's 16: as int16)
DEFAULT_BITS = 16


def _is_int(x: Any) -> TypeGuard[int]:
    return isinstance(x, int) and not isinstance(x, bool)


def handled(name: Any) -> bool:
    """Whether slerp decodes the extension ``name`` or carries it untouched (:data:`CARRIED`,
    ``KHR_materials_*``): the rule for files that require it and for the writer's reuse of a
    file's bytes."""
    return name in DECODED or name in CARRIED or str(name).startswith("KHR_materials_")


def check_required(src: GltfSource) -> None:
    """Refuse a file that requires an extension slerp cannot decode (naming it)."""
    req = src.json.get("extensionsRequired", [])
    for name in req if isinstance(req, list) else []:
        if handled(name):
            continue
        raise src.err(
            f"requires the extension {name!r}, which slerp cannot decode (it decodes "
            f"{', '.join(DECODED)} and carries {len(CARRIED)} others untouched)",
            "extensionsRequired",
        )


def view_extension(bv: Any) -> tuple[str, dict[str, Any]] | None:
    """``(name, object)`` of a buffer view's meshopt extension, or None."""
    ext = bv.get("extensions") if isinstance(bv, dict) else None
    if not isinstance(ext, dict):
        return None
    for name in DECODED:
        if name in ext:
            return name, ext[name]
    return None


def is_fallback(b: Any) -> bool:
    """Whether buffer JSON ``b`` is a meshopt fallback buffer without data of its own (no
    ``uri``, marked ``"fallback": true`` by either extension)."""
    if not isinstance(b, dict) or b.get("uri") is not None:
        return False
    ext = b.get("extensions")
    if not isinstance(ext, dict):
        return False
    return any(isinstance(ext.get(n), dict) and ext[n].get("fallback") is True for n in DECODED)


def decode_view(src: GltfSource, v: int, bv: dict[str, Any]) -> bytes:
    """The decoded bytes of buffer view ``v`` (which has a meshopt extension)."""
    found = view_extension(bv)
    assert found is not None
    name, e = found
    where = f"bufferViews[{v}].extensions.{name}"
    if not isinstance(e, dict):
        raise src.err("must be an object", where)
    for key in ("buffer", "byteLength", "byteStride", "count"):
        x = e.get(key)
        least = 1 if key in ("byteStride", "count") else 0
        if not _is_int(x) or x < least:
            kind = "positive" if least else "non-negative"
            raise src.err(f"{key} must be a {kind} integer, got {x!r}", where)
    off = e.get("byteOffset", 0)
    if not _is_int(off) or off < 0:
        raise src.err(f"byteOffset must be a non-negative integer, got {off!r}", where)
    mode, filt = e.get("mode"), e.get("filter", "NONE")
    modes, filters = (
        ("ATTRIBUTES", "TRIANGLES", "INDICES"),
        ["NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL"],
    )
    if name == KHR:
        filters.append("COLOR")
    if mode not in modes:
        raise src.err(f"mode {mode!r} is not one of {', '.join(modes)}", where)
    if filt not in filters:
        raise src.err(f"filter {filt!r} is not one of {', '.join(filters)} ({name})", where)
    count, stride, length = e["count"], e["byteStride"], e["byteLength"]
    if bv.get("byteLength") != count * stride:
        raise src.err(
            f"the buffer view's byteLength {bv.get('byteLength')!r} is not count × byteStride "
            f"= {count} × {stride}",
            where,
        )
    if bv.get("byteStride") is not None and bv.get("byteStride") != stride:
        raise src.err(
            f"byteStride {stride} differs from the buffer view's {bv.get('byteStride')!r}", where
        )
    b = e["buffer"]
    nbuf = len(src.items("buffers"))
    if not b < nbuf:
        raise src.err(f"buffer {b} does not exist (the file has {nbuf})", where)
    if is_fallback(src.items("buffers")[b]):
        raise src.err(f"buffer {b} is a fallback buffer, which holds no compressed data", where)
    data = src.buffer(b)
    if off + length > len(data):
        raise src.err(
            f"bytes {off}..{off + length} lie outside buffer {b} ({len(data)} bytes)", where
        )
    try:
        return _core.meshopt_decode(data[off : off + length], count, stride, mode, filt)
    except (SlerpError, ValueError) as err:
        raise src.err(f"cannot decode the stream: {err}", where) from None


# --- writing ---------------------------------------------------------------------------------


def quaternion_stream(q: np.ndarray, bits: int) -> tuple[np.ndarray, np.ndarray]:
    """``(raw, decoded)`` of unit quaternions ``q`` ``(n, 4)`` through the quaternion filter
    at ``bits``: the int16 components the stream holds before the filter is undone, and
    what a decoder reads (SHORT normalised components)."""
    q = np.ascontiguousarray(q, dtype=np.float64).reshape(-1, 4)
    raw = _core.meshopt_encode_quaternions(q, int(bits))
    dec = _core.meshopt_decode(
        _core.meshopt_encode(raw, 8, 0), len(q), 8, "ATTRIBUTES", "QUATERNION"
    )
    return np.frombuffer(raw, dtype="<i2").reshape(-1, 4), np.frombuffer(dec, dtype="<i2").reshape(
        -1, 4
    )


def track_bits(quantize: str | None, default: int) -> int:
    """The quaternion filter's bits for a track whose storage asks ``quantize``
    (``"meshopt:BITS"``: a channel stored at its own bit depth, as
    :mod:`slerp.keyframes.storage` chooses; the filter keeps each element's scale, so one
    stream mixes depths), else ``default``."""
    if quantize is not None and quantize.startswith("meshopt:"):
        bits = quantize.removeprefix("meshopt:")
        if bits.isdigit() and 4 <= int(bits) <= 16:
            return int(bits)
        raise ValueError(f"storage {quantize!r}: the quaternion filter takes 4..16 bits")
    return default


def exponential_stream(values: np.ndarray) -> np.ndarray | None:
    """The 32-bit words of meshoptimizer's exponential filter that decode to exactly the
    float32 ``values`` ``(n, k)`` (``m · 2^e``: a 24-bit signed mantissa, an 8-bit
    exponent), with one exponent per component, the coarsest that holds every value of it,
    so that the vertex codec's byte deltas see small integers; None where a component needs
    a full 24-bit mantissa, is not finite or is out of the filter's exponents (the stream is
    then stored unfiltered). Lossless: a writer's choice of encoding, never of values (the
    simplifier rounds translations to such a grid, :mod:`slerp.keyframes.storage`).

    >>> w = exponential_stream(np.array([[0.5, -3.0], [0.25, 1.0]], dtype=np.float32))
    >>> [hex(int(x)) for x in w.ravel()]
    ['0xfe000002', '0xfffffd', '0xfe000001', '0x1']
    """
    v = np.asarray(values, dtype=np.float32).astype(np.float64)
    if v.ndim != 2 or not np.isfinite(v).all():
        return None
    out = np.empty(v.shape, dtype=np.uint32)
    for c in range(v.shape[1]):
        col = v[:, c]
        nz = col[col != 0]
        e = 0
        if nz.size:
            frac, ex = np.frexp(nz)  # nz = frac · 2^ex, 24 significant bits at most
            mi = np.abs(np.round(frac * 2.0**24)).astype(np.int64)
            tz = np.zeros(mi.shape, dtype=np.int64)
            for _ in range(24):
                step = (mi & 1) == 0
                if not step.any():
                    break
                tz += step
                mi = np.where(step, mi >> 1, mi)
            e = int((ex - 24 + tz).min())
        if not -126 <= e <= 127:
            return None
        m = col / 2.0**e
        if not (np.abs(m) < 2**23).all() or not (m == np.round(m)).all():
            return None
        out[:, c] = (np.uint32(e & 0xFF) << np.uint32(24)) | (m.astype(np.int64) & 0xFFFFFF).astype(
            np.uint32
        )
    return out


def stream_key(kind: str, stride: int, quaternion: bool, filt: str | None = None) -> str:
    """The pool (``_Plan.view``'s ``kind``) of a compressed accessor: one stream per element
    size and filter (``filt``: another filter than the quaternion one, ``"EXPONENTIAL"``)."""
    return f"meshopt:{kind}:{stride}:{filt or ('QUATERNION' if quaternion else 'NONE')}"


def compress(
    j: dict[str, Any],
    views: dict[int, tuple[dict[str, Any], bytes, int, str]],
    buffers: list[bytearray],
    storage: list[str],
    original: list[bytes | None],
) -> None:
    """Turn the new buffer views ``views`` (final index → (view JSON, decoded bytes, buffer,
    pool key)) into meshopt views: their streams appended to their buffer, the views
    pointing into one new fallback buffer; the extension used and required."""
    fb = len(buffers)
    fb_len = 0
    for _vi, (vd, data, b, key) in sorted(views.items()):
        _, _, stride_s, filt = key.split(":")
        stride = int(stride_s)
        count = len(data) // stride
        enc = _core.meshopt_encode(data, stride, 0)
        buf = buffers[b]
        off = len(buf) + (-len(buf) % 4)
        buf.extend(b"\0" * (off - len(buf)))
        buf.extend(enc)
        ext: dict[str, Any] = {
            "buffer": b,
            "byteOffset": off,
            "byteLength": len(enc),
            "byteStride": stride,
            "count": count,
            "mode": "ATTRIBUTES",
        }
        if filt != "NONE":
            ext["filter"] = filt
        fb_off = fb_len + (-fb_len % 16)
        vd.clear()
        vd.update({"buffer": fb, "byteOffset": fb_off, "byteLength": len(data)})
        if not fb_off:
            del vd["byteOffset"]
        vd["extensions"] = {EXT: ext}
        fb_len = fb_off + len(data)
    j.setdefault("buffers", []).append(
        {"byteLength": fb_len, "extensions": {EXT: {"fallback": True}}}
    )
    buffers.append(bytearray())
    storage.append("fallback")
    original.append(None)
    for k in ("extensionsUsed", "extensionsRequired"):
        names = j.setdefault(k, [])
        if EXT not in names:
            names.append(EXT)
