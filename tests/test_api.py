"""The array contract: broadcasting, dtypes, no mutation, new arrays, the public surface."""

from __future__ import annotations

import numpy as np
import pytest

import slerp
from conftest import random_unit

RNG = np.random.default_rng(0)
Q0 = random_unit(RNG, (3, 1))
Q1 = random_unit(RNG, (5,))


def test_broadcasting_matches_elementwise_loop():
    t = np.linspace(0, 1, 5)
    r = slerp.slerp(Q0, Q1, t)  # (3, 1, 4) x (5, 4) x (5,) -> (3, 5, 4)
    assert r.shape == (3, 5, 4)
    for i in range(3):
        for j in range(5):
            assert np.array_equal(r[i, j], slerp.slerp(Q0[i, 0], Q1[j], t[j]))


def test_t_broadcasts_too():
    t = np.linspace(0, 1, 7)[:, None]  # (7, 1) against (5,)
    assert slerp.slerp(Q1[0], Q1, t).shape == (7, 5, 4)
    assert slerp.slerp(Q1[0], Q1[1], 0.5).shape == (4,)


@pytest.mark.parametrize(
    "fn",
    [
        lambda dt: slerp.slerp(Q1.astype(dt), Q1[::-1].astype(dt), 0.3),
        lambda dt: slerp.nlerp(Q1.astype(dt), Q1[::-1].astype(dt), 0.3),
        lambda dt: slerp.lerp(Q1.astype(dt), Q1[::-1].astype(dt), 0.3),
        lambda dt: slerp.multiply(Q1.astype(dt), Q1.astype(dt)),
        lambda dt: slerp.normalize(Q1.astype(dt)),
        lambda dt: slerp.power(Q1.astype(dt), 0.5),
        lambda dt: slerp.dot(Q1.astype(dt), Q1.astype(dt)),
        lambda dt: slerp.as_matrix(Q1.astype(dt)),
        lambda dt: slerp.from_euler("xyz", np.zeros((2, 3), dt)),
        lambda dt: slerp.slerp_nd(np.eye(3, dtype=dt)[0], np.eye(3, dtype=dt)[1], 0.5),
    ],
)
def test_float32_stays_float32_float64_stays_float64(fn):
    assert fn(np.float32).dtype == np.float32
    assert fn(np.float64).dtype == np.float64


def test_other_numeric_becomes_float64():
    assert slerp.slerp([0, 0, 0, 1], [0, 0, 1, 0], 0.5).dtype == np.float64
    assert slerp.normalize(np.array([0, 0, 0, 2], dtype=np.int32)).dtype == np.float64
    # mixing float32 with float64 gives float64; a Python float does not widen float32
    assert slerp.slerp(Q1.astype(np.float32), Q1.astype(np.float64), 0.5).dtype == np.float64
    assert (
        slerp.slerp(Q1.astype(np.float32), Q1.astype(np.float32), np.float64(0.5)).dtype
        == np.float64
    )
    assert slerp.slerp(Q1.astype(np.float32), Q1.astype(np.float32), 0.5).dtype == np.float32


def test_inputs_not_mutated_and_outputs_new():
    a = Q1.copy()
    b = Q1[::-1].copy()
    t = np.linspace(0, 1, 5)
    copies = [a.copy(), b.copy(), t.copy()]
    slerp.slerp(a, b, t)
    for x, c in zip((a, b, t), copies):
        assert np.array_equal(x, c)
    r0 = slerp.slerp(a, b, 0.0)
    assert not np.shares_memory(r0, a)
    n = slerp.normalize(a)
    assert not np.shares_memory(n, a)


def test_non_contiguous_inputs():
    big = random_unit(np.random.default_rng(1), 6)
    view = big[::2]  # strided
    assert np.array_equal(slerp.slerp(view, Q1[:3], 0.5), slerp.slerp(view.copy(), Q1[:3], 0.5))
    fortran = np.asfortranarray(big)
    assert np.array_equal(slerp.normalize(fortran), slerp.normalize(big))


def test_zero_d_results_are_numpy_scalars():
    d = slerp.dot(Q1[0], Q1[1])
    assert isinstance(d, np.floating)
    assert isinstance(slerp.angle_between(Q1[0], Q1[1]), np.floating)


def test_public_surface():
    expected = {
        "multiply", "conjugate", "inverse", "normalize", "dot", "exp", "log", "power",
        "angle_between", "canonical", "unflip", "from_euler", "as_euler", "from_matrix",
        "as_matrix", "from_axis_angle", "as_axis_angle", "from_rotvec", "as_rotvec",
        "from_wxyz", "as_wxyz", "from_scipy", "to_scipy", "lin_euler", "lin_mat", "lerp",
        "nlerp", "slerp", "slerp_nd",
    }  # fmt: skip
    assert expected <= set(slerp.__all__)
    for name in slerp.__all__:
        assert getattr(slerp, name) is not None
    from slerp.compat import glm

    assert callable(glm.mix) and callable(glm.slerp) and callable(glm.lerp)


def test_out_argument():
    rng = np.random.default_rng(5)
    q0, q1 = random_unit(rng, 6), random_unit(rng, 6)
    t = np.linspace(0, 1, 6)
    for fn in (slerp.slerp, slerp.nlerp, slerp.lerp):
        out = np.empty((6, 4))
        r = fn(q0, q1, t, out=out)
        assert r is out
        assert np.array_equal(out, fn(q0, q1, t))
    with pytest.raises(
        slerp.InvalidArgumentError, match=r"out must have shape \(6, 4\) and dtype float64"
    ):
        slerp.slerp(q0, q1, t, out=np.empty((6, 4), np.float32))
    with pytest.raises(slerp.InvalidArgumentError, match="must not share memory"):
        slerp.slerp(q0, q1, t, out=q0)
    with pytest.raises(slerp.InvalidArgumentError, match="C-contiguous"):
        slerp.slerp(q0, q1, t, out=np.empty((4, 6)).T)
    with pytest.raises(TypeError, match="out must be a numpy array"):
        slerp.slerp(q0, q1, t, out=[0.0] * 24)
