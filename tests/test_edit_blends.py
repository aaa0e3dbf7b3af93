"""slerp.edit join, close_loop, phase_crossfade, additive layers and clip-level angular rates
(issue 25): continuity at seams, untouched frames, reported changes against the tests' own
measure; additive round trips and three.js's algorithm; body rates against scipy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, RotationSpline

import slerp
from edit_clips import bvh_clip, chain_clip, fk_positions


def _err(a, b):
    return float(np.max(np.linalg.norm(a - b, axis=-1))) if np.size(a) else 0.0


def _max_step(clip, t):
    p = fk_positions(clip, t)
    return float(np.max(np.linalg.norm(np.diff(p, axis=0), axis=-1)))


def test_join_without_crossfade_keeps_every_frame_on_one_grid():
    clip = bvh_clip()
    grid = clip.channel("Hips", "rotation").times
    for k in (2, 4):
        j = clip
        for _ in range(k - 1):
            j = j.join(clip)
        t = j.channel("Hips", "rotation").times
        assert t.shape[0] == k * grid.shape[0]
        step = np.diff(t)
        assert np.ptp(step) <= 1e-9
        n = grid.shape[0]
        np.testing.assert_array_equal(
            j.channel("Hips", "translation").values[-n:], clip.channel("Hips", "translation").values
        )
    assert j.edits[-1].exact and j.edits[-1].max_change == 0.0
    assert abs(j.duration - (4 * grid.shape[0] - 1) * np.median(np.diff(grid))) <= 1e-6


def test_join_with_crossfade_is_continuous_and_leaves_the_rest():
    clip = bvh_clip().trim(0.0, 3.0)
    ip, _ = clip.split_root_motion()
    other = ip.trim(1.0, 3.0)
    j = ip.join(other, 0.5)
    rep = j.edits[-1]
    s0, e0 = rep.details["blend"]
    assert (s0, e0) == (ip.end - 0.5, ip.end)
    t = j.channel("Hips", "rotation").times
    # untouched: a before the blend, b after it
    tb = t[t < s0]
    assert _err(fk_positions(j, tb), fk_positions(ip, tb)) == 0.0
    ta = t[t > e0]
    assert _err(fk_positions(j, ta), fk_positions(other, ta - rep.details["b_offset"])) <= 1e-9
    # continuity: no frame-to-frame step larger than 3× the inputs' largest (10 cm at 120 fps
    # would be a jump; the originals step at most ~1 cm)
    limit = 3 * max(
        _max_step(ip, ip.channel("Hips", "rotation").times),
        _max_step(other, other.channel("Hips", "rotation").times),
    )
    assert _max_step(j, t) <= limit
    # the reported change inside the blend is the tests' own measure
    inside = t[(t >= s0) & (t <= e0)]
    assert rep.details["blend_change"] == pytest.approx(
        _err(fk_positions(j, inside), fk_positions(ip, inside)), rel=1e-9
    )


def test_close_loop_plays_cyclically_without_a_jump():
    clip = bvh_clip().trim(0.0, 2.0)
    ip, _ = clip.split_root_motion()
    loop = ip.close_loop(0.4)
    rep = loop.edits[-1]
    assert rep.exact and rep.max_change == 0.0
    assert rep.details["seam_after"] <= 1e-12 < rep.details["seam_before"]
    t = loop.channel("Hips", "rotation").times
    before = t[t < loop.end - 0.4]
    assert _err(fk_positions(loop, before), fk_positions(ip, before)) == 0.0
    # cycled: just past the end plays the start
    q = loop.sample(np.array([loop.end + 1 / 240]), extrapolate="cycle").rotations
    r = loop.sample(np.array([loop.start + 1 / 240])).rotations
    np.testing.assert_allclose(q, r, atol=1e-12)
    p = fk_positions(loop, np.array([loop.start, loop.end]))
    assert _err(p[:1], p[1:]) <= 1e-12
    inside = np.unique(np.concatenate([[loop.end - 0.4], t[t > loop.end - 0.4]]))
    assert rep.details["blend_change"] == pytest.approx(
        _err(fk_positions(loop, inside), fk_positions(ip, inside)), rel=1e-9
    )


def test_phase_crossfade_keeps_cycles_in_step():
    clip = bvh_clip().trim(0.0, 2.0)
    ip, _ = clip.split_root_motion()
    a = ip.close_loop(0.5)
    b = a.retime(0.75)  # the same cycle, slower: in step, the blend is the cycle itself
    x = a.phase_crossfade(b, 2, fps=60)
    assert x.duration == pytest.approx(a.duration + b.duration, rel=1e-12)  # ∫ T dφ over 2 cycles
    p0 = fk_positions(x, np.array([x.start]))
    assert _err(p0, fk_positions(a, np.array([a.start]))) <= 1e-12
    assert x.edits[-1].max_change <= 1e-9
    t = x.channel("Hips", "rotation").times
    assert _max_step(x, t) <= 2 * _max_step(a, np.linspace(a.start, a.end, 121)) + 1e-9
    with pytest.raises(slerp.errors.InvalidArgumentError, match="no cycle") as e:
        ip.phase_crossfade(b)
    assert e.value.arg == "a"


def test_blend_refusals_name_the_argument():
    clip = chain_clip(np.random.default_rng(1))
    E = slerp.errors.InvalidArgumentError
    with pytest.raises(E, match="crossfade"):
        clip.join(clip, clip.duration + 0.1)
    with pytest.raises(E, match="crossfade"):
        clip.join(clip, -1.0)
    with pytest.raises(E, match="blend_time"):
        clip.close_loop(clip.duration * 2)
    other = slerp.Clip(slerp.Skeleton(["j0", "x1", "j2", "j3"], [-1, 0, 1, 2]))
    with pytest.raises(E, match="'j1' / 'x1'") as e:
        clip.join(other)
    assert e.value.arg == "b"
    with pytest.raises(E, match="cycles"):
        clip.phase_crossfade(clip, 0)


@pytest.mark.parametrize("reference", [1.1, "rest", "other"])
def test_additive_slerp_convention_gives_the_clip_back_on_its_reference(reference):
    clip = chain_clip(np.random.default_rng(3))
    other = chain_clip(np.random.default_rng(4))
    ref = (other, 0.7) if reference == "other" else reference
    add = clip.make_additive(ref)
    base = {1.1: clip.sample(1.1), "rest": clip.skeleton.rest_pose(), "other": other.sample(0.7)}[
        reference
    ]
    back = slerp.edit.apply_additive(base, add)
    t = np.unique(np.concatenate([c.times for c in clip.channels.values()]))
    assert _err(fk_positions(back, t), fk_positions(clip, t)) <= 1e-12 * 10
    zero = slerp.edit.apply_additive(base, add, 0.0)
    np.testing.assert_allclose(
        zero.sample(t).rotations[:, 1], np.broadcast_to(base.rotations[1], (t.size, 4)), atol=1e-15
    )


def _threejs_additive(clip_keys, ref, base, w):
    """three.js r187's makeClipAdditive + PropertyMixer._slerpAdditive / _lerpAdditive for
    one LINEAR track, transcribed: delta = ref* ⊗ q; result slerp(base, base ⊗ delta, w);
    vectors: base + w (v − ref)."""
    if clip_keys.shape[-1] == 4:
        r = Rotation.from_quat(ref).inv()
        d = (r * Rotation.from_quat(clip_keys)).as_quat(canonical=False)
        out = []
        for di in d:
            b = Rotation.from_quat(base)
            target = (b * Rotation.from_quat(di)).as_quat(canonical=False)
            bq = b.as_quat(canonical=False)
            if np.dot(bq, target) < 0:
                target = -target
            out.append(slerp.slerp(bq, target, w))
        return np.array(out)
    return base + w * (clip_keys - ref)


def test_additive_threejs_convention_follows_threejs_algorithm():
    clip = chain_clip(np.random.default_rng(6))
    sk = clip.skeleton
    base = chain_clip(np.random.default_rng(7)).sample(0.3)
    add = clip.make_additive(0.0, convention="threejs")
    res = slerp.edit.apply_additive(base, add, 0.6)
    ch = clip.channel("j1", "rotation")
    want = _threejs_additive(
        np.asarray(ch[1] if isinstance(ch, tuple) else ch.values),
        clip.sample(0.0).rotations[1],
        base.rotations[1],
        0.6,
    )
    got = res.sample(np.asarray(ch.times)).rotations[:, 1]
    assert np.all(slerp.angle_between(got, want) <= 1e-12)
    tr = clip.channel("j0", "translation")
    want_t = _threejs_additive(
        tr.values, clip.sample(0.0).translations[0], base.translations[0], 0.6
    )
    np.testing.assert_allclose(res.sample(tr.times).translations[:, 0], want_t, atol=1e-12)
    assert len(sk) == 4


def test_body_rate_equals_scipy_rotation_spline():
    rng = np.random.default_rng(1)
    times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.3, 2.0, 11))])
    q = [Rotation.identity()]
    for v in rng.normal(size=(11, 3)) * 0.5:
        q.append(q[-1] * Rotation.from_rotvec(v))
    rots = Rotation.concatenate(q)
    sp = RotationSpline(times, rots)
    tr = slerp.Track(times, rots.as_quat(), "rotation_spline")
    t = np.linspace(times[0], times[-1], 500)
    np.testing.assert_allclose(tr.angular_velocity(t, frame="body"), sp(t, 1), atol=1e-7, rtol=0)
    np.testing.assert_allclose(
        tr.angular_acceleration(t, frame="body"), sp(t, 2), atol=1e-6, rtol=0
    )
    sk = slerp.Skeleton(["a"], [-1])
    clip = slerp.Clip(sk, rotations={"a": tr})
    np.testing.assert_allclose(
        clip.angular_velocity(t, frame="body")[:, 0], sp(t, 1), atol=1e-7, rtol=0
    )


@pytest.mark.parametrize("method", ["squad", "rotation_spline", "slerp"])
def test_clip_rates_equal_finite_differences(method):
    clip = chain_clip(np.random.default_rng(11), method=method)
    t = np.linspace(0.05, clip.end - 0.05, 23)
    if method == "slerp":  # C0: stay away from keys
        keys = (
            clip.channel("j1", "rotation").times
            if not isinstance(clip.channel("j1", "rotation"), tuple)
            else None
        )
        t = t[np.min(np.abs(t[:, None] - np.asarray(keys)[None]), axis=1) > 2e-4]
    h = 1e-5
    sk = clip.skeleton

    def world(tt):
        pose = clip.sample(tt)
        wr, _ = slerp.forward_kinematics(sk, pose)
        return pose.rotations, wr

    lp, wp = world(t + h)
    lm, wm = world(t - h)
    l0, w0 = world(t)

    def rate(qp, qm, q0, body):
        d = (qp - qm * np.sign(np.sum(qp * qm, -1))[..., None]) / (2 * h)
        prod = (
            slerp.multiply(slerp.conjugate(q0), d)
            if body
            else slerp.multiply(d, slerp.conjugate(q0))
        )
        return 2 * prod[..., :3]

    np.testing.assert_allclose(
        clip.angular_velocity(t, "parent"), rate(lp, lm, l0, False), atol=1e-6
    )
    np.testing.assert_allclose(
        clip.angular_velocity(t, "world"), rate(wp, wm, w0, False), atol=1e-6
    )
    np.testing.assert_allclose(clip.angular_velocity(t, "body"), rate(wp, wm, w0, True), atol=1e-6)
    if method != "slerp":
        ap = clip.angular_velocity(t + h, "world")
        am = clip.angular_velocity(t - h, "world")
        np.testing.assert_allclose(
            clip.angular_acceleration(t, "world"), (ap - am) / (2 * h), atol=1e-4
        )
        bp = clip.angular_velocity(t + h, "body")
        bm = clip.angular_velocity(t - h, "body")
        np.testing.assert_allclose(
            clip.angular_acceleration(t, "body"), (bp - bm) / (2 * h), atol=1e-4
        )
    with pytest.raises(slerp.errors.InvalidArgumentError, match="frame"):
        clip.angular_velocity(t, "space")  # type: ignore[arg-type]
