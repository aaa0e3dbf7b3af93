"""The fast kernels' special paths: they must give the same answers as the reference maths.

The batch kernels run in SIMD on several threads, with a closed form for rotation matrices and
libm for arguments beyond the fast sine's range; these tests pin that every such path agrees
with an independent reference, and that results do not depend on the thread count.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import slerp
from conftest import random_unit, rot_angle
from mpref import angle_to, exact_slerp


@pytest.fixture
def one_thread():
    slerp.set_threads(1)
    yield
    slerp.set_threads(None)


def test_results_do_not_depend_on_thread_count(one_thread):
    rng = np.random.default_rng(0)
    n = 100_000  # above the parallel threshold
    q0, q1 = random_unit(rng, n), random_unit(rng, n)
    t = rng.uniform(-1, 2, n)
    keys = slerp.unflip(random_unit(rng, 50))
    tr = slerp.Track(np.arange(50.0), keys, "bezier")
    ts = rng.uniform(0, 49, n)
    single = [slerp.slerp(q0, q1, t), slerp.nlerp(q0, q1, t), tr(ts), slerp.as_euler(q0, "ZXZ")]
    slerp.set_threads(2)
    multi = [slerp.slerp(q0, q1, t), slerp.nlerp(q0, q1, t), tr(ts), slerp.as_euler(q0, "ZXZ")]
    for a, b in zip(single, multi):
        assert np.array_equal(a, b)


def test_first_bad_item_reported_whatever_the_threads():
    rng = np.random.default_rng(1)
    q0 = random_unit(rng, 200_000)
    q0[150_000] *= 2
    q0[170_000] *= 3
    for th in (1, 2):
        slerp.set_threads(th)
        with pytest.raises(slerp.NotUnitError, match=r"^q0\[150000\] "):
            slerp.slerp(q0, q0, 0.5)
    slerp.set_threads(None)


@pytest.mark.parametrize("t", [1e4, -3e5, 1e6, 1e7])
def test_far_extrapolation_takes_the_accurate_path(t):
    q0 = slerp.from_axis_angle([0, 0, 1], 0.1)
    q1 = slerp.from_axis_angle([0, 0, 1], 0.35)
    err = angle_to(exact_slerp(q0, q1, t), slerp.slerp(q0, q1, t))
    assert err <= (1 + abs(t)) * 1e-15
    # the batch kernel and the one-pair path agree
    assert np.array_equal(slerp.slerp(q0, q1, np.array([t, 0.5]))[0], slerp.slerp(q0, q1, t))


def test_far_extrapolation_of_a_track():
    keys = slerp.from_axis_angle([0, 1, 0], [0.0, 0.2, 0.5])
    tr = slerp.Track([0.0, 1.0, 2.0], keys, "slerp", extrapolate="extend")
    t = np.array([-1e5, 3e5])
    ref = [
        slerp.slerp(tr.rotations[0], tr.rotations[1], t[0]),
        slerp.slerp(tr.rotations[1], tr.rotations[2], t[1] - 1),
    ]
    assert np.max(rot_angle(tr(t), np.array(ref))) < 1e-9


def test_from_matrix_closed_form_equals_eigen_method():
    # rotation matrices (fast path) vs the same rotations perturbed beyond the fast-path
    # residual (eigen path): both must be the nearest rotation (checked by SVD)
    rng = np.random.default_rng(2)
    q = random_unit(rng, 2000)
    m = slerp.as_matrix(q)
    assert np.max(rot_angle(slerp.from_matrix(m), q)) < 4e-16 * 8
    for eps in (1e-10, 1e-7, 1e-3):
        mp = m + eps * rng.normal(size=m.shape)
        u, _, vt = np.linalg.svd(mp)
        d = np.sign(np.linalg.det(u @ vt))
        ref = u @ (np.eye(3) * np.stack([np.ones_like(d), np.ones_like(d), d], -1)[:, None, :]) @ vt
        got = slerp.as_matrix(slerp.from_matrix(mp))
        assert np.max(np.abs(got - ref)) < 1e-13


def test_from_matrix_homogeneous_fast_and_slow():
    q = random_unit(np.random.default_rng(3), 10)
    h = slerp.as_matrix(q, homogeneous=True)
    h[:, :3, 3] = [1.0, 2.0, 3.0]
    assert np.max(rot_angle(slerp.from_matrix(h), q)) < 1e-15
    h[4, 3, 1] = 0.5
    with pytest.raises(slerp.DegenerateError, match=r"^m\[4\] is not an affine homogeneous matrix"):
        slerp.from_matrix(h)


def test_from_euler_huge_angles_take_libm():
    a = np.array([[1e7, 2e6, -3e8], [0.1, 0.2, 0.3]])
    from scipy.spatial.transform import Rotation

    ref = Rotation.from_euler("ZYX", a).as_quat()
    assert np.max(rot_angle(slerp.from_euler("ZYX", a), ref)) < 1e-6  # scipy's own error at 1e8


def test_float32_kernels_match_float64_rounded():
    rng = np.random.default_rng(4)
    q0, q1 = random_unit(rng, 5000, np.float32), random_unit(rng, 5000, np.float32)
    t = rng.uniform(0, 1, 5000).astype(np.float32)
    r32 = slerp.slerp(q0, q1, t)
    r64 = slerp.slerp(q0.astype(np.float64), q1.astype(np.float64), t.astype(np.float64))
    assert np.array_equal(r32, r64.astype(np.float32))  # f32 is computed in f64, rounded once
    e32 = slerp.as_euler(q0, "xyz")
    e64 = slerp.as_euler(q0.astype(np.float64), "xyz")
    assert np.array_equal(e32, e64.astype(np.float32))


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_fused_algebra_kernels_equal_item_by_item(dtype: Any) -> None:
    """multiply / conjugate / inverse / normalize run fused (compute, then check the block) in
    blocks, on two threads above the parallel threshold, with a whole-block plain norm: the
    bits of each item computed alone, including blocks that hold tiny and huge quaternions
    (the rescaled norm)."""
    rng = np.random.default_rng(3)
    n = 70_000
    p = rng.normal(size=(n, 4)).astype(dtype)
    q = rng.normal(size=(n, 4)).astype(dtype)
    tiny, huge = (1e-160, 1e160) if dtype == np.float64 else (1e-25, 1e25)
    p[1000] *= tiny
    p[40_000] *= huge
    p[40_001] = np.array([tiny, 0, 0, 0], dtype=dtype)
    one = slice(0, None, 997)  # items computed alone
    for f in (slerp.conjugate, slerp.inverse, slerp.normalize):
        with np.errstate(all="ignore"):
            whole = f(p)
        alone = np.stack([f(x) for x in p[one]])
        assert whole.dtype == dtype
        assert whole[one].tobytes() == alone.tobytes(), f.__name__
        for i in (1000, 40_000, 40_001):
            assert whole[i].tobytes() == f(p[i]).tobytes(), (f.__name__, i)
    whole = slerp.multiply(p, q)
    alone = np.stack([slerp.multiply(a, b) for a, b in zip(p[one], q[one])])
    assert whole[one].tobytes() == alone.tobytes()
    assert slerp.multiply(p[:1], q)[5].tobytes() == slerp.multiply(p[0], q[5]).tobytes()


def test_fused_algebra_kernels_report_the_first_bad_item() -> None:
    slerp.set_threads(2)
    try:
        n = 70_000
        p = np.tile([0.0, 0.0, 0.0, 1.0], (n, 4 // 4))
        q = p.copy()
        q[50_000, 1] = np.nan
        q[60_000, 2] = np.inf
        p[65_000, 0] = np.nan
        with pytest.raises(slerp.NonFiniteError, match=r"^p\[65000\] "):
            slerp.multiply(p, q)  # p is checked before q, as one pass of checks would
        with pytest.raises(slerp.NonFiniteError, match=r"^q\[50000\] "):
            slerp.conjugate(q)
        z = p.copy()
        z[33_000] = 0.0
        z[65_000] = [0, 0, 0, 1.0]
        with pytest.raises(slerp.DegenerateError, match=r"^q\[33000\] "):
            slerp.inverse(z)
        with pytest.raises(slerp.DegenerateError, match=r"^q\[33000\] "):
            slerp.normalize(z)
        big = np.tile([0.0, 0.0, 1e200, 1e200], (n, 1))
        with pytest.raises(slerp.DegenerateError, match=r"^p\[0\] times q overflows"):
            slerp.multiply(big, big)
        small32 = np.tile(np.float32([0, 0, 0, 1e-39]), (n, 1))
        small32[:40_000] = np.float32([0, 0, 0, 1])
        with pytest.raises(slerp.DegenerateError, match=r"^q\[40000\] is too small"):
            slerp.inverse(small32)
    finally:
        slerp.set_threads(None)


def test_unit_checks_in_blocks_report_the_first_bad_item() -> None:
    """check_unit passes whole blocks of 256 by the plain norm and re-checks a failing block
    item by item: the first bad item is still the one reported, in any block."""
    q = np.tile([0.0, 0.0, 0.0, 1.0], (1000, 1))
    q[300] = [0, 0, 0, 1.01]
    q[700, 2] = np.nan
    with pytest.raises(slerp.NotUnitError, match=r"^q\[300\] "):
        slerp.mean(q)
    q[300] = [0, 0, 0, 1.0]
    with pytest.raises(slerp.NonFiniteError, match=r"^q\[700\] "):
        slerp.mean(q)
    q[700] = [0, 0, 0, 1.0 + 0.9e-6]  # within the tolerance: passes
    assert np.array_equal(slerp.mean(q), [0, 0, 0, 1.0])


def test_mean_lanes_do_not_depend_on_threads_or_grouping() -> None:
    rng = np.random.default_rng(5)
    q = slerp.normalize(rng.normal(size=(6, 1001, 4)) * [0.1, 0.1, 0.1, 1])
    w = rng.uniform(0, 2, (6, 1001))
    slerp.set_threads(1)
    try:
        one = slerp.mean(q, w, axis=1)
    finally:
        slerp.set_threads(None)
    assert slerp.mean(q, w, axis=1).tobytes() == one.tobytes()
    for g in range(6):
        assert slerp.mean(q[g], w[g]).tobytes() == one[g].tobytes()
