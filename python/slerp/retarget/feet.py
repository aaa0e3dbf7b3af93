"""Feet during the source's contacts: where they are found (:func:`slerp.edit.find_contacts`
on the source), the figures the quality reports (height above the floor, horizontal slide,
against the source's own scaled), and planting them on request
(:func:`slerp.edit.plant_feet`: a two-bone IK on each leg holds the target's foot where it
landed)."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from slerp._clip import ClipBase
from slerp.edit.contacts import Contacts, find_contacts, runs
from slerp.edit.legs import Leg, plant_feet
from slerp.retarget.align import Bone
from slerp.retarget.geometry import world_matrices, world_rotations
from slerp.retarget.ikrig import place_helpers
from slerp.retarget.mapping import Mapping
from slerp.retarget.pelvis import hip_offsets, move_hips, with_translations

__all__ = ["contacts", "figures", "plant"]

_SIDES = ("left", "right")


def contacts(clip: ClipBase, m: Mapping, times: np.ndarray, up: np.ndarray) -> Contacts | None:
    """The source's foot contacts at ``times`` (``up`` in the source's own frame), None
    without both feet mapped."""
    feet = [m.source(f"{s}_foot") for s in _SIDES]
    if not all(feet):
        return None
    return find_contacts(clip, [f[0] for f in feet], times=times, up=up)


def _feet_positions(clip: ClipBase, m: Mapping, times: np.ndarray) -> np.ndarray:
    sk = clip.skeleton
    js = [sk.index(m.target(f"{s}_foot")[0]) for s in _SIDES]
    M = world_matrices(sk, clip.sample(times), js)
    return np.stack([M[j][:, :3, 3] for j in js])


def _slide(x: np.ndarray, row: np.ndarray) -> float:
    """The largest horizontal distance (x, z) from where the foot is at each contact's first
    frame, over the contact."""
    worst = 0.0
    for a, b in runs(row):
        d = x[a : b + 1][:, [0, 2]] - x[a][[0, 2]]
        worst = max(worst, float(np.linalg.norm(d, axis=1).max()))
    return worst


def figures(
    clip: ClipBase,
    m: Mapping,
    c: Contacts,
    Ps_feet: np.ndarray,
    k: float,
    floor_s: float,
    floor_t: float,
) -> dict[str, Any]:
    """Per target foot, in the target's length unit: contact frames; the largest height off
    the floor (``|y − floor|``) during the source's contacts, and the source's own (above
    its floor) times ``k``; the largest slide within a contact, and the source's own times
    ``k``. ``Ps_feet`` (2, T, 3): the source feet's positions in the target's convention
    (Y up), unscaled."""
    X = _feet_positions(clip, m, c.times)
    out: dict[str, Any] = {}
    for f, s in enumerate(_SIDES):
        row = c.mask[f]
        name = m.target(f"{s}_foot")[0]
        if not row.any():
            out[name] = {"contact_frames": 0}
            continue
        out[name] = {
            "contact_frames": int(row.sum()),
            "height_max": float(np.abs(X[f, row, 1] - floor_t).max()),
            "source_height_max_scaled": float(k * np.abs(Ps_feet[f, row, 1] - floor_s).max()),
            "slide_max": _slide(X[f], row),
            "source_slide_max_scaled": k * _slide(Ps_feet[f], row),
        }
    return out


def plant(
    clip: ClipBase,
    m: Mapping,
    bl: list[Bone],
    c: Contacts,
    Ps_feet: np.ndarray,
    k: float,
    floor_s: float,
    floor_t: float,
) -> tuple[Any, dict[str, Any]]:
    """``clip`` with each target foot held, during the source's contacts, where it landed:
    horizontally where the retargeted foot is at the contact's first frame, at the height
    ``floor_t + k (y_s − floor_s)`` of the source foot there; the hips moved first, each
    frame, so that the held feet are within the legs' reach (:mod:`slerp.retarget.pelvis`).
    The poles are placed again in the planted knees' planes. Returns the planted clip and
    :func:`slerp.edit.plant_feet`'s report details (per leg), with ``hip_offset_max``, the
    hips' largest move."""
    by_role = {b.role: b for b in bl}
    sk = clip.skeleton
    legs = []
    rows = []
    for f, s in enumerate(_SIDES):
        lower = by_role.get(f"{s}_lower_leg")
        if lower is None or f"{s}_upper_leg" not in m.roles or f"{s}_foot" not in m.roles:
            continue
        to = lower.target_to
        foot = m.target(f"{s}_foot")[0]
        if len(to.terms) == 1 and not to.offsets:
            leg = Leg(m.target(f"{s}_upper_leg")[0], sk.names[lower.target],
                      end=sk.names[to.terms[0][0]], foot=foot)  # fmt: skip
        elif len(to.offsets) == 1 and to.offsets[0][0] == lower.target:
            v = to.offsets[0][1]
            leg = Leg(m.target(f"{s}_upper_leg")[0], sk.names[lower.target],
                      end_offset=(float(v[0]), float(v[1]), float(v[2])), foot=foot)  # fmt: skip
        else:
            continue
        legs.append(leg)
        rows.append(f)
    if not legs:
        return clip, {}
    X = _feet_positions(clip, m, c.times)
    targets = np.full((len(rows), c.times.shape[0], 3), np.nan)
    for i, f in enumerate(rows):
        for a, b in runs(c.mask[f]):
            targets[i, a : b + 1] = [
                X[f, a, 0],
                floor_t + k * (Ps_feet[f, a, 1] - floor_s),
                X[f, a, 2],
            ]
    # the hips first, so that every held foot is within its leg's reach (pelvis.py)
    d = hip_offsets(sk, clip.sample(c.times), legs, targets, c.times)
    hips_moved = move_hips(clip, m.target("hips")[0], d, c.times)
    out = plant_feet(hips_moved, legs, c.mask[rows], c.times, targets=targets, up=(0.0, 1.0, 0.0))
    details = dict(out.edits[-1].details)
    details["hip_offset_max"] = float(np.linalg.norm(d, axis=1).max())
    if m.poles:  # the poles again, in the planted knees' planes
        pose = out.sample(c.times)
        L, T, S = (np.array(x) for x in (pose.rotations, pose.translations, pose.scales))
        poles = dataclasses.replace(m, detached=frozenset())
        placed = place_helpers(sk, poles, bl, L, T, S, world_rotations(sk, pose))
        out = with_translations(out, {sk.names[j]: (c.times, T[:, j]) for j in placed})
    return out, details
