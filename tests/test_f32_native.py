"""slerp(..., arithmetic="storage"): float32 computed in float32 (16 SIMD lanes).

Its accuracy against the exact slerp of the same float32 inputs (mpmath, tests/mpref.py) on the
lecture's edge cases, in float32 ulps of rotation angle (``EPS`` = 2**-23 = 1.19e-7 rad):
measured at most 2.6 for t in [0, 1] (asserted: 3; 1.25 for Ω → 0, asserted 1.3: above float64
arithmetic's documented 1.4e-7 rad), at |t| ≤ 5 at most 5.6 relative to 1 + |t|
(asserted: 6); arcs towards Ω = π (oriented path) are computed in float64, the same bits as the
default.
"""

from __future__ import annotations

import numpy as np
import pytest

import slerp
from mpref import ANGLES, angle_to, exact_slerp, pairs, worst_error
from slerp.errors import NotUnitError

EPS = float(np.finfo(np.float32).eps)
T_IN = np.linspace(0, 1, 21)
T_OUT = np.linspace(-5, 5, 21)


def native(q0, q1, t, path="short"):
    return slerp.slerp(q0, q1, np.asarray(t, dtype=np.float32), path, arithmetic="storage")


@pytest.mark.parametrize("angle", ANGLES)
def test_within_three_ulps_on_the_unit_interval(angle):
    bound = 1.3 if angle <= 1e-3 else 3.0
    assert worst_error(angle, T_IN, n=6, seed=21, dtype=np.float32, fn=native) <= bound * EPS


@pytest.mark.parametrize("angle", [1e-9, 1e-3, 1.0, np.pi - 1e-6])
def test_extrapolation_within_six_ulps_relative(angle):
    assert worst_error(angle, T_OUT, n=3, seed=22, dtype=np.float32, fn=native) <= 6 * EPS


@pytest.mark.parametrize("angle", [2 * np.pi - 1e-3, 2 * np.pi - 1e-6])
def test_towards_omega_pi_on_the_oriented_path(angle):
    """Ω → π: computed in float64 (float32 rounding of the ends would be amplified)."""
    worst = 0.0
    for q0, q1 in pairs(angle, 4, 23, np.float32):
        got = native(q0, q1, T_IN, "oriented")
        want = slerp.slerp(q0, q1, T_IN.astype(np.float32), "oriented")
        np.testing.assert_array_equal(got, want)
        for t, g in zip(T_IN, got):
            worst = max(worst, angle_to(exact_slerp(q0, q1, t, "oriented"), g))
    # float64 arithmetic's own error here (the ends' float32 rounding, amplified by 1/|a+b|)
    assert worst <= 2 * EPS


def _batch(n=1000, seed=5):
    rng = np.random.default_rng(seed)
    q0 = slerp.normalize(rng.normal(size=(n, 4))).astype(np.float32)
    q1 = slerp.normalize(rng.normal(size=(n, 4))).astype(np.float32)
    t = rng.uniform(-1, 2, n).astype(np.float32)
    return q0, q1, t


def test_endpoints_are_the_inputs_bit_for_bit():
    q0, q1, _ = _batch()
    for t, want in ((0.0, q0), (1.0, np.where((np.sum(q0 * q1, -1) < 0)[:, None], -q1, q1))):
        got = native(q0, q1, np.full(len(q0), t))
        np.testing.assert_array_equal(got, want)


def test_float32_out_and_unit_results():
    q0, q1, t = _batch()
    r = native(q0, q1, t)
    assert r.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(r.astype(np.float64), axis=-1), 1, atol=4 * EPS)
    # within a few float32 ulps of the float64-arithmetic result, not equal to it everywhere
    ref = slerp.slerp(q0, q1, t)
    assert slerp.angle_between(r, ref).max() <= 8 * EPS
    assert not np.array_equal(r, ref)


def test_one_pair_is_the_same_as_in_a_batch():
    q0, q1, t = _batch(40)
    r = native(q0, q1, t)
    for i in range(0, 40, 7):
        np.testing.assert_array_equal(native(q0[i], q1[i], t[i]), r[i])


def test_float64_is_unchanged():
    q0, q1, t = (a.astype(np.float64) for a in _batch())
    np.testing.assert_array_equal(
        slerp.slerp(q0, q1, t, arithmetic="storage"), slerp.slerp(q0, q1, t)
    )


def test_validation_is_the_float64_rule():
    q0, q1, t = _batch(50)
    q0[17] *= np.float32(1.001)
    with pytest.raises(NotUnitError, match="17"):
        native(q0, q1, t)
    q0[17] = np.nan
    with pytest.raises(slerp.SlerpError, match="17"):
        native(q0, q1, t)


def test_near_the_tolerance_decided_as_float64():
    """Norms just inside / outside 1e-5: the f32 lane flags them and the f64 rule decides."""
    q1 = np.array([0, 0, np.sin(0.3), np.cos(0.3)], np.float32)
    for s in (1 - 0.99e-5, 1 + 0.99e-5, 1 - 1.01e-5, 1 + 1.01e-5):
        q0 = np.array([0, 0, 0, s], np.float32)
        try:
            want = slerp.slerp(q0, q1, np.float32(0.4))
        except NotUnitError:
            with pytest.raises(NotUnitError):
                native(q0, q1, 0.4)
        else:
            np.testing.assert_array_equal(native(q0, q1, 0.4), want)


def test_a_bad_arithmetic_is_refused():
    with pytest.raises(ValueError, match="arithmetic"):
        slerp.slerp([0, 0, 0, 1.0], [0, 0, 0, 1.0], 0.5, arithmetic="float32")  # type: ignore[arg-type]
