"""``slerp.scipy``'s quick paths (the small-call path for contiguous float64 arrays and lists,
its matrices straight to the core kernels, the one-kernel ``as_exp_coords``, the one-rotation
gimbal-lock check) give what the general paths give, bit for bit, and raise their errors with
scipy's messages. The general path is taken with the small-call path declining every call
(``_general``), on the same values held in a non-contiguous view."""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from slerp.errors import DegenerateError, InvalidArgumentError, NonFiniteError
from slerp.scipy import RigidTransform, Rotation, _base, _rigid, _rotation

SEQS = ["xyz", "zyx", "XYZ", "ZXZ", "xyx", "YZY"]
shapes = st.sampled_from([(), (1,), (5,), (2, 3)])
seeds = st.integers(0, 2**32 - 1)


def _view(a: np.ndarray) -> np.ndarray:
    """The values of ``a`` in a non-contiguous view (declined by the quick paths)."""
    b = np.empty(a.shape + (2,))
    b[..., 0] = a
    v = b[..., 0]
    assert not v.flags.c_contiguous and np.array_equal(v, a)
    return v


class _Declining:
    """A stand-in for ``slerp._core.small`` whose every call declines (returns None)."""

    def __getattr__(self, name: str) -> object:
        return lambda *a, **k: None


def _general(f: Callable[[], object]) -> object:
    """``f()`` with the small-call path declining everything, so that the façade's general
    path runs (the small-call path takes views too since issue 30)."""
    saved = _rotation._small, _base._small, _rigid._small, _rotation._q1, _rotation._q2
    no = _Declining()
    _rotation._small = _base._small = _rigid._small = no  # type: ignore[assignment]
    _rotation._q1 = _rotation._q2 = no.quat1  # type: ignore[assignment]
    try:
        return f()
    finally:
        _rotation._small, _base._small, _rigid._small, _rotation._q1, _rotation._q2 = saved


def _same(a: object, b: object) -> None:
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape and a.dtype == b.dtype
    a, b = np.atleast_1d(a), np.atleast_1d(b)
    assert np.array_equal(a.view(np.uint8), b.view(np.uint8)), (a, b)


def _pair(seed: int, shape: tuple[int, ...]) -> tuple[Rotation, Rotation, np.ndarray]:
    """One rotation batch held contiguous and as a view, and its quaternions."""
    g = np.random.default_rng(seed)
    q = g.normal(size=shape + (4,))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    if g.random() < 0.3:  # near identity / near a half turn
        q[..., :3] *= 1e-9 if g.random() < 0.5 else 1.0
        q[..., 3] *= 1e-9 if g.random() < 0.5 else 1.0
        q /= np.linalg.norm(q, axis=-1, keepdims=True)
    fast = Rotation.from_quat(q)
    slow = Rotation(_view(fast.as_quat()), normalize=False, copy=False)
    assert not slow._quat.flags.c_contiguous
    return fast, slow, q


@settings(max_examples=60, deadline=None)
@given(seeds, shapes, st.sampled_from(SEQS), st.floats(-3.0, 3.0), st.booleans())
def test_rotation_quick_paths_are_the_general_ones(
    seed: int, shape: tuple[int, ...], seq: str, u: float, degrees: bool
) -> None:
    fast, slow, q = _pair(seed, shape)
    other, other_slow, _ = _pair(seed + 1, shape)
    _same(Rotation.from_quat(q).as_quat(), _general(lambda: Rotation.from_quat(_view(q)).as_quat()))
    if shape == ():
        _same(Rotation.from_quat(q).as_quat(), Rotation.from_quat(q.tolist()).as_quat())
    _same(fast.as_quat(), _general(lambda: slow.as_quat()))
    _same(fast.as_matrix(), _general(lambda: slow.as_matrix()))
    _same(fast.as_rotvec(degrees=degrees), _general(lambda: slow.as_rotvec(degrees=degrees)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        _same(
            fast.as_euler(seq, degrees=degrees),
            _general(lambda: slow.as_euler(seq, degrees=degrees)),
        )
    _same(fast.inv().as_quat(), _general(lambda: slow.inv().as_quat()))
    _same((fast * other).as_quat(), _general(lambda: (slow * other_slow).as_quat()))
    _same((fast**u).as_quat(), _general(lambda: (slow**u).as_quat()))
    _same(fast.magnitude(), _general(lambda: slow.magnitude()))
    _same(fast.approx_equal(other), _general(lambda: slow.approx_equal(other_slow)))
    _same(fast.approx_equal(fast), _general(lambda: slow.approx_equal(slow)))
    v = np.random.default_rng(seed).normal(size=shape + (3,))
    _same(fast.apply(v), _general(lambda: slow.apply(_view(v))))
    m = fast.as_matrix()
    _same(
        Rotation.from_matrix(m).as_quat(),
        _general(lambda: Rotation.from_matrix(_view(m)).as_quat()),
    )
    rv = fast.as_rotvec()
    _same(
        Rotation.from_rotvec(rv).as_quat(),
        _general(lambda: Rotation.from_rotvec(_view(rv)).as_quat()),
    )
    e = np.random.default_rng(seed).uniform(-3, 3, size=shape + (3,))
    _same(
        Rotation.from_euler(seq, e).as_quat(),
        _general(lambda: Rotation.from_euler(seq, _view(e)).as_quat()),
    )


@settings(max_examples=40, deadline=None)
@given(seeds, shapes)
def test_rigid_quick_paths_are_the_general_ones(seed: int, shape: tuple[int, ...]) -> None:
    g = np.random.default_rng(seed)
    r = Rotation.from_quat(g.normal(size=shape + (4,)))
    t = g.normal(size=shape + (3,)) * 10
    fast = RigidTransform.from_components(t, r)
    slow = RigidTransform(_view(fast.as_matrix()), normalize=False, copy=False)
    assert not slow._matrix.flags.c_contiguous
    b = RigidTransform.from_components(
        g.normal(size=shape + (3,)), Rotation.from_quat(g.normal(size=shape + (4,)))
    )
    b_slow = RigidTransform(_view(b.as_matrix()), normalize=False, copy=False)
    x = g.normal(size=shape + (3,))
    for inverse in (False, True):
        _same(
            fast.apply(x, inverse=inverse),
            _general(lambda: slow.apply(_view(x), inverse=inverse)),  # noqa: B023 (called at once)
        )
    _same((fast * b).as_matrix(), _general(lambda: (slow * b_slow).as_matrix()))
    _same(fast.as_dual_quat(), _general(lambda: slow.as_dual_quat()))
    _same(fast.as_exp_coords(), _general(lambda: slow.as_exp_coords()))


@pytest.mark.parametrize("seq", ["xyz", "ZYX", "zxz", "XYX"])
@pytest.mark.parametrize("degrees", [False, True])
@pytest.mark.parametrize("off", [0.0, 5e-8, 2e-7, 1e-3])
def test_one_rotation_gimbal_check_is_the_batch_one(seq: str, degrees: bool, off: float) -> None:
    """The core's gimbal-lock flag (the small-call path, one rotation and a batch) warns
    exactly where the façade's own check on other arrays does: within 1e-7 rad of lock
    (both lock values), in radians and in degrees, attributed to the caller."""
    proper = seq[0].lower() == seq[2].lower()
    for lock in (0.0, np.pi) if proper else (-np.pi / 2, np.pi / 2):
        mid = lock + off if lock <= 0 else lock - off
        r = Rotation.from_euler(seq, [0.3, mid, -0.2])
        away = Rotation.from_euler(seq, [0.1, 1.0, 0.2])  # (middle angle far from lock)
        batch = Rotation.concatenate([away, r])
        general = Rotation(_view(batch.as_quat()), normalize=False, copy=False)
        counts = []
        for x in (r, batch, general):
            with warnings.catch_warnings(record=True) as w:
                warnings.simplefilter("always")
                x.as_euler(seq, degrees=degrees)
            assert all(v.filename == __file__ for v in w)
            counts.append(len(w))
        assert counts == [1 if off < 1e-7 else 0] * 3, (lock, off, counts)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            r.as_euler(seq, degrees=degrees, suppress_warnings=True)


def test_quick_path_errors_are_scipys() -> None:
    """Errors met on the quick paths are raised with scipy's messages and name the item."""
    with pytest.raises(DegenerateError, match="Found zero norm quaternions in `quat`"):
        Rotation.from_quat([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(DegenerateError, match=r"zero norm.*\[1\]"):
        Rotation.from_quat(np.array([[0, 0, 0, 1.0], [0, 0, 0, 0]]))
    with pytest.raises(NonFiniteError, match="Found non-finite quaternions in `quat`"):
        Rotation.from_quat(np.array([0, np.nan, 0, 1.0]))
    with pytest.raises(InvalidArgumentError, match=r"Expected `quat` to have shape \(\.\.\., 4\)"):
        Rotation.from_quat([1.0, 2.0, 3.0])
    refl = np.diag([1.0, 1.0, -1.0])
    with pytest.raises(DegenerateError, match="Non-positive determinant"):
        Rotation.from_matrix(refl)
    with pytest.raises(DegenerateError, match=r"Non-positive determinant.*\(1,\)"):
        Rotation.from_matrix(np.stack([np.eye(3), refl]))
    with pytest.raises(InvalidArgumentError, match="Expected consecutive axes to be different"):
        Rotation.from_euler("xxy", [1.0, 2.0, 3.0])
    with pytest.raises(InvalidArgumentError, match="Expected 3 axes"):
        Rotation.identity().as_euler("xy")
    with pytest.raises(InvalidArgumentError, match="Expected last dimension of `angles`"):
        Rotation.from_euler("xyz", [1.0, 2.0])
    with pytest.raises(NonFiniteError):
        Rotation.from_rotvec([np.inf, 0.0, 0.0])
    m = np.stack([np.eye(4)] * 3)
    m[1, 0, 1] = np.nan
    tf = RigidTransform(m, normalize=False)
    with pytest.raises(NonFiniteError, match=r"matrix\[1\]"):
        tf.apply(np.zeros((3, 3)))
    with pytest.raises(NonFiniteError, match=r"b\[1\]"):
        RigidTransform.identity(3) * tf
    with pytest.raises(NonFiniteError, match=r"m\[1\]"):
        tf.as_exp_coords()
    with pytest.raises(NonFiniteError, match=r"m\[1\]"):
        tf.as_dual_quat()


def test_approx_equal_one_pair_returns_a_fresh_array() -> None:
    """One pair gives scipy's shape (1,), a new array each call (not a shared constant)."""
    r = Rotation.from_rotvec([0.1, 0.2, 0.3])
    a, b = r.approx_equal(r), r.approx_equal(r)
    assert a.shape == (1,) and a.dtype == bool and bool(a[0])
    a[0] = False
    assert bool(b[0]) and bool(r.approx_equal(r)[0])
    assert not r.approx_equal(Rotation.identity())[0]
    assert r.approx_equal(Rotation.identity(), atol=1.0)[0]


@settings(max_examples=40, deadline=None)
@given(seeds, shapes, st.sampled_from([1e-8, 1e-3, 0.5, 3.2, float("nan"), 0.0]))
def test_approx_equal_quick_path_is_the_general_one(
    seed: int, shape: tuple[int, ...], atol: float
) -> None:
    """The core's ``approx_equal`` (one batch shape, a float tolerance) is the general path's
    ``angle < atol``, near equal pairs and q vs −q included; one pair gives shape (1,)."""
    fast, slow, q = _pair(seed, shape)
    near = Rotation.from_quat(q + np.random.default_rng(seed).normal(size=q.shape) * 1e-9)
    flip = Rotation.from_quat(-q)
    for other in (near, flip, fast):
        other_slow = Rotation(_view(other.as_quat()), normalize=False, copy=False)
        a = fast.approx_equal(other, atol=atol)
        assert a.shape == (shape or (1,))
        _same(a, _general(lambda: slow.approx_equal(other_slow, atol=atol)))  # noqa: B023 (called at once)
    assert fast.approx_equal(flip, atol=1e-12).all()
