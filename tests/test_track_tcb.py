"""Kochanek–Bartels keys (``tension``, ``continuity``, ``bias``) for squad and Bézier tracks:
(0, 0, 0) is today's curve bit for bit, the one-sided angular velocities at keys are the
documented KB tangents, tension 1 stops, bias ±1 leans to one chord, continuity breaks C1 in
the documented direction; per-key arrays, q vs −q keys, float32, cyclic seams, bad input."""

import re

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import slerp

METHODS = [("squad", None), ("bezier", "third"), ("bezier", "literal")]
EPS = 1e-9


def _walk(k, seed, lo=0.2, hi=1.3, uniform=False):
    rng = np.random.default_rng(seed)
    h = np.ones(k - 1) if uniform else rng.uniform(0.4, 1.8, k - 1)
    times = np.concatenate([[0.0], np.cumsum(h)])
    ax = rng.normal(size=(k - 1, 3))
    ax /= np.linalg.norm(ax, axis=1)[:, None]
    steps = slerp.from_axis_angle(ax, rng.uniform(lo, hi, k - 1))
    q = [np.array([0.0, 0.0, 0.0, 1.0])]
    for s in steps:
        q.append(slerp.multiply(q[-1], s))
    return times, slerp.normalize(np.array(q))


def _track(times, keys, method, placement, **kw):
    return slerp.Track(times, keys, method, placement=placement, **kw)


def _logs(tr, i):
    """``(L⁻, L⁺)`` of key i (half-angle rotation vectors in the key's frame)."""
    q = tr.rotations
    inv = slerp.inverse(q[i])
    lm = slerp.as_rotvec(slerp.multiply(inv, q[i - 1])) / 2
    lp = slerp.as_rotvec(slerp.multiply(inv, q[i + 1])) / 2
    return lm, lp


def _expected(tr, method, i, t, c, b):
    """World-frame angular velocity (leaving, reaching) key i as the docstring states it."""
    ts = tr.times
    hp, hn = ts[i] - ts[i - 1], ts[i + 1] - ts[i]
    lm, lp = _logs(tr, i)
    ap, bp = (1 - t) * (1 + b) * (1 + c), (1 - t) * (1 - b) * (1 - c)
    am, bm = (1 - t) * (1 + b) * (1 - c), (1 - t) * (1 - b) * (1 + c)
    if method == "squad":
        vo = (ap * -lm + bp * lp) / (hp + hn)
        vi = (am * -lm + bm * lp) / (hp + hn)
    else:
        vo = (ap * -lm / hp + bp * lp / hn) / 2
        vi = (am * -lm / hp + bm * lp / hn) / 2
    q = tr.rotations[i]
    return slerp.rotate(q, 2 * vo), slerp.rotate(q, 2 * vi)


def _one_sided(tr, tk):
    """Angular velocity just after and just before ``tk``."""
    w = tr.angular_velocity(np.array([tk + EPS, tk - EPS]))
    return w[0], w[1]


# --- (0, 0, 0) is today's curve --------------------------------------------------------------


@pytest.mark.parametrize(("method", "placement"), METHODS)
@pytest.mark.parametrize("extrapolate", ["error", "extend", "cycle"])
def test_zero_is_todays_curve_bit_for_bit(method, placement, extrapolate):
    times, keys = _walk(9, 1)
    if extrapolate == "cycle":
        keys[-1] = keys[0]
    base = _track(times, keys, method, placement, extrapolate=extrapolate)
    lo, hi = (times[0], times[-1]) if extrapolate != "extend" else (times[0] - 1, times[-1] + 1)
    t = np.linspace(lo, hi, 2001)
    zeros = [
        {"tension": 0.0, "continuity": 0.0, "bias": 0.0},
        {"tension": np.zeros(9), "continuity": np.zeros(9), "bias": np.zeros(9)},
        {"bias": 0},
    ]
    for kw in zeros:
        tr = _track(times, keys, method, placement, extrapolate=extrapolate, **kw)
        assert np.array_equal(tr(t), base(t))
        assert np.array_equal(tr.angular_velocity(t), base.angular_velocity(t))
        assert np.array_equal(tr.angular_acceleration(t), base.angular_acceleration(t))
        assert np.array_equal(tr._core.controls_a, base._core.controls_a)
        assert np.array_equal(tr._core.controls_b, base._core.controls_b)


def test_zero_squad_points_are_one_point_per_key():
    times, keys = _walk(7, 2)
    s_out, s_in = slerp.squad_controls(keys, times)
    assert s_out.shape == s_in.shape == (7, 4)
    assert np.array_equal(s_out, s_in)
    # Shoemake's formula for uniform times, q_i exp(−(L⁺ + L⁻)/4)
    s_out, _ = slerp.squad_controls(keys)
    tr = slerp.Track(np.arange(7.0), keys, "squad")
    for i in range(1, 6):
        lm, lp = _logs(tr, i)
        ref = slerp.multiply(tr.rotations[i], slerp.from_rotvec(-(lp + lm) / 2))
        assert slerp.angle_between(ref, s_out[i]) < 1e-12
    assert np.array_equal(s_out[[0, -1]], tr.rotations[[0, -1]])


# --- the tangents are the documented ones ----------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    tcb=st.tuples(*(st.floats(-1, 1) for _ in range(3))),
    m=st.sampled_from(METHODS),
)
def test_one_sided_velocities_are_the_kb_tangents(seed, tcb, m):
    method, placement = m
    times, keys = _walk(6, seed)
    t, c, b = tcb
    # at exactly (0, 0, 0) Bézier keeps the lecture's controls (next test)
    assume(method == "squad" or (t, c, b) != (0, 0, 0))
    try:
        tr = _track(times, keys, method, placement, tension=t, continuity=c, bias=b)
    except slerp.DegenerateError as e:
        # refused only where a control would sit a half turn or more from its key (no rotation
        # holds such a tangent): check that it is so at an interior Bezier key, with the
        # tangent the formula gives (a control's angle from its key: f h |w|, f = 1 literal)
        assert "Kochanek-Bartels tangent" in str(e)
        k = int(re.search(r"rotations\[(\d+)\]", str(e)).group(1))
        if method == "bezier" and 1 <= k <= 4:
            plain = _track(times, keys, method, "third")
            eo, ei = _expected(plain, method, k, t, c, b)
            f = 1.0 if placement == "literal" else 1 / 3
            h_out, h_in = times[k + 1] - times[k], times[k] - times[k - 1]
            far = f * max(np.linalg.norm(eo) * h_out, np.linalg.norm(ei) * h_in)
            assert far >= np.pi * (1 - 1e-9), far
        return
    # the documented formula is the tangent for placement "third"; "literal" is 3 times it
    f = 3.0 if placement == "literal" else 1.0
    for i in range(1, 5):
        out, inc = _one_sided(tr, times[i])
        eo, ei = _expected(tr, method, i, t, c, b)
        np.testing.assert_allclose(out, f * eo, atol=1e-6)
        np.testing.assert_allclose(inc, f * ei, atol=1e-6)
        # exactly at the key: the segment that starts there, to rounding
        np.testing.assert_allclose(tr.angular_velocity(times[i]), f * eo, atol=1e-12)


def test_bezier_kb_at_zero_is_the_lecture_tangent_to_third_order():
    # Bézier keys at (0, 0, 0) keep the lecture's Bisect/Double controls; the log-space KB
    # tangent's limit is the mean chord velocity, equal for coaxial keys and to O(θ³) otherwise
    times, keys = _walk(6, 18)
    t = np.linspace(times[0], times[-1], 301)
    axis = slerp.from_axis_angle([0, 0, 1], np.cumsum([0, 0.4, 1.1, 0.3, 0.9, 1.2]))
    a = slerp.Track(times, axis, "bezier")
    b = slerp.Track(times, axis, "bezier", tension=1e-300)
    assert slerp.angle_between(a(t), b(t)).max() < 1e-13
    gaps = []
    for s in (0.2, 0.1):
        times, keys = _walk(6, 18, lo=s, hi=s * 1.5)
        a = slerp.Track(times, keys, "bezier")
        b = slerp.Track(times, keys, "bezier", tension=1e-300)
        w = np.linalg.norm(
            a.angular_velocity(times[1:-1]) - b.angular_velocity(times[1:-1]), axis=1
        )
        gaps.append(w.max())
    assert 0 < gaps[1] < gaps[0] / 6  # halving the steps divides the gap by ~8


@pytest.mark.parametrize(("method", "placement"), METHODS)
def test_tension_one_stops_at_every_key(method, placement):
    times, keys = _walk(7, 3)
    tr = _track(times, keys, method, placement, tension=1.0)
    w = tr.angular_velocity(times)
    assert np.abs(w).max() < 1e-12
    left = tr.angular_velocity(np.nextafter(times[1:], -np.inf))
    assert np.abs(left).max() < 1e-9
    # ... and moves in between, through the keys
    assert np.abs(tr.angular_velocity((times[1:] + times[:-1]) / 2)).min() > 0.1
    assert np.array_equal(tr(times), tr.rotations)
    a, b = (slerp.bezier_controls if method == "bezier" else slerp.squad_controls)(
        keys, times, **({"placement": placement} if placement else {}), tension=1
    )
    if method == "bezier":  # zero tangents: the controls are the keys
        assert slerp.angle_between(a, tr.rotations).max() < 1e-15
        assert slerp.angle_between(b, tr.rotations).max() < 1e-15


@pytest.mark.parametrize(("method", "placement"), METHODS)
def test_tension_scales_the_tangent(method, placement):
    times, keys = _walk(6, 4)
    tr0 = _track(times, keys, method, placement, tension=1e-300)  # log-space KB at ~(0,0,0)
    tr = _track(times, keys, method, placement, tension=0.75)
    w0 = tr0.angular_velocity(times[:-1])
    np.testing.assert_allclose(tr.angular_velocity(times[:-1]), w0 / 4, atol=1e-12)


@pytest.mark.parametrize("method", ["squad", "bezier"])
@pytest.mark.parametrize("b", [1.0, -1.0])
def test_bias_leans_fully_to_one_neighbour(method, b):
    times, keys = _walk(6, 5)
    tr = slerp.Track(times, keys, method, bias=b)
    for i in range(1, 5):
        lm, lp = _logs(tr, i)
        # the one-sided log velocity, world frame: incoming chord for +1, outgoing for −1
        hp, hn = times[i] - times[i - 1], times[i + 1] - times[i]
        chord, h = (-2 * lm, hp) if b > 0 else (2 * lp, hn)
        one_sided = slerp.rotate(tr.rotations[i], chord / h)
        # squad's KB time weighting scales it by 2h/(h_{i-1} + h_i); Bézier's is exact
        scale = 2 * h / (hp + hn) if method == "squad" else 1.0
        out, inc = _one_sided(tr, times[i])
        np.testing.assert_allclose(out, scale * one_sided, atol=1e-6)
        np.testing.assert_allclose(inc, scale * one_sided, atol=1e-6)


def test_bias_on_uniform_times_is_the_one_sided_log_for_both_methods():
    times, keys = _walk(6, 6, uniform=True)
    for method in ("squad", "bezier"):
        tr = slerp.Track(times, keys, method, bias=1.0)
        for i in range(1, 5):
            lm, _ = _logs(tr, i)
            ref = slerp.rotate(tr.rotations[i], -2 * lm)
            np.testing.assert_allclose(tr.angular_velocity(times[i]), ref, atol=1e-12)


@pytest.mark.parametrize(("method", "placement"), METHODS)
@pytest.mark.parametrize("c", [-1.0, -0.4, 0.5])
def test_continuity_breaks_c1_as_documented(method, placement, c):
    times, keys = _walk(6, 7)
    f = 3.0 if placement == "literal" else 1.0
    smooth = _track(times, keys, method, placement, continuity=1e-300)
    tr = _track(times, keys, method, placement, continuity=c)
    for i in range(1, 5):
        o0, i0 = _one_sided(smooth, times[i])
        np.testing.assert_allclose(o0, i0, atol=1e-6)  # c = 0: C1
        out, inc = _one_sided(tr, times[i])
        # the jump 2 (V⁺ − V⁻) = 2c ((−L⁻) w⁻ − L⁺ w⁺), rotated to the world
        lm, lp = _logs(tr, i)
        hp, hn = times[i] - times[i - 1], times[i + 1] - times[i]
        wm, wp = (2 / (hp + hn),) * 2 if method == "squad" else (1 / hp, 1 / hn)
        jump = slerp.rotate(tr.rotations[i], 2 * c * (-lm * wm - lp * wp))
        np.testing.assert_allclose(out - inc, f * jump, atol=1e-6)
        assert np.linalg.norm(out - inc) > 1e-3
        if c == -1.0:  # each side follows its own chord
            np.testing.assert_allclose(
                out, f * slerp.rotate(tr.rotations[i], 2 * lp * wp), atol=1e-6
            )
            np.testing.assert_allclose(
                inc, f * slerp.rotate(tr.rotations[i], -2 * lm * wm), atol=1e-6
            )


# --- per key, signs, dtypes, seams -----------------------------------------------------------


@pytest.mark.parametrize(("method", "placement"), METHODS)
def test_per_key_arrays(method, placement):
    times, keys = _walk(8, 8)
    t = np.linspace(times[0], times[-1], 999)
    a = _track(times, keys, method, placement, tension=0.3, continuity=-0.2, bias=0.4)
    b = _track(
        times,
        keys,
        method,
        placement,
        tension=np.full(8, 0.3),
        continuity=[-0.2] * 8,
        bias=np.full(8, 0.4),
    )
    assert np.array_equal(a(t), b(t))
    # a key's parameters act on its two segments only
    tension = np.zeros(8)
    tension[4] = 0.9
    c = _track(times, keys, method, placement, tension=tension)
    base = _track(times, keys, method, placement)
    near = (t > times[3]) & (t < times[5])
    assert np.array_equal(c(t[~near]), base(t[~near]))
    assert slerp.angle_between(c(t[near]), base(t[near])).max() > 1e-3


@pytest.mark.parametrize(("method", "placement"), METHODS)
def test_q_and_minus_q_keys_give_the_same_track(method, placement):
    times, keys = _walk(7, 9)
    flipped = keys * np.array([1, -1, 1, -1, -1, 1, -1])[:, None]
    kw = {"tension": 0.2, "continuity": [0, 0.3, -0.5, 0.1, 0, 0.2, 0], "bias": -0.3}
    t = np.linspace(times[0], times[-1], 501)
    a = _track(times, keys, method, placement, **kw)
    b = _track(times, flipped, method, placement, **kw)
    assert np.array_equal(a(t), b(t))
    assert np.array_equal(a.angular_velocity(t), b.angular_velocity(t))


@pytest.mark.parametrize(("method", "placement"), METHODS)
def test_float32(method, placement):
    times, keys = _walk(6, 10)
    kw = {"tension": np.float32(0.25), "continuity": 0.5, "bias": np.full(6, -0.5, np.float32)}
    t = np.linspace(times[0], times[-1], 301)
    a = _track(times, keys.astype(np.float32), method, placement, **kw)
    b = _track(times, keys, method, placement, **kw)
    assert a(t).dtype == np.float32 and a.angular_velocity(t).dtype == np.float32
    assert slerp.angle_between(a(t).astype(np.float64), b(t)).max() < 1e-5


@pytest.mark.parametrize(("method", "placement"), METHODS)
def test_cycle_seam(method, placement):
    times, keys = _walk(7, 11)
    keys[-1] = keys[0]
    kw = {"tension": np.array([0.3, 0, 0.2, 0.1, 0, -0.2, 0.3]), "bias": 0.25}
    tr = _track(times, keys, method, placement, extrapolate="cycle", **kw)
    out = tr.angular_velocity(times[0] + EPS)
    inc = tr.angular_velocity(times[-1] - EPS)
    np.testing.assert_allclose(out, inc, atol=1e-6)  # c = 0: C1 at the seam too
    eo, ei = _expected(tr, method, 1, 0.0, 0.0, 0.25)
    f = 3.0 if placement == "literal" else 1.0
    np.testing.assert_allclose(tr.angular_velocity(times[1] + EPS), f * eo, atol=1e-6)
    with pytest.raises(
        slerp.InvalidArgumentError,
        match=r"^tension must be equal at indices 0 and 6 .*got 0.3 and -0.3",
    ):
        _track(
            times,
            keys,
            method,
            placement,
            extrapolate="cycle",
            tension=np.r_[kw["tension"][:-1], -0.3],
        )


def test_open_ends_use_the_mirrored_neighbour():
    times, keys = _walk(5, 12)
    for method in ("squad", "bezier"):
        tr = slerp.Track(times, keys, method, tension=0.5, continuity=0.5, bias=0.5)
        base = slerp.Track(times, keys, method, tension=1e-300)
        # V⁺_0 = (1−t)(1+bc)Δ and V⁻_{K−1} = (1−t)(1−bc)Δ, Δ the end chord's velocity
        np.testing.assert_allclose(
            tr.angular_velocity(times[0]), 0.5 * 1.25 * base.angular_velocity(times[0]), atol=1e-12
        )
        np.testing.assert_allclose(
            tr.angular_velocity(times[-1]),
            0.5 * 0.75 * base.angular_velocity(times[-1]),
            atol=1e-12,
        )


def test_controls_return_in_and_out_points():
    times, keys = _walk(6, 13)
    kw = {"tension": 0.1, "continuity": 0.6, "bias": -0.2}
    s_out, s_in = slerp.squad_controls(keys, times, **kw)
    tr = slerp.Track(times, keys, "squad", **kw)
    assert np.array_equal(s_out, tr._core.controls_a) and np.array_equal(s_in, tr._core.controls_b)
    assert slerp.angle_between(s_out[1:-1], s_in[1:-1]).min() > 1e-3
    a, b = slerp.bezier_controls(keys, times, "literal", **kw)
    assert a.shape == b.shape == (6, 4)
    # segment i of a squad track is slerp(slerp(q_i, q_{i+1}; u), slerp(s⁺_i, s⁻_{i+1}; u); 2u(1−u))
    q = tr.rotations
    i, u = 2, 0.3
    ref = slerp.slerp(
        slerp.slerp(q[i], q[i + 1], u, path="oriented"),
        slerp.slerp(s_out[i], s_in[i + 1], u, path="oriented"),
        2 * u * (1 - u),
        path="oriented",
    )
    assert slerp.angle_between(tr(times[i] + u * (times[i + 1] - times[i])), ref) < 1e-12


# --- bad input ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kw", "err", "match"),
    [
        ({"tension": [0, 0, np.nan, 0, 0]}, slerp.NonFiniteError, r"^tension\[2\] contains NaN"),
        ({"continuity": np.inf}, slerp.NonFiniteError, r"^continuity contains NaN"),
        (
            {"bias": [0.1, 0.2]},
            slerp.InvalidArgumentError,
            r"^bias must be a number or have shape \(5,\)",
        ),
        ({"bias": np.zeros((5, 1))}, slerp.InvalidArgumentError, r"got shape \(5, 1\)"),
    ],
)
def test_bad_values(kw, err, match):
    times, keys = _walk(5, 14)
    for method in ("squad", "bezier"):
        with pytest.raises(err, match=match):
            slerp.Track(times, keys, method, **kw)
        with pytest.raises(err, match=match):
            (slerp.squad_controls if method == "squad" else slerp.bezier_controls)(keys, **kw)


def test_not_numbers_are_type_errors():
    times, keys = _walk(5, 15)
    with pytest.raises(TypeError, match="tension must be an array of real numbers"):
        slerp.Track(times, keys, "squad", tension="high")


@pytest.mark.parametrize("method", ["slerp", "step", "nlerp", "rotation_spline", "lin_mat"])
@pytest.mark.parametrize("name", ["tension", "continuity", "bias"])
def test_other_methods_refuse_tcb(method, name):
    times, keys = _walk(5, 16)
    with pytest.raises(
        slerp.InvalidArgumentError,
        match=rf"^{name} \(Kochanek-Bartels\) is only used by methods 'squad' and 'bezier', "
        rf"not '{method}'",
    ):
        slerp.Track(times, keys, method, **{name: 0.0})


def test_bezier_literal_tangent_past_a_half_turn_is_refused():
    # continuity 1, bias 1 on "literal" placement: the outgoing control would be more than
    # 180 degrees from its key, where no rotation gives the tangent asked for
    times, keys = _walk(6, 0)
    with pytest.raises(slerp.DegenerateError, match=r"rotations\[\d\].*Kochanek-Bartels"):
        slerp.Track(times, keys, "bezier", placement="literal", continuity=1.0, bias=1.0)
    # the same keys with "third" placement hold it
    slerp.Track(times, keys, "bezier", placement="third", continuity=1.0, bias=1.0)
