"""Every input form of every public array function gives the contiguous call's bits.

For each public function on arrays (the elementwise ones and the reductions), each array
argument in turn is passed in another form — a list, a strided view, a negative-stride view,
Fortran order, a misaligned buffer, another byte order, float32 beside float64 arguments, a
numpy scalar or 0-d array (scalar arguments), one item broadcast against the batch ((1, ...)
against (N, ...)) — and the result must equal, bit for bit and in dtype and shape, the call on
contiguous float64 arrays of the same values (with the broadcast argument materialised, the
float32 one widened exactly). Issue 30: no input form falls to another code path's answers.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import slerp

N = 5
RNG = np.random.default_rng(30)


def _unit(n: int, d: int) -> np.ndarray:
    x = RNG.normal(size=(n, d))
    return x / np.linalg.norm(x, axis=-1, keepdims=True)


def _data(kind: str) -> np.ndarray:
    """N items of one argument kind, exactly representable in float32 where a form needs it
    (so that the float32 form holds the same values)."""
    q = slerp.normalize(_unit(N, 4).astype(np.float32).astype(np.float64))
    if kind == "q":
        return q
    if kind == "q32":  # unit in float32 too
        return slerp.normalize(q.astype(np.float32)).astype(np.float64)
    if kind == "v":
        return RNG.normal(size=(N, 3)).astype(np.float32).astype(np.float64)
    if kind == "t":
        return RNG.uniform(-0.5, 1.5, N).astype(np.float32).astype(np.float64)
    if kind == "w":
        return RNG.uniform(0.5, 2.0, N).astype(np.float32).astype(np.float64)
    if kind == "m":
        return slerp.as_matrix(q)
    if kind == "h":
        return slerp.dq_as_matrix(slerp.dq_from_rt(q, RNG.normal(size=(N, 3))))
    if kind == "d":
        return slerp.dq_from_rt(q, RNG.normal(size=(N, 3)))
    if kind == "x":
        return RNG.normal(size=(N, 6)) * 0.5
    if kind == "a":  # one angle per item, (N, 1)
        return RNG.uniform(-3.0, 3.0, (N, 1)).astype(np.float32).astype(np.float64)
    if kind == "e":
        return RNG.uniform(-1.0, 1.0, (N, 3)).astype(np.float32).astype(np.float64)
    if kind == "n":  # vectors of any R^n: unit 5-vectors
        return _unit(N, 5)
    raise AssertionError(kind)


# name -> (call, argument kinds, elementwise (broadcasts / takes scalars))
FUNCS: dict[str, tuple[Callable[..., Any], str, bool]] = {
    "multiply": (slerp.multiply, "qq", True),
    "dot": (slerp.dot, "qq", True),
    "angle_between": (slerp.angle_between, "qq", True),
    "conjugate": (slerp.conjugate, "q", True),
    "inverse": (slerp.inverse, "q", True),
    "normalize": (slerp.normalize, "q", True),
    "exp": (slerp.exp, "q", True),
    "log": (slerp.log, "q", True),
    "power": (slerp.power, "qt", True),
    "canonical": (slerp.canonical, "q", True),
    "magnitude": (slerp.magnitude, "q", True),
    "rotate": (slerp.rotate, "qv", True),
    "rotate_inverse": (lambda q, v: slerp.rotate(q, v, inverse=True), "qv", True),
    "as_matrix": (slerp.as_matrix, "q", True),
    "as_matrix_h": (lambda q: slerp.as_matrix(q, homogeneous=True), "q", True),
    "from_matrix": (slerp.from_matrix, "m", True),
    "from_matrix_h": (slerp.from_matrix, "h", True),
    "as_euler": (lambda q: slerp.as_euler(q, "ZYX"), "q", True),
    "from_euler": (lambda e: slerp.from_euler("XYZ", e), "e", True),
    "from_euler_1": (lambda a: slerp.from_euler("z", a), "a", True),
    # one axis, one angle as a scalar (test_scalar_forms only)
    "from_euler_scalar": (lambda a: slerp.from_euler("z", a), "t", True),
    "as_rotvec": (slerp.as_rotvec, "q", True),
    "from_rotvec": (slerp.from_rotvec, "v", True),
    "as_axis_angle": (slerp.as_axis_angle, "q", True),
    "from_axis_angle": (slerp.from_axis_angle, "vt", True),
    "as_wxyz": (slerp.as_wxyz, "q", True),
    "from_wxyz": (slerp.from_wxyz, "q", True),
    "slerp": (slerp.slerp, "qqt", True),
    "slerp_oriented": (lambda a, b, t: slerp.slerp(a, b, t, "oriented"), "qqt", True),
    "nlerp": (slerp.nlerp, "qqt", True),
    "lerp": (slerp.lerp, "qqt", True),
    "slerp_nd": (slerp.slerp_nd, "nnt", True),
    "lin_euler": (lambda a, b, t: slerp.lin_euler(a, b, t, "XYZ"), "eet", True),
    "lin_mat": (slerp.lin_mat, "mmt", True),
    "bisect": (slerp.bisect, "qq", True),
    "double": (slerp.double, "qq", True),
    "from_two_vectors": (slerp.from_two_vectors, "vv", True),
    "look_rotation": (slerp.look_rotation, "vv", True),
    "dq_from_rt": (slerp.dq_from_rt, "qv", True),
    "dq_as_rt": (slerp.dq_as_rt, "d", True),
    "dq_multiply": (slerp.dq_multiply, "dd", True),
    "dq_inverse": (slerp.dq_inverse, "d", True),
    "dq_normalize": (slerp.dq_normalize, "d", True),
    "dq_power": (slerp.dq_power, "dt", True),
    "dq_transform": (slerp.dq_transform, "dv", True),
    "dq_as_matrix": (slerp.dq_as_matrix, "d", True),
    "dq_from_matrix": (slerp.dq_from_matrix, "h", True),
    "dq_as_exp_coords": (slerp.dq_as_exp_coords, "d", True),
    "dq_from_exp_coords": (slerp.dq_from_exp_coords, "x", True),
    "sclerp": (slerp.sclerp, "ddt", True),
    "dlb": (slerp.dlb, "ddt", True),
    "mean": (slerp.mean, "q", False),
    "mean_weighted": (slerp.mean, "qw", False),
    "unflip": (slerp.unflip, "q", False),
    "local_speed": (slerp.local_speed, "q", False),
    "align_vectors": (slerp.align_vectors, "vv", False),
    "dlb_blend": (slerp.dlb_blend, "d", False),
}

ARGS = {name: [_data(k) for k in kinds] for name, (_, kinds, _) in FUNCS.items()}


def _unaligned(a: np.ndarray) -> np.ndarray:
    buf = np.zeros(a.nbytes + 1, dtype=np.uint8)
    u = np.frombuffer(buf.data, dtype=a.dtype, count=a.size, offset=1).reshape(a.shape)
    u[...] = a
    assert not u.flags.aligned
    return u


def _strided(a: np.ndarray) -> np.ndarray:
    big = np.zeros(a.shape[:-1] + (2 * a.shape[-1],) if a.ndim else (2,), dtype=a.dtype)
    view = big[..., ::2]
    view[...] = a
    return view


def _negative(a: np.ndarray) -> np.ndarray:
    r = np.ascontiguousarray(a[::-1])[::-1]
    assert r.strides[0] < 0
    return r


# form -> (what the argument becomes, what the contiguous reference takes, elementwise only)
FORMS: dict[str, tuple[Callable[[np.ndarray], Any], Callable[[np.ndarray], Any], bool]] = {
    "list": (lambda a: a.tolist(), lambda a: a, False),
    "tuple_items": (lambda a: tuple(a), lambda a: a, False),
    "strided": (_strided, lambda a: a, False),
    "negative_stride": (_negative, lambda a: a, False),
    "fortran": (np.asfortranarray, lambda a: a, False),
    "unaligned": (_unaligned, lambda a: a, False),
    "byte_swapped": (lambda a: a.astype(a.dtype.newbyteorder()), lambda a: a, False),
    "float32_beside_float64": (
        lambda a: a.astype(np.float32),
        lambda a: a.astype(np.float32).astype(np.float64),
        False,
    ),
    "broadcast_first_item": (lambda a: a[:1], lambda a: np.broadcast_to(a[:1], a.shape), True),
}
SCALAR_FORMS: dict[str, Callable[[float], Any]] = {
    "python_float": float,
    "numpy_float64": np.float64,
    "zero_d_array": np.array,
    "zero_d_strided": lambda x: np.array([x, 0.0])[::2].reshape(()),
}


def _outcome(r: Any) -> Any:
    if isinstance(r, tuple):
        return tuple(_outcome(x) for x in r)
    a = np.asarray(r)
    return (type(r), a.dtype, a.shape, a.tobytes())


def _cases() -> list[Any]:
    out = []
    for name, (_, kinds, elementwise) in FUNCS.items():
        if name == "from_euler_scalar":
            continue
        for i in range(len(kinds)):
            for form, (_, _, ew_only) in FORMS.items():
                if ew_only and not elementwise:
                    continue
                if form in ("float32_beside_float64", "broadcast_first_item") and len(kinds) == 1:
                    continue  # nothing to mix or broadcast against (float32: test_float32_forms)
                out.append(pytest.param(name, i, form, id=f"{name}-{i}-{form}"))
    return out


@pytest.mark.parametrize(("name", "i", "form"), _cases())
def test_form_gives_the_contiguous_bits(name: str, i: int, form: str) -> None:
    f, kinds, _ = FUNCS[name]
    args = ARGS[name]
    make, ref_of, _ = FORMS[form]
    if form == "float32_beside_float64" and kinds[i] in "qd":
        # a float32 quaternion argument must be unit in float32
        a32 = ARGS[name][i].astype(np.float32)
        if kinds[i] == "q":
            a32 = slerp.normalize(a32)
        else:
            a32 = slerp.dq_normalize(a32)
        args = list(args)
        args[i] = a32.astype(np.float64)
    got_args = list(args)
    got_args[i] = make(args[i])
    ref_args = [np.ascontiguousarray(a) for a in args]
    ref_args[i] = np.ascontiguousarray(ref_of(args[i]))
    try:
        want = _outcome(f(*ref_args))
    except slerp.SlerpError as e:  # the reference refuses: the form must too, alike
        with pytest.raises(type(e)) as got:
            f(*got_args)
        assert str(got.value) == str(e)
        return
    assert _outcome(f(*got_args)) == want


def _scalar_cases() -> list[Any]:
    out = []
    for name, (_, kinds, elementwise) in FUNCS.items():
        if not elementwise or "t" not in kinds:
            continue
        for form in SCALAR_FORMS:
            for batch in ("one",) if name == "from_euler_scalar" else ("one", "many"):
                out.append(pytest.param(name, form, batch, id=f"{name}-{form}-{batch}"))
    return out


@pytest.mark.parametrize(("name", "form", "batch"), _scalar_cases())
def test_scalar_forms_give_the_contiguous_bits(name: str, form: str, batch: str) -> None:
    """A scalar argument (t, an angle) as a Python float, a numpy scalar or a 0-d array:
    the result of the call with that value broadcast, on one item or on N."""
    f, kinds, _ = FUNCS[name]
    i = kinds.index("t")
    args = [a[0] if batch == "one" else a for a in ARGS[name]]
    value = float(ARGS[name][i][1])
    got_args = list(args)
    got_args[i] = SCALAR_FORMS[form](value)
    ref_args = [np.ascontiguousarray(a) for a in args]
    ref_args[i] = np.full(np.shape(args[i]), value)
    want = f(*ref_args)
    assert _outcome(f(*got_args)) == _outcome(want)


@pytest.mark.parametrize(
    "name", [n for n, (_, _, ew) in FUNCS.items() if ew and n != "from_euler_scalar"]
)
@pytest.mark.parametrize("form", ["strided", "negative_stride", "fortran", "unaligned", "list"])
def test_float32_forms(name: str, form: str) -> None:
    """Every argument float32 (the call computes in float32), one in another layout: the
    contiguous float32 call's bits."""
    f, kinds, _ = FUNCS[name]
    args = []
    for k, a in zip(kinds, ARGS[name]):
        a32 = a.astype(np.float32)
        if k == "q":
            a32 = slerp.normalize(a32)
        elif k == "d":
            a32 = slerp.dq_normalize(a32)
        args.append(a32)
    want = _outcome(f(*args))
    if form == "list":
        # a list is read as float64 (numpy's reading): the call widens to float64
        want = _outcome(f(args[0].tolist(), *(a.astype(np.float64) for a in args[1:])))
    make = FORMS[form][0]
    got_args = [make(args[0]), *args[1:]]
    assert _outcome(f(*got_args)) == want
