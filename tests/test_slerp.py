"""Slerp on unit quaternions: the lecture's claims as properties, named edge cases, oracles."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import slerp
from conftest import random_unit, rot_angle, ts, ts_wide, unit_quaternions

SET = settings(deadline=None, max_examples=300)
EPS = np.finfo(np.float64).eps


def axis_rot(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.concatenate([np.sin(angle / 2) * axis, [np.cos(angle / 2)]])


# --- endpoints -------------------------------------------------------------------------------


@SET
@given(unit_quaternions(), unit_quaternions())
def test_endpoints_exact(q0, q1):
    r = slerp.slerp(q0, q1, [0.0, 1.0])
    assert np.array_equal(r[0], q0)
    end = q1 if np.dot(q0, q1) >= 0 else -q1
    assert np.array_equal(r[1], end)


def test_endpoint_flipped_end_is_minus_q1():
    q0 = np.array([0, 0, 0, 1.0])
    q1 = -axis_rot([0, 0, 1], 0.5)  # dot < 0
    assert np.dot(q0, q1) < 0
    assert np.array_equal(slerp.slerp(q0, q1, 1.0), -q1)
    assert np.array_equal(slerp.slerp(q0, q1, 1.0, path="oriented"), q1)


# --- the lecture's properties ------------------------------------------------------------------


@SET
@given(unit_quaternions(), unit_quaternions(), ts)
def test_symmetry(q0, q1, t):
    # Slerp(p0, p1; t) = Slerp(p1, p0; 1 - t), on the oriented path (no flip involved)
    if np.linalg.norm(q0 + q1) < 1e-3:
        return
    a = slerp.slerp(q0, q1, t, path="oriented")
    b = slerp.slerp(q1, q0, 1 - t, path="oriented")
    assert np.allclose(a, b, atol=1e-13)


@SET
@given(unit_quaternions(), unit_quaternions(), ts)
def test_symmetry_short_path_same_rotation(q0, q1, t):
    a = slerp.slerp(q0, q1, t)
    b = slerp.slerp(q1, q0, 1 - t)
    assert rot_angle(a, b) < 1e-12


@SET
@given(unit_quaternions(), ts)
def test_linear_limit_small_omega(q0, t):
    # as Omega -> 0, slerp becomes the linear interpolation (sin x ~ x)
    q1 = slerp.multiply(q0, axis_rot([1, 2, 3], 1e-7))
    lin = (1 - t) * q0 + t * q1
    assert np.allclose(slerp.slerp(q0, q1, t), lin / np.linalg.norm(lin), atol=1e-15)
    assert np.allclose(slerp.slerp(q0, q1, t), lin, atol=1e-14)


@SET
@given(ts)
def test_orthogonal_case(t):
    # p0 ⊥ p1: slerp = p0 cos θ + p1 sin θ with θ = t π / 2
    rng = np.random.default_rng(7)
    p0 = random_unit(rng)
    v = rng.normal(size=4)
    p1 = v - np.dot(v, p0) * p0
    p1 /= np.linalg.norm(p1)
    th = t * np.pi / 2
    want = p0 * np.cos(th) + p1 * np.sin(th)
    assert np.allclose(slerp.slerp(p0, p1, t, path="oriented"), want, atol=2e-16 * 8)
    assert np.allclose(slerp.slerp_nd(p0, p1, t), want, atol=2e-16 * 8)


@SET
@given(unit_quaternions(), unit_quaternions(), ts_wide)
def test_geodesic_stays_in_plane(q0, q1, t):
    if np.linalg.norm(q0 - q1) < 1e-6 or np.linalg.norm(q0 + q1) < 1e-6:
        return
    r = slerp.slerp(q0, q1, t)
    basis, _ = np.linalg.qr(np.stack([q0, q1], axis=1))
    resid = r - basis @ (basis.T @ r)
    assert np.linalg.norm(resid) < 1e-14


@SET
@given(unit_quaternions(), unit_quaternions(), ts)
def test_shortest_path(q0, q1, t):
    r = slerp.slerp(q0, q1, t)
    total = rot_angle(q0, q1)
    # the rotation angle reached is t times the (shortest) total angle, and never exceeds π
    assert abs(rot_angle(q0, r) - t * total) < 1e-12
    assert np.dot(r, q0) >= -1e-15


@SET
@given(unit_quaternions(), unit_quaternions(), ts)
def test_q_vs_minus_q(q0, q1, t):
    a = slerp.slerp(q0, q1, t)
    b = slerp.slerp(q0, -q1, t)
    if slerp.dot(q0, q1) == 0:  # the library's own dot decides the tie (numpy sums differently)
        # exactly 180° apart: both ways are shortest; each reaches t·π, in opposite directions
        assert abs(rot_angle(q0, a) - t * np.pi) < 1e-12
        assert abs(rot_angle(q0, b) - t * np.pi) < 1e-12
    else:
        assert np.array_equal(a, b)


@SET
@given(unit_quaternions(), ts_wide)
def test_equal_inputs(q, t):
    r = slerp.slerp(q, q, t)
    assert np.allclose(r, q, atol=4 * EPS)


@pytest.mark.parametrize("angle", [1e-12, 1e-9, 1e-6, 1e-3])
def test_angle_near_zero(angle):
    q0 = random_unit(np.random.default_rng(1))
    q1 = slerp.multiply(q0, axis_rot([0.3, -1, 2], angle))
    for t in (0.1, 0.5, 0.9, 2.0, -1.5):
        r = slerp.slerp(q0, q1, t)
        assert abs(rot_angle(q0, r) - abs(t) * angle) <= 1e-15 + 1e-9 * angle


@pytest.mark.parametrize("delta", [1e-3, 1e-6, 1e-9])
def test_angle_near_pi(delta):
    # rotations (π - δ) apart: q0·q1 ≈ sin(δ/2) ≈ 0; the short path stays well conditioned
    q0 = random_unit(np.random.default_rng(2))
    q1 = slerp.multiply(q0, axis_rot([1, 1, 0], np.pi - delta))
    for t in (0.25, 0.5, 0.75):
        r = slerp.slerp(q0, q1, t)
        assert abs(rot_angle(q0, r) - t * (np.pi - delta)) < 1e-14
        assert abs(rot_angle(r, q1) - (1 - t) * (np.pi - delta)) < 1e-14


def test_slerp_pi_exactly_180_degrees():
    q0 = np.array([0, 0, 0, 1.0])
    q1 = np.array([0, 0, 1.0, 0])  # 180° about z, q0·q1 = 0: no flip
    r = slerp.slerp(q0, q1, 0.5)
    assert np.allclose(r, [0, 0, np.sqrt(0.5), np.sqrt(0.5)], atol=1e-16)


@pytest.mark.parametrize("t", [-2.0, -0.5, 1.5, 3.0])
def test_extrapolation(t):
    q0 = axis_rot([0, 1, 0], 0.2)
    q1 = axis_rot([0, 1, 0], 0.5)
    want = axis_rot([0, 1, 0], 0.2 + t * 0.3)
    assert rot_angle(slerp.slerp(q0, q1, t), want) < 1e-15 * (1 + abs(t)) * 4


def test_oriented_path_takes_the_long_way():
    q0 = np.array([0, 0, 0, 1.0])
    q1 = -axis_rot([0, 0, 1], 0.5)  # same rotation as +0.5 rad, opposite sign
    r = slerp.slerp(q0, q1, 0.5, path="oriented")
    # quaternion arc is π - 0.25, so the rotation at t = 1/2 is (2π - 0.5) / 2 about z
    assert rot_angle(r, axis_rot([0, 0, -1], (2 * np.pi - 0.5) / 2)) < 1e-14


def test_oriented_antipodal_raises():
    q = np.array([0, 0, 0, 1.0])
    with pytest.raises(slerp.DegenerateError, match=r"q1 is antipodal to q0"):
        slerp.slerp(q, -q, 0.5, path="oriented")
    # the short path has no problem with it: q and -q are the same rotation
    assert np.allclose(slerp.slerp(q, -q, 0.5), q)


# --- numerics ----------------------------------------------------------------------------------


def test_unit_within_2_ulps():
    rng = np.random.default_rng(3)
    q0 = random_unit(rng, 20000)
    q1 = random_unit(rng, 20000)
    t = rng.uniform(-2, 3, 20000)
    r = slerp.slerp(q0, q1, t)
    # norm measured in extended precision via math.fsum of squares
    import math

    worst = max(abs(math.sqrt(math.fsum(float(c) ** 2 for c in q)) - 1) for q in r[:4000])
    assert worst <= 2 * EPS
    assert np.max(np.abs(np.linalg.norm(r, axis=-1) - 1)) <= 3 * EPS


def test_constant_speed_1000_steps():
    q0 = random_unit(np.random.default_rng(4))
    q1 = slerp.multiply(q0, axis_rot([1, -2, 0.5], 2.5))
    t = np.linspace(0, 1, 1001)
    r = slerp.slerp(q0, q1, t)
    steps = slerp.angle_between(r[:-1], r[1:])
    assert (steps.max() - steps.min()) / steps.mean() < 1e-9


def test_float32_in_float32_out():
    rng = np.random.default_rng(5)
    q0 = random_unit(rng, 100, np.float32)
    q1 = random_unit(rng, 100, np.float32)
    t = np.linspace(0, 1, 100, dtype=np.float32)
    r = slerp.slerp(q0, q1, t)
    assert r.dtype == np.float32
    ref = slerp.slerp(q0.astype(np.float64), q1.astype(np.float64), t.astype(np.float64))
    assert np.max(rot_angle(r, ref)) < 3e-7
    assert np.array_equal(r[0], q0[0])


# --- the four power forms ---------------------------------------------------------------------


@SET
@given(unit_quaternions(), unit_quaternions(), ts)
def test_four_power_forms(q0, q1, t):
    q1 = q1 if np.dot(q0, q1) >= 0 else -q1  # the forms follow the quaternions as given
    inv, mul, pw = slerp.inverse, slerp.multiply, slerp.power
    forms = [
        mul(q0, pw(mul(inv(q0), q1), t)),
        mul(q1, pw(mul(inv(q1), q0), 1 - t)),
        mul(pw(mul(q0, inv(q1)), 1 - t), q1),
        mul(pw(mul(q1, inv(q0)), t), q0),
    ]
    # the forms follow the quaternions as given: that is the oriented path (identical to the
    # short one once q1 is aligned, except for dots that round to either side of 0)
    ref = slerp.slerp(q0, q1, t, path="oriented")
    for f in forms:
        assert np.allclose(f, ref, atol=1e-13)


# --- oracles ----------------------------------------------------------------------------------


def test_oracle_scipy_slerp():
    from scipy.spatial.transform import Rotation, Slerp

    rng = np.random.default_rng(6)
    for _ in range(50):
        q0, q1 = random_unit(rng), random_unit(rng)
        t = rng.uniform(0, 1, 17)
        ref = Slerp([0, 1], Rotation.from_quat([q0, q1]))(t).as_quat()
        assert np.max(rot_angle(slerp.slerp(q0, q1, t), ref)) < 1e-12


def test_oracle_numpy_quaternion_slerp():
    import quaternion as npq

    rng = np.random.default_rng(8)
    q0 = random_unit(rng, 200)
    q1 = random_unit(rng, 200)
    t = rng.uniform(0, 1, 200)
    a = npq.from_float_array(slerp.as_wxyz(q0))
    b = npq.from_float_array(slerp.as_wxyz(q1))
    ref = np.array([npq.as_float_array(npq.slerp_evaluate(x, y, s)) for x, y, s in zip(a, b, t)])
    # numpy-quaternion's slerp_evaluate takes the short path (measured: it agrees with "short"
    # and not with "oriented" for negative dots), like ours by default
    assert np.any(np.einsum("ij,ij->i", q0, q1) < 0)
    ours = slerp.as_wxyz(slerp.slerp(q0, q1, t))
    assert np.allclose(ours, ref, atol=1e-12)


@pytest.mark.parametrize("fn", [slerp.slerp, slerp.nlerp, slerp.lerp])
@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_one_or_two_pairs_give_the_bits_of_the_same_pairs_in_a_batch(fn: Any, seed: int) -> None:
    """One or two pairs run the kernel's lane function item by item (no SIMD block): the
    same bits as those pairs inside a batch of 19, for t inside, outside and far outside
    [0, 1] (where slerp falls back to libm), in float64 and float32."""
    rng = np.random.default_rng(seed)
    q0 = slerp.normalize(rng.normal(size=(19, 4)))
    q1 = slerp.normalize(rng.normal(size=(19, 4)))
    t = rng.choice([rng.uniform(-0.5, 1.5), 0.0, 1.0, 1e6, -3e7], size=19)
    for dt in (np.float64, np.float32):
        a, b, u = q0.astype(dt), q1.astype(dt), t.astype(dt)
        if dt is np.float32:
            a, b = slerp.normalize(a), slerp.normalize(b)
        full = fn(a, b, u)
        for i in (0, 7, 18):
            assert fn(a[i], b[i], u[i]).tobytes() == full[i].tobytes()
            assert (
                fn(a[i : i + 2], b[i : i + 2], u[i : i + 2]).tobytes() == full[i : i + 2].tobytes()
            )
