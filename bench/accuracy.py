"""Measure slerp's worst-case error against the exact slerp (mpmath, 50 digits), and peers'.

Run: ``.venv/bin/python bench/accuracy.py`` (needs the dev packages: mpmath, scipy,
numpy-quaternion). Prints, per relative angle, the worst rotation-angle error in radians over
random pairs and t in [0, 1], and for slerp also over t in [-5, 5] divided by (1 + |t|).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import slerp  # noqa: E402
from mpref import ANGLES, worst_error  # noqa: E402


def scipy_slerp(q0, q1, t):
    from scipy.spatial.transform import Rotation, Slerp

    return Slerp([0, 1], Rotation.from_quat([q0, q1]))(np.asarray(t, dtype=float)).as_quat()


def npq_slerp(q0, q1, t):
    import quaternion as npq

    a = npq.from_float_array(slerp.as_wxyz(q0))
    b = npq.from_float_array(slerp.as_wxyz(q1))
    return np.array([slerp.from_wxyz(npq.as_float_array(npq.slerp_evaluate(a, b, s))) for s in t])


def f32_storage(q0, q1, t):
    """float32 computed in float32 (the opt-in ``arithmetic="storage"``)."""
    return slerp.slerp(q0, q1, np.asarray(t, dtype=np.float32), arithmetic="storage")


def main(n: int = 40) -> None:
    tin = np.linspace(0, 1, 21)
    tout = np.linspace(-5, 5, 41)
    print(
        f"{'angle (rad)':>14} {'slerp f64':>11} {'f64 |t|<=5':>11} {'slerp f32':>11} "
        f"{'f32 storage':>11} "
        f"{'scipy':>11} {'npquat':>11}"
    )
    for a in ANGLES:
        row = [
            worst_error(a, tin, n, 1),
            worst_error(a, tout, n // 4, 2),
            worst_error(a, tin, n, 3, dtype=np.float32),
            worst_error(a, tin, n, 3, dtype=np.float32, fn=f32_storage),
            worst_error(a, tin, n // 4, 4, fn=scipy_slerp),
            worst_error(a, tin, n // 4, 5, fn=npq_slerp),
        ]
        print(f"{a:14.10g} " + " ".join(f"{v:11.2e}" for v in row))


if __name__ == "__main__":
    main()
