"""glTF 2.0 reading: the rotation, translation and scale channels of every animation, and
the skeleton, of a file parsed by :mod:`slerp.io._gltf_source` (containers, accessors).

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

from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from slerp.errors import SlerpError
from slerp.io._files import (
    check_key_budget,
)
from slerp.io._gltf_source import (
    COMPONENT_NAMES,
    F32_MAX,
    INTERPOLATIONS,
    NORMALIZED,
    VECTOR_INTERPOLATIONS,
    VECTOR_PATHS,
    GltfSource,
    brief,
    decode_normalized,
    is_int,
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
                            msgs.append(f"{name}: {key} {brief(lim[0])} is not a float32 number")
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


def read_rig(src: GltfSource, fmt: str) -> Document:
    """The skeleton and animation names of a parsed glTF, its animations not decoded: a
    document with no tracks, whose file's animations a write carries untouched (what adding
    an animation to a character needs: :func:`slerp.retarget.retarget_to`). The skeleton is
    the one :func:`read` finds (the channels' target nodes are read from the JSON)."""
    for i in range(len(src.items("buffers"))):  # every buffer, as a writer needs them all
        if src.storage(i) != "fallback":
            src.buffer(i)
    names: list[str] = []
    nodes: list[int] = []
    n_nodes = len(src.items("nodes"))
    for ai, anim in enumerate(src.items("animations")):
        if not isinstance(anim, dict):
            raise src.err("must be an object", f"animations[{ai}]")
        aname = anim.get("name")
        if aname is not None and not isinstance(aname, str):
            raise src.err(f"name must be a string, got {brief(aname)}", f"animations[{ai}].name")
        names.append(aname or f"animation {ai}")
        channels = anim.get("channels", [])
        if not isinstance(channels, list):
            raise src.err("samplers and channels must be arrays", f"animations[{ai}]")
        for ch in channels:
            tgt = ch.get("target") if isinstance(ch, dict) else None
            if not isinstance(tgt, dict) or tgt.get("path") not in ("rotation", *VECTOR_PATHS):
                continue
            node = tgt.get("node")
            if is_int(node) and 0 <= node < n_nodes:
                nodes.append(int(node))
    skeleton, joint_names = gltf_skeleton(src, sorted(set(nodes)))
    src.joint_nodes = {name: n for n, name in joint_names.items()}
    return Document(
        tracks=[], format=fmt, path=src.path, source=src, skeleton=skeleton, animations=names
    )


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
                    f"interpolation {brief(interp)} is not LINEAR, STEP or CUBICSPLINE", sw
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
            raise src.err(f"name must be a string, got {brief(aname)}", aw + ".name")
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
                    n_times = c if is_int(c) else None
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
                raise src.err(f"name must be a string, got {brief(label)}", f"nodes[{node}].name")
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
    if not is_int(si) or not 0 <= si < len(samplers):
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
        raise src.err(f"name must be a string, got {brief(label)}", f"nodes[{node}].name")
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
            raise src.err(f"{key} must be {n} finite float32 numbers, got {brief(v)}", f"{w}.{key}")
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
            if not is_int(c) or not 0 <= c < len(nodes):
                raise src.err(f"child {brief(c)} does not exist", f"nodes[{i}].children")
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
        if not isinstance(js, list) or not all(is_int(j) and 0 <= j < len(nodes) for j in js):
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
            raise src.err(f"name must be a string, got {brief(lab)}", f"nodes[{n}].name")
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
