"""Skeletons, poses, forward kinematics and pose blending.

A :class:`Skeleton` is a joint hierarchy (parents before children, roots ``-1``) with rest
local transforms; a :class:`Pose` holds local rotations, translations and scales of every joint
at one or more frames (what :meth:`slerp.Clip.sample` returns); :func:`forward_kinematics`
composes them into world transforms and :func:`blend` crossfades two poses. The maths runs in
the Rust core (``slerp_core::{skeleton, fk}``), one call per function.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from slerp import _core, _xp
from slerp._array import as_real_array, check_bool, weight_axis
from slerp._xp import skeleton as _xps
from slerp.errors import InvalidArgumentError, SlerpError

__all__ = ["Pose", "Skeleton", "blend", "forward_kinematics"]


def _core_name(name: str) -> str:
    """``name`` as the core holds it: text that is not valid UTF-8 (a lone surrogate such as
    ``"\\ud800"``, legal in JSON) escaped as ``\\ud800``; every other name as it is. The
    Python side keeps the name as given."""
    return name.encode("utf-8", "backslashreplace").decode("utf-8")


def _name_joint(e: SlerpError, where: str, names: Sequence[str], joint: int) -> SlerpError:
    """The same error class, its message saying which joint (and where) it is about."""
    detail = getattr(e, "detail", str(e))
    new = type(e)(f"{where} (joint {joint}, {names[joint]!r}) {detail}")
    new.arg = getattr(e, "arg", None)  # type: ignore[attr-defined]
    new.index = getattr(e, "index", None)  # type: ignore[attr-defined]
    new.detail = detail  # type: ignore[attr-defined]
    new.joint = names[joint]  # type: ignore[attr-defined]
    return new


def _vectors(x: Any, name: str, n: int, k: int) -> np.ndarray | None:
    if x is None:
        return None
    a = as_real_array(x, name)
    if a.shape != (n, k):
        raise InvalidArgumentError(
            f"{name} must have shape ({n}, {k}) (one per joint), got shape {a.shape}"
        )
    return np.ascontiguousarray(a, dtype=np.float64)


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


class Skeleton:
    """A joint hierarchy with rest local transforms.

    Parameters
    ----------
    names : sequence of str
        Joint names, unique.
    parents : sequence of int
        Parent index of each joint, ``-1`` for a root; a parent comes before its children
        (:meth:`ordered` sorts joints given in any order).
    translations, rotations, scales : array_like, optional
        Rest local transforms, shapes ``(J, 3)``, ``(J, 4)`` (unit quaternions, x y z w) and
        ``(J, 3)``; zeros, identities and ones by default. A joint's local transform is glTF's
        ``T · R · S``, its world transform ``parent_world × local``.

    Raises
    ------
    InvalidArgumentError
        A duplicate name, a parent out of range, a parent after its child, a cycle, lengths
        that disagree; the message names the joint.
    NotUnitError, NonFiniteError
        A bad rest value (naming the joint).

    Examples
    --------
    >>> import slerp
    >>> sk = slerp.Skeleton(["hips", "spine", "head"], [-1, 0, 1],
    ...                     translations=[[0, 1, 0], [0, 0.2, 0], [0, 0.3, 0]])
    >>> len(sk), sk.index("head"), sk.parents.tolist()
    (3, 2, [-1, 0, 1])
    >>> try:
    ...     slerp.Skeleton(["a", "b"], [1, -1])
    ... except slerp.InvalidArgumentError as e:
    ...     print(str(e).split(":")[0])
    parents of joint 0 ("a") is 1, after the joint itself
    """

    def __init__(
        self,
        names: Sequence[str],
        parents: Any,
        translations: Any = None,
        rotations: Any = None,
        scales: Any = None,
    ) -> None:
        if isinstance(names, str) or not all(isinstance(n, str) for n in names):
            raise TypeError("names must be a sequence of strings (one per joint)")
        names = list(names)
        p = np.asarray(parents)
        if p.dtype.kind not in "iu" and not (p.size == 0 and p.dtype.kind == "f"):
            raise TypeError(f"parents must be integers (-1 for a root), got dtype {p.dtype}")
        if p.ndim != 1:
            raise InvalidArgumentError(f"parents must be 1-D, got shape {p.shape}")
        if p.shape[0] != len(names):
            raise InvalidArgumentError(
                f"parents has {p.shape[0]} entries but names has {len(names)}: one per joint"
            )
        n = len(names)
        t = _vectors(translations, "translations", n, 3)
        r = _vectors(rotations, "rotations", n, 4)
        s = _vectors(scales, "scales", n, 3)
        p = np.ascontiguousarray(p, dtype=np.int64)
        try:
            self._core = _core.Skeleton([_core_name(n) for n in names], p, t, r, s)
        except SlerpError as e:
            idx = getattr(e, "index", None)
            if idx is not None and getattr(e, "arg", None) in (
                "translations",
                "rotations",
                "scales",
            ):
                raise _name_joint(e, f"{e.arg}[{idx}]", names, int(idx)) from None  # type: ignore[attr-defined]
            raise
        self._names = tuple(names)
        self._index = {nm: j for j, nm in enumerate(names)}
        self._parents = _readonly(p)
        self._t = _readonly(np.zeros((n, 3)) if t is None else t)
        self._r = _readonly(np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)) if r is None else r)
        self._s = _readonly(np.ones((n, 3)) if s is None else s)

    @classmethod
    def ordered(
        cls,
        names: Sequence[str],
        parents: Any,
        translations: Any = None,
        rotations: Any = None,
        scales: Any = None,
    ) -> tuple[Skeleton, np.ndarray]:
        """A skeleton from joints in any order (glTF node lists may put children first).

        ``parents`` index the given order. Returns the skeleton, its joints ordered parents
        first (a stable topological order: each joint as early as its parent allows, ties by
        given index), and ``perm``: new joint ``i`` is given joint ``perm[i]`` (so per-joint
        data of the given order is reordered by ``data[perm]``).

        Examples
        --------
        >>> import slerp
        >>> sk, perm = slerp.Skeleton.ordered(["hand", "arm", "root"], [1, 2, -1])
        >>> sk.names, sk.parents.tolist(), perm.tolist()
        (('root', 'arm', 'hand'), [-1, 0, 1], [2, 1, 0])
        """
        names = list(names)
        p = np.asarray(parents)
        if p.dtype.kind not in "iu":
            raise TypeError(f"parents must be integers (-1 for a root), got dtype {p.dtype}")
        core_names = [_core_name(n) for n in names]
        perm = np.asarray(_core.order_joints(core_names, [int(v) for v in p.reshape(-1)]), np.int64)
        inv = np.empty_like(perm)
        inv[perm] = np.arange(perm.shape[0])
        newp = np.where(p[perm] < 0, -1, inv[np.maximum(p[perm], 0)])

        def take(x: Any, name: str, k: int) -> Any:
            a = _vectors(x, name, len(names), k)
            return None if a is None else a[perm]

        sk = cls(
            [names[i] for i in perm],
            newp,
            take(translations, "translations", 3),
            take(rotations, "rotations", 4),
            take(scales, "scales", 3),
        )
        return sk, _readonly(perm)

    @property
    def names(self) -> tuple[str, ...]:
        """Joint names."""
        return self._names

    @property
    def parents(self) -> np.ndarray:
        """Parent index per joint (``-1``: root), read-only int64."""
        return self._parents

    @property
    def translations(self) -> np.ndarray:
        """Rest local translations ``(J, 3)`` (read-only)."""
        return self._t

    @property
    def rotations(self) -> np.ndarray:
        """Rest local rotations ``(J, 4)`` (read-only)."""
        return self._r

    @property
    def scales(self) -> np.ndarray:
        """Rest local scales ``(J, 3)`` (read-only)."""
        return self._s

    def __reduce__(self) -> tuple[Any, ...]:
        # picklable (documents travel to worker processes): rebuilt from its public parts
        return (
            type(self),
            (list(self.names), self.parents, self.translations, self.rotations, self.scales),
        )

    def __len__(self) -> int:
        return len(self._names)

    def index(self, joint: str | int) -> int:
        """The index of a joint given by name (or an index, checked)."""
        if isinstance(joint, (int, np.integer)) and not isinstance(joint, bool):
            if not 0 <= int(joint) < len(self._names):
                raise InvalidArgumentError(
                    f"joint index {int(joint)} is out of range: the skeleton has "
                    f"{len(self._names)} joints"
                )
            return int(joint)
        if not isinstance(joint, str):
            raise TypeError(f"a joint is a name or an index, got {joint!r}")
        try:
            return self._index[joint]
        except KeyError:
            raise InvalidArgumentError(
                f"joint {joint!r} is not in the skeleton (its joints: "
                f"{', '.join(self._names[:8])}{', ...' if len(self._names) > 8 else ''})"
            ) from None

    def rest_pose(self) -> Pose:
        """The rest pose: the skeleton's own local transforms, shapes ``(J, ·)``.

        Examples
        --------
        >>> import slerp
        >>> slerp.Skeleton(["a"], [-1]).rest_pose().scales
        array([[1., 1., 1.]])
        """
        return Pose(self._r.copy(), self._t.copy(), self._s.copy())

    def __repr__(self) -> str:
        roots = int((self._parents < 0).sum())
        return f"Skeleton({len(self)} joints, {roots} root{'s' if roots != 1 else ''})"


class Pose:
    """Local transforms of every joint at one or more frames.

    Parameters
    ----------
    rotations : array_like, shape (..., J, 4)
        Local rotations (unit quaternions, x y z w).
    translations : array_like, shape (..., J, 3)
    scales : array_like, shape (..., J, 3)
        The same leading shape for all three: ``(M,)`` for M frames, ``()`` for one.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> p = slerp.Pose(np.tile([0, 0, 0, 1.0], (2, 3, 1)), np.zeros((2, 3, 3)), np.ones((2, 3, 3)))
    >>> p.frames, p.joints
    (2, 3)
    """

    __slots__ = ("rotations", "scales", "translations")
    # numpy arrays, or one other array-API namespace's arrays (slerp._xp.skeleton)
    rotations: np.ndarray
    translations: np.ndarray
    scales: np.ndarray

    def __init__(self, rotations: Any, translations: Any, scales: Any) -> None:
        if (xp := _xp.other(rotations, translations, scales)) is not None:
            self.rotations, self.translations, self.scales = _xps.pose_arrays(
                xp, rotations, translations, scales
            )
            return
        r = as_real_array(rotations, "rotations")
        t = as_real_array(translations, "translations")
        s = as_real_array(scales, "scales")
        if r.ndim < 2 or r.shape[-1] != 4:
            raise InvalidArgumentError(f"rotations must have shape (..., J, 4), got {r.shape}")
        lead = r.shape[:-1]
        for name, a in (("translations", t), ("scales", s)):
            if a.shape != lead + (3,):
                raise InvalidArgumentError(
                    f"{name} must have shape {lead + (3,)} to match rotations {r.shape}, "
                    f"got {a.shape}"
                )
        self.rotations = np.asarray(r, dtype=np.float64)
        self.translations = np.asarray(t, dtype=np.float64)
        self.scales = np.asarray(s, dtype=np.float64)

    @classmethod
    def _of(cls, r: np.ndarray, t: np.ndarray, s: np.ndarray) -> Pose:
        p = object.__new__(cls)
        p.rotations, p.translations, p.scales = r, t, s
        return p

    @property
    def joints(self) -> int:
        """Number of joints J."""
        return int(self.rotations.shape[-2])

    @property
    def frames(self) -> int | None:
        """Number of frames (the product of the leading shape), None for a single pose."""
        lead = self.rotations.shape[:-2]
        return math.prod(lead) if lead else None

    def __repr__(self) -> str:
        return f"Pose(shape={self.rotations.shape[:-1]})"


def _flat_pose(
    pose: Pose, nj: int, name: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[int, ...]]:
    if not isinstance(pose, Pose):
        raise TypeError(f"{name} must be a slerp.Pose, got {type(pose).__name__}")
    if pose.joints != nj:
        raise InvalidArgumentError(
            f"{name} has {pose.joints} joints but the skeleton has {nj}: one per joint"
        )
    lead = pose.rotations.shape[:-2]
    f = [
        np.ascontiguousarray(a, dtype=np.float64).reshape(-1, k)
        for a, k in ((pose.rotations, 4), (pose.translations, 3), (pose.scales, 3))
    ]
    return f[0], f[1], f[2], lead


def _pose_error(
    e: SlerpError, prefix: str, lead: tuple[int, ...], nj: int, names: Sequence[str] | None
) -> SlerpError:
    idx = getattr(e, "index", None)
    arg = getattr(e, "arg", None)
    if idx is None or arg is None:
        return e
    arg = arg.split(".")[-1]
    multi = tuple(int(i) for i in np.unravel_index(int(idx), lead + (nj,)))
    where = f"{prefix}.{arg}[{', '.join(map(str, multi))}]"
    if names is None:
        detail = getattr(e, "detail", str(e))
        new = type(e)(f"{where} {detail}")
        new.arg, new.index, new.detail = arg, multi, detail  # type: ignore[attr-defined]
        return new
    new = _name_joint(e, where, names, multi[-1])
    new.index = multi  # type: ignore[attr-defined]
    return new


def forward_kinematics(
    skeleton: Skeleton, pose: Pose, matrices: bool = False
) -> tuple[np.ndarray, np.ndarray] | np.ndarray:
    """World transforms of every joint: ``(world_rotations, world_positions)``.

    Each joint's local transform is glTF's ``T · R · S`` (translation, rotation, scale of the
    pose), its world transform ``W_j = W_parent · L_j`` (roots: ``W_j = L_j``). With the
    linear part ``A`` and the translation ``t``: ``A_j = A_p · R_j · diag(s_j)``,
    ``t_j = A_p · t_j,local + t_p``.

    Parameters
    ----------
    skeleton : Skeleton
    pose : Pose
        Shapes ``(M, J, ·)`` or ``(J, ·)``, J the skeleton's joints.
    matrices : bool
        Return the world matrices ``(..., J, 4, 4)`` (row-major, acting on column vectors,
        bottom row ``[0, 0, 0, 1]``) instead.

    Returns
    -------
    world_rotations : ndarray, shape (..., J, 4)
        ``q_parent ⊗ q_local`` while every scale on the joint's chain is uniform and positive
        (the world transform is then a rotation times a scale). Where non-uniform or negative
        scales make the world linear part ``A`` something else, the rotation of its polar
        decomposition ``A = R P`` (the nearest rotation to ``A``, of ``−A`` when
        ``det A < 0``).
    world_positions : ndarray, shape (..., J, 3)
        ``t_j``, exact from the composition in every case.

    Raises
    ------
    NotUnitError, NonFiniteError
        A bad pose value, naming frame and joint.
    DegenerateError
        A (nearly) singular world linear part (zero scales) where the polar rotation is needed.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["root", "tip"], [-1, 0], translations=[[0, 0, 0], [1, 0, 0]])
    >>> quarter = slerp.from_axis_angle([0, 0, 1], np.pi / 2)
    >>> pose = slerp.Pose([quarter, [0, 0, 0, 1]], sk.translations, sk.scales)
    >>> rot, pos = slerp.forward_kinematics(sk, pose)
    >>> pos.round(12) + 0.0
    array([[0., 0., 0.],
           [0., 1., 0.]])
    """
    if not isinstance(skeleton, Skeleton):
        raise TypeError(f"skeleton must be a slerp.Skeleton, got {type(skeleton).__name__}")
    if isinstance(pose, Pose) and (xp := _xp.other(pose.rotations)) is not None:
        return _xps.forward_kinematics(xp, skeleton, pose, matrices)  # type: ignore[no-any-return]
    mat = check_bool("matrices", matrices)
    nj = len(skeleton)
    r, t, s, lead = _flat_pose(pose, nj, "pose")
    try:
        wr, wp, wm = _core.forward_kinematics(skeleton._core, r, t, s, mat)
    except SlerpError as e:
        raise _pose_error(e, "pose", lead, nj, skeleton.names) from None
    if mat:
        assert wm is not None  # asked for
        return wm.reshape(lead + (nj, 4, 4))
    return wr.reshape(lead + (nj, 4)), wp.reshape(lead + (nj, 3))


def _weights(weight: Any, lead: tuple[int, ...], nj: int) -> np.ndarray:
    w = as_real_array(weight, "weight").astype(np.float64)
    full = lead + (nj,)
    axis = weight_axis(w.shape, lead, nj)
    w = w[:, None] if axis == "frame" else w[None, :] if axis == "joint" else w
    try:
        w = np.broadcast_to(w, full)
    except ValueError:
        raise InvalidArgumentError(
            f"weight must be a scalar, one per frame {lead}, one per joint ({nj},), or "
            f"broadcast to {full}; got shape {w.shape}"
        ) from None
    return np.ascontiguousarray(w).reshape(-1)


def _broadcast(p: Pose, lead: tuple[int, ...]) -> Pose:
    if p.rotations.shape[:-2] == lead:
        return p
    nj = p.joints
    return Pose._of(
        np.broadcast_to(p.rotations, lead + (nj, 4)),
        np.broadcast_to(p.translations, lead + (nj, 3)),
        np.broadcast_to(p.scales, lead + (nj, 3)),
    )


def blend(pose_a: Pose, pose_b: Pose, weight: Any, mask: Any = None) -> Pose:
    """Crossfade two poses joint by joint.

    Rotations: ``slerp(a, b, w)`` on the shorter arc (``b`` or ``−b``, whichever is nearer to
    ``a``); translations and scales: ``(1 − w) a + w b``. Weight 0 returns pose a's values and
    weight 1 pose b's, bit for bit. Near ``Ω = 0`` slerp's weights are accurate (``sinc``
    form, no switch to lerp); for rotations 180° apart (quaternion dot exactly 0) both arcs
    are equally short and the one from ``a`` to ``b`` as given is taken.

    Parameters
    ----------
    pose_a, pose_b : Pose
        The same shapes, or one of them a single pose ``(J, ·)``, used at every frame.
    weight : float or array_like
        A scalar, one per frame ``(M,)``, one per joint ``(J,)``, or anything broadcasting to
        ``(M, J)`` (a 1-D weight of length M = J is refused as ambiguous).
    mask : array_like of bool, shape (J,), optional
        Joints to blend; the others are pose a's, exactly.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["a", "b"], [-1, 0])
    >>> a = sk.rest_pose()
    >>> b = slerp.Pose(slerp.from_axis_angle([0, 0, 1], [1.0, 1.0]), [[2, 0, 0]] * 2, a.scales)
    >>> c = slerp.blend(a, b, 0.5, mask=[True, False])
    >>> c.translations
    array([[1., 0., 0.],
           [0., 0., 0.]])
    """
    if not isinstance(pose_a, Pose) or not isinstance(pose_b, Pose):
        raise TypeError("pose_a and pose_b must be slerp.Pose objects")
    if (xp := _xp.other(pose_a.rotations, pose_b.rotations, weight)) is not None:
        return _xps.blend(xp, pose_a, pose_b, weight, mask)  # type: ignore[no-any-return]
    nj = pose_a.joints
    la, lb = pose_a.rotations.shape[:-2], pose_b.rotations.shape[:-2]
    if pose_b.joints != nj or (la != lb and la and lb):
        raise InvalidArgumentError(
            f"pose_b has shape {pose_b.rotations.shape[:-1]} but pose_a has "
            f"{pose_a.rotations.shape[:-1]}: blend needs poses of the same shape (or one "
            f"single pose, used at every frame)"
        )
    if la != lb:  # one single pose against frames: use it at every frame
        lead = la or lb
        pose_a, pose_b = (_broadcast(p, lead) for p in (pose_a, pose_b))
    ra, ta, sa, lead = _flat_pose(pose_a, nj, "pose_a")
    rb, tb, sb, _ = _flat_pose(pose_b, nj, "pose_b")
    w = _weights(weight, lead, nj)
    m = None
    if mask is not None:
        mk = np.asarray(mask)
        if mk.dtype != np.bool_ or mk.shape != (nj,):
            raise InvalidArgumentError(
                f"mask must be booleans of shape ({nj},) (one per joint), got {mk.dtype} {mk.shape}"
            )
        m = np.ascontiguousarray(np.broadcast_to(mk, lead + (nj,))).reshape(-1)
    try:
        r, t, s = _core.blend((ra, ta, sa), (rb, tb, sb), w, m)
    except SlerpError as e:
        which = "pose_b" if str(getattr(e, "arg", "")).startswith("b.") else "pose_a"
        if getattr(e, "arg", None) == "weight":
            raise
        raise _pose_error(e, which, lead, nj, None) from None
    return Pose._of(r.reshape(lead + (nj, 4)), t.reshape(lead + (nj, 3)), s.reshape(lead + (nj, 3)))
