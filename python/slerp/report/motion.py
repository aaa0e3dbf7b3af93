"""The report's stick figure: a clip's skeleton played as joints and bones, the original beside
versions resampled with slerp, squad and Bézier, and the per-joint error over time.

World positions are slerp's forward kinematics (:func:`slerp.forward_kinematics` of
:meth:`slerp.Clip.sample`) at the viewer's frames; the viewer (``viewer/src/viewer.js``) only
draws them. A resampled version is :meth:`slerp.Clip.resample` at ``resample_fps`` with one
method for every rotation channel (translations and scales linear), sampled at the same frames;
its error is the distance from the original's world position, per joint and frame, in the
clip's length unit (metres; a BVH's own unit when the report is asked for it).
"""

from __future__ import annotations

import base64
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import slerp as sl
from slerp.errors import InvalidArgumentError

#: Viewer frames per second at most, and the most frames (a long clip gets fewer per second).
MOTION_FPS = 30.0
MOTION_FRAMES = 600
#: Keys per second of the resampled versions (default), and their methods.
RESAMPLE_FPS = 10.0
RESAMPLE_METHODS = ("slerp", "squad", "bezier")
#: Colours: the original in dark grey, the methods as in the report's other figures.
ORIGINAL_COLOUR = "#3a3f46"


@dataclass
class Motion:
    """A clip's stick figure: the original and resampled world positions at the viewer's
    frames, and their errors."""

    clip: str  #: the clip's name
    names: tuple[str, ...]  #: joint names
    parents: list[int]  #: parent index per joint (-1: a root)
    times: np.ndarray  #: (n,) viewer frame times, s
    original: np.ndarray  #: (n, J, 3) world positions of the clip as the file plays it
    resampled: dict[str, np.ndarray]  #: method -> (n, J, 3)
    errors: dict[str, np.ndarray]  #: method -> (n, J) distance to the original
    unit: str  #: the length unit, as the page states it
    size: float  #: largest side of the first frame's bounding box (the figure's size)
    resample_fps: float
    keys: int  #: most keys of one channel in the original clip
    source: str = ""
    labels: dict[str, str] = field(default_factory=dict)  #: method -> label
    colours: dict[str, str] = field(default_factory=dict)  #: method -> colour


def pick_clip(clips: Sequence[sl.Clip], name: str | None, path: str = "the file") -> sl.Clip:
    """The clip named ``name`` (exact, else case-insensitive), or the first clip."""
    if not clips:
        raise InvalidArgumentError(f"{path} has no clips")
    if name is None:
        return clips[0]
    for cmp in (lambda a: a, str.lower):
        hits = [c for c in clips if cmp(c.name) == cmp(name)]
        if hits:
            return hits[0]
    shown = ", ".join(repr(c.name) for c in clips[:25]) + (" ..." if len(clips) > 25 else "")
    raise InvalidArgumentError(f"{path} has no clip named {name!r}; its clips: {shown}")


def has_hierarchy(clip: sl.Clip) -> bool:
    """Whether the clip's skeleton has a bone (a joint with a parent): what a stick figure
    needs. Flat skeletons (CSV, JSON tracks) have none."""
    return bool(np.any(clip.skeleton.parents >= 0))


def frame_times(start: float, end: float) -> np.ndarray:
    """The viewer's frames: at most :data:`MOTION_FPS` per second and :data:`MOTION_FRAMES`
    in all, equally spaced from ``start`` through ``end``.

    >>> frame_times(0.0, 2.0).size, frame_times(0.0, 100.0).size, frame_times(1.0, 1.0).size
    (61, 600, 1)
    """
    if not end > start:
        return np.array([start], dtype=np.float64)
    n = int(min(np.floor((end - start) * MOTION_FPS + 1e-9) + 1, MOTION_FRAMES))
    return np.linspace(start, end, max(n, 2))


def world_positions(clip: sl.Clip, times: np.ndarray) -> np.ndarray:
    """``(n, J, 3)`` world positions of every joint of ``clip`` at ``times`` (slerp's FK)."""
    _, pos = sl.forward_kinematics(clip.skeleton, clip.sample(times))
    return np.asarray(pos)


def analyse_motion(
    clip: sl.Clip,
    unit: str,
    *,
    methods: Sequence[str] = RESAMPLE_METHODS,
    resample_fps: float = RESAMPLE_FPS,
    source: str = "",
) -> Motion:
    """The stick figure of ``clip``: the original and each method's resampled version at the
    viewer's frames (:func:`frame_times`), and the per-joint errors.

    Examples
    --------
    >>> import numpy as np, slerp
    >>> sk = slerp.Skeleton(["root", "tip"], [-1, 0], translations=[[0, 0, 0], [1, 0, 0]])
    >>> turn = slerp.from_axis_angle([0, 0, 1], np.radians([0, 90, 180]))
    >>> clip = slerp.Clip(sk, rotations={"root": ([0.0, 1.0, 2.0], turn)})
    >>> m = analyse_motion(clip, "m", methods=["slerp"], resample_fps=1.0)
    >>> m.original.shape, float(m.errors["slerp"].max()) < 1e-12
    ((61, 2, 3), True)
    """
    if not (np.isfinite(resample_fps) and resample_fps > 0):
        raise InvalidArgumentError(f"resample_fps must be finite and > 0, got {resample_fps!r}")
    times = frame_times(clip.start, clip.end)
    original = world_positions(clip, times)
    resampled: dict[str, np.ndarray] = {}
    errors: dict[str, np.ndarray] = {}
    for m in methods:
        p = world_positions(clip.resample(fps=resample_fps, method=m), times)
        resampled[m] = p
        errors[m] = np.linalg.norm(p - original, axis=-1)
    first = original[0]
    size = float(np.max(first.max(axis=0) - first.min(axis=0)))
    keys = max((len(c.times) for c in clip.channels.values()), default=0)
    return Motion(
        clip=clip.name,
        names=clip.skeleton.names,
        parents=[int(p) for p in clip.skeleton.parents],
        times=times,
        original=original,
        resampled=resampled,
        errors=errors,
        unit=unit,
        size=size if size > 0 else 1.0,
        resample_fps=float(resample_fps),
        keys=keys,
        source=source,
    )


def motion_metrics(m: Motion) -> dict[str, float]:
    """The page's numbers: per method the largest and mean error (length unit) and the
    largest relative to the figure's size; the frames, joints and size."""
    out: dict[str, float] = {
        "motion.frames": float(m.times.size),
        "motion.joints": float(len(m.names)),
        "motion.size": m.size,
        "motion.resample_fps": m.resample_fps,
    }
    for name, e in m.errors.items():
        out[f"motion.{name}.max_error"] = float(e.max())
        out[f"motion.{name}.mean_error"] = float(e.mean())
        out[f"motion.{name}.max_error_rel"] = float(e.max()) / m.size
    return out


def worst(m: Motion, method: str) -> tuple[str, float]:
    """The joint and time of a method's largest error."""
    e = m.errors[method]
    i, j = np.unravel_index(int(np.argmax(e)), e.shape)
    return m.names[int(j)], float(m.times[int(i)])


def _b64(a: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(a, dtype="<f4").tobytes()).decode("ascii")


def motion_dataset(m: Motion, labels: dict[str, str], colours: dict[str, str]) -> dict[str, Any]:
    """The viewer's data: joint positions per frame as base64 little-endian float32 (``p64``,
    frame-major, ``n × J × 3``), per method the largest error over the joints per frame
    (``err``), and what the viewer needs to frame the figure (floor height, size)."""
    n = int(m.times.size)
    orig_label = f"original ({m.keys} keys)" if m.keys else "original"
    methods: list[dict[str, Any]] = [
        {"id": "original", "label": orig_label, "color": ORIGINAL_COLOUR, "p64": _b64(m.original)}
    ]
    for name, p in m.resampled.items():
        methods.append(
            {
                "id": name,
                "label": f"{labels.get(name, name)}, keys at {m.resample_fps:g} fps",
                "color": colours.get(name, "#1f77b4"),
                "p64": _b64(p),
                "err": [float(f"{x:.4g}") for x in m.errors[name].max(axis=1)],
            }
        )
    allp = np.concatenate([m.original, *m.resampled.values()], axis=1)
    t0, t1 = float(m.times[0]), float(m.times[-1])
    return {
        "id": "motion",
        "kind": "skeleton",
        "title": f"Clip {m.clip!r}" if m.clip else "The clip",
        "unit": "s",
        "length_unit": m.unit,
        "t0": t0,
        "t1": t1,
        "loop_seconds": max(t1 - t0, 1e-3),  # real time at 1×
        "n": n,
        "keys": [],
        "joints": len(m.names),
        "names": list(m.names),
        "parents": m.parents,
        "floor": float(allp[..., 1].min()),
        "size": m.size,
        "methods": methods,
    }


def fig_motion_error(m: Motion, labels: dict[str, str], colours: dict[str, str]) -> str:
    """The per-joint error over time: on top, the largest error over the joints per method;
    below, one panel per method, a joint per row, the error as colour (one scale for all)."""
    import matplotlib.pyplot as plt

    from slerp.report import figures as fg

    nm = len(m.errors)
    nj = len(m.names)
    with plt.rc_context(fg.RC):
        height = 2.3 + max(2.2, 0.11 * nj)
        fig = plt.figure(figsize=(12.5, height))
        gs = fig.add_gridspec(
            2, max(nm, 1), height_ratios=[2.3, max(2.2, 0.11 * nj)], hspace=0.35, wspace=0.06
        )
        top = fig.add_subplot(gs[0, :])
        # the colour scale: up to the 99.5th percentile of all errors (a few outlying frames
        # would wash out the rest), larger errors in the darkest colour
        allerr = np.concatenate([e.reshape(-1) for e in m.errors.values()] or [np.zeros(1)])
        vmax = float(np.percentile(allerr, 99.5)) or float(allerr.max()) or 1.0
        for name, e in m.errors.items():
            top.plot(m.times, e.max(axis=1), color=colours.get(name), label=labels.get(name, name))
        top.set_ylabel(f"largest error ({m.unit})")
        top.set_xlim(m.times[0], m.times[-1])
        top.set_title(
            f"World position error of the versions resampled at {m.resample_fps:g} keys/s "
            f"(the figure's size: {m.size:.4g} {m.unit})"
        )
        top.legend(loc="upper right", ncols=max(nm, 1))
        step = max(1, int(np.ceil(nj / 40)))
        im = None
        for k, (name, e) in enumerate(m.errors.items()):
            ax = fig.add_subplot(gs[1, k])
            im = ax.imshow(
                e.T,
                aspect="auto",
                interpolation="nearest",
                cmap="magma_r",
                vmin=0.0,
                vmax=vmax,
                extent=(float(m.times[0]), float(m.times[-1]), nj - 0.5, -0.5),
            )
            ax.grid(False)
            ax.set_title(f"{labels.get(name, name)}: error per joint", color=colours.get(name))
            ax.set_xlabel("time (s)")
            ax.set_yticks(range(0, nj, step))
            if k == 0:
                ax.set_yticklabels([m.names[j] for j in range(0, nj, step)], fontsize=6.5)
            else:
                ax.set_yticklabels([])
        if im is not None:
            extend = "max" if float(allerr.max()) > vmax else "neither"
            cb = fig.colorbar(im, ax=fig.axes[1:], fraction=0.025, pad=0.01, extend=extend)
            cb.set_label(f"error ({m.unit})")
        return fg.to_svg(fig)
