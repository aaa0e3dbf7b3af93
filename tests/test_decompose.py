"""Swing–twist, heading and heading removal (issue 25): properties against independent numpy
constructions and scipy, the named edge cases (identity, a swing of 180°, q vs −q, f32)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import slerp
from conftest import random_unit, same_rotation, unit_quaternions

axes = st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1)


@settings(max_examples=300, deadline=None)
@given(unit_quaternions(), axes, st.sampled_from(["swing_twist", "twist_swing"]))
def test_swing_twist_recomposes_with_the_twist_about_the_axis(q, axis, order):
    a = np.asarray(axis) / np.linalg.norm(axis)
    s, t = slerp.swing_twist(q, axis, order=order)
    back = slerp.multiply(s, t) if order == "swing_twist" else slerp.multiply(t, s)
    np.testing.assert_allclose(back, q, atol=4e-16)
    assert np.linalg.norm(np.cross(t[:3], a)) <= 1e-15  # twist about the axis
    assert abs(np.dot(s[:3], a)) <= 1e-15  # swing about a perpendicular axis
    assert t[3] >= 0
    # the twist is the rotation about the axis nearest to q (largest |dot| over angles)
    ang = np.linspace(-np.pi, np.pi, 721)
    cands = slerp.from_axis_angle(a, ang)
    best = np.max(np.abs(cands @ np.asarray(q)))
    assert abs(np.dot(t, q)) >= best - 1e-12
    # scipy's view: the twist angle is the rotation angle about the axis of q's projection
    s2, t2 = slerp.swing_twist(-np.asarray(q), axis, order=order)
    np.testing.assert_array_equal(t2, t)
    np.testing.assert_array_equal(s2, -s)


def test_swing_twist_named_edge_cases():
    z = [0.0, 0.0, 1.0]
    s, t = slerp.swing_twist([0, 0, 0, 1.0], z)
    np.testing.assert_array_equal(s, [0, 0, 0, 1.0])
    np.testing.assert_array_equal(t, [0, 0, 0, 1.0])
    # the twist axis perpendicular to the rotation axis, a half turn: a swing of 180°
    s, t = slerp.swing_twist([1.0, 0, 0, 0], z)
    np.testing.assert_array_equal(t, [0, 0, 0, 1.0])
    np.testing.assert_array_equal(s, [1.0, 0, 0, 0])
    # nearly that: still exact recomposition, the twist well defined
    q = slerp.normalize([1.0, 0, 1e-9, 1e-9])
    s, t = slerp.swing_twist(q, z)
    np.testing.assert_allclose(slerp.multiply(s, t), q, atol=1e-16)
    # a rotation about the axis: all twist
    q = slerp.from_axis_angle(z, 2.5)
    s, t = slerp.swing_twist(q, z)
    assert same_rotation(t, q) and same_rotation(s, [0, 0, 0, 1.0])
    # broadcasting and f32: computed in f64, rounded once
    rng = np.random.default_rng(3)
    q32 = random_unit(rng, (5, 2), np.float32)
    s32, t32 = slerp.swing_twist(q32, np.float32([0, 3, 0]))
    assert s32.dtype == np.float32 and s32.shape == (5, 2, 4)
    s64, t64 = slerp.swing_twist(q32.astype(np.float64), [0, 1.0, 0])
    np.testing.assert_allclose(s32, s64, atol=1e-7)
    np.testing.assert_allclose(t32, t64, atol=1e-7)


def test_bad_arguments_are_named():
    with pytest.raises(slerp.errors.DegenerateError, match=r"axis\[1\]"):
        slerp.swing_twist([0, 0, 0, 1.0], [[0, 0, 1.0], [0, 0, 0]])
    with pytest.raises(slerp.errors.NotUnitError, match=r"q\[0\]"):
        slerp.swing_twist([[0, 0, 0, 2.0]], [0, 0, 1.0])
    with pytest.raises(slerp.errors.InvalidArgumentError, match="order"):
        slerp.swing_twist([0, 0, 0, 1.0], [0, 0, 1.0], order="twist")  # type: ignore[arg-type]
    with pytest.raises(slerp.errors.DegenerateError, match="forward"):
        slerp.heading([0, 0, 0, 1.0], forward=[0, 2.0, 0])
    look_up = slerp.from_axis_angle([1, 0, 0], -np.pi / 2)  # +z to +y
    with pytest.raises(slerp.errors.DegenerateError, match=r"q\[1\]"):
        slerp.heading([[0, 0, 0, 1.0], look_up])
    with pytest.raises(slerp.errors.InvalidArgumentError, match="up"):
        slerp.heading([0, 0, 0, 1.0], up=[0, 1.0])


@settings(max_examples=300, deadline=None)
@given(unit_quaternions())
def test_heading_is_the_ground_angle_of_the_forward(q):
    f = slerp.rotate(q, [0, 0, 1.0])
    if np.hypot(f[0], f[2]) < 1e-6:
        return
    h = slerp.heading(q)
    # +y up, +z forward: heading 0 along +z, +90° along +x (up × forward)
    assert -np.pi < h <= np.pi
    d = (h - np.arctan2(f[0], f[2]) + np.pi) % (2 * np.pi) - np.pi  # the same angle
    assert abs(d) <= 1e-12 / np.hypot(f[0], f[2])
    assert slerp.heading(-np.asarray(q)) == h
    r = slerp.remove_heading(q)
    # q = h ⊗ r, h about up, and r's forward on the ground along +z
    np.testing.assert_allclose(
        slerp.multiply(slerp.from_axis_angle([0, 1, 0], h), r), q, atol=1e-15
    )
    fr = slerp.rotate(r, [0, 0, 1.0])
    assert abs(fr[0]) <= 1e-9 and fr[2] > 0
    # scipy's yaw of a Y-first intrinsic decomposition is the same angle when forward is z
    # and the rotation has no roll about z that would change it: check on pure yaw-pitch
    yp = Rotation.from_euler("YX", [h, 0.3]).as_quat()
    assert abs(slerp.heading(yp) - h) <= 1e-12


def test_heading_other_axes_and_pi():
    # z up, x forward (a robotics frame): a turn about z by 1 rad after a pitch about y
    q = slerp.multiply(slerp.from_axis_angle([0, 0, 1], 1.0), slerp.from_axis_angle([0, 1, 0], 0.4))
    assert abs(slerp.heading(q, up=[0, 0, 5.0], forward=[2.0, 0, 0]) - 1.0) <= 1e-14
    # a half turn is π, never −π
    assert slerp.heading([0, 1.0, 0, 0]) == np.pi
    assert slerp.heading([0, -1.0, 0, 0]) == np.pi
    h32 = slerp.heading(np.float32([[0, 0.38941833, 0, 0.921061]]))
    assert h32.dtype == np.float32 and abs(h32[0] - 0.8) < 1e-6
