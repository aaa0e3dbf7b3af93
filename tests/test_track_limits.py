"""Silent wrong numbers and touched inputs (issue 10, items 8, 9 and 11's track counts): unit
output or a typed error at any finite t, and the caller's arrays left alone."""

import numpy as np
import pytest

import slerp
from slerp.errors import TimesError
from slerp.options import METHODS

Q0 = np.array([0.0, 0.0, 0.0, 1.0])
Q1 = slerp.from_axis_angle([0.0, 0.0, 1.0], 1.0)


@pytest.mark.parametrize(
    "t, dtype",
    [(t, np.float64) for t in (1e155, 1e200, 1e300, -1e155, -1e300)]
    + [(t, np.float32) for t in (1e30, 3e38, -3e38)],
)
def test_nlerp_far_extrapolation_is_unit(t, dtype):
    r = slerp.nlerp(Q0.astype(dtype), Q1.astype(dtype), np.array(t, dtype=dtype))
    assert np.isfinite(r).all()
    # far out, (1 − t) q0 + t q1 points along sign(t) (q1 − q0)
    want = np.sign(t) * (Q1 - Q0) / np.linalg.norm(Q1 - Q0)
    np.testing.assert_allclose(r, want, atol=1e-6 if dtype == np.float32 else 1e-12)


def test_nlerp_moderate_extrapolation_unchanged():
    # below the rescaling threshold the plain formula is used, bit for bit
    t = 1e50
    r = (1 - t) * Q0 + t * Q1
    np.testing.assert_array_equal(slerp.nlerp(Q0, Q1, t), r / np.sqrt(np.dot(r, r)))


def _track(method):
    keys = slerp.from_axis_angle([0.3, 0.4, 0.5], [0.0, 0.7, 1.1, 0.4])
    kw = {}
    if method == "lin_euler":
        kw["seq"] = "XYZ"
    if method == "cubicspline":
        kw["in_tangents"] = kw["out_tangents"] = np.full((4, 4), 0.1)
    return slerp.Track([0.0, 1.0, 2.5, 3.0], keys, method, extrapolate="extend", **kw)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("t", [1e8, 1e50, 1e100, 1e155, 1e300, -1e300])
def test_track_extend_far_is_unit_or_times_error(method, t):
    tr = _track(method)
    try:
        q = tr(t)
    except TimesError as e:
        assert "too far outside" in str(e)
    else:
        assert np.isfinite(q).all()
        assert abs(np.linalg.norm(q) - 1) < 1e-12
    try:
        w = tr.angular_velocity(t)
    except TimesError as e:
        assert "too far outside" in str(e)
    else:
        assert np.isfinite(w).all()


@pytest.mark.parametrize("method", ["slerp", "nlerp", "step", "cubicspline"])
def test_track_extend_at_1e300_gives_a_rotation(method):
    q = _track(method)(np.array([1e300, -1e300]))
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)


def test_squad_extend_at_1e100_gives_a_rotation():
    q = _track("squad")(1e100)
    assert abs(np.linalg.norm(q) - 1) < 1e-12


def test_track_copies_times():
    base = np.array([0.0, 1.0, 2.0, 5.0])
    times = base[:3]
    keys = slerp.from_axis_angle([0, 0, 1], [0.0, 1.0, 2.0])
    tr = slerp.Track(times, keys)
    assert times.flags.writeable and base.flags.writeable
    assert not np.shares_memory(tr.times, base)
    base[1] = 0.5
    np.testing.assert_array_equal(tr.times, [0.0, 1.0, 2.0])
    assert not tr.times.flags.writeable


@pytest.mark.parametrize("n", [0, 1])
def test_track_of_too_few_keys_is_a_times_error(n):
    keys = np.tile([0.0, 0, 0, 1], (n, 1))
    with pytest.raises(TimesError, match=f"has {n} key"):
        slerp.Track(np.arange(n, dtype=float), keys)
