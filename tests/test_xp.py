"""The array-API path (slerp._xp), the lean set make test runs (one jit compile per family,
small arrays; the exhaustive sweep, every function alone, is tests/test_xp_full.py, run by
make test-xp-full): numpy vs array-api-strict vs JAX (and PyTorch when installed) on the same
inputs; gradients against finite differences (JAX's check_grads, forward and reverse; order
2 for the interpolators) at the edge points and a few random ones; jit and vmap; errors."""

from __future__ import annotations

import subprocess
import sys
from typing import Any

import numpy as np
import pytest
from xp_cases import (
    _STRICT_ARRAY,
    BAD,
    CASES,
    GRAD,
    _close,
    _fn,
    _np,
    _pairs,
    _to,
    check_grads,
    jax,
    jnp,
    needs_torch,
    torch,
    xs,
)

import slerp

#: the public functions by family (the CASES names): one jit compile and one vmap per family
FAMILIES = {
    "algebra": [
        "multiply", "dot", "angle_between", "conjugate", "inverse", "normalize", "exp", "log",
        "power", "canonical", "unflip",
    ],
    "convert": [
        "as_matrix", "as_matrix_h", "from_matrix", "as_rotvec", "from_rotvec", "as_axis_angle",
        "from_axis_angle", "from_euler", "from_euler_x", "as_wxyz", "from_wxyz", "as_6d",
        "as_6d_rows", "from_6d", "from_6d_inter",
    ],
    "interp": ["slerp", "slerp_oriented", "nlerp", "lerp", "slerp_nd"],
    "vectors": ["rotate", "rotate_inv", "magnitude"],
}  # fmt: skip
#: unflip runs along the batch axis: not vmapped over it (test_xp_full vmaps another axis)
NO_VMAP = {"unflip"}


def _tol(name: str) -> float:
    return 1e-9 if name == "from_matrix" else 1e-12  # eigenvectors of a perturbed matrix


def test_every_case_is_in_a_family() -> None:
    assert sorted(n for f in FAMILIES.values() for n in f) == sorted(CASES)


def _family(names: list[str], conv: Any) -> tuple[Any, list[Any]]:
    """One function of every array argument of the family's cases (``conv`` applied), and
    those arguments: ``g(*arrays) -> {name: result}``."""
    slots: list[tuple[str, list[int | None]]] = []
    arrays: list[Any] = []
    for name in names:
        args, _ = CASES[name]
        idx: list[int | None] = []
        for a in args:
            if isinstance(a, np.ndarray):
                idx.append(len(arrays))
                arrays.append(conv(a))
            else:
                idx.append(None)
        slots.append((name, idx))

    def g(*arr: Any) -> dict[str, Any]:
        out = {}
        for name, idx in slots:
            args, kw = CASES[name]
            full = [a if i is None else arr[i] for a, i in zip(args, idx)]
            out[name] = _fn(name)(*full, **kw)
        return out

    return g, arrays


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_family_same_values_strict_and_jax_jit_vmap(family: str) -> None:
    """numpy vs array-api-strict (eager) vs JAX (the family under one jit, and one vmap of
    it), float64: ≤ 1e-12; output namespace and dtype the input's."""
    names = FAMILIES[family]
    ref = {n: _fn(n)(*CASES[n][0], **CASES[n][1]) for n in names}
    g, arrs = _family(names, lambda a: _to("strict", a))
    for n, got in g(*arrs).items():
        first = got[0] if isinstance(got, tuple) else got
        assert isinstance(first, _STRICT_ARRAY), n
        _close(got, ref[n], _tol(n))
    g, arrs = _family(names, lambda a: _to("jax", a))
    jitted = jax.jit(g)(*arrs)
    for n, got in jitted.items():
        first = got[0] if isinstance(got, tuple) else got
        assert isinstance(first, jax.Array) and first.dtype == jnp.float64, n
        _close(got, ref[n], _tol(n))
    vnames = [n for n in names if n not in NO_VMAP]
    gv, varrs = _family(vnames, lambda a: _to("jax", a))
    vm = jax.vmap(gv)(*varrs)
    eps8 = 8 * np.finfo(np.float64).eps  # XLA's FMA contraction under jit: a few ulps
    for n in vnames:
        _close(vm[n], jitted[n], eps8 if n != "from_matrix" else 1e-12)


@needs_torch
@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_family_same_values_torch(family: str) -> None:
    names = FAMILIES[family]
    g, arrs = _family(names, lambda a: _to("torch", a))
    for n, got in g(*arrs).items():
        first = got[0] if isinstance(got, tuple) else got
        assert isinstance(first, torch.Tensor) and first.dtype == torch.float64, n  # type: ignore[union-attr]
        _close(got, _fn(n)(*CASES[n][0], **CASES[n][1]), _tol(n))


def test_float32_under_one_jit() -> None:
    names = ["slerp", "nlerp", "multiply", "as_matrix", "from_6d", "rotate"]
    g, arrs = _family(names, lambda a: _to("jax", a.astype(np.float32), jnp.float32))
    got = jax.jit(g)(*arrs)
    for n in names:
        args, kw = CASES[n]
        ref = _fn(n)(*(a.astype(np.float32) if isinstance(a, np.ndarray) else a for a in args), **kw)
        assert got[n].dtype == jnp.float32
        _close(got[n], ref, 2e-6)


def test_import_slerp_imports_no_array_library() -> None:
    code = (
        "import sys, slerp, numpy as np; slerp.slerp(np.array([0,0,0,1.]), [0,0,0,1.], 0.5); "
        "slerp.exp(np.zeros(4)); "
        "bad = [m for m in ('jax', 'torch', 'array_api_compat', 'array_api_strict') "
        "if m in sys.modules]; assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_two_namespaces_is_an_error_naming_both() -> None:
    q = slerp.random(3, rng=1)
    with pytest.raises(TypeError, match=r"array_api_strict, jax"):
        slerp.slerp(jnp.asarray(q), xs.asarray(q), 0.5)
    with pytest.raises(TypeError, match=r"jax, numpy"):
        slerp.multiply(q, jnp.asarray(q))
    with pytest.raises(TypeError, match=r"jax, numpy"):  # the small-call path declines first
        slerp.slerp(q[0], q[1], jnp.asarray(0.5))
    with pytest.raises(TypeError, match=r"jax, numpy"):
        slerp.lerp(q, jnp.asarray(q), 0.5)


def test_scalars_and_lists_mix_with_any_namespace() -> None:
    q = jnp.asarray(slerp.random(3, rng=2), dtype=jnp.float32)
    r = slerp.slerp(q, [0, 0, 0, 1.0], 0.25)
    assert isinstance(r, jax.Array) and r.dtype == jnp.float32 and r.shape == (3, 4)
    s = slerp.slerp(xs.asarray(np.asarray(q, dtype=np.float64)), [0, 0, 0, 1.0], np.float64(0.25))
    assert isinstance(s, _STRICT_ARRAY)
    np.testing.assert_allclose(_np(s), np.asarray(r), atol=2e-6)


def test_functions_without_an_xp_version_refuse_by_name() -> None:
    with pytest.raises(TypeError, match="as_euler takes numpy arrays only.*jax"):
        slerp.as_euler(jnp.asarray(slerp.random(2, rng=3)), "XYZ")


def test_eager_errors_as_numpy_and_nan_under_one_jit() -> None:
    jitted: dict[str, Any] = {}
    for name, (args, kw) in sorted(BAD.items()):
        f = _fn(name.split("_anti")[0])
        with pytest.raises(slerp.SlerpError) as ref:
            f(*args, **kw)
        for xp_name in ("jax", "strict"):
            with pytest.raises(type(ref.value)) as got:
                f(*(_to(xp_name, a) for a in args), **kw)
            assert str(got.value) == str(ref.value), (name, xp_name)
        jitted[name] = (f, [_to("jax", a) for a in args], kw)

    def all_bad(arrs: dict[str, Any]) -> dict[str, Any]:
        return {n: jitted[n][0](*a, **jitted[n][2]) for n, a in arrs.items()}

    out = jax.jit(all_bad)({n: v[1] for n, v in jitted.items()})
    for n, o in out.items():
        assert np.isnan(np.asarray(o)).any(), n


# --- gradients --------------------------------------------------------------------------------


def test_gradients_of_interpolators_order_2_at_the_edge_points() -> None:
    """check_grads order 2, forward and reverse, slerp and nlerp on both paths under one jit:
    random, Ω = 0, Ω = 0 extrapolated, both sides of the hemisphere switch (q0·q1 = ±1e-3,
    short path), near π (oriented path)."""
    pairs = _pairs()
    short = [c for c in pairs if c[4] == "short"]
    orient = [pairs[0], *(c for c in pairs if c[4] == "oriented")]

    def stack(cs: list[Any]) -> tuple[Any, Any, Any]:
        return (
            jnp.asarray(np.stack([c[1] for c in cs])),
            jnp.asarray(np.stack([c[2] for c in cs])),
            jnp.asarray([c[3] for c in cs]),
        )

    n = slerp.normalize  # finite differences leave the unit sphere: go through normalisation

    def f(a: Any, b: Any, s: Any, c: Any, d: Any, u: Any) -> Any:
        return (
            slerp.slerp(n(a), n(b), s),
            slerp.nlerp(n(a), n(b), s),
            slerp.slerp(n(c), n(d), u, "oriented"),
            slerp.nlerp(n(c), n(d), u, "oriented"),
        )

    check_grads(
        jax.jit(f), (*stack(short), *stack(orient)), order=2, modes=("fwd", "rev"),
        atol=1e-5, rtol=1e-5, eps=1e-6,
    )  # fmt: skip


def test_gradients_of_the_other_functions_order_1() -> None:
    """check_grads order 1, forward and reverse, of every GRAD case (identity, zero angle,
    random) under one jit (test_xp_full: order 2 per function)."""
    names = sorted(GRAD)
    args = [tuple(jnp.asarray(a) for a in GRAD[n][1]) for n in names]

    def f(*arg: Any) -> Any:
        return tuple(GRAD[n][0](*a) for n, a in zip(names, arg))

    check_grads(jax.jit(f), tuple(args), order=1, modes=("fwd", "rev"), atol=1e-5, rtol=1e-5)


def test_geodesic_distance_gradient_finite_at_zero() -> None:
    q = jnp.asarray(slerp.from_axis_angle([1, 2, 3], 0.4))
    g = jax.grad(lambda a, b: slerp.angle_between(a, b), argnums=(0, 1))(q, q)
    assert all(np.all(np.isfinite(np.asarray(x))) for x in g)
    np.testing.assert_array_equal(np.asarray(g[0]), 0.0)  # the subgradient 0 at distance 0


@needs_torch
def test_torch_gradcheck_slerp_and_6d() -> None:
    assert torch is not None
    q0 = torch.tensor(slerp.random(3, rng=7), dtype=torch.float64, requires_grad=True)
    q1 = torch.tensor(slerp.random(3, rng=8), dtype=torch.float64, requires_grad=True)
    t = torch.tensor([0.2, 0.5, 1.3], dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(lambda a, b, s: slerp.slerp(a, b, s), (q0, q1, t))
    assert torch.autograd.gradgradcheck(lambda a, b, s: slerp.slerp(a, b, s), (q0, q1, t))
    d = torch.randn(4, 6, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(lambda x: slerp.from_6d(x), (d,))
    eq = q0.detach().clone().requires_grad_(True)
    assert torch.autograd.gradcheck(lambda a, b: slerp.slerp(a, b, 0.3), (eq, eq.detach().clone()))


# --- 6D ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("layout", ["columns", "rows", "interleaved"])
def test_6d_round_trip_every_layout(layout: str) -> None:
    q = slerp.canonical(slerp.random(200, rng=5))
    for conv in (lambda a: a, jnp.asarray, xs.asarray):
        d = slerp.as_6d(conv(q), layout=layout)
        back = slerp.from_6d(d, layout=layout)
        np.testing.assert_allclose(_np(back), q, rtol=0, atol=1e-12)


def test_6d_layouts_are_the_documented_ones() -> None:
    q = slerp.random(20, rng=6)
    m = slerp.as_matrix(q)
    # pytorch3d: matrix_to_rotation_6d(matrix) = matrix[..., :2, :].reshape(..., 6)
    np.testing.assert_array_equal(slerp.as_6d(q, layout="rows"), m[..., :2, :].reshape(-1, 6))
    np.testing.assert_array_equal(slerp.as_6d(q, layout="interleaved"), m[..., :2].reshape(-1, 6))
    cols = np.concatenate([m[..., :, 0], m[..., :, 1]], axis=-1)  # Zhou et al.
    np.testing.assert_array_equal(slerp.as_6d(q), cols)


def test_6d_rank_deficient_documented_result() -> None:
    quarter_x = np.array([np.sqrt(0.5), 0, 0, np.sqrt(0.5)])
    for d in ([0.0] * 6, [0, 0, 0, 1.0, 0, 0], [2.0, 0, 0, -3.0, 0, 0]):
        for conv in (np.asarray, jnp.asarray, xs.asarray):
            np.testing.assert_allclose(
                _np(slerp.from_6d(conv(np.asarray(d)))), quarter_x, atol=1e-15
            )
    g = jax.grad(lambda d: jnp.sum(slerp.from_6d(d)))(jnp.zeros(6))
    assert np.all(np.isfinite(np.asarray(g)))
