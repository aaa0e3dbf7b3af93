"""The glTF family: glTF 2.0 as ``.gltf`` (JSON, buffers external or embedded) and ``.glb``
(binary), parsed by :mod:`slerp.io._gltf_source`, read by :mod:`slerp.io._gltf_read`, written
by :mod:`slerp.io._gltf_write` (BVH and clip-table skeletons become a node hierarchy through
:mod:`slerp.io._rig`).

The two rows share one reader: the bytes decide the container (a ``.gltf`` holding a GLB is
read as one, and the other way round), and one writer, which keeps everything the model does
not hold and re-encodes only the channels that changed.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from slerp.io import _gltf_read, _gltf_source, _gltf_write
from slerp.io._model import Document, FormatError
from slerp.io.formats import Format, WriteOptions

__all__ = ["GLB", "GLTF", "ROWS"]

#: The channel paths slerp models (others are carried untouched within glTF).
_MODELLED = ("rotation", "translation", "scale")


def _read(path: Path, data: bytes, container: str, animations: bool = True) -> Document:
    if container == "gltf" and data[:4] == b"glTF":
        container = "glb"
    elif container == "glb" and data[:4] != b"glTF" and data.lstrip()[:1] == b"{":
        container = "gltf"
    src = _gltf_source.load(path, data, container)
    return _gltf_read.read(src, container) if animations else _gltf_read.read_rig(src, container)


def rig_gltf(path: Path, data: bytes) -> Document:
    """A ``.gltf``'s skeleton and animation names, its animations carried, not decoded
    (:func:`slerp.io._gltf_read.read_rig`)."""
    return _read(path, data, "gltf", animations=False)


def rig_glb(path: Path, data: bytes) -> Document:
    """A ``.glb``'s skeleton and animation names (as :func:`rig_gltf`)."""
    return _read(path, data, "glb", animations=False)


def read_gltf(path: Path, data: bytes) -> Document:
    """A ``.gltf`` (or, by its bytes, a GLB)."""
    return _read(path, data, "gltf")


def read_glb(path: Path, data: bytes) -> Document:
    """A ``.glb`` (or, by its bytes, a JSON glTF)."""
    return _read(path, data, "glb")


def _write(doc: Document, out: Path, o: WriteOptions, container: str) -> list[tuple[Path, bytes]]:
    if o.euler is not None:
        raise FormatError("glTF stores quaternions; euler= applies to BVH, CSV and JSON outputs")
    return _gltf_write.write(
        doc,
        out,
        container,
        tracks=o.tracks,
        protect=o.protect,
        bvh_unit=o.bvh_unit,
        compress=o.compress,
        compress_bits=o.compress_bits,
    )


def write_gltf(doc: Document, out: Path, o: WriteOptions) -> list[tuple[Path, bytes]]:
    """``doc`` as a ``.gltf`` (its buffers external, named after it, or embedded)."""
    return _write(doc, out, o, "gltf")


def write_glb(doc: Document, out: Path, o: WriteOptions) -> list[tuple[Path, bytes]]:
    """``doc`` as a ``.glb``."""
    return _write(doc, out, o, "glb")


def dropped(doc: Document, to: Format) -> list[str]:
    """The glTF channels slerp carries untouched only within glTF (``weights``,
    ``KHR_animation_pointer``) that a write as ``to`` leaves out."""
    gl = getattr(doc.source, "json", None)
    if not (isinstance(gl, dict) and isinstance(gl.get("animations"), list)):
        return []
    carried: list[str] = []
    for ai, anim in enumerate(gl["animations"]):
        chans = anim.get("channels") if isinstance(anim, dict) else None
        for ci, ch in enumerate(chans if isinstance(chans, list) else []):
            tgt = ch.get("target") if isinstance(ch, dict) else None
            if not isinstance(tgt, dict):
                continue
            if tgt.get("node") is not None and tgt.get("path") in _MODELLED:
                continue
            ext = tgt.get("extensions")
            ptr = ext.get("KHR_animation_pointer") if isinstance(ext, dict) else None
            ptr = ptr.get("pointer") if isinstance(ptr, dict) else None
            what = f"pointer {ptr}" if isinstance(ptr, str) else repr(tgt.get("path"))
            carried.append(f"animations[{ai}].channels[{ci}] ({what}, node {tgt.get('node')})")
    if not carried:
        return []
    shown = "; ".join(carried[:6]) + ("; ..." if len(carried) > 6 else "")
    return [
        f"{to.name} cannot hold {len(carried)} glTF channel(s) slerp carries untouched only "
        f"within glTF: dropped {shown}"
    ]


_KEEPS = (
    "everything it does not model (meshes, skins, materials, images, cameras, extensions, "
    "extras, weights and KHR_animation_pointer channels) and the accessors of every channel "
    "that did not change; unchanged, the file byte for byte"
)
GLTF = Format(
    name="gltf",
    family="gltf",
    title="glTF",
    extensions=(".gltf",),
    read=read_gltf,
    write=write_gltf,
    description="glTF 2.0, JSON with external (.bin) or embedded buffers",
    channels=frozenset({"rotation", "translation", "scale"}),
    skeleton=True,
    clips="many",
    interpolations=tuple(_gltf_write.METHOD_TO_GLTF),
    vector_interpolations=tuple(_gltf_write.VECTOR_TO_GLTF),
    codecs=("float32", "int16", "int8", "uint16", "uint8"),
    compressions=("meshopt",),
    keeps=_KEEPS,
    empty_clips=False,
    with_clips=True,
    companions=True,
    dropped=dropped,
    read_rig=rig_gltf,
)
GLB = dataclasses.replace(
    GLTF,
    name="glb",
    extensions=(".glb",),
    read=read_glb,
    read_rig=rig_glb,
    write=write_glb,
    description="glTF 2.0 binary (GLB)",
)
ROWS = (GLTF, GLB)
