"""Behaviour unchanged through the refactors: every file of tests/data through convert (to every
format), resample, simplify (angle and length mode) and positions gives the files recorded in
``tests/data/golden.json`` byte for byte (see ``tests/golden.py``), except angle-mode simplify,
whose output is checked by its bound at every original key time and by a key count no higher
than the recorded one."""

from __future__ import annotations

import json

import numpy as np
import pytest

import golden
import slerp.io
from conftest import rot_angle

RECORDED = json.loads(golden.GOLDEN.read_text())
CASES = golden.cases()


def test_every_case_is_recorded():
    assert sorted(c.id for c in CASES) == sorted(RECORDED)


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_golden(case, tmp_path):
    want = RECORDED[case.id]
    got = golden.run_case(case, tmp_path)
    assert got["exit"] == want["exit"]
    if case.hashed:
        assert got["files"] == want["files"]
        return
    if got["exit"]:
        return
    assert got["files"] == want["files"]
    assert got["rotation_keys"] <= want["rotation_keys"]
    # the bound, measured here: every rotation track of the input at each of its key times
    src = slerp.io.read(golden.DATA / case.input)
    out = slerp.io.read(tmp_path / "out" / case.out_name)
    by_name = {(t.animation, t.target or t.name): t for t in out.tracks}
    anims = {t.animation for t in out.tracks}
    tol = np.radians(golden.ANGLE_DEG)
    for t in src.tracks:
        # a BVH's one clip gets a name in the glTF written from it
        anim = next(iter(anims)) if t.animation is None and len(anims) == 1 else t.animation
        o = by_name[(anim, t.target or t.name)]
        err = rot_angle(o.to_track()(t.times), t.to_track()(t.times))
        assert err.max() <= tol * (1 + 1e-9), (t.name, float(np.degrees(err.max())))
