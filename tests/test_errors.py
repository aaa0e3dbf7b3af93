"""Bad input: every case raises a clear exception naming the argument and the first bad index."""

from __future__ import annotations

import numpy as np
import pytest

import slerp

Q = np.array([0, 0, 0, 1.0])
R = np.array([0, 0, np.sin(0.25), np.cos(0.25)])


def test_error_classes_are_value_errors():
    for cls in (
        slerp.NotUnitError,
        slerp.NonFiniteError,
        slerp.DegenerateError,
        slerp.InvalidArgumentError,
        slerp.TimesError,
    ):
        assert issubclass(cls, slerp.SlerpError)
        assert issubclass(cls, ValueError)


def test_not_unit_names_argument_and_index():
    q0 = np.tile(Q, (3, 2, 1))
    q0[2, 1] = [0, 0, 0, 1.5]
    with pytest.raises(
        slerp.NotUnitError, match=r"^q0\[2, 1\] is not a unit quaternion \(norm 1.5"
    ) as e:
        slerp.slerp(q0, R, 0.5)
    assert e.value.arg == "q0"
    assert e.value.index == (2, 1)


def test_not_unit_index_in_broadcast_argument():
    # q1 has shape (2, 1, 4) against q0 (3, 4): the index is q1's own
    q1 = np.tile(R, (2, 1, 1))
    q1[1, 0] *= 2
    with pytest.raises(slerp.NotUnitError, match=r"^q1\[1, 0\] "):
        slerp.slerp(np.tile(Q, (3, 1)), q1, 0.5)


@pytest.mark.parametrize(
    "fn",
    [slerp.slerp, slerp.nlerp, slerp.lerp],
    ids=["slerp", "nlerp", "lerp"],
)
def test_zero_quaternion(fn):
    with pytest.raises(slerp.NotUnitError, match=r"^q1 is not a unit quaternion \(norm 0"):
        fn(Q, [0, 0, 0, 0.0], 0.5)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_nonfinite_quaternion(bad):
    q = np.tile(Q, (4, 1))
    q[3, 2] = bad
    with pytest.raises(slerp.NonFiniteError, match=r"^q0\[3\] contains NaN or infinity"):
        slerp.slerp(q, R, 0.5)


def test_nonfinite_t():
    with pytest.raises(slerp.NonFiniteError, match=r"^t\[1\] contains NaN"):
        slerp.slerp(Q, R, [0.0, np.nan])


def test_last_axis_not_4():
    with pytest.raises(
        slerp.InvalidArgumentError, match=r"q0 must have shape \(\.\.\., 4\).*got shape \(3,\)"
    ):
        slerp.slerp([0, 0, 1.0], R, 0.5)
    with pytest.raises(ValueError, match=r"q must have shape \(\.\.\., 4\)"):
        slerp.normalize(np.zeros((2, 5)))


def test_shapes_do_not_broadcast():
    with pytest.raises(
        slerp.InvalidArgumentError, match=r"do not broadcast.*q0 \(3,\), q1 \(2,\), t \(\)"
    ):
        slerp.slerp(np.tile(Q, (3, 1)), np.tile(R, (2, 1)), 0.5)


def test_unknown_path():
    with pytest.raises(
        slerp.InvalidArgumentError, match=r"path must be one of \['short', 'oriented'\], got 'long'"
    ):
        slerp.slerp(Q, R, 0.5, path="long")
    with pytest.raises(TypeError, match=r"path must be a string"):
        slerp.slerp(Q, R, 0.5, path=1)


def test_unknown_keyword():
    with pytest.raises(TypeError, match="unexpected keyword argument 'shortest'"):
        slerp.slerp(Q, R, 0.5, shortest=True)  # type: ignore[call-arg]
    with pytest.raises(TypeError, match="unexpected keyword argument"):
        slerp.from_euler("xyz", [0, 0, 0], degree=True)  # type: ignore[call-arg]


@pytest.mark.parametrize("seq", ["XXY", "xyZ", "ab", "XYZW", "", "xyw", "xx", "Z Y"])
def test_unknown_euler_sequence(seq):
    with pytest.raises(slerp.InvalidArgumentError, match=r"seq must be 1 to 3 letters"):
        slerp.from_euler(seq, [0, 0, 0])
    with pytest.raises(slerp.InvalidArgumentError, match=r"seq must be 3 letters"):
        slerp.as_euler(Q, seq)


@pytest.mark.parametrize("bad", ["abc", [1 + 2j, 0, 0, 0], [True, False, False, True], None])
def test_wrong_types(bad):
    with pytest.raises(TypeError, match=r"q0 must be an array of real numbers"):
        slerp.slerp(bad, R, 0.5)


def test_ragged_input():
    with pytest.raises(TypeError, match=r"q0 must be an array of real numbers"):
        slerp.slerp([[0, 0, 0, 1.0], [0, 1.0]], R, 0.5)


def test_degrees_must_be_bool():
    with pytest.raises(TypeError, match="degrees must be True or False"):
        slerp.from_euler("xyz", [0, 0, 0], degrees="yes")


def test_normalize_zero():
    with pytest.raises(slerp.DegenerateError, match=r"^q\[1\] is the zero quaternion"):
        slerp.normalize([[1.0, 0, 0, 0], [0, 0, 0, 0]])
    with pytest.raises(slerp.DegenerateError, match=r"^q is the zero quaternion"):
        slerp.inverse([0.0, 0, 0, 0])


def test_slerp_nd_errors():
    with pytest.raises(slerp.DegenerateError, match=r"p1 is antipodal to p0"):
        slerp.slerp_nd([1.0, 0, 0], [-1.0, 0, 0], 0.5)
    with pytest.raises(slerp.NotUnitError, match=r"p0\[1\] is not a unit vector"):
        slerp.slerp_nd([[1.0, 0], [2.0, 0]], [0, 1.0], 0.5)
    with pytest.raises(slerp.InvalidArgumentError, match=r"same n >= 2"):
        slerp.slerp_nd([1.0, 0, 0], [0, 1.0], 0.5)
    with pytest.raises(slerp.InvalidArgumentError, match=r"same n >= 2"):
        slerp.slerp_nd([1.0], [1.0], 0.5)


def test_lin_mat_180_degrees_midpoint_raises():
    r = slerp.as_matrix([0, 0, 1.0, 0])  # 180° about z
    with pytest.raises(
        slerp.DegenerateError,
        match=r"^t\[1\] gives a blend of m0 and m1 that has no unique nearest rotation",
    ):
        slerp.lin_mat(np.eye(3), r, [0.25, 0.5, 0.75])
    raw = slerp.lin_mat(np.eye(3), r, 0.5, project=False)
    assert np.allclose(raw, np.diag([0, 0, 1.0]))


def test_unflip_errors():
    q = np.tile(Q, (2, 3, 1))
    q[1, 2, 0] = np.nan
    with pytest.raises(slerp.NonFiniteError, match=r"^q\[1, 2\] contains NaN"):
        slerp.unflip(q, axis=1)
    with pytest.raises(slerp.InvalidArgumentError, match=r"axis 2 is out of range"):
        slerp.unflip(q, axis=2)
    with pytest.raises(slerp.InvalidArgumentError, match=r"at least one axis"):
        slerp.unflip(Q)


def test_no_rust_panic_on_empty_and_odd_inputs():
    assert slerp.slerp(np.zeros((0, 4)), R, 0.5).shape == (0, 4)
    assert slerp.slerp(Q, R, np.zeros((2, 0))).shape == (2, 0, 4)
    assert slerp.dot(np.zeros((0, 4)), Q).shape == (0,)


def test_huge_and_tiny_values_do_not_overflow():
    assert np.allclose(slerp.normalize([0, 0, 3e300, 4e300]), [0, 0, 0.6, 0.8])
    assert np.allclose(slerp.normalize([0, 0, 3e-310, 4e-310]), [0, 0, 0.6, 0.8])
    with pytest.raises(slerp.DegenerateError, match="overflows"):
        slerp.multiply([0, 0, 0, 1e300], [0, 0, 0, 1e300])
