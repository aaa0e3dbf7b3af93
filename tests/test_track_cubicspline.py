"""glTF CUBICSPLINE as a core track method, against an independent Hermite evaluation.

The reference below is glTF 2.0 Appendix C written out in numpy (value, and the first two
time derivatives of p/|p| by the quotient rule); it shares nothing with the core.
"""

import numpy as np
import pytest

import slerp
from slerp.errors import DegenerateError, InvalidArgumentError, NonFiniteError, TimesError


def qmul(p, q):
    px, py, pz, pw = np.moveaxis(p, -1, 0)
    qx, qy, qz, qw = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
            pw * qw - px * qx - py * qy - pz * qz,
        ],
        axis=-1,
    )


def reference(t, times, v, a, b, extrapolate):
    """(q, ω, α) of glTF's cubic spline at times t (1-D), by hand."""
    times = np.asarray(times, float)
    t = np.asarray(t, float).copy()
    t0, t1 = times[0], times[-1]
    held = np.zeros(t.shape, bool)
    if extrapolate == "cycle":
        t = t0 + np.mod(t - t0, t1 - t0)
    elif extrapolate == "clamp":
        held = (t < t0) | (t > t1)
        t = np.clip(t, t0, t1)
    k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    td = (times[k + 1] - times[k])[:, None]
    u = ((t - times[k]) / td[:, 0])[:, None]
    v0, v1, b0, a1 = v[k], v[k + 1], b[k], a[k + 1]
    p = (
        (2 * u**3 - 3 * u**2 + 1) * v0
        + td * (u**3 - 2 * u**2 + u) * b0
        + (-2 * u**3 + 3 * u**2) * v1
        + td * (u**3 - u**2) * a1
    )
    dp = (
        (6 * u**2 - 6 * u) * v0
        + td * (3 * u**2 - 4 * u + 1) * b0
        + (-6 * u**2 + 6 * u) * v1
        + td * (3 * u**2 - 2 * u) * a1
    ) / td
    ddp = (
        (12 * u - 6) * v0 + td * (6 * u - 4) * b0 + (-12 * u + 6) * v1 + td * (6 * u - 2) * a1
    ) / td**2
    n = np.linalg.norm(p, axis=1, keepdims=True)
    q = p / n
    qd = np.sum(q * dp, axis=1, keepdims=True)
    dq = (dp - q * qd) / n
    ddq = (
        ddp
        - 2 * dq * qd
        - q * (np.sum(dq * dp, axis=1, keepdims=True) + np.sum(q * ddp, axis=1, keepdims=True))
    ) / n
    conj = q * [-1, -1, -1, 1]
    w = 2 * qmul(dq, conj)[:, :3]
    al = 2 * (qmul(ddq, conj) + qmul(dq, dq * [-1, -1, -1, 1]))[:, :3]
    w[held] = 0
    al[held] = 0
    return q, w, al


@pytest.fixture
def spline():
    rng = np.random.default_rng(9)
    v = slerp.normalize(rng.normal(size=(5, 4)))
    v[2] = -v[2]  # signs as stored: not aligned, and kept so
    times = np.array([0.0, 0.5, 1.5, 2.0, 3.0])
    a, b = 0.4 * rng.normal(size=(5, 4)), 0.4 * rng.normal(size=(5, 4))
    return times, v, a, b


def make(times, v, a, b, extrapolate):
    return slerp.Track(
        times, v, "cubicspline", extrapolate=extrapolate, in_tangents=a, out_tangents=b
    )


@pytest.mark.parametrize("extrapolate", ["error", "clamp", "extend"])
def test_cubicspline_values_and_derivatives_match_hermite_by_hand(spline, extrapolate):
    times, v, a, b = spline
    tr = make(times, v, a, b, extrapolate)
    lo, hi = (0.0, 3.0) if extrapolate == "error" else (-1.3, 4.1)
    t = np.linspace(lo, hi, 257)
    t = t[np.min(np.abs(t[:, None] - times), axis=1) > 1e-9]  # off keys: one-sided there
    q, w, al = reference(t, times, v, a, b, extrapolate)
    np.testing.assert_allclose(tr(t), q, atol=2e-15)
    np.testing.assert_allclose(tr.angular_velocity(t), w, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(tr.angular_acceleration(t), al, rtol=1e-11, atol=1e-11)


def test_cubicspline_cycle_wraps_to_the_same_curve(spline):
    times, v, a, b = spline
    v = v.copy()
    v[-1] = v[0]
    tr = make(times, v, a, b, "cycle")
    t = np.linspace(-7.1, 9.3, 211)
    t = t[np.min(np.abs(np.mod(t[:, None], 3.0) - times), axis=1) > 1e-9]
    q, w, al = reference(t, times, v, a, b, "cycle")
    np.testing.assert_allclose(tr(t), q, atol=2e-14)
    np.testing.assert_allclose(tr.angular_velocity(t), w, rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(tr.angular_acceleration(t), al, rtol=1e-10, atol=1e-10)


def test_cubicspline_key_times_give_the_keys_exactly_as_given(spline):
    times, v, a, b = spline
    tr = make(times, v, a, b, "error")
    np.testing.assert_array_equal(tr(times), v)
    np.testing.assert_array_equal(tr.rotations, v)  # not sign-aligned (v[2] was negated)
    np.testing.assert_array_equal(tr.in_tangents, a)
    np.testing.assert_array_equal(tr.out_tangents, b)
    assert tr.method == "cubicspline"


def test_cubicspline_signs_matter(spline):
    """The signs rule of the other methods does not apply: -v_k is another curve."""
    times, v, a, b = spline
    w = v.copy()
    w[1] = -w[1]
    t = np.array([0.25, 0.75])
    q1 = make(times, v, a, b, "error")(t)
    q2 = make(times, w, a, b, "error")(t)
    assert slerp.angle_between(q1, q2).max() > 1e-3


def test_cubicspline_float32(spline):
    times, v, a, b = spline
    f = [x.astype(np.float32) for x in (v, a, b)]
    tr = make(times, *f, "extend")
    t = np.linspace(-0.5, 3.5, 101)
    r = tr(t)
    assert r.dtype == np.float32 and tr.angular_velocity(t).dtype == np.float32
    q, _, _ = reference(t, times, *(x.astype(np.float64) for x in f), "extend")
    np.testing.assert_allclose(r, q, atol=1e-7)


def test_cubicspline_far_extension_stays_unit_and_finite(spline):
    times, v, a, b = spline
    tr = make(times, v, a, b, "extend")
    # the direction of the u³ coefficient of the end segments, with the sign of u³
    td = times[-1] - times[-2]
    c_end = 2 * v[-2] + td * b[-2] - 2 * v[-1] + td * a[-1]
    td0 = times[1] - times[0]
    c_start = 2 * v[0] + td0 * b[0] - 2 * v[1] + td0 * a[1]
    q = tr(np.array([1e300, -1e300, 1e100]))
    np.testing.assert_allclose(q[0], c_end / np.linalg.norm(c_end), atol=1e-12)
    np.testing.assert_allclose(q[1], -c_start / np.linalg.norm(c_start), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    assert np.isfinite(tr.angular_velocity([1e300, -1e300])).all()


def test_cubicspline_through_zero_is_a_typed_error():
    q = np.array([[0, 0, 0, 1.0], [0, 0, 0, -1.0]])  # p(1/2) = (v0 + v1)/2 = 0
    z = np.zeros((2, 4))
    tr = make([0.0, 1.0], q, z, z, "error")
    with pytest.raises(DegenerateError, match=r"t\[1\].*passes through zero"):
        tr([0.25, 0.5])
    with pytest.raises(DegenerateError, match="passes through zero"):
        tr.angular_velocity(0.5)
    assert np.isfinite(tr(0.25)).all()


def test_tangents_only_with_cubicspline(spline):
    times, v, a, b = spline
    with pytest.raises(InvalidArgumentError, match="in_tangents is only used by method"):
        slerp.Track(times, v, "slerp", in_tangents=a, out_tangents=b)
    with pytest.raises(InvalidArgumentError, match="out_tangents is only used by method"):
        slerp.Track(times, v, "squad", out_tangents=b)
    with pytest.raises(InvalidArgumentError, match="needs in_tangents and out_tangents"):
        slerp.Track(times, v, "cubicspline", in_tangents=a)
    with pytest.raises(InvalidArgumentError, match=r"in_tangents must have shape \(K, 4\)"):
        slerp.Track(times, v, "cubicspline", in_tangents=a[:, :3], out_tangents=b)
    with pytest.raises(InvalidArgumentError, match="out_tangents has 4 keys but times has 5"):
        slerp.Track(times, v, "cubicspline", in_tangents=a, out_tangents=b[:4])
    bad = a.copy()
    bad[3, 1] = np.nan
    with pytest.raises(NonFiniteError, match=r"in_tangents\[3\]"):
        slerp.Track(times, v, "cubicspline", in_tangents=bad, out_tangents=b)


def test_cubicspline_error_extrapolation_names_the_range(spline):
    times, v, a, b = spline
    with pytest.raises(TimesError, match=r"t\[1\] is 3.5, outside"):
        make(times, v, a, b, "error")([1.0, 3.5])


def test_gltf_track_builds_a_core_cubicspline_track():
    import slerp.io as sio

    assert not hasattr(sio, "CubicSplineTrack")
    rng = np.random.default_rng(2)
    v = slerp.normalize(rng.normal(size=(3, 4)))
    a, b = rng.normal(size=(3, 4)), rng.normal(size=(3, 4))
    rt = sio.RotationTrack("x", [0, 1, 2], v, "cubicspline", in_tangents=a, out_tangents=b)
    tr = rt.to_track()
    assert type(tr) is slerp.Track and tr.method == "cubicspline" and tr.extrapolate == "clamp"
    t = np.linspace(-1, 3, 41)
    np.testing.assert_allclose(tr(t), reference(t, [0, 1, 2], v, a, b, "clamp")[0], atol=2e-15)
