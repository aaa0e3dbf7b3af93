"""``slerp.scipy`` beyond scipy's own suite (tests/test_scipy_suite.py): scipy as an oracle
on random inputs, conversions both ways, the documented differences, and that the package
does not import scipy."""

from __future__ import annotations

import copy
import pickle
import subprocess
import sys
import warnings
from itertools import permutations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import slerp
from slerp.errors import DegenerateError, InvalidArgumentError, NonFiniteError, SlerpError
from slerp.scipy import RigidTransform, Rotation, RotationSpline, Slerp, from_scipy, to_scipy

sst = pytest.importorskip("scipy.spatial.transform")
SR, SRT = sst.Rotation, sst.RigidTransform

SEQS = ["".join(p) for p in permutations("xyz")] + ["xyx", "xzx", "yxy", "yzy", "zxz", "zyz"]
SEQS += [s.upper() for s in SEQS]

seeds = st.integers(0, 2**32 - 1)


def _quats(seed: int, shape: tuple[int, ...] = (7,)) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=shape + (4,))


def test_no_scipy_import() -> None:
    code = (
        "import sys, numpy as np\n"
        "from slerp.scipy import Rotation, RigidTransform, Slerp, RotationSpline\n"
        "r = Rotation.random(5, rng=0); s = Slerp([0, 1, 2, 3, 4], r); s([0.5, 2.5])\n"
        "RotationSpline([0, 1, 2, 3, 4], r)(1.5, 2)\n"
        "tf = RigidTransform.from_components(np.ones(3), r); tf.as_dual_quat(); tf.inv()\n"
        "r.mean(); r.as_euler('zyx'); r.as_davenport(np.eye(3), 'e'); Rotation.create_group('I')\n"
        "Rotation.align_vectors(np.eye(3), np.eye(3), return_sensitivity=True)\n"
        "assert 'scipy' not in sys.modules, sorted(m for m in sys.modules if 'scipy' in m)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


# --- conversions both ways ------------------------------------------------------------------


def test_to_from_scipy() -> None:
    q = _quats(1)
    ours = Rotation.from_quat(q)
    theirs = to_scipy(ours)
    assert isinstance(theirs, SR)
    np.testing.assert_array_equal(theirs.as_quat(), ours.as_quat())
    back = from_scipy(theirs)
    assert isinstance(back, Rotation)
    np.testing.assert_array_equal(back.as_quat(), ours.as_quat())
    single = from_scipy(SR.from_quat([0, 0, 0, -1.0]))
    assert isinstance(single, Rotation) and single.single
    np.testing.assert_array_equal(single.as_quat(), [0, 0, 0, -1.0])  # sign kept
    tf = RigidTransform.from_components(np.arange(21.0).reshape(7, 3), ours)
    their_tf = to_scipy(tf)
    assert isinstance(their_tf, SRT)
    np.testing.assert_array_equal(their_tf.as_matrix(), tf.as_matrix())
    np.testing.assert_array_equal(from_scipy(their_tf).as_matrix(), tf.as_matrix())
    with pytest.raises(TypeError, match="from_scipy takes"):
        from_scipy(np.eye(3))
    with pytest.raises(TypeError, match="to_scipy takes"):
        to_scipy(theirs)
    # the array API's from_scipy still takes scipy's Rotation
    np.testing.assert_array_equal(slerp.from_scipy(theirs), q / np.linalg.norm(q, axis=1)[:, None])


# --- scipy as an oracle ---------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(seeds, st.sampled_from(SEQS))
def test_rotation_matches_scipy(seed: int, seq: str) -> None:
    q = _quats(seed)
    r, s = Rotation.from_quat(q), SR.from_quat(q)
    np.testing.assert_allclose(r.as_quat(), s.as_quat(), atol=1e-15)
    np.testing.assert_allclose(r.as_quat(canonical=True), s.as_quat(canonical=True), atol=1e-15)
    np.testing.assert_allclose(r.as_matrix(), s.as_matrix(), atol=2e-15)
    np.testing.assert_allclose(r.as_rotvec(), s.as_rotvec(), atol=1e-14)
    np.testing.assert_allclose(r.as_mrp(), s.as_mrp(), atol=1e-14)
    np.testing.assert_allclose(r.as_euler(seq), s.as_euler(seq), atol=1e-12)
    m = s.as_matrix()
    np.testing.assert_allclose(
        Rotation.from_matrix(m).as_quat(), SR.from_matrix(m).as_quat(), atol=1e-14
    )
    v = np.random.default_rng(seed).normal(size=(7, 3))
    np.testing.assert_allclose(r.apply(v), s.apply(v), atol=1e-14)
    np.testing.assert_allclose(r.apply(v, inverse=True), s.apply(v, inverse=True), atol=1e-14)
    np.testing.assert_allclose((r * r[::-1]).as_quat(), (s * s[::-1]).as_quat(), atol=1e-15)
    np.testing.assert_allclose(r.inv().as_quat(), s.inv().as_quat(), atol=0)
    np.testing.assert_allclose((r**0.3).as_quat(), (s**0.3).as_quat(), atol=1e-14)
    np.testing.assert_allclose(r.magnitude(), s.magnitude(), atol=1e-14)
    np.testing.assert_array_equal(r.approx_equal(r[::-1], 1.5), s.approx_equal(s[::-1], 1.5))
    np.testing.assert_allclose(
        Rotation.from_euler(seq, s.as_euler(seq)).as_quat(),
        SR.from_euler(seq, s.as_euler(seq)).as_quat(),
        atol=1e-14,
    )
    ax = SR.from_quat(q[0]).as_matrix()
    np.testing.assert_allclose(r.as_davenport(ax, "e"), s.as_davenport(ax, "e"), atol=1e-11)
    mean_ours, mean_theirs = r.mean().as_quat(), s.mean().as_quat()
    assert slerp.angle_between(mean_ours, mean_theirs) < 1e-12
    w = np.random.default_rng(seed).uniform(0, 1, 7)
    assert slerp.angle_between(r.mean(w).as_quat(), s.mean(w).as_quat()) < 1e-12


@settings(max_examples=30, deadline=None)
@given(seeds)
def test_align_vectors_matches_scipy(seed: int) -> None:
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(6, 3)), rng.normal(size=(6, 3))
    w = rng.uniform(0.1, 2, 6)
    r, rssd, sens = Rotation.align_vectors(a, b, w, return_sensitivity=True)
    s, rssd_s, sens_s = SR.align_vectors(a, b, w, return_sensitivity=True)
    np.testing.assert_allclose(r.as_quat(), s.as_quat(), atol=1e-12)  # scipy's sign, too
    np.testing.assert_allclose(rssd, rssd_s, rtol=1e-9)
    np.testing.assert_allclose(sens, sens_s, rtol=1e-9)
    w[2] = np.inf
    r, _ = Rotation.align_vectors(a, b, w)
    s, _ = SR.align_vectors(a, b, w)
    np.testing.assert_allclose(r.as_matrix(), s.as_matrix(), atol=1e-10)


def test_interpolators_match_scipy() -> None:
    rng = np.random.default_rng(9)
    times = np.cumsum(rng.uniform(0.5, 1.5, 8))
    q = SR.random(8, rng=rng).as_quat()
    tq = np.linspace(times[0], times[-1], 50)
    ours = Slerp(times, Rotation.from_quat(q))(tq)
    theirs = sst.Slerp(times, SR.from_quat(q))(tq)
    assert np.all(slerp.angle_between(ours.as_quat(), theirs.as_quat()) < 1e-14)
    # a spline with small steps, where scipy's 10 fixed-point iterations converge
    small = (SR.from_rotvec(np.cumsum(rng.normal(scale=0.05, size=(8, 3)), axis=0))).as_quat()
    tq = np.linspace(times[0] - 0.5, times[-1] + 0.5, 60)
    ours_s = RotationSpline(times, Rotation.from_quat(small))
    theirs_s = sst.RotationSpline(times, SR.from_quat(small))
    assert np.all(slerp.angle_between(ours_s(tq).as_quat(), theirs_s(tq).as_quat()) < 1e-11)
    np.testing.assert_allclose(ours_s(tq, 1), theirs_s(tq, 1), atol=1e-9)
    np.testing.assert_allclose(ours_s(tq, 2), theirs_s(tq, 2), atol=1e-8)


@settings(max_examples=30, deadline=None)
@given(seeds)
def test_rigid_transform_matches_scipy(seed: int) -> None:
    rng = np.random.default_rng(seed)
    q, t = _quats(seed, (5,)), rng.normal(scale=3, size=(5, 3))
    ours = RigidTransform.from_components(t, Rotation.from_quat(q))
    theirs = SRT.from_components(t, SR.from_quat(q))
    np.testing.assert_allclose(ours.as_matrix(), theirs.as_matrix(), atol=1e-14)
    np.testing.assert_allclose(ours.as_exp_coords(), theirs.as_exp_coords(), atol=1e-11)
    d_o, d_t = ours.as_dual_quat(), theirs.as_dual_quat()
    d_t = d_t * np.sign(np.sum(d_o[:, :4] * d_t[:, :4], axis=1))[:, None]
    np.testing.assert_allclose(d_o, d_t, atol=1e-13)
    np.testing.assert_allclose(
        (ours * ours[::-1]).as_matrix(), (theirs * theirs[::-1]).as_matrix(), atol=1e-12
    )
    # scipy's fractional powers are ~1e-8 off (its SE(3) log); ours are exact to ~1e-16
    # (tests/test_rigid.py::test_rigid_transform_power_mpmath)
    np.testing.assert_allclose((ours**0.4).as_matrix(), (theirs**0.4).as_matrix(), atol=1e-7)
    np.testing.assert_allclose(ours.inv().as_matrix(), theirs.inv().as_matrix(), atol=1e-13)
    v = rng.normal(size=3)
    np.testing.assert_allclose(ours.apply(v), theirs.apply(v), atol=1e-13)
    np.testing.assert_allclose(ours.mean().as_matrix(), theirs.mean().as_matrix(), atol=1e-12)


# --- documented differences -----------------------------------------------------------------


def test_gimbal_lock_warns_and_stays_exact() -> None:
    """Near lock scipy warns and zeroes the third angle (off by up to 1e-7 rad); slerp.scipy
    warns the same way and returns an exact decomposition."""
    r = Rotation.from_euler("xyz", [0.3, np.pi / 2 - 3e-8, 0.2])
    with pytest.warns(UserWarning, match="Gimbal lock detected"):
        e = r.as_euler("xyz")
    assert Rotation.from_euler("xyz", e).approx_equal(r, atol=1e-15)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        e_s = SR.from_quat(r.as_quat()).as_euler("xyz")
    assert not SR.from_euler("xyz", e_s).approx_equal(SR.from_quat(r.as_quat()), atol=1e-9)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r.as_euler("xyz", suppress_warnings=True)
        Rotation.from_euler("xyz", [0.3, 1.0, 0.2]).as_euler("xyz")


def test_not_unique_is_an_error() -> None:
    with pytest.raises(DegenerateError, match="not unique"):
        Rotation.from_quat(np.eye(4)).mean()
    with pytest.raises(DegenerateError, match="not uniquely"):
        Rotation.align_vectors([[1.0, 0, 0], [2.0, 0, 0]], [[0, 1.0, 0], [0, 3.0, 0]])


@pytest.mark.parametrize("name", ["I", "O", "T", "C1", "C5", "D1", "D4", "D7"])
@pytest.mark.parametrize("axis", ["X", "y", "Z"])
def test_groups_are_scipys_sets(name: str, axis: str) -> None:
    ours = Rotation.create_group(name, axis).as_quat(canonical=True)
    theirs = SR.create_group(name, axis).as_quat(canonical=True)
    assert ours.shape == theirs.shape
    d = np.abs(ours[:, None, :] - theirs[None, :, :]).max(axis=-1)
    assert np.all(d.min(axis=1) < 1e-12) and np.all(d.min(axis=0) < 1e-12)


def test_messages_and_types() -> None:
    with pytest.raises(DegenerateError, match=r"Found zero norm quaternions in `quat`\. \(q\[1\]"):
        Rotation.from_quat([[0, 0, 0, 1.0], [0, 0, 0, 0]])
    with pytest.raises(NonFiniteError):
        Rotation.from_quat([0, 0, np.nan, 1.0])
    with pytest.raises(DegenerateError, match=r"Non-positive determinant .* matrix \(1,\)"):
        Rotation.from_matrix(np.stack([np.eye(3), np.diag([1.0, 1, -1])]))
    with pytest.raises(SlerpError) as info:
        Rotation.from_euler("xyz", [1.0, 2.0])
    assert isinstance(info.value, ValueError)
    with pytest.raises(InvalidArgumentError, match="Expected axes from `seq`"):
        Rotation.from_euler("xyq", [1.0, 2.0, 3.0])
    with pytest.raises(TypeError, match="real numbers"):
        Rotation.from_quat("abcd")
    r = Rotation.random(3, rng=0)
    assert r.__mul__(2) is NotImplemented
    with pytest.raises(TypeError):
        r * 2  # type: ignore[operator]


def test_pickle_copy_and_setitem() -> None:
    r = Rotation.random(shape=(2, 3), rng=1)
    for x in (pickle.loads(pickle.dumps(r)), copy.deepcopy(r), copy.copy(r)):
        np.testing.assert_array_equal(x.as_quat(), r.as_quat())
    tf = RigidTransform.from_components(np.ones(3), r)
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(tf)).as_matrix(), tf.as_matrix())
    q = r.as_quat()
    q[0, 0] = 9  # as_quat is a copy
    assert r.as_quat()[0, 0, 0] != 9
    r[0, 1] = Rotation.identity()
    np.testing.assert_array_equal(r.as_quat()[0, 1], [0, 0, 0, 1.0])
    assert r.shape == (2, 3) and not r.single and len(r) == 2


def test_copy_flags() -> None:
    q = np.array([[0, 0, 0, 1.0], [0, 0, 1.0, 0]])
    shared = Rotation(q, normalize=False, copy=False)
    q[0, 3] = -1.0
    assert shared.as_quat()[0, 3] == -1.0  # copy=False keeps the float64 array itself
    own = Rotation(q, normalize=False)
    q[0, 3] = 1.0
    assert own.as_quat()[0, 3] == -1.0
    listed = Rotation([[0, 0, 0, 1]], normalize=False, copy=False)  # converted: a new array
    assert listed.as_quat().dtype == np.float64
