"""The built-in demonstration: the lecture's two-rotation methods side by side, in numbers."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import slerp as sl

#: The built-in pair: a start and an end orientation as intrinsic ZYX Euler angles, degrees.
SEQ = "ZYX"
E0 = np.array([0.0, 0.0, 0.0])
E1 = np.array([120.0, 40.0, -30.0])
TS = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
METHODS = ("LinEuler", "LinMat", "Lerp", "nlerp", "Slerp")


@dataclass
class Row:
    method: str
    t: float
    angle_from_start: float  # degrees
    step_angle: float | None  # degrees, from the previous t
    off_sphere: float  # | |q| - 1 |


def samples(method: str, ts: np.ndarray = TS) -> np.ndarray:
    """Quaternions (not normalised for Lerp) of one method between the built-in pair."""
    q0 = sl.from_euler(SEQ, E0, degrees=True)
    q1 = sl.from_euler(SEQ, E1, degrees=True)
    if method == "LinEuler":
        return sl.from_euler(SEQ, sl.lin_euler(E0, E1, ts, SEQ, degrees=True), degrees=True)
    if method == "LinMat":
        m = sl.lin_mat(sl.as_matrix(q0), sl.as_matrix(q1), ts)
        return sl.unflip(sl.from_matrix(m))
    if method == "Lerp":
        return sl.lerp(q0, q1, ts)
    if method == "nlerp":
        return sl.nlerp(q0, q1, ts)
    if method == "Slerp":
        return sl.slerp(q0, q1, ts)
    raise ValueError(f"unknown method {method!r}")


def rows(ts: np.ndarray = TS) -> list[Row]:
    """The table's rows, for every method and every t."""
    out = []
    for m in METHODS:
        q = samples(m, ts)
        n = np.linalg.norm(q, axis=-1)
        u = q / n[:, None]
        start = sl.angle_between(u[0], u)
        steps = sl.angle_between(u[:-1], u[1:])
        for k, t in enumerate(ts):
            out.append(
                Row(
                    m,
                    float(t),
                    float(np.degrees(start[k])),
                    None if k == 0 else float(np.degrees(steps[k - 1])),
                    float(abs(n[k] - 1.0)),
                )
            )
    return out


def print_table(console=None) -> None:
    """Print the comparison table with rich."""
    from rich.console import Console
    from rich.table import Table

    console = console or Console()
    total = float(np.degrees(sl.angle_between(samples("Slerp")[0], samples("Slerp")[-1])))
    table = Table(
        title=(
            f"From ZYX {E0.tolist()}° to ZYX {E1.tolist()}° (a {total:.3f}° rotation): "
            "Lerp cuts the chord in equal parts, Slerp cuts the angle in equal angles"
        )
    )
    for col in ("method", "t", "angle from start (°)", "step angle (°)", "| |q| - 1 |"):
        table.add_column(col, justify="right")
    for r in rows():
        table.add_row(
            r.method,
            f"{r.t:.2f}",
            f"{r.angle_from_start:.6f}",
            "" if r.step_angle is None else f"{r.step_angle:.6f}",
            f"{r.off_sphere:.2e}",
            end_section=r.t == TS[-1],
        )
    console.print(table)
