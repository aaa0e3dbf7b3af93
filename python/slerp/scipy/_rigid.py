"""``RigidTransform``: scipy 1.17's rigid transforms on slerp's core.

The object holds the homogeneous matrices ``_matrix`` (..., 4, 4), as scipy's does (so that
``copy=False`` shares the caller's array). Rotations go through slerp's rotation kernels,
exponential coordinates and dual quaternions through :mod:`slerp.rigid`'s core kernels
(dual quaternions: real part then dual part, each x, y, z, w — scipy's layout), composition and
application are products of the 4×4 matrices.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import Any, cast

import numpy as np

from slerp import convert, rigid, vectors
from slerp._array import Batch
from slerp._core import f64 as _k
from slerp._core import small as _small
from slerp.errors import DegenerateError, InvalidArgumentError, SlerpError
from slerp.scipy._base import (
    _asfloat,
    _fail,
    _is_int,
    _run,
    _shape_arg,
    quat_as_matrix,
    quat_from_matrix,
)
from slerp.scipy._extra import mean_axes
from slerp.scipy._rotation import Rotation, _new

__all__ = ["RigidTransform"]

_F = np.float64


def _tf(m: np.ndarray) -> RigidTransform:
    """A RigidTransform around ``m`` (float64, (..., 4, 4), owned), without checks."""
    r = object.__new__(RigidTransform)
    r._matrix = m
    return r


def _from_rt(q: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Homogeneous matrices of rotations ``q`` (..., 4) and translations ``t`` (..., 3)."""
    shape = np.broadcast_shapes(q.shape[:-1], t.shape[:-1])
    m = np.zeros(shape + (4, 4))
    m[..., :3, :3] = quat_as_matrix(q)
    m[..., :3, 3] = t
    m[..., 3, 3] = 1.0
    return m


def _check_last_row(m: np.ndarray) -> None:
    bad = np.any(m[..., 3, :] != np.array([0.0, 0.0, 0.0, 1.0]), axis=-1)
    if np.any(bad):
        idx = () if bad.ndim == 0 else tuple(int(i[0]) for i in np.nonzero(bad))
        raise DegenerateError(
            f"Expected last row of transformation matrix {idx} to be exactly [0, 0, 0, 1], "
            f"got {m[cast(Any, idx + (3, Ellipsis))]}"
        )


class RigidTransform:
    """Rigid transforms (rotation and translation): scipy's ``RigidTransform``, on slerp.

    A drop-in for ``scipy.spatial.transform.RigidTransform`` (scipy 1.17), checked by
    scipy's own tests (``tests/test_scipy_suite.py``). ``tf.apply(x) = R x + t``;
    ``a * b`` applies ``b`` first. To interpolate rigid motions (which scipy does not), use
    :func:`slerp.sclerp`, :func:`slerp.dlb` or :class:`slerp.RigidTrack` on
    :meth:`as_dual_quat`.

    Parameters
    ----------
    matrix : array_like, shape (..., 4, 4)
        Homogeneous matrices; the last row must be exactly ``[0, 0, 0, 1]``.
    normalize : bool
        Replace each rotation block by its nearest rotation (a non-positive determinant is
        refused).
    copy : bool
        With ``normalize=False``: keep a copy (default) or the float64 array itself.

    Examples
    --------
    >>> from slerp.scipy import RigidTransform, Rotation
    >>> tf = RigidTransform.from_components([1.0, 0, 0], Rotation.from_euler("z", 90, degrees=True))
    >>> tf.apply([1.0, 0, 0]).round(12) + 0.0
    array([1., 1., 0.])
    """

    __slots__ = ("_matrix",)
    _matrix: np.ndarray

    def __init__(self, matrix: Any, normalize: bool = True, copy: bool = True) -> None:
        m = _asfloat(matrix, "matrix")
        if m.ndim < 2 or m.shape[-2:] != (4, 4):
            raise InvalidArgumentError(
                f"Expected `matrix` to have shape (..., 4, 4), got {m.shape}"
            )
        _check_last_row(m)
        if normalize:
            try:
                _k.check_frames(np.ascontiguousarray(m).reshape(-1, 4, 4))
            except DegenerateError as e:
                raise _fail(
                    DegenerateError,
                    "Non-positive determinant (left-handed or null coordinate frame) in "
                    "rotation matrix",
                    e,
                ) from None
            m = np.array(m, dtype=_F, copy=True)
            m[..., :3, :3] = quat_as_matrix(convert.from_matrix(m[..., :3, :3]))
        elif copy and m is matrix:  # (a converted m is already new)
            m = np.array(m, dtype=_F, copy=True)
        self._matrix = m

    # --- constructors ----------------------------------------------------------------------

    @staticmethod
    def from_matrix(matrix: Any) -> RigidTransform:
        """From homogeneous matrices (..., 4, 4); rotation blocks made orthonormal."""
        return RigidTransform(matrix, normalize=True, copy=True)

    @staticmethod
    def from_rotation(rotation: Rotation) -> RigidTransform:
        """Pure rotations."""
        if not isinstance(rotation, Rotation):
            raise TypeError(
                f"Expected `rotation` to be a `Rotation` instance, got {type(rotation)}."
            )
        q = rotation._quat
        return _tf(_from_rt(q, np.zeros(q.shape[:-1] + (3,))))

    @staticmethod
    def from_translation(translation: Any) -> RigidTransform:
        """Pure translations (..., 3)."""
        t = _asfloat(translation, "translation")
        if t.ndim == 0 or t.shape[-1] != 3:
            raise InvalidArgumentError(
                f"Expected `translation` to have shape (..., 3), got {t.shape}."
            )
        m = np.zeros(t.shape[:-1] + (4, 4))
        m[...] = np.eye(4)
        m[..., :3, 3] = t
        return _tf(m)

    @staticmethod
    def from_components(translation: Any, rotation: Rotation) -> RigidTransform:
        """``x ↦ R x + t``: the rotation first, then the translation; shapes broadcast."""
        t = RigidTransform.from_translation(translation)._matrix[..., :3, 3]
        if not isinstance(rotation, Rotation):
            raise TypeError(
                f"Expected `rotation` to be a `Rotation` instance, got {type(rotation)}."
            )
        return _tf(_from_rt(rotation._quat, t))

    @staticmethod
    def from_exp_coords(exp_coords: Any) -> RigidTransform:
        """From exponential coordinates (twists) (..., 6): rotation vector then the linear
        velocity at the origin (the SE(3) exponential)."""
        x = _asfloat(exp_coords, "exp_coords")
        if x.ndim == 0 or x.shape[-1] != 6:
            raise InvalidArgumentError(
                f"Expected `exp_coords` to have shape (..., 6), got {x.shape}."
            )
        return _tf(rigid.dq_as_matrix(rigid.dq_from_exp_coords(x)))

    @staticmethod
    def from_dual_quat(dual_quat: Any, *, scalar_first: bool = False) -> RigidTransform:
        """From dual quaternions (..., 8), real part then dual part (each x, y, z, w unless
        ``scalar_first``), normalised as dual numbers; a zero real part is the identity
        rotation (scipy's rule)."""
        d = _asfloat(dual_quat, "dual_quat")
        if d.ndim == 0 or d.shape[-1] != 8:
            raise InvalidArgumentError(
                f"Expected `dual_quat` to have shape (..., 8), got {d.shape}."
            )
        if scalar_first:
            d = d[..., [1, 2, 3, 0, 5, 6, 7, 4]]
        zero = np.all(d[..., :4] == 0, axis=-1)
        if np.any(zero):
            d = np.array(d, copy=True)
            d[zero, 3] = 1.0
        return _tf(rigid.dq_as_matrix(rigid.dq_normalize(d)))

    @staticmethod
    def identity(num: int | None = None, *, shape: Any = None) -> RigidTransform:
        """The identity: one, ``num``, or of ``shape``."""
        if num is not None and shape is not None:
            raise InvalidArgumentError("Only one of `num` and `shape` can be specified.")
        if shape is not None and not (_is_int(shape) or isinstance(shape, tuple)):
            raise InvalidArgumentError("`shape` must be an int or a tuple of ints or None.")
        s = _shape_arg(num, shape)
        m = np.zeros((s if s is not None else ()) + (4, 4))
        m[...] = np.eye(4)
        return _tf(m)

    @staticmethod
    def concatenate(transforms: RigidTransform | Iterable[RigidTransform]) -> RigidTransform:
        """Transforms joined along the first axis (single ones count as one)."""
        if isinstance(transforms, RigidTransform):
            return _tf(np.array(transforms._matrix, copy=True))
        tfs = list(transforms)
        if not all(isinstance(x, RigidTransform) for x in tfs):
            raise TypeError("input must contain RigidTransform objects only")
        if not tfs:
            raise InvalidArgumentError("need at least one RigidTransform to concatenate")
        return _tf(
            np.concatenate([x._matrix[None] if x._matrix.ndim == 2 else x._matrix for x in tfs])
        )

    # --- representations --------------------------------------------------------------------

    def as_matrix(self) -> np.ndarray:
        """The homogeneous matrices (a copy)."""
        return np.array(self._matrix, copy=True)

    def as_components(self) -> tuple[np.ndarray, Rotation]:
        """``(translation, rotation)``."""
        return self.translation, self.rotation

    def _frames(self, fn: Any, core: int) -> np.ndarray | None:
        """``fn(out, matrices)`` of a core kernel from this object's matrices straight to
        ``(..., core)`` (what :mod:`slerp.rigid` would do after its checks, which the
        matrices held here pass); None where they are not contiguous."""
        m = self._matrix
        if not m.flags.c_contiguous:
            return None
        batch = m.shape[:-2]
        out = np.empty(batch + (core,))
        _run(fn, out.reshape(-1, core), m.reshape(-1, 4, 4), batch=batch, name="m")
        return out

    def _dq(self) -> np.ndarray:
        try:  # the small-call path; on None or an error the general one below runs
            d = _small.frames1(0, self._matrix)
        except SlerpError:
            d = None
        if d is not None:
            return d
        d = self._frames(_k.dq_from_matrix, 8)
        return rigid.dq_from_matrix(self._matrix) if d is None else d

    def as_exp_coords(self) -> np.ndarray:
        """Exponential coordinates (twists) (..., 6): ``2 log`` of the dual quaternion (one
        core kernel from the matrices, ``frames_as_exp_coords``)."""
        try:  # the small-call path; on None or an error the general one below runs
            x = _small.frames1(1, self._matrix)
        except SlerpError:
            x = None
        if x is not None:
            return x
        x = self._frames(_k.frames_as_exp_coords, 6)
        return rigid.dq_as_exp_coords(self._dq()) if x is None else x

    def as_dual_quat(self, *, scalar_first: bool = False) -> np.ndarray:
        """Unit dual quaternions (..., 8): real part (w ≥ 0) then dual part."""
        d = self._dq()
        return d[..., [3, 0, 1, 2, 7, 4, 5, 6]] if scalar_first else d

    @property
    def rotation(self) -> Rotation:
        """The rotations."""
        return _new(quat_from_matrix(self._matrix[..., :3, :3]))

    @property
    def translation(self) -> np.ndarray:
        """The translations (a copy)."""
        return np.array(self._matrix[..., :3, 3], copy=True)

    @property
    def single(self) -> bool:
        """Whether this is one transform (shape ``()``)."""
        return self._matrix.ndim == 2

    @property
    def shape(self) -> tuple[int, ...]:
        """The batch shape."""
        return tuple(self._matrix.shape[:-2])

    # --- operations -------------------------------------------------------------------------

    def apply(self, vector: Any, inverse: bool = False) -> np.ndarray:
        """``R x + t`` (``inverse``: ``Rᵀ (x − t)``) of vectors (..., 3); shapes broadcast."""
        inv = bool(inverse)
        try:  # the small-call path; on None or an error the general one below runs
            r = _small.frames2(1, self._matrix, vector, inv)
        except SlerpError:
            r = None
        if r is not None:
            return r  # type: ignore[no-any-return]
        v = _asfloat(vector, "vector")
        if v.ndim == 0 or v.shape[-1] != 3:
            raise InvalidArgumentError(f"Expected vector to have shape (..., 3), got {v.shape}.")
        m = self._matrix
        if m.shape[:-2] == v.shape[:-1] and m.flags.c_contiguous and v.flags.c_contiguous:
            # one batch shape (one transform and one vector included): no broadcasting
            out = np.empty(v.shape)
            _run(
                _k.frames_apply,
                out.reshape(-1, 3),
                m.reshape(-1, 4, 4),
                v.reshape(-1, 3),
                bool(inverse),
                batch=v.shape[:-1],
                name=("matrix", "x"),
            )
            return out
        try:
            b = Batch(np.dtype(_F), {"matrix": (self._matrix, (4, 4)), "x": (v, (3,))})
        except InvalidArgumentError:
            raise InvalidArgumentError("operands could not be broadcast together") from None
        out = b.empty((3,))
        b.call(_k.frames_apply, out, b["matrix"], b["x"], bool(inverse))
        res: np.ndarray = b.shaped(out, (3,))
        return res

    def __mul__(self, other: Any) -> RigidTransform:
        """Composition: ``a * b`` applies ``b`` first."""
        if not isinstance(other, RigidTransform):
            return NotImplemented
        a, b = self._matrix, other._matrix
        try:  # the small-call path; on None or an error the general one below runs
            r = _small.frames2(0, a, b, False, RigidTransform)
        except SlerpError:
            r = None
        if r is not None:
            return r  # type: ignore[no-any-return]
        if a.shape == b.shape and a.flags.c_contiguous and b.flags.c_contiguous:
            # one batch shape (one pair included): no broadcasting
            out = np.empty(a.shape)
            _run(
                _k.frames_multiply,
                out.reshape(-1, 4, 4),
                a.reshape(-1, 4, 4),
                b.reshape(-1, 4, 4),
                batch=a.shape[:-2],
                name=("a", "b"),
            )
            return _tf(out)
        try:
            bt = Batch(np.dtype(_F), {"a": (a, (4, 4)), "b": (b, (4, 4))})
        except InvalidArgumentError:
            raise InvalidArgumentError(
                f"Cannot broadcast {a.shape[:-2]} transforms in first to {b.shape[:-2]} "
                "transforms in second object."
            ) from None
        out = bt.empty((4, 4))
        bt.call(_k.frames_multiply, out, bt["a"], bt["b"])
        return _tf(bt.shaped(out, (4, 4)))

    def inv(self) -> RigidTransform:
        """The inverse transforms: ``[[Rᵀ, −Rᵀ t], [0, 1]]``."""
        m = self._matrix
        out = np.zeros(m.shape)
        rt = np.swapaxes(m[..., :3, :3], -1, -2)
        out[..., :3, :3] = rt
        out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, m[..., :3, 3])
        out[..., 3, 3] = 1.0
        return _tf(out)

    def __pow__(self, n: Any, modulus: Any = None) -> RigidTransform:
        """``tf ** n``: the screw of ``tf`` scaled by ``n`` (``exp(n log)``, the principal
        screw); 0 and ±1 exactly."""
        if modulus is not None:
            raise NotImplementedError("modulus not supported")
        if isinstance(n, np.ndarray) or hasattr(n, "__array__"):
            a = np.asarray(n, dtype=_F)
            if a.shape == (1,):
                a = a[0]
            elif a.ndim != 0:
                raise InvalidArgumentError("Array exponent must be a scalar")
            n = float(a)
        if n == 0:
            return RigidTransform.identity(shape=self.shape)
        if n == 1:
            return _tf(np.array(self._matrix, copy=True))
        if n == -1:
            return self.inv()
        if not self._matrix.size:
            return _tf(np.array(self._matrix, copy=True))
        return _tf(rigid.dq_as_matrix(rigid.dq_power(self._dq(), float(n))))

    def mean(self, weights: Any = None, axis: Any = None) -> RigidTransform:
        """The chordal mean of the rotations and the (weighted) mean of the translations over
        ``axis`` (default all); ``weights`` of exactly :attr:`shape`, non-negative."""
        m = self._matrix
        if m.shape[0] == 0:
            raise InvalidArgumentError("Mean of an empty rotation set is undefined.")
        ax = mean_axes(axis, m.ndim - 2, m.shape[:-2], "transform")
        w = None
        if weights is not None:
            w = _asfloat(weights, "weights")
            if np.any(w < 0):
                raise InvalidArgumentError("`weights` must be non-negative.")
            if w.shape != m.shape[:-2]:
                raise InvalidArgumentError(
                    f"Expected `weights` to match transform shape, got shape {w.shape} for "
                    f"{m.shape[:-2]} transformations."
                )
        if ax == ():
            return _tf(np.array(m, copy=True))
        q = convert.from_matrix(m[..., :3, :3])
        qm = vectors.mean(q, weights=w, axis=ax)
        t = m[..., :3, 3]
        if w is None:
            tm = np.mean(t, axis=ax)
        else:
            tm = np.sum(t * w[..., None], axis=ax) / np.sum(w[..., None], axis=ax)
        return _tf(_from_rt(qm, tm))

    # --- container protocol ----------------------------------------------------------------

    def __len__(self) -> int:
        if self._matrix.ndim == 2:
            raise TypeError("Single transform has no len")
        return int(self._matrix.shape[0])

    def __bool__(self) -> bool:
        return True

    def __iter__(self) -> Iterator[RigidTransform]:
        if self._matrix.ndim == 2:
            raise TypeError("Single transform is not iterable.")
        for i in range(self._matrix.shape[0]):
            yield _tf(np.array(self._matrix[i], copy=True))

    def _index(self, indexer: Any) -> Any:
        if isinstance(indexer, tuple):
            if any(i is Ellipsis for i in indexer):
                return indexer + (slice(None), slice(None))
            return indexer + (Ellipsis,)
        if isinstance(indexer, list) or isinstance(indexer, np.ndarray):
            a = np.asarray(indexer)
            if a.dtype == bool:
                return a
            if a.size and self._matrix.shape[0] == 0:
                raise IndexError("cannot take from an empty array")
            return a if a.size else a.astype(np.intp)
        return indexer

    def __getitem__(self, indexer: Any) -> RigidTransform:
        if self._matrix.ndim == 2:
            raise TypeError("Single transform is not subscriptable.")
        return _tf(np.array(self._matrix[self._index(indexer)], copy=True))

    def __setitem__(self, indexer: Any, value: RigidTransform) -> None:
        if self._matrix.ndim == 2:
            raise TypeError("Single transform is not subscriptable.")
        if not isinstance(value, RigidTransform):
            raise TypeError("value must be a RigidTransform object")
        if not self._matrix.flags.writeable:
            self._matrix = np.array(self._matrix, copy=True)
        self._matrix[self._index(indexer)] = value._matrix

    def __repr__(self) -> str:
        lines = repr(self.as_matrix()).splitlines()
        pre = "RigidTransform.from_matrix("
        return pre + "\n".join([lines[0]] + [" " * len(pre) + x for x in lines[1:]]) + ")"

    def __getstate__(self) -> tuple[np.ndarray, bool]:
        return (self._matrix, self._matrix.ndim == 2)

    def __setstate__(self, state: tuple[np.ndarray, bool]) -> None:
        self._matrix = np.array(state[0], dtype=_F, copy=True)
