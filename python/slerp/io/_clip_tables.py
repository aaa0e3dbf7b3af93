"""Clip tables for data work: a wide CSV, a JSON clip layout and ``.npz`` arrays.

These are three formats of their own (:data:`CLIP_FORMATS`, names in
:data:`slerp.options.FORMATS`), next to the per-track CSV and JSON of :mod:`slerp.io._table`:
those hold rotation tracks (one row per key, tracks in any number); these hold whole clips of
a skeleton. Lengths are metres in all three (a BVH's are converted with ``bvh_unit``,
:mod:`slerp.io._units`; the unit is stated in the file).

``"csv-wide"`` (extension ``.csv``, chosen by ``format=``; read back by its header)
    One row per frame, one column per joint and component. The header names them:
    ``time`` (seconds), then per joint ``<joint>.rotation.x`` … ``.w`` (the local rotation,
    x y z w), ``<joint>.translation.x[m]`` … ``.z[m]`` (the local translation, metres),
    ``<joint>.scale.x`` … ``.z`` (only when some joint of the clip scales) and, with
    ``world=True``, ``<joint>.position.x[m]`` … ``.z[m]`` (the world position, from
    :func:`slerp.forward_kinematics`). The frames are the clip's key times (all its channels'
    together; a BVH's frames). Joint names are quoted as the csv module quotes; a name may
    hold dots (the component is read from the right). The hierarchy is not in a table: read
    back, each joint is a root with its rotation, translation and scale channels (LINEAR /
    slerp on the frames); the world position columns are checked as numbers and kept in
    ``doc.source.positions`` (name → (M, 3)), since a clip holds local channels only.

``"json-clip"`` (extension ``.json``; read back by its ``"layout"``)
    The clips with their hierarchy, keys as they are (no sampling)::

        {"layout": "slerp-clip", "unit": "m",
         "skeleton": {"names": [...], "parents": [-1, 0, ...],
                      "translations": [[x, y, z], ...], "rotations": [[x, y, z, w], ...],
                      "scales": [[x, y, z], ...]},
         "clips": [{"name": "Walk", "channels": [
           {"joint": "hip", "path": "rotation", "interpolation": "slerp",
            "times": [...], "values": [[x, y, z, w], ...]},
           {"joint": "hip", "path": "translation", "interpolation": "linear", ...}]}]}

    ``interpolation`` is a :class:`slerp.Track` method for rotations (``"cubicspline"`` with
    ``in_tangents`` / ``out_tangents``; ``"lin_euler"`` with ``seq``; ``"bezier"`` with
    ``placement``), ``"step"`` / ``"linear"`` / ``"cubicspline"`` for translations and
    scales. ``source_unit`` says what a BVH's lengths were converted from. One channel per
    line; numbers in Python's shortest round-trip form, so a file slerp wrote reads back and
    writes again byte for byte.

``"npz"`` (extension ``.npz``)
    numpy arrays, loaded with ``np.load(path)`` (no pickle: ``allow_pickle=False`` works):
    ``names`` (J,) unicode, ``parents`` (J,) int64 (−1 for a root), ``offsets`` (J, 3) rest
    translations, ``rest_rotations`` (J, 4), ``rest_scales`` (J, 3), ``times`` (M,),
    ``rotations`` (M, J, 4) local, ``translations`` (M, J, 3) local, ``scales`` (M, J, 3),
    ``positions`` (M, J, 3) world, ``world_rotations`` (M, J, 4), and 0-d unicode arrays
    ``unit`` (``"m"``), ``clip`` (the clip's name) and, from a BVH, ``source_unit``. The
    frames are the clip's key times, as in the wide CSV. Read back: the skeleton, and per
    joint a rotation / translation / scale channel on the frames wherever the samples differ
    from the rest value (the world arrays are derived and not read). The zip members carry a
    fixed date, so the same clip gives the same bytes.

The readers are :mod:`slerp.io._clip_readers`. A wide CSV and an ``.npz`` hold one clip: a
document of several is written as one file per clip (``<stem>_<clip>.csv``, with a
:class:`FormatWarning` saying so) unless ``clip=`` picks one, as for BVH.

:func:`encode_positions` writes what ``slerp positions`` computes (a :class:`PositionTable`):
``.csv`` is a wide CSV of ``<joint>.position.*[m]`` columns, ``.json`` the layout
``{"layout": "slerp-positions", "unit": "m", "clip", "names", "parents", "times",
"positions"}``, ``.npz`` the arrays ``names``, ``parents``, ``times``, ``positions``,
``unit``, ``clip`` (and ``source_unit``). The readers refuse these (world positions are not
a clip) with a message saying so.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import re
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from slerp.clip import Channel, Clip
from slerp.io import formats
from slerp.io._model import (
    Document,
    FormatError,
    FormatWarning,
)
from slerp.io._units import describe, metres_per_unit
from slerp.options import CHANNEL_PATHS
from slerp.skeleton import Skeleton, forward_kinematics
from slerp.track import Track

if TYPE_CHECKING:
    pass

__all__ = [
    "CLIP_FORMATS",
    "PositionTable",
    "encode",
    "encode_positions",
    "metric_clips",
]

#: The formats of this module.
CLIP_FORMATS = ("csv-wide", "json-clip", "npz")
#: The ``"layout"`` of a JSON clip and of a JSON of positions.
JSON_CLIP = "slerp-clip"
JSON_POSITIONS = "slerp-positions"
_UNIT = "m"
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)
_WIDE_COL = re.compile(r"^(.*)\.(rotation|translation|scale|position)\.([xyzw])(\[m\])?$", re.S)
_COMPONENTS = {"rotation": "xyzw", "translation": "xyz", "scale": "xyz", "position": "xyz"}
_METRIC = ("translation", "position")


# --- clips in metres ------------------------------------------------------------------------


def _scaled_channel(c: Channel | Track, s: float) -> Channel:
    assert isinstance(c, Channel)  # translation channels are Channels
    a = None if c.in_tangents is None else c.in_tangents * s
    b = None if c.out_tangents is None else c.out_tangents * s
    return Channel(c.times, c.values * s, c.interpolation, in_tangents=a, out_tangents=b)


def metric_clips(doc: Document, bvh_unit: Any = None) -> tuple[list[Clip], str | None]:
    """``doc``'s clips with lengths in metres, and what a BVH's lengths were (``None`` for the
    formats that are metres already, :attr:`slerp.io.formats.Format.metres`: glTF, and these
    tables). A BVH's skeleton offsets and translation channels are multiplied by
    :func:`slerp.io._units.metres_per_unit` (``bvh_unit`` None: the document's,
    :attr:`Document.bvh_unit`, else ``"cm"``)."""
    if bvh_unit is None:
        bvh_unit = doc.bvh_unit if doc.bvh_unit is not None else "cm"
    clips = doc.clips
    row = formats.find(doc.format)
    if row is None or row.metres:
        metres_per_unit(bvh_unit)  # a bad unit is an error whatever the input
        return clips, None
    s = metres_per_unit(bvh_unit)
    out = []
    for c in clips:
        sk = c.skeleton
        msk = Skeleton(sk.names, sk.parents, sk.translations * s, sk.rotations, sk.scales)
        chans: dict[str, dict[str, Any]] = {p: {} for p in CHANNEL_PATHS}
        for (joint, path), ch in c.channels.items():
            chans[path][joint] = _scaled_channel(ch, s) if path == "translation" else ch
        out.append(Clip(msk, chans["rotation"], chans["translation"], chans["scale"], name=c.name))
    return out, describe(bvh_unit)


def choose_clips(clips: list[Clip], clip: str | None, path: Any) -> list[Clip]:
    """The clip named ``clip`` (all when ``None``); a name not there is an error listing
    the names."""
    if clip is None:
        if not clips:
            raise FormatError("the document has no clip to write", path)
        return clips
    chosen = [c for c in clips if c.name == clip]
    if not chosen:
        raise FormatError(f"no clip named {clip!r}; the clips are {[c.name for c in clips]}", path)
    return chosen[:1]


def key_times(clip: Clip) -> np.ndarray:
    """All of a clip's key times, sorted and once each (``[start]`` for a clip without
    channels: its rest pose)."""
    ts = [np.asarray(c.times, dtype=np.float64) for c in clip.channels.values()]
    if not ts:
        return np.array([clip.start])
    return np.unique(np.concatenate(ts))


@dataclasses.dataclass
class _Frames:
    clip: Clip
    times: np.ndarray
    rotations: np.ndarray
    translations: np.ndarray
    scales: np.ndarray
    world_rotations: np.ndarray
    positions: np.ndarray


def _frames(clip: Clip, times: np.ndarray, world: bool = True) -> _Frames:
    pose = clip.sample(times)
    if world:  # (forward kinematics refuses singular transforms, a joint scaled to 0)
        wr, wp = forward_kinematics(clip.skeleton, pose)
    else:
        wr = wp = np.zeros((len(times), 0))
    return _Frames(clip, times, pose.rotations, pose.translations, pose.scales, wr, wp)


def per_clip(out: Path, names: list[str], what: str) -> list[Path]:
    """One output per clip: ``out`` for one, ``<stem>_<clip>`` for several (warned)."""
    if len(names) == 1:
        return [out]
    used: set[str] = set()
    files = []
    for name in names:
        part = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name) or "clip"
        stem = f"{out.stem}_{part}"
        while stem in used:
            stem += "_"
        used.add(stem)
        files.append(out.with_name(stem + out.suffix))
    warnings.warn(
        FormatWarning(
            f"{what} holds one clip: wrote {len(files)} files, one per clip "
            f"({', '.join(p.name for p in files)}); clip= picks one"
        ),
        stacklevel=5,
    )
    return files


# --- writers --------------------------------------------------------------------------------


def _r(x: float) -> str:
    return repr(x)


def _header_csv(cols: list[str]) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(cols)
    return buf.getvalue()


def _check_names(names: tuple[str, ...] | list[str], what: str) -> None:
    for n in names:
        if any(c in n for c in "\r\n") or n != n.strip():
            raise FormatError(
                f"joint {n!r}: a {what} column name cannot hold a line break or start or end "
                f"with spaces"
            )


def wide_csv(
    names: tuple[str, ...] | list[str],
    times: np.ndarray,
    blocks: list[tuple[str, np.ndarray]],
) -> bytes:
    """A wide CSV: ``time``, then per joint the components of each ``(path, (M, J, n))``
    block, in the order given."""
    _check_names(names, "wide CSV")
    cols = ["time"]
    order = []
    for j, name in enumerate(names):
        for path, arr in blocks:
            unit = "[m]" if path in _METRIC else ""
            cols += [f"{name}.{path}.{c}{unit}" for c in _COMPONENTS[path]]
            order.append(arr[:, j, :])
    table = np.concatenate([times[:, None], *order], axis=1) if order else times[:, None]
    rows = [",".join(map(_r, row)) for row in table.tolist()]
    return (_header_csv(cols) + "\n".join(rows) + "\n").encode("utf-8", "backslashreplace")


def _npz(arrays: dict[str, np.ndarray]) -> bytes:
    import zipfile  # only here and in the reader: ``import slerp.io`` stays light

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, arr in arrays.items():
            info = zipfile.ZipInfo(name + ".npy", date_time=_ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            b = io.BytesIO()
            np.lib.format.write_array(b, np.asarray(arr, order="C"), allow_pickle=False)
            zf.writestr(info, b.getvalue())
    return buf.getvalue()


def _str(s: str) -> np.ndarray:
    return np.array(s, dtype=np.str_)


def _clip_npz(f: _Frames, source_unit: str | None) -> bytes:
    sk = f.clip.skeleton
    arrays = {
        "names": np.array(sk.names, dtype=np.str_),
        "parents": np.asarray(sk.parents, dtype=np.int64),
        "offsets": sk.translations,
        "rest_rotations": sk.rotations,
        "rest_scales": sk.scales,
        "times": f.times,
        "rotations": f.rotations,
        "translations": f.translations,
        "scales": f.scales,
        "positions": f.positions,
        "world_rotations": f.world_rotations,
        "unit": _str(_UNIT),
        "clip": _str(f.clip.name),
    }
    if source_unit is not None:
        arrays["source_unit"] = _str(source_unit)
    return _npz(arrays)


def _clip_wide(f: _Frames, world: bool) -> bytes:
    sk = f.clip.skeleton
    blocks: list[tuple[str, np.ndarray]] = [
        ("rotation", f.rotations),
        ("translation", f.translations),
    ]
    scaled = any(p == "scale" for _, p in f.clip.channels) or bool(np.any(sk.scales != 1))
    if scaled:
        blocks.append(("scale", f.scales))
    if world:
        blocks.append(("position", f.positions))
    return wide_csv(sk.names, f.times, blocks)


def _nums(a: np.ndarray) -> Any:
    return np.asarray(a, dtype=np.float64).tolist()


def _dump(x: Any) -> str:
    return json.dumps(x, ensure_ascii=False, separators=(", ", ": "), allow_nan=False)


def _channel_json(joint: str, path: str, c: Channel | Track) -> dict[str, Any]:
    d: dict[str, Any] = {"joint": joint, "path": path}
    if isinstance(c, Track):
        d["interpolation"] = c.method
        seq = getattr(c, "_seq", None)
        if seq:
            d["seq"] = seq
        if c.placement is not None:
            d["placement"] = c.placement
        values, a, b = c.rotations, c.in_tangents, c.out_tangents
    else:
        default = "slerp" if path == "rotation" else "linear"
        d["interpolation"] = c.interpolation or default
        values, a, b = c.values, c.in_tangents, c.out_tangents
    d["times"] = _nums(c.times)
    d["values"] = _nums(values)
    if a is not None and b is not None:
        d["in_tangents"] = _nums(a)
        d["out_tangents"] = _nums(b)
    return d


def _clip_json(clips: list[Clip], source_unit: str | None) -> bytes:
    sk = clips[0].skeleton
    top: dict[str, Any] = {"layout": JSON_CLIP, "unit": _UNIT}
    if source_unit is not None:
        top["source_unit"] = source_unit
    skel = {
        "names": list(sk.names),
        "parents": [int(p) for p in sk.parents],
        "translations": _nums(sk.translations),
        "rotations": _nums(sk.rotations),
        "scales": _nums(sk.scales),
    }
    head = _dump(top)[:-1]
    lines = [head + ",", ' "skeleton": ' + _dump(skel) + ",", ' "clips": [']
    for i, c in enumerate(clips):
        chans = [_dump(_channel_json(j, p, ch)) for (j, p), ch in c.channels.items()]
        body = ",\n".join("   " + s for s in chans)
        end = "]}" + ("," if i + 1 < len(clips) else "")
        if chans:
            lines.append(f'  {{"name": {_dump(c.name)}, "channels": [\n{body}\n  {end}')
        else:
            lines.append(f'  {{"name": {_dump(c.name)}, "channels": [{end}')
    lines.append(" ]}")
    return ("\n".join(lines) + "\n").encode("utf-8", "backslashreplace")


def encode(
    doc: Document,
    out: Path,
    fmt: str,
    *,
    bvh_unit: Any,
    clip: str | None,
    world: bool,
) -> list[tuple[Path, bytes]]:
    """The file(s) of ``doc`` in the clip table ``fmt`` (see the module's description;
    ``world`` applies to a wide CSV, :func:`slerp.io.encode` refuses it for the others)."""
    clips, source_unit = metric_clips(doc, bvh_unit)
    chosen = choose_clips(clips, clip, doc.path)
    if fmt == "json-clip":
        skeletons = {id(c.skeleton) for c in chosen}
        if len(skeletons) > 1:
            raise FormatError(
                "a JSON clip holds one skeleton; these clips have several (tracks without "
                "joints): pick one with clip=",
                doc.path,
            )
        return [(out, _clip_json(chosen, source_unit))]
    what = "a wide CSV" if fmt == "csv-wide" else "an .npz"
    files = []
    for p, c in zip(per_clip(out, [c.name for c in chosen], what), chosen):
        f = _frames(c, key_times(c), fmt == "npz" or world)
        files.append((p, _clip_npz(f, source_unit) if fmt == "npz" else _clip_wide(f, world)))
    return files


@dataclasses.dataclass
class PositionTable:
    """World joint positions per frame (keypoints): what ``slerp positions`` writes.

    Attributes
    ----------
    names : list of str
        The joints, in skeleton order.
    parents : ndarray of int64, shape (J,)
        Each joint's nearest ancestor among ``names`` (its index there), −1 for none.
    times : ndarray, shape (M,)
        Seconds.
    positions : ndarray, shape (M, J, 3)
        World positions in ``unit``.
    clip : str
        The clip's name.
    unit : str
        ``"m"``.
    source_unit : str or None
        What a BVH's lengths were converted from (``"cm (0.01 m per BVH unit)"``).
    """

    names: list[str]
    parents: np.ndarray
    times: np.ndarray
    positions: np.ndarray
    clip: str
    unit: str = _UNIT
    source_unit: str | None = None


def encode_positions(out: Path, table: PositionTable, fmt: str) -> bytes:
    """The bytes of ``table`` as ``fmt`` (``"csv"``, ``"json"`` or ``"npz"``)."""
    t = table
    pos = np.asarray(t.positions, dtype=np.float64)
    times = np.asarray(t.times, dtype=np.float64)
    if pos.shape != (times.shape[0], len(t.names), 3):
        raise FormatError(
            f"positions must have shape (frames, joints, 3) = ({times.shape[0]}, "
            f"{len(t.names)}, 3), got {pos.shape}"
        )
    if not np.all(np.isfinite(pos)):
        raise FormatError("positions hold NaN or infinity")
    if fmt == "csv":
        return wide_csv(t.names, times, [("position", pos)])
    parents = np.asarray(t.parents, dtype=np.int64)
    if fmt == "npz":
        arrays = {
            "names": np.array(t.names, dtype=np.str_),
            "parents": parents,
            "times": times,
            "positions": pos,
            "unit": _str(t.unit),
            "clip": _str(t.clip),
        }
        if t.source_unit is not None:
            arrays["source_unit"] = _str(t.source_unit)
        return _npz(arrays)
    if fmt != "json":
        raise FormatError(f"positions are written as csv, json or npz, not {fmt}", out)
    top: dict[str, Any] = {"layout": JSON_POSITIONS, "unit": t.unit, "clip": t.clip}
    if t.source_unit is not None:
        top["source_unit"] = t.source_unit
    lines = [_dump(top)[:-1] + ","]
    lines.append(' "names": ' + _dump(list(t.names)) + ",")
    lines.append(' "parents": ' + _dump([int(p) for p in parents]) + ",")
    lines.append(' "times": ' + _dump(times.tolist()) + ",")
    frames = [_dump(f) for f in pos.tolist()]
    lines.append(' "positions": [\n  ' + ",\n  ".join(frames) + "]}")
    return ("\n".join(lines) + "\n").encode("utf-8", "backslashreplace")
