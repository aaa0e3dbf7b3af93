"""slerp.compat.glm (mix, slerp, lerp) against PyGLM: glm.quat (float32), glm.dquat (float64).

Tolerances are a few ulps: float32 rtol = atol = 4 * 1.2e-7, float64 4e-16 * max(1, |q|).
Worst observed difference from PyGLM 2.8.3 (Linux x86-64) over every comparison in this file
(~7300 float32 and ~6800 float64 results: random pairs with positive and negative dot,
near-equal pairs on both sides of GLM's threshold, extrapolation): 0.0, bit-identical in both
precisions. (A numpy re-implementation with numpy's own float32 sin/acos misses by > 4 ulps on
long-way mixes, so the tolerance is not loose.)
"""

from __future__ import annotations

import numpy as np
import pytest
from pyglm import glm

import slerp
from slerp.compat import glm as sg

DTYPES = [np.float32, np.float64]
GLM_QUAT = {np.float32: glm.quat, np.float64: glm.dquat}
FUNCS = ["mix", "slerp", "lerp"]


def units(rng, n, dt):
    q = rng.normal(size=(n, 4))
    return (q / np.linalg.norm(q, axis=-1, keepdims=True)).astype(dt)


def to_glm(q, dt):
    return GLM_QUAT[dt](float(q[3]), float(q[0]), float(q[1]), float(q[2]))  # quat(w, x, y, z)


def glm_ref(name, x, y, a, dt):
    """PyGLM's answer item by item, as (x, y, z, w) arrays of dtype dt."""
    f = getattr(glm, name)
    out = [f(to_glm(p, dt), to_glm(q, dt), float(s)) for p, q, s in zip(x, y, a, strict=True)]
    return np.array([[g.x, g.y, g.z, g.w] for g in out], dtype=dt)


def glm_dot(x, y, dt):
    return np.array([glm.dot(to_glm(p, dt), to_glm(q, dt)) for p, q in zip(x, y, strict=True)], dt)


def assert_matches_glm(ours, ref, dt):
    assert ours.dtype == dt
    if dt == np.float32:
        np.testing.assert_allclose(ours, ref, rtol=4 * 1.2e-7, atol=4 * 1.2e-7)
    else:
        scale = np.maximum(1.0, np.abs(ref).max(axis=-1, keepdims=True))
        assert np.all(np.abs(ours - ref) <= 4e-16 * scale), np.abs(ours - ref).max()


def linear_blend(x, y, a, dt):
    """GLM's component-wise mix x (1 - a) + y a, in numpy arithmetic of dtype dt."""
    a = np.asarray(a, dt)[..., None]
    return x * (dt(1) - a) + y * a


@pytest.mark.parametrize("sign", ["positive_dot", "negative_dot"])
@pytest.mark.parametrize("name", FUNCS)
@pytest.mark.parametrize("dt", DTYPES)
def test_matches_glm_random_pairs(dt, name, sign):
    rng = np.random.default_rng(FUNCS.index(name) + 10 * (sign == "negative_dot"))
    x, y = units(rng, 500, dt), units(rng, 500, dt)
    flip = (np.sum(x.astype(np.float64) * y, axis=-1) < 0) != (sign == "negative_dot")
    y[flip] = -y[flip]
    a = rng.uniform(0, 1, 500).astype(dt)
    a[:3] = [0, 1, 0.5]
    ours = getattr(sg, name)(x, y, a)
    assert ours.shape == (500, 4)
    assert_matches_glm(ours, glm_ref(name, x, y, a, dt), dt)


@pytest.mark.parametrize("name", ["mix", "slerp"])
@pytest.mark.parametrize("dt", DTYPES)
def test_mix_slerp_extrapolation_match_glm(dt, name):
    # PyGLM's mix and slerp accept any a (only lerp asserts 0 <= a <= 1)
    rng = np.random.default_rng(3)
    x, y = units(rng, 300, dt), units(rng, 300, dt)
    a = rng.uniform(-2, 3, 300).astype(dt)
    assert_matches_glm(getattr(sg, name)(x, y, a), glm_ref(name, x, y, a, dt), dt)


def test_mix_and_slerp_directions():
    # dot < 0: mix keeps y (the long way), slerp negates it; both equal GLM's
    x = np.array([0, 0, 0, 1.0])
    y = np.array([0, 0, np.sin(2.0), np.cos(2.0)])  # dot = cos 2 < 0
    np.testing.assert_array_equal(sg.slerp(x, y, 0.3), sg.mix(x, -y, 0.3))
    np.testing.assert_allclose(sg.mix(x, y, 0.5), [0, 0, np.sin(1.0), np.cos(1.0)], atol=1e-15)
    np.testing.assert_allclose(
        sg.slerp(x, y, 0.5), [0, 0, -np.sin(np.pi / 2 - 1), np.cos(np.pi / 2 - 1)], atol=1e-15
    )


@pytest.mark.parametrize("name", ["mix", "slerp"])
@pytest.mark.parametrize("dt", DTYPES)
def test_nearly_equal_takes_glm_linear_branch(dt, name):
    # pairs straddling GLM's switch cos(theta) > 1 - eps, i.e. theta ~ sqrt(2 eps)
    rng = np.random.default_rng(4)
    n, eps = 1500, np.finfo(dt).eps
    x = units(rng, n, np.float64)
    d = rng.normal(size=(n, 4))
    d -= np.sum(d * x, axis=-1, keepdims=True) * x
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    delta = np.sqrt(2 * eps) * np.exp(rng.uniform(np.log(0.3), np.log(3), (n, 1)))
    y = x + delta * d
    y /= np.linalg.norm(y, axis=-1, keepdims=True)
    x, y = x.astype(dt), y.astype(dt)
    if name == "slerp":
        y[::2] = -y[::2]  # slerp negates y first: the same branch by |dot|
    a = rng.uniform(-4, 5, n).astype(dt)  # wide a: the two branches differ by many ulps
    dots = glm_dot(x, y, dt)
    linear = (np.abs(dots) if name == "slerp" else dots) > dt(1) - dt(eps)
    assert 0.2 < linear.mean() < 0.8  # both branches are exercised
    ours = getattr(sg, name)(x, y, a)
    assert_matches_glm(ours, glm_ref(name, x, y, a, dt), dt)
    z = np.where((dots < 0)[:, None], -y, y) if name == "slerp" else y
    blend = linear_blend(x, z, a, dt)
    np.testing.assert_array_equal(ours[linear], blend[linear])  # exactly GLM's linear branch
    # not normalised there (GLM's choice): for |a| > 1 the blend's norm leaves 1 visibly
    assert np.abs(np.linalg.norm(ours[linear].astype(np.float64), axis=-1) - 1).max() > 10 * eps
    assert np.mean(np.any(ours[~linear] != blend[~linear], axis=-1)) > 0.9  # the sin branch


@pytest.mark.parametrize("dt", DTYPES)
def test_glm_branch_threshold_exact(dt):
    # cos(theta) = 1 - eps exactly: not > 1 - eps, so the sin formula; one ulp nearer 1: linear
    eps = np.finfo(dt).eps
    x = np.array([0, 0, 0, 1], dt)
    for c, is_linear in [(dt(1) - dt(eps), False), (dt(1) - dt(eps) / 2, True)]:
        y = np.array([np.sqrt(dt(1) - c * c), 0, 0, c], dt)
        assert glm.dot(to_glm(x, dt), to_glm(y, dt)) == c
        for name in ["mix", "slerp"]:
            for a in [dt(0.5), dt(4.0)]:
                ours = getattr(sg, name)(x, y, a)
                assert_matches_glm(ours[None], glm_ref(name, [x], [y], [a], dt), dt)
                assert np.array_equal(ours, linear_blend(x, y, a, dt)) == is_linear, (c, name, a)


@pytest.mark.parametrize("dt", DTYPES)
def test_lerp_outside_unit_interval(dt):
    # GLM asserts 0 <= a <= 1 in lerp (PyGLM raises AssertionError); ours computes the formula
    x, y = units(np.random.default_rng(5), 2, dt)
    for a in [dt(-0.5), dt(1.5), dt(7.0)]:
        with pytest.raises(AssertionError):
            glm.lerp(to_glm(x, dt), to_glm(y, dt), float(a))
        ours = sg.lerp(x, y, a)
        assert ours.dtype == dt
        np.testing.assert_array_equal(ours, linear_blend(x, y, a, dt))


def test_float32_computed_in_float32_arithmetic():
    # as GLM's quat: float32 arithmetic (acos, sin in float32), not float64 rounded at the end
    rng = np.random.default_rng(6)
    x, y = units(rng, 500, np.float32), units(rng, 500, np.float32)
    a = rng.uniform(0, 1, 500).astype(np.float32)
    ours = sg.mix(x, y, a)
    assert_matches_glm(ours, glm_ref("mix", x, y, a, np.float32), np.float32)
    via64 = sg.mix(x.astype(np.float64), y.astype(np.float64), a.astype(np.float64))
    assert np.any(ours != via64.astype(np.float32))
    np.testing.assert_allclose(ours, via64, atol=1e-5)


@pytest.mark.parametrize("dt", DTYPES)
def test_slerp_antipodal_takes_linear_branch(dt):
    # slerp negates y = -x: cos = |x|^2 > 1 - eps, the linear branch, giving x back
    x = units(np.random.default_rng(7), 200, dt)
    a = np.linspace(0, 1, 200, dtype=dt)
    ours = sg.slerp(x, -x, a)
    assert_matches_glm(ours, glm_ref("slerp", x, -x, a, dt), dt)
    np.testing.assert_allclose(ours, x, rtol=0, atol=4 * np.finfo(dt).eps)


@pytest.mark.parametrize("dt", DTYPES)
@pytest.mark.parametrize("q", [[0, 0, 0, 1.0], [1.0, 0, 0, 0], [0.6, 0, 0, 0.8]])
def test_mix_antipodal_raises(dt, q):
    x = np.array(q, dt)
    with pytest.raises(slerp.DegenerateError, match="antipodal"):
        sg.mix(x, -x, dt(0.3))


@pytest.mark.parametrize("dt", DTYPES)
def test_mix_antipodal_nonfinite_raises(dt):
    # antipodal pairs whose dot rounds below -1: GLM's acos gives NaN (PyGLM returns NaN), we
    # raise, naming the first such item of y
    x = units(np.random.default_rng(8), 400, dt)
    dots = glm_dot(x, -x, dt)
    j = int(np.argmax(dots < -1))
    assert dots[j] < -1
    assert np.isnan(glm_ref("mix", x[j : j + 1], -x[j : j + 1], [0.3], dt)).all()
    # the first item past the mirror of GLM's own cutoff (dot < -1 + eps) is the one named
    k = int(np.argmax(dots < -1 + np.finfo(dt).eps))
    with pytest.raises(slerp.DegenerateError, match=rf"^y\[{k}\] is \(nearly\) antipodal"):
        sg.mix(x, -x, dt(0.3))


def test_dtypes_and_broadcasting():
    x = np.array([0, 0, 0, 1], np.float32)
    y = units(np.random.default_rng(9), 6, np.float32).reshape(2, 3, 4)
    assert sg.mix(x, y, np.float32(0.5)).dtype == np.float32
    assert sg.mix(x, y, 0.5).dtype == np.float32  # a Python float does not promote
    assert sg.slerp(x.astype(np.float64), y, np.float32(0.5)).dtype == np.float64
    out = sg.lerp(x, y, np.linspace(0, 1, 3, dtype=np.float32))
    assert out.shape == (2, 3, 4)
    np.testing.assert_array_equal(out[:, 0], np.broadcast_to(x, (2, 4)))
    y0 = y.copy()
    sg.mix(x, y, 0.25)
    np.testing.assert_array_equal(y, y0)  # inputs not mutated
    with pytest.raises(slerp.NonFiniteError, match=r"^x "):
        sg.mix([np.nan, 0, 0, 1], y, 0.5)
