"""Quaternion algebra: oracles (numpy-quaternion, scipy) and identities."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import slerp
from conftest import random_unit, rot_angle, unit_quaternions

SET = settings(deadline=None, max_examples=200)


def test_multiply_matches_numpy_quaternion():
    import quaternion as npq

    rng = np.random.default_rng(0)
    p = rng.normal(size=(100, 4))
    q = rng.normal(size=(100, 4))
    ref = npq.as_float_array(
        npq.from_float_array(slerp.as_wxyz(p)) * npq.from_float_array(slerp.as_wxyz(q))
    )
    assert np.allclose(slerp.as_wxyz(slerp.multiply(p, q)), ref, atol=1e-14)


def test_multiply_composes_rotations_like_scipy():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(1)
    p, q = random_unit(rng, 50), random_unit(rng, 50)
    ref = (Rotation.from_quat(p) * Rotation.from_quat(q)).as_quat()
    assert np.max(rot_angle(slerp.multiply(p, q), ref)) < 1e-14


def test_hamilton_units():
    i, j, k, one = np.eye(4)
    assert np.array_equal(slerp.multiply(i, j), k)
    assert np.array_equal(slerp.multiply(j, k), i)
    assert np.array_equal(slerp.multiply(k, i), j)
    assert np.array_equal(slerp.multiply(i, i), -one)


@SET
@given(unit_quaternions(), unit_quaternions())
def test_inverse_and_conjugate(p, q):
    assert np.allclose(slerp.multiply(p, slerp.inverse(p)), [0, 0, 0, 1], atol=1e-15)
    assert np.allclose(slerp.inverse(p), slerp.conjugate(p), atol=1e-15)
    assert np.allclose(slerp.inverse(3 * p), slerp.conjugate(p) / 3, atol=1e-15)


@SET
@given(st.lists(st.floats(-3, 3), min_size=3, max_size=3))
def test_exp_log_round_trip(v):
    pure = np.array([*v, 0.0])
    if np.linalg.norm(pure) >= np.pi:
        return
    assert np.allclose(slerp.log(slerp.exp(pure)), pure, atol=1e-14)


def test_exp_log_match_numpy_quaternion():
    import quaternion as npq

    rng = np.random.default_rng(2)
    q = rng.normal(size=(50, 4))
    ref_exp = npq.as_float_array(np.exp(npq.from_float_array(slerp.as_wxyz(q))))
    ref_log = npq.as_float_array(np.log(npq.from_float_array(slerp.as_wxyz(q))))
    assert np.allclose(slerp.as_wxyz(slerp.exp(q)), ref_exp, rtol=1e-13)
    assert np.allclose(slerp.as_wxyz(slerp.log(q)), ref_log, atol=1e-13)


def test_log_of_minus_one_uses_x_axis():
    assert np.allclose(slerp.log([0, 0, 0, -1.0]), [np.pi, 0, 0, 0])
    assert np.allclose(slerp.log([0, 0, 0, -2.0]), [np.pi, 0, 0, np.log(2)])


def test_exp_tiny_vector_exact():
    v = np.array([1e-200, 0, 0, 0])
    assert np.array_equal(slerp.exp(v), [1e-200, 0, 0, 1])
    assert np.array_equal(slerp.log(slerp.exp(v)), v)


@SET
@given(unit_quaternions(), st.floats(-3, 3))
def test_power_double_angle(q, t):
    # (q^t)^2 = q^(2t), and q^(1/2) squared is q
    h = slerp.power(q, 0.5)
    assert np.allclose(slerp.multiply(h, h), q, atol=1e-14)
    a = slerp.power(q, t)
    assert np.allclose(slerp.multiply(a, a), slerp.power(q, 2 * t), atol=1e-13)


@pytest.mark.parametrize(
    "v", [(5e-324, 1e-323, 0.0), (1e-310, 3e-310, -2e-310), (5e-324, 0.0, 0.0), (1e-200, 1e-200, 0)]
)
def test_power_of_a_subnormal_vector_part_near_minus_one(v):
    # q = (v, -1): the half-power is the pure quaternion along v; the axis must be unit even
    # when v's components are subnormal (they were divided by their rounded norm before)
    q = np.array([*v, -1.0])
    h = slerp.power(q, 0.5)
    assert np.allclose(slerp.multiply(h, h), q, atol=1e-14)
    u = np.array(v) * 2.0**600
    assert np.allclose(h[:3], u / np.linalg.norm(u), atol=1e-15)
    assert abs(np.linalg.norm(slerp.log(q)[:3]) - np.pi) < 1e-15


@SET
@given(unit_quaternions(), unit_quaternions())
def test_angle_between_matches_scipy(p, q):
    from scipy.spatial.transform import Rotation

    ref = (Rotation.from_quat(p).inv() * Rotation.from_quat(q)).magnitude()
    assert abs(slerp.angle_between(p, q) - ref) < 1e-13


@pytest.mark.parametrize("angle", [1e-15, 1e-10, 1e-5, np.pi - 1e-5, np.pi - 1e-10, np.pi])
def test_angle_between_well_conditioned(angle):
    q = np.array([np.sin(angle / 2), 0, 0, np.cos(angle / 2)])
    got = slerp.angle_between([0, 0, 0, 1.0], q)
    assert abs(got - angle) <= 4e-16 * max(angle, 1)
    # acos would give a far worse answer near 0: check the test is discriminating
    if angle < 1e-9:
        assert abs(2 * np.arccos(np.clip(q[3], -1, 1)) - angle) > 10 * abs(got - angle)


def test_canonical_tie_rule():
    c = slerp.canonical(
        [
            [1.0, 2, 3, -0.5],
            [-1.0, 2, 3, 0.0],
            [0.0, -2, 3, 0.0],
            [-0.0, 0, -3, -0.0],
            [1.0, 0, 0, 0.5],
        ]
    )
    assert np.array_equal(
        c,
        [
            [-1.0, -2, -3, 0.5],
            [1.0, -2, -3, -0.0],
            [-0.0, 2, -3, -0.0],
            [0.0, -0.0, 3, 0.0],
            [1.0, 0, 0, 0.5],
        ],
    )


def test_unflip_along_axes():
    rng = np.random.default_rng(3)
    base = slerp.slerp(random_unit(rng), random_unit(rng), np.linspace(0, 1, 12))
    signs = rng.choice([-1.0, 1.0], size=12)
    signs[0] = 1
    flipped = base * signs[:, None]
    assert np.allclose(slerp.unflip(flipped), base)
    stacked = np.stack([flipped, -flipped])  # (2, 12, 4): series along axis 1
    u = slerp.unflip(stacked, axis=1)
    assert np.allclose(u[0], base) and np.allclose(u[1], -base)
    assert np.allclose(slerp.unflip(np.swapaxes(stacked, 0, 1), axis=0), np.swapaxes(u, 0, 1))
    assert np.allclose(slerp.unflip(stacked, axis=-2), u)
