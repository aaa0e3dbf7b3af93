"""Skeletons into files: the node hierarchy a glTF gets from a BVH document.

A BVH document written as glTF becomes one node per skeleton joint (End Sites included), each
with its ``children``, its ``OFFSET`` as rest ``translation`` (in metres: times the metres per
BVH unit, :mod:`slerp.io._units`) and, in ``extras.bvh``, what the BVH said about it — a
joint's ``channels`` in file order (so BVH → glTF → BVH restores every joint's channel
order), ``end_site: true`` for an End Site; the scene's nodes are the roots. The rotation
tracks animate their joints' nodes; position channels become ``translation`` channels (each
axis without a channel keeps the ``OFFSET``, see :mod:`slerp.io._clips`), LINEAR, float32.

A clip table (:mod:`slerp.io._clip_tables`, lengths in metres already) gets the same
hierarchy from its skeleton (``metres`` 1), with no ``extras.bvh`` (the tables hold no BVH
channel order); its clips' translation and scale channels are written as they are.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from slerp.io._bvh import bvh_name, check_depth
from slerp.io._clips import _bvh_translation
from slerp.io._model import Document, FormatError, FormatWarning, unique_names

__all__ = [
    "bvh_channels",
    "bvh_translations",
    "clip_bvh",
    "frame_grid",
    "hierarchy_nodes",
    "write_bvh",
]


def bvh_channels(doc: Document) -> dict[str, list[str]]:
    """Joint name (as in ``doc.skeleton``) → the BVH joint's channels, in file order."""
    src = doc.source
    joints = getattr(src, "joints", None)
    if not joints:
        return {}
    names = unique_names([j.name for j in joints])
    return {n: list(j.channels) for n, j in zip(names, joints)}


def bvh_translations(doc: Document, pt: Any) -> np.ndarray:
    """The (K, 3) local translations of a BVH position track, in the file's unit."""
    sk = doc.skeleton
    return _bvh_translation(pt, sk.translations[sk.index(pt.joint)]).values


def _num(v: np.ndarray) -> list[float]:
    return [float(x) for x in v]


def hierarchy_nodes(
    doc: Document, nodes: list[dict[str, Any]], scene: dict[str, Any], metres: float
) -> dict[str, int]:
    """Append ``doc.skeleton``'s joints to ``nodes`` (roots to ``scene``), return name → node."""
    sk = doc.skeleton
    chans = bvh_channels(doc)
    by_name: dict[str, int] = {}
    for k, name in enumerate(sk.names):
        nd: dict[str, Any] = {"name": name}
        t = sk.translations[k] * metres
        if np.any(t != 0):
            nd["translation"] = _num(t)
        if np.any(sk.rotations[k] != [0, 0, 0, 1]):
            nd["rotation"] = _num(sk.rotations[k])
        if np.any(sk.scales[k] != 1):
            nd["scale"] = _num(sk.scales[k])
        if name in chans:
            nd["extras"] = {"bvh": {"channels": chans[name]}}
        elif doc.format == "bvh":  # a BVH joint without channels is an End Site
            nd["extras"] = {"bvh": {"end_site": True}}
        by_name[name] = len(nodes)
        nodes.append(nd)
        p = int(sk.parents[k])
        if p < 0:
            scene.setdefault("nodes", []).append(by_name[name])
        else:
            nodes[by_name[sk.names[p]]].setdefault("children", []).append(by_name[name])
    return by_name


# --- glTF (a document with a skeleton) -> BVH -----------------------------------------------

#: The channel order of a joint that did not come from a BVH (and no ``euler=`` says): ZXY,
#: the order most BVH files use (Biovision's own, MotionBuilder's, Blender's default).
DEFAULT_BVH_ORDER = "ZXY"


def _node_extras(doc: Document, joint: str) -> dict[str, Any]:
    src = doc.source
    n = getattr(src, "joint_nodes", {}).get(joint)
    if n is None:
        return {}
    ex = src.json["nodes"][n].get("extras")
    bvh = ex.get("bvh") if isinstance(ex, dict) else None
    return bvh if isinstance(bvh, dict) else {}


def _even_step(ts: np.ndarray) -> float | None:
    """The step of an evenly spaced grid from 0 that holds every time of ``ts`` (sorted, at
    least two; float32 key times are rounded), or None."""
    d = float(np.min(np.diff(ts)))
    if ts[-1] > 0:  # the step that fits the whole span (float32 key times are rounded)
        d = float(ts[-1]) / max(1, round(float(ts[-1]) / d))
    fps = round(1.0 / d)

    def fits(step: float) -> bool:
        k = ts / step
        return bool(np.all(np.abs(k - np.round(k)) <= 1e-3))

    if fps > 0 and abs(fps * d - 1.0) < 1e-5 and fits(1.0 / fps):
        d = 1.0 / fps  # a whole frame rate: 1/24 rather than its float32 rounding
    return d if fits(d) else None


def frame_grid(ts: np.ndarray, name: str, where: Any) -> tuple[float, int]:
    """The frame time and frame count of a BVH holding key times ``ts`` (sorted, unique):
    all on one evenly spaced grid from 0; or all but the last, which lies less than a frame
    after the one before (the end a resample adds, :meth:`slerp.Clip.resample`): then the grid
    runs one frame past it, and that frame holds the end pose (glTF's clamp after the last
    key, so every frame is still the clip at that time)."""
    if ts.size < 2:
        return 1.0, 1
    d = _even_step(ts)
    # the end off the grid of the others: their grid (a finer one holding the end too, such
    # as 1/120 s for a 30 fps grid ending 1/120 s after a frame, is not what was meant)
    dt = _even_step(ts[:-1]) if ts.size > 2 else None
    if dt is not None and ts[-1] - ts[-2] < dt and (d is None or dt > d * (1 + 1e-9)):
        return dt, int(np.round(ts[-2] / dt)) + 2
    if d is not None:
        return d, int(np.round(ts[-1] / d)) + 1
    raise FormatError(
        f"clip {name!r}: its key times do not lie on one evenly spaced frame grid "
        f"(smallest step {float(np.min(np.diff(ts))):g} s), which a BVH needs: resample first "
        f"(slerp resample --fps)",
        where,
    )


def _grid_step(clip: Any, where: str) -> tuple[float, int]:
    """The frame time and count of a clip's BVH (:func:`frame_grid` of all its key times; a
    clip without channels is one frame, its rest pose)."""
    times = [np.asarray(c.times) for c in clip.channels.values()]
    ts = np.unique(np.concatenate(times)) if times else np.zeros(1)
    return frame_grid(ts, clip.name, where)


def _join(v: Any) -> str:
    return " ".join(_fmt(float(x)) for x in v)


def _fmt(x: float) -> str:
    s = f"{x:.9f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "", "-") else s


def clip_bvh(
    doc: Document, clip: Any, euler: Any, metres: float, where: str
) -> tuple[bytes, list[str]]:
    """One clip as BVH text: joints in the skeleton's hierarchy, OFFSET the rest translation
    (in BVH units), a varying translation as position channels, the local rotation (rest
    rotation folded in) as three rotation channels per joint, End Sites where a glTF node
    says it was one (``extras.bvh.end_site``). The frames are the clip sampled on its frame
    grid (:func:`frame_grid`). Returns the bytes and the warnings."""
    from slerp.io._euler import continuous_euler

    sk = clip.skeleton
    ft, n = _grid_step(clip, where)
    ts = np.arange(n) * ft
    pose = clip.sample(ts)
    notes: list[str] = []
    if not clip.channels:
        notes.append(f"clip {clip.name!r} has no channels: written as one frame, the rest pose")
    scaled = [sk.names[j] for j in range(len(sk)) if np.any(np.abs(pose.scales[:, j] - 1) > 1e-9)]
    if scaled:
        notes.append(
            f"clip {clip.name!r}: BVH has no scale: dropped the scales of joint(s) "
            f"{', '.join(scaled[:10])}{' …' if len(scaled) > 10 else ''}"
        )
    kids: dict[int, list[int]] = {}
    for j, p in enumerate(sk.parents):
        kids.setdefault(int(p), []).append(j)
    end_sites = {
        j
        for j in range(len(sk))
        if _node_extras(doc, sk.names[j]).get("end_site")
        and not kids.get(j)
        and clip.channel(j, "rotation") is None
    }
    check_depth(sk.parents, sk.names, end_sites, where)  # before anything is written
    names = [bvh_name(n) for n in sk.names]
    renamed = [f"{a!r} as {b!r}" for a, b in zip(sk.names, names) if a != b]
    if renamed:
        notes.append(
            f"clip {clip.name!r}: a BVH joint name is one line of text: wrote "
            f"{', '.join(renamed[:10])}{' …' if len(renamed) > 10 else ''}"
        )
    lines = ["HIERARCHY"]
    cols: list[np.ndarray] = []

    def order_of(name: str, ex: dict[str, Any]) -> tuple[list[str], str]:
        orig = ex.get("channels")
        if isinstance(euler, str):
            seq = euler
        elif isinstance(euler, dict) and name in euler:
            seq = euler[name]
        elif isinstance(orig, list) and all(isinstance(c, str) for c in orig):
            seq = "".join(c[0].upper() for c in orig if c.lower().endswith("rotation"))
        else:
            seq = DEFAULT_BVH_ORDER
        pos = []
        if isinstance(orig, list):
            pos = [c for c in orig if isinstance(c, str) and c.lower().endswith("position")]
        return pos, seq.upper()

    def joint(j: int, depth: int) -> None:
        name = sk.names[j]
        ind = "  " * depth
        ex = _node_extras(doc, name)
        t = pose.translations[:, j] / metres
        has_rot = clip.channel(j, "rotation") is not None
        if ex.get("end_site") and not kids.get(j) and not has_rot:
            lines.extend([f"{ind}End Site", f"{ind}{{", f"{ind}  OFFSET " + _join(t[0])])
            lines.append(f"{ind}}}")
            return
        kw = "ROOT" if sk.parents[j] < 0 else "JOINT"
        pos, seq = order_of(name, ex)
        if not pos and np.any(t != t[0]):
            pos = ["Xposition", "Yposition", "Zposition"]
        offset = sk.translations[j] / metres if pos else t[0]
        chans = pos + [f"{a}rotation" for a in seq]
        lines.extend([f"{ind}{kw} {names[j]}", f"{ind}{{", f"{ind}  OFFSET " + _join(offset)])
        lines.append(f"{ind}  CHANNELS {len(chans)} " + " ".join(chans))
        for c in pos:
            cols.append(t[:, "xyz".index(c[0].lower())])
        ang = continuous_euler(pose.rotations[:, j], seq, True)
        cols.extend(ang.T)
        for kid in kids.get(j, []):
            joint(kid, depth + 1)
        lines.append(f"{ind}}}")

    for r in kids.get(-1, []):
        joint(r, 0)
    lines += ["MOTION", f"Frames: {n}", f"Frame Time: {ft:.10g}"]
    table = np.stack(cols, axis=1) if cols else np.zeros((n, 0))
    lines += [" ".join(map(_fmt, row)) for row in table]
    return ("\n".join(lines) + "\n").encode("utf-8"), notes


def _file_part(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name) or "clip"


def write_bvh(
    doc: Document, out: Any, euler: Any, metres: float, unit_text: str, clip: str | None
) -> list[tuple[Any, bytes]]:
    """BVH file(s) of a glTF document with a skeleton: the clip named ``clip``, the one clip,
    or one file per clip (``<stem>_<clip name>.bvh``, with a :class:`FormatWarning` saying
    so). Lengths are divided by ``metres`` (metres per BVH unit)."""
    import warnings

    clips = doc.clips
    if clip is not None:
        chosen = [c for c in clips if c.name == clip]
        if not chosen:
            raise FormatError(
                f"no clip named {clip!r}; the clips are {[c.name for c in clips]}", doc.path
            )
    else:
        chosen = clips
    if not chosen:
        raise FormatError("the document has no clip to write as BVH", doc.path)
    notes: list[str] = []
    files = []
    if len(chosen) == 1:
        data, w = clip_bvh(doc, chosen[0], euler, metres, str(out))
        files.append((out, data))
        notes += w
    else:
        used: set[str] = set()
        for c in chosen:
            stem = f"{out.stem}_{_file_part(c.name)}"
            while stem in used:
                stem += "_"
            used.add(stem)
            p = out.with_name(stem + out.suffix)
            data, w = clip_bvh(doc, c, euler, metres, str(p))
            files.append((p, data))
            notes += w
        notes.insert(
            0,
            f"a BVH holds one clip: wrote {len(files)} files, one per clip "
            f"({', '.join(p.name for p, _ in files)}), lengths in {unit_text}; clip= picks one",
        )
    for msg in notes:
        warnings.warn(FormatWarning(msg), stacklevel=4)
    return files


#: The formats whose documents hold lengths in metres and a skeleton: glTF, and the clip
#: tables (:mod:`slerp.io._clip_tables`).
_METRES = ("gltf", "glb", "json-clip", "npz", "csv-wide")


def writes_skeleton(doc: Document, tracks: Any) -> bool:
    """Whether a BVH of ``doc`` is written from its clips (a glTF or clip-table document whose
    skeleton is a hierarchy, written whole) rather than from its rotation tracks alone."""
    sk = doc.skeleton
    if doc.format not in _METRES or sk is None or not np.any(sk.parents >= 0):
        return False
    return tracks is None or {id(t) for t in tracks} == {id(t) for t in doc.tracks}


def drop_bvh_extras(doc: Document) -> None:
    """Take ``extras.bvh`` off the nodes of ``doc``'s glTF (a BVH's hierarchy, as
    :func:`slerp.io.write` made it), in place; an emptied ``extras`` goes too."""
    gl = getattr(doc.source, "json", None)
    for nd in gl.get("nodes", []) if isinstance(gl, dict) else []:
        ex = nd.get("extras") if isinstance(nd, dict) else None
        if isinstance(ex, dict) and "bvh" in ex:
            del ex["bvh"]
            if not ex:
                del nd["extras"]
