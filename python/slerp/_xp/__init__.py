"""Array-API dispatch: which namespace a call's arrays belong to (numpy → the Rust core).

Every public function of the array layer starts with one line,

    if (xp := _xp.other(q0, q1, t)) is not None: return _xpi.slerp(xp, q0, q1, t, path)

:func:`other` returns ``None`` for numpy arrays, numpy scalars, Python scalars, lists and
tuples (the numpy path, as before), recognised first by an exact type check; for anything else
it returns the array-API namespace of the call's arrays (JAX, PyTorch, ``array-api-strict``,
...), found as scipy's ``array_namespace`` does, through ``array-api-compat``. JAX and PyTorch
are looked up in ``sys.modules``, never imported: an array of theirs exists only if they are.
Two array namespaces in one call (numpy's counts) are a ``TypeError`` naming both; Python
scalars and lists mix with any namespace.

The implementations (``slerp._xp.algebra``, ``interp``, ...) are pure array-API code, written
once: the same formulas as the core, ``where`` with both branches finite, no Python control
flow on array values (``jax.jit`` / ``jax.vmap`` / autograd).
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

__all__ = ["other", "namespace_of"]

_ND = np.ndarray
#: the types that never leave the numpy path (exact types: a subclass takes the slow check)
_PLAIN = frozenset(
    {
        _ND,
        float,
        int,
        bool,
        list,
        tuple,
        np.float64,
        np.float32,
        np.int64,
        np.int32,
        type(None),
        str,
    }
)


def other(a: Any, b: Any = None, c: Any = None, d: Any = None) -> Any:
    """The array-API namespace of the arguments when it is not numpy's, else ``None``.

    Up to four arguments, fixed (no ``*args`` tuple, no loop: four exact-type look-ups are
    the whole cost on the numpy path)."""
    if type(a) in _PLAIN and type(b) in _PLAIN and type(c) in _PLAIN and type(d) in _PLAIN:
        return None
    return _find((a, b, c, d))


def _kind(x: Any) -> str | None:
    """The name of the array library ``x`` belongs to, or ``None`` for a scalar, list, ...
    that mixes with any namespace."""
    t = type(x)
    if isinstance(x, np.ndarray):
        return "numpy"
    if t in _PLAIN or isinstance(x, (np.generic, list, tuple)):
        return None
    jax = sys.modules.get("jax")
    if jax is not None and isinstance(x, jax.Array):
        return "jax"
    torch = sys.modules.get("torch")
    if torch is not None and isinstance(x, torch.Tensor):
        return "torch"
    if hasattr(t, "__array_namespace__"):
        return str(x.__array_namespace__().__name__)
    return None


def _find(xs: tuple[Any, ...]) -> Any:
    kinds: dict[str, Any] = {}
    for x in xs:
        k = _kind(x)
        if k is not None:
            kinds.setdefault(k, x)
    if not kinds or list(kinds) == ["numpy"]:
        return None
    if len(kinds) > 1:
        names = sorted(kinds)
        raise TypeError(
            f"the arguments mix arrays of {len(names)} array libraries ({', '.join(names)}): "
            "pass arrays of one library (Python scalars and lists mix with any)"
        )
    return namespace_of(next(iter(kinds.values())))


def namespace_of(x: Any) -> Any:
    """The array-API namespace of one array (array-api-compat's wrapper where needed; without
    it, a :class:`~slerp.extras.MissingExtraError` naming the ``xp`` extra)."""
    from slerp.extras import require

    require("xp", "slerp on arrays other than numpy's")
    import array_api_compat

    return array_api_compat.array_namespace(x)


def refuse(name: str, *xs: Any) -> None:
    """For a public function without an array-API implementation yet: a clear error for
    arrays of another namespace (never a silent conversion to numpy)."""
    xp = other(*xs)
    if xp is not None:
        raise TypeError(
            f"slerp.{name} takes numpy arrays only for now (no array-API implementation yet); "
            f"got arrays of {xp.__name__}"
        )
