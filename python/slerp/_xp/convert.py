"""Conversions (``slerp.convert``) and the 6D representation in any array-API namespace.

Formulas as the core's (``kernels/convert.rs``, ``kernels/matrix.rs``): quaternions are
normalised before a conversion, ``as_rotvec`` / ``as_axis_angle`` use the canonical sign,
``from_matrix`` is Bar-Itzhack's dominant eigenvector (``linalg.eigh`` of the symmetric 4×4
matrix), so non-orthogonal matrices give the nearest rotation as the numpy path does.
"""

from __future__ import annotations

import math
import sys
from typing import Any

from slerp._xp import algebra as _alg
from slerp._xp._base import (
    Args,
    batch,
    broadcast,
    check_core,
    not_finite,
    not_unit,
    safe_norm,
    sinc_sq,
    sumsq,
    unstack4,
)

_Q = "quaternions in (x, y, z, w) order"
LAYOUTS = ("columns", "rows", "interleaved")


def _np() -> Any:
    """The numpy twins (for their errors): the public module that called here, already
    loaded (looked up, not imported: no import circle)."""
    return sys.modules["slerp.convert"]


def _bool(name: str, v: Any) -> bool:
    from slerp._array import check_bool

    return check_bool(name, v)


def _one(xp: Any, q: Any, name: str, core: tuple[int, ...], what: str) -> tuple[Args, Any]:
    a = Args(xp, q)
    (q_,) = a.values
    check_core(q_, name, core, what)
    return a, q_


def matrix_of(xp: Any, q: Any) -> Any:
    """3×3 rotation matrices of (normalised) quaternions."""
    x, y, z, w = unstack4(_alg.unit(xp, q))
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    xw, yw, zw = x * w, y * w, z * w
    rows = [
        [1.0 - 2.0 * (yy + zz), 2.0 * (xy - zw), 2.0 * (xz + yw)],
        [2.0 * (xy + zw), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - xw)],
        [2.0 * (xz - yw), 2.0 * (yz + xw), 1.0 - 2.0 * (xx + yy)],
    ]
    return xp.stack([xp.stack(r, axis=-1) for r in rows], axis=-2)


def as_matrix(xp: Any, q: Any, homogeneous: bool = False) -> Any:
    h = _bool("homogeneous", homogeneous)
    a, q_ = _one(xp, q, "q", (4,), _Q)
    m = matrix_of(xp, q_)
    if h:
        z3 = xp.zeros_like(m[..., :1, :])
        m = xp.concat([m, z3], axis=-2)
        col = xp.concat([xp.zeros_like(m[..., :3, :1]), xp.ones_like(m[..., :1, :1])], axis=-2)
        m = xp.concat([m, col], axis=-1)
    return a.finish(m, not_unit(xp, q_, a.unit_tol), _np().as_matrix, q, homogeneous)


def _k_matrix(xp: Any, m: Any) -> Any:
    def e(i: int, j: int) -> Any:
        return m[..., i, j]

    rows = [
        [e(0, 0) - e(1, 1) - e(2, 2), e(1, 0) + e(0, 1), e(2, 0) + e(0, 2), e(2, 1) - e(1, 2)],
        [e(1, 0) + e(0, 1), e(1, 1) - e(0, 0) - e(2, 2), e(2, 1) + e(1, 2), e(0, 2) - e(2, 0)],
        [e(2, 0) + e(0, 2), e(2, 1) + e(1, 2), e(2, 2) - e(0, 0) - e(1, 1), e(1, 0) - e(0, 1)],
        [e(2, 1) - e(1, 2), e(0, 2) - e(2, 0), e(1, 0) - e(0, 1), e(0, 0) + e(1, 1) + e(2, 2)],
    ]
    return xp.stack([xp.stack(r, axis=-1) for r in rows], axis=-2)


def _det3(m: Any) -> Any:
    return (
        m[..., 0, 0] * (m[..., 1, 1] * m[..., 2, 2] - m[..., 1, 2] * m[..., 2, 1])
        - m[..., 0, 1] * (m[..., 1, 0] * m[..., 2, 2] - m[..., 1, 2] * m[..., 2, 0])
        + m[..., 0, 2] * (m[..., 1, 0] * m[..., 2, 1] - m[..., 1, 1] * m[..., 2, 0])
    )


def from_matrix(xp: Any, m: Any) -> Any:
    from slerp.errors import InvalidArgumentError

    a = Args(xp, m)
    (m_,) = a.values
    s = tuple(m_.shape)
    if len(s) < 2 or s[-2:] not in ((3, 3), (4, 4)):
        raise InvalidArgumentError(
            "m must have shape (..., 3, 3) or (..., 4, 4) (rotation or homogeneous matrices), "
            f"got shape {s}"
        )
    bad = not_finite(xp, m_, 2)
    if s[-1] == 4:
        row = m_[..., 3, :]
        ok = xp.all(xp.abs(row[..., :3]) <= 1e-6, axis=-1) & (xp.abs(row[..., 3] - 1.0) <= 1e-6)
        bad = bad | ~ok
        m_ = m_[..., :3, :3]
    safe = xp.where(bad[..., None, None], xp.eye(3, dtype=a.dtype, device=a.device), m_)
    k = _k_matrix(xp, safe) / 3.0
    vals, vecs = xp.linalg.eigh(k)
    q = vecs[..., :, 3]  # eigh sorts ascending: the dominant eigenvector is the last
    fro2 = xp.sum(xp.sum(safe * safe, axis=-1), axis=-1)
    # Two steps of power iteration on K/3 + c·I (c = ‖M‖_F / (3√3), 1/3 for a rotation,
    # where the other eigenvalues of K/3 are all −1/3): the eigenvector is their fixed point,
    # so the value stays eigh's, and its derivative comes from these smooth steps, the
    # eigh part multiplied by ((λ2 + c)/(λ1 + c))² ≈ 0. (The derivative of eigh's own
    # eigenvectors is ill-defined when the other three eigenvalues coincide, as they do
    # for every exact rotation.)
    c = xp.sqrt(fro2) / (3.0 * math.sqrt(3.0))
    for _ in range(2):
        q = xp.sum(k * q[..., None, :], axis=-1) + c[..., None] * q
        q = _alg.unit(xp, q)
    reflect = _det3(safe) < -1e-12 * (fro2 / 3.0) ** 1.5
    l1, l2 = vals[..., 3], vals[..., 2]
    not_unique = (l1 - l2 <= 1e-12 * xp.abs(l1)) | (l1 <= 0)
    q = _alg.unit(xp, q)
    q = q * _alg.canonical_sign(xp, q)[..., None]
    return a.finish(q, bad | reflect | not_unique, _np().from_matrix, m)


def rotvec_to_quat(xp: Any, v: Any) -> Any:
    """``(v/2·sinc(|v|/2)... , cos(|v|/2))``, smooth at ``v = 0``."""
    a2 = sumsq(xp, v)
    k = 0.5 * sinc_sq(xp, a2 / 4.0)
    small = a2 < 1e-8
    a2s = xp.where(small, xp.ones_like(a2), a2)
    c = xp.where(small, 1.0 - a2 / 8.0 + a2 * a2 / 384.0, xp.cos(xp.sqrt(a2s) / 2.0))
    return xp.concat([v * k[..., None], c[..., None]], axis=-1)


def from_rotvec(xp: Any, v: Any, degrees: bool = False) -> Any:
    deg = _bool("degrees", degrees)
    a, v_ = _one(xp, v, "v", (3,), "rotation vectors")
    r = rotvec_to_quat(xp, v_ * (math.pi / 180.0) if deg else v_)
    return a.finish(r, not_finite(xp, v_, 1), _np().from_rotvec, v, degrees)


def quat_to_rotvec(xp: Any, q: Any) -> Any:
    q = _alg.unit(xp, q)
    q = q * _alg.canonical_sign(xp, q)[..., None]
    v = q[..., :3]
    w = q[..., 3]
    s = safe_norm(xp, v)
    pos = s > 0
    k = xp.where(pos, 2.0 * xp.atan2(s, w) / xp.where(pos, s, xp.ones_like(s)), 2.0 / w)
    return v * k[..., None]


def as_rotvec(xp: Any, q: Any, degrees: bool = False) -> Any:
    deg = _bool("degrees", degrees)
    a, q_ = _one(xp, q, "q", (4,), _Q)
    r = quat_to_rotvec(xp, q_)
    r = r * (180.0 / math.pi) if deg else r
    return a.finish(r, not_unit(xp, q_, a.unit_tol), _np().as_rotvec, q, degrees)


def from_axis_angle(xp: Any, axis: Any, angle: Any, degrees: bool = False) -> Any:
    deg = _bool("degrees", degrees)
    a = Args(xp, axis, angle)
    ax, an = a.values
    check_core(ax, "axis", (3,), "rotation axes")
    broadcast({"axis": batch(ax, 1), "angle": tuple(an.shape)})
    an = an * (math.pi / 180.0) if deg else an
    n = safe_norm(xp, ax)
    u = ax / xp.where(n > 0, n, xp.ones_like(n))[..., None]
    h = an / 2.0
    r = xp.concat([u * xp.sin(h)[..., None], xp.cos(h)[..., None] + 0.0 * u[..., :1]], axis=-1)
    ident = xp.asarray([0.0, 0.0, 0.0, 1.0], dtype=a.dtype, device=a.device)
    r = xp.where((an == 0)[..., None], ident, r)
    bad = not_finite(xp, ax, 1) | ~xp.isfinite(an) | ((an != 0) & (n == 0))
    return a.finish(r, bad, _np().from_axis_angle, axis, angle, degrees)


def as_axis_angle(xp: Any, q: Any, degrees: bool = False) -> Any:
    deg = _bool("degrees", degrees)
    a, q_ = _one(xp, q, "q", (4,), _Q)
    u = _alg.unit(xp, q_)
    u = u * _alg.canonical_sign(xp, u)[..., None]
    v = u[..., :3]
    s = safe_norm(xp, v)
    ang = 2.0 * xp.atan2(s, u[..., 3])
    pos = s > 0
    x_axis = xp.asarray([1.0, 0.0, 0.0], dtype=a.dtype, device=a.device)
    axis = xp.where(pos[..., None], v / xp.where(pos, s, xp.ones_like(s))[..., None], x_axis)
    ang = ang * (180.0 / math.pi) if deg else ang
    bad = not_unit(xp, q_, a.unit_tol)
    if not a.lazy and bool(xp.any(bad)):
        _np().as_axis_angle(*(_host(q),), degrees)
    from slerp._xp._base import nan_where

    return nan_where(xp, bad, axis), nan_where(xp, bad, ang)


def _host(x: Any) -> Any:
    from slerp._xp._base import host

    return host(x)


def _finite_or_raise(bad: Any, name: str) -> None:
    """A NonFiniteError naming the first bad item (``bad`` a numpy bool array)."""
    import numpy as np

    from slerp.errors import NonFiniteError

    if not bad.any():
        return
    idx = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
    where = f"{name}[{', '.join(map(str, idx))}]" if idx else name
    detail = "contains a non-finite value (NaN or infinity)"
    e = NonFiniteError(f"{where} {detail}")
    e.arg = name  # type: ignore[attr-defined]
    e.index = idx or None  # type: ignore[attr-defined]
    e.detail = detail  # type: ignore[attr-defined]
    raise e


def from_wxyz(xp: Any, w: Any) -> Any:
    a, w_ = _one(xp, w, "a", (4,), "quaternions in (w, x, y, z) order")
    r = xp.concat([w_[..., 1:], w_[..., :1]], axis=-1)
    return a.finish(r, not_finite(xp, w_, 1), _np().from_wxyz, w)


def as_wxyz(xp: Any, q: Any) -> Any:
    a, q_ = _one(xp, q, "q", (4,), _Q)
    r = xp.concat([q_[..., 3:], q_[..., :3]], axis=-1)
    return a.finish(r, not_finite(xp, q_, 1), _np().as_wxyz, q)


def from_euler(xp: Any, seq: Any, angles: Any, degrees: bool = False) -> Any:
    import numpy as np

    from slerp._array import kernels

    if not isinstance(seq, str):
        raise TypeError(f"seq must be a string such as 'XYZ' or 'zyx', got {seq!r}")
    deg = _bool("degrees", degrees)
    kernels(np.dtype(np.float64)).check_seq(seq)  # the numpy path's check and message
    n = len(seq)
    a = Args(xp, angles)
    (an,) = a.values
    if n == 1 and (an.ndim == 0 or an.shape[-1] != 1):
        an = an[..., None]
    check_core(an, "angles", (n,), f"angles in the order of {seq!r}")
    an = an * (math.pi / 180.0) if deg else an
    intrinsic = seq.isupper()
    zero = xp.zeros_like(an[..., 0])
    q = None
    parts = []
    for k, ch in enumerate(seq.lower()):
        h = an[..., k] / 2.0
        comp = [zero, zero, zero]
        comp["xyz".index(ch)] = xp.sin(h)
        parts.append(xp.stack([*comp, xp.cos(h)], axis=-1))
    order = parts if intrinsic else parts[::-1]
    for p in order:
        q = p if q is None else _alg.mul(xp, q, p)
    return a.finish(q, not_finite(xp, an, 1), _np().from_euler, seq, angles, degrees)


# --- the 6D representation (Zhou et al., CVPR 2019) -----------------------------------------


def _layout(layout: Any) -> str:
    from slerp._array import check_choice

    return check_choice("layout", layout, LAYOUTS)


def sixd_of_matrix(xp: Any, m: Any, layout: str) -> Any:
    if layout == "columns":  # (r00, r10, r20, r01, r11, r21): Zhou et al.'s code
        return xp.concat([m[..., :, 0], m[..., :, 1]], axis=-1)
    if layout == "rows":  # (r00, r01, r02, r10, r11, r12): pytorch3d's matrix_to_rotation_6d
        return xp.concat([m[..., 0, :], m[..., 1, :]], axis=-1)
    # interleaved: M[..., :2] row-major, (r00, r01, r10, r11, r20, r21)
    return xp.reshape(m[..., :, :2], (*m.shape[:-2], 6))


def as_6d(xp: Any, q: Any, layout: str = "columns") -> Any:
    lay = _layout(layout)
    a, q_ = _one(xp, q, "q", (4,), _Q)
    r = sixd_of_matrix(xp, matrix_of(xp, q_), lay)
    return a.finish(r, not_unit(xp, q_, a.unit_tol), _np().as_matrix, q)


def _cross(xp: Any, a: Any, b: Any) -> Any:
    return xp.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


def _normed(xp: Any, v: Any, ok: Any, fallback: Any) -> Any:
    n = safe_norm(xp, v)
    return xp.where(ok[..., None], v / xp.where(ok, n, xp.ones_like(n))[..., None], fallback)


def gram_schmidt(xp: Any, a1: Any, a2: Any) -> Any:
    """Columns ``b1, b2, b3 = b1 × b2`` of a rotation from two 3-vectors; rank-deficient
    input: ``a1 = 0`` gives ``b1 = x``; ``a2`` parallel to ``b1`` (or zero) gives ``b2`` the
    unit vector ``b1 × e`` normalised, ``e`` the axis of ``b1``'s smallest component."""
    n1 = safe_norm(xp, a1)
    one, zero = xp.ones_like(a1[..., 0]), xp.zeros_like(a1[..., 0])
    ex = xp.stack([one, zero, zero], axis=-1)
    b1 = _normed(xp, a1, n1 > 0, ex)
    u = a2 - xp.sum(b1 * a2, axis=-1)[..., None] * b1
    eps = float(xp.finfo(a1.dtype).eps)
    ok2 = sumsq(xp, u) > (eps * eps) * sumsq(xp, a2)
    ok2 = ok2 & (sumsq(xp, u) > 0)
    ab = xp.abs(b1)
    k = xp.argmin(ab, axis=-1)
    e = xp.stack([xp.astype(k == i, a1.dtype) for i in range(3)], axis=-1)
    c = _cross(xp, b1, e)
    fb = c / safe_norm(xp, c)[..., None]
    b2 = _normed(xp, u, ok2, fb)
    b3 = _cross(xp, b1, b2)
    return xp.stack([b1, b2, b3], axis=-1)  # columns


def _dev(x: Any) -> Any:
    import array_api_compat as compat

    return compat.device(x)


def quat_of_rotation(xp: Any, m: Any) -> Any:
    """Quaternion (canonical sign) of an exact rotation matrix: Shepperd's method, the
    largest of ``4w², 4x², 4y², 4z²`` chosen by ``where`` with every branch's square root
    kept positive, so both sides of every ``where`` are finite."""

    def e(i: int, j: int) -> Any:
        return m[..., i, j]

    tr = e(0, 0) + e(1, 1) + e(2, 2)
    cands = [1.0 + 2.0 * e(0, 0) - tr, 1.0 + 2.0 * e(1, 1) - tr, 1.0 + 2.0 * e(2, 2) - tr, 1.0 + tr]
    best = xp.argmax(xp.stack(cands, axis=-1), axis=-1)
    tiny = xp.ones_like(tr)

    def branch(i: int) -> Any:
        s = 2.0 * xp.sqrt(xp.where(best == i, cands[i], tiny))  # 4·(component), > 0 there
        if i == 3:
            comps = [e(2, 1) - e(1, 2), e(0, 2) - e(2, 0), e(1, 0) - e(0, 1), s * s / 4.0]
        elif i == 0:
            comps = [s * s / 4.0, e(0, 1) + e(1, 0), e(0, 2) + e(2, 0), e(2, 1) - e(1, 2)]
        elif i == 1:
            comps = [e(0, 1) + e(1, 0), s * s / 4.0, e(1, 2) + e(2, 1), e(0, 2) - e(2, 0)]
        else:
            comps = [e(0, 2) + e(2, 0), e(1, 2) + e(2, 1), s * s / 4.0, e(1, 0) - e(0, 1)]
        return xp.stack(comps, axis=-1) / s[..., None]

    q = branch(3)
    for i in range(3):
        q = xp.where((best == i)[..., None], branch(i), q)
    q = _alg.unit(xp, q)
    return q * _alg.canonical_sign(xp, q)[..., None]


def matrix_of_6d(xp: Any, d: Any, layout: str) -> Any:
    if layout == "columns":
        a1, a2 = d[..., 0:3], d[..., 3:6]
    elif layout == "rows":
        a1, a2 = d[..., 0:3], d[..., 3:6]
    else:
        a1 = xp.stack([d[..., 0], d[..., 2], d[..., 4]], axis=-1)
        a2 = xp.stack([d[..., 1], d[..., 3], d[..., 5]], axis=-1)
    cols = gram_schmidt(xp, a1, a2)
    # rows layout: b1, b2, b3 are the rows (pytorch3d's rotation_6d_to_matrix)
    return xp.matrix_transpose(cols) if layout == "rows" else cols


def from_6d(xp: Any, d: Any, layout: str = "columns") -> Any:
    lay = _layout(layout)
    a, d_ = _one(xp, d, "d", (6,), f"6D rotations in the {lay!r} layout")
    bad = not_finite(xp, d_, 1)
    d_ = xp.where(bad[..., None], xp.zeros_like(d_), d_)  # finite on both sides
    q = quat_of_rotation(xp, matrix_of_6d(xp, d_, lay))
    if not a.lazy and bool(xp.any(bad)):
        _raise_non_finite(xp, bad, "d")
    from slerp._xp._base import nan_where

    return nan_where(xp, bad, q)


def _raise_non_finite(xp: Any, bad: Any, name: str) -> None:
    import numpy as np

    _finite_or_raise(np.asarray(_host(bad)), name)


def from_6d_numpy(d: Any, layout: str) -> Any:
    """The numpy path of ``from_6d``: the same code on numpy (no array-api-compat)."""
    import numpy as np

    from slerp._array import as_real_array, result_dtype

    lay = _layout(layout)
    a = as_real_array(d, "d")
    check_core(a, "d", (6,), f"6D rotations in the {lay!r} layout")
    a = a.astype(result_dtype(d), copy=False)
    _finite_or_raise(~np.all(np.isfinite(a), axis=-1), "d")
    with np.errstate(all="ignore"):  # the unused sides of the wheres
        q = quat_of_rotation(np, matrix_of_6d(np, a, lay))
    return q
