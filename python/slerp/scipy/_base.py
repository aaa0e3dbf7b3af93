"""What the façade's modules share: scipy's argument checks and messages, and the core calls
behind the conversions (scipy's homogeneous matrices and signs)."""

from __future__ import annotations

import math
import numbers
import operator
import warnings
from typing import Any

import numpy as np

from slerp import algebra
from slerp._array import core_call, relocate
from slerp._core import f64 as _k
from slerp._core import small as _small
from slerp.errors import (
    DegenerateError,
    InvalidArgumentError,
    NonFiniteError,
    SlerpError,
)

_F = np.float64
_GIMBAL = 1e-7  # scipy's threshold (radians) for its gimbal-lock warning
_SEQ_CACHE: dict[tuple[str, bool], bool] = {}
#: the Euler sequences ``_check_seq`` has accepted: of 1 to 3 axes, and of 3 (the calls' own
#: fast check, a set lookup)
SEQ_OK: set[str] = set()
SEQ3_OK: set[str] = set()


def _fail(cls: type[SlerpError], msg: str, cause: SlerpError | None = None) -> SlerpError:
    """A slerp error with scipy's message (and slerp's, naming the item, after it)."""
    text = msg if cause is None else f"{msg} ({cause})"
    e = cls(text)
    e.arg = getattr(cause, "arg", None)  # type: ignore[attr-defined]
    e.index = getattr(cause, "index", None)  # type: ignore[attr-defined]
    e.detail = text  # type: ignore[attr-defined]
    return e


def _asfloat(x: Any, name: str) -> np.ndarray:
    """``x`` as a float64 array (booleans, strings and objects refused)."""
    if isinstance(x, (str, bytes)):
        raise TypeError(f"{name} must be an array of real numbers, got {type(x).__name__}")
    try:
        a = np.asarray(x)
    except (ValueError, TypeError) as e:
        raise TypeError(f"{name} must be an array of real numbers: {e}") from None
    if a.dtype.kind not in "iuf":
        raise TypeError(f"{name} must be an array of real numbers, got dtype {a.dtype}")
    return a.astype(_F, copy=False)


def _check_seq(seq: Any, three: bool) -> bool:
    """Validate an Euler sequence as scipy does; True when it is intrinsic (upper case)."""
    key = (seq, three) if isinstance(seq, str) else None
    if key is not None and key in _SEQ_CACHE:
        return _SEQ_CACHE[key]
    if not isinstance(seq, str):
        raise TypeError(f"seq must be a string such as 'xyz' or 'ZXZ', got {seq!r}")
    if three and len(seq) != 3:
        raise InvalidArgumentError(f"Expected 3 axes, got {seq}.")
    if not 1 <= len(seq) <= 3:
        raise InvalidArgumentError(
            f"Expected axis specification to be a non-empty string of up to 3 characters, got {seq}"
        )
    intrinsic = all(c in "XYZ" for c in seq)
    if not intrinsic and not all(c in "xyz" for c in seq):
        raise InvalidArgumentError(
            f"Expected axes from `seq` to be from ['x', 'y', 'z'] or ['X', 'Y', 'Z'], got {seq}"
        )
    if any(seq[i] == seq[i + 1] for i in range(len(seq) - 1)):
        raise InvalidArgumentError(f"Expected consecutive axes to be different, got {seq}")
    _SEQ_CACHE[(seq, three)] = intrinsic
    if type(seq) is str:
        SEQ_OK.add(seq)
        if len(seq) == 3:
            SEQ3_OK.add(seq)
    return intrinsic


def _lock_bounds(proper: bool, degrees: bool) -> tuple[float, float]:
    """``(lo, hi)``: scipy's gimbal-lock warning is due when the middle angle is ``<= lo`` or
    ``>= hi`` (within 1e-7 rad of its lock values; see :func:`_gimbal_warning`). The same
    rule as the core's ``scipy_compat::near_lock`` (the small-call path's flag)."""
    eps = math.degrees(_GIMBAL) if degrees else _GIMBAL
    half = 90.0 if degrees else math.pi / 2
    return (eps, 2 * half - eps) if proper else (-(half - eps), half - eps)


#: ``_lock_bounds`` by (proper, degrees)
LOCK = {(p, d): _lock_bounds(p, d) for p in (False, True) for d in (False, True)}


def _gimbal_warning(middle: np.ndarray, proper: bool, degrees: bool) -> None:
    """scipy's gimbal-lock warning: the middle angle within 1e-7 rad of its lock values."""
    lo, hi = LOCK[bool(proper), bool(degrees)]
    if np.any((middle <= lo) | (middle >= hi)):
        _warn_gimbal(stacklevel=4)


def _warn_gimbal(stacklevel: int = 3) -> None:
    """scipy's gimbal-lock ``UserWarning``, attributed to the caller of the public method
    (``stacklevel`` counted from here)."""
    warnings.warn(
        "Gimbal lock detected: the middle angle is within 1e-7 rad of its lock value, "
        "where the first and third angles are not unique. (slerp returns an exact "
        "decomposition and sets the third angle to zero only at exact lock; scipy sets it "
        "to zero within 1e-7 rad of lock.)",
        UserWarning,
        stacklevel=stacklevel,
    )


def _is_int(x: object) -> bool:
    """An integer (Python's or numpy's), not a bool."""
    return isinstance(x, (numbers.Integral, np.integer)) and type(x) is not bool


def _shape_arg(num: Any, shape: Any) -> tuple[int, ...] | None:
    """The batch shape of ``identity`` / ``random`` (None: one rotation)."""
    if num is not None and shape is not None:
        raise InvalidArgumentError("Only one of `num` or `shape` can be specified.")
    if shape is None:
        if num is None:
            return None
        return (operator.index(num),)
    if _is_int(shape):
        return (int(shape),)
    if isinstance(shape, tuple) and all(_is_int(s) for s in shape):
        return tuple(int(s) for s in shape)
    raise InvalidArgumentError(f"`shape` must be an int or a tuple of ints or None, got {shape!r}")


def _normalized(quat: Any) -> np.ndarray:
    """``slerp.normalize`` (float64) with scipy's messages."""
    # the small-call path first (float64 arrays, lists of numbers): one core call; on a core
    # error (or anything else) the general path below runs the same kernel and raises it
    # with scipy's message
    try:
        r = _small.quat1(2, quat, False)
    except SlerpError:
        r = None
    if r is not None:
        return r  # type: ignore[no-any-return]
    quat = _asfloat(quat, "quat")  # (computed in float64 whatever the input's dtype)
    try:
        q = algebra.normalize(quat)
    except InvalidArgumentError:
        raise InvalidArgumentError(
            f"Expected `quat` to have shape (..., 4), got {np.shape(quat)}."
        ) from None
    except DegenerateError as e:
        raise _fail(DegenerateError, "Found zero norm quaternions in `quat`.", e) from None
    except NonFiniteError as e:
        raise _fail(NonFiniteError, "Found non-finite quaternions in `quat`.", e) from None
    return q


def _run(
    fn: Any, out: np.ndarray, *args: Any, batch: tuple[int, ...], name: str | tuple[str, ...]
) -> None:
    """A core kernel over flattened items, every argument named (``name``) of the batch shape
    ``batch``; an error relocated into the user's shape."""
    try:
        fn(out, *args)
    except SlerpError as e:
        names = (name,) if isinstance(name, str) else name
        raise relocate(e, batch, dict.fromkeys(names, batch)) from None


def quat_as_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of unit quaternions, scipy's homogeneous form (exact
    zeros where scipy's are): ``slerp_core::scipy_compat::as_matrix``."""
    try:  # the small-call path (see _normalized); the general one raises its error
        r = _small.quat1(6, q, False)
    except SlerpError:
        r = None
    if r is not None:
        return r  # type: ignore[no-any-return]
    if not q.flags.c_contiguous:
        q = np.ascontiguousarray(q)
    if q.ndim == 1:
        out = np.empty((1, 3, 3))
        try:
            _k.scipy_as_matrix(out, q.reshape(1, 4))
        except SlerpError as e:
            raise relocate(e, (), {"q": ()}) from None
        res: np.ndarray = out[0]
        return res
    batch = q.shape[:-1]
    out = np.empty(batch + (3, 3))
    _run(_k.scipy_as_matrix, out.reshape(-1, 3, 3), q.reshape(-1, 4), batch=batch, name="q")
    return out


def quat_from_matrix(m: np.ndarray) -> np.ndarray:
    """Quaternions (scipy's sign) of the rotations nearest to matrices (..., 3, 3), a
    non-positive determinant refused with scipy's message."""
    try:  # the small-call path (see _normalized); the general one raises its error
        r = _small.scipy_from_matrix(m)
    except SlerpError:
        r = None
    if r is not None:
        return r  # type: ignore[no-any-return]
    batch = m.shape[:-2]
    out = np.empty(batch + (4,))
    flat = np.ascontiguousarray(m, dtype=_F).reshape(-1, 3, 3)
    try:
        core_call(
            _k.scipy_from_matrix, out.reshape(-1, 4), flat, shape=batch, own={"matrix": batch}
        )
    except DegenerateError as e:
        where = getattr(e, "index", None)
        raise _fail(
            DegenerateError,
            "Non-positive determinant (left-handed or null coordinate frame) in rotation "
            f"matrix {where if where is not None else ()}",
            e,
        ) from None
    return out
