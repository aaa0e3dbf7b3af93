"""The less common parts of :class:`slerp.scipy.Rotation`: Modified Rodrigues Parameters,
Davenport angles, ``align_vectors`` with its sensitivity matrix, ``reduce``, the rotation
groups and ``mean``'s axis rule.

Each is a few calls of slerp's array layer (products, axis-angle, Euler angles, matrices,
Wahba's problem in the core); the short closed forms that remain (MRP's rational map, the
angle between Davenport axes, the 3×3 sensitivity matrix of one alignment problem, the group
elements as constants) are numpy arithmetic here.
"""

from __future__ import annotations

import math
from typing import Any, cast

import numpy as np

from slerp import algebra, convert, vectors
from slerp.errors import DegenerateError, InvalidArgumentError, NonFiniteError
from slerp.scipy._base import _asfloat, _gimbal_warning, quat_from_matrix

_F = np.float64


# --- Modified Rodrigues Parameters ---------------------------------------------------------


def quat_from_mrp(mrp: Any) -> np.ndarray:
    """``q = (2p, 1 − |p|²) / (1 + |p|²)`` for MRPs ``p = n tan(θ/4)``."""
    p = _asfloat(mrp, "mrp")
    if p.ndim == 0 or p.shape[-1] != 3:
        raise InvalidArgumentError(f"Expected `mrp` to have shape (..., 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise InvalidArgumentError("`mrp` contains NaN or infinity")
    s = np.einsum("...i,...i->...", p, p)[..., None]
    q: np.ndarray = np.concatenate([2.0 * p, 1.0 - s], axis=-1) / (1.0 + s)
    return q


def quat_as_mrp(q: np.ndarray) -> np.ndarray:
    """``p = ±v / (1 + |w|)``, the sign that makes ``w ≥ 0`` (so ``|p| ≤ 1``, θ ≤ π)."""
    w = q[..., 3:4]
    sign = np.where(w < 0, -1.0, 1.0)
    p: np.ndarray = sign * q[..., :3] / (1.0 + np.abs(w))
    return p


# --- Davenport angles ----------------------------------------------------------------------


def _order(order: Any) -> bool:
    """True for extrinsic."""
    if order in ("e", "extrinsic"):
        return True
    if order in ("i", "intrinsic"):
        return False
    raise InvalidArgumentError(
        "order should be 'e'/'extrinsic' for extrinsic sequences or 'i'/'intrinsic' for "
        f"intrinsic sequences, got {order}"
    )


def _unit_axes(axes: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(axes, axis=-1, keepdims=True)
    if np.any(n == 0) or not np.all(np.isfinite(n)):
        raise DegenerateError("Davenport axes must be finite and non-zero vectors")
    u: np.ndarray = axes / n
    return u


def _orthogonal(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.all(np.abs(np.einsum("...i,...i->...", a, b)) <= 1e-7))


def quat_from_davenport(axes: Any, order: Any, angles: Any, degrees: bool) -> np.ndarray:
    """The product of the rotations about each axis by its angle: extrinsic
    ``R = R(n_k, a_k) ... R(n_1, a_1)``, intrinsic ``R = R(n_1, a_1) ... R(n_k, a_k)``."""
    extrinsic = _order(order)
    ax = _asfloat(axes, "axes")
    if ax.ndim == 0 or ax.shape[-1] != 3:
        raise InvalidArgumentError("Axes must be vectors of length 3.")
    ax = np.atleast_2d(ax)
    an = np.atleast_1d(_asfloat(angles, "angles"))
    k = ax.shape[-2]
    if not 1 <= k <= 3:
        raise InvalidArgumentError(f"Expected up to 3 axes, got {k}")
    ax = _unit_axes(ax)
    for i in range(k - 1):
        if not _orthogonal(ax[..., i, :], ax[..., i + 1, :]):
            raise InvalidArgumentError("Consecutive axes must be orthogonal.")
    try:
        np.broadcast_shapes(ax.shape[:-1], an.shape)
        ok = an.shape[-1] == k
    except ValueError:
        ok = False
    if not ok:
        raise InvalidArgumentError(
            f"Expected `angles` to match number of axes, got {an.shape} angles and {ax.shape} axes."
        )
    q: np.ndarray | None = None
    for i in range(k):
        qi = convert.from_axis_angle(ax[..., i, :], an[..., i], degrees=degrees)
        if q is None:
            q = qi
        else:
            q = algebra.multiply(qi, q) if extrinsic else algebra.multiply(q, qi)
    assert q is not None
    shape = np.broadcast_shapes(ax.shape[:-2], an.shape[:-1]) + (4,)
    out: np.ndarray = np.ascontiguousarray(np.broadcast_to(q, shape))
    return out


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


def quat_as_davenport(
    q: np.ndarray, axes: Any, order: Any, degrees: bool, suppress_warnings: bool
) -> np.ndarray:
    """Davenport angles by a change of frame to a proper Euler sequence.

    In extrinsic form ``R = R(n3, c) R(n2, b) R(n1, a)`` with ``n3 = R(n2, −λ) n1``,
    ``λ = atan2(n3·(n1×n2), n3·n1)`` (``n2`` negated first when λ < 0, as scipy, then the
    middle angle negated back): ``R(n2, λ) R = R(n1, c) R(n2, b + λ) R(n1, a)``, which in the
    frame ``C = [n1, n2, n1×n2]`` is the extrinsic sequence "xyx" with middle angle
    ``β = b + λ`` in [0, π] (:func:`slerp.as_euler`). So ``b = β − λ`` in [−λ, π − λ]; all
    three are then wrapped to [−π, π) as scipy's."""
    extrinsic = _order(order)
    ax = _asfloat(axes, "axes")
    if ax.ndim < 2 or ax.shape[-2] != 3:
        raise InvalidArgumentError(f"Expected 3 axes, got {ax.shape}.")
    if ax.shape[-1] != 3:
        raise InvalidArgumentError("Axes must be vectors of length 3.")
    try:
        np.broadcast_shapes(ax.shape[:-2], q.shape[:-1])
    except ValueError:
        raise InvalidArgumentError(
            f"Expected `axes` to match number of rotations, got {ax.shape} axes and "
            f"{q.shape} rotations."
        ) from None
    ax = _unit_axes(ax)
    if not (
        _orthogonal(ax[..., 0, :], ax[..., 1, :]) and _orthogonal(ax[..., 1, :], ax[..., 2, :])
    ):
        raise InvalidArgumentError("Consecutive axes must be orthogonal.")
    if ax.ndim == 2 and np.all((ax == 0) | (ax == 1)) and np.all(ax.sum(axis=1) == 1):
        # coordinate axes: the Euler sequence they name, decomposed directly
        seq = "".join("xyz"[int(i)] for i in np.argmax(ax, axis=1))
        e: np.ndarray = convert.as_euler(
            q, cast(Any, seq if extrinsic else seq.upper()), degrees=degrees
        )
        if not suppress_warnings and e.size:
            _gimbal_warning(e[..., 1], seq[0] == seq[2], degrees)
        return e
    n1, n2, n3 = ax[..., 0, :], ax[..., 1, :], ax[..., 2, :]
    if not extrinsic:
        n1, n3 = n3, n1
    lam = np.arctan2(
        np.einsum("...i,...i->...", n3, _cross(n1, n2)), np.einsum("...i,...i->...", n3, n1)
    )
    flip = lam < 0
    n2 = np.where(flip[..., None], -n2, n2)
    lam = np.abs(lam)
    frame = np.stack([n1, n2, _cross(n1, n2)], axis=-1)  # columns n1, n2, n1 x n2
    qc = convert.from_matrix(frame)
    ql = convert.from_axis_angle(n2, lam)
    qt = algebra.multiply(algebra.conjugate(qc), algebra.multiply(ql, algebra.multiply(q, qc)))
    e = convert.as_euler(qt, "xyx")
    if not suppress_warnings and e.size:
        _gimbal_warning(e[..., 1], True, False)
    mid = e[..., 1] - lam
    mid = np.where(flip, -mid, mid)
    out = np.stack([e[..., 0], mid, e[..., 2]], axis=-1)
    out = (out + math.pi) % (2 * math.pi) - math.pi
    if not extrinsic:
        out = out[..., ::-1]
    out = np.ascontiguousarray(out)
    return np.degrees(out) if degrees else out


# --- align_vectors -------------------------------------------------------------------------


def align(
    a: Any, b: Any, weights: Any, return_sensitivity: bool
) -> tuple[np.ndarray, np.float64, np.ndarray | None]:
    """scipy's ``align_vectors``: the primary-vector branch (one pair, or one infinite
    weight) by :func:`slerp.align_vectors`, the weighted problem by Kabsch's SVD (scipy's),
    and the sensitivity matrix ``mean(w) / ζ · (κ I + B Bᵀ)`` of the singular values of
    ``B = Σ wᵢ aᵢ bᵢᵀ`` (sign-corrected), ``ζ = (s1 + s2)(s2 + s3)(s3 + s1)``,
    ``κ = s1 s2 + s2 s3 + s3 s1``."""
    x = _asfloat(a, "a")
    y = _asfloat(b, "b")
    x2 = np.atleast_2d(x)
    y2 = np.atleast_2d(y)
    if x2.shape[-1] != 3:
        raise InvalidArgumentError(
            f"Expected input `a` to have shape (3,) or (N, 3), got {x.shape}"
        )
    if y2.shape[-1] != 3:
        raise InvalidArgumentError(
            f"Expected input `b` to have shape (3,) or (N, 3), got {y.shape}"
        )
    if x2.shape != y2.shape:
        raise InvalidArgumentError(
            f"Expected inputs `a` and `b` to have same shapes, got {x.shape} and {y.shape} "
            "respectively."
        )
    if x2.ndim > 2:
        raise InvalidArgumentError(
            f"Expected inputs `a` and `b` to have shape (3,) or (N, 3), got {x.shape} and "
            f"{y.shape} respectively."
        )
    n = x2.shape[0]
    if not (np.all(np.isfinite(x2)) and np.all(np.isfinite(y2))):
        raise NonFiniteError("`a` and `b` must be finite (they contain NaN or infinity)")
    w = None
    if weights is not None:
        w = _asfloat(weights, "weights")
        if np.any(np.isnan(w)):
            raise NonFiniteError("`weights` contains NaN")
        if w.ndim != 1:
            raise InvalidArgumentError(
                f"Expected `weights` to be 1 dimensional, got shape {w.shape}."
            )
        if n > 1 and w.shape[0] != n:
            raise InvalidArgumentError(
                "Expected `weights` to have number of values equal to number of input vectors, "
                f"got {w.shape[0]} values and {n} vectors."
            )
        if np.any(w < 0):
            raise InvalidArgumentError("`weights` may not contain negative values")
        if np.sum(np.isinf(w)) > 1:
            raise InvalidArgumentError("Only one infinite weight is allowed")
        if n == 1 and w.shape[0] == 1:
            w = None  # one pair: the primary-vector branch whatever its weight
    primary = n == 1 or (w is not None and bool(np.any(np.isinf(w))))
    if primary:
        if return_sensitivity:
            raise InvalidArgumentError(
                "Cannot return sensitivity matrix with an infinite weight or one vector pair"
            )
        k = 0 if w is None or n == 1 else int(np.argmax(np.isinf(w)))
        if np.linalg.norm(x2[k]) == 0 or np.linalg.norm(y2[k]) == 0:
            raise InvalidArgumentError("Cannot align zero length primary vectors")
    if primary:
        q, rssd = vectors.align_vectors(x2, y2, w)
        return q, np.float64(rssd), None
    # Kabsch's method as scipy's: the SVD of B = Σ wᵢ aᵢ bᵢᵀ of this one problem (3×3), its
    # rotation U diag(1, 1, ±1) Vᵀ to a quaternion in the core. (slerp.align_vectors solves the
    # same problem by Davenport's eigenvector, which is ~1e-7 off for weights 1e10 apart.)
    ww = np.ones(n) if w is None else w
    bm = np.einsum("i,ij,ik->jk", ww, x2, y2)
    u, s, vh = np.linalg.svd(bm)
    if np.linalg.det(u @ vh) < 0:
        s = s.copy()
        s[-1] = -s[-1]
        u = u.copy()
        u[:, -1] = -u[:, -1]
    if not np.all(np.isfinite(s)):
        raise InvalidArgumentError("`a`, `b` and `weights` must be finite")
    if s[1] + s[2] <= 1e-16 * s[0] or s[0] == 0:
        raise DegenerateError(
            "Optimal rotation is not uniquely or poorly defined for the given sets of vectors "
            "(their pairs with non-zero weight are parallel, or all weights are zero)"
        )
    c = u @ vh
    q = quat_from_matrix(c)
    resid = x2 - vectors.rotate(q, y2)
    rssd = math.sqrt(float(np.sum(ww * np.einsum("ij,ij->i", resid, resid))))
    sens = None
    if return_sensitivity:
        zeta = (s[0] + s[1]) * (s[1] + s[2]) * (s[2] + s[0])
        kappa = s[0] * s[1] + s[1] * s[2] + s[2] * s[0]
        sens = np.mean(ww) / zeta * (kappa * np.eye(3) + bm @ bm.T)
    return q, np.float64(rssd), sens


# --- mean's axes, reduce -------------------------------------------------------------------


def mean_axes(axis: Any, nd: int, shape: tuple[int, ...], what: str) -> tuple[int, ...]:
    """scipy's ``axis`` rule of ``mean``: None (all), an int or a tuple of ints, in bounds."""
    if axis is None:
        return tuple(range(nd))
    if isinstance(axis, (int, np.integer)) and not isinstance(axis, bool):
        items: tuple[int, ...] = (int(axis),)
    elif isinstance(axis, tuple) and all(
        isinstance(a, (int, np.integer)) and not isinstance(a, bool) for a in axis
    ):
        items = tuple(int(a) for a in axis)
    else:
        raise InvalidArgumentError("`axis` must be None, int, or tuple of ints.")
    if items and (min(items) < -nd or max(items) > nd - 1):
        raise InvalidArgumentError(f"axis {axis} is out of bounds for {what} with shape {shape}.")
    return tuple(sorted({a % nd for a in items}))


def reduce_quats(
    p: np.ndarray, left: np.ndarray | None, right: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """For each ``p``: the ``l p r`` (``l`` in ``left``, ``r`` in ``right``) of largest
    ``|w|`` (smallest angle), and the indices of ``l`` and ``r`` (None for a missing group)."""
    single = p.ndim == 1
    pf = p.reshape(-1, 4)
    ident = np.array([[0.0, 0.0, 0.0, 1.0]])
    lq = ident if left is None else left.reshape(-1, 4)
    rq = ident if right is None else right.reshape(-1, 4)
    nl, nr = lq.shape[0], rq.shape[0]
    best = np.empty(pf.shape[0], dtype=np.intp)
    step = max(1, 4_000_000 // max(1, nl * nr))
    for s in range(0, pf.shape[0], step):
        prod = algebra.multiply(
            algebra.multiply(lq[:, None, None, :], pf[None, s : s + step, None, :]),
            rq[None, None, :, :],
        )
        w = np.abs(prod[..., 3])  # (nl, chunk, nr)
        best[s : s + step] = np.argmax(np.moveaxis(w, 1, 0).reshape(w.shape[1], -1), axis=1)
    li, ri = best // nr, best % nr
    out = algebra.multiply(algebra.multiply(lq[li], pf), rq[ri])
    out = out.reshape(p.shape)
    return (
        out,
        None if left is None else (li if not single else li.reshape(1)),
        None if right is None else (ri if not single else ri.reshape(1)),
    )


# --- rotation groups -----------------------------------------------------------------------

_PHI = (1 + math.sqrt(5)) / 2


def _dedupe(q: np.ndarray) -> np.ndarray:
    """One of each ±q pair, in order of first appearance."""
    c = algebra.canonical(q)
    keep: list[int] = []
    for i in range(c.shape[0]):
        if not any(np.abs(c[i] - c[j]).max() < 1e-9 for j in keep):
            keep.append(i)
    return q[keep]


def _hurwitz() -> np.ndarray:
    """The 24 Hurwitz units: ±1, ±i, ±j, ±k and (±1 ± i ± j ± k)/2."""
    out = [np.eye(4)[i] * s for i in (3, 0, 1, 2) for s in (1, -1)]
    for sx in (1, -1):
        for sy in (1, -1):
            for sz in (1, -1):
                for sw in (1, -1):
                    out.append(0.5 * np.array([sx, sy, sz, sw]))
    return np.array(out)


def _even_perms() -> list[tuple[int, ...]]:
    import itertools

    out = []
    for p in itertools.permutations(range(4)):
        inv = sum(1 for i in range(4) for j in range(i + 1, 4) if p[i] > p[j])
        if inv % 2 == 0:
            out.append(p)
    return out


def _icosians() -> np.ndarray:
    """The 120 unit icosians: the Hurwitz units and the even permutations of
    ½(±1, ±φ⁻¹, ±φ, 0) placed in (x, y, z, w) — the orientation whose icosahedron has the
    vertices (0, ±1, ±φ) and their cyclic permutations."""
    base = (0.5, 0.5 / _PHI, 0.5 * _PHI, 0.0)
    out = list(_hurwitz())
    for perm in _even_perms():
        for signs in np.ndindex(2, 2, 2):
            v = np.zeros(4)
            s = [1 - 2 * k for k in signs] + [1]
            for src, dst in enumerate(perm):
                v[dst] = base[src] * s[src]
            out.append(v)
    return np.array(out)


def _axis_vec(axis: str) -> tuple[np.ndarray, np.ndarray]:
    """The cyclic axis and the first half-turn axis of a dihedral group about it (X: y,
    Y: z, Z: x, as scipy's prisms)."""
    e = np.eye(3)
    i = "XYZ".index(axis.upper())
    return e[i], e[(i + 1) % 3]


def group_quats(group: Any, axis: Any) -> np.ndarray:
    """The elements of a rotation group (scipy's names and orientations)."""
    if not isinstance(group, str):
        raise InvalidArgumentError("`group` argument must be a string")
    permitted = ["X", "Y", "Z", "x", "y", "z"]
    if not isinstance(axis, str) or axis not in permitted:
        raise InvalidArgumentError("`axis` must be one of " + ", ".join(permitted))
    if group in ("I", "O", "T"):
        if group == "I":
            q = _icosians()
        elif group == "O":
            rows = list(_hurwitz())
            for i in range(4):
                for j in range(i + 1, 4):
                    for si in (1, -1):
                        for sj in (1, -1):
                            v = np.zeros(4)
                            v[i], v[j] = si / math.sqrt(2), sj / math.sqrt(2)
                            rows.append(v)
            q = np.array(rows)
        else:
            q = _hurwitz()
        return np.ascontiguousarray(_dedupe(q))
    if len(group) < 2 or group[0] not in "CD" or not group[1:].isdigit():
        raise InvalidArgumentError("`group` must be one of 'I', 'O', 'T', 'Dn', 'Cn'")
    n = int(group[1:])
    if n <= 0:
        raise InvalidArgumentError("Group order must be positive")
    c, first = _axis_vec(axis)
    ang = 2 * math.pi * np.arange(n) / n
    qs = convert.from_axis_angle(c, ang)
    if group[0] == "C":
        return np.ascontiguousarray(qs)
    # half-turns about the axes in the plane normal to c, at angles π k / n from `first`
    turns = convert.from_axis_angle(c, math.pi * np.arange(n) / n)
    half_axes = vectors.rotate(turns, first)
    flips = convert.from_axis_angle(half_axes, math.pi)
    return np.ascontiguousarray(np.concatenate([qs, flips]))
