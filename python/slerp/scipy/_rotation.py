"""``Rotation``: scipy 1.17's ``scipy.spatial.transform.Rotation`` on slerp's core.

The object holds one float64 array ``_quat`` of shape ``shape + (4,)`` (x, y, z, w), like
scipy's; every method is one or a few calls of slerp's array layer (``slerp.algebra``,
``slerp.convert``, ``slerp.vectors``), whose core validates the inputs. Messages of the errors
scipy's tests match are scipy's, followed by slerp's own (which names the offending item).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Iterator
from typing import Any, cast

import numpy as np

from slerp import algebra, convert, vectors
from slerp._array import Batch
from slerp._core import f64 as _k
from slerp._core import small as _small
from slerp.errors import InvalidArgumentError, SlerpError
from slerp.vectors import rotate as _rotate

__all__ = ["Rotation"]

from slerp.scipy._base import (
    _F,
    SEQ3_OK,
    SEQ_OK,
    _asfloat,
    _check_seq,
    _fail,
    _gimbal_warning,
    _normalized,
    _shape_arg,
    _warn_gimbal,
    quat_as_matrix,
    quat_from_matrix,
)


def _new(q: np.ndarray) -> Rotation:
    """A Rotation around ``q`` (float64, (..., 4), owned), without checks."""
    r = _alloc(Rotation)
    r._quat = q
    return r


# The one-rotation calls below run on the small-call path (slerp._core.small), which also
# builds the Rotation (its ``cls`` argument: allocated as ``object.__new__``, ``_quat`` set):
# at ~0.3 µs a call, a Python frame or an allocation here is 20 %.
_alloc = object.__new__
_q1, _q2 = _small.quat1, _small.quat2


class Rotation:
    """Rotations in 3 dimensions: scipy's ``Rotation``, computed by slerp's core.

    A drop-in for ``scipy.spatial.transform.Rotation`` (scipy 1.17): the same constructors,
    conversions, operators, indexing and N-D batches, checked by running scipy's own test
    suite against it (``tests/test_scipy_suite.py``). Quaternions are (x, y, z, w) unless
    ``scalar_first``; a single rotation has shape ``()``, a batch any shape.

    Where it differs from scipy (each documented at the method): :meth:`as_euler` and
    :meth:`as_davenport` return an exact decomposition near gimbal lock (scipy zeroes the
    third angle within 1e-7 rad of lock, off by up to ~1e-7 rad) and warn as scipy does;
    :meth:`mean` and :meth:`align_vectors` raise :class:`~slerp.errors.DegenerateError` where
    the answer is not unique (scipy returns an arbitrary one, or warns); :meth:`create_group`
    returns scipy's set of rotations in its own order. Errors are slerp's exception classes
    (all ``ValueError`` subclasses), with scipy's message first.

    Parameters
    ----------
    quat : array_like, shape (..., 4)
        Quaternions, normalised unless ``normalize=False`` (then they must be unit).
    normalize : bool
        Normalise ``quat`` (a zero quaternion is an error).
    copy : bool
        With ``normalize=False``: keep a copy (default) or ``quat`` itself when it is a
        float64 array.
    scalar_first : bool
        ``quat`` is (w, x, y, z).

    Examples
    --------
    >>> from slerp.scipy import Rotation as R
    >>> r = R.from_euler("z", 90, degrees=True)
    >>> r.apply([1.0, 0, 0]).round(12) + 0.0
    array([0., 1., 0.])
    >>> (r * r).as_rotvec().round(12) + 0.0
    array([0.        , 0.        , 3.14159265])
    """

    __slots__ = ("_quat",)
    _quat: np.ndarray

    def __init__(
        self,
        quat: Any,
        normalize: bool = True,
        copy: bool = True,
        scalar_first: bool = False,
    ) -> None:
        if normalize and not scalar_first:
            self._quat = _normalized(quat)  # the common case: one small call
            return
        q = _asfloat(quat, "quat")
        if q.ndim == 0 or q.shape[-1] != 4:
            raise InvalidArgumentError(f"Expected `quat` to have shape (..., 4), got {q.shape}.")
        if scalar_first:
            q = q[..., [1, 2, 3, 0]]
        if normalize:
            q = _normalized(q)
        elif copy and q is quat:  # (a converted or reordered q is already new)
            q = np.array(q, dtype=_F, copy=True)
        self._quat = q

    # --- constructors ----------------------------------------------------------------------

    @staticmethod
    def from_quat(quat: Any, *, scalar_first: bool = False) -> Rotation:
        """From quaternions (..., 4), normalised; (x, y, z, w) unless ``scalar_first``."""
        if not scalar_first:
            try:  # the Rotation itself built by the small call (``cls``)
                r = _q1(2, quat, False, Rotation)
            except SlerpError:
                r = None  # (raised by the general path, with scipy's message)
            if r is not None:
                return r  # type: ignore[no-any-return]
        return Rotation(quat, scalar_first=scalar_first)

    @staticmethod
    def from_matrix(matrix: Any, *, assume_valid: bool = False) -> Rotation:
        """From rotation matrices (..., 3, 3): the nearest rotation of each (polar factor);
        a non-positive determinant (a reflection, or singular) is refused. ``assume_valid``
        is accepted for scipy's signature; the nearest rotation of an exact rotation matrix is
        that rotation, so the result is the same."""
        del assume_valid  # the same answer either way (see above)
        try:  # the small-call path; the general one below raises its errors, as scipy's
            r = _small.scipy_from_matrix(matrix, Rotation)
        except SlerpError:
            r = None
        if r is not None:
            return r  # type: ignore[no-any-return]
        m = _asfloat(matrix, "matrix")
        if m.ndim < 2 or m.shape[-2:] != (3, 3):
            raise InvalidArgumentError(
                f"Expected `matrix` to have shape (..., 3, 3), got {m.shape}"
            )
        return _new(quat_from_matrix(m))

    @staticmethod
    def from_rotvec(rotvec: Any, degrees: bool = False) -> Rotation:
        """From rotation vectors (..., 3): axis × angle (radians unless ``degrees``)."""
        try:  # the small-call path; the general one below raises its errors, as scipy's
            r = _small.from_rotvec(rotvec, degrees, Rotation)
        except SlerpError:
            r = None
        if r is not None:
            return r  # type: ignore[no-any-return]
        try:
            return _new(convert.from_rotvec(rotvec, degrees=degrees))
        except InvalidArgumentError:
            raise InvalidArgumentError(
                f"Expected `rot_vec` to have shape (..., 3), got {np.shape(rotvec)}"
            ) from None

    @staticmethod
    def from_mrp(mrp: Any) -> Rotation:
        """From Modified Rodrigues Parameters ``p = n tan(θ/4)`` (..., 3):
        ``q = (2p, 1 − |p|²) / (1 + |p|²)``."""
        from slerp.scipy._extra import quat_from_mrp

        return _new(quat_from_mrp(mrp))

    @staticmethod
    def from_euler(seq: str, angles: Any, degrees: bool = False) -> Rotation:
        """From Euler angles about 1 to 3 axes (scipy's ``seq``: upper case intrinsic, lower
        case extrinsic); ``angles`` of shape (..., len(seq)), or a number for one axis."""
        if type(seq) is not str or seq not in SEQ_OK:
            _check_seq(seq, False)
        try:  # the small-call path; the general one below raises its errors, as scipy's
            r = _small.from_euler(seq, angles, degrees, Rotation)
        except SlerpError:
            r = None
        if r is not None:
            return r  # type: ignore[no-any-return]
        try:
            return _new(convert.from_euler(cast(Any, seq), angles, degrees=degrees))
        except InvalidArgumentError as e:
            raise _fail(
                InvalidArgumentError,
                "Expected last dimension of `angles` to match number of sequence axes "
                f"specified, got {np.shape(np.atleast_1d(angles))[-1:]}.",
                e,
            ) from None

    @staticmethod
    def from_davenport(axes: Any, order: str, angles: Any, degrees: bool = False) -> Rotation:
        """From Davenport angles about 1 to 3 axes (..., n, 3), consecutive ones orthogonal;
        ``order`` "e" / "extrinsic" or "i" / "intrinsic"."""
        from slerp.scipy._extra import quat_from_davenport

        return _new(quat_from_davenport(axes, order, angles, degrees))

    @staticmethod
    def identity(num: int | None = None, *, shape: Any = None) -> Rotation:
        """The identity rotation: one (``num`` and ``shape`` None), ``num``, or of ``shape``."""
        s = _shape_arg(num, shape)
        q = np.zeros((s if s is not None else ()) + (4,))
        q[..., 3] = 1.0
        return _new(q)

    @staticmethod
    def random(
        num: int | None = None,
        rng: Any = None,
        *,
        shape: Any = None,
        random_state: Any = None,
    ) -> Rotation:
        """Uniform random rotations: standard normal 4-vectors, normalised (the values of
        scipy's for the same seed). ``rng``: None (numpy's global state), a seed or a
        Generator; ``random_state`` (legacy): a seed or RandomState."""
        s = _shape_arg(num, shape)
        if rng is not None and random_state is not None:
            raise InvalidArgumentError("Only one of `rng` or `random_state` can be specified.")
        if random_state is not None:
            gen: Any = (
                random_state
                if isinstance(random_state, (np.random.RandomState, np.random.Generator))
                else np.random.RandomState(random_state)
            )
        elif rng is None:
            gen = np.random.mtrand._rand
        elif isinstance(rng, (np.random.Generator, np.random.RandomState)):
            gen = rng
        else:
            gen = np.random.default_rng(rng)
        size = (1,) if s is None else s
        g = gen.normal(size=size + (4,))
        q = algebra.normalize(g) if g.size else g
        return _new(q[0] if s is None else q)

    @staticmethod
    def concatenate(rotations: Rotation | Iterable[Rotation]) -> Rotation:
        """Rotations joined along the first axis (single ones count as one)."""
        if isinstance(rotations, Rotation):
            return _new(np.array(rotations._quat, copy=True))
        rots = list(rotations)
        if not all(isinstance(x, Rotation) for x in rots):
            raise TypeError("input must contain Rotation objects only")
        if not rots:
            raise InvalidArgumentError("need at least one Rotation to concatenate")
        return _new(np.concatenate([np.atleast_2d(x._quat) for x in rots]))

    @staticmethod
    def align_vectors(
        a: Any, b: Any, weights: Any = None, return_sensitivity: bool = False
    ) -> tuple[Rotation, float] | tuple[Rotation, float, np.ndarray]:
        """The rotation best mapping ``b`` onto ``a`` (Wahba's problem), its rssd, and with
        ``return_sensitivity`` the sensitivity matrix (scipy's). Degenerate problems raise
        :class:`~slerp.errors.DegenerateError` (scipy warns)."""
        from slerp.scipy._extra import align

        q, rssd, sens = align(a, b, weights, return_sensitivity)
        r = _new(q)
        return (r, rssd, sens) if return_sensitivity else (r, rssd)  # type: ignore[return-value]

    @classmethod
    def create_group(cls, group: str, axis: str = "Z") -> Rotation:
        """A 3D rotation group: "I" (60), "O" (24), "T" (12), "Cn", "Dn" (about ``axis``).
        The same rotations as scipy's, in this library's order."""
        from slerp.scipy._extra import group_quats

        return _new(group_quats(group, axis))

    # --- representations --------------------------------------------------------------------

    def as_quat(self, canonical: bool = False, *, scalar_first: bool = False) -> np.ndarray:
        """The quaternions (a copy); ``canonical``: the sign with w ≥ 0 (scipy's rule at
        w = 0); ``scalar_first``: (w, x, y, z)."""
        q = algebra.canonical(self._quat) if canonical else self._quat.copy()
        return q[..., [3, 0, 1, 2]] if scalar_first else q

    def as_matrix(self) -> np.ndarray:
        """Rotation matrices (..., 3, 3)."""
        return quat_as_matrix(self._quat)

    def as_rotvec(self, degrees: bool = False) -> np.ndarray:
        """Rotation vectors (..., 3), angle in [0, π]."""
        return convert.as_rotvec(self._quat, degrees=degrees)

    def as_mrp(self) -> np.ndarray:
        """Modified Rodrigues Parameters (..., 3), ``|p| ≤ 1`` (the shorter rotation)."""
        from slerp.scipy._extra import quat_as_mrp

        return quat_as_mrp(self._quat)

    def as_euler(
        self, seq: str, degrees: bool = False, *, suppress_warnings: bool = False
    ) -> np.ndarray:
        """Euler angles (..., 3) in ``seq`` (3 axes). Within 1e-7 rad of gimbal lock scipy's
        ``UserWarning`` is raised (unless ``suppress_warnings``); the angles returned there are
        an exact decomposition (slerp's), not scipy's third-angle-zero approximation."""
        if type(seq) is not str or seq not in SEQ3_OK:
            _check_seq(seq, True)  # (raises for a bad one)
        try:  # the small-call path, with the core's gimbal-lock flag; the general one raises
            r = _small.scipy_as_euler(self._quat, seq, degrees)
        except SlerpError:
            r = None
        if r is not None:
            e, near = r
            if near and not suppress_warnings:
                _warn_gimbal()
            return e
        e = convert.as_euler(self._quat, cast(Any, seq), degrees=degrees)
        if not suppress_warnings and e.size:  # (seq is all upper or all lower case: checked)
            _gimbal_warning(e[..., 1], seq[0] == seq[2], degrees)
        return e

    def as_davenport(
        self, axes: Any, order: str, degrees: bool = False, *, suppress_warnings: bool = False
    ) -> np.ndarray:
        """Davenport angles (..., 3) about three axes (consecutive ones orthogonal),
        ``order`` "e" / "extrinsic" or "i" / "intrinsic"; ranges and the gimbal-lock warning
        as scipy's (see :meth:`as_euler`)."""
        from slerp.scipy._extra import quat_as_davenport

        return quat_as_davenport(self._quat, axes, order, degrees, suppress_warnings)

    # --- operations -------------------------------------------------------------------------

    def apply(self, vectors: Any, inverse: bool = False) -> np.ndarray:
        """Rotate vectors (..., 3) (``inverse``: by the inverse rotations); the batch shapes
        broadcast."""
        try:
            return _rotate(self._quat, vectors, inverse=inverse)
        except InvalidArgumentError as e:
            shape = np.shape(vectors)
            if not shape or shape[-1] != 3:
                raise InvalidArgumentError(
                    f"Expected input of shape (..., 3), got {shape}."
                ) from None
            raise _fail(
                InvalidArgumentError,
                f"Cannot broadcast {self._quat.shape[:-1]} rotations to {shape[:-1]} vectors.",
                e,
            ) from None

    def __mul__(self, other: Any) -> Rotation:
        """Composition: ``p * q`` applies ``q`` first, then ``p`` (normalised)."""
        if not isinstance(other, Rotation):
            return NotImplemented
        p, q = self._quat, other._quat
        # renormalised as scipy's (scipy_compat::compose_into): repeated products would
        # otherwise drift from unit. One batch shape (one pair included): the small-call path
        try:
            r = _q2(3, p, q, Rotation)
        except SlerpError:
            r = None
        if r is not None:
            return r  # type: ignore[no-any-return]
        if p.ndim == 1 or q.ndim == 1:
            if p.flags.c_contiguous and q.flags.c_contiguous:
                out = np.empty(p.shape if p.ndim >= q.ndim else q.shape)
                _k.scipy_compose(out.reshape(-1, 4), p.reshape(-1, 4), q.reshape(-1, 4))
                return _new(out)
        try:
            b = Batch(np.dtype(_F), {"p": (p, (4,)), "q": (q, (4,))})
        except InvalidArgumentError:
            raise InvalidArgumentError(
                f"Cannot broadcast {p.shape[:-1]} rotations in first to {q.shape[:-1]} "
                "rotations in second object."
            ) from None
        out = b.empty((4,))
        b.call(_k.scipy_compose, out, b["p"], b["q"])
        return _new(b.shaped(out, (4,)))

    def __pow__(self, n: Any, modulus: Any = None) -> Rotation:
        """``p ** n``: the rotation about the same axis by ``n`` times the angle (the angle
        in [0, π] first): ``from_rotvec(n * p.as_rotvec())``; ``n`` = 0, ±1 exactly."""
        if modulus is not None:
            raise NotImplementedError("modulus not supported")
        if type(n) is not float and (isinstance(n, np.ndarray) or hasattr(n, "__array__")):
            a = np.asarray(n, dtype=_F)
            if a.shape == (1,):
                a = a[0]
            elif a.ndim != 0:
                raise InvalidArgumentError("Array exponent must be a scalar")
            n = float(a)
        if n == 0:
            return Rotation.identity(shape=self._quat.shape[:-1])
        if n == 1:
            return _new(np.array(self._quat, copy=True))
        if n == -1:
            return self.inv()
        q = self._quat
        if not q.size:
            return _new(np.array(q, copy=True))
        u = float(n)
        try:  # the small-call path; the general one below raises its errors
            v = _small.quat1(5, q, False)
            if v is not None:
                v *= u
                r = _small.from_rotvec(v, False, Rotation)
                if r is not None:
                    return r  # type: ignore[no-any-return]
        except SlerpError:
            pass
        return _new(convert.from_rotvec(u * convert.as_rotvec(q)))

    def inv(self) -> Rotation:
        """The inverse rotations (the conjugates; the sign of w kept)."""
        try:  # the small-call path; the general one raises its errors
            r = _q1(0, self._quat, False, Rotation)
        except SlerpError:
            r = None
        if r is not None:
            return r  # type: ignore[no-any-return]
        return _new(algebra.conjugate(self._quat))

    def magnitude(self) -> Any:
        """Rotation angles in [0, π] (a numpy scalar for a single rotation)."""
        return vectors.magnitude(self._quat)

    def approx_equal(self, other: Rotation, atol: Any = None, degrees: bool = False) -> Any:
        """Whether each pair of rotations is within ``atol`` (radians, 1e-8 by default;
        ``degrees`` needs ``atol``) of each other; broadcasts. A pair of single rotations
        gives shape (1,), as scipy."""
        if atol is None:
            if degrees:
                warnings.warn(
                    "atol must be set to use the degrees flag, defaulting to 1e-8 radians.",
                    UserWarning,
                    stacklevel=2,
                )
            tol = 1e-8
        else:
            tol = math.radians(float(atol)) if degrees else atol
        try:  # the small-call path (one shape); the general one raises its errors
            eq = _small.scipy_approx_equal(self._quat, other._quat, tol)
        except SlerpError:
            eq = None
        if eq is not None:
            return eq
        try:
            ang = algebra.angle_between(self._quat, other._quat)
        except InvalidArgumentError:
            raise InvalidArgumentError(
                f"Expected broadcastable shapes in both rotations, got {self._quat.shape[:-1]} "
                f"rotations in first and {other._quat.shape[:-1]} rotations in second object."
            ) from None
        res = np.asarray(ang < tol)
        return res.reshape(1) if res.ndim == 0 else res

    def mean(self, weights: Any = None, axis: Any = None) -> Rotation:
        """The chordal mean (Markley's eigenvector) over ``axis`` (default all), optionally
        weighted (non-negative weights broadcastable to :attr:`shape`). A mean that is not
        unique raises :class:`~slerp.errors.DegenerateError` (scipy returns one of them)."""
        from slerp.scipy._extra import mean_axes

        q = self._quat
        if q.shape[0] == 0:
            raise InvalidArgumentError("Mean of an empty rotation set is undefined.")
        ax = mean_axes(axis, q.ndim - 1, q.shape[:-1], "rotation")
        w = None
        if weights is not None:
            w = _asfloat(weights, "weights")
            if np.any(w < 0):
                raise InvalidArgumentError("`weights` must be non-negative.")
            try:
                np.broadcast_shapes(q.shape[:-1], w.shape)
            except ValueError:
                raise InvalidArgumentError(
                    "Expected `weights` to be broadcastable to rotation shape, got shape "
                    f"{w.shape} for {q.shape[:-1]} rotations."
                ) from None
            if w.ndim > q.ndim - 1:
                raise InvalidArgumentError(
                    "Expected `weights` to be broadcastable to rotation shape, got shape "
                    f"{w.shape} for {q.shape[:-1]} rotations."
                )
        if ax == ():
            return _new(np.array(q, copy=True))
        return _new(vectors.mean(q, weights=w, axis=ax))

    def reduce(
        self,
        left: Rotation | None = None,
        right: Rotation | None = None,
        return_indices: bool = False,
    ) -> Any:
        """Reduce each rotation ``p`` by the groups ``left``, ``right``: the ``l p r`` of
        smallest angle (largest ``|w|``), with the indices of ``l`` and ``r`` if asked."""
        from slerp.scipy._extra import reduce_quats

        if left is None and right is None:
            out = _new(np.array(self._quat, copy=True))
            return (out, None, None) if return_indices else out
        q, li, ri = reduce_quats(
            self._quat,
            None if left is None else left._quat,
            None if right is None else right._quat,
        )
        out = _new(q)
        return (out, li, ri) if return_indices else out

    # --- container protocol ----------------------------------------------------------------

    @property
    def single(self) -> bool:
        """Whether this is one rotation (shape ``()``)."""
        return self._quat.ndim == 1

    @property
    def shape(self) -> tuple[int, ...]:
        """The batch shape."""
        return tuple(self._quat.shape[:-1])

    def __bool__(self) -> bool:
        return True

    def __len__(self) -> int:
        if self._quat.ndim == 1:
            raise TypeError("Single rotation has no len().")
        return int(self._quat.shape[0])

    def __iter__(self) -> Iterator[Rotation]:
        if self._quat.ndim == 1:
            raise TypeError("Single rotation is not iterable.")
        for i in range(self._quat.shape[0]):
            yield _new(np.array(self._quat[i], copy=True))

    def _index(self, indexer: Any) -> Any:
        if isinstance(indexer, tuple):
            if any(i is Ellipsis for i in indexer):
                return indexer + (slice(None),)
            return indexer + (Ellipsis,)
        if isinstance(indexer, list) or (isinstance(indexer, np.ndarray) and indexer.dtype != bool):
            a = np.asarray(indexer)
            if a.dtype == bool:
                return a
            if a.size and self._quat.shape[0] == 0:
                raise IndexError("cannot do a non-empty take from an empty axes.")
            return a if a.size else a.astype(np.intp)
        return indexer

    def __getitem__(self, indexer: Any) -> Rotation:
        if self._quat.ndim == 1:
            raise TypeError("Single rotation is not subscriptable.")
        return _new(np.array(self._quat[self._index(indexer)], copy=True))

    def __setitem__(self, indexer: Any, value: Rotation) -> None:
        if self._quat.ndim == 1:
            raise TypeError("Single rotation is not subscriptable.")
        if not isinstance(value, Rotation):
            raise TypeError("value must be a Rotation object")
        if not self._quat.flags.writeable:
            self._quat = np.array(self._quat, copy=True)
        self._quat[self._index(indexer)] = value._quat

    def __repr__(self) -> str:
        lines = repr(self.as_matrix()).splitlines()
        pre = "Rotation.from_matrix("
        return pre + "\n".join([lines[0]] + [" " * len(pre) + x for x in lines[1:]]) + ")"

    def __getstate__(self) -> tuple[np.ndarray, bool]:
        return (self._quat, self._quat.ndim == 1)

    def __setstate__(self, state: tuple[np.ndarray, bool]) -> None:
        self._quat = np.array(state[0], dtype=_F, copy=True)
