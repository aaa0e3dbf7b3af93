"""Accuracy against the exact slerp of the same float inputs (mpmath, 50 digits).

Bounds from the issue: f64 within 1e-15 rad for t in [0, 1] and (1 + |t|)·1e-15 rad for t in
[−5, 5]; f32 within 3e-7 rad. ``python bench/accuracy.py`` prints the measured worst cases.
"""

from __future__ import annotations

import numpy as np
import pytest

from mpref import ANGLES, worst_error

T_IN = np.linspace(0, 1, 11)
T_OUT = np.linspace(-5, 5, 21)


@pytest.mark.parametrize("angle", ANGLES, ids=[f"{a:.3g}" for a in ANGLES])
def test_f64_inside_unit_interval(angle):
    assert worst_error(angle, T_IN, n=6, seed=11) <= 1e-15


@pytest.mark.parametrize("angle", ANGLES, ids=[f"{a:.3g}" for a in ANGLES])
def test_f64_extrapolation(angle):
    # worst_error divides by (1 + |t|) outside [0, 1]
    assert worst_error(angle, T_OUT, n=4, seed=12) <= 1e-15


@pytest.mark.parametrize("angle", ANGLES, ids=[f"{a:.3g}" for a in ANGLES])
def test_f32(angle):
    assert worst_error(angle, T_IN, n=6, seed=13, dtype=np.float32) <= 3e-7
