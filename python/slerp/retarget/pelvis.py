"""The hips moved so that planted feet stay within the legs' reach (what retargeting systems
do before the leg IK: a pelvis offset per frame, solved from the legs' reach, smoothed).

Where the target's hips are wider or its legs shorter than the source's (in proportion), a
foot held where it landed falls out of reach when the body turns over it: the leg then
stretches towards it and the foot slides. With ``H_f`` the hip joint of leg ``f``, ``g_f`` its
held target and ``ρ_f`` its reach (thigh + shin, times a margin), the offset ``d`` of a frame
is the smallest one putting every held target within reach,

    d = argmin |d|  subject to  |H_f + d − g_f| ≤ ρ_f  for every leg held at that frame,

the nearest point to 0 of an intersection of balls (Dykstra's alternating projections; one
ball: the closed form). The offsets are then spread over the blend time each side (each
frame takes the largest within it) and smoothed (a Gaussian of σ the blend time), and solved
again from the smoothed ones, a few rounds, so the hips ease into and out of each need
instead of jumping; a last solve meets what still falls short (within the margin: small).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, TypeVar

import numpy as np

from slerp._clip import ClipBase
from slerp.edit.legs import Leg
from slerp.retarget.geometry import local_point, world_matrices
from slerp.skeleton import Pose, Skeleton

__all__ = ["MARGIN", "hip_offsets", "move_hips", "nearest_in_balls", "with_translations"]

C = TypeVar("C", bound=ClipBase)

#: The fraction of a leg's full reach (thigh + shin) the offsets leave it at most: a knee
#: never fully straight where a foot is held (the IK's knee moves fast near full stretch).
MARGIN = 0.97


def nearest_in_balls(
    x0: np.ndarray, centres: np.ndarray, radii: np.ndarray, active: np.ndarray, rounds: int = 40
) -> np.ndarray:
    """Per frame, the point nearest to ``x0`` (T, 3) in the intersection of the active balls
    (``centres`` (L, T, 3), ``radii`` (L, T), ``active`` (L, T) bool): Dykstra's alternating
    projections, exact for one ball; where the balls do not meet, a point between them.

    Examples
    --------
    >>> import numpy as np
    >>> from slerp.retarget.pelvis import nearest_in_balls
    >>> c = np.array([[[2.0, 0, 0]], [[-2.0, 0, 0]]])
    >>> x = nearest_in_balls(np.zeros((1, 3)), c, np.array([[1.0], [3.0]]), np.ones((2, 1), bool))
    >>> np.round(x, 6).tolist()
    [[1.0, 0.0, 0.0]]
    """
    x = np.array(x0, dtype=np.float64)
    inc = np.zeros(centres.shape)
    for _ in range(rounds if centres.shape[0] > 1 else 1):
        for f in range(centres.shape[0]):
            y = x + inc[f]
            v = y - centres[f]
            n = np.linalg.norm(v, axis=1)
            out = active[f] & (n > radii[f])
            p = y.copy()
            p[out] = centres[f][out] + v[out] * (radii[f][out] / n[out])[:, None]
            inc[f] = y - p
            x = p
    return x


def _gauss(d: np.ndarray, sigma: float) -> np.ndarray:
    if not sigma > 0:
        return d
    r = int(np.ceil(3 * sigma))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2)
    k /= k.sum()
    pad = np.pad(d, ((r, r), (0, 0)), mode="edge")
    return np.stack([np.convolve(pad[:, i], k, mode="valid") for i in range(3)], axis=1)


def _dilate(d: np.ndarray, r: int) -> np.ndarray:
    """Each frame's offset replaced by the largest (by length) within ``r`` frames of it: a
    smoothing after it then eases in before a need and out after it, never under it."""
    if r < 1 or d.shape[0] < 2:
        return d
    n = np.linalg.norm(d, axis=1)
    pad = np.pad(n, r, mode="constant", constant_values=-1.0)
    win = np.lib.stride_tricks.sliding_window_view(pad, 2 * r + 1)
    pick = np.arange(d.shape[0]) + np.argmax(win, axis=1) - r
    return np.asarray(d[pick])


def hip_offsets(
    sk: Skeleton,
    pose: Pose,
    legs: Sequence[Leg],
    targets: np.ndarray,
    times: np.ndarray,
    blend: float = 0.1,
    rounds: int = 4,
) -> np.ndarray:
    """The world offsets (T, 3) of the hips that keep each leg's held target (``targets``
    (L, T, 3), NaN where not held) within :data:`MARGIN` of its reach at every frame of
    ``pose`` (sampled at ``times``), smoothed (see the module docs)."""
    T = times.shape[0]
    ups = [sk.index(lg.upper) for lg in legs]
    lows = [sk.index(lg.lower) for lg in legs]
    ends = [sk.index(lg.end) if lg.end is not None else -1 for lg in legs]
    M = world_matrices(sk, pose, [*ups, *lows, *(e for e in ends if e >= 0)])
    H = np.stack([M[u][:, :3, 3] for u in ups])
    reach = np.empty((len(legs), T))
    for i, lg in enumerate(legs):
        a, b = M[ups[i]][:, :3, 3], M[lows[i]][:, :3, 3]
        if ends[i] >= 0:
            c = M[ends[i]][:, :3, 3]
        else:
            off = np.append(np.asarray(lg.end_offset, dtype=np.float64), 1.0)
            c = (M[lows[i]] @ off)[:, :3]
        reach[i] = MARGIN * (np.linalg.norm(b - a, axis=1) + np.linalg.norm(c - b, axis=1))
    held = ~np.isnan(targets[..., 0])
    centres = np.where(held[..., None], targets - H, 0.0)
    dt = float(np.median(np.diff(times))) if T > 1 else 1.0
    r = int(round(blend / dt)) if dt > 0 else 0
    d = np.zeros((T, 3))
    for _ in range(rounds):
        d = _gauss(_dilate(nearest_in_balls(d, centres, reach, held), r), float(r))
    # what the smoothing left short (small after the rounds): met exactly, up to the full reach
    return nearest_in_balls(d, centres, reach / MARGIN, held)


def move_hips(clip: C, hips: str, offsets: np.ndarray, times: np.ndarray) -> C:
    """``clip`` with the joint ``hips`` moved by the world ``offsets`` (T, 3) at ``times``
    (its translation keyed there; every other channel as it is)."""
    sk = clip.skeleton
    pose = clip.sample(times)
    j = sk.index(hips)
    M = world_matrices(sk, pose, [j])
    local = local_point(sk, pose, j, M[j][:, :3, 3] + offsets)
    return with_translations(clip, {hips: (times, local)})


def with_translations(clip: C, given: dict[str, tuple[np.ndarray, np.ndarray]]) -> C:
    """``clip`` with the translation channels of ``given`` (joint → (times, values))
    replaced or added; every other channel, the name and the edits as they are."""
    chans: dict[str, dict[str, Any]] = {"rotation": {}, "translation": {}, "scale": {}}
    for (name, path), ch in clip.channels.items():
        chans[path][name] = ch
    chans["translation"].update(given)
    out = type(clip)(
        clip.skeleton,
        rotations=chans["rotation"],
        translations=chans["translation"],
        scales=chans["scale"],
        name=clip.name,
    )
    out._edits = clip.edits
    return out
