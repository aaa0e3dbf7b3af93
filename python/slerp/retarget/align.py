"""Rest alignment: what each mapped target bone points at, on both skeletons, and the constant
per-bone rotation that carries the source bone's world rotation onto it.

A *bone* is a mapped target joint ``t`` with a direction: from its joint to a *point* — the
joint of the next role of its limb (upper arm → lower arm → hand; upper leg → lower leg → foot
→ toes) when that is its descendant, else its children's mean position, else (a leaf, or a
next role that is an IK controller elsewhere) its own axis (glTF exported from Blender: local
+Y) times its rest length. The source bone of the same role points from its joint to the
source's next role (wherever it is: source positions are data), else its children, else it
continues its parent bone. Spine and neck chains are distributed by fraction of their rest
length: the target bone spanning fractions ``[a, b]`` of its chain points where the source
chain's points at ``a`` and ``b`` do, and takes its twist from the source joint at the middle.

The rotation: ``C = W_s,rest⁻¹ · B · W_t,rest`` with ``B`` the world swing taking the target's
rest direction onto the source's, so that ``W_t(f) = W_s(f) · C`` points the target bone along
the source bone's rest-relative direction and carries the twist about it; a per-frame swing
``R(f)`` (the identity where the source's point is rigid in the twist joint's frame) makes the
directions exactly parallel where it is not (a distributed chain). The hips are aligned as a
frame (up: to the chest; across: from the right to the left upper leg).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from slerp.algebra import conjugate, multiply
from slerp.retarget.roles import FINGERS, is_metacarpal
from slerp.skeleton import Skeleton
from slerp.vectors import from_two_vectors, rotate

__all__ = ["Bone", "Point", "bones"]

_NEXT = {
    "clavicle": "upper_arm",
    "upper_arm": "lower_arm",
    "lower_arm": "hand",
    "upper_leg": "lower_leg",
    "lower_leg": "foot",
    "foot": "toes",
}
_EPS = 1e-9


@dataclass(frozen=True)
class Point:
    """A point of a skeleton as a linear function of its joints' world transforms:
    ``Σ w_i P_i + Σ W_j ⊗ v_j`` (positions ``P``, world rotations ``W``)."""

    terms: tuple[tuple[int, float], ...]
    offsets: tuple[tuple[int, tuple[float, float, float]], ...] = ()

    def at(self, P: np.ndarray, W: np.ndarray) -> np.ndarray:
        """The point at every frame: ``P`` (F, J, 3), ``W`` (F, J, 4) → (F, 3)."""
        out = np.zeros(P.shape[:-2] + (3,))
        for j, w in self.terms:
            out += w * P[..., j, :]
        for j, v in self.offsets:
            out += rotate(W[..., j, :], np.asarray(v, dtype=np.float64))
        return out

    def mix(self, other: Point, lam: float) -> Point:
        """``(1 − λ) self + λ other``."""
        t = [(j, (1 - lam) * w) for j, w in self.terms] + [(j, lam * w) for j, w in other.terms]
        o = [(j, tuple((1 - lam) * x for x in v)) for j, v in self.offsets]
        o += [(j, tuple(lam * x for x in v)) for j, v in other.offsets]
        return Point(tuple(t), tuple(o))  # type: ignore[arg-type]


@dataclass(frozen=True)
class Bone:
    """One mapped target bone: how its world rotation follows the source.

    Attributes
    ----------
    role : str
        The role (a chain's bones: ``"spine"``, ``"neck"``).
    target : int
        The target joint.
    twist : int
        The source joint whose world rotation it follows.
    source_from, source_to, target_from, target_to : Point
        The bone's direction on each skeleton.
    frame : bool
        The hips: aligned as a frame, no per-frame swing.
    rest_swing : ndarray
        ``B`` (4,).
    carry : ndarray
        ``C = W_s,rest⁻¹ · B · W_t,rest`` (4,).
    axis : ndarray
        The target direction in the target joint's own frame (unit, (3,)).
    """

    role: str
    target: int
    twist: int
    source_from: Point
    source_to: Point
    target_from: Point
    target_to: Point
    frame: bool = False
    rest_swing: np.ndarray = field(default_factory=lambda: np.array([0.0, 0, 0, 1]))
    carry: np.ndarray = field(default_factory=lambda: np.array([0.0, 0, 0, 1]))
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 1, 0]))


class _Side:
    """One skeleton's rest, its roles as indices, and its bones' points."""

    def __init__(
        self,
        sk: Skeleton,
        roles: dict[str, tuple[str, ...]],
        W0: np.ndarray,
        P0: np.ndarray,
        leaf_axis: np.ndarray | None,
    ) -> None:
        self.sk, self.W0, self.P0, self.leaf_axis = sk, W0, P0, leaf_axis
        self.role = {r: [sk.index(n) for n in v] for r, v in roles.items()}
        nj = len(sk)
        self.children: list[list[int]] = [[] for _ in range(nj)]
        for j in range(nj):
            p = int(sk.parents[j])
            if p >= 0:
                self.children[p].append(j)
        self.size = float(np.max(np.ptp(P0, axis=0))) if nj > 1 else 1.0
        self.size = self.size if self.size > 0 else 1.0

    def one(self, role: str) -> int | None:
        v = self.role.get(role, [])
        return v[0] if v else None

    def is_below(self, j: int, a: int) -> bool:
        p = int(self.sk.parents[j])
        while p >= 0:
            if p == a:
                return True
            p = int(self.sk.parents[p])
        return False

    def far(self, a: int, b: int) -> bool:
        return float(np.linalg.norm(self.P0[b] - self.P0[a])) > _EPS * self.size

    def own_end(self, j: int) -> list[int]:
        """The first descendants of ``j`` not at its rest position, per branch (a centre
        child preferred, when there is one)."""
        out: list[int] = []
        stack = list(self.children[j])
        from slerp.edit.sides import side_of

        centre = [c for c in stack if side_of(self.sk.names[c]) is None]
        if centre and len(centre) < len(stack) and side_of(self.sk.names[j]) is None:
            stack = centre
        while stack:
            c = stack.pop(0)
            if self.far(j, c):
                out.append(c)
            else:
                stack.extend(self.children[c])
        return out

    def leaf_point(self, j: int, length: float, source: bool) -> Point:
        if source or self.leaf_axis is None:  # continue the parent bone
            p = int(self.sk.parents[j])
            d = self.P0[j] - self.P0[p] if p >= 0 else np.array([0.0, 1.0, 0.0])
            n = float(np.linalg.norm(d))
            d = d / n if n > _EPS * self.size else np.array([0.0, 1.0, 0.0])
            v = rotate(self.W0[j], d, inverse=True) * length
        else:
            v = self.leaf_axis * length
        return Point(((j, 1.0),), ((j, (float(v[0]), float(v[1]), float(v[2]))),))

    def end_of(self, j: int, nxt: int | None, source: bool, detached: bool) -> Point:
        """Where the bone of joint ``j`` points to, the next role's joint being ``nxt``: that
        joint; else (target) its own axis where children sit on it; else its children's
        mean (target: at rest, in its own frame); else (a leaf) its own axis (target) or its
        parent bone continued (source)."""
        if nxt is not None and (source or (self.is_below(nxt, j) and not detached)):
            if self.far(j, nxt):
                return Point(((nxt, 1.0),))
        ends = self.own_end(j)
        if ends and not source and self.leaf_axis is not None:
            # children at the bone's tail (Blender: on its own axis): the axis, to the
            # farthest of them
            axis = rotate(self.W0[j], self.leaf_axis)
            rel = self.P0[ends] - self.P0[j]
            along = rel @ axis
            off = np.linalg.norm(rel - along[:, None] * axis, axis=1)
            on = (off <= 1e-6 * np.linalg.norm(rel, axis=1)) & (along > 0)
            if on.any():
                return self.leaf_point(j, float(along[on].max()), False)
        if ends and not source:  # their rest mean, carried by the joint's own frame (they
            # may be driven themselves: a hand's fingers)
            v = rotate(self.W0[j], self.P0[ends].mean(axis=0) - self.P0[j], inverse=True)
            return Point(((j, 1.0),), ((j, (float(v[0]), float(v[1]), float(v[2]))),))
        if ends:
            return Point(tuple((c, 1.0 / len(ends)) for c in ends))
        # a leaf: its length from the next role's rest position along the axis, else the
        # parent bone's
        length = 0.0
        if nxt is not None and self.leaf_axis is not None and not source:
            axis = rotate(self.W0[j], self.leaf_axis)
            length = float(np.dot(self.P0[nxt] - self.P0[j], axis))
        if not length > _EPS * self.size:
            p = int(self.sk.parents[j])
            length = float(np.linalg.norm(self.P0[j] - self.P0[p])) if p >= 0 else 0.0
            length = length if length > _EPS * self.size else 0.1 * self.size
        return self.leaf_point(j, length, source)

    def chain(self, joints: list[int], end: Point) -> tuple[list[Point], np.ndarray]:
        """The chain's points (its joints and ``end``) and their rest fractions."""
        pts = [Point(((j, 1.0),)) for j in joints] + [end]
        one = self.P0[None]
        W = self.W0[None]
        xs = np.array([p.at(one, W)[0] for p in pts])
        seg = np.linalg.norm(np.diff(xs, axis=0), axis=1)
        total = float(seg.sum())
        cum = np.concatenate([[0.0], np.cumsum(seg)]) / (total if total > 0 else 1.0)
        return pts, cum


def _at_fraction(pts: list[Point], cum: np.ndarray, x: float) -> Point:
    k = int(np.searchsorted(cum, x, side="right")) - 1
    k = min(max(k, 0), len(pts) - 2)
    while k > 0 and cum[k + 1] - cum[k] <= 0:
        k -= 1
    span = cum[k + 1] - cum[k]
    lam = 0.0 if span <= 0 else float(np.clip((x - cum[k]) / span, 0.0, 1.0))
    return pts[k].mix(pts[k + 1], lam)


def _segment(cum: np.ndarray, x: float) -> int:
    k = int(np.searchsorted(cum, x, side="right")) - 1
    return min(max(k, 0), len(cum) - 2)


def _frame_swing(a_t: np.ndarray, b_t: np.ndarray, a_s: np.ndarray, b_s: np.ndarray) -> np.ndarray:
    """The rotation taking ``a_t`` onto ``a_s`` exactly and ``b_t``'s part across it onto
    ``b_s``'s (``b_t`` onto ``b_s`` where an ``a`` is zero)."""
    if not (np.linalg.norm(a_t) > 0 and np.linalg.norm(a_s) > 0):
        a_t, a_s, b_t, b_s = b_t, b_s, a_t, a_s
        if not (np.linalg.norm(a_t) > 0 and np.linalg.norm(a_s) > 0):
            return np.array([0.0, 0.0, 0.0, 1.0])
    q1 = from_two_vectors(a_t, a_s)
    b1 = rotate(q1, b_t)
    ax = a_s / np.linalg.norm(a_s)
    u = b1 - np.dot(b1, ax) * ax
    v = b_s - np.dot(b_s, ax) * ax
    if np.linalg.norm(u) < _EPS or np.linalg.norm(v) < _EPS:
        return q1
    ang = float(np.arctan2(np.dot(np.cross(u, v), ax), np.dot(u, v)))
    q2 = np.concatenate([np.sin(ang / 2) * ax, [np.cos(ang / 2)]])
    return np.asarray(multiply(q2, q1))


def _distributed(
    role: str,
    i: int,
    t: int,
    sj: list[int],
    spts: list[Point],
    scum: np.ndarray,
    tpts: list[Point],
    tcum: np.ndarray,
) -> tuple[str, int, int, Point, Point, Point, Point, bool]:
    """The ``i``-th target bone ``t`` of a chain spanning fractions ``[a, b]`` of its rest
    length: pointing where the source chain's points at ``a`` and ``b`` do, its twist from
    the source joint whose segment holds the middle."""
    a, b = float(tcum[i]), float(tcum[i + 1])
    k = _segment(scum, 0.5 * (a + b))
    return (
        role,
        t,
        sj[min(k, len(sj) - 1)],
        _at_fraction(spts, scum, a),
        _at_fraction(spts, scum, b),
        tpts[i],
        tpts[i + 1],
        False,
    )


def bones(
    source: Skeleton,
    target: Skeleton,
    roles: dict[str, tuple[tuple[str, ...], tuple[str, ...]]],
    detached: frozenset[str],
    src_rest: tuple[np.ndarray, np.ndarray],
    tgt_rest: tuple[np.ndarray, np.ndarray],
    leaf_axis: Sequence[float],
) -> list[Bone]:
    """Every mapped target bone with its points and rest alignment; ``src_rest`` is the
    source's rest (world rotations, positions) already in the target's world convention."""
    S = _Side(source, {r: v[0] for r, v in roles.items()}, *src_rest, None)
    T = _Side(target, {r: v[1] for r, v in roles.items()}, *tgt_rest, np.asarray(leaf_axis, float))
    out: list[tuple[str, int, int, Point, Point, Point, Point, bool]] = []
    # limbs and head
    for role in roles:
        if role in ("hips", "spine", "neck", "chest") or role in FINGERS:
            continue
        s, t = S.one(role), T.one(role)
        if s is None or t is None:
            continue
        kind = role.split("_", 1)[1] if "_" in role else role
        side = role.split("_", 1)[0] + "_" if "_" in role else ""
        nxt = _NEXT.get(kind)
        ns = S.one(side + nxt) if nxt else None
        nt = T.one(side + nxt) if nxt else None
        det = (side + nxt) in detached if nxt else False
        out.append(
            (
                role,
                t,
                s,
                Point(((s, 1.0),)),
                S.end_of(s, ns, True, False),
                Point(((t, 1.0),)),
                T.end_of(t, nt, False, det),
                False,
            )
        )
    # the spine (with the chest) and the neck, by fraction of length
    for chain, last in (("spine", "chest"), ("neck", "head")):
        if last not in roles or (chain not in roles and chain != "spine"):
            continue
        if chain == "neck" and "chest" not in roles:
            continue
        sides = []
        for X, k, src in ((S, 0, True), (T, 1, False)):
            joints = [X.sk.index(n) for n in roles.get(chain, ((), ()))[k]]
            if chain == "spine":
                chest = X.one("chest")
                assert chest is not None
                joints.append(chest)
                head = X.one("head")
                base: int | None = None
                if head is not None:  # the neck's base: the first joint off the chest
                    path = [head]
                    while int(X.sk.parents[path[-1]]) not in (chest, -1):
                        path.append(int(X.sk.parents[path[-1]]))
                    base = next((j for j in reversed(path) if X.far(chest, j)), None)
                end = X.end_of(chest, base, src, False)
            else:
                chest_, head_ = X.one("chest"), X.one("head")
                assert chest_ is not None and head_ is not None
                joints = joints or [chest_]
                end = Point(((head_, 1.0),))
            sides.append((joints, *X.chain(joints, end)))
        (sj, spts, scum), (tj, tpts, tcum) = sides
        if chain == "neck" and not roles.get("neck", ((), ()))[1]:
            continue
        for i, t in enumerate(tj):
            role = chain if (chain == "neck" or t != T.one("chest")) else "chest"
            out.append(_distributed(role, i, t, sj, spts, scum, tpts, tcum))
    # the fingers, by fraction of length; a palm (metacarpal) on one side only is matched by
    # the source hand's own segment (the source's palm is left out where the target has none)
    for role in sorted(FINGERS & set(roles)):
        js = [source.index(n) for n in roles[role][0]]
        jt = [target.index(n) for n in roles[role][1]]
        if not js or not jt:
            continue
        meta_s, meta_t = is_metacarpal(source.names[js[0]]), is_metacarpal(target.names[jt[0]])
        if meta_t and not meta_s and int(source.parents[js[0]]) >= 0:
            js = [int(source.parents[js[0]]), *js]
        elif meta_s and not meta_t and len(js) > 1:
            js = js[1:]
        spts, scum = S.chain(js, S.end_of(js[-1], None, True, False))
        tpts, tcum = T.chain(jt, T.end_of(jt[-1], None, False, False))
        for i, t in enumerate(jt):
            out.append(_distributed(role, i, t, js, spts, scum, tpts, tcum))
    # the hips, as a frame
    if "hips" in roles:
        hs, ht = S.one("hips"), T.one("hips")
        assert hs is not None and ht is not None
        up_s = S.one("chest") if S.one("chest") is not None else S.one("head")
        up_t = T.one("chest") if T.one("chest") is not None else T.one("head")
        if up_s is not None and up_t is not None:
            fs, ts = Point(((hs, 1.0),)), Point(((up_s, 1.0),))
            ft, tt = Point(((ht, 1.0),)), Point(((up_t, 1.0),))
        else:  # no chest: up along the hips' own bone
            fs, ts = Point(((hs, 1.0),)), S.end_of(hs, None, True, False)
            ft, tt = Point(((ht, 1.0),)), T.end_of(ht, None, False, False)
        out.append(("hips", ht, hs, fs, ts, ft, tt, True))
    res = []
    one = (S.P0[None], S.W0[None])
    onet = (T.P0[None], T.W0[None])
    for role, t, s, sf, st, tf, tt, frame in out:
        d_s = (st.at(*one) - sf.at(*one))[0]
        d_t = (tt.at(*onet) - tf.at(*onet))[0]
        if frame:
            acr = [S.one(f"{x}_upper_leg") for x in ("left", "right")]
            act = [T.one(f"{x}_upper_leg") for x in ("left", "right")]
            ls, rs = acr
            lt, rt = act
            if ls is None or rs is None or lt is None or rt is None:
                ok = np.linalg.norm(d_s) * np.linalg.norm(d_t) > 0
                B = from_two_vectors(d_t, d_s) if ok else np.array([0.0, 0, 0, 1])
            else:
                B = _frame_swing(d_t, T.P0[lt] - T.P0[rt], d_s, S.P0[ls] - S.P0[rs])
        elif np.linalg.norm(d_s) > _EPS * S.size and np.linalg.norm(d_t) > _EPS * T.size:
            B = from_two_vectors(d_t, d_s)
        else:
            B = np.array([0.0, 0.0, 0.0, 1.0])
        B = np.asarray(B, dtype=np.float64)
        C = multiply(conjugate(S.W0[s]), multiply(B, T.W0[t]))
        dn = float(np.linalg.norm(d_t))
        axis = rotate(T.W0[t], d_t / dn, inverse=True) if dn > 0 else np.array([0.0, 1, 0])
        res.append(Bone(role, t, s, sf, st, tf, tt, frame, B, np.asarray(C), np.asarray(axis)))
    return res
