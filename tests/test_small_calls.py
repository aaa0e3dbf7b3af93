"""The small-call fast path (``slerp._core.small``) against the general path.

Every public call with a fast path must give, through it, exactly what the general path gives:
the same values bit for bit, the same dtype, shape and type (a numpy scalar for a 0-d result),
and for bad input the same exception type, message, ``arg`` and ``index``. The general path is
reached with the same values in an ndarray subclass (the fast path takes exact arrays only);
the fast path is shown to be taken (its function returns an array) for every input form of
tests/test_input_forms.py (float32 and float64 arrays of any layout, numpy scalars, 0-d
arrays, lists, broadcast shapes), and refused (None) for bools, subclasses, objects, bad
options and shapes.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import slerp
from slerp._core import small

FINITE = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False, width=64)
# values that also hit the errors: zeros, NaN, infinities, huge and tiny numbers
ANY = st.one_of(
    FINITE,
    st.sampled_from([0.0, -0.0, np.nan, np.inf, -np.inf, 1e300, 1e-300, 1.0]),
)


class General(np.ndarray):
    """An ndarray subclass: the fast path refuses it, so a call on one runs the general path."""


def general(a: Any) -> np.ndarray:
    """The same values (and dtype: float64 unless float32) as the general path's input."""
    a = np.asarray(a)
    if a.dtype != np.float32:
        a = a.astype(np.float64)
    return a.copy().view(General)


def outcome(f: Callable[[], Any]) -> tuple[Any, ...]:
    try:
        r = f()
    except Exception as e:  # compared, not swallowed: both sides must raise alike
        return ("error", type(e), str(e), getattr(e, "arg", None), getattr(e, "index", None))
    if isinstance(r, tuple):
        return tuple(outcome(lambda x=x: x) for x in r)
    return ("value", type(r), np.asarray(r).dtype, np.shape(r), np.asarray(r).tobytes())


def same(fast: Callable[[], Any], general: Callable[[], Any]) -> None:
    a, b = outcome(fast), outcome(general)
    assert a == b


# name -> (public call on arrays, the number of quaternion / vector / matrix arguments and
# their core shapes)
CALLS: dict[str, tuple[Callable[..., Any], tuple[tuple[int, ...], ...]]] = {
    "multiply": (slerp.multiply, ((4,), (4,))),
    "dot": (slerp.dot, ((4,), (4,))),
    "angle_between": (slerp.angle_between, ((4,), (4,))),
    "conjugate": (slerp.conjugate, ((4,),)),
    "inverse": (slerp.inverse, ((4,),)),
    "normalize": (slerp.normalize, ((4,),)),
    "magnitude": (slerp.magnitude, ((4,),)),
    "rotate": (slerp.rotate, ((4,), (3,))),
    "rotate_inverse": (lambda q, v: slerp.rotate(q, v, inverse=True), ((4,), (3,))),
    "as_matrix": (slerp.as_matrix, ((4,),)),
    "as_matrix_h": (lambda q: slerp.as_matrix(q, homogeneous=True), ((4,),)),
    "from_matrix": (slerp.from_matrix, ((3, 3),)),
    "from_matrix_h": (slerp.from_matrix, ((4, 4),)),
    "as_euler": (lambda q: slerp.as_euler(q, "ZYX", degrees=True), ((4,),)),
    "as_euler_zxz": (lambda q: slerp.as_euler(q, "zxz"), ((4,),)),
    "from_euler": (lambda a: slerp.from_euler("XYZ", a, degrees=True), ((3,),)),
    "from_euler_2": (lambda a: slerp.from_euler("zx", a), ((2,),)),
    "from_euler_1": (lambda a: slerp.from_euler("y", a), ((1,),)),
    "as_rotvec": (slerp.as_rotvec, ((4,),)),
    "as_rotvec_deg": (lambda q: slerp.as_rotvec(q, degrees=True), ((4,),)),
    "from_rotvec": (slerp.from_rotvec, ((3,),)),
    "slerp": (lambda a, b: slerp.slerp(a, b, 0.3), ((4,), (4,))),
    "slerp_oriented": (lambda a, b: slerp.slerp(a, b, 1.7, "oriented"), ((4,), (4,))),
    "nlerp": (lambda a, b: slerp.nlerp(a, b, -0.25), ((4,), (4,))),
}


def unitish(draw: Any, core: tuple[int, ...], batch: tuple[int, ...], values: Any) -> np.ndarray:
    """Arrays of the core shape: often unit quaternions / rotation matrices (the valid inputs),
    sometimes anything (the errors)."""
    n = int(np.prod(core)) * int(np.prod(batch))
    raw = np.array(draw(st.lists(values, min_size=max(n, 4), max_size=max(n, 4))), dtype=float)
    if draw(st.booleans()):
        if core == (4,):
            raw = raw[:n].reshape(batch + core)
            with np.errstate(all="ignore"):
                norms = np.linalg.norm(raw, axis=-1, keepdims=True)
                return np.where(norms > 1e-3, raw / norms, raw)
        if len(core) == 2:
            d = np.clip(np.nan_to_num(np.resize(raw, 4)), -1, 1) * 1e-3
            q = slerp.normalize(np.array([0.1, -0.2, 0.3, 0.9]) + d)
            m = slerp.as_matrix(q, homogeneous=core == (4, 4))
            return np.broadcast_to(m, batch + core).copy()
    return raw[:n].reshape(batch + core)


@st.composite
def case(draw: Any, name: str) -> tuple[np.ndarray, ...]:
    _, cores = CALLS[name]
    batch = draw(st.sampled_from([(), (1,), (3,), (2, 2), (0,)]))
    return tuple(unitish(draw, c, batch, draw(st.sampled_from([FINITE, ANY]))) for c in cores)


@pytest.mark.parametrize("name", sorted(CALLS))
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_fast_path_equals_general_path(name: str, data: Any) -> None:
    f, _ = CALLS[name]
    args = data.draw(case(name))
    same(lambda: f(*args), lambda: f(*map(general, args)))
    if args[0].ndim == len(CALLS[name][1][0]):  # one item: lists and tuples too
        same(lambda: f(*(a.tolist() for a in args)), lambda: f(*map(general, args)))
        same(lambda: f(*(tuple(a.tolist()) for a in args)), lambda: f(*map(general, args)))


@pytest.mark.parametrize("name", sorted(CALLS))
def test_float32_stays_float32_and_equals_the_general_path(name: str) -> None:
    f, cores = CALLS[name]
    q = slerp.normalize([0.1, -0.2, 0.3, 0.9])
    pick = {
        (4,): q,
        (3,): np.array([0.3, -0.1, 0.2]),
        (2,): np.array([0.3, 0.1]),
        (1,): np.array([0.3]),
        (3, 3): slerp.as_matrix(q),
        (4, 4): slerp.as_matrix(q, homogeneous=True),
    }
    args = [pick[c].astype(np.float32) for c in cores]
    r32 = f(*args)
    assert np.asarray(r32).dtype == np.float32
    same(lambda: f(*args), lambda: f(*map(general, args)))


def q1() -> np.ndarray:
    return slerp.normalize(np.array([0.1, -0.2, 0.3, 0.9]))


def test_the_fast_path_is_taken_for_every_input_form() -> None:
    q = q1()
    v = [1.0, 2.0, 3.0]
    q2 = np.stack([q, q])
    assert small.quat2(0, q, q.tolist()) is not None
    assert small.quat1(1, [0, 0, 0, 2], False) is not None  # ints read as numpy reads them
    assert small.rotate(q, v, False) is not None
    assert small.from_matrix(np.eye(3).tolist()) is not None
    assert small.from_euler("z", 90, True) is not None
    assert small.pair(0, q, q, 0.5, True) is not None
    assert small.pair(0, q2, q2, np.array([0.1, 0.2]), True) is not None
    assert type(small.quat2(1, q, q)) is np.float64  # a 0-d result is a numpy scalar
    assert small.quat2(0, q.astype(np.float32), q) is not None  # mixed dtypes
    assert small.quat2(0, q.astype(np.float32), q.astype(np.float32)).dtype == np.float32
    assert small.quat2(0, q, q2) is not None  # broadcasting
    assert small.quat1(0, np.stack([q, q], axis=-1)[:, 0], False) is not None  # a strided view
    assert small.quat1(0, q2[::-1], False) is not None  # a negative stride
    assert small.quat1(4, np.asfortranarray(q2), False) is not None  # Fortran order
    assert small.quat1(0, q.astype(">f8"), False) is not None  # another byte order
    assert small.quat1(0, [np.float32(0), 0.0, 0.0, 1.0], False) is not None  # numpy scalars
    assert small.quat1(0, q2.tolist(), False) is not None  # a nested list
    assert small.pair(0, q, q, np.float64(0.5), True) is not None
    assert small.pair(0, q, q, np.float32(0.5), True) is not None
    assert small.pair(0, q, q, np.array(0.5), True) is not None
    assert small.pair(0, q, q, [0.1, 0.5], True) is not None  # t broadcast against q
    assert small.from_euler("z", np.float32(90), True).dtype == np.float32


@pytest.mark.parametrize(
    "call",
    [
        lambda q: small.quat1(0, [True, False, False, True], False),  # bools
        lambda q: small.quat1(0, q.astype(bool), False),  # a bool array
        lambda q: small.quat1(0, q.astype(complex), False),  # complex
        lambda q: small.quat1(0, [2**70, 0, 0, 1], False),  # an int beyond i64
        lambda q: small.quat1(0, [[0.0, 0.0, 1.0, 0.0], [1.0]], False),  # ragged
        lambda q: small.quat1(0, [0.0, 0.0, 1.0], False),  # wrong length
        lambda q: small.quat1(0, np.float64(1.0), False),  # a scalar for a quaternion
        lambda q: small.quat1(4, q, 1),  # homogeneous=1: not a bool
        lambda q: small.as_euler(q, "xyzx", False),  # a bad sequence
        lambda q: small.from_euler("zy", 90.0, False),  # one angle for two axes
        lambda q: small.pair(0, np.stack([q] * 2), q, np.ones(3), True),  # t not broadcasting
        lambda q: small.quat2(0, np.stack([q] * 3), np.stack([q] * 2)),  # nor q
        lambda q: small.pair(0, q, q, True, True),  # a bool t
        lambda q: small.pair(0, q, q, np.bool_(True), True),  # a numpy bool t
        lambda q: small.pair(0, q, q, "0.5", True),  # a string t
        lambda q: small.quat1(0, q.view(np.matrix), False),  # a subclass
        lambda q: small.quat1(0, q.view(General), False),  # a subclass
    ],
)
def test_the_fast_path_refuses_everything_else(call: Callable[[np.ndarray], Any]) -> None:
    assert call(q1()) is None


def test_unaligned_arrays_are_copied_by_the_fast_path() -> None:
    buf = np.zeros(4 * 8 + 1, dtype=np.uint8)
    q = np.frombuffer(buf.data, dtype=np.float64, count=4, offset=1)
    assert not q.flags.aligned
    assert small.quat1(0, q, False) is not None
    same(lambda: slerp.conjugate(q), lambda: slerp.conjugate(general(q)))


@pytest.mark.parametrize(
    ("call", "error", "where"),
    [
        (lambda: slerp.inverse([0.0, 0.0, 0.0, 0.0]), slerp.DegenerateError, "q"),
        (lambda: slerp.normalize(np.zeros((2, 4))), slerp.DegenerateError, "q[0]"),
        (lambda: slerp.rotate([0, 0, 0, 2.0], [1.0, 0, 0]), slerp.NotUnitError, "q"),
        (
            lambda: slerp.rotate(np.array([[0, 0, 0, 1.0]] * 2), [[1, 0, 0], [np.nan, 0, 0]]),
            slerp.NonFiniteError,
            "v[1]",
        ),
        (lambda: slerp.as_matrix([np.nan, 0, 0, 1.0]), slerp.NonFiniteError, "q"),
        (lambda: slerp.from_matrix(-np.eye(3)), slerp.DegenerateError, "m"),
        (lambda: slerp.from_euler("z", np.inf), slerp.NonFiniteError, "angles"),
        (lambda: slerp.slerp([0, 0, 0, 1.0], [0, 0, 0, 1.1], 0.5), slerp.NotUnitError, "q1"),
        (lambda: slerp.magnitude([0, 0, 0, 3.0]), slerp.NotUnitError, "q"),
    ],
)
def test_errors_through_the_fast_path_name_the_argument(
    call: Callable[[], Any], error: type[Exception], where: str
) -> None:
    with pytest.raises(error, match="^" + re.escape(where) + " "):
        call()


@settings(max_examples=60, deadline=None)
@given(
    st.sampled_from([(), (1,), (3,), (2, 2)]),
    st.lists(FINITE, min_size=16, max_size=16),
    st.one_of(FINITE, st.integers(-3, 3)),
    st.sampled_from(["short", "oriented"]),
)
def test_slerp_with_scalars_and_time_arrays(
    batch: tuple[int, ...], raw: list[float], t: float, path: Any
) -> None:
    n = int(np.prod(batch))
    q = np.resize(np.array(raw), (2, n, 4)) + [0, 0, 0, 2]
    q0, q1 = (slerp.normalize(x).reshape(batch + (4,)) for x in q)
    ts = np.full(batch, float(t))
    for f in (slerp.slerp, slerp.nlerp):
        # a Python number t (the fast path) and a 0-d array t (the general path)
        same(lambda f=f: f(q0, q1, t, path), lambda f=f: f(general(q0), q1, np.array(t), path))
        # a float64 array t of the batch shape (fast) and a subclass copy of q0 (general)
        same(lambda f=f: f(q0, q1, ts, path), lambda f=f: f(general(q0), q1, ts, path))


@given(st.one_of(ANY, st.integers(-720, 720)), st.booleans())
def test_from_euler_of_one_python_number(angle: float, degrees: bool) -> None:
    same(
        lambda: slerp.from_euler("y", angle, degrees=degrees),
        lambda: slerp.from_euler("y", general(np.array(angle)), degrees=degrees),
    )
