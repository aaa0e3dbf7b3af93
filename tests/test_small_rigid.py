"""The small-call path of `slerp.rigid` (`_core.small.dq*`) and of lists of rows.

Each public dual-quaternion call that has a fast path gives the general path's outcome (the
same bits, dtype and shape, or the same error naming the same argument and index) on valid
and invalid inputs of several batch shapes, and a list of rows of Python numbers (read in
Rust, not by numpy) gives the array's bits. Issue 29: one-item rigid calls on the small path.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.test_small_calls import ANY, FINITE, general, same

import slerp
from slerp._core import small

# name -> (public call, the core shapes of its array arguments: 8 a dual quaternion, 4 a
# quaternion, 3 a vector, () a parameter)
CALLS: dict[str, tuple[Callable[..., Any], tuple[Any, ...]]] = {
    "dq_from_rt": (slerp.dq_from_rt, ((4,), (3,))),
    "dq_as_rt": (slerp.dq_as_rt, ((8,),)),
    "dq_multiply": (slerp.dq_multiply, ((8,), (8,))),
    "dq_inverse": (slerp.dq_inverse, ((8,),)),
    "dq_normalize": (slerp.dq_normalize, ((8,),)),
    "dq_as_matrix": (slerp.dq_as_matrix, ((8,),)),
    "dq_as_exp_coords": (slerp.dq_as_exp_coords, ((8,),)),
    "dq_transform": (slerp.dq_transform, ((8,), (3,))),
    "dq_transform_inverse": (lambda s, x: slerp.dq_transform(s, x, inverse=True), ((8,), (3,))),
    "sclerp": (slerp.sclerp, ((8,), (8,), ())),
    "sclerp_oriented": (lambda a, b, t: slerp.sclerp(a, b, t, "oriented"), ((8,), (8,), ())),
    "dlb": (slerp.dlb, ((8,), (8,), ())),
}


@st.composite
def arg(draw: Any, core: tuple[int, ...], batch: tuple[int, ...]) -> np.ndarray:
    """Mostly valid values (unit quaternions, unit dual quaternions), sometimes anything."""
    n = int(np.prod(core, dtype=int)) * int(np.prod(batch, dtype=int))
    values = draw(st.sampled_from([FINITE, ANY]))
    raw = np.array(draw(st.lists(values, min_size=max(n, 8), max_size=max(n, 8))), dtype=float)
    if core in ((4,), (8,)) and draw(st.booleans()):
        k = int(np.prod(batch, dtype=int))
        base = np.resize(np.nan_to_num(raw), (k, 4)) * 1e-2 + [0.1, -0.2, 0.3, 0.9]
        q = slerp.normalize(base)
        if core == (4,):
            return q.reshape(batch + core)
        t = np.resize(np.nan_to_num(raw), (k, 3))
        return slerp.dq_from_rt(q, np.clip(t, -10, 10)).reshape(batch + core)
    return raw[:n].reshape(batch + core)


@pytest.mark.parametrize("name", sorted(CALLS))
@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_rigid_fast_path_equals_general_path(name: str, data: Any) -> None:
    f, cores = CALLS[name]
    shapes = [(), (1,), (3,), (2, 2), (0,)]
    batch = data.draw(st.sampled_from(shapes))
    # one argument may broadcast from one item
    other = data.draw(st.sampled_from([batch, (), (1,)]))
    args = [data.draw(arg(c, batch if i == 0 else other)) for i, c in enumerate(cores)]
    same(lambda: f(*args), lambda: f(*map(general, args)))
    if all(a.ndim == len(c) for a, c in zip(args, cores)):  # one item: lists too
        same(lambda: f(*(a.tolist() for a in args)), lambda: f(*map(general, args)))


def _valid() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q = slerp.normalize([0.1, -0.2, 0.3, 0.9])
    s0 = slerp.dq_from_rt(q, [1.0, 2.0, -0.5])
    s1 = slerp.dq_from_rt(slerp.normalize([0.4, 0.1, -0.3, 0.8]), [-1.0, 0.5, 2.0])
    return q, s0, s1


def test_the_rigid_fast_path_is_taken() -> None:
    q, s0, s1 = _valid()
    v = [1.0, 2.0, 3.0]
    assert small.dq_from_rt(q, v) is not None
    assert small.dq_from_rt(q.tolist(), np.float32([1, 2, 3])) is not None
    for op in range(5):
        assert small.dq1(op, s0) is not None
    assert isinstance(small.dq1(4, s0), tuple)
    assert small.dq2(0, s0, s1.tolist()) is not None
    assert small.dq_transform(s0, v, False) is not None
    for op in (0, 1):
        assert small.dq_pair(op, s0, s1, 0.25, True) is not None
        assert small.dq_pair(op, s0, np.stack([s1, s1]), np.float64(0.5), False) is not None
    assert small.dq2(0, s0.astype(np.float32), s1.astype(np.float32)).dtype == np.float32
    # refused: the general path then runs (and raises)
    assert small.dq1(0, q) is None  # a quaternion for a dual quaternion
    assert small.dq_transform(s0, v, 1) is None  # inverse not a bool
    assert small.dq_pair(0, s0, s1, True, True) is None  # a bool t
    assert small.dq2(0, np.stack([s0] * 3), np.stack([s1] * 2)) is None  # no broadcast


@pytest.mark.parametrize(
    ("call", "error", "where"),
    [
        (lambda s0, s1: slerp.dq_as_rt(s0 * 2), slerp.NotUnitError, "s"),
        (lambda s0, s1: slerp.dq_normalize(np.zeros(8)), slerp.DegenerateError, "s"),
        (
            lambda s0, s1: slerp.sclerp(s0, np.stack([s1, s1 * np.nan]), 0.5),
            slerp.NonFiniteError,
            "s1[1]",
        ),
        (lambda s0, s1: slerp.dlb(s0, s1, [0.1, np.inf]), slerp.NonFiniteError, "t[1]"),
        (lambda s0, s1: slerp.dq_from_rt([0, 0, 0, 2.0], [1.0, 0, 0]), slerp.NotUnitError, "q"),
        (lambda s0, s1: slerp.dq_transform(s0, [np.nan, 0, 0]), slerp.NonFiniteError, "x"),
    ],
)
def test_rigid_fast_path_errors_name_the_argument(
    call: Callable[..., Any], error: type[Exception], where: str
) -> None:
    _, s0, s1 = _valid()
    with pytest.raises(error, match="^" + re.escape(where) + " "):
        call(s0, s1)


@pytest.mark.parametrize("rows", [1, 2, 64, 300])
def test_lists_of_rows_give_the_array_bits(rows: int) -> None:
    rng = np.random.default_rng(rows)
    q = slerp.normalize(rng.normal(size=(rows, 4)))
    v = rng.normal(size=(rows, 3))
    t = rng.uniform(-0.5, 1.5, rows)
    lq, lv, lt = q.tolist(), v.tolist(), t.tolist()
    assert small.quat1(0, lq, False) is not None  # the rows read in Rust
    assert small.pair(0, lq, lq[::-1], lt, True) is not None
    for fast, ref in [
        (lambda: slerp.multiply(lq, lq[::-1]), lambda: slerp.multiply(q, q[::-1])),
        (lambda: slerp.rotate(lq, lv), lambda: slerp.rotate(q, v)),
        (lambda: slerp.slerp(lq, lq[::-1], lt), lambda: slerp.slerp(q, q[::-1], t)),
        (lambda: slerp.as_matrix(tuple(map(tuple, lq))), lambda: slerp.as_matrix(q)),
        (lambda: slerp.from_euler("xyz", lv), lambda: slerp.from_euler("xyz", v)),
        (lambda: slerp.dq_from_rt(lq, lv), lambda: slerp.dq_from_rt(q, v)),
        # ints (numpy reads them as int64, cast exactly) and a mix of ints and floats
        (
            lambda: slerp.conjugate([[0, 0, 0, 1]] * rows),
            lambda: slerp.conjugate(np.array([[0.0, 0, 0, 1]] * rows)),
        ),
    ]:
        same(fast, ref)


@pytest.mark.parametrize(
    "value",
    [
        [[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 1.0]],  # ragged
        [[0.0, 0.0, 0.0, 1.0], [True, False, False, True]],  # bools
        [[0.0, 0.0, 0.0, 1.0], [np.float32(0), 0.0, 0.0, 1.0]],  # a numpy scalar in a row
        [[0.0, 0.0, 0.0, 1.0], "abcd"],  # a string row
        [[[0.0, 0.0, 0.0, 1.0]]],  # deeper nesting: numpy converts it
    ],
)
def test_lists_of_rows_that_are_not_plain_go_to_numpy(value: Any) -> None:
    """Rows that are not plain Python numbers of the core shape are not read in Rust: numpy
    converts them, with the general path's outcome, or the general path raises its error."""
    try:
        a = np.asarray(value)
    except ValueError:
        a = None
    if a is None or a.dtype.kind not in "iuf":
        with pytest.raises(TypeError, match="^q must be an array of real numbers"):
            slerp.conjugate(value)
        return
    assert small.quat1(0, value, False) is None or a.dtype != np.bool_
    same(lambda: slerp.conjugate(value), lambda: slerp.conjugate(general(a)))
