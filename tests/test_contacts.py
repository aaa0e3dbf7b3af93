"""slerp.edit.find_contacts: on CMU 01_01 (forward jumps) the contacts are where the feet
are low and still, measured by the tests' own FK; cm and m clips give one mask; short
gaps and blips are removed by the minimum duration; bad input is named."""

from __future__ import annotations

import numpy as np
import pytest

import slerp
from edit_clips import CMU, bvh_clip, fk_positions
from slerp import edit

FEET = ["LeftFoot", "RightFoot"]


@pytest.fixture(scope="module")
def cmu() -> slerp.Clip:
    return bvh_clip(CMU)


def _frames(clip: slerp.Clip) -> np.ndarray:
    ch = clip.channel("Hips", "rotation")
    assert ch is not None
    return np.asarray(ch.times)


def _leg(clip: slerp.Clip, p: np.ndarray) -> float:
    sk = clip.skeleton
    legs = []
    for foot, knee, hip in (
        ("LeftFoot", "LeftLeg", "LeftUpLeg"),
        ("RightFoot", "RightLeg", "RightUpLeg"),
    ):
        f, k, h = (sk.index(n) for n in (foot, knee, hip))
        legs.append(
            np.median(
                np.linalg.norm(p[:, f] - p[:, k], axis=1)
                + np.linalg.norm(p[:, k] - p[:, h], axis=1)
            )
        )
    return float(np.mean(legs))


def test_cmu_contacts_are_where_the_feet_are_low_and_still(cmu: slerp.Clip) -> None:
    t = _frames(cmu)
    c = edit.find_contacts(cmu, FEET)
    assert np.array_equal(c.times, t)
    assert c.mask.shape == (2, t.shape[0]) and c.positions.shape == (2, t.shape[0], 3)
    p = fk_positions(cmu, t)  # the tests' own FK
    leg = _leg(cmu, p)
    sk = cmu.skeleton
    idx = [sk.index(f) for f in FEET]
    np.testing.assert_allclose(c.positions, p[:, idx].transpose(1, 0, 2), atol=1e-9)
    h = p[:, idx, 1].T
    assert c.floor == pytest.approx(h.min(), abs=1e-9)
    v = np.linalg.norm(np.gradient(p[:, idx], t, axis=0), axis=-1).T
    raw = (h - h.min() <= 0.12 * leg) & (v <= 0.6 * leg)
    for f in range(2):
        m = c.mask[f]
        # nearly every contact frame is low and still (the rest: gaps of < 0.1 s filled)
        assert raw[f][m].mean() > 0.97
        # every sustained low-and-still stretch (0.2 s) is a contact
        for a, b in edit.contacts.runs(raw[f]):
            if t[b] - t[a] >= 0.2:
                assert m[a : b + 1].all(), (FEET[f], a, b)
        iv = c.intervals(FEET[f])
        # forward jumps: a dozen landings, the foot still within each and travelling between
        assert 10 <= len(iv) <= 20, len(iv)
        for a, b in iv:
            travel = np.ptp(c.positions[f, a : b + 1, [0, 2]], axis=1).max()
            assert travel < 0.1 * leg, (FEET[f], a, b, travel)
        hops = []
        for (_, b0), (a1, _) in zip(iv, iv[1:]):
            # between two contacts the foot moved, well above the speed threshold
            assert v[f, b0:a1].max() > 1.0 * leg, (FEET[f], b0, a1)
            hops.append(np.linalg.norm(c.positions[f, a1, [0, 2]] - c.positions[f, b0, [0, 2]]))
        # most gaps are jumps of about a leg length (the rest: shuffles)
        assert sum(h > 0.8 * leg for h in hops) >= 10, hops
    # both feet land together in a jump: the masks agree on most frames
    assert (c.mask[0] == c.mask[1]).mean() > 0.9


def test_cm_and_m_clips_give_the_same_mask(cmu: slerp.Clip) -> None:
    c = edit.find_contacts(cmu, FEET)
    # scaled at the root (a scale channel) and scaled in the skeleton's own offsets
    m1 = edit.find_contacts(edit.transform(cmu, scale=0.01), FEET)
    assert np.array_equal(c.mask, m1.mask)
    assert m1.floor == pytest.approx(c.floor * 0.01, rel=1e-12)
    sk = cmu.skeleton
    sk2 = slerp.Skeleton(sk.names, sk.parents, sk.translations * 0.01, sk.rotations, sk.scales)
    tr = cmu.channel("Hips", "translation")
    assert isinstance(tr, slerp.Channel)
    rot = {n: ch for (n, p), ch in cmu.channels.items() if p == "rotation"}
    scaled = slerp.Clip(sk2, rotations=rot, translations={"Hips": (tr.times, tr.values * 0.01)})
    m2 = edit.find_contacts(scaled, FEET)
    assert np.array_equal(c.mask, m2.mask)
    # as a Clip method, the same
    assert np.array_equal(cmu.find_contacts(FEET).mask, c.mask)


def _stepper(
    heights: np.ndarray, xs: np.ndarray, fps: float = 30.0
) -> tuple[slerp.Clip, np.ndarray]:
    """A hip–knee–ankle leg whose hip carries the ankle along the given heights and x."""
    t = np.arange(heights.shape[0]) / fps
    sk = slerp.Skeleton(
        ["hip", "knee", "ankle"],
        [-1, 0, 1],
        translations=[[0, 0.9, 0], [0, -0.45, 0], [0, -0.45, 0]],
    )
    hip = np.stack([xs, 0.9 + heights, 0 * t], axis=1)
    return slerp.Clip(sk, translations={"hip": (t, hip)}), t


def test_min_duration_fills_gaps_and_removes_blips() -> None:
    n = 90
    h = np.full(n, 0.3)
    h[10:40] = 0.0  # a stance of 1 s ...
    h[24:26] = 0.3  # ... with a two-frame jump in it (a gap of 2/30 s < 0.1 s)
    h[60:62] = 0.0  # a two-frame dip (a blip)
    h[70:85] = 0.0  # a stance of 0.5 s
    clip, t = _stepper(h, np.zeros(n))
    c = edit.find_contacts(clip, ["ankle"], speed=1e9)  # heights alone decide
    assert edit.contacts.runs(c.mask[0]) == [(10, 39), (70, 84)]
    raw = edit.find_contacts(clip, ["ankle"], speed=1e9, min_duration=0.0)
    assert edit.contacts.runs(raw.mask[0]) == [(10, 23), (26, 39), (60, 61), (70, 84)]
    # the speed threshold: a foot gliding on the floor is not in contact
    glide, _ = _stepper(np.zeros(n), np.linspace(0, 9.0, n))  # 3 m/s, 3.3 leg lengths/s
    assert not edit.find_contacts(glide, ["ankle"]).mask.any()
    still, _ = _stepper(np.zeros(n), np.zeros(n))
    assert edit.find_contacts(still, ["ankle"]).mask.all()
    # explicit thresholds, floor and up (z-up: the heights along z are all 0)
    c2 = edit.find_contacts(clip, ["ankle"], height=0.5, speed=1e9, up=(0, 0, 2.0))
    assert c2.mask.all() and np.array_equal(c2.up, [0, 0, 1.0])
    c3 = edit.find_contacts(clip, ["ankle"], floor=-1.0, height=0.5, speed=1e9)
    assert not c3.mask.any()
    # at given times
    c4 = edit.find_contacts(clip, ["ankle"], times=t[::2], speed=1e9)
    assert c4.mask.shape == (1, 45) and c4.mask[0, 10] and not c4.mask[0, 2]


def test_contacts_are_read_only(cmu: slerp.Clip) -> None:
    c = edit.find_contacts(cmu, FEET)
    for a in (c.times, c.mask, c.positions, c.up):
        with pytest.raises(ValueError):
            a[...] = 0
    with pytest.raises(AttributeError):
        c.floor = 0.0  # type: ignore[misc]


def test_bad_input_is_named(cmu: slerp.Clip) -> None:
    with pytest.raises(slerp.InvalidArgumentError, match=r"feet\[1\] \('LeftFootX'\)"):
        edit.find_contacts(cmu, ["LeftFoot", "LeftFootX"])
    with pytest.raises(TypeError, match="sequence of joint names"):
        edit.find_contacts(cmu, "LeftFoot")
    with pytest.raises(slerp.InvalidArgumentError, match="feet is empty"):
        edit.find_contacts(cmu, [])
    with pytest.raises(slerp.InvalidArgumentError, match="names a joint twice"):
        edit.find_contacts(cmu, ["LeftFoot", "LeftFoot"])
    with pytest.raises(slerp.TimesError, match=r"times\[2\] is not after times\[1\]"):
        edit.find_contacts(cmu, FEET, times=[0.0, 0.5, 0.5])
    with pytest.raises(slerp.NonFiniteError, match=r"times\[1\]"):
        edit.find_contacts(cmu, FEET, times=[0.0, np.nan])
    with pytest.raises(slerp.InvalidArgumentError, match="up must not be the zero vector"):
        edit.find_contacts(cmu, FEET, up=(0, 0, 0))
    with pytest.raises(slerp.InvalidArgumentError, match="height must be ≥ 0"):
        edit.find_contacts(cmu, FEET, height=-1.0)
    with pytest.raises(slerp.InvalidArgumentError, match="speed must be finite"):
        edit.find_contacts(cmu, FEET, speed=np.inf)
    with pytest.raises(TypeError, match="clip must be a slerp.Clip"):
        edit.find_contacts("walk.bvh", FEET)  # type: ignore[arg-type]
