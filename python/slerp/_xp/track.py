"""``Track`` evaluation in any array-API namespace: rotations, angular velocity and angular
acceleration at query times, for a track whose keys (and times) are arrays of another
namespace, or a numpy track queried at such times.

The same curves as the core (``slerp.Track``'s docstring states them), on the keys the
track interpolates (the first canonical, each next the sign nearer its predecessor: a
parity cumulative sum, no loop). Segment ``i`` holds ``t`` with ``t_i <= t < t_{i+1}`` (the
last key's time: the segment that ends there), ``u = (t − t_i)/h_i``:

* ``"step"``: ``q_i`` (``q_{i+1}`` at ``u = 1``); rates 0.
* ``"slerp"``: ``a w₀(u) + b w₁(u)``, ``w₁ = u sinc(uΩ)/sinc Ω``; its derivatives in closed
  form, ``w₁' = cos(uΩ)/sinc Ω``, ``w'' = −Ω² w`` (finite at Ω = 0: no division by Ω).
* ``"nlerp"``, ``"cubicspline"``: ``p/‖p‖`` of a polynomial ``p(u)`` (the chord; glTF's
  Hermite), with ``q̇``, ``q̈`` of the normalisation from ``ṗ``, ``p̈``.
* ``"squad"``: ``slerp(slerp(q_i, q_{i+1}, u), slerp(s_i, s_{i+1}, u), 2u(1 − u))`` with the
  inner points ``s_i = q_i exp(X_i/2)`` of the core; rotations only (its rates: numpy
  only for now, ``NotImplementedError``).

Rates: ``ω = 2 q̇ q*`` (space) or ``2 q* q̇`` (body); ``dω/dt = 2 (q̈ q* + q̇ q̇*)``, its body
form ``R(q)ᵀ dω/dt``. Extrapolation: ``"clamp"`` holds the ends (rates 0 there),
``"cycle"`` wraps the time, ``"extend"`` continues the end segments, ``"error"`` raises the
numpy track's error eagerly and gives NaN under ``jit``. The other methods
(``"bezier"``, ``"lin_euler"``, ``"lin_mat"``, ``"rotation_spline"``) and Kochanek–Bartels
parameters raise ``NotImplementedError`` naming them (numpy only for now).
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

from slerp._xp import algebra as _alg
from slerp._xp import interp as _ip
from slerp._xp._base import Args, host, nan_where, not_finite, not_unit, sinc_sq, sumsq

#: the methods evaluated here (rates: all but squad)
METHODS = ("step", "nlerp", "slerp", "squad", "cubicspline")


def _cos_sq(xp: Any, x2: Any) -> Any:
    """``cos √x2``, smooth (and differentiable) at 0."""
    small = x2 < 1e-8
    x2s = xp.where(small, xp.ones_like(x2), x2)
    return xp.where(small, 1.0 - x2 / 2.0 + x2 * x2 / 24.0, xp.cos(xp.sqrt(x2s)))


class XTrack:
    """A track's arrays in one namespace, and its evaluation (see the module docstring)."""

    def __init__(
        self,
        xp: Any,
        times: Any,
        keys: Any,
        method: str,
        extrapolate: str,
        tangents: tuple[Any, Any],
        twin: Any,
        lazy: bool,
        bad: Any = None,
    ) -> None:
        if method not in METHODS:
            raise NotImplementedError(
                f"Track method {method!r} with arrays of {xp.__name__}: numpy only for now "
                f"(the array-API path has {', '.join(METHODS)})"
            )
        self.xp = xp
        self.times = times
        self.keys = keys
        self.method = method
        self.extrapolate = extrapolate
        self.tangents = tangents
        self.twin = twin  # the numpy Track (eager errors), None under jit
        self.lazy = lazy
        self.bad = bad  # under jit: bad keys → every result NaN
        self.inner = self._inner() if method == "squad" else None

    # --- construction -------------------------------------------------------------------

    @classmethod
    def of_arrays(
        cls,
        xp: Any,
        times: Any,
        rotations: Any,
        method: str,
        extrapolate: str,
        in_tangents: Any,
        out_tangents: Any,
        twin_args: dict[str, Any],
    ) -> XTrack:
        """A track built from arrays of ``xp``: eagerly the numpy ``Track`` of host copies
        checks everything (its errors, its messages); under ``jit`` bad keys give NaN."""
        vals = [times, rotations] + [x for x in (in_tangents, out_tangents) if x is not None]
        a = Args(xp, *vals)
        t, r = a.values[0], a.values[1]
        tans = tuple(a.values[2:4]) if method == "cubicspline" else (None, None)
        twin = None
        bad = None
        if not a.lazy:
            slerp_track = sys.modules["slerp.track"]
            twin = slerp_track.Track(
                host(times),
                host(rotations),
                method,
                extrapolate=extrapolate,
                in_tangents=host(in_tangents),
                out_tangents=host(out_tangents),
                **twin_args,
            )
        else:
            h = t[1:, ...] - t[:-1, ...]
            bad = (
                xp.any(not_unit(xp, r, a.unit_tol)) | ~xp.all(h > 0) | xp.any(not_finite(xp, t, 0))
            )
            if method == "cubicspline":
                bad = bad | xp.any(not_finite(xp, tans[0], 1)) | xp.any(not_finite(xp, tans[1], 1))
        if twin is not None and method not in METHODS:
            pass  # refused below, by name
        if method != "cubicspline":
            r = _alg.unit(xp, r)
            r = r * _alg.canonical_sign(xp, r[0:1, ...])[..., None]
            d = xp.sum(r[1:, ...] * r[:-1, ...], axis=-1)
            flips = xp.cumulative_sum(xp.astype(d < 0, xp.int64), axis=0)
            odd = xp.concat([xp.zeros_like(flips[:1, ...]), flips]) % 2 == 1
            r = xp.where(odd[..., None], -r, r)
        return cls(xp, t, r, method, extrapolate, tans, twin, a.lazy, bad)

    @classmethod
    def of_numpy(cls, xp: Any, track: Any, like: Any) -> XTrack:
        """A numpy track's keys as constants of ``xp`` (on ``like``'s device and dtype)."""
        import array_api_compat as compat

        dev = compat.device(like)
        dt = xp.float32 if like.dtype == xp.float32 else xp.float64

        def conv(x: Any) -> Any:
            return (
                None
                if x is None
                else xp.asarray(np.asarray(x, dtype=np.float64), dtype=dt, device=dev)
            )

        tans = (conv(track.in_tangents), conv(track.out_tangents))
        return cls(
            xp, conv(track.times), conv(track.rotations), track.method, track.extrapolate,
            tans, track, False,
        )  # fmt: skip

    def _inner(self) -> Any:
        """Squad's inner points ``s_i = q_i exp(X_i/2)``, ``X_i = −(h_i L⁻ + h_{i−1} L⁺) /
        (h_{i−1} + h_i)``, ``L± = log(q_i* q_{i±1})``; open ends ``s = q``, cyclic ends with the
        wrap-around neighbours."""
        xp, q, t = self.xp, self.keys, self.times
        h = t[1:, ...] - t[:-1, ...]
        cyc = self.extrapolate == "cycle"
        if cyc:
            prev = xp.concat([q[-2:-1, ...], q[:-1, ...]])
            nxt = xp.concat([q[1:, ...], q[1:2, ...]])
            hp = xp.concat([h[-1:, ...], h])
            hn = xp.concat([h, h[:1, ...]])
        else:
            prev, nxt = xp.concat([q[:1, ...], q[:-1, ...]]), xp.concat([q[1:, ...], q[-1:, ...]])
            hp, hn = xp.concat([h[:1, ...], h]), xp.concat([h, h[-1:, ...]])
        conj = _alg.conj(xp, q)
        lm = _alg.qlog(xp, _alg.mul(xp, conj, _ip.path_end(xp, q, prev, True)))
        lp = _alg.qlog(xp, _alg.mul(xp, conj, _ip.path_end(xp, q, nxt, True)))
        x = -(hn[..., None] * lm + hp[..., None] * lp) / (hp + hn)[..., None]
        s = _alg.mul(xp, q, _alg.qexp(xp, x / 2.0))
        if not cyc:
            end = xp.zeros_like(h[:1, ...]) == 0
            inner = (
                xp.concat([end, xp.zeros_like(h[1:, ...]) != 0, end]) if q.shape[0] > 2 else None
            )
            mask = inner if inner is not None else xp.ones_like(t) == 1
            s = xp.where(mask[..., None], q, s)
        return s

    # --- evaluation ---------------------------------------------------------------------

    def _segments(self, tq: Any) -> tuple[Any, Any, Any, Any, Any]:
        """``(i, u, h, inside, bad)`` per query (flat)."""
        xp, tk = self.xp, self.times
        k = tk.shape[0]
        t0, t1 = tk[0], tk[-1]
        inside = (tq >= t0) & (tq <= t1)
        bad = ~xp.isfinite(tq)
        if self.extrapolate == "clamp":
            tq = xp.where(tq < t0, t0, xp.where(tq > t1, t1, tq))
        elif self.extrapolate == "cycle":
            rem = xp.remainder(tq - t0, t1 - t0)
            tq = xp.where(inside, tq, t0 + rem)  # in range (the last key time too): as is
            inside = xp.ones_like(inside)
        elif self.extrapolate == "extend":
            inside = xp.ones_like(inside)
        else:
            bad = bad | ~inside
        tqs = xp.where(bad, t0, tq)
        i = xp.searchsorted(tk, tqs, side="right") - 1
        i = xp.where(i < 0, xp.zeros_like(i), xp.where(i > k - 2, xp.full_like(i, k - 2), i))
        h = tk[1:, ...] - tk[:-1, ...]
        hi = xp.take(h, i)
        u = (tqs - xp.take(tk, i)) / hi
        return i, u, hi, inside, bad

    def jets(self, t: Any, order: int) -> tuple[Any, Any, Any, tuple[int, ...]]:
        """``q``, ``q̇``, ``q̈`` (the last two None below ``order``), flat, and the query shape."""
        xp = self.xp
        a = Args(xp, t, self.times)
        tq = xp.reshape(a.values[0], (-1,))
        shape = tuple(a.values[0].shape)
        if not a.lazy and self.twin is not None and not self.lazy:
            tb = ~xp.isfinite(tq)
            if self.extrapolate == "error":
                tb = tb | (tq < self.times[0]) | (tq > self.times[-1])
            if bool(xp.any(tb)):
                self.twin(host(t))  # numpy's error
        i, u, h, inside, bad = self._segments(tq)
        q0, q1 = xp.take(self.keys, i, axis=0), xp.take(self.keys, i + 1, axis=0)
        uu = u[..., None]
        dq = ddq = None
        m = self.method
        if m == "step":
            q = xp.where(uu >= 1, q1, q0)
            if order:
                dq = xp.zeros_like(q)
                ddq = xp.zeros_like(q)
        elif m == "slerp":
            q, _ = _ip.arc_blend(xp, q0, q1, u)
            if order:
                om2, _ = _ip.omega_sq(xp, q0, q1)
                s = sinc_sq(xp, om2)
                v = 1.0 - u
                d0 = -_cos_sq(xp, v * v * om2) / s
                d1 = _cos_sq(xp, u * u * om2) / s
                dq = (d0[..., None] * q0 + d1[..., None] * q1) / h[..., None]
                ddq = -(om2 / (h * h))[..., None] * q
        elif m == "squad":
            if order:
                raise NotImplementedError(
                    "Track.angular_velocity / angular_acceleration of a squad track with arrays "
                    f"of {xp.__name__}: numpy only for now (its rotations are here)"
                )
            assert self.inner is not None
            s0, s1 = xp.take(self.inner, i, axis=0), xp.take(self.inner, i + 1, axis=0)
            p, _ = _ip.arc_blend(xp, q0, q1, u)
            r, _ = _ip.arc_blend(xp, s0, s1, u)
            q, _ = _ip.arc_blend(xp, p, r, 2.0 * u * (1.0 - u))
            q = xp.where(uu == 0, q0, xp.where(uu == 1, q1, q))
        else:
            if m == "nlerp":
                p = (1.0 - uu) * q0 + uu * q1
                dp = (q1 - q0) / h[..., None]
                ddp = xp.zeros_like(p)
            else:  # cubicspline: glTF's Hermite
                ta, tb = self.tangents
                b0, a1 = xp.take(tb, i, axis=0), xp.take(ta, i + 1, axis=0)
                hh = h[..., None]
                u2, u3 = uu * uu, uu * uu * uu
                p = (
                    (2 * u3 - 3 * u2 + 1) * q0 + hh * (u3 - 2 * u2 + uu) * b0
                    + (-2 * u3 + 3 * u2) * q1 + hh * (u3 - u2) * a1
                )  # fmt: skip
                dp = (
                    (6 * u2 - 6 * uu) * q0 + hh * (3 * u2 - 4 * uu + 1) * b0
                    + (-6 * u2 + 6 * uu) * q1 + hh * (3 * u2 - 2 * uu) * a1
                ) / hh  # fmt: skip
                ddp = (
                    (12 * uu - 6) * q0 + hh * (6 * uu - 4) * b0
                    + (-12 * uu + 6) * q1 + hh * (6 * uu - 2) * a1
                ) / (hh * hh)  # fmt: skip
                bad = bad | (sumsq(xp, p) == 0)
            q, dq, ddq = _normalized(xp, p, dp, ddp)
            q = xp.where(uu == 0, q0, xp.where(uu == 1, q1, q))  # the keys exactly
        if order and self.extrapolate == "clamp":
            zero = xp.zeros_like(q)
            dq = xp.where(inside[..., None], dq, zero)
            ddq = xp.where(inside[..., None], ddq, zero)
        if self.bad is not None:
            bad = bad | self.bad
        q = nan_where(xp, bad, q)
        if order:
            dq, ddq = nan_where(xp, bad, dq), nan_where(xp, bad, ddq)
        return q, dq, ddq, shape

    def __call__(self, t: Any) -> Any:
        q, _, _, shape = self.jets(t, 0)
        return self.xp.reshape(q, shape + (4,))

    def angular(self, t: Any, accel: bool, body: bool) -> Any:
        xp = self.xp
        q, dq, ddq, shape = self.jets(t, 2)
        qc = _alg.conj(xp, q)
        if not accel:
            w = 2.0 * (_alg.mul(xp, qc, dq) if body else _alg.mul(xp, dq, qc))
            return xp.reshape(w[..., :3], shape + (3,))
        al = 2.0 * (_alg.mul(xp, ddq, qc) + _alg.mul(xp, dq, _alg.conj(xp, dq)))
        if body:  # R(q)ᵀ dω/dt
            al = _alg.mul(
                xp, _alg.mul(xp, qc, al * xp.asarray([1.0, 1.0, 1.0, 0.0], dtype=al.dtype)), q
            )
        return xp.reshape(al[..., :3], shape + (3,))


def _normalized(xp: Any, p: Any, dp: Any, ddp: Any) -> tuple[Any, Any, Any]:
    """``q = p/‖p‖`` and its first two derivatives from those of ``p``:
    ``ṅ = q·ṗ``, ``q̇ = (ṗ − q ṅ)/n``, ``n̈ = (‖ṗ‖² + p·p̈ − ṅ²)/n``,
    ``q̈ = (p̈ − 2 ṅ q̇ − n̈ q)/n``."""
    n2 = sumsq(xp, p)
    n = xp.sqrt(xp.where(n2 > 0, n2, xp.ones_like(n2)))[..., None]
    q = p / n
    nd = xp.sum(q * dp, axis=-1, keepdims=True)
    dq = (dp - q * nd) / n
    ndd = (
        xp.sum(dp * dp, axis=-1, keepdims=True) + xp.sum(p * ddp, axis=-1, keepdims=True) - nd * nd
    ) / n
    ddq = (ddp - 2.0 * nd * dq - ndd * q) / n
    return q, dq, ddq
