"""Exact slerp of given float inputs, in mpmath at 50 significant digits.

Used by the accuracy tests and by ``bench/accuracy.py``. The reference normalises the float
inputs exactly, takes the short path by the sign of their exact dot product, computes the arc
with the same well-conditioned atan2 formula at 50 digits, and measures the rotation angle
between a result and the reference at 50 digits.
"""

from __future__ import annotations

import mpmath as mp
import numpy as np

mp.mp.dps = 50


def _vec(q):
    return [mp.mpf(float(c)) for c in q]


def _norm(v):
    return mp.sqrt(mp.fsum(c * c for c in v))


def exact_slerp(q0, q1, t, path="short"):
    a = _vec(q0)
    b = _vec(q1)
    na, nb = _norm(a), _norm(b)
    a = [c / na for c in a]
    b = [c / nb for c in b]
    if path == "short" and mp.fsum(x * y for x, y in zip(a, b)) < 0:
        b = [-c for c in b]
    d = _norm([x - y for x, y in zip(a, b)])
    s = _norm([x + y for x, y in zip(a, b)])
    om = 2 * mp.atan2(d, s)
    tt = mp.mpf(float(t))
    if om == 0:
        wa, wb = 1 - tt, tt
    else:
        wa = mp.sin((1 - tt) * om) / mp.sin(om)
        wb = mp.sin(tt * om) / mp.sin(om)
    return [wa * x + wb * y for x, y in zip(a, b)]


def angle_to(ref, q):
    """Rotation angle (radians, as float) between a float quaternion and an mp reference."""
    r = _vec(q)
    nr = _norm(r)
    r = [c / nr for c in r]
    ne = _norm(ref)
    e = [c / ne for c in ref]
    d = _norm([x - y for x, y in zip(r, e)])
    s = _norm([x + y for x, y in zip(r, e)])
    return float(4 * mp.atan2(min(d, s), max(d, s)))


ANGLES = [1e-12, 1e-9, 1e-6, 1e-3, 1.0, np.pi - 1e-6, np.pi - 1e-9]


def pairs(angle, n, seed, dtype=np.float64):
    """n pairs (q0, q1) of float inputs whose relative rotation angle is `angle`."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q0 = rng.normal(size=4)
        q0 /= np.linalg.norm(q0)
        ax = rng.normal(size=3)
        ax /= np.linalg.norm(ax)
        r = np.concatenate([np.sin(angle / 2) * ax, [np.cos(angle / 2)]])
        # Hamilton product q0 * r in float64, written out (no library code)
        x0, y0, z0, w0 = q0
        x1, y1, z1, w1 = r
        q1 = np.array(
            [
                w0 * x1 + x0 * w1 + y0 * z1 - z0 * y1,
                w0 * y1 - x0 * z1 + y0 * w1 + z0 * x1,
                w0 * z1 + x0 * y1 - y0 * x1 + z0 * w1,
                w0 * w1 - x0 * x1 - y0 * y1 - z0 * z1,
            ]
        )
        out.append((q0.astype(dtype), q1.astype(dtype)))
    return out


def worst_error(angle, ts, n=8, seed=0, dtype=np.float64, fn=None):
    """Largest angle between slerp (or `fn`) and the exact slerp over pairs and ts."""
    import slerp

    fn = fn or slerp.slerp
    worst = 0.0
    for q0, q1 in pairs(angle, n, seed, dtype):
        got = fn(q0, q1, np.asarray(ts, dtype=dtype))
        for t, g in zip(ts, got):
            worst = max(
                worst, angle_to(exact_slerp(q0, q1, t), g) / (1 + abs(t) if abs(t) > 1 else 1)
            )
    return worst
