"""The array-API path (slerp._xp): numpy vs array-api-strict vs JAX (and PyTorch when
installed) on the same inputs; gradients against finite differences (JAX's check_grads,
order 2, forward and reverse) at random and edge points; jit and vmap; errors."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import slerp

xs = pytest.importorskip("array_api_strict", reason="array-api-strict is not installed")
jax = pytest.importorskip("jax", reason="JAX is not installed (make test installs it)")
jax.config.update("jax_enable_x64", True)
_STRICT_ARRAY = type(xs.asarray(0.0))
import jax.numpy as jnp  # noqa: E402
from jax.test_util import check_grads  # noqa: E402

try:
    import torch
except ImportError:  # the PyTorch tests say so (make test-torch installs the CPU wheel)
    torch = None

needs_torch = pytest.mark.skipif(
    torch is None, reason="PyTorch is not installed: run `make test-torch` (CPU wheel)"
)

RNG = np.random.default_rng(28)
N = 7


def _q(n: int = N) -> np.ndarray:
    return slerp.random(n, rng=RNG)


def _cases() -> dict[str, tuple[tuple[object, ...], dict[str, object]]]:
    q0, q1 = _q(), _q()
    t = RNG.uniform(-0.5, 1.5, N)
    t[:2] = [0.0, 1.0]
    q1[2] = q0[2]  # Ω = 0
    q1[3] = -q0[3]  # q vs -q
    near = slerp.multiply(q0[4], slerp.from_axis_angle([1, 2, 3], 1e-9))
    q1[4] = near  # angle near 0
    q1[5] = slerp.multiply(q0[5], slerp.from_axis_angle([0, 1, 0], np.pi - 1e-6))  # near π
    v = RNG.normal(size=(N, 3))
    m = slerp.as_matrix(q0) + 1e-3 * RNG.normal(size=(N, 3, 3))  # not orthogonal
    d6 = RNG.normal(size=(N, 6))
    q1o = q1.copy()
    q1o[3] = slerp.multiply(q0[3], slerp.from_axis_angle([1, 0, 0], 2.0))  # not antipodal
    return {
        "slerp": ((q0, q1, t), {}),
        "slerp_oriented": ((q0, q1o, t), {"path": "oriented"}),
        "nlerp": ((q0, q1, t), {}),
        "lerp": ((q0, q1, t), {}),
        "slerp_nd": ((q0, q1o, t), {}),
        "multiply": ((q0, q1), {}),
        "dot": ((q0, q1), {}),
        "angle_between": ((q0, q1), {}),
        "conjugate": ((q0,), {}),
        "inverse": ((2 * q0,), {}),
        "normalize": ((3 * q0,), {}),
        "exp": ((q0 * [1, 1, 1, 0],), {}),
        "log": ((q0,), {}),
        "power": ((q0, t), {}),
        "canonical": ((q1,), {}),
        "unflip": ((np.stack([q0, -q0, q1]),), {}),
        "as_matrix": ((q0,), {}),
        "as_matrix_h": ((q0,), {"homogeneous": True}),
        "from_matrix": ((m,), {}),
        "as_rotvec": ((q1,), {}),
        "from_rotvec": ((v * [[1], [0], [1e-9], [1], [2], [3], [0.5]],), {}),
        "as_axis_angle": ((q1,), {}),
        "from_axis_angle": ((v, t), {}),
        "from_euler": (("ZYX", v), {}),
        "from_euler_x": (("xyz", v), {"degrees": True}),
        "as_wxyz": ((q0,), {}),
        "from_wxyz": ((q0,), {}),
        "rotate": ((q0, v), {}),
        "rotate_inv": ((q0, v), {"inverse": True}),
        "magnitude": ((q1,), {}),
        "as_6d": ((q0,), {}),
        "as_6d_rows": ((q0,), {"layout": "rows"}),
        "from_6d": ((d6,), {}),
        "from_6d_inter": ((d6,), {"layout": "interleaved"}),
    }


CASES = _cases()


def _fn(name: str):  # type: ignore[no-untyped-def]
    for cut in range(len(name), 0, -1):
        if hasattr(slerp, name[:cut]) and callable(getattr(slerp, name[:cut])):
            return getattr(slerp, name[:cut])
    raise AttributeError(name)


def _to(xp_name: str, x: object, dtype: object = None) -> object:
    if not isinstance(x, np.ndarray):
        return x
    if xp_name == "jax":
        return jnp.asarray(x, dtype=dtype)
    if xp_name == "strict":
        return xs.asarray(x, dtype=dtype or xs.float64)
    assert torch is not None
    return torch.asarray(x, dtype=dtype or torch.float64)


def _np(x: object) -> np.ndarray:
    if torch is not None and isinstance(x, torch.Tensor):
        return x.detach().numpy()
    if isinstance(x, _STRICT_ARRAY):
        return np.from_dlpack(x)
    return np.asarray(x)


def _close(got: object, ref: object, tol: float) -> None:
    if isinstance(ref, tuple):
        for g, r in zip(got, ref):  # type: ignore[call-overload]
            _close(g, r, tol)
        return
    g = _np(got)
    r = np.asarray(ref)
    assert g.shape == r.shape
    np.testing.assert_allclose(g, r, rtol=0, atol=tol)


NAMESPACES = ["strict", "jax", pytest.param("torch", marks=needs_torch)]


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


def test_import_slerp_imports_no_array_library() -> None:
    code = (
        "import sys, slerp, numpy as np; slerp.slerp(np.array([0,0,0,1.]), [0,0,0,1.], 0.5); "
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


BAD = {
    "slerp": ((np.array([[0, 0, 0, 1.0], [0, 0, 0, 2.0]]), np.array([0, 0, 0, 1.0]), 0.5), {}),
    "slerp_anti": (
        (np.array([0, 0, 0, 1.0]), np.array([0, 0, 0, -1.0]), 0.5),
        {"path": "oriented"},
    ),
    "angle_between": (
        (np.array([[0, 0, 0, 1.0], [np.nan, 0, 0, 1]]), np.array([0, 0, 0, 1.0])),
        {},
    ),
    "normalize": ((np.zeros((2, 4)),), {}),
    "as_matrix": ((np.array([[0, 0, 0, 1.0], [0, 0, 0, 3.0]]),), {}),
    "from_matrix": ((np.diag([1.0, 1.0, -1.0]),), {}),
    "from_6d": ((np.array([[0, 0, 0, 1, 0, 0], [0, 0, np.inf, 1, 0, 0.0]]),), {}),
    "rotate": ((np.array([0, 0, 0, 1.0]), np.array([[1.0, 0, 0], [np.nan, 0, 0]])), {}),
}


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

JIT = [
    "slerp",
    "nlerp",
    "multiply",
    "angle_between",
    "log",
    "power",
    "as_matrix",
    "from_matrix",
    "as_rotvec",
    "from_rotvec",
    "from_euler",
    "rotate",
    "from_6d",
    "as_6d",
    "unflip",
]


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


def _pairs() -> list[tuple[str, np.ndarray, np.ndarray, float, str]]:
    q0 = slerp.from_axis_angle([0.3, -0.5, 0.8], 0.9)
    rot = slerp.from_axis_angle([1.0, 2.0, -0.5], 1.3)
    q1 = slerp.multiply(q0, rot)
    # q1 on either side of the hemisphere switch: q0·q1 = ±1e-3
    perp = slerp.normalize(q1 - np.dot(q0, q1) * q0)
    side = [np.sqrt(1 - 1e-6) * perp + 1e-3 * s * q0 for s in (1, -1)]
    near_pi = -q0 + 0.05 * perp  # Ω ≈ π − 0.05: the arc is ill-conditioned nearer π
    return [
        ("random", q0, q1, 0.3, "short"),
        ("equal", q0, q0.copy(), 0.3, "short"),
        ("equal_extrapolated", q0, q0.copy(), 1.7, "short"),
        ("switch_plus", q0, side[0], 0.4, "short"),
        ("switch_minus", q0, side[1], 0.4, "short"),
        ("near_pi_oriented", q0, slerp.normalize(near_pi), 0.6, "oriented"),
    ]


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


def _n(f):  # type: ignore[no-untyped-def]
    """``f`` of normalised quaternion arguments (finite differences leave the sphere)."""
    return lambda q, *rest: f(slerp.normalize(q), *rest)


GRAD = {
    "angle_between_near0": (
        lambda p, q: slerp.angle_between(slerp.normalize(p), slerp.normalize(q)),
        (slerp.from_axis_angle([1, 0, 0], 0.5), slerp.from_axis_angle([1, 0.1, 0], 0.5 + 1e-3)),
    ),
    "multiply": (slerp.multiply, (_q(1)[0], _q(1)[0])),
    "log_identity": (slerp.log, (np.array([0, 0, 0, 1.0]),)),
    "exp_zero": (slerp.exp, (np.zeros(4),)),
    "power": (_n(slerp.power), (_q(1)[0], np.array(0.7))),
    "as_matrix": (_n(slerp.as_matrix), (_q(1)[0],)),
    "from_matrix": (slerp.from_matrix, (slerp.as_matrix(_q(1)[0]),)),
    "as_rotvec_identity": (_n(slerp.as_rotvec), (np.array([0, 0, 0, 1.0]),)),
    "from_rotvec_zero": (slerp.from_rotvec, (np.zeros(3),)),
    "from_euler": (lambda a: slerp.from_euler("XYZ", a), (np.array([0.1, -0.7, 2.0]),)),
    "rotate": (_n(slerp.rotate), (_q(1)[0], np.array([0.3, -1.0, 2.0]))),
    "as_6d": (_n(slerp.as_6d), (_q(1)[0],)),
    "from_6d": (slerp.from_6d, (RNG.normal(size=6),)),
    "from_6d_rows": (lambda d: slerp.from_6d(d, "rows"), (RNG.normal(size=6),)),
}


#: second order for these; the rest first order (make test's time: each order-2 check
#: compiles a dozen derivative graphs)
ORDER2 = {"angle_between_near0", "log_identity", "as_rotvec_identity", "from_rotvec_zero"}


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


def test_geodesic_distance_gradient_finite_at_zero() -> None:
    q = jnp.asarray(slerp.from_axis_angle([1, 2, 3], 0.4))
    g = jax.grad(lambda a, b: slerp.angle_between(a, b), argnums=(0, 1))(q, q)
    assert all(np.all(np.isfinite(np.asarray(x))) for x in g)
    np.testing.assert_array_equal(np.asarray(g[0]), 0.0)  # the subgradient 0 at distance 0


def test_slerp_weights_gradient_at_equal_inputs_is_the_linear_blend() -> None:
    # d/dq1 slerp(q0, q1, t) at q1 = q0: t·I projected as the blend (1−t, t) gives, exactly
    q0 = jnp.asarray(slerp.from_axis_angle([0, 0, 1], 0.3))
    jac = jax.jit(jax.jacfwd(lambda b: slerp.slerp(q0, b, 0.25)))(q0)
    assert np.all(np.isfinite(np.asarray(jac)))
    fd = (
        np.asarray(slerp.slerp(q0, slerp.normalize(q0 + 1e-7 * jnp.eye(4)[1]), 0.25))
        - np.asarray(slerp.slerp(q0, q0, 0.25))
    ) / 1e-7
    np.testing.assert_allclose(np.asarray(jac)[:, 1], fd, atol=1e-6)


# --- 6D --------------------------------------------------------------------------------------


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


# --- PyTorch ---------------------------------------------------------------------------------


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


# --- Pose and forward kinematics -------------------------------------------------------------


CMU = __import__("pathlib").Path(__file__).parent / "data" / "bvh" / "cmu" / "01_01.bvh"


def _cmu_pose(frames: int = 12):  # type: ignore[no-untyped-def]
    import slerp.io as sio

    clip = sio.read(CMU).clips[0]
    return clip.skeleton, clip.sample(np.linspace(clip.start, clip.end, frames))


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
