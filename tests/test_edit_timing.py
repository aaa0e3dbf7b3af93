"""slerp.edit trim / shift / retime / reverse (issue 25): exact where the docs say so, the
change reported (and matching the tests' own measure) where not, bad arguments named."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import slerp
from edit_clips import bvh_clip, chain_clip, dense, fk_positions

METHODS = ["slerp", "squad", "bezier", "rotation_spline", "nlerp"]


def _err(a, b):
    return float(np.max(np.linalg.norm(a - b, axis=-1)))


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.0, 0.45), st.floats(0.55, 1.0))
def test_trim_plays_the_clip_over_the_range(seed, fa, fb):
    clip = chain_clip(np.random.default_rng(seed), shared_keys=seed % 2 == 0)
    a, b = clip.start + fa * clip.duration, clip.start + fb * clip.duration
    part = clip.trim(a, b)
    assert (part.start, part.end) == (a, b)
    t = np.linspace(a, b, 101)
    assert _err(fk_positions(part, t), fk_positions(clip, t)) <= 1e-12 * 10
    rep = part.edits[-1]
    assert rep.operation == "trim" and rep.exact and rep.max_change == 0.0
    # a boundary between keys: its key is the channel sampled there, exactly
    for (name, path), ch in part.channels.items():
        if path == "rotation":
            orig = clip.channel(name, path)
            assert ch.times[0] == a and ch.times[-1] == b
            np.testing.assert_array_equal(
                ch.values[0], clip.sample(a).rotations[clip.skeleton.index(name)]
            )
            inner = (orig.times > a) & (orig.times < b)
            np.testing.assert_array_equal(ch.times[1:-1], orig.times[inner])


def test_trim_on_keys_is_a_subset_of_keys_and_frames_select_them():
    clip = bvh_clip()
    grid = clip.channel("Hips", "rotation").times
    part = clip.trim(frames=(120, 239))
    assert (part.start, part.end) == (grid[120], grid[239])
    ch = part.channel("Hips", "translation")
    np.testing.assert_array_equal(ch.values, clip.channel("Hips", "translation").values[120:240])
    assert part.trim(frames=(0, -1)).end == part.end
    rb = clip.trim(grid[10], grid[20], rebase=True)
    assert rb.start == 0.0 and len(rb.edits) == 1


@pytest.mark.parametrize("method", ["squad", "bezier", "rotation_spline", "lin_mat"])
def test_trim_of_neighbour_methods_reports_the_change_it_makes(method):
    clip = chain_clip(np.random.default_rng(5), method=method)
    a, b = 0.3 * clip.end, 0.8 * clip.end
    part = clip.trim(a, b)
    rep = part.edits[-1]
    assert not rep.exact
    from slerp.edit._base import check_grid, key_times

    g = check_grid(key_times(clip), a, b)
    own = _err(fk_positions(part, g), fk_positions(clip, g))
    assert rep.max_change == pytest.approx(own, rel=1e-9, abs=1e-14)
    assert rep.max_change > 0


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(METHODS), st.floats(0.25, 4.0))
def test_reverse_twice_and_retime_there_and_back_give_the_clip(seed, method, s):
    clip = chain_clip(np.random.default_rng(seed), method=method)
    t = dense(clip)
    p = fk_positions(clip, t)
    scale = 1e-12 * max(1.0, float(np.abs(p).max()))
    assert _err(fk_positions(clip.reverse().reverse(), t), p) <= 100 * scale
    back = clip.retime(s).retime(1 / s)
    assert _err(fk_positions(back, t), p) <= 100 * scale
    # retime by s: the new clip at t/s is the old one at t (start 0)
    assert _err(fk_positions(clip.retime(s), t / s), p) <= 100 * scale


@pytest.mark.parametrize("method", ["slerp", "nlerp", "step"])
def test_reverse_plays_backwards_exactly_for_symmetric_methods(method):
    clip = chain_clip(np.random.default_rng(2), method=method)
    r = clip.reverse()
    assert r.edits[-1].exact
    t = dense(clip, 301)[1:-1]
    t = t[~np.isin(t, clip.channel("j0", "rotation").times)]
    assert _err(fk_positions(r, clip.start + clip.end - t), fk_positions(clip, t)) <= 1e-11


def test_cubicspline_vectors_trim_and_reverse_exactly():
    sk = slerp.Skeleton(["a"], [-1])
    rng = np.random.default_rng(1)
    t = np.array([0.0, 0.4, 1.0, 1.7])
    ch = slerp.Channel(
        t,
        rng.normal(size=(4, 3)),
        "cubicspline",
        in_tangents=rng.normal(size=(4, 3)),
        out_tangents=rng.normal(size=(4, 3)),
    )
    clip = slerp.Clip(sk, translations={"a": ch})
    ts = np.linspace(0.2, 1.5, 77)
    part = clip.trim(0.2, 1.5)
    np.testing.assert_allclose(
        part.sample(ts).translations, clip.sample(ts).translations, atol=1e-14
    )
    r = clip.reverse()
    np.testing.assert_allclose(
        r.sample(1.7 - ts).translations, clip.sample(ts).translations, atol=1e-14
    )
    np.testing.assert_allclose(
        clip.retime(3.0).sample(ts / 3).translations, clip.sample(ts).translations, atol=1e-14
    )


def test_retime_by_two_equals_sampling_at_half_time_on_cmu():
    clip = bvh_clip().trim(0.0, 2.0)
    fast = clip.retime(2.0)
    t = dense(clip, 97)
    np.testing.assert_array_equal(fast.sample(t / 2).rotations, clip.sample(t).rotations)
    assert clip.retime(duration=5.0).end == 5.0
    # shifted keys are the keys; sampling at shifted (rounded) times agrees to rounding
    sh = clip.shift(1.25)
    np.testing.assert_array_equal(
        sh.channel("Hips", "rotation").values, clip.channel("Hips", "rotation").values
    )
    np.testing.assert_allclose(sh.sample(1.25 + t).rotations, clip.sample(t).rotations, atol=1e-12)


def test_bad_arguments_are_named():
    clip = chain_clip(np.random.default_rng(0))
    E = slerp.errors.InvalidArgumentError
    for kw, arg in (
        (dict(start=-1.0), "start"),
        (dict(end=clip.end + 1), "end"),
        (dict(start=1.0, end=1.0), "end"),
        (dict(start=1.0, end=0.5), "end"),
        (dict(frames=(3, 2)), "frames"),
        (dict(frames=(0, 99)), "frames"),
    ):
        with pytest.raises(E, match=arg) as e:
            clip.trim(**kw)
        assert e.value.arg == arg
    for s in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(E, match="speed"):
            clip.retime(s)
    with pytest.raises(E, match="duration"):
        clip.retime(duration=0.0)
    with pytest.raises(E, match="speed"):
        clip.retime(2.0, duration=1.0)
    with pytest.raises(TypeError, match="speed"):
        clip.retime("2")  # type: ignore[arg-type]
    with pytest.raises(E, match="offset"):
        clip.shift(float("nan"))


def test_kochanek_bartels_tracks_keep_their_parameters_or_are_refused():
    t = np.arange(5.0)
    q = slerp.from_axis_angle([0, 0, 1], np.linspace(0, 2, 5))
    sk = slerp.Skeleton(["a"], [-1])
    one = slerp.Clip(sk, rotations={"a": slerp.Track(t, q, "squad", tension=0.3)})
    r = one.retime(2.0).channel("a", "rotation")
    assert isinstance(r, slerp.Track) and float(r._kb["tension"]) == 0.3
    per_key = slerp.Clip(sk, rotations={"a": slerp.Track(t, q, "squad", tension=np.full(5, 0.3))})
    with pytest.raises(slerp.errors.InvalidArgumentError, match="per key"):
        per_key.reverse()
