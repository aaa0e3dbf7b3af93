"""Clips for the edit tests: random chains and symmetric rigs, the CMU and Mixamo BVH clips,
world positions by the tests' own forward kinematics (numpy, no slerp FK)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

import slerp

DATA = Path(__file__).resolve().parent / "data" / "bvh"
CMU = DATA / "cmu" / "01_01.bvh"
MIXAMO = DATA / "bvh_python_tests" / "test_freebvh.bvh"
MOCAPBANK = DATA / "bvh_python_tests" / "test_mocapbank.bvh"


def bvh_clip(path: Path = CMU) -> slerp.Clip:
    import slerp.io as sio

    return sio.read(path).clips[0]


def fk_positions(clip: slerp.Clip, times) -> np.ndarray:
    """World joint positions (M, J, 3) by scipy rotations and numpy, not slerp's FK (uniform
    scales only)."""
    pose = clip.sample(np.asarray(times, dtype=np.float64))
    sk = clip.skeleton
    m, nj = pose.rotations.shape[:2]
    wr = [None] * nj
    wp = np.zeros((m, nj, 3))
    ws = np.ones((m, nj))
    for j in range(nj):
        r = Rotation.from_quat(pose.rotations[:, j])
        s = pose.scales[:, j, 0]
        p = sk.parents[j]
        if p < 0:
            wr[j], wp[:, j], ws[:, j] = r, pose.translations[:, j], s
        else:
            wp[:, j] = wp[:, p] + ws[:, p, None] * wr[p].apply(pose.translations[:, j])
            wr[j], ws[:, j] = wr[p] * r, ws[:, p] * s
    return wp


def chain_clip(
    rng: np.random.Generator,
    joints: int = 4,
    keys: int = 6,
    method: str = "slerp",
    shared_keys: bool = True,
) -> slerp.Clip:
    """A random chain with rotation channels of ``method`` and a root translation."""
    names = [f"j{i}" for i in range(joints)]
    off = rng.normal(size=(joints, 3))
    off[0] = 0
    sk = slerp.Skeleton(names, [-1] + list(range(joints - 1)), translations=off)
    times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.1, 0.5, keys - 1))])
    rot = {}
    for j in range(joints):
        t = times if shared_keys else np.sort(rng.uniform(0, times[-1], keys))
        t[0], t[-1] = 0.0, times[-1]
        q = Rotation.from_rotvec(rng.normal(size=(keys, 3)) * 0.6).as_quat()
        rot[names[j]] = slerp.Track(t, q, method) if method != "slerp" else (t, q)
    tr = {names[0]: (times, rng.normal(size=(keys, 3)))}
    return slerp.Clip(sk, rotations=rot, translations=tr, name="chain")


def symmetric_clip(rng: np.random.Generator, keys: int = 5) -> slerp.Clip:
    """A rig symmetric about x = 0 (rest offsets mirrored, rest rotations the mirror of
    their partners'), animated with random motion on every joint."""
    names = ["Hips", "Spine", "LeftArm", "LeftHand", "RightArm", "RightHand", "LThumb", "RThumb"]
    parents = [-1, 0, 1, 2, 1, 4, 3, 5]
    la, lh, lt = rng.normal(size=(3, 3))
    m = np.array([-1.0, 1.0, 1.0])
    off = np.array([[0, 1, 0], [0, 0.5, 0], la, lh, la * m, lh * m, lt, lt * m])
    rq = Rotation.from_rotvec(rng.normal(size=(3, 3)) * 0.5).as_quat()
    mq = rq * np.array([1.0, -1.0, -1.0, 1.0])  # the mirror of a rotation across x = 0
    rest = np.array([[0, 0, 0, 1.0], [0, 0, 0, 1.0], rq[0], rq[1], mq[0], mq[1], rq[2], mq[2]])
    sk = slerp.Skeleton(names, parents, translations=off, rotations=rest)
    times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.1, 0.4, keys - 1))])
    rot = {n: (times, Rotation.from_rotvec(rng.normal(size=(keys, 3))).as_quat()) for n in names}
    tr = {"Hips": (times, rng.normal(size=(keys, 3)))}
    return slerp.Clip(sk, rotations=rot, translations=tr, name="sym")


def dense(clip: slerp.Clip, n: int = 257) -> np.ndarray:
    return np.linspace(clip.start, clip.end, n)
