"""Euler angles for writing: quaternions to angles that do not jump between frames."""

from __future__ import annotations

import math
from typing import cast

import numpy as np
from numpy.typing import NDArray

from slerp.convert import as_euler
from slerp.options import EulerSeq

F64Array = NDArray[np.float64]


def is_tait_bryan(seq: str) -> bool:
    return len(seq) == 3 and len({c.lower() for c in seq}) == 3


def alternative(e: F64Array, seq: str) -> F64Array:
    """The other Euler triple of the same rotations (radians): ``(a + π, π − b, c + π)`` for
    Tait–Bryan sequences, ``(a + π, −b, c + π)`` for proper ones."""
    alt: F64Array = e.copy()
    alt[..., 0] += np.pi
    alt[..., 2] += np.pi
    alt[..., 1] = (np.pi - e[..., 1]) if is_tait_bryan(seq) else -e[..., 1]
    return alt


def _wrap_near(x: F64Array, ref: F64Array) -> F64Array:
    out: F64Array = x - 2 * np.pi * np.round((x - ref) / (2 * np.pi))
    return out


def continuous_euler(
    q: np.ndarray, seq: str, degrees: bool, reference: np.ndarray | None = None
) -> F64Array:
    """Euler angles ``(K, 3)`` of unit quaternions ``q`` in ``seq``, choosing for each key one
    of its two Euler triples, shifted by whole turns.

    With ``reference`` (``(K, 3)``, same unit: the angles the file had at those keys) each key
    takes the triple nearest to its reference, so unchanged keys come out as the file wrote
    them and changed ones stay on the file's branch. Without, the keys follow each other
    continuously from the principal triple of the first: each takes the triple nearest to the
    previous key's, so no angle jumps by a turn, and the middle angle may leave its principal
    range rather than make the other two jump by 180°.
    """
    # ``seq`` comes from a file's channel order or layout, checked by its reader; as_euler
    # checks it again at run time (InvalidArgumentError), so the cast only names its type.
    e1 = as_euler(np.asarray(q, dtype=np.float64), cast(EulerSeq, seq), degrees=False)
    e1 = e1.reshape(-1, 3)
    if e1.shape[0] == 0:
        return e1
    e2 = alternative(e1, seq)
    if reference is not None:
        ref = np.asarray(reference, dtype=np.float64).reshape(-1, 3)
        ref = np.radians(ref) if degrees else ref
        c1, c2 = _wrap_near(e1, ref), _wrap_near(e2, ref)
        d1 = np.abs(c1 - ref).sum(axis=1)
        d2 = np.abs(c2 - ref).sum(axis=1)
        out = np.where((d2 < d1 - 1e-12)[:, None], c2, c1)
        return np.degrees(out) if degrees else out
    tau = 2 * math.pi
    out = np.empty_like(e1)
    prev = list(e1[0])
    for k, (a, b) in enumerate(zip(e1.tolist(), e2.tolist())):
        ca = [x - tau * round((x - p) / tau) for x, p in zip(a, prev)]
        cb = [x - tau * round((x - p) / tau) for x, p in zip(b, prev)]
        da = sum(abs(x - p) for x, p in zip(ca, prev))
        db = sum(abs(x - p) for x, p in zip(cb, prev))
        prev = cb if db < da - 1e-12 else ca
        out[k] = prev
    return np.degrees(out) if degrees else out
