"""Clips: rotation, translation and scale channels per joint of a skeleton, sampled in one
core call into poses, and edited (:mod:`slerp.edit`, as methods).

A :class:`Channel` is key times and values with an interpolation; a :class:`Clip` gives each
joint of a :class:`slerp.Skeleton` an optional rotation, translation and scale channel (a
missing channel means the joint's rest value). Rotation channels are core tracks
(:class:`slerp.Track`, any of its methods; glTF's LINEAR rotation is ``"slerp"``);
translation and scale channels interpolate as glTF defines them. The data and sampling are
:class:`slerp._clip.ClipBase`'s (which :mod:`slerp.edit` works on, so that it need not import
this module); :class:`Clip` adds each edit as a method that calls its function.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from slerp._clip import Channel, ClipBase

if TYPE_CHECKING:
    from collections.abc import Sequence

    from slerp.edit import Contacts, Leg, RootMotion
    from slerp.options import AdditiveConvention, ClipFrame

__all__ = ["Channel", "Clip"]


class Clip(ClipBase):
    __doc__ = ClipBase.__doc__

    # --- edits (thin: each is the slerp.edit function of the same name) ------------------

    def trim(
        self,
        start: float | None = None,
        end: float | None = None,
        *,
        frames: tuple[int, int] | None = None,
        rebase: bool = False,
    ) -> Clip:
        """:func:`slerp.edit.trim` of this clip."""
        from slerp import edit

        return edit.trim(self, start, end, frames=frames, rebase=rebase)

    def shift(self, offset: float) -> Clip:
        """:func:`slerp.edit.shift` of this clip."""
        from slerp import edit

        return edit.shift(self, offset)

    def retime(self, speed: float | None = None, *, duration: float | None = None) -> Clip:
        """:func:`slerp.edit.retime` of this clip."""
        from slerp import edit

        return edit.retime(self, speed, duration=duration)

    def reverse(self) -> Clip:
        """:func:`slerp.edit.reverse` of this clip."""
        from slerp import edit

        return edit.reverse(self)

    def join(self, other: Clip, crossfade: float = 0.0, *, gap: float | None = None) -> Clip:
        """:func:`slerp.edit.join` of this clip and ``other``."""
        from slerp import edit

        return edit.join(self, other, crossfade, gap=gap)

    def close_loop(self, blend_time: float) -> Clip:
        """:func:`slerp.edit.close_loop` of this clip."""
        from slerp import edit

        return edit.close_loop(self, blend_time)

    def phase_crossfade(
        self,
        other: Clip,
        cycles: float = 1.0,
        *,
        fps: float | None = None,
        tolerance: float | None = None,
    ) -> Clip:
        """:func:`slerp.edit.phase_crossfade` from this cycle to ``other``."""
        from slerp import edit

        return edit.phase_crossfade(self, other, cycles, fps=fps, tolerance=tolerance)

    def mirror(
        self,
        normal: Any = None,
        *,
        origin: Any = (0.0, 0.0, 0.0),
        pairs: Mapping[str, str] | None = None,
    ) -> Clip:
        """:func:`slerp.edit.mirror` of this clip."""
        from slerp import edit

        return edit.mirror(self, normal, origin=origin, pairs=pairs)

    def transform(
        self,
        rotation: Any = (0.0, 0.0, 0.0, 1.0),
        translation: Any = (0.0, 0.0, 0.0),
        scale: float = 1.0,
    ) -> Clip:
        """:func:`slerp.edit.transform` of this clip."""
        from slerp import edit

        return edit.transform(self, rotation, translation, scale)

    def canonical(
        self,
        facing: Any = (0.0, 0.0, 1.0),
        *,
        up: Any = (0.0, 1.0, 0.0),
        forward: Any = (0.0, 0.0, 1.0),
        joint: str | int | None = None,
    ) -> Clip:
        """:func:`slerp.edit.canonical` of this clip."""
        from slerp import edit

        return edit.canonical(self, facing, up=up, forward=forward, joint=joint)

    def split_root_motion(
        self,
        joint: str | int | None = None,
        *,
        up: Any = (0.0, 1.0, 0.0),
        forward: Any = (0.0, 0.0, 1.0),
    ) -> tuple[Clip, RootMotion]:
        """:func:`slerp.edit.split_root_motion` of this clip."""
        from slerp import edit

        return edit.split_root_motion(self, joint, up=up, forward=forward)

    def put_root_motion(self, motion: RootMotion) -> Clip:
        """:func:`slerp.edit.put_root_motion` on this (in-place) clip."""
        from slerp import edit

        return edit.put_root_motion(self, motion)

    def make_additive(
        self, reference: Any = None, *, convention: AdditiveConvention = "slerp"
    ) -> Clip:
        """:func:`slerp.edit.make_additive` of this clip."""
        from slerp import edit

        return edit.make_additive(self, reference, convention=convention)

    def apply_additive(
        self,
        additive: Clip,
        weight: float = 1.0,
        *,
        convention: AdditiveConvention | None = None,
    ) -> Clip:
        """:func:`slerp.edit.apply_additive` of ``additive`` on this clip."""
        from slerp import edit

        return edit.apply_additive(self, additive, weight, convention=convention)

    def angular_velocity(self, times: Any, frame: ClipFrame = "parent") -> np.ndarray:
        """:func:`slerp.edit.angular_velocity` of this clip's joints."""
        from slerp import edit

        return edit.angular_velocity(self, times, frame)

    def angular_acceleration(self, times: Any, frame: ClipFrame = "parent") -> np.ndarray:
        """:func:`slerp.edit.angular_acceleration` of this clip's joints."""
        from slerp import edit

        return edit.angular_acceleration(self, times, frame)

    def find_contacts(
        self,
        feet: Sequence[str],
        *,
        times: Any = None,
        up: Any = (0.0, 1.0, 0.0),
        floor: float | None = None,
        height: float | None = None,
        speed: float | None = None,
        min_duration: float = 0.1,
    ) -> Contacts:
        """:func:`slerp.edit.find_contacts` of this clip's ``feet``."""
        from slerp import edit

        return edit.find_contacts(
            self,
            feet,
            times=times,
            up=up,
            floor=floor,
            height=height,
            speed=speed,
            min_duration=min_duration,
        )

    def plant_feet(
        self,
        legs: Sequence[Leg],
        mask: Any,
        times: Any,
        *,
        targets: Any = None,
        up: Any = (0.0, 1.0, 0.0),
        blend: float = 0.1,
    ) -> Clip:
        """:func:`slerp.edit.plant_feet` of this clip."""
        from slerp import edit

        return edit.plant_feet(self, legs, mask, times, targets=targets, up=up, blend=blend)
