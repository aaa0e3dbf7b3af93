"""Additive layers: :func:`make_additive` (a clip's deltas relative to a reference pose) and
:func:`apply_additive` (deltas on a base clip or pose, with a weight).

slerp's convention (``"slerp"``), per joint: rotation ``delta = ref⁻¹ ⊗ q``, applied as
``base ⊗ delta^w``; translation ``delta = t − t_ref``, applied ``base + w·delta``; scale
``delta = s / s_ref``, applied ``base · delta^w``; so applying the deltas to the reference
with weight 1 gives the clip back. three.js's convention (``"threejs"``, what
``AnimationUtils.makeClipAdditive`` stores and ``AnimationMixer`` applies in
``AdditiveAnimationBlendMode``, read in three.js r187's source): the same rotation delta
``ref⁻¹ ⊗ q`` (``multiplyQuaternionsFlat(ref*, q)``), applied as ``slerp(base, base ⊗
delta, w)`` (the same as ``base ⊗ delta^w`` on the shorter arc); translations and scales
both as differences, ``delta = v − v_ref``, applied ``base + w·delta``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from slerp._array import check_choice
from slerp._clip import ClipBase
from slerp.algebra import canonical as canonical_q
from slerp.algebra import inverse, multiply, power
from slerp.edit._base import (
    C,
    EditReport,
    Keys,
    bad,
    check_clip,
    keys_of,
    number,
    rebuild,
    refuse_lin_euler,
)
from slerp.edit.placement import _qmul_lin
from slerp.options import ADDITIVE_CONVENTIONS, AdditiveConvention
from slerp.skeleton import Pose

__all__ = ["apply_additive", "make_additive", "sample_additive"]

_PATH_INDEX = {"rotation": 0, "translation": 1, "scale": 2}


def _reference(clip: ClipBase, reference: Any) -> Pose:
    """The reference pose ``(J, ·)``: a time of ``clip``, ``"rest"``, a Pose, or
    ``(other_clip, time)``."""
    sk = clip.skeleton
    if isinstance(reference, str):
        if reference != "rest":
            raise bad(
                "reference", f"must be a time, 'rest', a Pose or (clip, time), got {reference!r}"
            )
        return sk.rest_pose()
    if isinstance(reference, Pose):
        if reference.rotations.shape != (len(sk), 4):
            raise bad(
                "reference",
                f"is a pose of shape {reference.rotations.shape[:-1]}; one pose of the skeleton's "
                f"{len(sk)} joints is needed",
            )
        return reference
    if isinstance(reference, tuple) and len(reference) == 2 and isinstance(reference[0], ClipBase):
        other, t = reference
        if other.skeleton.names != sk.names:
            raise bad("reference", "is a clip of another skeleton (its joint names differ)")
        pose: Pose = other.sample(number("reference time", t))
        return pose
    own: Pose = clip.sample(number("reference", reference))
    return own


def make_additive(clip: C, reference: Any = None, *, convention: AdditiveConvention = "slerp") -> C:
    """The additive clip of ``clip`` relative to a reference pose: its deltas per key.

    Parameters
    ----------
    clip : Clip
    reference : float, "rest", Pose or (Clip, float), optional
        The reference: a time of ``clip`` (default its start; three.js's ``referenceFrame /
        fps``), the skeleton's rest pose, a pose, or another clip at a time.
    convention : {"slerp", "threejs"}
        How deltas are stored (module docs).

    Returns
    -------
    Clip
        Every channel of ``clip`` with its keys replaced by deltas (rotation tangents too: the
        product is linear, so the deltas play exactly as the clip relative to the reference);
        a joint the clip leaves at rest gets a one-key delta where the reference differs from
        the rest. Its last :attr:`~slerp.Clip.edits` entry records the convention, which
        :func:`apply_additive` reads.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["a"], [-1])
    >>> clip = slerp.Clip(sk, translations={"a": ([0.0, 1.0], [[1, 0, 0], [3, 0, 0]])})
    >>> add = slerp.edit.make_additive(clip)           # relative to t = 0
    >>> add.channel("a", "translation").values
    array([[0., 0., 0.],
           [2., 0., 0.]])
    """
    check_clip("clip", clip)
    conv = check_choice("convention", convention, ADDITIVE_CONVENTIONS)
    ref = _reference(clip, clip.start if reference is None else reference)
    sk = clip.skeleton
    rest = sk.rest_pose()
    chans = keys_of(clip)
    refuse_lin_euler(clip, chans, "make_additive")
    for j in range(len(sk)):  # joints at rest: their delta against the reference
        for path in ("rotation", "translation", "scale"):
            a = getattr(rest, path + "s")[j]
            b = getattr(ref, path + "s")[j]
            if (j, path) not in chans and not np.array_equal(a, b):
                chans[(j, path)] = Keys(
                    np.array([clip.start]),
                    a[None].copy(),
                    "slerp" if path == "rotation" else "linear",
                )
    out: dict[tuple[int, str], Keys] = {}
    for (j, path), k in chans.items():
        r = getattr(ref, path + "s")[j]
        tin, tout = k.in_tangents, k.out_tangents
        if path == "rotation":
            ri = np.asarray(inverse(r))
            v = np.asarray(multiply(ri, k.values))
            if tin is not None and tout is not None:
                tin, tout = _qmul_lin(ri, tin), _qmul_lin(ri, tout)
        elif path == "scale" and conv == "slerp":
            if np.any(r == 0):
                raise bad("reference", f"has a zero scale at joint {sk.names[j]!r}: no ratio to it")
            v = k.values / r
            if tin is not None and tout is not None:
                tin, tout = tin / r, tout / r
        else:
            v = k.values - r
        out[(j, path)] = Keys(k.times, v, k.method, tin, tout, k.track)
    rep = EditReport("make_additive", True, 0.0, "", {"convention": conv})
    return rebuild(clip, out, rep)


def _combine(bv: np.ndarray, dv: np.ndarray, path: str, w: float, conv: str, joint: str) -> Any:
    """Base values with deltas applied at weight ``w`` (the module's formulas)."""
    if path == "rotation":
        return np.asarray(multiply(bv, power(canonical_q(dv), w)))
    if path == "scale" and conv == "slerp":
        if np.any(dv <= 0):
            raise bad("additive", f"has a scale ratio ≤ 0 at joint {joint!r}: no power of it")
        return bv * dv**w
    return bv + w * dv


def _convention(additive: ClipBase, convention: str | None) -> str:
    given = convention
    if given is None:
        rec = [e for e in additive.edits if getattr(e, "operation", "") == "make_additive"]
        given = str(rec[-1].details["convention"]) if rec else "slerp"
    return check_choice("convention", given, ADDITIVE_CONVENTIONS)


def sample_additive(
    base: ClipBase | Pose,
    additive: ClipBase,
    times: Any,
    weight: float = 1.0,
    *,
    convention: AdditiveConvention | None = None,
) -> Pose:
    """The pose at ``times`` of ``additive`` applied to ``base`` as a player does it: each
    delta interpolated at the time, then applied (``base(t) ⊗ delta(t)^w``), exactly as
    three.js's ``AnimationMixer`` plays an additive action. :func:`apply_additive` equals
    it at its keys (and everywhere for weight 1 and shared keys).

    Returns
    -------
    Pose
        Shapes ``times.shape + (J, ·)``.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["a"], [-1])
    >>> turn = slerp.from_axis_angle([0, 0, 1], [0.0, 1.0])
    >>> add = slerp.edit.make_additive(slerp.Clip(sk, rotations={"a": ([0.0, 1.0], turn)}))
    >>> p = slerp.edit.sample_additive(sk.rest_pose(), add, [0.5], 0.5)
    >>> slerp.as_axis_angle(p.rotations[0, 0])[1].round(12)
    np.float64(0.25)
    """
    check_clip("additive", additive)
    w = number("weight", weight)
    conv = _convention(additive, convention)
    sk = additive.skeleton
    t = np.asarray(times, dtype=np.float64)
    flat = t.reshape(-1)
    if isinstance(base, Pose):
        if base.rotations.shape != (len(sk), 4):
            raise bad("base", f"must be one pose of the skeleton's {len(sk)} joints")
        n = flat.shape[0]
        r = np.repeat(base.rotations[None], n, axis=0)
        tr = np.repeat(base.translations[None], n, axis=0)
        sc = np.repeat(base.scales[None], n, axis=0)
    elif isinstance(base, ClipBase):
        p = base.sample(flat)
        r, tr, sc = p.rotations.copy(), p.translations.copy(), p.scales.copy()
    else:
        raise TypeError(f"base must be a slerp.Clip or slerp.Pose, got {type(base).__name__}")
    d = additive.sample(flat)
    out = {"rotation": r, "translation": tr, "scale": sc}
    for j, path in additive._channels:
        bv = out[path][:, j]
        dv = getattr(d, path + "s")[:, j]
        out[path][:, j] = _combine(bv, dv, path, w, conv, sk.names[j])
    nj = len(sk)
    return Pose(
        r.reshape(t.shape + (nj, 4)), tr.reshape(t.shape + (nj, 3)), sc.reshape(t.shape + (nj, 3))
    )


def apply_additive(
    base: ClipBase | Pose,
    additive: C,
    weight: float = 1.0,
    *,
    convention: AdditiveConvention | None = None,
) -> C:
    """``additive``'s deltas applied to ``base`` with ``weight`` (module docs' formulas).

    Each channel the additive clip has is keyed at the union of its key times and the base
    channel's, and the result there is exact; between keys the product of two interpolations
    is interpolated by slerp / linear again (with weight 1 and shared keys that is the same
    curve; otherwise :func:`sample_additive` gives the pose a player computes at any time).

    Parameters
    ----------
    base : Clip or Pose
        A clip of the same skeleton, or one pose ``(J, ·)`` held.
    additive : Clip
        A clip from :func:`make_additive`.
    weight : float
        Finite; 1 applies the deltas fully, 0 gives the base.
    convention : {"slerp", "threejs"}, optional
        Default: the one :func:`make_additive` recorded (else ``"slerp"``).

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["a"], [-1])
    >>> turn = slerp.from_axis_angle([0, 0, 1], [0.0, 1.0])
    >>> clip = slerp.Clip(sk, rotations={"a": ([0.0, 1.0], turn)})
    >>> add = slerp.edit.make_additive(clip)
    >>> half = slerp.edit.apply_additive(sk.rest_pose(), add, 0.5)
    >>> slerp.as_axis_angle(half.channel("a", "rotation").values[1])[1].round(12)
    np.float64(0.5)
    """
    check_clip("additive", additive)
    w = number("weight", weight)
    conv = _convention(additive, convention)
    sk = additive.skeleton
    if isinstance(base, Pose):
        if base.rotations.shape != (len(sk), 4):
            raise bad("base", f"must be one pose of the skeleton's {len(sk)} joints")
        t0 = np.array([additive.start])
        bc = {
            (j, p): Keys(
                t0, getattr(base, p + "s")[j][None].copy(), "slerp" if p == "rotation" else "linear"
            )
            for j in range(len(sk))
            for p in ("rotation", "translation", "scale")
        }
        base_clip: ClipBase = rebuild(additive, bc, None, history=())
        past: tuple[Any, ...] = ()
        name = additive.name
    elif isinstance(base, ClipBase):
        if base.skeleton.names != sk.names or not np.array_equal(base.skeleton.parents, sk.parents):
            raise bad("base", "is a clip of another skeleton (joint names or parents differ)")
        base_clip = base
        past, name = base.edits, base.name
    else:
        raise TypeError(f"base must be a slerp.Clip or slerp.Pose, got {type(base).__name__}")
    chans = keys_of(base_clip)
    for (j, path), d in keys_of(additive).items():
        b = chans.get((j, path))
        times = d.times if b is None else np.union1d(b.times, d.times)
        bv = getattr(base_clip.sample(times), path + "s")[:, j]
        dv = getattr(additive.sample(times), path + "s")[:, j]
        v = _combine(bv, dv, path, w, conv, sk.names[j])
        method = "slerp" if path == "rotation" else "linear"
        if b is not None and b.method == "step" and d.method == "step":
            method = "step"
        chans[(j, path)] = Keys(times, v, method)
    rep = EditReport(
        "apply_additive",
        False,
        0.0,
        "the keys (exact there; between keys the result is interpolated again)",
        {"convention": conv, "weight": w},
    )
    # the additive's type (a slerp.Clip for a Clip), the base's name and history
    return rebuild(additive, chans, rep, skeleton=base_clip.skeleton, name=name, history=past)
