"""Skeletons into files: the node hierarchy a glTF gets from a BVH document.

A BVH document written as glTF becomes one node per skeleton joint (End Sites included), each
with its ``children``, its ``OFFSET`` as rest ``translation`` (in metres: times the metres per
BVH unit, :mod:`slerp.io._units`) and, in ``extras.bvh``, what the BVH said about it — a
joint's ``channels`` in file order (so BVH → glTF → BVH restores every joint's channel
order), ``end_site: true`` for an End Site; the scene's nodes are the roots. The rotation
tracks animate their joints' nodes; position channels become ``translation`` channels (each
axis without a channel keeps the ``OFFSET``, see :mod:`slerp.io._clips`), LINEAR, float32.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from slerp.io._clips import _bvh_translation, joint_of
from slerp.io._model import Document, unique_names

__all__ = ["bvh_channels", "bvh_translations", "hierarchy_nodes"]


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
    return _bvh_translation(pt, sk.translations[sk.index(joint_of(pt))]).values


def _num(v: np.ndarray) -> list[float]:
    return [float(x) for x in v]


def hierarchy_nodes(doc: Document, nodes: list, scene: dict, metres: float) -> dict[str, int]:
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
        nd["extras"] = {"bvh": {"channels": chans[name]} if name in chans else {"end_site": True}}
        by_name[name] = len(nodes)
        nodes.append(nd)
        p = int(sk.parents[k])
        if p < 0:
            scene.setdefault("nodes", []).append(by_name[name])
        else:
            nodes[by_name[sk.names[p]]].setdefault("children", []).append(by_name[name])
    return by_name
