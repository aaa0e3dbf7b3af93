"""The built-in demonstration: the lecture's two-rotation methods side by side, in numbers."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

import slerp as sl
from slerp.options import EulerSeq, Method, Placement

if TYPE_CHECKING:  # rich is the `cli` extra: imported only when a table is printed
    from rich.console import Console

#: The built-in pair: a start and an end orientation as intrinsic ZYX Euler angles, degrees.
SEQ: EulerSeq = "ZYX"
E0 = np.array([0.0, 0.0, 0.0])
E1 = np.array([120.0, 40.0, -30.0])
TS = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
METHODS = ("LinEuler", "LinMat", "Lerp", "nlerp", "Slerp")

#: The built-in keyframe series: times (s) and intrinsic ZYX Euler angles (degrees).
SERIES_TIMES = np.array([0.0, 1.0, 1.5, 3.0, 4.0])
SERIES_EULER = np.array(
    [[0, 0, 0], [90, 20, 0], [120, 60, -30], [200, 30, 10], [260, 0, 0]], dtype=float
)
SERIES_METHODS: tuple[tuple[Method, Placement | None], ...] = (
    ("slerp", None),
    ("squad", None),
    ("bezier", "third"),
    ("bezier", "literal"),
)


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


def print_table(console: Console | None = None) -> None:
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


@dataclass
class KeySpeed:
    method: str
    key: int
    before: float  # deg/s, just before the key
    after: float  # deg/s, at the key (the segment that starts there)


def series_tracks() -> dict[str, sl.Track]:
    """The built-in series as one track per method."""
    out = {}
    for m, p in SERIES_METHODS:
        name = m if p is None else f"{m} ({p})"
        out[name] = sl.Track.from_euler(
            SERIES_TIMES, SEQ, SERIES_EULER, degrees=True, method=m, placement=p
        )
    return out


def key_speeds() -> list[KeySpeed]:
    """Angular speed on both sides of each interior key, for each method."""
    rows_ = []
    for name, tr in series_tracks().items():
        for i in range(1, len(SERIES_TIMES) - 1):
            t = SERIES_TIMES[i]
            before = np.linalg.norm(tr.angular_velocity(np.nextafter(t, -np.inf)))
            after = np.linalg.norm(tr.angular_velocity(t))
            rows_.append(KeySpeed(name, i, float(np.degrees(before)), float(np.degrees(after))))
    return rows_


def print_series(console: Console | None = None, total_frames: int = 60) -> None:
    """Print the keyframe-series table: angular speed at the keys, and frames by angle."""
    from rich.console import Console
    from rich.table import Table

    console = console or Console()
    table = Table(
        title=(
            "A series of 5 keys (t = " + ", ".join(f"{t:g}" for t in SERIES_TIMES) + " s): "
            "angular speed on both sides of each interior key — piecewise slerp jumps, "
            "squad and bezier are continuous"
        )
    )
    for col in ("method", "key", "speed before (°/s)", "speed after (°/s)", "jump (°/s)"):
        table.add_column(col, justify="right")
    ks = key_speeds()
    for k, r in enumerate(ks):
        last = k + 1 == len(ks) or ks[k + 1].method != r.method
        table.add_row(
            r.method,
            str(r.key),
            f"{r.before:.6f}",
            f"{r.after:.6f}",
            f"{r.after - r.before:+.2e}",
            end_section=last,
        )
    console.print(table)
    keys = sl.from_euler(SEQ, SERIES_EULER, degrees=True)
    frames = sl.allocate_frames(keys, total_frames)
    angles = np.degrees(sl.angle_between(keys[:-1], keys[1:]))
    alloc = Table(
        title=f"{total_frames} frames allocated by angle (the lecture's reparametrization)"
    )
    for col in ("interval", "angle (°)", "frames"):
        alloc.add_column(col, justify="right")
    for i, (a, f) in enumerate(zip(angles, frames)):
        alloc.add_row(f"{i} → {i + 1}", f"{a:.3f}", str(int(f)))
    console.print(alloc)
