"""Keyframe tracks: every method, continuity of the exact derivatives, oracles, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import slerp
from conftest import rot_angle

METHODS = ["step", "nlerp", "slerp", "squad", "bezier", "lin_euler", "lin_mat"]
SMOOTH = [("squad", None), ("bezier", "third"), ("bezier", "literal")]


def walk(k, step=0.5, seed=0):
    """Keys of a random walk: rotation steps of about `step` rad."""
    rng = np.random.default_rng(seed)
    steps = slerp.from_rotvec(rng.normal(size=(k - 1, 3)) * step / np.sqrt(3))
    keys = [slerp.from_rotvec(rng.normal(size=3))]
    for s in steps:
        keys.append(slerp.multiply(keys[-1], s))
    return np.array(keys)


def nonuniform(k, seed=1):
    rng = np.random.default_rng(seed)
    return np.concatenate([[0.0], np.cumsum(rng.uniform(0.2, 3.0, k - 1))])


def make(method, times, keys, placement=None, **kw):
    extra = {"seq": "ZYX"} if method == "lin_euler" else {}
    return slerp.Track(times, keys, method, placement=placement, **extra, **kw)


def omega_fd(tr, t, h=1e-6):
    qp, qm = tr(t + h), tr(t - h)
    return 2 * slerp.log(slerp.multiply(qp, slerp.conjugate(qm)))[..., :3] / (2 * h)


# --- keys ---------------------------------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("uniform", [True, False])
def test_every_method_hits_every_key_exactly(method, uniform):
    keys = walk(7)
    times = np.arange(7.0) if uniform else nonuniform(7)
    tr = make(method, times, keys)
    got = tr(times)
    assert np.array_equal(got, tr.rotations)
    # the stored keys are the given ones up to sign
    assert np.all(np.isin(np.sign(np.einsum("ij,ij->i", got, keys)), [1.0]))
    assert np.allclose(np.abs(np.einsum("ij,ij->i", got, keys)), 1, atol=1e-15)


@pytest.mark.parametrize("method", METHODS)
def test_sign_flipped_keys_give_the_same_curve(method):
    keys = walk(6, seed=3)
    signs = np.array([1, -1, -1, 1, -1, 1.0])
    t = np.linspace(0, 5, 97)
    a = make(method, np.arange(6.0), keys)(t)
    b = make(method, np.arange(6.0), keys * signs[:, None])(t)
    c = make(method, np.arange(6.0), -keys)(t)
    assert np.array_equal(a, b) and np.array_equal(a, c)


# --- slerp: C0 ----------------------------------------------------------------------------


def test_slerp_angular_velocity_constant_in_segment_and_jumps_at_keys():
    keys = walk(5, step=0.8)
    times = nonuniform(5)
    tr = slerp.Track(times, keys, "slerp")
    for i in range(4):
        ts = np.linspace(times[i], times[i + 1], 9)[:-1]
        w = tr.angular_velocity(ts)
        assert np.allclose(w, w[0], atol=1e-12)
        speed = np.linalg.norm(w[0])
        assert abs(speed - rot_angle(keys[i], keys[i + 1]) / (times[i + 1] - times[i])) < 1e-12
        assert np.allclose(tr.angular_acceleration(ts), 0, atol=1e-12)
    for i in range(1, 4):
        left = tr.angular_velocity(np.nextafter(times[i], -np.inf))
        right = tr.angular_velocity(times[i])
        assert np.linalg.norm(left - right) > 1e-3  # C0 only: a jump


# --- squad and bezier: C1 -------------------------------------------------------------------


@pytest.mark.parametrize("method,placement", SMOOTH)
@pytest.mark.parametrize("uniform", [True, False])
def test_smooth_methods_c1_at_interior_keys(method, placement, uniform):
    keys = walk(8, step=0.7, seed=5)
    times = np.arange(8.0) if uniform else nonuniform(8, seed=6)
    tr = make(method, times, keys, placement)
    for i in range(1, 7):
        left = tr.angular_velocity(np.nextafter(times[i], -np.inf))
        right = tr.angular_velocity(times[i])
        assert np.linalg.norm(left - right) <= 1e-9 * np.linalg.norm(right)


@pytest.mark.parametrize("method,placement", SMOOTH)
def test_smooth_methods_c1_at_cyclic_seam(method, placement):
    keys = walk(6, step=0.7, seed=7)
    keys = np.vstack([keys, -keys[:1]])  # closed loop (same rotation, other sign)
    times = nonuniform(7, seed=8)
    tr = make(method, times, keys, placement, extrapolate="cycle")
    period = times[-1] - times[0]
    left = tr.angular_velocity(np.nextafter(times[-1], -np.inf))
    right = tr.angular_velocity(times[0])
    assert np.linalg.norm(left - right) <= 1e-9 * np.linalg.norm(right)
    # the loop repeats
    t = np.linspace(times[0], times[-1], 50)
    assert np.allclose(tr(t + period), tr(t), atol=1e-12)
    assert np.allclose(tr(t - 2 * period), tr(t), atol=1e-12)


def test_open_track_is_not_c1_at_a_would_be_seam():
    # control: without cycle, the end tangents point at the neighbours and do not match
    keys = walk(6, step=0.7, seed=7)
    keys = np.vstack([keys, keys[:1]])
    times = nonuniform(7, seed=8)
    tr = slerp.Track(times, keys, "squad")
    a = tr.angular_velocity(times[-1])
    b = tr.angular_velocity(times[0])
    assert np.linalg.norm(a - b) > 1e-3 * np.linalg.norm(b)


def test_great_circle_even_keys_all_agree_at_constant_speed():
    ang = np.radians(np.arange(0, 300, 37.0))
    keys = slerp.from_axis_angle([1, 2, -1], ang)
    times = np.arange(len(keys)) * 0.5
    t = np.linspace(times[0], times[-1], 301)
    ref = slerp.Track(times, keys, "slerp")(t)
    for method in ("squad", "bezier"):
        tr = slerp.Track(times, keys, method)
        assert np.max(rot_angle(tr(t), ref)) < 1e-12
        speed = np.linalg.norm(tr.angular_velocity(t), axis=-1)
        assert np.allclose(speed, np.radians(37.0) / 0.5, rtol=1e-12)


def test_literal_bezier_speed_uneven():
    # taken literally a_n lands on q_{n+1} and b_{n+1} on q_n: the control polygon of a segment
    # is q_n, q_{n+1}, q_n, q_{n+1}, whose speed is 3·(1 − 2u)² times the mean: three times the
    # mean at the keys, zero half-way (the "about 3:1" is the max-to-mean ratio)
    keys = slerp.from_axis_angle([0, 0, 1], np.radians(np.arange(0, 200, 40.0)))
    tr = slerp.Track(np.arange(5.0), keys, "bezier", placement="literal")
    u = np.linspace(0, 1, 201)
    speed = np.linalg.norm(tr.angular_velocity(1 + u), axis=-1)
    mean = np.radians(40.0)
    assert np.allclose(speed, 3 * (1 - 2 * u) ** 2 * mean, atol=1e-12)
    a, _ = slerp.bezier_controls(keys, placement="literal")
    assert np.max(rot_angle(a[:-1], keys[1:])) < 1e-14
    default = slerp.Track(np.arange(5.0), keys, "bezier")
    assert default.placement == "third"
    s2 = np.linalg.norm(default.angular_velocity(np.linspace(0, 4, 201)), axis=-1)
    assert s2.max() / s2.min() < 1 + 1e-12


# --- derivatives ----------------------------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_angular_velocity_matches_finite_difference(method):
    keys = walk(6, step=0.6, seed=9)
    times = nonuniform(6, seed=10)
    tr = make(method, times, keys)
    ts = np.concatenate([(times[:-1] + times[1:]) / 2, times[:-1] + 0.1])
    w = tr.angular_velocity(ts)
    if method == "step":
        assert np.array_equal(w, np.zeros_like(w))
        return
    assert np.allclose(w, omega_fd(tr, ts), rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("method", ["nlerp", "squad", "bezier", "lin_euler", "lin_mat"])
def test_angular_acceleration_matches_finite_difference(method):
    keys = walk(6, step=0.6, seed=11)
    times = nonuniform(6, seed=12)
    tr = make(method, times, keys)
    ts = (times[:-1] + times[1:]) / 2 + 0.05
    h = 1e-5
    fd = (tr.angular_velocity(ts + h) - tr.angular_velocity(ts - h)) / (2 * h)
    assert np.allclose(tr.angular_acceleration(ts), fd, rtol=1e-5, atol=1e-6)


def test_squad_acceleration_is_not_identically_zero():
    tr = slerp.Track(np.arange(6.0), walk(6, seed=13), "squad")
    assert np.abs(tr.angular_acceleration(np.linspace(0.1, 4.9, 20))).max() > 1e-3


# --- oracles --------------------------------------------------------------------------------


def test_oracle_scipy_slerp_nonuniform():
    from scipy.spatial.transform import Rotation, Slerp

    keys = walk(9, step=0.9, seed=14)
    times = nonuniform(9, seed=15)
    t = np.linspace(times[0], times[-1], 500)
    ref = Slerp(times, Rotation.from_quat(keys))(t).as_quat()
    assert np.max(rot_angle(slerp.Track(times, keys, "slerp")(t), ref)) < 1e-12


def test_oracle_numpy_quaternion_squad_uniform():
    import quaternion as npq

    keys = walk(12, step=0.4, seed=16)
    times = np.arange(12.0)
    t = np.linspace(0, 11, 1001)
    ref = slerp.from_wxyz(
        npq.as_float_array(npq.squad(npq.from_float_array(slerp.as_wxyz(keys)), times, t))
    )
    assert np.max(rot_angle(slerp.Track(times, keys, "squad")(t), ref)) < 1e-13


def test_numpy_quaternion_flips_inner_arcs_we_do_not():
    # with large steps the controls s_i, s_{i+1} can be on opposite hemispheres; numpy-quaternion
    # then flips the inner arc (short path), Shoemake's construction (ours) does not
    rng = np.random.default_rng(0)
    keys = slerp.unflip(slerp.normalize(rng.normal(size=(6, 4)) * [1, 1, 1, 3]))
    s, s_in = slerp.squad_controls(keys)
    assert np.array_equal(s, s_in)
    assert np.einsum("ij,ij->i", s[:-1], s[1:]).min() < 0
    tr = slerp.Track(np.arange(6.0), keys, "squad")
    left = tr.angular_velocity(np.nextafter(np.arange(1.0, 5.0), -np.inf))
    right = tr.angular_velocity(np.arange(1.0, 5.0))
    assert np.allclose(left, right, rtol=1e-9, atol=1e-12)


# --- extrapolation --------------------------------------------------------------------------


def test_extrapolate_error_names_range():
    tr = slerp.Track([0.0, 1.0, 2.0], walk(3))
    with pytest.raises(
        slerp.TimesError, match=r"^t\[1, 0\] is 2.5, outside the track's time range \[0, 2\]"
    ):
        tr([[0.5, 1.0], [2.5, 0.0]])


def test_extrapolate_clamp():
    keys = walk(3)
    tr = slerp.Track([0.0, 1.0, 2.0], keys, "squad", extrapolate="clamp")
    assert np.array_equal(tr([-5.0, 7.0]), tr.rotations[[0, -1]])
    assert np.array_equal(tr.angular_velocity([-5.0, 7.0]), np.zeros((2, 3)))


@pytest.mark.parametrize("method", ["slerp", "squad", "bezier", "nlerp"])
def test_extrapolate_extend_continues_the_end_segments(method):
    keys = walk(4, step=0.5, seed=17)
    times = np.array([0.0, 1.0, 2.5, 3.0])
    tr = make(method, times, keys, extrapolate="extend")
    # continuous and differentiable through both ends
    for te in (times[0], times[-1]):
        a = tr(np.array([te - 1e-9, te, te + 1e-9]))
        assert rot_angle(a[0], a[1]) < 1e-8 and rot_angle(a[2], a[1]) < 1e-8
    w_in = tr.angular_velocity(times[0])
    w_out = tr.angular_velocity(times[0] - 1e-7)
    assert np.allclose(w_in, w_out, rtol=1e-5, atol=1e-6)
    if method == "slerp":
        ref = slerp.slerp(tr.rotations[0], tr.rotations[1], -0.5)
        assert rot_angle(tr(-0.5), ref) < 1e-14
        ref = slerp.slerp(tr.rotations[2], tr.rotations[3], 3.0)
        assert rot_angle(tr(4.0), ref) < 1e-14


def test_cycle_needs_a_closed_track():
    with pytest.raises(
        slerp.DegenerateError, match=r"rotations\[3\] must be the same rotation as rotations\[0\]"
    ):
        slerp.Track(np.arange(4.0), walk(4), extrapolate="cycle")


# --- frames by angle and V(q_i) ---------------------------------------------------------------


def test_allocate_frames_90_30_60():
    keys = slerp.from_axis_angle([0, 0, 1], np.radians([0, 90, 120, 180]))
    assert slerp.allocate_frames(keys, 60).tolist() == [30, 10, 20]
    assert slerp.allocate_frames(keys * np.array([[1], [-1], [1], [-1]]), 60).tolist() == [
        30,
        10,
        20,
    ]


@settings(deadline=None, max_examples=200)
@given(st.integers(2, 12), st.integers(0, 1000), st.integers(0, 2**32 - 1))
def test_allocate_frames_sums_exactly(k, total, seed):
    keys = walk(k, step=0.5, seed=seed)
    if seed % 3 == 0:
        keys[1] = keys[0]  # a zero-angle interval
    c = slerp.allocate_frames(keys, total)
    assert c.sum() == total and c.shape == (k - 1,) and (c >= 0).all()
    ang = slerp.angle_between(keys[:-1], keys[1:])
    if ang.sum() > 0:
        ideal = total * ang / ang.sum()
        assert np.all(np.abs(c - ideal) < 1 + 1e-9)
        assert np.all(c[ang == 0] == 0)


def test_allocate_frames_zero_angles_and_ties():
    q = np.array([[0, 0, 0, 1.0]] * 4)
    assert slerp.allocate_frames(q, 10).tolist() == [4, 3, 3]
    keys = slerp.from_axis_angle([1, 0, 0], np.radians([0, 10, 20, 30]))
    assert slerp.allocate_frames(keys, 4).tolist() == [2, 1, 1]


def test_sample_by_time_and_angle():
    keys = slerp.from_axis_angle([0, 1, 0], np.radians([0, 90, 120]))
    tr = slerp.Track([0.0, 1.0, 2.0], keys)
    t, q = tr.sample(7, by="time")
    assert np.allclose(t, np.linspace(0, 2, 7)) and q.shape == (7, 4)
    t, q = tr.sample(5, by="angle")
    steps = slerp.angle_between(q[:-1], q[1:])
    assert np.allclose(steps, np.radians(30), atol=1e-12)


def test_local_speed_constant_for_slerp_and_ends():
    q = slerp.slerp([0, 0, 0, 1.0], slerp.from_axis_angle([1, 1, 0], 2.0), np.linspace(0, 1, 21))
    v = slerp.local_speed(q * np.where(np.arange(21) % 3 == 0, -1.0, 1.0)[:, None])
    assert np.allclose(v, v[0], rtol=1e-12)
    assert abs(v[0] - 2 * np.sin(0.1 / 4)) < 1e-12  # the chord of a 0.1 rad rotation step
    # nlerp samples: faster in the middle
    n = slerp.nlerp([0, 0, 0, 1.0], slerp.from_axis_angle([1, 1, 0], 2.0), np.linspace(0, 1, 21))
    vn = slerp.local_speed(n)
    assert vn[10] > vn[1] * 1.1
    assert slerp.local_speed(np.stack([q, q]), axis=1).shape == (2, 21)


# --- bad input ------------------------------------------------------------------------------


def test_times_not_strictly_increasing():
    with pytest.raises(
        slerp.TimesError,
        match=r"^times\[2\] is 1 after 1 at index 1: key times must be strictly increasing",
    ):
        slerp.Track([0.0, 1.0, 1.0], walk(3))
    with pytest.raises(slerp.TimesError, match=r"^times\[1\] "):
        slerp.Track([0.0, -1.0, 2.0], walk(3))


def test_nan_in_times_and_keys():
    with pytest.raises(slerp.NonFiniteError, match=r"^times\[1\] contains NaN"):
        slerp.Track([0.0, np.nan, 2.0], walk(3))
    k = walk(3)
    k[2, 1] = np.inf
    with pytest.raises(slerp.NonFiniteError, match=r"^rotations\[2\] contains NaN or infinity"):
        slerp.Track([0.0, 1.0, 2.0], k)
    with pytest.raises(slerp.NonFiniteError, match=r"^t\[1\] contains NaN"):
        slerp.Track([0.0, 1.0, 2.0], walk(3))([0.5, np.nan])


def test_too_few_keys_and_counts():
    with pytest.raises(slerp.TimesError, match=r"has 1 key\(s\); a track needs at least two"):
        slerp.Track([0.0], walk(1))
    with pytest.raises(slerp.InvalidArgumentError, match="rotations has 3 keys but times has 2"):
        slerp.Track([0.0, 1.0], walk(3))


def test_non_unit_keys():
    k = walk(3)
    k[1] *= 1.01
    with pytest.raises(slerp.NotUnitError, match=r"^rotations\[1\] is not a unit quaternion"):
        slerp.Track([0.0, 1.0, 2.0], k)


def test_unknown_options():
    with pytest.raises(
        slerp.InvalidArgumentError,
        match=r"method must be one of \['step', 'nlerp', 'slerp', 'squad', 'bezier', "
        r"'lin_euler', 'lin_mat', 'cubicspline', 'rotation_spline'\], got 'cubic'",
    ):
        slerp.Track([0.0, 1.0], walk(2), "cubic")
    with pytest.raises(slerp.InvalidArgumentError, match="extrapolate must be one of"):
        slerp.Track([0.0, 1.0], walk(2), extrapolate="wrap")
    with pytest.raises(
        slerp.InvalidArgumentError, match="placement is only used by method 'bezier'"
    ):
        slerp.Track([0.0, 1.0], walk(2), "squad", placement="third")
    with pytest.raises(slerp.InvalidArgumentError, match="seq is needed by method 'lin_euler'"):
        slerp.Track([0.0, 1.0], walk(2), "lin_euler")
    with pytest.raises(TypeError, match="unexpected keyword"):
        slerp.Track([0.0, 1.0], walk(2), extrapolation="clamp")  # type: ignore[call-arg]


def test_lin_mat_track_rejects_180_degree_neighbours():
    keys = np.array([[0, 0, 0, 1.0], [0, 0, 1.0, 0]])
    with pytest.raises(
        slerp.DegenerateError, match=r"rotations\[1\] is 180 degrees from rotations\[0\]"
    ):
        slerp.Track([0.0, 1.0], keys, "lin_mat")


# --- the array contract ------------------------------------------------------------------------


def test_query_shapes_orders_and_dtype():
    keys = walk(5)
    tr = slerp.Track(np.arange(5.0), keys, "bezier")
    t = np.random.default_rng(0).uniform(0, 4, (3, 7))
    assert tr(t).shape == (3, 7, 4)
    assert tr(2.5).shape == (4,)
    flat = t.ravel()
    order = np.argsort(flat)
    assert np.array_equal(tr(flat[order]), tr(flat)[order])  # cursor and search agree
    tr32 = slerp.Track(np.arange(5.0), keys.astype(np.float32), "squad")
    assert tr32(t).dtype == np.float32 and tr32.angular_velocity(t).dtype == np.float32


def test_read_only_properties():
    tr = slerp.Track([0.0, 1.0], walk(2), "squad")
    with pytest.raises(ValueError):
        tr.times[0] = 5
    with pytest.raises(ValueError):
        tr.rotations[0, 0] = 5
    with pytest.raises(AttributeError):
        tr.method = "slerp"  # type: ignore[misc]
    assert "squad" in repr(tr)


def test_from_euler_and_from_matrix():
    ang = np.array([[0, 0, 0], [90, 10, 0], [180, 20, 5.0]])
    tr = slerp.Track.from_euler([0, 1, 2], "ZYX", ang, degrees=True, method="lin_euler")
    assert np.allclose(
        tr(0.5),
        slerp.from_euler("ZYX", (ang[0] + ang[1]) / 2, degrees=True) * np.sign(tr(0.5)[3]),
        atol=1e-15,
    )
    m = slerp.as_matrix(slerp.from_euler("ZYX", ang, degrees=True))
    t2 = slerp.Track.from_matrix([0, 1, 2], m, "squad")
    assert np.max(rot_angle(t2([0, 1, 2]), slerp.from_euler("ZYX", ang, degrees=True))) < 1e-14


@pytest.mark.parametrize("method", [*METHODS, "rotation_spline"])
@pytest.mark.parametrize("extrapolate", ["clamp", "extend"])
@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_unsorted_queries_are_bit_identical_to_sorted(
    method: str, extrapolate: str, seed: int
) -> None:
    """Unsorted query times (located through the core's bucket grid once the cursor misses)
    give the bits of the same times sorted, and of each time alone: uneven key spacing (a
    dense cluster), the keys exactly, their neighbours, times outside the range."""
    rng = np.random.default_rng(seed)
    k = int(rng.integers(2, 200))
    gaps = rng.uniform(0.5, 1.5, k - 1)
    # clusters of keys (not so dense for the C2 spline, whose system needs some regularity)
    gaps[rng.random(k - 1) < 0.3] = 0.05 if method == "rotation_spline" else 1e-5
    times = np.concatenate([[0.0], np.cumsum(gaps)])
    steps = slerp.from_rotvec(rng.normal(scale=0.3, size=(k, 3)))
    keys = np.empty((k, 4))
    keys[0] = steps[0]
    for i in range(1, k):
        keys[i] = slerp.multiply(keys[i - 1], steps[i])
    kw = {"seq": "XYZ"} if method == "lin_euler" else {}
    tr = slerp.Track(times, keys, method, extrapolate=extrapolate, **kw)
    q = np.concatenate(
        [
            times,
            np.nextafter(times, np.inf),
            np.nextafter(times, -np.inf),
            rng.uniform(times[0] - 1.0, times[-1] + 1.0, 2000),
        ]
    )
    q.sort()
    perm = rng.permutation(len(q))
    sorted_ = tr(q)
    unsorted = tr(q[perm])
    assert unsorted.tobytes() == sorted_[perm].tobytes()
    for i in perm[:20]:
        assert tr(q[i]).tobytes() == sorted_[i].tobytes()
