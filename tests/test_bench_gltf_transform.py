"""bench/gltf_transform.py's helpers (the benchmark itself, which runs gltf-transform, is never
part of the tests): the search for the largest setting within a bound, on synthetic monotone
errors, and the per-component tolerance meant as an angle."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import slerp

_PATH = Path(__file__).resolve().parent.parent / "bench" / "gltf_transform.py"
_spec = importlib.util.spec_from_file_location("bench_gltf_transform", _PATH)
assert _spec is not None and _spec.loader is not None
gt = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(gt)

GRID = [1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1]


@given(
    threshold=st.floats(1.2e-6, 0.09),
    power=st.floats(0.5, 3.0),
    refine=st.integers(0, 6),
)
def test_largest_within_brackets_the_threshold_of_a_monotone_error(threshold, power, refine):
    # error(x) = (x / threshold) ** power: within the bound 1 exactly for x <= threshold
    calls: list[float] = []

    def error(x: float) -> float:
        calls.append(x)
        return (x / threshold) ** power

    x = gt.largest_within(error, GRID, 1.0, refine=refine)
    assert x is not None and x <= threshold
    # the bracket starts at a grid step (at most 10/3 wide) and halves in log scale each
    # time; the midpoints' 3-digit rounding moves each by at most 0.5%
    width = (10 / 3) ** (0.5**refine) * 1.005**refine
    assert x >= threshold / width * (1 - 1e-12)
    assert len(calls) == len(set(calls))  # each setting run once
    assert len(calls) <= len(GRID) + refine


def test_largest_within_edges():
    assert gt.largest_within(lambda x: x, GRID, 1e-7) is None  # the first setting is over
    assert gt.largest_within(lambda x: x, GRID, 1.0) == GRID[-1]  # none is over: no bisection
    assert gt.largest_within(lambda x: x, GRID, 1e-4, refine=0) == 1e-4  # at the bound: within
    with pytest.raises(ValueError, match="ascending"):
        gt.largest_within(lambda x: x, GRID[::-1], 1e-4)
    with pytest.raises(ValueError, match="ascending"):
        gt.largest_within(lambda x: x, [], 1e-4)


@pytest.mark.parametrize("degrees", [0.01, 0.5, 1.0, 10.0])
@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 1, 0], [0, 0, 1]])
def test_tolerance_for_angle_is_the_component_a_turn_changes(degrees, axis):
    q = slerp.from_axis_angle(axis, math.radians(degrees))
    change = np.abs(q - np.array([0.0, 0.0, 0.0, 1.0]))
    assert change.max() == pytest.approx(gt.tolerance_for_angle(degrees), rel=1e-12)


def test_resample_command_and_run_refuse_other_programs():
    cmd = gt.resample_command("in.glb", "out.glb", 0.00086)
    assert cmd == ["gltf-transform", "resample", "in.glb", "out.glb", "--tolerance", "0.00086"]
    with pytest.raises(ValueError, match="not a gltf-transform command"):
        gt.run(["ls"])


def test_kept_keys_one_arc_and_a_corner():
    t = np.linspace(0, 1, 11)
    arc = slerp.from_axis_angle([0, 0, 1], t)
    assert gt.kept_keys(t, arc, 1e-6).tolist() == [0, 10]  # every inner key on the slerp
    assert gt.kept_keys(t, -arc, 1e-6).tolist() == [0, 10]  # the same rotations, q -> -q
    # about z up to t = 0.5, then about x: the corner key is off the chord, the others are not
    corner = slerp.multiply(
        slerp.from_axis_angle([1, 0, 0], np.maximum(t - 0.5, 0)),
        slerp.from_axis_angle([0, 0, 1], np.minimum(t, 0.5)),
    )
    assert gt.kept_keys(t, corner, 1e-6).tolist() == [0, 5, 10]
    # per component: a tolerance above the corner's largest component offset keeps no corner
    assert gt.kept_keys(t, corner, 0.5).tolist() == [0, 10]
