"""Edits of clips: each function takes a :class:`slerp.Clip` (and its arguments) and returns
a new clip, with an :class:`EditReport` appended to its :attr:`~slerp.Clip.edits` (what the
edit did; where it is not exact, the largest object-space change it made over the frames it
should have left alone). Each is also a :class:`slerp.Clip` method of the same name.

=================================== ====================================================
:func:`trim`, :func:`shift`         a part of the time line; later or earlier
:func:`retime`, :func:`reverse`     faster / slower / to a duration; backwards
:func:`mirror`                      across a plane, left and right swapped
:func:`side_of`, :func:`pair_joints` left and right in joint names
:func:`transform`, :func:`canonical` the whole motion moved; facing, over the origin, on
                                    the floor
:func:`split_root_motion`,          the root's travel and heading out (an in-place clip
:func:`put_root_motion`             and a :class:`RootMotion`), and back
:func:`join`, :func:`close_loop`    end to end with a crossfade; the end blended into the
                                    start, for ``extrapolate="cycle"``
:func:`phase_crossfade`             two cycles blended by normalised phase
:func:`make_additive`,              additive layers: deltas to a reference, and applied to
:func:`apply_additive`,             a base with a weight (as a clip, or as a player
:func:`sample_additive`             computes it at given times)
:func:`angular_velocity`,           every joint's rates at given times, in the parent's,
:func:`angular_acceleration`        the world's or the joint's own frame
:func:`find_contacts`               when each foot is on the floor (low and still)
:func:`plant_feet`, :class:`Leg`    feet held where they landed, by two-bone IK
=================================== ====================================================
"""

from slerp.edit._base import EditReport
from slerp.edit.additive import apply_additive, make_additive, sample_additive
from slerp.edit.contacts import Contacts, find_contacts
from slerp.edit.joins import close_loop, join, phase_crossfade
from slerp.edit.legs import Leg, plant_feet
from slerp.edit.mirror import mirror
from slerp.edit.placement import canonical, transform
from slerp.edit.rates import angular_acceleration, angular_velocity
from slerp.edit.root import RootMotion, put_root_motion, split_root_motion
from slerp.edit.sides import Side, pair_joints, side_of
from slerp.edit.timing import retime, reverse, shift, trim

__all__ = [
    "Contacts",
    "EditReport",
    "Leg",
    "RootMotion",
    "Side",
    "angular_acceleration",
    "angular_velocity",
    "apply_additive",
    "canonical",
    "close_loop",
    "find_contacts",
    "join",
    "make_additive",
    "mirror",
    "pair_joints",
    "phase_crossfade",
    "plant_feet",
    "put_root_motion",
    "sample_additive",
    "retime",
    "reverse",
    "shift",
    "side_of",
    "split_root_motion",
    "transform",
    "trim",
]
