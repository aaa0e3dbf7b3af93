"""method="rotation_spline": scipy's RotationSpline, converged (values and rates against scipy
where scipy converges; C2 at keys, near π and at a cyclic seam; errors)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, RotationSpline

import slerp


def _walk(k, seed, lo, hi, cyclic=False):
    rng = np.random.default_rng(seed)
    times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.3, 2.0, k - 1))])
    ax = rng.normal(size=(k - 1, 3))
    ax /= np.linalg.norm(ax, axis=1)[:, None]
    rv = ax * rng.uniform(lo, hi, k - 1)[:, None]
    q = [Rotation.identity()]
    for v in rv:
        q.append(q[-1] * Rotation.from_rotvec(v))
    if cyclic:
        q[-1] = q[0]
    return times, Rotation.concatenate(q)


def test_equals_scipy_where_it_converges():
    times, rots = _walk(30, 1, 0.5, 1.5)
    sp = RotationSpline(times, rots)
    tr = slerp.Track(times, rots.as_quat(), "rotation_spline")
    t = np.sort(np.random.default_rng(2).uniform(times[0], times[-1], 10_000))
    a = sp(t).as_quat()
    b = tr(t)
    b *= np.sign(np.sum(a * b, axis=1))[:, None]
    np.testing.assert_allclose(b, a, atol=1e-7, rtol=0)
    # scipy's spline(t, 1) is body-frame: R(t) ω_body is the world-frame rate
    np.testing.assert_allclose(tr.angular_velocity(t), sp(t).apply(sp(t, 1)), atol=1e-7, rtol=0)


def _one_sided(tr, tk):
    a = tr.angular_acceleration(np.array([tk - 1e-9, tk + 1e-9]))
    return a[0], a[1]


@pytest.mark.parametrize(("lo", "hi"), [(0.5, 1.5), (2.9, 3.13)])
def test_c2_at_every_interior_key(lo, hi):
    times, rots = _walk(25, 3, lo, hi)
    tr = slerp.Track(times, rots.as_quat(), "rotation_spline")
    for tk in times[1:-1]:
        a0, a1 = _one_sided(tr, tk)
        assert np.linalg.norm(a0 - a1) <= 1e-6 * max(np.linalg.norm(a0), 1.0)


def test_scipy_is_not_c2_near_pi_but_we_are():
    times, rots = _walk(25, 3, 2.9, 3.13)
    sp = RotationSpline(times, rots)
    t = np.ravel([[tk - 1e-9, tk + 1e-9] for tk in times[1:-1]])
    a = sp(t, 2)
    jumps = np.linalg.norm(a[0::2] - a[1::2], axis=1) / np.maximum(
        np.linalg.norm(a[0::2], axis=1), 1
    )
    assert jumps.max() > 1e-3  # scipy stops before converging here: the comparison is meaningful


def test_cyclic_seam_is_c2():
    times, rots = _walk(12, 5, 0.5, 2.0, cyclic=True)
    tr = slerp.Track(times, rots.as_quat(), "rotation_spline", extrapolate="cycle")
    a0, a1 = _one_sided(tr, times[0])
    assert np.linalg.norm(a0 - a1) <= 1e-6 * max(np.linalg.norm(a0), 1.0)
    w = tr.angular_velocity(np.array([times[0] - 1e-9, times[0] + 1e-9]))
    np.testing.assert_allclose(w[0], w[1], atol=1e-6)
    for tk in times[1:-1]:
        a0, a1 = _one_sided(tr, tk)
        assert np.linalg.norm(a0 - a1) <= 1e-6 * max(np.linalg.norm(a0), 1.0)


def test_keys_exact_and_sign_free():
    times, rots = _walk(8, 6, 0.5, 1.5)
    q = rots.as_quat()
    tr = slerp.Track(times, q, "rotation_spline")
    flipped = q * np.where(np.arange(8) % 2, -1.0, 1.0)[:, None]
    tr2 = slerp.Track(times, flipped, "rotation_spline")
    t = np.linspace(times[0], times[-1], 101)
    np.testing.assert_array_equal(tr(t), tr2(t))
    np.testing.assert_array_equal(tr(times), tr.rotations)


def test_tangents_refused():
    times, rots = _walk(3, 6, 0.5, 1.5)
    q = rots.as_quat()
    with pytest.raises(slerp.errors.InvalidArgumentError, match="cubicspline"):
        slerp.Track(times, q, "rotation_spline", in_tangents=q, out_tangents=q)
