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

The other way, a document in metres with a skeleton (glTF, a clip table, clips made in code)
is written as BVH by clips (:func:`write_bvh`), each on its frame grid (:func:`frame_grid`):
the frame step is the least-squares fit of ``t_k = n_k · step`` over every key (frame numbers
from the steps between keys), so float32 key times (a glTF's) within their precision of the
grid are on it, whatever the take's length; a frame with a key is sampled at that key's own
time. A clip whose keys lie on no grid (Fox's Run skips 4.8 frames once) is sampled at its
own rate (:func:`own_rate`) and the largest change of a joint's world position that makes
(:func:`largest_change`: the clip against its frames played linearly, at its keys and
between frames) is reported; a file of several clips writes every clip it can and names the
others.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from slerp.io import formats
from slerp.io._bvh import bvh_name, check_depth
from slerp.io._clips import _bvh_translation
from slerp.io._model import Document, FormatError, FormatWarning, unique_names

__all__ = [
    "bvh_channels",
    "bvh_translations",
    "clip_bvh",
    "frame_grid",
    "largest_change",
    "own_rate",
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


def _grid_tolerance(ts: np.ndarray, step: float) -> np.ndarray:
    """How far each time may lie from its grid time: a thousandth of a frame, or the time's
    float32 spacing (a glTF stores key times as float32: each is within half a spacing of
    its grid time, the grid time itself within half a spacing of its float32)."""
    ulp32 = np.spacing(np.abs(ts).astype(np.float32)).astype(np.float64)
    tol: np.ndarray = np.maximum(1e-3 * step, ulp32)
    return tol


def _even_step(ts: np.ndarray) -> float | None:
    """The step of an evenly spaced grid from 0 that holds every time of ``ts`` (sorted, at
    least two) within the stored precision (:func:`_grid_tolerance`), or None.

    Each key's frame number comes from the steps between keys (each a small multiple of the
    smallest, so the smallest step's own float32 error never accumulates), and the step is
    the least-squares fit of ``t_k = n_k · step`` over all keys: for keys on every frame
    from 0, the span over the key count. A whole frame rate within that precision (1/24
    rather than its float32 rounding) is preferred."""
    d = np.diff(ts)
    d0 = float(np.min(d))
    if not d0 > 0:
        return None
    first = float(np.round(ts[0] / d0))
    if abs(ts[0] - first * d0) > 1e-3 * d0 + float(np.spacing(np.float32(abs(ts[0])))):
        return None  # the first key is off the grid from 0 (BVH frames start at 0)
    m = np.round(d / d0)
    if np.any(m < 1) or float(np.max(m)) > 1e6:
        return None
    k = first + np.concatenate([[0.0], np.cumsum(m)])
    step = float(np.dot(k, ts) / np.dot(k, k)) if np.any(k) else d0

    def fits(st: float) -> bool:
        return bool(
            np.array_equal(np.round(ts / st), k)
            and np.all(np.abs(ts - k * st) <= _grid_tolerance(ts, st))
        )

    if not fits(step):
        return None
    fps = round(1.0 / step)
    if fps > 0 and abs(fps * step - 1.0) < 1e-5 and fits(1.0 / fps):
        return 1.0 / fps  # a whole frame rate: 1/24 rather than its float32 rounding
    return step


def frame_grid(ts: np.ndarray, name: str, where: Any) -> tuple[float, int]:
    """The frame time and frame count of a BVH holding key times ``ts`` (sorted, unique):
    all on one evenly spaced grid from 0 (within the stored precision, :func:`_even_step`);
    or all but the last, which lies less than a frame after the one before (the end a
    resample adds, :meth:`slerp.Clip.resample`): then the grid runs one frame past it, and
    that frame holds the end pose (glTF's clamp after the last key, so every frame is still
    the clip at that time). Keys on no grid: a :class:`OffGridError`."""
    if ts[0] < 0:
        raise FormatError(
            f"clip {name!r} starts at {float(ts[0]):g} s, before 0 s, where a BVH's frames "
            f"start: shift its times first",
            where,
        )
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
    raise OffGridError(
        f"clip {name!r}: its key times do not lie on one evenly spaced frame grid "
        f"(smallest step {float(np.min(np.diff(ts))):g} s), which a BVH needs: resample first "
        f"(slerp resample --fps)",
        where,
    )


class OffGridError(FormatError):
    """Key times on no evenly spaced frame grid (:func:`frame_grid`)."""


def own_rate(ts: np.ndarray) -> float:
    """The frame rate of keys on no grid: of their most common step (the median), as a whole
    number of frames per second where it is within 1e-3 of one."""
    d = np.diff(ts)
    med = float(np.median(d)) if d.size else 1.0 / 30
    fps = 1.0 / med
    return float(round(fps)) if round(fps) > 0 and abs(fps - round(fps)) < 1e-3 * fps else fps


def sampled_grid(end: float, fps: float) -> tuple[float, int]:
    """The frame time and count of a grid at ``fps`` from 0 reaching ``end`` (a last frame
    past it holds the end pose, glTF's clamp)."""
    ft = 1.0 / fps
    n = int(np.ceil(end / ft - 1e-3)) + 1
    return ft, max(n, 1)


def played(clip: Any, grid: np.ndarray) -> Any:
    """The clip a BVH of ``clip``'s samples on ``grid`` plays: every channel's samples
    there, rotations slerped and translations and scales linear between them."""
    from slerp.clip import Channel, Clip

    pose = clip.sample(grid)
    sk = clip.skeleton
    chans: dict[str, dict[str, Channel]] = {"rotation": {}, "translation": {}, "scale": {}}
    of = {"rotation": pose.rotations, "translation": pose.translations, "scale": pose.scales}
    for joint, path in clip.channels:
        chans[path][joint] = Channel(grid, of[path][:, sk.index(joint)])
    return Clip(sk, chans["rotation"], chans["translation"], chans["scale"], name=clip.name)


def largest_change(clip: Any, grid: np.ndarray) -> tuple[float, str, float]:
    """The largest world-position change of a joint (distance, joint, time) between ``clip``
    and its samples on ``grid`` played linearly (a BVH's frames), over the clip's key times
    and the grid's midpoints."""
    from slerp.skeleton import forward_kinematics

    keys = [np.asarray(c.times) for c in clip.channels.values()]
    mids = (grid[:-1] + grid[1:]) / 2
    ts = np.unique(np.concatenate([*keys, mids, grid]))
    ts = ts[(ts >= 0) & (ts <= grid[-1])]
    sampled = played(clip, grid)
    worst, joint, when = 0.0, "", 0.0
    for lo in range(0, ts.size, 4096):
        t = ts[lo : lo + 4096]
        _, a = forward_kinematics(clip.skeleton, clip.sample(t))
        _, b = forward_kinematics(clip.skeleton, sampled.sample(t))
        dist = np.linalg.norm(np.asarray(a) - np.asarray(b), axis=-1)
        i, j = np.unravel_index(int(np.argmax(dist)), dist.shape)
        if dist[i, j] > worst:
            worst, joint, when = float(dist[i, j]), clip.skeleton.names[j], float(t[i])
    return worst, joint, when


def _key_times(clip: Any) -> np.ndarray:
    times = [np.asarray(c.times) for c in clip.channels.values()]
    return np.unique(np.concatenate(times)) if times else np.zeros(1)


def _grid_step(
    clip: Any, where: str, notes: list[str], fps: float | None = None
) -> tuple[float, int, bool]:
    """The frame time and count of a clip's BVH (:func:`frame_grid` of all its key times; a
    clip without channels is one frame, its rest pose), and whether the keys are on it. Keys
    on no grid: the grid of ``fps`` or the clip's own rate (:func:`own_rate`), the change that
    sampling makes (the largest of a joint's world position, :func:`largest_change`) in
    ``notes``."""
    ts = _key_times(clip)
    try:
        return (*frame_grid(ts, clip.name, where), True)
    except OffGridError:
        pass
    rate = own_rate(ts) if fps is None else float(fps)
    ft, n = sampled_grid(float(ts[-1]), rate)
    err, joint, when = largest_change(clip, np.arange(n) * ft)
    notes.append(
        f"clip {clip.name!r}: its key times lie on no evenly spaced frame grid (smallest step "
        f"{float(np.min(np.diff(ts))):g} s, largest {float(np.max(np.diff(ts))):g} s): sampled "
        f"at {rate:g} fps ({'its own rate' if fps is None else 'fps='}), {n} frames; the largest "
        f"change of a joint's world "
        f"position is {err:.4g} m (joint {joint!r} at {when:.6g} s)"
    )
    return ft, n, False


def _join(v: Any) -> str:
    return " ".join(_fmt(float(x)) for x in v)


def _fmt(x: float) -> str:
    s = f"{x:.9f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "", "-") else s


def clip_bvh(
    doc: Document, clip: Any, euler: Any, metres: float, where: str, fps: float | None = None
) -> tuple[bytes, list[str]]:
    """One clip as BVH text: joints in the skeleton's hierarchy, OFFSET the rest translation
    (in BVH units), a varying translation as position channels, the local rotation (rest
    rotation folded in) as three rotation channels per joint, End Sites where a glTF node
    says it was one (``extras.bvh.end_site``). The frames are the clip sampled on its frame
    grid (:func:`frame_grid`). Returns the bytes and the warnings."""
    from slerp.io._euler import continuous_euler

    sk = clip.skeleton
    notes: list[str] = []
    ft, n, on_grid = _grid_step(clip, where, notes, fps)
    ts = np.arange(n) * ft
    if on_grid:
        # a frame with a key is sampled at the key's own time (float32 in a glTF, within the
        # grid's precision of k · ft but not equal): the key itself, not the curve a hair away
        keys = _key_times(clip)
        k = np.round(keys / ft).astype(np.int64)
        ok = (k >= 0) & (k < n) & (np.abs(keys - k * ft) <= _grid_tolerance(keys, ft))
        ts[k[ok]] = keys[ok]  # (an end a resample added off the grid is not a frame's key)
    pose = clip.sample(ts)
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
    doc: Document,
    out: Any,
    euler: Any,
    metres: float,
    unit_text: str,
    clip: str | None,
    fps: float | None = None,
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
        data, w = clip_bvh(doc, chosen[0], euler, metres, str(out), fps)
        files.append((out, data))
        notes += w
    else:  # every clip that can be written (one that cannot is named, not a stop to all)
        used: set[str] = set()
        failed: list[tuple[str, FormatError]] = []
        for c in chosen:
            stem = f"{out.stem}_{_file_part(c.name)}"
            while stem in used:
                stem += "_"
            used.add(stem)
            p = out.with_name(stem + out.suffix)
            try:
                data, w = clip_bvh(doc, c, euler, metres, str(p), fps)
            except FormatError as err:
                failed.append((c.name, err))
                continue
            files.append((p, data))
            notes += w
        if not files:
            raise failed[0][1]
        notes.insert(
            0,
            f"a BVH holds one clip: wrote {len(files)} files, one per clip "
            f"({', '.join(p.name for p, _ in files)}), lengths in {unit_text}; clip= picks one",
        )
        for name, why in failed:
            notes.append(f"clip {name!r} is not written: {why.detail}")
    for msg in notes:
        warnings.warn(FormatWarning(msg), stacklevel=4)
    return files


def writes_skeleton(doc: Document, tracks: Any) -> bool:
    """Whether a BVH of ``doc`` is written from its clips (a document of a format in metres —
    glTF, a clip table, clips made in code — whose skeleton is a hierarchy, written whole)
    rather than from its rotation tracks alone."""
    sk = doc.skeleton
    row = formats.find(doc.format)
    if row is None or not row.metres or sk is None or not np.any(sk.parents >= 0):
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
