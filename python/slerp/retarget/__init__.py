"""Retargeting: the motion of a clip on another skeleton (other names, proportions, joint
counts, rest pose, up axis and units), with the mapping it used and its measured quality.

================================ ===========================================================
:func:`retarget`                 a clip of the target skeleton (``edits[-1]``: a
                                 :class:`RetargetReport` with the mapping and the quality)
:func:`find_mapping`,            humanoid roles paired across two skeletons; the JSON map
:func:`read_map`, :class:`Mapping` file overriding them
:func:`recognise`, :func:`stem`  one skeleton's roles from names and topology
:class:`Quality`                 direction errors per mapped bone
================================ ===========================================================
"""

from slerp.retarget.core import RetargetReport, retarget
from slerp.retarget.mapping import Mapping, find_mapping, read_map
from slerp.retarget.quality import Quality
from slerp.retarget.roles import CHAINS, ROLES, RoleTable, recognise, stem

__all__ = [
    "CHAINS",
    "ROLES",
    "Mapping",
    "Quality",
    "RetargetReport",
    "RoleTable",
    "find_mapping",
    "read_map",
    "recognise",
    "retarget",
    "stem",
]
