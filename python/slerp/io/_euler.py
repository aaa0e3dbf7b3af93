"""Euler angles for writing: quaternions to angles that do not jump between frames."""

from __future__ import annotations

import numpy as np

from slerp.convert import as_euler


def is_tait_bryan(seq: str) -> bool:
    return len(seq) == 3 and len({c.lower() for c in seq}) == 3


def alternative(e: np.ndarray, seq: str) -> np.ndarray:
    """The other Euler triple of the same rotations (radians): ``(a + π, π − b, c + π)`` for
    Tait–Bryan sequences, ``(a + π, −b, c + π)`` for proper ones."""
    alt = e.copy()
    alt[..., 0] += np.pi
    alt[..., 2] += np.pi
    alt[..., 1] = (np.pi - e[..., 1]) if is_tait_bryan(seq) else -e[..., 1]
    return alt


def _wrap_near(x: np.ndarray, ref: np.ndarray) -> np.ndarray:
    return x - 2 * np.pi * np.round((x - ref) / (2 * np.pi))


def continuous_euler(
    q: np.ndarray, seq: str, degrees: bool, anchor: np.ndarray | None = None
) -> np.ndarray:
    """Euler angles ``(K, 3)`` of unit quaternions ``q`` in ``seq``, unwrapped along the keys
    (no angle jumps by more than 180° from one key to the next). With ``anchor`` (the angles
    the file had at the first key, same unit), the first key takes whichever of its two Euler
    triples, shifted by whole turns, is nearest to the anchor, so that unchanged keys come out
    as the file wrote them."""
    e = as_euler(np.asarray(q, dtype=np.float64), seq, degrees=False).reshape(-1, 3)
    if e.shape[0] == 0:
        return e
    if anchor is not None:
        a = np.radians(anchor) if degrees else np.asarray(anchor, dtype=np.float64)
        c1 = _wrap_near(e[0], a)
        alt = alternative(e, seq)
        c2 = _wrap_near(alt[0], a)
        if np.abs(c2 - a).sum() < np.abs(c1 - a).sum() - 1e-12:
            e = alt
        e = np.unwrap(e, axis=0)
        e += (_wrap_near(e[0], a) - e[0])[None, :]
    else:
        e = np.unwrap(e, axis=0)
    return np.degrees(e) if degrees else e
