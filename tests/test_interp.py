"""Lerp, nlerp, LinEuler, LinMat and Slerp in R^n: the lecture's claims about each."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings

import slerp
from conftest import random_unit, rot_angle, ts, unit_quaternions

SET = settings(deadline=None, max_examples=200)


@SET
@given(unit_quaternions(), unit_quaternions(), ts)
def test_lerp_is_the_straight_line(q0, q1, t):
    r = slerp.lerp(q0, q1, t)
    assert np.allclose(r, (1 - t) * q0 + t * q1, atol=1e-15)


def test_lerp_leaves_the_sphere_and_cuts_the_chord_equally():
    q0 = np.array([0, 0, 0, 1.0])
    q1 = np.array([0, 0, np.sin(1.0), np.cos(1.0)])  # Ω = 1
    r = slerp.lerp(q0, q1, np.linspace(0, 1, 5))
    assert abs(np.linalg.norm(r[2]) - np.cos(0.5)) < 1e-15
    chords = np.linalg.norm(np.diff(r, axis=0), axis=1)
    assert np.allclose(chords, chords[0], rtol=1e-14)
    assert np.array_equal(r[0], q0) and np.array_equal(r[-1], q1)


@SET
@given(unit_quaternions(), unit_quaternions(), ts)
def test_nlerp_same_arc_as_slerp(q0, q1, t):
    n = slerp.nlerp(q0, q1, t)
    assert abs(np.linalg.norm(n) - 1) < 4e-16
    # nlerp's point at t is slerp's point at the t' with the same angle
    tot = rot_angle(q0, q1)
    if tot < 1e-6:
        return
    tp = rot_angle(q0, n) / tot
    assert rot_angle(n, slerp.slerp(q0, q1, tp)) < 1e-9


def test_nlerp_speed_is_not_uniform():
    q0 = np.array([0, 0, 0, 1.0])
    q1 = slerp.from_axis_angle([0, 0, 1], 2.0)
    r = slerp.nlerp(q0, q1, np.linspace(0, 1, 5))
    steps = slerp.angle_between(r[:-1], r[1:])
    assert steps[1] > steps[0] * 1.1  # faster in the middle
    assert abs(steps[0] - steps[3]) < 1e-14


def test_nlerp_oriented_antipodal_raises():
    q = np.array([0, 0, 0, 1.0])
    with pytest.raises(slerp.DegenerateError, match="antipodal"):
        slerp.nlerp(q, -q, 0.5, path="oriented")


def test_nlerp_endpoints_exact():
    rng = np.random.default_rng(0)
    q0, q1 = random_unit(rng, 30), random_unit(rng, 30)
    r0 = slerp.nlerp(q0, q1, 0.0)
    r1 = slerp.nlerp(q0, q1, 1.0)
    assert np.array_equal(r0, q0)
    sign = np.where(np.einsum("ij,ij->i", q0, q1) < 0, -1.0, 1.0)
    assert np.array_equal(r1, q1 * sign[:, None])


# --- LinEuler ---------------------------------------------------------------------------------


def test_lin_euler_endpoints_and_line():
    e0 = np.array([10.0, -20.0, 30.0])
    e1 = np.array([100.0, 40.0, -60.0])
    t = np.array([0.0, 0.3, 1.0])
    r = slerp.lin_euler(e0, e1, t, "XYZ", degrees=True)
    assert np.array_equal(r[0], e0) and np.array_equal(r[2], e1)
    assert np.allclose(r[1], 0.7 * e0 + 0.3 * e1)


def test_lin_euler_speed_not_uniform_and_not_geodesic():
    e0 = np.array([0.0, 0.0, 0.0])
    e1 = np.array([120.0, 40.0, -30.0])
    t = np.linspace(0, 1, 101)
    q = slerp.from_euler("ZYX", slerp.lin_euler(e0, e1, t, "ZYX", degrees=True), degrees=True)
    steps = slerp.angle_between(q[:-1], q[1:])
    assert steps.max() / steps.min() > 1.05
    # not on the slerp great arc: the midpoint is off the geodesic
    s = slerp.slerp(q[0], q[-1], 0.5)
    assert rot_angle(q[50], s) > 1e-2


def test_lin_euler_checks_sequence():
    with pytest.raises(slerp.InvalidArgumentError, match="seq must be 3 letters"):
        slerp.lin_euler([0, 0, 0], [1, 1, 1], 0.5, "XXZ")


# --- LinMat -----------------------------------------------------------------------------------


def test_lin_mat_projected_is_a_rotation():
    rng = np.random.default_rng(1)
    q0, q1 = random_unit(rng, 40), random_unit(rng, 40)
    m0, m1 = slerp.as_matrix(q0), slerp.as_matrix(q1)
    t = rng.uniform(0, 1, 40)
    m = slerp.lin_mat(m0, m1, t)
    eye = np.broadcast_to(np.eye(3), m.shape)
    assert np.allclose(np.swapaxes(m, -1, -2) @ m, eye, atol=1e-14)
    assert np.allclose(np.linalg.det(m), 1, atol=1e-14)
    raw = slerp.lin_mat(m0, m1, t, project=False)
    assert np.allclose(raw, (1 - t)[:, None, None] * m0 + t[:, None, None] * m1)
    assert np.max(np.abs(np.linalg.det(raw) - 1)) > 1e-3  # the raw blend is not a rotation


def test_lin_mat_projection_is_the_nearest_rotation():
    rng = np.random.default_rng(2)
    q0, q1 = random_unit(rng, 20), random_unit(rng, 20)
    m0, m1 = slerp.as_matrix(q0), slerp.as_matrix(q1)
    raw = slerp.lin_mat(m0, m1, 0.4, project=False)
    u, _, vt = np.linalg.svd(raw)
    d = np.linalg.det(u @ vt)
    ref = u @ (np.eye(3) * np.stack([np.ones_like(d), np.ones_like(d), d], -1)[:, None, :]) @ vt
    assert np.allclose(slerp.lin_mat(m0, m1, 0.4), ref, atol=1e-13)


def test_lin_mat_homogeneous_keeps_translation():
    a = slerp.as_matrix([0, 0, 0, 1.0], homogeneous=True)
    b = slerp.as_matrix(slerp.from_axis_angle([1, 0, 0], 1.0), homogeneous=True)
    a[:3, 3] = [1, 2, 3]
    b[:3, 3] = [3, 2, 1]
    m = slerp.lin_mat(a, b, 0.5)
    assert m.shape == (4, 4)
    assert np.allclose(m[:3, 3], [2, 2, 2])
    assert np.array_equal(m[3], [0, 0, 0, 1])
    assert np.allclose(slerp.as_rotvec(slerp.from_matrix(m)), [0.5, 0, 0])


def test_lin_mat_endpoints():
    rng = np.random.default_rng(3)
    m0, m1 = slerp.as_matrix(random_unit(rng)), slerp.as_matrix(random_unit(rng))
    r = slerp.lin_mat(m0, m1, [0.0, 1.0], project=False)
    assert np.array_equal(r[0], m0) and np.array_equal(r[1], m1)
    p = slerp.lin_mat(m0, m1, [0.0, 1.0])
    assert np.allclose(p[0], m0, atol=1e-15) and np.allclose(p[1], m1, atol=1e-15)


def test_lin_mat_shape_errors():
    with pytest.raises(slerp.InvalidArgumentError, match="both have shape"):
        slerp.lin_mat(np.eye(3), np.eye(4), 0.5)


# --- Slerp in R^n ------------------------------------------------------------------------------


@pytest.mark.parametrize("n", [2, 3, 7])
def test_slerp_nd_constant_speed_and_endpoints(n):
    rng = np.random.default_rng(n)
    p0 = rng.normal(size=n)
    p0 /= np.linalg.norm(p0)
    p1 = rng.normal(size=n)
    p1 /= np.linalg.norm(p1)
    t = np.linspace(0, 1, 51)
    r = slerp.slerp_nd(p0, p1, t)
    assert np.array_equal(r[0], p0) and np.array_equal(r[-1], p1)
    ang = np.arccos(np.clip(np.einsum("ij,ij->i", r[:-1], r[1:]), -1, 1))
    assert np.allclose(ang, ang.mean(), rtol=1e-6)
    # symmetric: Slerp(p0, p1; t) = Slerp(p1, p0; 1 - t)
    assert np.allclose(slerp.slerp_nd(p1, p0, 1 - t), r, atol=1e-15)


def test_slerp_nd_no_sign_flip():
    # in R^n -p is another point: no shortest-path flip even with a negative dot
    p0 = np.array([1.0, 0.0])
    p1 = np.array([-np.sqrt(0.5), np.sqrt(0.5)])
    r = slerp.slerp_nd(p0, p1, 0.5)
    assert np.allclose(r, [np.cos(3 * np.pi / 8), np.sin(3 * np.pi / 8)])


def test_slerp_nd_equals_quaternion_slerp_oriented():
    rng = np.random.default_rng(9)
    q0, q1 = random_unit(rng, 30), random_unit(rng, 30)
    t = rng.uniform(-1, 2, 30)
    assert np.allclose(
        slerp.slerp_nd(q0, q1, t), slerp.slerp(q0, q1, t, path="oriented"), atol=1e-14
    )
