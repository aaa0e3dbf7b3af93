"""What every array-API implementation shares: arguments into one namespace, dtype and
device; safe elementwise helpers (finite on both sides of every ``where``); and the checks.

Checks. A value check runs in the array's own namespace as a mask of bad items. Where the
arrays are concrete (eager JAX, PyTorch, array-api-strict) a bad item makes the call run the
numpy path on host copies of the arguments, which raises the very error (class, argument,
index, message) a numpy call raises. Where they are lazy (inside ``jax.jit`` / ``jax.vmap``)
nothing can raise: the bad items' results are NaN.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from slerp.errors import InvalidArgumentError

#: the unit-norm tolerance of the core's checks, by float width
UNIT_TOL = {4: 1e-5, 8: 1e-6}


class Args:
    """A call's arguments in one namespace: ``xs`` converted to the arrays' float dtype
    (float32 when every array argument is float32, else float64, as the numpy path; Python
    scalars and lists take the arrays' dtype) on the arrays' device."""

    def __init__(self, xp: Any, *xs: Any) -> None:
        import array_api_compat as compat

        self.xp = xp
        arrays = [x for x in xs if _is_array(x)]
        ref = arrays[0]
        self.device = compat.device(ref)
        f32 = all(a.dtype == xp.float32 for a in arrays)
        self.dtype = xp.float32 if f32 else xp.float64
        self.lazy = any(_is_lazy(a) for a in arrays)
        self.values = tuple(self.cast(x) for x in xs)

    def cast(self, x: Any) -> Any:
        xp = self.xp
        if _is_array(x):
            return x if x.dtype == self.dtype else xp.astype(x, self.dtype)
        if isinstance(x, (list, tuple)) or not isinstance(x, (int, float, np.generic)):
            x = np.asarray(x)
            if x.dtype.kind not in "iuf":
                raise TypeError(f"expected an array of real numbers, got dtype {x.dtype}")
        return xp.asarray(x, dtype=self.dtype, device=self.device)

    @property
    def eps(self) -> float:
        return float(np.finfo(np.float32 if self.dtype == self.xp.float32 else np.float64).eps)

    @property
    def unit_tol(self) -> float:
        return UNIT_TOL[4 if self.dtype == self.xp.float32 else 8]

    def finish(
        self,
        result: Any,
        bad: Any,
        numpy_fn: Callable[..., Any],
        *args: Any,
        **kwargs: Any,
    ) -> Any:
        """``result`` with NaN where ``bad``; eagerly, a bad item raises numpy's error."""
        if bad is None:
            return result
        if not self.lazy and bool(self.xp.any(bad)):
            numpy_fn(*(host(a) for a in args), **kwargs)  # raises the numpy path's error
        return nan_where(self.xp, bad, result)


def _is_array(x: Any) -> bool:
    if isinstance(x, (np.ndarray, np.generic)):
        return False
    return hasattr(type(x), "__array_namespace__") or _is_framework_array(x)


def _is_lazy(a: Any) -> bool:
    """Values that cannot be read now: a JAX tracer (under jit, vmap, grad), a lazy
    library's array (array-api-compat's ``is_lazy_array``: Dask, ...). A concrete JAX array
    is not (array-api-compat counts every JAX array as lazy)."""
    import array_api_compat as compat

    if compat.is_jax_array(a):
        import sys

        return isinstance(a, sys.modules["jax"].core.Tracer)
    return bool(compat.is_lazy_array(a))


def _is_framework_array(x: Any) -> bool:
    import array_api_compat as compat

    return bool(compat.is_array_api_obj(x)) and not isinstance(x, (np.ndarray, np.generic))


def host(x: Any) -> Any:
    """A numpy copy of an array of any namespace (lists and scalars as they are)."""
    import array_api_compat as compat

    if isinstance(x, (int, float, list, tuple, np.ndarray, np.generic, str)) or x is None:
        return x
    if compat.is_torch_array(x):
        return x.detach().cpu().numpy()
    try:
        return np.asarray(x)
    except (TypeError, ValueError, RuntimeError):
        return np.from_dlpack(x)


def nan_where(xp: Any, bad: Any, r: Any) -> Any:
    """NaN at the bad items (``bad`` has the batch shape; ``r`` may have trailing core dims)."""
    b = bad
    while b.ndim < r.ndim:
        b = b[..., None]
    return xp.where(b, xp.asarray(math.nan, dtype=r.dtype, device=_dev(r)), r)


def _dev(x: Any) -> Any:
    import array_api_compat as compat

    return compat.device(x)


def check_core(a: Any, name: str, core: tuple[int, ...], what: str) -> None:
    """The numpy path's shape check, on any array's shape."""
    k = len(core)
    shape = tuple(a.shape)
    if len(shape) < k or shape[len(shape) - k :] != core:
        want = "(..., " + ", ".join(map(str, core)) + ")" if core else "(...)"
        raise InvalidArgumentError(f"{name} must have shape {want} ({what}), got shape {shape}")


def broadcast(own: dict[str, tuple[int, ...]]) -> tuple[int, ...]:
    """The broadcast batch shape, or the numpy path's error naming each argument's shape."""
    try:
        return tuple(np.broadcast_shapes(*own.values()))
    except ValueError:
        desc = ", ".join(f"{n} {s}" for n, s in own.items())
        raise InvalidArgumentError(
            f"the batch shapes of the arguments do not broadcast together: {desc}"
        ) from None


def batch(a: Any, core: int) -> tuple[int, ...]:
    s = tuple(a.shape)
    return s[: len(s) - core]


# --- elementwise helpers, finite on both sides of every where --------------------------------


def sumsq(xp: Any, v: Any) -> Any:
    return xp.sum(v * v, axis=-1)


def safe_norm(xp: Any, v: Any) -> Any:
    """``‖v‖`` over the last axis with gradient 0 (not NaN) at ``v = 0``."""
    s = sumsq(xp, v)
    pos = s > 0
    return xp.where(pos, xp.sqrt(xp.where(pos, s, xp.ones_like(s))), xp.zeros_like(s))


def sinc(xp: Any, x: Any) -> Any:
    """``sin x / x``; its Taylor series ``1 − x²/6 + x⁴/120`` below ``|x| < 1e-4`` (error
    below 1e-27 there), so value, gradient and second derivative are finite at 0."""
    small = xp.abs(x) < 1e-4
    xs = xp.where(small, xp.ones_like(x), x)
    x2 = x * x
    return xp.where(small, 1.0 - x2 / 6.0 + x2 * x2 / 120.0, xp.sin(xs) / xs)


def sinc_sq(xp: Any, x2: Any) -> Any:
    """``sin x / x`` as a function of ``x² ≥ 0`` (smooth at 0, where ``sinc`` of ``√x²``
    would carry an infinite derivative of the square root)."""
    small = x2 < 1e-8
    x2s = xp.where(small, xp.ones_like(x2), x2)
    x = xp.sqrt(x2s)
    return xp.where(small, 1.0 - x2 / 6.0 + x2 * x2 / 120.0, xp.sin(x) / x)


def stack_last(xp: Any, parts: list[Any]) -> Any:
    return xp.stack(parts, axis=-1)


def unstack4(q: Any) -> tuple[Any, Any, Any, Any]:
    return q[..., 0], q[..., 1], q[..., 2], q[..., 3]


def not_finite(xp: Any, a: Any, core: int) -> Any:
    """Items (over the batch shape) holding a non-finite value."""
    bad = ~xp.isfinite(a)
    for _ in range(core):
        bad = xp.any(bad, axis=-1)
    return bad


def not_unit(xp: Any, q: Any, tol: float) -> Any:
    """Quaternions whose norm is not within ``tol`` of 1 (or not finite): the core's test
    (squared norm against ``(1 ± tol)²``)."""
    n2 = sumsq(xp, q)
    lo, hi = (1.0 - tol) ** 2, (1.0 + tol) ** 2
    return ~((n2 >= lo) & (n2 <= hi)) | not_finite(xp, q, 1)


def bcast(xp: Any, x: Any, shape: tuple[int, ...]) -> Any:
    return xp.broadcast_to(x, shape)
