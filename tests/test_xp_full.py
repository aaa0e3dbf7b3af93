"""The exhaustive array-API sweep (make test-xp-full; skipped in make test, whose lean set
is tests/test_xp.py): every function alone in every namespace, eager JAX against numpy,
jit and vmap per function, gradients of order 2 per function, PyTorch."""

from __future__ import annotations

import os

import numpy as np
import pytest

import slerp
from xp_cases import (
    _STRICT_ARRAY,
    BAD,
    CASES,
    GRAD,
    JIT,
    NAMESPACES,
    ORDER2,
    _close,
    _cmu_pose,
    _fn,
    _np,
    _pairs,
    _to,
    check_grads,
    jax,
    jnp,
    torch,
)

pytestmark = [
    pytest.mark.xp_full,
    pytest.mark.skipif(
        not os.environ.get("SLERP_XP_FULL"),
        reason="the exhaustive array-API sweep: run `make test-xp-full` (SLERP_XP_FULL=1)",
    ),
]


@pytest.mark.parametrize("xp_name", NAMESPACES)
@pytest.mark.parametrize("name", sorted(CASES))
def test_same_values_as_numpy_float64(name: str, xp_name: str) -> None:
    args, kw = CASES[name]
    f = _fn(name)
    ref = f(*args, **kw)
    got = f(*(_to(xp_name, a) for a in args), **kw)
    first = got[0] if isinstance(got, tuple) else got
    want = {"jax": jax.Array, "strict": _STRICT_ARRAY}.get(xp_name) or torch.Tensor  # type: ignore[union-attr]
    assert isinstance(first, want)
    assert str(first.dtype).endswith("float64")
    tol = 1e-9 if name == "from_matrix" else 1e-12  # eigenvectors of a perturbed matrix
    _close(got, ref, tol)


@pytest.mark.parametrize("name", ["slerp", "nlerp", "multiply", "as_matrix", "from_6d", "rotate"])
def test_same_values_as_numpy_float32(name: str) -> None:
    args, kw = CASES[name]
    args32 = tuple(a.astype(np.float32) if isinstance(a, np.ndarray) else a for a in args)
    f = _fn(name)
    ref = f(*args32, **kw)
    got = f(*(_to("jax", a, jnp.float32) for a in args32), **kw)
    assert got.dtype == jnp.float32
    _close(got, ref, 2e-6)


@pytest.mark.parametrize("name", sorted(BAD))
def test_eager_errors_as_numpy_and_nan_under_jit(name: str) -> None:
    args, kw = BAD[name]
    f = _fn(name.split("_anti")[0])
    with pytest.raises(slerp.SlerpError) as ref:
        f(*args, **kw)
    for xp_name in ("jax", "strict"):
        with pytest.raises(type(ref.value)) as got:
            f(*(_to(xp_name, a) for a in args), **kw)
        assert str(got.value) == str(ref.value)
    jitted = jax.jit(lambda *a: f(*a, **kw))
    out = np.asarray(jitted(*(_to("jax", a) for a in args)))
    assert np.isnan(out).any()


# --- jit, vmap, gradients -------------------------------------------------------------------


@pytest.mark.parametrize("name", JIT)
def test_jit_equals_eager_and_vmap(name: str) -> None:
    args, kw = CASES[name]
    f = _fn(name)
    arrays = [i for i, a in enumerate(args) if isinstance(a, np.ndarray)]
    ja = [_to("jax", a) for a in args]

    def g(*arr):  # type: ignore[no-untyped-def]
        full = list(ja)
        for i, a in zip(arrays, arr):
            full[i] = a
        return f(*full, **kw)

    arr = [ja[i] for i in arrays]
    eager = np.asarray(g(*arr))
    jitted = np.asarray(jax.jit(g)(*arr))
    # XLA contracts a*b + c into FMAs under jit (eager rounds each op): a few ulps of the
    # unit scale of these results, not 1 ulp of each component
    np.testing.assert_allclose(jitted, eager, rtol=0, atol=8 * np.finfo(np.float64).eps)
    if name != "unflip":  # unflip runs along the batch axis: vmap over another axis below
        vm = np.asarray(jax.vmap(g)(*arr))
        np.testing.assert_allclose(vm, eager, rtol=0, atol=8 * np.finfo(np.float64).eps)
    else:
        vm = np.asarray(jax.vmap(g, in_axes=1, out_axes=1)(*arr))
        np.testing.assert_allclose(vm, eager, rtol=0, atol=8 * np.finfo(np.float64).eps)


@pytest.mark.parametrize("name", ["slerp", "nlerp"])
@pytest.mark.parametrize("path", ["short", "oriented"])
def test_gradients_of_interpolators(name: str, path: str) -> None:
    """check_grads order 2, forward and reverse, at every edge point at once (one batch:
    one compile per function and path): random, Ω = 0, Ω = 0 extrapolated, both sides of the
    hemisphere switch (short path), or random and near π (oriented path)."""
    cases = [c for c in _pairs() if (c[4] == "oriented") == (path == "oriented")]
    if path == "oriented":
        cases = [_pairs()[0], *cases]
    q0 = jnp.asarray(np.stack([c[1] for c in cases]))
    q1 = jnp.asarray(np.stack([c[2] for c in cases]))
    t = jnp.asarray([c[3] for c in cases])
    f = _fn(name)
    n = slerp.normalize  # finite differences leave the unit sphere: go through normalisation
    check_grads(
        jax.jit(lambda a, b, s: f(n(a), n(b), s, path)),
        (q0, q1, t),
        order=2,
        modes=("fwd", "rev"),
        atol=1e-5,
        rtol=1e-5,
        eps=1e-6 if path == "oriented" else None,  # steep near π: a finer difference
    )


@pytest.mark.parametrize("name", sorted(GRAD))
def test_gradients(name: str) -> None:
    f, args = GRAD[name]
    order = 2 if name in ORDER2 else 1
    check_grads(
        jax.jit(f),
        tuple(jnp.asarray(a) for a in args),
        order=order,
        modes=("fwd", "rev"),
        atol=1e-5,
        rtol=1e-5,
    )


# --- Pose and forward kinematics -------------------------------------------------------------


@pytest.mark.parametrize("xp_name", NAMESPACES)
def test_forward_kinematics_same_values_as_numpy(xp_name: str) -> None:
    sk, pose = _cmu_pose()
    ref_r, ref_p = slerp.forward_kinematics(sk, pose)
    ref_m = slerp.forward_kinematics(sk, pose, matrices=True)
    xpose = slerp.Pose(*(_to(xp_name, a) for a in (pose.rotations, pose.translations, pose.scales)))
    r, p = slerp.forward_kinematics(sk, xpose)
    scale = np.abs(ref_p).max()
    np.testing.assert_allclose(_np(r), ref_r, rtol=0, atol=1e-12)
    np.testing.assert_allclose(_np(p), ref_p, rtol=0, atol=1e-12 * scale)
    m = slerp.forward_kinematics(sk, xpose, matrices=True)
    np.testing.assert_allclose(_np(m), ref_m, rtol=0, atol=1e-12 * scale)


def test_forward_kinematics_jit_vmap_grad_and_errors() -> None:
    sk, pose = _cmu_pose(4)
    arrs = [jnp.asarray(a) for a in (pose.rotations, pose.translations, pose.scales)]

    def pos(r, t, s):  # type: ignore[no-untyped-def]
        return slerp.forward_kinematics(sk, slerp.Pose(slerp.normalize(r), t, s))[1]

    eager = np.asarray(pos(*arrs))
    np.testing.assert_allclose(np.asarray(jax.jit(pos)(*arrs)), eager, atol=1e-12)
    np.testing.assert_allclose(np.asarray(jax.vmap(pos)(*arrs)), eager, atol=1e-12)
    one = [a[0] for a in arrs]
    check_grads(
        jax.jit(lambda r: pos(r, one[1], one[2])), (one[0],), order=1, modes=("rev",), atol=1e-5
    )
    bad = pose.rotations.copy()
    bad[2, 5] *= 2.0
    with pytest.raises(slerp.NotUnitError) as ref:
        slerp.forward_kinematics(sk, slerp.Pose(bad, pose.translations, pose.scales))
    with pytest.raises(slerp.NotUnitError) as got:
        slerp.forward_kinematics(sk, slerp.Pose(jnp.asarray(bad), arrs[1], arrs[2]))
    assert str(got.value) == str(ref.value)
    nan = jax.jit(lambda r: slerp.forward_kinematics(sk, slerp.Pose(r, arrs[1], arrs[2]))[0])
    assert np.isnan(np.asarray(nan(jnp.asarray(bad)))[2, 5]).all()


@pytest.mark.parametrize("ext", ["error", "extend", "cycle"])
def test_track_every_method_under_jit(ext: str) -> None:
    from test_xp import track_check

    track_check(ext, jit=True)
