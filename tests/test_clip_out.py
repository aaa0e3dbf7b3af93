"""``Clip.sample(t, out=pose)``: a reused Pose, playback without an allocation per frame.

The result written into ``out`` is bit for bit the pose ``sample`` returns; after a warm-up a
loop of 1,000 frames allocates no memory block (tracemalloc traces Python's allocator and
numpy's array data); ``out`` buffers of the wrong type, shape or dtype, not writeable, not
C-contiguous or overlapping one another are refused with an error naming the array.
"""

from __future__ import annotations

import tracemalloc
from typing import Any

import numpy as np
import pytest

import slerp
from test_skeleton_clip import random_clip


def _pose(lead: tuple[int, ...], nj: int) -> slerp.Pose:
    return slerp.Pose(np.zeros(lead + (nj, 4)), np.zeros(lead + (nj, 3)), np.zeros(lead + (nj, 3)))


def _same(a: slerp.Pose, b: slerp.Pose) -> None:
    for x, y in ((a.rotations, b.rotations), (a.translations, b.translations)):
        assert x.shape == y.shape and x.dtype == y.dtype
        assert x.tobytes() == y.tobytes()
    assert a.scales.tobytes() == b.scales.tobytes()


def test_out_pose_gets_the_sampled_bits_and_is_returned() -> None:
    rng = np.random.default_rng(1)
    clip, _ = random_clip(rng)
    nj = len(clip.skeleton)
    pose = _pose((), nj)
    for t in np.concatenate([np.linspace(-1, 7, 97), rng.uniform(-1, 7, 50)]):
        got = clip.sample(float(t), out=pose)
        assert got is pose
        _same(pose, clip.sample(float(t)))
        assert clip.sample(np.float64(t), out=pose) is pose
        _same(pose, clip.sample(float(t)))
    # the other paths: computed, then copied in
    times = rng.uniform(0, 6, (4, 3))
    many = _pose((4, 3), nj)
    assert clip.sample(times, out=many) is many
    _same(many, clip.sample(times))
    assert clip.sample(2.5, method="squad", out=pose) is pose
    _same(pose, clip.sample(2.5, method="squad"))
    assert clip.sample(9.0, extrapolate="extend", out=pose) is pose
    _same(pose, clip.sample(9.0, extrapolate="extend"))


def test_playback_into_a_reused_pose_allocates_nothing() -> None:
    rng = np.random.default_rng(2)
    clip, _ = random_clip(rng)
    pose = _pose((), len(clip.skeleton))
    times = [float(t) for t in np.linspace(0.0, 6.0, 1000)]
    sample = clip.sample
    for t in times[:50]:  # warm-up: caches, cursors
        sample(t, out=pose)
    tracemalloc.start()
    try:
        before = tracemalloc.take_snapshot()
        for t in times:
            sample(t, out=pose)
        after = tracemalloc.take_snapshot()
        tracemalloc.reset_peak()
        start = tracemalloc.get_traced_memory()[0]
        for t in times:
            sample(t, out=pose)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    loop = [
        s
        for s in after.compare_to(before, "lineno")
        if s.count_diff != 0 and s.traceback[0].filename != tracemalloc.__file__
    ]
    assert loop == []
    # one new pose is 3 arrays: hundreds of bytes; the loop's peak stays below one
    assert peak - start < 200, (start, peak)
    # and the control: without out=, every frame allocates its arrays
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        start, _ = tracemalloc.get_traced_memory()
        for t in times[:10]:
            sample(t)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak - start > 200


@pytest.mark.parametrize(
    ("make", "error", "message"),
    [
        (lambda nj: (np.zeros((nj, 4)),) * 3, TypeError, "out must be a slerp.Pose"),
        (
            lambda nj: _pose((), nj + 1),
            slerp.InvalidArgumentError,
            r"out\.rotations must have shape \(6, 4\) and dtype float64",
        ),
        (
            lambda nj: _pose((2,), nj),
            slerp.InvalidArgumentError,
            r"out\.rotations must have shape \(6, 4\)",
        ),
        (
            lambda nj: slerp.Pose._of(
                np.zeros((nj, 4), np.float32), np.zeros((nj, 3)), np.zeros((nj, 3))
            ),
            slerp.InvalidArgumentError,
            r"out\.rotations .* got shape \(6, 4\) and dtype float32",
        ),
        (
            lambda nj: slerp.Pose._of(
                np.zeros((nj, 4)), np.zeros((nj, 3))[::-1], np.zeros((nj, 3))
            ),
            slerp.InvalidArgumentError,
            r"out\.translations must be C-contiguous",
        ),
        (
            lambda nj: slerp.Pose._of(
                np.zeros((nj, 4)), np.zeros((nj, 3)), np.zeros((nj, 3)).setflags(write=False)
            ),
            TypeError,
            "out.scales must be a numpy array",
        ),
        (lambda nj: _readonly(nj), slerp.InvalidArgumentError, r"out\.scales is not writeable"),
        (
            lambda nj: _overlapping(nj),
            slerp.InvalidArgumentError,
            "must not overlap",
        ),
    ],
)
def test_bad_out_is_refused_clearly(make: Any, error: type[Exception], message: str) -> None:
    clip, _ = random_clip(np.random.default_rng(3))
    nj = len(clip.skeleton)
    for call in (lambda o: clip.sample(1.5, out=o), lambda o: clip.sample(1.5, "squad", out=o)):
        with pytest.raises(error, match=message):
            call(make(nj))


def _readonly(nj: int) -> slerp.Pose:
    p = _pose((), nj)
    p.scales.setflags(write=False)
    return p


def _overlapping(nj: int) -> slerp.Pose:
    buf = np.zeros(nj * 4)
    return slerp.Pose._of(buf.reshape(nj, 4), buf[: nj * 3].reshape(nj, 3), np.zeros((nj, 3)))


def test_a_bad_time_through_out_names_the_times() -> None:
    clip, _ = random_clip(np.random.default_rng(4))
    pose = _pose((), len(clip.skeleton))
    with pytest.raises(slerp.NonFiniteError, match="^times"):
        clip.sample(float("nan"), out=pose)
