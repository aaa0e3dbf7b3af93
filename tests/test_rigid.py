"""Rigid motions as unit dual quaternions (``slerp.rigid``): ScLERP, DLB, blends, RigidTrack,
conversions and round trips with scipy's and slerp.scipy's ``RigidTransform``.

Layout everywhere: real part then dual part, each (x, y, z, w).
"""

from __future__ import annotations

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import slerp
from mpref import _norm, _vec
from slerp.errors import DegenerateError, InvalidArgumentError, NotUnitError, TimesError

mp.mp.dps = 50


def motions(rng: np.random.Generator, n: int, scale: float = 3.0) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return slerp.dq_from_rt(q, rng.normal(scale=scale, size=(n, 3)))


def rt_dist(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation angle and translation distance between motions (sign-free)."""
    qa, ta = slerp.dq_as_rt(a)
    qb, tb = slerp.dq_as_rt(b)
    return slerp.angle_between(qa, qb), np.linalg.norm(ta - tb, axis=-1)


# --- an independent reference: the screw of the relative motion, in mpmath ------------------


def _qmul(p, q):
    px, py, pz, pw = p
    qx, qy, qz, qw = q
    return [
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
        pw * qw - px * qx - py * qy - pz * qz,
    ]


def _conj(q):
    return [-q[0], -q[1], -q[2], q[3]]


def _rot(q, v):
    r = _qmul(_qmul(q, [v[0], v[1], v[2], mp.mpf(0)]), _conj(q))
    return r[:3]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def exact_sclerp(s0, s1, u):
    """ScLERP of float dual quaternions at 50 digits, by Chasles' screw (not by the
    dual-quaternion logarithm): the relative motion (R, t) is the rotation by θ about the
    line through p with direction l and the slide d along it; at u it is the rotation by uθ
    about that line and the slide u·d, composed after σ0. Returns (quaternion, translation)."""
    r0, d0 = _vec(s0[:4]), _vec(s0[4:])
    r1, d1 = _vec(s1[:4]), _vec(s1[4:])
    n0, n1 = _norm(r0), _norm(r1)
    r0, r1 = [c / n0 for c in r0], [c / n1 for c in r1]
    t0 = [2 * c for c in _qmul([c / n0 for c in d0], _conj(r0))[:3]]
    t1 = [2 * c for c in _qmul([c / n1 for c in d1], _conj(r1))[:3]]
    if mp.fsum(x * y for x, y in zip(r0, r1)) < 0:
        r1 = [-c for c in r1]
    r = _qmul(_conj(r0), r1)  # relative rotation, w >= 0
    t = _rot(_conj(r0), [a - b for a, b in zip(t1, t0)])  # relative translation
    sv = _norm(r[:3])
    uu = mp.mpf(float(u))
    if sv < mp.mpf("1e-40"):  # no rotation (to 50 digits): a pure slide
        ru = [mp.mpf(0), mp.mpf(0), mp.mpf(0), mp.mpf(1)]
        tu = [uu * c for c in t]
    else:
        th = 2 * mp.atan2(sv, r[3])
        lv = [c / sv for c in r[:3]]
        d = mp.fsum(a * b for a, b in zip(t, lv))
        tp = [a - d * b for a, b in zip(t, lv)]
        cot = mp.cos(th / 2) / mp.sin(th / 2)
        p = [(a + cot * b) / 2 for a, b in zip(tp, _cross(lv, tp))]
        ru = [mp.sin(uu * th / 2) * c for c in lv] + [mp.cos(uu * th / 2)]
        rp = _rot(ru, p)
        tu = [a - b + uu * d * c for a, b, c in zip(p, rp, lv)]
    q = _qmul(r0, ru)
    tt = [a + b for a, b in zip(t0, _rot(r0, tu))]
    return q, tt


def err_to_ref(s, ref) -> tuple[float, float]:
    q, t = slerp.dq_as_rt(s)
    qr, tr = ref
    rq = _vec(q)
    d = _norm([a - b for a, b in zip(rq, qr)])
    sm = _norm([a + b for a, b in zip(rq, qr)])
    ang = float(4 * mp.atan2(min(d, sm), max(d, sm)))
    return ang, float(_norm([mp.mpf(float(a)) - b for a, b in zip(t, tr)]))


# --- conversions ----------------------------------------------------------------------------


def test_layout_and_round_trips_with_scipy() -> None:
    from scipy.spatial.transform import RigidTransform as SRT
    from scipy.spatial.transform import Rotation as SR

    from slerp.scipy import RigidTransform

    rng = np.random.default_rng(1)
    q = SR.random(50, rng=rng).as_quat()
    t = rng.normal(scale=5, size=(50, 3))
    s = slerp.dq_from_rt(q, t)
    theirs = SRT.from_components(t, SR.from_quat(q))
    # the layout is scipy's: real part then dual part, each x y z w
    d = theirs.as_dual_quat()
    d = d * np.sign(np.sum(d[:, :4] * s[:, :4], axis=1))[:, None]
    np.testing.assert_allclose(s, d, atol=1e-12)
    # RigidTransform <-> dual quaternion <-> matrix, to 1e-12
    ours = RigidTransform.from_dual_quat(s)
    np.testing.assert_allclose(ours.as_matrix(), theirs.as_matrix(), atol=1e-12)
    np.testing.assert_allclose(slerp.dq_as_matrix(s), theirs.as_matrix(), atol=1e-12)
    back = slerp.dq_from_matrix(ours.as_matrix())
    assert np.all(rt_dist(back, s)[0] < 1e-12) and np.all(rt_dist(back, s)[1] < 1e-12)
    np.testing.assert_allclose(
        RigidTransform.from_matrix(slerp.dq_as_matrix(s)).as_matrix(),
        theirs.as_matrix(),
        atol=1e-12,
    )
    q2, t2 = slerp.dq_as_rt(ours.as_dual_quat())
    np.testing.assert_allclose(t2, t, atol=1e-12)
    assert np.all(slerp.angle_between(q2, q) < 1e-12)
    # exponential coordinates are scipy's
    np.testing.assert_allclose(slerp.dq_as_exp_coords(s), theirs.as_exp_coords(), atol=1e-11)
    x = rng.normal(size=(20, 6))
    np.testing.assert_allclose(
        slerp.dq_as_matrix(slerp.dq_from_exp_coords(x)),
        SRT.from_exp_coords(x).as_matrix(),
        atol=1e-12,
    )
    # points
    v = rng.normal(size=(50, 3))
    np.testing.assert_allclose(slerp.dq_transform(s, v), theirs.apply(v), atol=1e-12)
    np.testing.assert_allclose(
        slerp.dq_transform(s, v, inverse=True), theirs.apply(v, inverse=True), atol=1e-12
    )
    # composition and inverse follow the matrices
    a, b = s[:25], s[25:]
    np.testing.assert_allclose(
        slerp.dq_as_matrix(slerp.dq_multiply(a, b)),
        slerp.dq_as_matrix(a) @ slerp.dq_as_matrix(b),
        atol=1e-12,
    )
    np.testing.assert_allclose(
        slerp.dq_as_matrix(slerp.dq_inverse(s)), np.linalg.inv(theirs.as_matrix()), atol=1e-12
    )


def test_dtypes_shapes_and_errors() -> None:
    rng = np.random.default_rng(2)
    s = motions(rng, 6).reshape(2, 3, 8)
    assert slerp.sclerp(s, s[:1], 0.3).shape == (2, 3, 8)
    s32 = s.astype(np.float32)
    out = slerp.sclerp(s32, s32[:, ::-1], np.float32(0.5))
    assert out.dtype == np.float32
    np.testing.assert_allclose(out, slerp.sclerp(s, s[:, ::-1], 0.5), atol=2e-6)
    assert slerp.dq_from_rt(np.float32([0, 0, 0, 1]), np.float32([1, 2, 3])).dtype == np.float32
    bad = s.copy()
    bad[1, 2, 3] += 0.5
    with pytest.raises(NotUnitError, match=r"s1\[1, 2\]"):
        slerp.sclerp(s, bad, 0.5)
    skew = s.copy()
    skew[0, 1, 7] += 0.5  # dual part not orthogonal to the real part
    with pytest.raises(DegenerateError, match=r"s0\[0, 1\] is not a unit dual quaternion"):
        slerp.dlb(skew, s, 0.5)
    with pytest.raises(InvalidArgumentError, match=r"shape \(\.\.\., 8\)"):
        slerp.sclerp(s[..., :7], s, 0.5)
    with pytest.raises(InvalidArgumentError, match="path must be one of"):
        slerp.sclerp(s, s, 0.5, path="long")  # type: ignore[arg-type]
    with pytest.raises(NotUnitError, match=r"q\[1\]"):
        slerp.dq_from_rt([[0, 0, 0, 1.0], [0, 0, 0, 2.0]], [0, 0, 0])
    with pytest.raises(DegenerateError, match="zero real part"):
        slerp.dq_normalize(np.zeros(8))
    with pytest.raises(DegenerateError, match=r"m\[1\]"):
        m = np.stack([np.eye(4), np.diag([-1.0, 1, 1, 1])])
        slerp.dq_from_matrix(m)


# --- ScLERP ---------------------------------------------------------------------------------


def test_sclerp_endpoints_bit_exact() -> None:
    rng = np.random.default_rng(3)
    a, b = motions(rng, 100), motions(rng, 100)
    np.testing.assert_array_equal(slerp.sclerp(a, b, 0.0), a)
    end = np.where((np.sum(a[:, :4] * b[:, :4], axis=1) < 0)[:, None], -b, b)
    np.testing.assert_array_equal(slerp.sclerp(a, b, 1.0), end)
    np.testing.assert_array_equal(slerp.sclerp(a, b, 1.0, path="oriented"), b)
    for dt in (np.float32,):
        a32, b32 = a.astype(dt), b.astype(dt)
        np.testing.assert_array_equal(slerp.sclerp(a32, b32, dt(0)), a32)


def test_sclerp_constant_screw_velocity() -> None:
    """Finite differences: equal steps in t are equal relative motions (body frame), so the
    angular and the linear velocity of the screw are constant; the real part is slerp."""
    rng = np.random.default_rng(4)
    a, b = motions(rng, 40), motions(rng, 40)
    t = np.linspace(0.0, 1.0, 33)
    path = slerp.sclerp(a[:, None], b[:, None], t)  # (40, 33, 8)
    steps = slerp.dq_multiply(slerp.dq_inverse(path[:, :-1]), path[:, 1:])
    tw = slerp.dq_as_exp_coords(steps)  # twist of each step
    np.testing.assert_allclose(tw, np.broadcast_to(tw[:, :1], tw.shape), atol=1e-12)
    # and the twist per step is 1/32 of the whole screw's
    whole = slerp.dq_as_exp_coords(slerp.dq_multiply(slerp.dq_inverse(a), slerp.sclerp(a, b, 1.0)))
    np.testing.assert_allclose(tw[:, 0] * 32, whole, atol=1e-11)
    q = slerp.dq_as_rt(path)[0]
    ref = slerp.slerp(a[:, None, :4], b[:, None, :4], t)
    assert np.all(slerp.angle_between(q, ref) < 1e-14)


def test_sclerp_pure_limits() -> None:
    rng = np.random.default_rng(5)
    t = np.linspace(-0.5, 1.5, 21)
    q0 = slerp.random(30, rng=rng)
    q1 = slerp.random(30, rng=rng)
    # a pure translation between the ends: the rotation stays, the translation is linear
    t0, t1 = rng.normal(size=(30, 3)), rng.normal(size=(30, 3))
    q, tr = slerp.dq_as_rt(
        slerp.sclerp(slerp.dq_from_rt(q0, t0)[:, None], slerp.dq_from_rt(q0, t1)[:, None], t)
    )
    assert np.all(slerp.angle_between(q, q0[:, None]) < 1e-15)
    lin = t0[:, None] + t[:, None] * (t1 - t0)[:, None]
    np.testing.assert_allclose(tr, lin, atol=1e-13)
    # rotations about axes through the origin: the translation stays 0, the rotation slerps
    z = np.zeros((30, 3))
    q, tr = slerp.dq_as_rt(
        slerp.sclerp(slerp.dq_from_rt(q0, z)[:, None], slerp.dq_from_rt(q1, z)[:, None], t)
    )
    assert np.abs(tr).max() < 1e-15
    assert np.all(slerp.angle_between(q, slerp.slerp(q0[:, None], q1[:, None], t)) < 1e-14)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, 1.0))
def test_sclerp_short_screw(seed: int, t: float) -> None:
    """q vs −q: the short screw as a motion, whatever the signs of the ends; it turns by at
    most a half turn."""
    rng = np.random.default_rng(seed)
    a, b = motions(rng, 1)[0], motions(rng, 1)[0]
    if abs(np.dot(a[:4], b[:4])) < 1e-9:  # a half-turn screw: both signs are short
        return
    r = slerp.sclerp(a, b, t)
    for x, y in ((a, -b), (-a, b), (-a, -b)):
        ang, dist = rt_dist(slerp.sclerp(x, y, t), r)
        assert ang < 1e-14 and dist < 1e-12
    rel = slerp.dq_multiply(slerp.dq_inverse(a), slerp.sclerp(a, b, 1.0))
    assert rel[3] >= 0


NEAR = [0.0, 1e-12, 1e-9, 1e-6, 1e-3, 1.0, 2.5, np.pi - 1e-6, np.pi - 1e-9]


@pytest.mark.parametrize("theta", NEAR)
def test_sclerp_accuracy_mpmath(theta: float) -> None:
    """Near-identity and half-turn screws against the 50-digit Chasles reference: the rotation
    to a few ulps, the translation to ~1e-15 of the motion's size."""
    rng = np.random.default_rng(int(theta * 1e6) % 2**31)
    worst_r = worst_t = 0.0
    for _ in range(6):
        q0 = slerp.random(rng=rng)
        ax = rng.normal(size=3)
        rel = slerp.from_axis_angle(ax, theta)
        q1 = slerp.multiply(q0, rel)
        t0 = rng.normal(size=3)
        t1 = t0 + rng.normal(size=3)
        s0, s1 = slerp.dq_from_rt(q0, t0), slerp.dq_from_rt(q1, t1)
        size = np.linalg.norm(t0) + np.linalg.norm(t1)
        for u in (0.125, 0.5, 0.9, -0.5, 1.7):
            e_r, e_t = err_to_ref(slerp.sclerp(s0, s1, u), exact_sclerp(s0, s1, u))
            worst_r, worst_t = (
                max(worst_r, e_r / (1 + abs(u))),
                max(worst_t, e_t / size / (1 + abs(u))),
            )
    assert worst_r < 2e-15, worst_r
    assert worst_t < 4e-15, worst_t


def test_rigid_transform_power_mpmath() -> None:
    """``RigidTransform ** u`` is the screw scaled by u: ScLERP from the identity (50 digits)."""
    from slerp.scipy import RigidTransform, Rotation

    rng = np.random.default_rng(10)
    tf = RigidTransform.from_components(
        rng.normal(scale=3, size=(6, 3)), Rotation.from_quat(rng.normal(size=(6, 4)))
    )
    ident = slerp.dq_from_rt([0, 0, 0, 1.0], [0, 0, 0])
    for u in (0.4, -1.5, 2.5):
        got = (tf**u).as_dual_quat()
        for g, d in zip(got, tf.as_dual_quat()):
            e_r, e_t = err_to_ref(g, exact_sclerp(ident, d, u))
            assert e_r < 1e-15 and e_t < 1e-14, (u, e_r, e_t)


def test_sclerp_exact_half_turn() -> None:
    """A half-turn screw about z through (1, 0, 0), sliding 2: midway a quarter turn about the
    same line, slid 1 (either direction of the half turn is short: r0·r1 = 0)."""
    a = slerp.dq_from_rt([0, 0, 0, 1.0], [0, 0, 0])
    b = slerp.dq_from_rt([0, 0, 1.0, 0], [2.0, 0, 2.0])
    q, t = slerp.dq_as_rt(slerp.sclerp(a, b, 0.5))
    assert slerp.angle_between(q, slerp.from_axis_angle([0, 0, 1], np.pi / 2)) < 1e-15
    np.testing.assert_allclose(t, [1.0, -1.0, 1.0], atol=1e-15)
    # the point on the axis does not move except by the slide
    c = slerp.dq_transform(slerp.sclerp(a, b, [0.25, 0.5, 0.75]), [1.0, 0, 0])
    np.testing.assert_allclose(c, [[1, 0, 0.5], [1, 0, 1], [1, 0, 1.5]], atol=1e-15)


def test_sclerp_oriented_full_turn_refused() -> None:
    a = slerp.dq_from_rt([0, 0, 0, 1.0], [0, 0, 0])
    b = slerp.dq_from_rt([0, 0, 0, -1.0], [1.0, 0, 0])
    with pytest.raises(DegenerateError, match="full turn"):
        slerp.sclerp(a, b, 0.5, path="oriented")
    q, t = slerp.dq_as_rt(slerp.sclerp(a, b, 0.5))
    np.testing.assert_allclose(t, [0.5, 0, 0], atol=1e-15)


# --- DLB ------------------------------------------------------------------------------------


def test_dlb_unit_ends_and_midpoint() -> None:
    rng = np.random.default_rng(6)
    a, b = motions(rng, 200), motions(rng, 200)
    t = rng.uniform(0, 1, size=200)
    d = slerp.dlb(a, b, t)
    r, du = d[:, :4], d[:, 4:]
    np.testing.assert_allclose(np.linalg.norm(r, axis=1), 1, atol=1e-15)
    assert np.abs(np.sum(r * du, axis=1)).max() < 1e-14
    np.testing.assert_array_equal(slerp.dlb(a, b, 0.0), a)
    np.testing.assert_array_equal(slerp.dlb(a, b, 1.0), slerp.sclerp(a, b, 1.0))
    ang, dist = rt_dist(slerp.dlb(a, b, 0.5), slerp.sclerp(a, b, 0.5))
    assert ang.max() < 1e-14 and dist.max() < 1e-13
    # the rotation part is nlerp of the rotations
    assert np.all(slerp.angle_between(r, slerp.nlerp(a[:, :4], b[:, :4], t)) < 1e-14)


@pytest.mark.parametrize("deg, rot_bound, tr_bound", [(45.0, 0.113, 0.01), (90.0, 0.92, 0.04)])
def test_dlb_distance_from_sclerp(deg: float, rot_bound: float, tr_bound: float) -> None:
    """How far DLB is from ScLERP elsewhere, for screws up to ``deg``: the rotation differs by
    nlerp's angle gap, ``max_t |2 atan2(t sin Ω, 1 − t + t cos Ω) − 2tΩ|`` with Ω half the
    angle (0.112° at 45°, 0.919° at 90°), the translation by at most a few percent of the
    chord of the origin's path (measured on 300 random screws per row)."""
    rng = np.random.default_rng(7)
    t = np.linspace(0, 1, 101)
    om = np.radians(deg) / 2
    gap = np.degrees(
        np.abs(2 * np.arctan2(t * np.sin(om), 1 - t + t * np.cos(om)) - 2 * t * om).max()
    )
    assert gap <= rot_bound
    worst_r = worst_t = 0.0
    for _ in range(300):
        th = rng.uniform(0, np.radians(deg))
        q0 = slerp.random(rng=rng)
        q1 = slerp.multiply(q0, slerp.from_axis_angle(rng.normal(size=3), th))
        t0 = rng.normal(size=3)
        t1 = t0 + rng.normal(size=3)
        s0, s1 = slerp.dq_from_rt(q0, t0), slerp.dq_from_rt(q1, t1)
        ang, dist = rt_dist(slerp.dlb(s0, s1, t), slerp.sclerp(s0, s1, t))
        worst_r = max(worst_r, np.degrees(ang.max()))
        worst_t = max(worst_t, dist.max() / np.linalg.norm(t1 - t0))
    assert worst_r <= gap + 1e-9
    assert worst_t <= tr_bound, worst_t


def test_dlb_blend() -> None:
    rng = np.random.default_rng(8)
    s = motions(rng, 12).reshape(3, 4, 8)
    w = rng.uniform(0.1, 1, size=(3, 4))
    b = slerp.dlb_blend(s, w)
    assert b.shape == (3, 8)
    np.testing.assert_allclose(np.linalg.norm(b[:, :4], axis=1), 1, atol=1e-15)
    # signs of the inputs do not matter; scaling the weights does not matter
    flip = s * np.array([1, -1, 1, -1])[None, :, None]
    np.testing.assert_allclose(rt_dist(slerp.dlb_blend(flip, w), b)[1], 0, atol=1e-13)
    np.testing.assert_allclose(rt_dist(slerp.dlb_blend(s, 7 * w), b)[1], 0, atol=1e-13)
    # the blend of a pair at (1 - t, t) is dlb
    np.testing.assert_allclose(
        rt_dist(slerp.dlb_blend(s[0, :2], [0.7, 0.3]), slerp.dlb(s[0, 0], s[0, 1], 0.3))[1],
        0,
        atol=1e-13,
    )
    # axis: blend along the first axis instead
    assert slerp.dlb_blend(s, axis=0).shape == (4, 8)
    # weights that sum to zero are refused, naming the blend
    w0 = np.ones((3, 4))
    w0[1] = [1.0, -1.0, 0.5, -0.5]
    with pytest.raises(DegenerateError, match=r"weights\[1, 0\].*sum to zero"):
        slerp.dlb_blend(s, w0)
    with pytest.raises(InvalidArgumentError, match="do not broadcast"):
        slerp.dlb_blend(s, np.ones(3))


# --- RigidTrack -----------------------------------------------------------------------------


def _keys() -> tuple[np.ndarray, np.ndarray]:
    times = np.array([0.0, 1.0, 1.5, 3.0, 3.2])
    q = slerp.from_axis_angle(
        [[0, 0, 1], [0, 0, 1], [1, 1, 0], [0, 1, 0.2], [0, 1, 0.2]], [0, 0.8, 1.9, 2.5, 2.6]
    )
    t = np.array([[0, 0, 0], [1, 0, 0.5], [1.5, 1, 0], [0, 2, 1], [0.2, 2, 1.1]])
    k = slerp.dq_from_rt(q, t)
    k[3] *= -1  # a key given with the other sign
    return times, k


def _twist_rate(tr: slerp.RigidTrack, t: float, h: float = 1e-6) -> np.ndarray:
    a, b = tr(np.array([t - h, t + h]))
    return slerp.dq_as_exp_coords(slerp.dq_multiply(slerp.dq_inverse(a), b)) / (2 * h)


@pytest.mark.parametrize("method", slerp.rigid.RIGID_METHODS)
def test_rigid_track_keys_and_continuity(method: str) -> None:
    times, k = _keys()
    tr = slerp.RigidTrack(times, k, method)  # type: ignore[arg-type]
    got = tr(times)
    np.testing.assert_array_equal(got, tr.motions)
    assert np.all(rt_dist(got, k)[0] < 1e-15) and np.all(rt_dist(got, k)[1] < 1e-15)
    jumps = []
    for tk in times[1:-1]:
        left, right = _twist_rate(tr, tk - 1e-5), _twist_rate(tr, tk + 1e-5)
        jumps.append(np.abs(left - right).max())
    if method == "bezier":
        assert max(jumps) < 1e-3  # C1: the screw velocity is continuous at keys
    else:
        assert min(jumps) > 0.05  # sclerp: it jumps
        # between keys each segment is the ScLERP of its keys
        np.testing.assert_allclose(
            rt_dist(tr(1.25), slerp.sclerp(k[1], k[2], 0.5))[1], 0, atol=1e-14
        )


def test_rigid_track_extrapolation_and_errors() -> None:
    times, k = _keys()
    with pytest.raises(TimesError, match=r"t\[1\] is 4"):
        slerp.RigidTrack(times, k)(np.array([1.0, 4.0]))
    clamp = slerp.RigidTrack(times, k, "bezier", extrapolate="clamp")
    np.testing.assert_array_equal(clamp([-1.0, 9.0]), clamp.motions[[0, -1]])
    ext = slerp.RigidTrack(times, k, extrapolate="extend")
    np.testing.assert_allclose(rt_dist(ext(-0.5), slerp.sclerp(k[0], k[1], -0.5))[1], 0, atol=1e-14)
    with pytest.raises(TimesError, match="strictly increasing"):
        slerp.RigidTrack([0.0, 1.0, 1.0, 2.0, 3.0], k)
    with pytest.raises(InvalidArgumentError, match="shape"):
        slerp.RigidTrack(times[:3], k)
    with pytest.raises(InvalidArgumentError, match="extrapolate must be one of"):
        slerp.RigidTrack(times, k, extrapolate="cycle")  # type: ignore[arg-type]
    with pytest.raises(InvalidArgumentError, match="method must be one of"):
        slerp.RigidTrack(times, k, "squad")  # type: ignore[arg-type]
    bad = k.copy()
    bad[2, :4] *= 2
    with pytest.raises(NotUnitError, match=r"motions\[2\]"):
        slerp.RigidTrack(times, bad)
    assert "5 keys" in repr(ext)
