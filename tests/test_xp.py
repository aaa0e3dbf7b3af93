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

import slerp
from xp_cases import (
    _STRICT_ARRAY,
    BAD,
    CASES,
    GRAD,
    _close,
    _cmu_pose,
    _fn,
    _np,
    _pairs,
    _to,
    jac_check,
    jax,
    jnp,
    needs_torch,
    torch,
    xs,
)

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
        ref = _fn(n)(
            *(a.astype(np.float32) if isinstance(a, np.ndarray) else a for a in args), **kw
        )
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


def test_without_array_api_compat_the_xp_extra_is_named(monkeypatch: pytest.MonkeyPatch) -> None:
    from slerp import extras

    monkeypatch.setitem(extras.EXTRAS, "xp", ("array_api_compat", "surely_not_a_module_x"))
    q = jnp.asarray(slerp.random(2, rng=3))
    with pytest.raises(extras.MissingExtraError, match=r"slerp\[xp\]"):
        slerp.multiply(q, q)


def test_functions_without_an_xp_version_refuse_by_name() -> None:
    with pytest.raises(TypeError, match="as_euler takes numpy arrays only.*jax"):
        slerp.as_euler(jnp.asarray(slerp.random(2, rng=3)), "XYZ")
    # the core's float32-arithmetic kernel is for numpy arrays: refused, never ignored
    q = jnp.asarray(slerp.random(2, rng=3), dtype=jnp.float32)
    with pytest.raises(slerp.InvalidArgumentError, match="arithmetic='storage'.*jax"):
        slerp.slerp(q, q[::-1], 0.5, arithmetic="storage")


#: BAD cases also run eagerly in JAX here (all of them: test_xp_full)
EAGER_JAX = {"slerp", "normalize", "from_6d"}


def test_eager_errors_as_numpy_and_nan_under_one_jit() -> None:
    jitted: dict[str, Any] = {}
    for name, (args, kw) in sorted(BAD.items()):
        f = _fn(name.split("_anti")[0])
        with pytest.raises(slerp.SlerpError) as ref:
            f(*args, **kw)
        for xp_name in ("jax", "strict") if name in EAGER_JAX else ("strict",):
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


def test_gradients_of_interpolators_at_the_edge_points() -> None:
    """Derivatives (forward and reverse mode, against central differences: check_grads's
    check in four compiles) of slerp (order 2) and nlerp (order 1), both paths, at:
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
        return slerp.slerp(n(a), n(b), s), slerp.slerp(n(c), n(d), u, "oriented")

    def g(a: Any, b: Any, s: Any, c: Any, d: Any, u: Any) -> Any:
        return slerp.nlerp(n(a), n(b), s), slerp.nlerp(n(c), n(d), u, "oriented")

    jac_check(f, (*stack(short), *stack(orient)), order=2)
    jac_check(g, (*stack(short), *stack(orient)), order=1)  # order 2: test_xp_full


#: the edge points of GRAD (identity, zero angle, distance near 0) and the 6D map, in make test
LEAN_GRAD = {"angle_between_near0", "log_identity", "exp_zero", "as_rotvec_identity",
             "from_rotvec_zero", "from_6d"}  # fmt: skip


def test_gradients_of_the_other_functions_order_1() -> None:
    """Derivatives of order 1 (forward and reverse mode against central differences) of the
    GRAD cases at the edge points in one function (test_xp_full: check_grads of every GRAD
    case, random points too, per function)."""
    names = sorted(LEAN_GRAD)
    args = [tuple(jnp.asarray(a) for a in GRAD[n][1]) for n in names]

    sizes = [len(a) for a in args]

    def f(*flat: Any) -> Any:
        out, k = [], 0
        for n, m in zip(names, sizes):
            out.append(GRAD[n][0](*flat[k : k + m]))
            k += m
        return tuple(out)

    jac_check(f, tuple(a for arg in args for a in arg), order=1)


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
    convs = [lambda a: a, xs.asarray] + ([jnp.asarray] if layout == "columns" else [])
    for conv in convs:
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
        for conv in (np.asarray, xs.asarray):
            np.testing.assert_allclose(
                _np(slerp.from_6d(conv(np.asarray(d)))), quarter_x, atol=1e-15
            )
    val, g = jax.value_and_grad(lambda d: jnp.sum(slerp.from_6d(d)))(jnp.zeros(6))
    np.testing.assert_allclose(float(val), quarter_x.sum(), atol=1e-15)  # JAX: the same
    assert np.all(np.isfinite(np.asarray(g)))


# --- Track, blend, forward kinematics ----------------------------------------------------------

TRACK_METHODS = ["step", "nlerp", "slerp", "squad", "cubicspline"]


def _track_case(method: str, ext: str) -> tuple[dict[str, Any], np.ndarray]:
    rng = np.random.default_rng(11)
    k = 5
    times = np.cumsum(rng.uniform(0.3, 1.5, k))
    keys = slerp.random(k, rng=rng)
    keys[2] = -keys[2]  # sign alignment
    keys[3] = keys[2]  # Ω = 0
    if ext == "cycle":
        keys[-1] = keys[0]
    kw: dict[str, Any] = {"times": times, "rotations": keys}
    if method == "cubicspline":
        kw["in_tangents"] = 0.3 * rng.normal(size=(k, 4))
        kw["out_tangents"] = 0.3 * rng.normal(size=(k, 4))
    span = times[-1] - times[0]
    q = np.concatenate([times, rng.uniform(times[0], times[-1], 6)])
    if ext != "error":
        q = np.concatenate([q, [times[0] - 0.4, times[-1] + 0.3, times[-1] + 2 * span]])
    return kw, q


@pytest.mark.parametrize("ext", ["error", "clamp", "extend", "cycle"])
def test_track_every_method_same_values_and_rates(ext: str) -> None:
    """Track of strict keys (and a numpy track at JAX times) against the numpy track:
    rotations ≤ 1e-12; every method of the array-API path under one jit (clamp here; every
    extrapolation in test_xp_full), rotations, angular velocity and acceleration (space,
    body) ≤ 1e-11 (rates, not angles)."""
    track_check(ext, jit=ext == "clamp")


def track_check(ext: str, jit: bool) -> None:
    cases = {m: _track_case(m, ext) for m in TRACK_METHODS}
    refs = {}
    for m, (kw, q) in cases.items():
        tr = slerp.Track(method=m, extrapolate=ext, **kw)  # type: ignore[arg-type]
        refs[m] = [tr(q)]
        if m != "squad":
            refs[m] += [tr.angular_velocity(q), tr.angular_acceleration(q, "body")]
        if jit:  # a numpy track at JAX times (eager JAX: one extrapolation in make test)
            _close(tr(jnp.asarray(q)), refs[m][0], 1e-12)
        st = slerp.Track(  # type: ignore[arg-type]
            method=m, extrapolate=ext, **{n: xs.asarray(v) for n, v in kw.items()}
        )
        got = st(xs.asarray(q))
        assert isinstance(got, _STRICT_ARRAY)
        _close(got, refs[m][0], 1e-12)

    if not jit:
        return

    def run(arrs: dict[str, Any]) -> dict[str, Any]:
        out = {}
        for m, (kw, q) in arrs.items():
            tr = slerp.Track(method=m, extrapolate=ext, **kw)  # type: ignore[arg-type]
            out[m] = [tr(q)]
            if m != "squad":
                out[m] += [tr.angular_velocity(q), tr.angular_acceleration(q, "body")]
        return out

    jarrs = {
        m: ({n: jnp.asarray(v) for n, v in kw.items()}, jnp.asarray(q))
        for m, (kw, q) in cases.items()
    }
    got = jax.jit(run)(jarrs)
    for m in TRACK_METHODS:
        for g, r, tol in zip(got[m], refs[m], (1e-12, 1e-11, 1e-11)):
            _close(g, r, tol * max(1.0, float(np.abs(r).max())))


def test_track_errors_eager_as_numpy_nan_under_jit_and_refusals() -> None:
    kw, _ = _track_case("slerp", "error")
    tr = slerp.Track(**kw)
    with pytest.raises(slerp.SlerpError) as ref:
        tr(kw["times"][-1] + 1.0)
    with pytest.raises(type(ref.value)) as got:
        tr(jnp.asarray(kw["times"][-1] + 1.0))
    assert str(got.value) == str(ref.value)
    bad = kw["rotations"].copy()
    bad[1] *= 2
    with pytest.raises(slerp.SlerpError) as ref:
        slerp.Track(kw["times"], bad)
    with pytest.raises(type(ref.value)) as got:
        slerp.Track(jnp.asarray(kw["times"]), jnp.asarray(bad))
    assert str(got.value) == str(ref.value)
    t_out = jnp.asarray([kw["times"][0] - 1.0, kw["times"][1]])
    out = np.asarray(
        jax.jit(lambda q: slerp.Track(jnp.asarray(kw["times"]), q)(t_out))(
            jnp.asarray(kw["rotations"])
        )
    )
    assert np.isnan(out[0]).all() and np.isfinite(out[1]).all()
    with pytest.raises(NotImplementedError, match="rotation_spline"):
        slerp.Track(jnp.asarray(kw["times"]), jnp.asarray(kw["rotations"]), "rotation_spline")
    with pytest.raises(TypeError, match="jax, numpy"):
        slerp.Track(jnp.asarray(kw["times"]), jnp.asarray(kw["rotations"]))(kw["times"])


def test_track_gradients_in_keys_and_times() -> None:
    """Order 1, both modes, against central differences: slerp and cubicspline tracks in
    their keys, tangents and query times (inside segments, at Ω = 0); the rates' values are
    checked against numpy above."""
    kw, q = _track_case("cubicspline", "clamp")
    qi = jnp.asarray(q[5:8])
    n = slerp.normalize

    def f(keys: Any, ta: Any, tb: Any, t: Any) -> Any:
        times = jnp.asarray(kw["times"])
        a = slerp.Track(times, n(keys), "slerp", extrapolate="clamp")
        c = slerp.Track(times, n(keys), "cubicspline", in_tangents=ta, out_tangents=tb)
        return a(t), c(t)

    args = (kw["rotations"], kw["in_tangents"], kw["out_tangents"], qi)
    jac_check(f, tuple(jnp.asarray(a) for a in args), order=1)


def test_blend_same_values_jit_and_gradient() -> None:
    rng = np.random.default_rng(12)
    pa = slerp.Pose(
        slerp.random(12, rng=rng).reshape(4, 3, 4),
        rng.normal(size=(4, 3, 3)),
        rng.uniform(0.5, 2, (4, 3, 3)),
    )
    pb = slerp.Pose(
        slerp.random(12, rng=rng).reshape(4, 3, 4),
        rng.normal(size=(4, 3, 3)),
        rng.uniform(0.5, 2, (4, 3, 3)),
    )
    w = np.array([0.0, 0.3, 1.0, 1.4])
    mask = [True, False, True]
    ref = slerp.blend(pa, pb, w, mask)

    def conv(p: Any, c: Any) -> Any:
        return slerp.Pose(c(p.rotations), c(p.translations), c(p.scales))

    for c in (xs.asarray, jnp.asarray):
        got = slerp.blend(conv(pa, c), conv(pb, c), c(w), mask)
        for g, r in zip(
            (got.rotations, got.translations, got.scales),
            (ref.rotations, ref.translations, ref.scales),
        ):
            _close(g, r, 1e-12)
            np.testing.assert_array_equal(_np(g)[[0, 2]], r[[0, 2]])  # weights 0 and 1 exact

    def f(ra: Any, rb: Any, ww: Any) -> Any:
        ta, sa, tb, sb = (
            jnp.asarray(x[1:2]) for x in (pa.translations, pa.scales, pb.translations, pb.scales)
        )
        p = slerp.blend(
            slerp.Pose(slerp.normalize(ra), ta, sa),
            slerp.Pose(slerp.normalize(rb), tb, sb),
            ww,
            mask,
        )
        return p.rotations, p.translations

    jac_check(
        f, (jnp.asarray(pa.rotations[1:2]), jnp.asarray(pb.rotations[1:2]), jnp.asarray(w[1:2]))
    )


def test_forward_kinematics_values_jit_vmap_grad_and_errors() -> None:
    sk, pose = _cmu_pose(4)
    ref_r, ref_p = slerp.forward_kinematics(sk, pose)
    scale = np.abs(ref_p).max()
    xpose = slerp.Pose(*(xs.asarray(a) for a in (pose.rotations, pose.translations, pose.scales)))
    r, p = slerp.forward_kinematics(sk, xpose)
    _close(r, ref_r, 1e-12)
    _close(p, ref_p, 1e-12 * scale)
    m = slerp.forward_kinematics(sk, xpose, matrices=True)
    _close(m, slerp.forward_kinematics(sk, pose, matrices=True), 1e-12 * scale)
    arrs = [jnp.asarray(a) for a in (pose.rotations, pose.translations, pose.scales)]

    def pos(r: Any, t: Any, s: Any) -> Any:
        return slerp.forward_kinematics(sk, slerp.Pose(slerp.normalize(r), t, s))[1]

    # one compile: the loss (positions squared) and its gradient; vmap in test_xp_full
    vg = jax.jit(jax.value_and_grad(lambda r: jnp.sum(pos(r, arrs[1], arrs[2]) ** 2)))
    val, g = vg(arrs[0])
    np.testing.assert_allclose(float(val), float(np.sum(ref_p**2)), rtol=1e-12)
    r0 = np.asarray(arrs[0])
    for f, j, c in ((1, 5, 0), (3, 20, 3)):  # two entries against central differences
        up, dn = r0.copy(), r0.copy()
        up[f, j, c] += 1e-6
        dn[f, j, c] -= 1e-6
        fd = (float(vg(jnp.asarray(up))[0]) - float(vg(jnp.asarray(dn))[0])) / 2e-6
        np.testing.assert_allclose(float(g[f, j, c]), fd, rtol=1e-5, atol=1e-5)
    bad = pose.rotations.copy()
    bad[2, 5] *= 2.0
    with pytest.raises(slerp.NotUnitError) as ref:
        slerp.forward_kinematics(sk, slerp.Pose(bad, pose.translations, pose.scales))
    with pytest.raises(slerp.NotUnitError) as got:
        slerp.forward_kinematics(sk, slerp.Pose(jnp.asarray(bad), arrs[1], arrs[2]))
    assert str(got.value) == str(ref.value)


@needs_torch
def test_torch_track_fk_blend() -> None:
    """PyTorch: Track (values, rates, gradcheck in keys and times), FK and blend as numpy."""
    assert torch is not None

    def tt(a: Any) -> Any:
        return torch.asarray(a, dtype=torch.float64)

    kw, q = _track_case("slerp", "clamp")
    for m in ("step", "nlerp", "slerp", "squad"):
        ref = slerp.Track(kw["times"], kw["rotations"], m, extrapolate="clamp")  # type: ignore[arg-type]
        tr = slerp.Track(tt(kw["times"]), tt(kw["rotations"]), m, extrapolate="clamp")  # type: ignore[arg-type]
        got = tr(tt(q))
        assert isinstance(got, torch.Tensor)
        _close(got, ref(q), 1e-12)
        if m != "squad":
            _close(tr.angular_velocity(tt(q)), ref.angular_velocity(q), 1e-11)
    k = tt(kw["rotations"]).requires_grad_(True)
    t = tt(q[5:8]).requires_grad_(True)
    times = tt(kw["times"])
    assert torch.autograd.gradcheck(
        lambda k, t: slerp.Track(times, slerp.normalize(k), "slerp")(t), (k, t)
    )
    sk, pose = _cmu_pose(4)
    tpose = slerp.Pose(*(tt(a) for a in (pose.rotations, pose.translations, pose.scales)))
    for g, r in zip(slerp.forward_kinematics(sk, tpose), slerp.forward_kinematics(sk, pose)):
        _close(g, r, 1e-12 * max(1.0, float(np.abs(r).max())))
    rev = slerp.Pose(pose.rotations[::-1].copy(), pose.translations, pose.scales)
    trev = slerp.Pose(*(tt(a) for a in (rev.rotations, rev.translations, rev.scales)))
    _close(slerp.blend(tpose, trev, 0.3).rotations, slerp.blend(pose, rev, 0.3).rotations, 1e-12)
