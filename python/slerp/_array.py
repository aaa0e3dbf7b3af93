"""Argument checking, dtype selection and broadcasting shared by every public function.

The Rust core works on contiguous slices whose inputs hold either one item per output or a
single item (length-1 broadcasting). This module turns numpy arguments into such slices:
it checks types and shapes, picks float32 or float64, broadcasts the batch shapes under numpy
rules (copying only an argument that is partially broadcast), calls one core kernel, and turns
the flat item index in a core error back into a numpy index of the user's own array.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from slerp import _core
from slerp.errors import InvalidArgumentError, SlerpError

F32 = np.dtype(np.float32)
F64 = np.dtype(np.float64)


def as_real_array(x: Any, name: str) -> np.ndarray:
    """``np.asarray(x)``, refusing what is not real numbers."""
    if isinstance(x, (str, bytes)):
        raise TypeError(f"{name} must be an array of real numbers, got {type(x).__name__}")
    if _is_scipy_rotation(x):
        # refused everywhere (not only where quaternions are expected): read as a quaternion
        # array it would be taken silently for vectors, angles or matrices elsewhere
        raise TypeError(
            f"{name} is a scipy Rotation; slerp works on quaternion arrays: pass "
            f"slerp.from_scipy({name}) (x, y, z, w) instead"
        )
    try:
        a = np.asarray(x)
    except (ValueError, TypeError) as e:  # ragged lists and the like
        raise TypeError(f"{name} must be an array of real numbers: {e}") from None
    if a.dtype.kind not in "iuf":
        raise TypeError(f"{name} must be an array of real numbers, got dtype {a.dtype}")
    return a


def _is_scipy_rotation(x: Any) -> bool:
    """A ``scipy.spatial.transform.Rotation`` (recognised without importing scipy)."""
    t = type(x)
    return t.__module__.startswith("scipy.spatial.transform") and hasattr(x, "as_quat")


def result_dtype(*xs: Any) -> np.dtype[Any]:
    """float32 when every array argument is float32 (Python scalars do not count), else
    float64."""
    kinds = [
        np.asarray(x).dtype
        for x in xs
        if not (not isinstance(x, np.generic) and isinstance(x, numbers.Real))
    ]
    if kinds and all(k == F32 for k in kinds):
        return F32
    return F64


def kernels(dtype: np.dtype) -> Any:
    """The core submodule for a dtype."""
    return _core.f32 if dtype == F32 else _core.f64


def check_choice(name: str, value: Any, options: Sequence[str]) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string, one of {list(options)}, got {value!r}")
    if value not in options:
        raise InvalidArgumentError(f"{name} must be one of {list(options)}, got {value!r}")
    return value


def check_bool(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_core(a: np.ndarray, name: str, core: tuple[int, ...], what: str) -> None:
    """Check the trailing (core) dimensions of an argument."""
    k = len(core)
    if a.ndim < k or tuple(a.shape[a.ndim - k :]) != core:
        want = "(..., " + ", ".join(map(str, core)) + ")" if core else "(...)"
        raise InvalidArgumentError(f"{name} must have shape {want} ({what}), got shape {a.shape}")


def map_one(
    op: str,
    x: Any,
    name: str,
    core: tuple[int, ...],
    what: str,
    core_out: tuple[int, ...],
    *extra: Any,
) -> Any:
    """Check one array argument, broadcast it, and run the core kernel ``op`` as
    ``op(out, x, *extra)``, returning the result shaped ``batch + core_out``."""
    a = as_real_array(x, name)
    check_core(a, name, core, what)
    dt = result_dtype(x)
    b = Batch(dt, {name: (a, core)})
    out = b.empty(core_out)
    b.call(getattr(kernels(dt), op), out, b[name], *extra)
    return b.shaped(out, core_out)


class Batch:
    """Arguments broadcast against each other, flattened for one core call."""

    def __init__(self, dtype: np.dtype, args: dict[str, tuple[np.ndarray, tuple[int, ...]]]):
        self.dtype = dtype
        self.own: dict[str, tuple[int, ...]] = {}
        shapes = []
        for name, (a, core) in args.items():
            b = tuple(a.shape[: a.ndim - len(core)])
            self.own[name] = b
            shapes.append(b)
        try:
            self.shape: tuple[int, ...] = np.broadcast_shapes(*shapes)
        except ValueError:
            desc = ", ".join(f"{n} {s}" for n, s in self.own.items())
            raise InvalidArgumentError(
                f"the batch shapes of the arguments do not broadcast together: {desc}"
            ) from None
        self.n = math.prod(self.shape)
        self.flat: dict[str, np.ndarray] = {}
        for name, (a, core) in args.items():
            size = math.prod(self.own[name])
            if size == self.n:
                f = np.ascontiguousarray(a, dtype=dtype).reshape((self.n, *core))
            elif size == 1:
                f = np.ascontiguousarray(a, dtype=dtype).reshape((1, *core))
            else:
                f = np.ascontiguousarray(np.broadcast_to(a, self.shape + core), dtype=dtype)
                f = f.reshape((self.n, *core))
            self.flat[name] = f

    def __getitem__(self, name: str) -> np.ndarray:
        return self.flat[name]

    def empty(self, core: tuple[int, ...]) -> np.ndarray:
        return np.empty((self.n, *core), dtype=self.dtype)

    def shaped(self, out: np.ndarray, core: tuple[int, ...]) -> Any:
        r = out.reshape(self.shape + core)
        return r[()] if r.ndim == 0 else r

    def call(self, fn: Callable[..., Any], *args: Any) -> None:
        """Run a core kernel, relocating a core error to the user's index."""
        core_call(fn, *args, shape=self.shape, own=self.own)


def core_call(
    fn: Callable[..., Any],
    *args: Any,
    own: dict[str, tuple[int, ...]],
    shape: tuple[int, ...] | None = None,
) -> Any:
    """``fn(*args)``, with a core error relocated to the user's own index (see
    :func:`relocate`): the one place every caller of the core turns flat indices back.
    ``shape`` is the batch shape the kernel ran over; ``None`` when each argument was run
    over its own shape (a track's keys, its query times)."""
    try:
        return fn(*args)
    except SlerpError as e:
        s = own.get(getattr(e, "arg", None) or "", ()) if shape is None else shape
        raise relocate(e, s, own) from None


def quat_keys(
    x: Any, name: str = "rotations", n: int | None = None, of: str = "times"
) -> np.ndarray:
    """A ``(K, 4)`` float64 C-contiguous array of quaternion keys (checked shape; ``n``: the
    number of keys required, one per entry of ``of``)."""
    a = as_real_array(x, name)
    if a.ndim != 2 or a.shape[1] != 4:
        raise InvalidArgumentError(
            f"{name} must have shape (K, 4) (quaternions in (x, y, z, w) order), got shape "
            f"{a.shape}"
        )
    if n is not None and a.shape[0] != n:
        raise InvalidArgumentError(
            f"{name} has {a.shape[0]} keys but {of} has {n}: they must have one each"
        )
    return np.ascontiguousarray(a, dtype=np.float64)


def small_error(e: SlerpError, args: dict[str, tuple[Any, int]]) -> SlerpError:
    """A core error of the small-call fast path (``_core.small``) relocated as the general
    path relocates it: ``args`` maps each argument's name to the user's value and its number
    of core (trailing) dimensions; the batch shapes broadcast as the fast path broadcast them.
    """
    own = {}
    for name, (x, core) in args.items():
        s = tuple(np.shape(x))
        own[name] = s[: len(s) - core]
    return relocate(e, np.broadcast_shapes(*own.values()), own)


def relocate(
    e: SlerpError,
    shape: tuple[int, ...],
    own: dict[str, tuple[int, ...]],
    multi: tuple[int, ...] | None = None,
) -> SlerpError:
    """Rewrite a core error so that its index is a numpy index into the named argument.

    ``shape`` is the broadcast batch shape the kernel ran over and ``own`` each argument's own
    batch shape; ``multi`` overrides the index in ``shape`` when the caller already knows it.
    """
    arg = getattr(e, "arg", None)
    flat = getattr(e, "index", None)
    detail = getattr(e, "detail", str(e))
    if arg not in own or flat is None:
        return e
    s = own[arg]
    if multi is None and shape and not 0 <= int(flat) < math.prod(shape):
        # an index past the batch (e.g. "times[0]" of an empty track): no item to point at
        new = type(e)(f"{arg} {detail}")
        new.arg = arg  # type: ignore[attr-defined]
        new.index = None  # type: ignore[attr-defined]
        new.detail = detail  # type: ignore[attr-defined]
        return new
    if multi is None:
        multi = tuple(int(i) for i in np.unravel_index(int(flat), shape)) if shape else ()
    tail = tuple(int(m) for m in multi[len(multi) - len(s) :]) if s else ()
    index = tuple(0 if d == 1 else m for m, d in zip(tail, s))
    where = f"{arg}[{', '.join(map(str, index))}]" if s else arg
    new = type(e)(f"{where} {detail}")
    new.arg = arg  # type: ignore[attr-defined]
    new.index = index if s else None  # type: ignore[attr-defined]
    new.detail = detail  # type: ignore[attr-defined]
    return new


def weight_axis(shape: tuple[int, ...], lead: tuple[int, ...], nj: int) -> str | None:
    """How a 1-D pose weight of ``shape`` applies to poses of batch shape ``lead`` over
    ``nj`` joints: ``"frame"`` (one per pose), ``"joint"`` (one per joint) or ``None`` (as it
    broadcasts); a length that is both is refused (:func:`slerp.blend`'s rule, every
    namespace)."""
    if len(shape) != 1 or not lead:
        return None
    m = math.prod(lead)
    if len(lead) == 1 and shape[0] == m and m != nj:
        return "frame"
    if shape[0] == nj and (len(lead) != 1 or m != nj):
        return "joint"
    if len(lead) == 1 and m == nj and shape[0] == nj:
        raise InvalidArgumentError(
            f"weight of shape {shape} is ambiguous: the poses have {m} frames and {nj} "
            "joints; pass weight[:, None] (per frame) or weight[None, :] (per joint)"
        )
    return None
