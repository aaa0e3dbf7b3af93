"""Shared strategies and helpers for the Python tests."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp


def random_unit(rng: np.random.Generator, n: int | tuple = (), dtype=np.float64) -> np.ndarray:
    shape = (n,) if isinstance(n, int) else tuple(n)
    q = rng.normal(size=shape + (4,))
    return (q / np.linalg.norm(q, axis=-1, keepdims=True)).astype(dtype)


@st.composite
def unit_quaternions(draw):
    """Unit quaternions (x, y, z, w), float64, with components spread over the sphere."""
    v = draw(
        hnp.arrays(np.float64, 4, elements=st.floats(-1, 1, allow_nan=False)).filter(
            lambda a: np.linalg.norm(a) > 0.1
        )
    )
    return v / np.linalg.norm(v)


ts = st.floats(0.0, 1.0, allow_nan=False)
ts_wide = st.floats(-5.0, 5.0, allow_nan=False)


def rot_angle(p, q):
    """Reference rotation angle between unit quaternions, in numpy (no library code)."""
    p = np.asarray(p, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    p = p / np.linalg.norm(p, axis=-1, keepdims=True)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    d = np.linalg.norm(p - q, axis=-1)
    s = np.linalg.norm(p + q, axis=-1)
    return 4 * np.arctan2(np.minimum(d, s), np.maximum(d, s))


def same_rotation(p, q, atol=1e-12):
    return np.all(rot_angle(p, q) <= atol)
