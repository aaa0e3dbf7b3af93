"""Conversions against scipy's Rotation; nearest rotations against numpy's SVD; tiny angles
against mpmath."""

from __future__ import annotations

import re

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.spatial.transform import Rotation

import slerp

TAIT_BRYAN = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"]
PROPER = ["xyx", "xzx", "yxy", "yzy", "zxz", "zyz"]
SEQS = [s for base in TAIT_BRYAN + PROPER for s in (base, base.upper())]  # 24: 12 x 2
RT_TOL = 1e-15  # round trips: a few ulps of a unit quaternion's components
S = np.sqrt(0.5)
# (middle-axis component, w) of an exact middle factor at gimbal lock
LOCK_MIDDLE = {"zero": (0, 1), "pi": (1, 0), "+90": (S, S), "-90": (-S, S)}


def units(rng, n, dtype=np.float64):
    q = rng.normal(size=(n, 4))
    return (q / np.linalg.norm(q, axis=-1, keepdims=True)).astype(dtype)


def sign_err(p, q):
    """Largest component error between quaternions, up to the sign of each item."""
    p, q = np.asarray(p, np.float64), np.asarray(q, np.float64)
    return float(np.max(np.minimum(np.abs(p - q).max(-1), np.abs(p + q).max(-1))))


def wrapped(d, half=np.pi):
    return (np.asarray(d) + half) % (2 * half) - half


def proper(seq):
    return seq[0].lower() == seq[2].lower()


def check_ranges(e, seq, degrees=False):
    half = 180.0 if degrees else np.pi
    assert np.all(np.abs(e[..., 0]) <= half) and np.all(np.abs(e[..., 2]) <= half)
    if proper(seq):
        assert np.all((e[..., 1] >= 0) & (e[..., 1] <= half))
    else:
        assert np.all(np.abs(e[..., 1]) <= half / 2)


def qmul(p, q):
    """Hamilton product in numpy, (x, y, z, w)."""
    pv, pw, qv, qw = p[..., :3], p[..., 3:], q[..., :3], q[..., 3:]
    w = pw * qw - np.sum(pv * qv, axis=-1, keepdims=True)
    return np.concatenate([pw * qv + qw * pv + np.cross(pv, qv), w], axis=-1)


def elementary(axis, angle):
    q = np.zeros(np.shape(angle) + (4,))
    q[..., "xyz".index(axis)], q[..., 3] = np.sin(angle / 2), np.cos(angle / 2)
    return q


# ---------------------------------------------------------------- Euler angles


@pytest.mark.parametrize("seq", SEQS)
@pytest.mark.parametrize("degrees", [False, True])
def test_from_euler_matches_scipy(seq, degrees):
    rng = np.random.default_rng(sum(map(ord, seq)) + 100 * degrees)
    ang = rng.uniform(-np.pi, np.pi, (300, 3))
    ang = np.degrees(ang) if degrees else ang
    ours = slerp.from_euler(seq, ang, degrees=degrees)
    assert ours.shape == (300, 4)
    assert sign_err(ours, Rotation.from_euler(seq, ang, degrees=degrees).as_quat()) <= 1e-15
    assert np.allclose(np.linalg.norm(ours, axis=-1), 1, atol=1e-15)


@pytest.mark.parametrize("seq", SEQS)
@pytest.mark.parametrize("degrees", [False, True])
def test_as_euler_matches_scipy(seq, degrees):
    rng = np.random.default_rng(sum(map(ord, seq)) + degrees)
    q = units(rng, 500)
    e = slerp.as_euler(q, seq, degrees=degrees)
    half = 180.0 if degrees else np.pi
    ref = Rotation.from_quat(q).as_euler(seq, degrees=degrees)  # a gimbal warning would fail
    assert np.abs(wrapped(e - ref, half)).max() <= (1e-10 if degrees else 1e-12)
    check_ranges(e, seq, degrees)
    assert sign_err(slerp.from_euler(seq, e, degrees=degrees), q) <= RT_TOL
    # q and -q are one rotation: the same angles
    assert np.abs(wrapped(slerp.as_euler(-q, seq, degrees=degrees) - e, half)).max() <= 1e-12


@pytest.mark.parametrize("seq", SEQS)
def test_as_euler_near_gimbal_lock(seq):
    # 1e-9 from the lock (scipy itself snaps to the lock within 1e-7, with a warning, and loses
    # the rotation): the general formula must be kept and reproduce q to rounding.
    rng = np.random.default_rng(sum(map(ord, seq)))
    d, h = 1e-9, np.pi / 2
    if proper(seq):  # (middle angle, its expected value when in range)
        mids = [(d, d), (np.pi - d, np.pi - d), (-d, None), (np.pi + d, None)]
    else:
        mids = [(h - d, h - d), (d - h, d - h), (h + d, None), (-h - d, None)]
    for mid, expected_mid in mids:
        ang = rng.uniform(-np.pi, np.pi, (200, 3))
        ang[:, 1] = mid
        q = Rotation.from_euler(seq, ang).as_quat()
        e = slerp.as_euler(q, seq)
        check_ranges(e, seq)
        assert sign_err(slerp.from_euler(seq, e), q) <= RT_TOL
        assert sign_err(Rotation.from_euler(seq, e).as_quat(), q) <= RT_TOL
        if expected_mid is not None:
            assert np.abs(e[:, 1] - expected_mid).max() <= 1e-15
            np.testing.assert_allclose(wrapped(e - ang), 0, atol=1e-6)  # no snapping


def _exact_lock_quats(seq, which, kind, t):
    """Quaternions exactly at gimbal lock: an exact middle factor (components 0, 1 or S, S) and
    one non-zero outer angle, so that each component of the product is a single rounded product
    and the lock's equalities between components hold exactly."""
    a, b, c = seq.lower()
    mid = np.zeros(4)
    mid["xyz".index(b)], mid[3] = LOCK_MIDDLE[kind]
    if seq.islower():  # extrinsic: q = q_c q_b q_a
        return qmul(mid, elementary(a, t)) if which == "first" else qmul(elementary(c, t), mid)
    return qmul(elementary(a, t), mid) if which == "first" else qmul(mid, elementary(c, t))


@pytest.mark.parametrize("which", ["first", "third"])
@pytest.mark.parametrize("lock", [0, 1])
@pytest.mark.parametrize("seq", SEQS)
def test_as_euler_exact_gimbal_lock(seq, lock, which):
    kind = (["zero", "pi"] if proper(seq) else ["+90", "-90"])[lock]
    rng = np.random.default_rng(lock + 7 * len(which))
    q = _exact_lock_quats(seq, which, kind, rng.uniform(-np.pi, np.pi, 40))
    e = slerp.as_euler(q, seq)
    assert np.all(e[:, 2] == 0.0)  # scipy's rule: the third angle is set to 0
    expected_mid = {"zero": 0.0, "pi": np.pi, "+90": np.pi / 2, "-90": -np.pi / 2}[kind]
    np.testing.assert_allclose(e[:, 1], expected_mid, atol=1e-15)
    with pytest.warns(UserWarning, match="[Gg]imbal"):
        ref = Rotation.from_quat(q).as_euler(seq)
    assert np.abs(wrapped(e - ref)).max() <= 1e-12
    check_ranges(e, seq)
    assert sign_err(slerp.from_euler(seq, e), q) <= RT_TOL
    ed = slerp.as_euler(q, seq, degrees=True)
    assert np.all(ed[:, 2] == 0.0)
    np.testing.assert_allclose(ed, np.degrees(e), rtol=1e-15, atol=1e-12)


@settings(deadline=None, max_examples=200)
@given(
    seq=st.sampled_from(SEQS),
    ang=hnp.arrays(np.float64, 3, elements=st.floats(-7.0, 7.0, allow_nan=False)),
)
def test_euler_round_trip_hypothesis(seq, ang):
    q = Rotation.from_euler(seq, ang).as_quat()
    e = slerp.as_euler(q, seq)
    check_ranges(e, seq)
    assert sign_err(slerp.from_euler(seq, e), q) <= RT_TOL
    assert sign_err(slerp.from_euler(seq, ang), q) <= 1e-15


def test_euler_bad_input_raises():
    with pytest.raises(slerp.NotUnitError, match=r"^q\[1\] is not a unit quaternion"):
        slerp.as_euler([[0, 0, 0, 1.0], [0, 0, 0, 2.0]], "xyz")
    with pytest.raises(slerp.NonFiniteError, match=r"^angles\[0, 1\] "):
        slerp.from_euler("ZYX", [[[0, 0, 0.0], [np.nan, 0, 0]]])
    for bad in ["XXY", "XyZ", "xy", "abc", "xyzx"]:
        with pytest.raises(slerp.InvalidArgumentError, match="seq"):
            slerp.as_euler([0, 0, 0, 1.0], bad)
    # from_euler also takes 1 or 2 axes (tests/test_vectors.py)
    for bad in ["XXY", "XyZ", "xx", "Xy", "", "abc", "xyzx"]:
        with pytest.raises(slerp.InvalidArgumentError, match="seq"):
            slerp.from_euler(bad, [0.0, 0.0, 0.0])


# ---------------------------------------------------------------- matrices


def svd_nearest(m):
    """Nearest rotation (Frobenius) by SVD: U diag(1, 1, det(U V^T)) V^T."""
    u, _, vt = np.linalg.svd(m)
    d = np.ones(u.shape[:-1])
    d[..., 2] = np.linalg.det(u @ vt)
    return (u * d[..., None, :]) @ vt


def test_matrix_conversions_match_scipy():
    rng = np.random.default_rng(21)
    q = units(rng, 500)
    np.testing.assert_allclose(slerp.as_matrix(q), Rotation.from_quat(q).as_matrix(), atol=1e-15)
    m = Rotation.from_quat(q).as_matrix()
    ours = slerp.from_matrix(m)
    assert sign_err(ours, q) <= 1e-15
    assert np.all(ours[:, 3] >= 0)  # canonical sign
    h = np.zeros((500, 4, 4))
    h[:, :3, :3] = m
    h[:, :3, 3] = rng.normal(size=(500, 3)) * 100  # translation is ignored
    h[:, 3, 3] = 1.0
    assert sign_err(slerp.from_matrix(h), q) <= 1e-15


def test_as_matrix_homogeneous_shape_and_bottom_row():
    q = units(np.random.default_rng(22), 12).reshape(3, 4, 4)
    h = slerp.as_matrix(q, homogeneous=True)
    assert h.shape == (3, 4, 4, 4)
    np.testing.assert_array_equal(h[..., 3, :], np.broadcast_to([0, 0, 0, 1.0], (3, 4, 4)))
    np.testing.assert_array_equal(h[..., :3, 3], 0.0)
    np.testing.assert_array_equal(h[..., :3, :3], slerp.as_matrix(q))
    assert slerp.as_matrix(q).shape == (3, 4, 3, 3)


@pytest.mark.parametrize("scale", [1e-3, 1.0, 3.0, 1e4])
@pytest.mark.parametrize("noise", [0.0, 1e-8, 1e-3, 0.3])
def test_from_matrix_non_orthonormal_is_nearest_rotation(scale, noise):
    rng = np.random.default_rng(23)
    m = scale * (Rotation.random(300, rng=rng).as_matrix() + noise * rng.normal(size=(300, 3, 3)))
    m = m[np.linalg.det(m) > 0]
    q = slerp.from_matrix(m)
    assert np.all(q[:, 3] >= 0)
    np.testing.assert_allclose(slerp.as_matrix(q), svd_nearest(m), atol=1e-13)


def test_from_matrix_general_and_rank2_matrices():
    rng = np.random.default_rng(24)
    g = rng.normal(size=(2000, 3, 3))
    g = g[np.linalg.det(g) > 0]
    np.testing.assert_allclose(slerp.as_matrix(slerp.from_matrix(g)), svd_nearest(g), atol=1e-12)
    # rank 2 (det 0): still a unique nearest rotation
    r = Rotation.random(50, rng=rng).as_matrix()
    m = r @ np.diag([2.0, 0.5, 0.0]) @ Rotation.random(50, rng=rng).as_matrix()
    np.testing.assert_allclose(slerp.as_matrix(slerp.from_matrix(m)), svd_nearest(m), atol=1e-12)


@settings(deadline=None, max_examples=200)
@given(hnp.arrays(np.float64, (3, 3), elements=st.floats(-2.0, 2.0, allow_subnormal=False)))
def test_from_matrix_nearest_rotation_hypothesis(m):
    with np.errstate(all="ignore"):
        det, sv = np.linalg.det(m), np.linalg.svd(m, compute_uv=False)
    if not det > 1e-6 or sv[1] + sv[2] < 1e-3 * sv[0]:
        return  # reflections and (nearly) non-unique cases are tested separately
    q = slerp.from_matrix(m)
    assert q[3] >= 0
    np.testing.assert_allclose(slerp.as_matrix(q), svd_nearest(m), atol=1e-10)


def test_from_matrix_reflection_raises():
    m = np.stack([np.eye(3), np.eye(3), np.diag([1.0, 1.0, -1.0]), np.eye(3)])
    with pytest.raises(slerp.DegenerateError, match=r"^m\[2\] .*reflection") as e:
        slerp.from_matrix(m)
    assert e.value.index == (2,)
    with pytest.raises(slerp.DegenerateError, match="reflection"):
        slerp.from_matrix(-Rotation.random(rng=1).as_matrix())


def test_from_matrix_rank1_raises():
    for m in (np.outer([1.0, 2, 3], [0.5, -1, 2]), np.diag([1.0, 0, 0]), np.zeros((3, 3))):
        with pytest.raises(slerp.DegenerateError, match="no unique nearest rotation"):
            slerp.from_matrix(m)


def test_from_matrix_homogeneous_bad_bottom_row_raises():
    h = np.tile(np.eye(4), (3, 1, 1))
    h[1, 3] = [0.1, 0, 0, 1]
    with pytest.raises(slerp.DegenerateError, match=r"^m\[1\] .*bottom row"):
        slerp.from_matrix(h)


@pytest.mark.parametrize("shape", [(3, 4), (4, 3), (2, 2), (5, 5), (3,), (2, 3, 4)])
def test_from_matrix_wrong_shape_raises(shape):
    with pytest.raises(slerp.InvalidArgumentError, match=re.escape(str(shape))):
        slerp.from_matrix(np.zeros(shape))
    assert issubclass(slerp.InvalidArgumentError, ValueError)


def test_from_matrix_nan_raises_naming_index():
    m = np.tile(np.eye(3), (2, 3, 1, 1))
    m[1, 2, 0, 1] = np.nan
    with pytest.raises(slerp.NonFiniteError, match=r"^m\[1, 2\] ") as e:
        slerp.from_matrix(m)
    assert e.value.index == (1, 2)


# ---------------------------------------------------------------- axis-angle, rotvec


def test_axis_angle_and_rotvec_match_scipy():
    rng = np.random.default_rng(31)
    axis = rng.normal(size=(500, 3)) * 2.5  # not unit: normalised
    angle = rng.uniform(-2 * np.pi, 2 * np.pi, 500)
    n = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    ref = Rotation.from_rotvec(n * angle[:, None]).as_quat()
    assert sign_err(slerp.from_axis_angle(axis, angle), ref) <= 1e-15
    v = n * rng.uniform(0, np.pi, (500, 1))
    assert sign_err(slerp.from_rotvec(v), Rotation.from_rotvec(v).as_quat()) <= 1e-15
    q = units(rng, 500)
    rv = slerp.as_rotvec(q)
    np.testing.assert_allclose(rv, Rotation.from_quat(q).as_rotvec(), atol=2e-15)
    assert np.all(np.linalg.norm(rv, axis=-1) <= np.pi)
    np.testing.assert_array_equal(slerp.as_rotvec(-q), rv)
    ax, an = slerp.as_axis_angle(q)
    np.testing.assert_allclose(np.linalg.norm(ax, axis=-1), 1, atol=1e-15)
    assert np.all((an >= 0) & (an <= np.pi))
    np.testing.assert_allclose(ax * an[:, None], rv, atol=2e-15)
    # broadcasting: one axis, many angles
    assert slerp.from_axis_angle([0, 0, 1.0], angle).shape == (500, 4)


@pytest.mark.parametrize("angle", [1e-300, 1e-10, 1.9e-8, 2e-8, 2.1e-8, 1e-5])
def test_rotvec_tiny_angles_exact(angle):
    # exact to rounding on both sides of the series switch (half-angle 1e-8)
    u = np.array([0.48, 0.6, 0.64])
    v = u * angle
    q = slerp.from_rotvec(v)
    with mp.workdps(40):  # the exact (x, y, z, w) of the float v
        a = mp.mpf(float(angle))
        k = [mp.sin(a / 2) / a * mp.mpf(float(c)) for c in v] + [mp.cos(a / 2)]
        exact = np.array([float(c) for c in k])
    np.testing.assert_allclose(q, exact, rtol=3e-16, atol=0)
    np.testing.assert_allclose(slerp.from_axis_angle(u, angle), exact, rtol=3e-16, atol=0)
    np.testing.assert_allclose(slerp.as_rotvec(exact), v, rtol=4e-16, atol=0)
    ax, an = slerp.as_axis_angle(exact)
    np.testing.assert_allclose(an, angle, rtol=4e-16)
    np.testing.assert_allclose(ax, u, rtol=4e-16)
    np.testing.assert_allclose(q, Rotation.from_rotvec(v).as_quat(), rtol=1e-15, atol=0)


def test_axis_angle_half_turn():
    q = slerp.from_rotvec([0, 0, np.pi])
    assert sign_err(q, Rotation.from_rotvec([0, 0, np.pi]).as_quat()) <= 1e-16
    assert sign_err(slerp.from_axis_angle([0, 0, 3.0], np.pi), q) == 0.0
    for quat, axis in [
        ([0, 0, -1.0, 0], [0, 0, 1.0]),
        ([0, -0.6, 0.8, 0], [0, 0.6, -0.8]),
        ([-0.0, -1.0, 0, 0], [0, 1.0, 0]),
    ]:
        ax, an = slerp.as_axis_angle(quat)
        np.testing.assert_allclose(ax, axis, atol=1e-16)
        np.testing.assert_allclose(an, np.pi, rtol=1e-16)
        np.testing.assert_allclose(slerp.as_rotvec(quat), np.array(axis) * np.pi, atol=1e-15)
        rv = Rotation.from_quat(quat).as_rotvec()  # scipy may pick -axis: the same rotation
        assert np.abs(np.abs(slerp.as_rotvec(quat)) - np.abs(rv)).max() <= 1e-15


def test_as_axis_angle_identity():
    np.testing.assert_array_equal(slerp.from_rotvec([0.0, 0, 0]), [0, 0, 0, 1.0])
    np.testing.assert_array_equal(slerp.from_axis_angle([0, 2.0, 0], 0.0), [0, 0, 0, 1.0])
    for q in ([0, 0, 0, 1.0], [0, 0, 0, -1.0], [-0.0, -0.0, -0.0, 1.0]):
        ax, an = slerp.as_axis_angle(q)
        np.testing.assert_array_equal(ax, [1.0, 0, 0])
        assert an == 0.0
        np.testing.assert_array_equal(slerp.as_rotvec(q), [0, 0, 0])


def test_from_axis_angle_zero_axis_raises():
    with pytest.raises(slerp.DegenerateError, match=r"^axis\[1\] .*zero vector"):
        slerp.from_axis_angle(np.array([[1.0, 0, 0], [0, 0, 0], [0, 1.0, 0]]), 1.0)


def test_axis_angle_rotvec_degrees_flag():
    rng = np.random.default_rng(32)
    axis, deg = rng.normal(size=(50, 3)), rng.uniform(-360, 360, 50)
    ours = slerp.from_axis_angle(axis, deg, degrees=True)
    np.testing.assert_allclose(ours, slerp.from_axis_angle(axis, np.radians(deg)), atol=1e-15)
    v = rng.normal(size=(50, 3)) * 60
    ref = Rotation.from_rotvec(v, degrees=True).as_quat()
    assert sign_err(slerp.from_rotvec(v, degrees=True), ref) <= 1e-15
    q = units(rng, 50)
    np.testing.assert_allclose(
        slerp.as_rotvec(q, degrees=True), Rotation.from_quat(q).as_rotvec(degrees=True), atol=1e-12
    )
    ax, an = slerp.as_axis_angle(q, degrees=True)
    assert np.all((an >= 0) & (an <= 180))
    np.testing.assert_allclose(an, np.degrees(slerp.as_axis_angle(q)[1]), rtol=1e-15)


@settings(deadline=None, max_examples=200)
@given(hnp.arrays(np.float64, 3, elements=st.floats(-1.8, 1.8, allow_nan=False)))
def test_rotvec_round_trip_hypothesis(v):
    q = slerp.from_rotvec(v)  # |v| <= 1.8 * sqrt(3) < pi: the round trip is the identity
    assert sign_err(q, Rotation.from_rotvec(v).as_quat()) <= 1e-15
    np.testing.assert_allclose(slerp.as_rotvec(q), v, rtol=1e-14, atol=1e-15)


# ---------------------------------------------------------------- wxyz, scipy


def test_wxyz_reorder():
    a = np.arange(24.0).reshape(2, 3, 4)
    np.testing.assert_array_equal(slerp.from_wxyz(a), a[..., [1, 2, 3, 0]])
    np.testing.assert_array_equal(slerp.as_wxyz(a), a[..., [3, 0, 1, 2]])
    np.testing.assert_array_equal(slerp.as_wxyz(slerp.from_wxyz(a)), a)
    np.testing.assert_array_equal(slerp.from_wxyz([1, 2, 3, 4]), [2.0, 3, 4, 1])
    with pytest.raises(slerp.InvalidArgumentError):
        slerp.from_wxyz([1.0, 2, 3])


def test_scipy_round_trip():
    q = units(np.random.default_rng(41), 100)
    r = slerp.to_scipy(q)
    assert isinstance(r, Rotation) and len(r) == 100
    assert sign_err(slerp.from_scipy(r), q) <= 4e-16  # scipy renormalises
    assert sign_err(slerp.from_scipy(slerp.to_scipy(q.astype(np.float32))), q) <= 1e-7
    with pytest.raises(TypeError):
        slerp.from_scipy(np.zeros(4))


def test_to_scipy_non_unit_raises():
    q = units(np.random.default_rng(42), 4)
    q[2] *= 1.1
    with pytest.raises(slerp.NotUnitError, match=r"^q\[2\] is not a unit quaternion"):
        slerp.to_scipy(q)
    with pytest.raises(slerp.NotUnitError):
        slerp.to_scipy([0, 0, 0, 0.0])


# ---------------------------------------------------------------- dtypes, no mutation


def _calls(dt):
    """Each conversion on float32-representable inputs stored as ``dt``."""
    rng = np.random.default_rng(51)
    q = units(rng, 6, np.float32).astype(dt)
    m = Rotation.from_quat(q.astype(np.float64)).as_matrix().astype(np.float32).astype(dt)
    h = np.tile(np.eye(4, dtype=dt), (6, 1, 1))
    h[:, :3, :3] = m
    ang = rng.uniform(-3, 3, (6, 3)).astype(np.float32).astype(dt)
    deg = rng.uniform(-170, 170, (6, 3)).astype(np.float32).astype(dt)
    return [
        ("from_euler", lambda: slerp.from_euler("ZXZ", ang), ang),
        ("from_euler_deg", lambda: slerp.from_euler("xyz", deg, degrees=True), deg),
        ("as_euler", lambda: slerp.as_euler(q, "XYZ"), q),
        ("as_euler_deg", lambda: slerp.as_euler(q, "zyz", degrees=True), q),
        ("from_matrix", lambda: slerp.from_matrix(m), m),
        ("from_matrix4", lambda: slerp.from_matrix(h), h),
        ("as_matrix", lambda: slerp.as_matrix(q), q),
        ("as_matrix4", lambda: slerp.as_matrix(q, homogeneous=True), q),
        ("from_axis_angle", lambda: slerp.from_axis_angle(ang, ang[:, 0]), ang),
        ("as_axis_angle", lambda: slerp.as_axis_angle(q), q),
        ("from_rotvec", lambda: slerp.from_rotvec(ang), ang),
        ("as_rotvec", lambda: slerp.as_rotvec(q), q),
        ("from_wxyz", lambda: slerp.from_wxyz(q), q),
        ("as_wxyz", lambda: slerp.as_wxyz(q), q),
    ]


def test_float32_in_float32_out():
    # float32 data is computed in float64 and rounded once (crates/slerp-core/src/base/real.rs):
    # within half a float32 ulp of the float64 result for the same (float32-exact) inputs
    f64 = {name: fn() for name, fn, _ in _calls(np.float64)}
    for name, fn, _ in _calls(np.float32):
        out, ref = fn(), f64[name]
        for o, o64 in zip(
            *((out, ref) if isinstance(out, tuple) else ((out,), (ref,))), strict=True
        ):
            assert o.dtype == np.float32, name
            assert np.asarray(o64).dtype == np.float64, name
            np.testing.assert_allclose(o, o64, rtol=2.0**-24 * 1.001, atol=1e-37, err_msg=name)


def test_inputs_not_mutated():
    for name, fn, arg in _calls(np.float64):
        before = arg.copy()
        out = fn()
        np.testing.assert_array_equal(arg, before, err_msg=name)
        for o in out if isinstance(out, tuple) else (out,):
            assert not np.shares_memory(o, arg), name
