"""What every edit shares: the report, channels as plain key arrays, rebuilding a clip,
measuring an edit's object-space change, argument checks naming the argument."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np

from slerp._clip import Channel, ClipBase
from slerp.errors import InvalidArgumentError
from slerp.skeleton import Skeleton, forward_kinematics
from slerp.track import Track

__all__ = ["C", "EditReport", "Keys"]

#: The clip type an edit returns: its input's (``slerp.Clip`` for a Clip).
C = TypeVar("C", bound=ClipBase)

#: Methods whose restriction to part of a segment, reversal and time scaling are the same
#: curve: each segment depends on its two keys only, and a key sampled inside a segment splits
#: it into two of the same kind (not so for ``lin_mat``, whose projection does not split, nor
#: ``lin_euler``, whose angles are derived again from the keys, nor ``nlerp``'s pace).
LOCAL_METHODS = frozenset({"step", "slerp", "linear"})


@dataclass(frozen=True)
class EditReport:
    """What one edit did: attached to the clip it made (:attr:`slerp.Clip.edits`).

    Attributes
    ----------
    operation : str
        The edit's name (``"trim"``, ``"mirror"``, ...).
    exact : bool
        True when the edit is exact by construction (then ``max_change`` is 0.0).
    max_change : float
        The largest object-space change (distance between a joint's world position in the
        edited clip and where the edit should have left it, in the skeleton's length units)
        over the frames the edit should not have changed, measured; 0.0 when exact.
    measured_on : str
        Which frames ``max_change`` is the largest over.
    details : dict
        The edit's own numbers (a blend's span, the change inside a blend, ...).
    """

    operation: str
    exact: bool
    max_change: float
    measured_on: str = ""
    details: dict[str, Any] = field(default_factory=dict)

    def __str__(self) -> str:
        if self.exact:
            return f"{self.operation}: exact"
        return f"{self.operation}: largest change {self.max_change:.3g} over {self.measured_on}"


def bad(arg: str, message: str) -> InvalidArgumentError:
    """An ``InvalidArgumentError`` whose ``arg`` is the argument at fault."""
    e = InvalidArgumentError(f"{arg} {message}")
    e.arg, e.index, e.detail = arg, None, message  # type: ignore[attr-defined]
    return e


def number(arg: str, x: Any, *, positive: bool = False, nonneg: bool = False) -> float:
    """A finite real number (bools refused), > 0 or ≥ 0 when asked."""
    if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise TypeError(f"{arg} must be a number, got {x!r}")
    v = float(x)
    if not math.isfinite(v):
        raise bad(arg, f"must be finite, got {x!r}")
    if positive and not v > 0:
        raise bad(arg, f"must be > 0, got {x!r}")
    if nonneg and not v >= 0:
        raise bad(arg, f"must be ≥ 0, got {x!r}")
    return v


def check_clip(arg: str, x: Any) -> ClipBase:
    if not isinstance(x, ClipBase):
        raise TypeError(f"{arg} must be a slerp.Clip, got {type(x).__name__}")
    return x


@dataclass
class Keys:
    """One channel as plain arrays: what an edit changes and :func:`rebuild` makes a channel
    of again. ``method`` is a rotation's :class:`slerp.Track` method or a vector channel's
    interpolation; ``track`` the keyword arguments that rebuild a Track's own controls
    (placement, seq, Kochanek–Bartels), None for a plain channel."""

    times: np.ndarray
    values: np.ndarray
    method: str
    in_tangents: np.ndarray | None = None
    out_tangents: np.ndarray | None = None
    track: dict[str, Any] | None = None

    @classmethod
    def of(cls, c: Channel | Track, path: str) -> Keys:
        if isinstance(c, Track):
            extra: dict[str, Any] = {}
            for name, v in getattr(c, "_kb", {}).items():
                if v is None:
                    continue
                a = np.asarray(v)
                if a.ndim:
                    raise bad(
                        "clip",
                        f"has a {c.method} track with one {name} per key: edits do not carry "
                        f"per-key Kochanek–Bartels parameters (resample the clip first)",
                    )
                extra[name] = float(a)
            if c.placement is not None:
                extra["placement"] = c.placement
            if c._seq is not None:
                extra["seq"] = c._seq
            return cls(
                np.array(c.times, dtype=np.float64),
                np.array(c.rotations, dtype=np.float64),
                c.method,
                None if c.in_tangents is None else np.array(c.in_tangents, dtype=np.float64),
                None if c.out_tangents is None else np.array(c.out_tangents, dtype=np.float64),
                extra,
            )
        default = "slerp" if path == "rotation" else "linear"
        return cls(
            np.array(c.times),
            np.array(c.values),
            c.interpolation or default,
            None if c.in_tangents is None else np.array(c.in_tangents),
            None if c.out_tangents is None else np.array(c.out_tangents),
        )

    @property
    def local(self) -> bool:
        """Whether every segment depends on its own two keys only (no neighbours, no
        tangents): restricting, reversing and rescaling time are then exact."""
        return self.method in LOCAL_METHODS and (self.track is None or not self.track)

    def channel(self) -> Channel | Track:
        if self.track is not None and self.times.shape[0] >= 2:
            kw = dict(self.track)
            if self.method == "cubicspline":
                kw.update(in_tangents=self.in_tangents, out_tangents=self.out_tangents)
            return Track(self.times, self.values, self.method, **kw)  # type: ignore[arg-type]
        m = self.method
        if self.track is not None and m not in ("slerp", "step", "cubicspline"):
            m = "slerp"  # a one-key Track: a constant, whatever its method
        tan = {}
        if m == "cubicspline":
            tan = {"in_tangents": self.in_tangents, "out_tangents": self.out_tangents}
        return Channel(self.times, self.values, m, **tan)


Channels = dict[tuple[int, str], Keys]


def refuse_lin_euler(clip: ClipBase, chans: Channels, op: str) -> None:
    """``op`` maps rotation keys by a rotation or reflection, which commutes with every
    interpolation but ``lin_euler`` (its angles are derived again from the mapped keys)."""
    bad_joints = [clip.skeleton.names[j] for (j, p), k in chans.items() if k.method == "lin_euler"]
    if bad_joints:
        raise bad(
            "clip",
            f"has lin_euler rotation channels ({', '.join(map(repr, bad_joints[:5]))}): {op} maps "
            f"keys by a rotation, which Euler angles do not follow linearly; resample them "
            f"(Clip.resample(method='slerp')) first",
        )


def keys_of(clip: ClipBase) -> Channels:
    """Every channel of ``clip`` as :class:`Keys`, keyed by (joint index, path)."""
    return {(j, p): Keys.of(c, p) for (j, p), c in clip._channels.items()}


def rebuild(
    like: C,
    channels: Channels,
    report: EditReport | None,
    *,
    skeleton: Skeleton | None = None,
    name: str | None = None,
    history: Iterable[EditReport] | None = None,
) -> C:
    """A new clip of ``channels`` on ``like``'s skeleton (or ``skeleton``), its edits
    ``like``'s (or ``history``) and ``report``."""
    sk = like.skeleton if skeleton is None else skeleton
    out: dict[str, dict[str | int, Any]] = {"rotation": {}, "translation": {}, "scale": {}}
    for (j, path), k in sorted(channels.items()):
        out[path][sk.names[j]] = k.channel()
    clip = type(like)(
        sk,
        out["rotation"],
        out["translation"],
        out["scale"],
        name=like.name if name is None else name,
    )
    past = tuple(like.edits if history is None else history)
    clip._edits = past + ((report,) if report is not None else ())
    return clip


def positions(clip: ClipBase, times: np.ndarray) -> np.ndarray:
    """World joint positions ``(len(times), J, 3)`` of ``clip`` played at ``times``."""
    pose = clip.sample(np.asarray(times, dtype=np.float64))
    _, p = forward_kinematics(clip.skeleton, pose)
    return np.asarray(p)


def key_times(clip: ClipBase) -> np.ndarray:
    """The union of every channel's key times (sorted, unique); the clip's start if none."""
    ts = [np.asarray(c.times) for c in clip._channels.values()]
    if not ts:
        return np.array([clip.start])
    return np.unique(np.concatenate(ts))


def check_grid(times: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """The key times in ``[lo, hi]`` and the midpoints between them (where interpolation
    differences show): the frames an edit's change is measured on."""
    t = times[(times >= lo) & (times <= hi)]
    t = np.unique(np.concatenate([[lo, hi], t]))
    mids = 0.5 * (t[1:] + t[:-1])
    return np.sort(np.concatenate([t, mids]))


def change(a: np.ndarray, b: np.ndarray) -> float:
    """The largest distance between corresponding positions (0.0 for none)."""
    if a.size == 0:
        return 0.0
    return float(np.max(np.linalg.norm(a - b, axis=-1)))


def sample_keys(c: Keys, t: np.ndarray, path: str) -> np.ndarray:
    """The channel's values at times ``t`` (clamped outside its keys)."""
    if c.times.shape[0] == 1:
        return np.repeat(c.values[:1], t.shape[0], axis=0)
    ch = c.channel()
    sk = Skeleton(["j"], [-1])
    clip = ClipBase(sk, **{path + "s": {"j": ch}})  # type: ignore[arg-type]
    pose = clip.sample(np.asarray(t, dtype=np.float64))
    v = {"rotation": pose.rotations, "translation": pose.translations, "scale": pose.scales}
    return np.asarray(v[path][:, 0])


def height(clip: ClipBase) -> float:
    """The skeleton's size at rest: the largest distance between two joints' rest world
    positions (1.0 for a single joint at a point), for relative tolerances."""
    _, p = forward_kinematics(clip.skeleton, clip.skeleton.rest_pose())
    p = np.asarray(p)
    ext = float(np.max(np.ptp(p, axis=0))) if p.shape[0] > 1 else 0.0
    return ext if ext > 0 else 1.0
