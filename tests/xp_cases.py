"""Shared inputs and helpers of the array-API tests (tests/test_xp.py, the lean set run by
make test; tests/test_xp_full.py, the exhaustive sweep of make test-xp-full)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import slerp

xs = pytest.importorskip("array_api_strict", reason="array-api-strict is not installed")
jax = pytest.importorskip("jax", reason="JAX is not installed (make test installs it)")
jax.config.update("jax_enable_x64", True)
_STRICT_ARRAY = type(xs.asarray(0.0))
import jax.numpy as jnp  # noqa: E402
from jax.test_util import check_grads  # noqa: E402, F401  (re-exported to the tests)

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


CMU = __import__("pathlib").Path(__file__).parent / "data" / "bvh" / "cmu" / "01_01.bvh"


def _cmu_pose(frames: int = 12):  # type: ignore[no-untyped-def]
    import slerp.io as sio

    clip = sio.read(CMU).clips[0]
    return clip.skeleton, clip.sample(np.linspace(clip.start, clip.end, frames))


def jac_check(
    f: Any, args: tuple[Any, ...], order: int = 1, eps: float = 1e-6, tol: float = 1e-5
) -> None:
    """Derivatives of ``f`` (float64 arrays in, a pytree of arrays out) against central
    differences, as check_grads does but in four compiles: the full Jacobian by reverse mode
    and by forward mode (which must agree), each entry against a central difference of the
    jitted ``f``; with ``order=2`` the Jacobian's forward-mode derivative against central
    differences of the jitted reverse-mode Jacobian."""

    def flat(*a: Any) -> Any:
        return jnp.concatenate([jnp.ravel(x) for x in jax.tree_util.tree_leaves(f(*a))])

    argnums = tuple(range(len(args)))
    fj = jax.jit(flat)
    jr = jax.jit(jax.jacrev(flat, argnums=argnums))
    rev = jr(*args)
    fwd = jax.jit(jax.jacfwd(flat, argnums=argnums))(*args)
    for r, w in zip(rev, fwd):
        np.testing.assert_allclose(np.asarray(w), np.asarray(r), rtol=tol, atol=tol)

    def central(g: Any, base: Any) -> None:
        """every derivative g' (by the chosen mode) against central differences of g."""
        for k, a in enumerate(args):
            a = np.asarray(a)
            for idx in np.ndindex(a.shape):
                up, dn = a.copy(), a.copy()
                up[idx] += eps
                dn[idx] -= eps
                lo = list(args)
                hi = list(args)
                hi[k], lo[k] = jnp.asarray(up), jnp.asarray(dn)
                vh, vl = _leaves(g(*hi)), _leaves(g(*lo))
                d = [(np.asarray(x) - np.asarray(y)) / (2 * eps) for x, y in zip(vh, vl)]
                want = [np.asarray(b)[(Ellipsis, *idx)] for b in _leaves(base(k))]
                for got, exp in zip(d, want):
                    np.testing.assert_allclose(got, exp, rtol=tol, atol=tol)

    central(fj, lambda k: rev[k])
    if order >= 2:
        hess = jax.jit(jax.jacfwd(jax.jacrev(flat, argnums=argnums), argnums=argnums))(*args)
        central(jr, lambda k: [hess[i][k] for i in argnums])


def _leaves(x: Any) -> list[Any]:
    return list(x) if isinstance(x, (tuple, list)) else [x]
