"""The channels a glTF's nodes already hold (issue 27: a channel costs its accessors' JSON
as well as its keys): :func:`drop_held` leaves out the channels that hold their joint's rest
value throughout, :func:`fold_constants` moves a constant channel's value into its node (a
file made here from a BVH, whose nodes hold no rest pose of their own) and leaves the
channel out.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from slerp.clip import Channel, Clip
from slerp.io import Document
from slerp.io._gltf_write import short32
from slerp.options import CHANNEL_PATHS
from slerp.track import Track

__all__ = ["drop_held", "fold_constants", "unfold"]


def _held(ch: Channel | Track, rest: np.ndarray, rotation: bool) -> bool:
    """Whether channel ``ch`` holds its joint's rest value ``rest`` at every key (to 1e-12;
    a rotation as q or -q), tangents (if any) zero: the file's node already holds it."""
    if isinstance(ch, Track):
        vals = np.asarray(ch.rotations, dtype=np.float64)
        tans = [
            np.asarray(x)
            for x in (getattr(ch, "in_tangents", None), getattr(ch, "out_tangents", None))
            if x is not None
        ]
    else:
        vals = np.asarray(ch.values, dtype=np.float64)
        tans = [np.asarray(x) for x in (ch.in_tangents, ch.out_tangents) if x is not None]
    if any(np.abs(t).max() > 1e-12 for t in tans if t.size):
        return False
    d = np.abs(vals - rest).max(axis=1)
    if rotation:
        d = np.minimum(d, np.abs(vals + rest).max(axis=1))
    return bool(d.max() <= 1e-12)


def drop_held(clip: Clip) -> tuple[Clip, set[tuple[str, str]]]:
    """``clip`` without the channels that hold their joint's rest value throughout
    (:func:`_held`), so that a glTF leaves them out (its node holds the value), and those
    (joint, path); at least one channel is kept (a glTF animation needs one)."""
    sk = clip.skeleton
    rest = {"rotation": sk.rotations, "translation": sk.translations, "scale": sk.scales}
    keep: dict[str, dict[str, Channel | Track]] = {p: {} for p in CHANNEL_PATHS}
    held = []
    for (joint, path), ch in clip.channels.items():
        if _held(ch, np.asarray(rest[path])[sk.index(joint)], path == "rotation"):
            held.append((joint, path, ch))
        else:
            keep[path][joint] = ch
    if not held:
        return clip, set()
    if not any(keep.values()):
        joint, path, ch = held.pop(0)
        keep[path][joint] = ch
    clip = Clip(sk, keep["rotation"], keep["translation"], keep["scale"], name=clip.name)
    return clip, {(j, p) for j, p, _ in held}


def _constant(ch: Channel | Track) -> np.ndarray | None:
    """The one value channel ``ch`` holds at every key (to 1e-12, tangents zero), or None."""
    vals = np.asarray(ch.rotations if isinstance(ch, Track) else ch.values, dtype=np.float64)
    if not len(vals) or not _held(ch, vals[0], False):
        return None
    first: np.ndarray = vals[0]
    return first


def fold_constants(
    doc: Document, clip: Clip
) -> tuple[Clip, set[tuple[str, str]], list[tuple[dict[str, Any], str, Any]]]:
    """``clip`` without its constant channels (every key one value, :func:`_constant`), each
    value written into its joint's node of ``doc``'s glTF (``rotation`` / ``translation`` /
    ``scale``), in place: the file then plays the same pose with no channel, accessor or key
    for it. ``(clip, the (joint, path) folded, undo)``: :func:`unfold` puts the nodes back.
    For a document of one clip whose glTF was made from a BVH (its nodes' rest values are the
    BVH's offsets and no other animation reads them); a node with a ``matrix`` keeps its
    channel; at least one channel stays (a glTF animation needs one)."""
    gl = getattr(doc.source, "json", None)
    nodes = gl.get("nodes") if isinstance(gl, dict) else None
    where = getattr(doc.source, "joint_nodes", None)
    if not isinstance(nodes, list) or not isinstance(where, dict):
        return clip, set(), []
    keep: dict[str, dict[str | int, Channel | Track]] = {p: {} for p in CHANNEL_PATHS}
    folded: set[tuple[str, str]] = set()
    undo: list[tuple[dict[str, Any], str, Any]] = []
    items = list(clip.channels.items())
    for i, ((joint, path), ch) in enumerate(items):
        value = _constant(ch)
        node = where.get(joint)
        last = i == len(items) - 1 and not any(keep.values())
        nd = nodes[node] if isinstance(node, int) and 0 <= node < len(nodes) else None
        if value is None or last or not isinstance(nd, dict) or "matrix" in nd:
            keep[path][joint] = ch
            continue
        if path == "rotation":
            value = value / np.linalg.norm(value)
        undo.append((nd, path, nd.get(path)))
        nd[path] = [short32(x) for x in value]  # float32 as engines hold it, few digits
        folded.add((joint, path))
    if not folded:
        return clip, set(), []
    sk = clip.skeleton
    out = Clip(sk, keep["rotation"], keep["translation"], keep["scale"], name=clip.name)
    return out, folded, undo


def unfold(undo: list[tuple[dict[str, Any], str, Any]]) -> None:
    """Put back the nodes :func:`fold_constants` changed (its ``undo``)."""
    for nd, path, old in reversed(undo):
        if old is None:
            nd.pop(path, None)
        else:
            nd[path] = old
