"""The everyday rotation calls (issue 11): rotate, from_euler with 1-3 axes, align_vectors,
from_two_vectors, look_rotation, mean, random, magnitude; the from_axis_angle edge cases
(issue 10 item 8); scipy Rotations where quaternion arrays are expected.

Oracles: scipy (apply, from_euler, align_vectors, mean, magnitude), PyGLM (quatLookAt*), and
independent numpy constructions where no peer has a twin.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pyglm import glm
from scipy import stats
from scipy.spatial.transform import Rotation

import slerp
from conftest import random_unit, rot_angle, unit_quaternions

SEQS1 = ["x", "y", "z", "X", "Y", "Z"]
SEQS2 = ["xy", "xz", "yx", "yz", "zx", "zy", "XY", "XZ", "YX", "YZ", "ZX", "ZY"]
SEQS3 = [a + b + c for a in "xyz" for b in "xyz" for c in "xyz" if a != b and b != c]
SEQS3 = SEQS3 + [s.upper() for s in SEQS3]


def vec_rel_err(x, y):
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    scale = np.maximum(np.linalg.norm(y, axis=-1), 1e-300)
    return float(np.max(np.linalg.norm(x - y, axis=-1) / scale))


# ---------------------------------------------------------------- rotate


def test_rotate_matches_scipy_apply():
    rng = np.random.default_rng(1)
    q = random_unit(rng, 2000)
    v = rng.normal(size=(2000, 3)) * rng.uniform(1e-3, 1e3, (2000, 1))
    r = Rotation.from_quat(q)
    assert vec_rel_err(slerp.rotate(q, v), r.apply(v)) <= 1e-14
    assert vec_rel_err(slerp.rotate(q, v, inverse=True), r.apply(v, inverse=True)) <= 1e-14
    # the sign of q does not matter
    assert vec_rel_err(slerp.rotate(-q, v), r.apply(v)) <= 1e-14


def test_rotate_broadcasts_and_keeps_float32():
    rng = np.random.default_rng(2)
    q = random_unit(rng, (3, 1))
    v = rng.normal(size=(5, 3))
    out = slerp.rotate(q, v)
    assert out.shape == (3, 5, 3)
    ref = np.stack([Rotation.from_quat(q[i, 0]).apply(v) for i in range(3)])
    assert vec_rel_err(out, ref) <= 1e-14
    assert slerp.rotate(q[0, 0], v[0]).shape == (3,)
    o32 = slerp.rotate(q.astype(np.float32), v.astype(np.float32))
    assert o32.dtype == np.float32
    ref32 = slerp.rotate(q.astype(np.float32).astype(np.float64), v.astype(np.float32))
    assert vec_rel_err(o32, ref32) <= 1e-7
    # mixed precision computes in float64
    assert slerp.rotate(q.astype(np.float32), v).dtype == np.float64


def test_rotate_inverse_round_trip_and_large_batch():
    rng = np.random.default_rng(3)
    q = random_unit(rng, 70_000)  # above the threading threshold
    v = rng.normal(size=(70_000, 3))
    back = slerp.rotate(q, slerp.rotate(q, v), inverse=True)
    assert vec_rel_err(back, v) <= 1e-14
    np.testing.assert_allclose(
        np.linalg.norm(slerp.rotate(q, v), axis=-1), np.linalg.norm(v, axis=-1), rtol=1e-14
    )


def test_rotate_bad_input():
    q = np.array([[0, 0, 0, 1.0], [0, 0, 0, 1.0], [0, 0, 0, 2.0]])
    with pytest.raises(slerp.NotUnitError, match=r"^q\[2\] is not a unit quaternion"):
        slerp.rotate(q, [1.0, 0, 0])
    v = np.zeros((2, 2, 3))
    v[1, 0, 2] = np.nan
    with pytest.raises(slerp.NonFiniteError, match=r"^v\[1, 0\] contains NaN"):
        slerp.rotate([0, 0, 0, 1.0], v)
    with pytest.raises(slerp.InvalidArgumentError, match=r"v must have shape \(\.\.\., 3\)"):
        slerp.rotate([0, 0, 0, 1.0], [1.0, 0])
    with pytest.raises(slerp.InvalidArgumentError, match="do not broadcast"):
        slerp.rotate(random_unit(np.random.default_rng(0), 3), np.ones((4, 3)))
    with pytest.raises(slerp.DegenerateError, match=r"^v\[0\] rotated overflows"):
        slerp.rotate(slerp.from_axis_angle([0, 0, 1], 0.7), [[1.7e308, 1.7e308, 0]])


# ---------------------------------------------------------------- from_euler


@pytest.mark.parametrize("seq", SEQS1 + SEQS2 + SEQS3)
def test_from_euler_matches_scipy(seq):
    rng = np.random.default_rng(abs(hash(seq)) % 2**32)
    angles = rng.uniform(-4, 4, (200, len(seq)))
    ours = slerp.from_euler(seq, angles)
    ref = Rotation.from_euler(seq, angles).as_quat()
    assert np.max(rot_angle(ours, ref)) <= 1e-12
    deg = slerp.from_euler(seq, np.degrees(angles), degrees=True)
    assert np.max(rot_angle(deg, ref)) <= 1e-12


# scipy 1.17's shape rule: atleast_1d(angles).shape[:-1] + (4,)
SHAPE_CASES = [
    ("z", 90, (4,)),
    ("z", [90], (4,)),
    ("z", [[90], [45]], (2, 4)),
    ("z", np.zeros((2, 3, 1)), (2, 3, 4)),
    ("xy", [10, 20], (4,)),
    ("xy", [[10, 20]], (1, 4)),
    ("XYZ", [10, 20, 30], (4,)),
    ("XYZ", [[10, 20, 30]], (1, 4)),
    ("zyx", np.zeros((0, 3)), (0, 4)),
]


@pytest.mark.parametrize(("seq", "angles", "shape"), SHAPE_CASES)
def test_from_euler_shapes_as_scipy(seq, angles, shape):
    ours = slerp.from_euler(seq, angles, degrees=True)
    ref = Rotation.from_euler(seq, angles, degrees=True).as_quat()
    assert ours.shape == shape == ref.shape
    if ours.size:
        assert np.max(rot_angle(ours, ref)) <= 1e-12


@pytest.mark.parametrize(
    ("seq", "angles"), [("z", [90, 45]), ("xy", 10), ("xy", [1, 2, 3]), ("xyz", [[1, 2]])]
)
def test_from_euler_bad_shapes_raise_as_scipy(seq, angles):
    with pytest.raises(ValueError):
        Rotation.from_euler(seq, angles)
    with pytest.raises(slerp.InvalidArgumentError, match=r"^angles must have shape"):
        slerp.from_euler(seq, angles)


def test_from_euler_fewer_axes_keep_float32_and_name_bad_angle():
    a = np.array([[0.1, 0.2], [0.3, np.nan]], dtype=np.float32)
    with pytest.raises(slerp.NonFiniteError, match=r"^angles\[1\] "):
        slerp.from_euler("XZ", a)
    out = slerp.from_euler("XZ", a[:1])
    assert out.dtype == np.float32
    ref = Rotation.from_euler("XZ", a[:1].astype(np.float64)).as_quat()
    assert np.max(rot_angle(out, ref)) <= 1e-7


# ---------------------------------------------------------------- align_vectors


def _noisy_pairs(rng, n, noise=1e-2):
    q = random_unit(rng)
    b = rng.normal(size=(n, 3))
    a = Rotation.from_quat(q).apply(b) + noise * rng.normal(size=(n, 3))
    return a, b


def _check_align(a, b, w=None, tol=1e-12):
    q, rssd = slerp.align_vectors(a, b, w)
    r, ref_rssd = Rotation.align_vectors(a, b, w)
    assert rot_angle(q, r.as_quat()) <= tol
    # rssd summed directly in numpy at the rotation found
    a2, b2 = np.atleast_2d(a), np.atleast_2d(b)
    ww = np.ones(len(a2)) if w is None else np.asarray(w, np.float64)
    fin = np.isfinite(ww)
    d = a2 - slerp.rotate(q, b2)
    direct = np.sqrt(np.sum(ww[fin] * np.sum(d[fin] ** 2, axis=-1)))
    assert abs(rssd - direct) <= tol * max(1.0, direct)
    # scipy's formula sqrt(ssq - 2 sum(s)) cancels: compare within its own rounding
    ssq = np.sum(ww[fin] * np.sum(a2[fin] ** 2 + b2[fin] ** 2, axis=-1))
    assert abs(rssd - ref_rssd) <= tol * max(1.0, ref_rssd) + 1e-15 * ssq / max(rssd, 1e-300)
    assert q[3] >= 0 and abs(np.linalg.norm(q) - 1) <= 1e-15
    return q, rssd


def test_align_vectors_matches_scipy():
    rng = np.random.default_rng(10)
    for n in (2, 3, 10, 200):
        a, b = _noisy_pairs(rng, n)
        _check_align(a, b)
        _check_align(a, b, rng.uniform(0.1, 3.0, n))
        if n >= 3:  # a zero weight leaves n - 1 pairs, which must still fix the rotation
            w = rng.uniform(0.0, 3.0, n)
            w[0] = 0.0
            _check_align(a, b, w)
    # exact data: rssd 0 and the very rotation
    q = random_unit(rng)
    b = rng.normal(size=(5, 3))
    est, rssd = slerp.align_vectors(slerp.rotate(q, b), b)
    assert rot_angle(est, q) <= 1e-14 and rssd <= 1e-13


def test_align_vectors_improper_b_still_gives_a_rotation():
    # b = -a: B = -sum a a^T has det < 0; Kabsch's correction gives a proper rotation
    rng = np.random.default_rng(11)
    a = rng.normal(size=(4, 3))
    q, rssd = _check_align(a, -a)
    m = slerp.as_matrix(q)
    assert abs(np.linalg.det(m) - 1) <= 1e-14


def test_align_vectors_primary_vector_as_scipy():
    rng = np.random.default_rng(12)
    for n in (2, 3, 8):
        a, b = _noisy_pairs(rng, n, noise=0.1)
        w = rng.uniform(0.5, 2.0, n)
        w[n // 2] = np.inf
        q, _ = _check_align(a, b, w)
        # the primary pair is aligned exactly
        p = n // 2
        got = slerp.rotate(q, b[p])
        assert vec_rel_err(got / np.linalg.norm(got), a[p] / np.linalg.norm(a[p])) <= 1e-15


def test_align_vectors_single_pair_as_scipy():
    rng = np.random.default_rng(13)
    for _ in range(20):
        a, b = rng.normal(size=3), rng.normal(size=3)
        _check_align(a, b)
        _check_align([a], [b])
        _check_align([a], [b], [2.0])
        _check_align([a], [b], [np.inf])


def test_align_vectors_bad_input():
    a = np.eye(3)
    with pytest.raises(slerp.InvalidArgumentError, match="same shape"):
        slerp.align_vectors(a, a[:2])
    with pytest.raises(slerp.InvalidArgumentError, match=r"^a must have shape \(3,\) or \(N, 3\)"):
        slerp.align_vectors(np.ones((2, 2, 3)), np.ones((2, 2, 3)))
    with pytest.raises(slerp.InvalidArgumentError, match=r"^weights must have shape \(3,\)"):
        slerp.align_vectors(a, a, [1.0, 2.0])
    bad = a.copy()
    bad[2, 1] = np.nan
    with pytest.raises(slerp.NonFiniteError, match=r"^b\[2\] contains NaN"):
        slerp.align_vectors(a, bad)
    with pytest.raises(slerp.DegenerateError, match=r"^weights\[1\] is negative"):
        slerp.align_vectors(a, a, [1.0, -1.0, 1.0])
    with pytest.raises(slerp.DegenerateError, match=r"^weights\[2\] is a second infinite"):
        slerp.align_vectors(a, a, [np.inf, 1.0, np.inf])
    with pytest.raises(slerp.DegenerateError, match=r"^a\[0\] is a zero primary vector"):
        slerp.align_vectors([0.0, 0, 0], [1.0, 0, 0])
    with pytest.raises(slerp.DegenerateError, match=r"^b\[1\] is a zero primary vector"):
        slerp.align_vectors(a, [[1.0, 0, 0], [0, 0, 0], [0, 0, 1]], [1, np.inf, 1])
    # parallel vectors: the rotation about them is not determined (scipy only warns)
    par = np.array([[1.0, 0, 0], [2.0, 0, 0]])
    with pytest.raises(slerp.DegenerateError, match=r"^a and b do not determine a unique"):
        slerp.align_vectors(par, par)
    with pytest.raises(slerp.DegenerateError, match=r"^a and b do not determine a unique"):
        slerp.align_vectors(a, a, [0.0, 0.0, 0.0])


# ---------------------------------------------------------------- from_two_vectors


def _maps(q, a, b):
    a = np.asarray(a, np.float64)
    b = np.asarray(b, np.float64)
    got = slerp.as_matrix(q) @ (a / np.linalg.norm(a))
    return vec_rel_err(got, b / np.linalg.norm(b))


def test_from_two_vectors_equals_scipy_align_vectors():
    rng = np.random.default_rng(20)
    a = rng.normal(size=(300, 3))
    b = rng.normal(size=(300, 3)) * rng.uniform(0.01, 100, (300, 1))
    q = slerp.from_two_vectors(a, b)
    for i in range(300):
        ref = Rotation.align_vectors([b[i]], [a[i]])[0].as_quat()
        assert rot_angle(q[i], ref) <= 1e-12
        assert _maps(q[i], a[i], b[i]) <= 1e-15
    assert np.all(q[:, 3] >= 0)
    # broadcasting
    assert slerp.from_two_vectors(a[:, None], b[None, :5]).shape == (300, 5, 4)


@pytest.mark.parametrize(
    "a",
    [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 3.0], [0.3, -0.5, 0.2], [-2.0, 1e-3, 5.0], [1.0, 1.0, 1.0]],
)
def test_from_two_vectors_parallel_antiparallel_nearly(a):
    a = np.asarray(a)
    rng = np.random.default_rng(21)
    # parallel (different lengths): the identity
    q = slerp.from_two_vectors(a, 2.5 * a)
    assert rot_angle(q, [0, 0, 0, 1.0]) <= 1e-15
    # antiparallel: a half-turn about scipy's axis
    q = slerp.from_two_vectors(a, -a)
    ref = Rotation.align_vectors([-a], [a])[0].as_quat()
    assert rot_angle(q, ref) <= 1e-12
    assert abs(np.linalg.norm(q) - 1) <= 1e-15 and _maps(q, a, -a) <= 1e-15
    # nearly antiparallel and nearly parallel, 1e-10 apart
    for _ in range(50):
        p = rng.normal(size=3)
        p -= (p @ a) / (a @ a) * a
        p *= 1e-10 * np.linalg.norm(a) / np.linalg.norm(p)
        for b in (-a + p, a + p):
            q = slerp.from_two_vectors(a, b)
            assert abs(np.linalg.norm(q) - 1) <= 1e-15
            assert _maps(q, a, b) <= 1e-15


def test_from_two_vectors_bad_input():
    with pytest.raises(slerp.DegenerateError, match=r"^b\[1\] is the zero vector"):
        slerp.from_two_vectors([1.0, 0, 0], [[0, 1.0, 0], [0, 0, 0]])
    with pytest.raises(slerp.DegenerateError, match=r"^a\[0\] is the zero vector"):
        slerp.from_two_vectors([[0.0, 0, 0]], [1.0, 0, 0])
    with pytest.raises(slerp.NonFiniteError, match=r"^a\[1\] contains NaN"):
        slerp.from_two_vectors([[1.0, 0, 0], [np.nan, 0, 0]], [1.0, 0, 0])
    with pytest.raises(slerp.InvalidArgumentError, match="do not broadcast"):
        slerp.from_two_vectors(np.ones((2, 3)), np.ones((3, 3)))


# ---------------------------------------------------------------- look_rotation


def _glm_xyzw(q):
    return np.array([q.x, q.y, q.z, q.w])


def test_look_rotation_matches_glm():
    rng = np.random.default_rng(30)
    f = rng.normal(size=(200, 3))
    up = rng.normal(size=(200, 3))
    neg = slerp.look_rotation(f, up)
    pos = slerp.look_rotation(f, up, forward_axis="+z")
    for i in range(200):
        d = glm.dvec3(*(f[i] / np.linalg.norm(f[i])))
        u = glm.dvec3(*(up[i] / np.linalg.norm(up[i])))
        assert rot_angle(neg[i], _glm_xyzw(glm.quatLookAtRH(d, u))) <= 1e-12
        assert rot_angle(pos[i], _glm_xyzw(glm.quatLookAtLH(d, u))) <= 1e-12
    assert np.all(neg[:, 3] >= 0) and np.all(pos[:, 3] >= 0)


def test_look_rotation_independent_construction():
    rng = np.random.default_rng(31)
    f = rng.normal(size=(100, 3))
    up = rng.normal(size=(100, 3))
    for axis, body in (("-z", [0, 0, -1.0]), ("+z", [0, 0, 1.0])):
        q = slerp.look_rotation(f, up, forward_axis=axis)
        fh = f / np.linalg.norm(f, axis=-1, keepdims=True)
        assert vec_rel_err(slerp.rotate(q, body), fh) <= 1e-15
        y = slerp.rotate(q, [0, 1.0, 0])
        x = slerp.rotate(q, [1.0, 0, 0])
        # body +y in the plane of forward and up, on up's side; body x perpendicular to up
        assert np.max(np.abs(np.einsum("ij,ij->i", x, up))) <= 1e-14 * np.max(np.abs(up))
        assert np.all(np.einsum("ij,ij->i", y, up) > 0)
    # the default up is +y, and a camera looking down -z is the identity
    assert rot_angle(slerp.look_rotation([0, 0, -2.0]), [0, 0, 0, 1.0]) <= 1e-15
    assert slerp.look_rotation(np.ones((4, 1, 3)), np.eye(3)[[0, 2]]).shape == (4, 2, 4)


def test_look_rotation_bad_input():
    with pytest.raises(slerp.DegenerateError, match=r"^forward\[1\] is parallel to up"):
        slerp.look_rotation([[1.0, 0, 0], [0, 3.0, 0]])
    with pytest.raises(slerp.DegenerateError, match=r"^forward\[0\] is the zero vector"):
        slerp.look_rotation([[0.0, 0, 0]])
    with pytest.raises(slerp.DegenerateError, match=r"^up is the zero vector"):
        slerp.look_rotation([1.0, 0, 0], [0.0, 0, 0])
    with pytest.raises(slerp.InvalidArgumentError, match=r"forward_axis must be one of"):
        slerp.look_rotation([1.0, 0, 0], forward_axis="z")
    with pytest.raises(slerp.NonFiniteError, match=r"^up contains NaN"):
        slerp.look_rotation([1.0, 0, 0], [np.nan, 1, 0])


def test_forward_axes_are_the_cores():
    from slerp import _core
    from slerp.options import FORWARD_AXES

    for name in FORWARD_AXES:
        _core.f64.check_forward_axis(name)
    for bad in ("z", "-Z", "+y", ""):
        with pytest.raises(slerp.InvalidArgumentError):
            _core.f64.check_forward_axis(bad)


# ---------------------------------------------------------------- mean


def test_mean_matches_scipy_up_to_sign():
    rng = np.random.default_rng(40)
    for n in (1, 2, 5, 100):
        q = random_unit(rng, n)
        ours = slerp.mean(q)
        assert ours.shape == (4,) and ours[3] >= 0
        assert rot_angle(ours, Rotation.from_quat(q).mean().as_quat()) <= 1e-12
        w = rng.uniform(0, 2, n)
        ref = Rotation.from_quat(q).mean(weights=w).as_quat()
        assert rot_angle(slerp.mean(q, w), ref) <= 1e-12


def test_mean_axis_as_scipy():
    rng = np.random.default_rng(41)
    q = random_unit(rng, (3, 4, 5))
    r = Rotation.from_quat(q)
    w = rng.uniform(0.1, 1.0, (4, 5))
    for axis in (None, 0, 1, 2, -1, (0, 2), (2, 0), (0, 1, 2)):
        ours = slerp.mean(q, axis=axis)
        ref = r.mean(axis=axis).as_quat()
        assert ours.shape == ref.shape
        assert np.max(rot_angle(ours, ref)) <= 1e-12
        ours = slerp.mean(q, w, axis=axis)
        ref = r.mean(weights=w, axis=axis).as_quat()
        assert np.max(rot_angle(ours, ref)) <= 1e-12


def test_mean_unchanged_when_inputs_are_negated():
    rng = np.random.default_rng(42)
    q = random_unit(rng, (6, 50))
    m = slerp.mean(q, axis=1)
    for _ in range(5):
        s = rng.choice([-1.0, 1.0], size=(6, 50, 1))
        np.testing.assert_array_equal(slerp.mean(q * s, axis=1), m)


def test_mean_float32_and_single_rotation():
    rng = np.random.default_rng(43)
    q = random_unit(rng, 10, dtype=np.float32)
    m = slerp.mean(q)
    assert m.dtype == np.float32
    assert rot_angle(m, slerp.mean(q.astype(np.float64))) <= 1e-7
    one = -random_unit(rng)
    np.testing.assert_allclose(slerp.mean(one), slerp.canonical(one), atol=1e-15)


def test_mean_bad_input():
    rng = np.random.default_rng(44)
    q = random_unit(rng, (2, 3))
    bad = q.copy()
    bad[1, 2] *= 2
    # the index names the user's array whatever the axes reduced
    for axis in (None, 0, 1):
        with pytest.raises(slerp.NotUnitError, match=r"^q\[1, 2\] is not a unit"):
            slerp.mean(bad, axis=axis)
    with pytest.raises(slerp.DegenerateError, match=r"^weights\[1\] is negative"):
        slerp.mean(q, [1.0, -1.0, 1.0])
    with pytest.raises(slerp.NonFiniteError, match=r"^weights\[0, 1\] contains NaN"):
        slerp.mean(q, [[1.0, np.nan, 1.0], [1, 1, 1]])
    with pytest.raises(slerp.InvalidArgumentError, match="do not broadcast"):
        slerp.mean(q, [1.0, 2.0])
    with pytest.raises(slerp.InvalidArgumentError, match="out of bounds"):
        slerp.mean(q, axis=2)
    with pytest.raises(slerp.InvalidArgumentError, match="empty"):
        slerp.mean(np.zeros((0, 4)))
    # two rotations 180 degrees apart: every rotation between them is a mean
    half = np.array([[0, 0, 0, 1.0], [1.0, 0, 0, 0]])
    with pytest.raises(slerp.DegenerateError, match=r"^q\[0\] starts a set .* not unique"):
        slerp.mean(half)
    with pytest.raises(slerp.DegenerateError, match=r"^q\[1, 0\] starts a set"):
        slerp.mean(np.stack([q[0, :2], half]), axis=1)
    with pytest.raises(slerp.DegenerateError, match="not unique"):
        slerp.mean(q, np.zeros(3))


# ---------------------------------------------------------------- random


def _uniformity(q):
    """KS p-values: rotation angles against the Haar CDF (θ − sin θ)/π, and the axes'
    z component (uniform on [-1, 1] by Archimedes) and azimuth (uniform on [-π, π])."""
    theta = slerp.magnitude(q)
    axis, _ = slerp.as_axis_angle(q)
    p_angle = stats.kstest(theta, lambda t: (t - np.sin(t)) / np.pi).pvalue
    p_z = stats.kstest(axis[:, 2], stats.uniform(-1, 2).cdf).pvalue
    p_az = stats.kstest(
        np.arctan2(axis[:, 1], axis[:, 0]), stats.uniform(-np.pi, 2 * np.pi).cdf
    ).pvalue
    return p_angle, p_z, p_az


def test_random_is_uniform_on_so3():
    q = slerp.random(20_000, rng=12345)
    assert q.shape == (20_000, 4) and q.dtype == np.float64
    assert np.max(np.abs(np.linalg.norm(q, axis=-1) - 1)) <= 1e-15
    assert min(_uniformity(q)) > 1e-3


def test_uniformity_test_can_fail():
    # quaternions normalised from a cube are not uniform: the same test rejects them
    rng = np.random.default_rng(12345)
    c = rng.uniform(-1, 1, (20_000, 4))
    c /= np.linalg.norm(c, axis=-1, keepdims=True)
    # and neither are uniform angles about uniform axes
    ax = rng.normal(size=(20_000, 3))
    u = slerp.from_axis_angle(ax, rng.uniform(0, np.pi, 20_000))
    assert min(_uniformity(c)) < 1e-6
    assert min(_uniformity(u)) < 1e-6


def test_random_seeding_and_shapes():
    a = slerp.random(5, rng=7)
    np.testing.assert_array_equal(a, slerp.random(5, rng=np.random.default_rng(7)))
    assert not np.array_equal(a, slerp.random(5, rng=8))
    assert slerp.random(rng=1).shape == (4,)
    assert slerp.random(0).shape == (0, 4)
    with pytest.raises(TypeError, match="n must be an int"):
        slerp.random(2.5)
    with pytest.raises(slerp.InvalidArgumentError, match="n must be >= 0"):
        slerp.random(-1)


# ---------------------------------------------------------------- magnitude


def test_magnitude_matches_scipy():
    rng = np.random.default_rng(50)
    q = random_unit(rng, 1000)
    assert np.max(np.abs(slerp.magnitude(q) - Rotation.from_quat(q).magnitude())) <= 1e-12
    np.testing.assert_array_equal(slerp.magnitude(-q), slerp.magnitude(q))
    # near 0 and near pi: exact to rounding
    for ang in (1e-12, 1e-6, np.pi - 1e-6, np.pi - 1e-9, np.pi):
        qq = slerp.from_axis_angle([0.3, -0.2, 0.9], ang)
        assert abs(float(slerp.magnitude(qq)) - ang) <= 4e-16 * max(ang, 1)
        assert abs(Rotation.from_quat(qq).magnitude() - float(slerp.magnitude(qq))) <= 1e-12
    assert slerp.magnitude(q.astype(np.float32)).dtype == np.float32
    assert slerp.magnitude(q.reshape(10, 100, 4)).shape == (10, 100)
    with pytest.raises(slerp.NotUnitError, match=r"^q\[1\] "):
        slerp.magnitude([[0, 0, 0, 1.0], [0, 0, 0, 3.0]])


@settings(max_examples=100, deadline=None)
@given(unit_quaternions(), unit_quaternions())
def test_magnitude_of_relative_rotation_is_angle_between(p, q):
    rel = slerp.multiply(slerp.conjugate(p), q)
    assert abs(slerp.magnitude(rel) - slerp.angle_between(p, q)) <= 1e-12


@settings(max_examples=100, deadline=None)
@given(unit_quaternions(), st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=3))
def test_rotate_is_q_v_qstar(q, v):
    qv = slerp.multiply(slerp.multiply(q, np.r_[v, 0.0]), slerp.conjugate(q))
    np.testing.assert_allclose(slerp.rotate(q, v), qv[:3], atol=1e-12 * (1 + np.abs(v).max()))


# ---------------------------------------------------------------- from_axis_angle edges


def test_from_axis_angle_zero_angle_is_identity_for_any_axis():
    axes = np.array([[0.0, 0, 0], [1.0, 2, 3], [1e-300, 0, 0], [-0.0, 0, 0]])
    for dt in (np.float64, np.float32):
        out = slerp.from_axis_angle(axes.astype(dt), np.zeros(4, dt))
        np.testing.assert_array_equal(out, np.tile([0, 0, 0, 1.0], (4, 1)))
        assert out.dtype == dt
    np.testing.assert_array_equal(slerp.from_axis_angle([0, 0, 0], 0, degrees=True), [0, 0, 0, 1.0])
    # a zero axis with any other angle has no answer
    with pytest.raises(slerp.DegenerateError, match=r"^axis\[1\] is the zero vector"):
        slerp.from_axis_angle([[1.0, 0, 0], [0, 0, 0]], [0.0, 1.0])


@pytest.mark.parametrize(
    "axis", [[5e-324, 0, 0], [5e-324, 5e-324, 0], [1e-310, -3e-310, 2e-309], [1e300, 1e308, -1e308]]
)
def test_from_axis_angle_tiny_and_huge_axes_give_unit_results(axis):
    q = slerp.from_axis_angle(axis, 1.0)
    assert np.all(np.isfinite(q)) and abs(np.linalg.norm(q) - 1) <= 1e-15
    ax, ang = slerp.as_axis_angle(q)
    big = np.asarray(axis) / np.max(np.abs(axis))
    np.testing.assert_allclose(ax, big / np.linalg.norm(big), atol=1e-15)
    assert abs(ang - 1.0) <= 1e-15


def test_from_axis_angle_subnormal_float32():
    q = slerp.from_axis_angle(np.array([1e-45, 0, 0], np.float32), np.float32(1.0))
    assert q.dtype == np.float32 and np.all(np.isfinite(q))
    np.testing.assert_allclose(q, [np.sin(0.5), 0, 0, np.cos(0.5)], rtol=1e-7)
    # 5e-324 is 0 in float32: a zero axis, a typed error
    with pytest.raises(slerp.DegenerateError, match=r"^axis is the zero vector"):
        slerp.from_axis_angle(np.array([5e-324, 0, 0], np.float32), np.float32(1.0))


# ---------------------------------------------------------------- scipy Rotation objects


@pytest.mark.parametrize(
    "call",
    [
        lambda r: slerp.slerp(r, [0, 0, 0, 1.0], 0.5),
        lambda r: slerp.rotate(r, [1.0, 0, 0]),
        lambda r: slerp.as_matrix(r),
        lambda r: slerp.mean(r),
        lambda r: slerp.multiply(r, r),
        lambda r: slerp.Track([0.0, 1.0], r, "slerp"),
    ],
)
def test_scipy_rotation_where_quaternions_are_expected(call):
    r = Rotation.from_rotvec([[0, 0, 0.1], [0, 0.2, 0]])
    with pytest.raises(TypeError, match=r"is a scipy Rotation; .*slerp\.from_scipy"):
        call(r)
    np.testing.assert_array_equal(slerp.from_scipy(r), r.as_quat())
