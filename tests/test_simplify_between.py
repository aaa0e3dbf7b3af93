"""The length bound between frames (issue 23): a clip whose ancestors are LINEAR and whose
channel below them is STEP keeps, after :func:`slerp.simplify_clip` (and on the file
:func:`slerp.keyframes.simplify_clips_to` writes), every joint and shell vertex within the
tolerance at 0.5, 0.9 and 0.99 of every frame interval and just before every step key —
measured here by :func:`slerp.forward_kinematics` of both clips, not by the simplifier.
On main (before the core's twin frames) 8 of the 12 in-memory cases were over, by up to 4%."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import slerp
import slerp.io
from slerp.keyframes import simplify_clip, simplify_clips_to

SHELL = 0.03
FOX = Path(__file__).resolve().parent / "data" / "gltf" / "khronos" / "Fox.glb"
FRACTIONS = (0.5, 0.9, 0.99)


def _clip(seed: int, frames: int = 121, every: int = 7) -> slerp.Clip:
    """hip → spine → arm (STEP, a turn every ``every`` frames) → hand → finger; hip and spine
    turn smoothly (LINEAR), the hand too. Times are multiples of 1/32 s (float32-exact, so a
    file holds the same step times)."""
    rng = np.random.default_rng(seed)
    sk = slerp.Skeleton(
        ["hip", "spine", "arm", "hand", "finger"],
        [-1, 0, 1, 2, 3],
        translations=[[0, 1, 0], [0, 0.4, 0], [0.2, 0.3, 0], [0.5, 0, 0], [0.3, 0, 0]],
    )
    t = np.arange(frames) / 32.0

    def smooth(amp: float) -> np.ndarray:
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        ph, fr = rng.uniform(0, 6), rng.uniform(1.5, 4)
        return slerp.from_axis_angle(axis, amp * np.sin(fr * t + ph))

    step_t = t[::every]
    turns = rng.uniform(-1.5, 1.5, size=(len(step_t), 3))
    step_q = slerp.from_rotvec(turns)
    return slerp.Clip(
        sk,
        rotations={
            "hip": slerp.Channel(t, smooth(0.8), "slerp"),
            "spine": slerp.Channel(t, smooth(0.6), "slerp"),
            "arm": slerp.Channel(step_t, step_q, "step"),
            "hand": slerp.Channel(t, smooth(0.5), "slerp"),
        },
        name=f"between{seed}",
    )


def _vertices(clip: slerp.Clip, times: np.ndarray) -> np.ndarray:
    """(T, J, 4, 3): each joint's position and its three shell vertices (SHELL along its local
    axes, its world linear part applied), by slerp.forward_kinematics."""
    m = slerp.forward_kinematics(clip.skeleton, clip.sample(times), matrices=True)
    pos = m[..., :3, 3]
    axes = np.swapaxes(m[..., :3, :3], -1, -2)  # rows: the images of x, y, z
    return np.concatenate([pos[..., None, :], pos[..., None, :] + SHELL * axes], axis=-2)


def _between(clip: slerp.Clip) -> np.ndarray:
    """0.5, 0.9 and 0.99 of every interval between key times, and just before every step key."""
    keys = np.unique(np.concatenate([c.times for c in clip.channels.values()]))
    gaps = np.diff(keys)
    inner = [keys[:-1] + f * gaps for f in FRACTIONS]
    step = [
        np.nextafter(c.times[1:], -np.inf)
        for c in clip.channels.values()
        if c.interpolation == "step"
    ]
    return np.unique(np.concatenate([*inner, *step]))


def _worst(a: slerp.Clip, b: slerp.Clip, times: np.ndarray) -> float:
    d = np.linalg.norm(_vertices(a, times) - _vertices(b, times), axis=-1)
    return float(d.max())


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("tol", [0.01, 0.03])
def test_step_below_linear_ancestors_holds_between_frames(seed, tol):
    clip = _clip(seed)
    small, res = simplify_clip(clip, tol, shell=SHELL)
    assert res.keys_after < res.keys_before
    times = _between(clip)
    assert _worst(clip, small, times) <= tol * (1 + 1e-9)
    # the step channel is kept as it is: the check sees its switches
    assert small.channel("arm", "rotation").interpolation == "step"


def _with_step(clip: slerp.Clip, joint: str, every: int) -> slerp.Clip:
    """``clip`` with ``joint``'s rotation made STEP, holding every ``every``-th key."""
    out: dict[str, dict[str, object]] = {"rotation": {}, "translation": {}, "scale": {}}
    for (j, path), c in clip.channels.items():
        if (j, path) == (joint, "rotation"):
            v = np.asarray(c.values if isinstance(c, slerp.Channel) else c.rotations)
            c = slerp.Channel(np.asarray(c.times)[::every], v[::every], "step")
        out[path][j] = c
    return slerp.Clip(
        clip.skeleton, out["rotation"], out["translation"], out["scale"], name=clip.name
    )


def test_step_channel_in_a_written_file_holds_between_frames(tmp_path):
    # the whole path through a file: Fox's Walk with a step in the middle of the front leg
    # (its paw below it, the spine and shoulders above it LINEAR), written as a glb (the
    # step's key times are the file's own float32), simplified to a glb, read back
    fox = slerp.io.read(FOX)
    walk = next(c for c in fox.clips if c.name == "Walk")
    stepped = _with_step(walk, "b_LeftUpperArm_09", 3)
    src = tmp_path / "fox_step.glb"
    slerp.io.write(src, slerp.io.with_clips(fox, [stepped]))
    doc = slerp.io.read(src)
    original = next(c for c in doc.clips if c.name == "Walk")
    assert original.channel("b_LeftUpperArm_09", "rotation").interpolation == "step"
    res = simplify_clips_to(tmp_path / "out.glb", doc, "1cm", shell=SHELL)
    back = next(c for c in slerp.io.read(tmp_path / "out.glb").clips if c.name == "Walk")
    assert res.max_error <= 0.01
    assert sum(len(c.times) for c in back.channels.values()) < sum(
        len(c.times) for c in original.channels.values()
    )
    assert _worst(original, back, _between(original)) <= 0.01 * (1 + 1e-9)
