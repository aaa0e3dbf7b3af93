"""Edits of clips: each function takes a :class:`slerp.Clip` (and its arguments) and returns
a new clip, with an :class:`EditReport` appended to its :attr:`~slerp.Clip.edits` (what the
edit did; where it is not exact, the largest object-space change it made over the frames it
should have left alone). Each is also a :class:`slerp.Clip` method of the same name.

=================================== ====================================================
:func:`trim`, :func:`shift`         a part of the time line; later or earlier
:func:`retime`, :func:`reverse`     faster / slower / to a duration; backwards
:func:`mirror`                      across a plane, left and right swapped
:func:`side_of`, :func:`pair_joints` left and right in joint names
=================================== ====================================================
"""

from slerp.edit._base import EditReport
from slerp.edit.mirror import mirror
from slerp.edit.sides import Side, pair_joints, side_of
from slerp.edit.timing import retime, reverse, shift, trim

__all__ = [
    "EditReport",
    "Side",
    "mirror",
    "pair_joints",
    "retime",
    "reverse",
    "shift",
    "side_of",
    "trim",
]
