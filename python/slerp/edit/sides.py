"""Left and right in joint names: one parser for the common conventions, and the pairing of a
skeleton's joints that mirroring (and retargeting) needs.

The conventions, tried in this order on each name (the first that matches decides):

=========================== =================================================================
words                       ``Left`` / ``Right`` as a word or a camel-case part, any case
                            form (``LeftUpLeg``, ``mixamorig:LeftHand``, ``left_hand``,
                            ``handLeft``, ``LEFT_ARM``)
prefixes                    ``L`` / ``R`` at the start (after a ``namespace:``) before a
                            separator or a capitalised word (``LHipJoint``, ``LFingers``,
                            ``RThumb``, ``L_Hip``, ``r.arm``)
suffixes                    ``L`` / ``R`` after a separator at the end (``thigh_l``,
                            ``Hand.L``, ``Arm-R``, ``foot R``)
lower-case prefixes (weak)  ``l`` / ``r`` before a lower-case letter (CMU's ASF names
                            ``lhumerus``, ``rfemur``): a side only when the partner exists,
                            since ``lowerback`` is a name, not a left ``owerback``
=========================== =================================================================

The partner swaps the marker and keeps its case form (``Left`` ↔ ``Right``, ``LEFT`` ↔
``RIGHT``, ``_l`` ↔ ``_r``, ``.L`` ↔ ``.R``). Where a skeleton numbers its joints
(``b_LeftUpperArm_09`` / ``b_RightUpperArm_06``, Khronos's Fox), :func:`pair_joints` pairs
names that match without their trailing numbers, when that match is unique.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from slerp.edit._base import bad

__all__ = ["Side", "pair_joints", "side_of", "without_side"]

_SWAP = {
    "Left": "Right",
    "Right": "Left",
    "LEFT": "RIGHT",
    "RIGHT": "LEFT",
    "left": "right",
    "right": "left",
    "L": "R",
    "R": "L",
    "l": "r",
    "r": "l",
}
_WORD = re.compile(
    r"(?:(?<![A-Za-z])(?P<a>Left|LEFT|left|Right|RIGHT|right)|(?<=[a-z0-9])(?P<b>Left|LEFT|Right|RIGHT))"
    r"(?![a-z])"
)
_PREFIX = re.compile(r"^(?P<ns>(?:[^:]*:)?)(?P<m>[LRlr])(?=[_.\- ]|[A-Z][a-z0-9])")
_SUFFIX = re.compile(r"(?<=[_.\- ])(?P<m>[LRlr])$")
_NUMBER = re.compile(r"[_.\- ]?\d+$")
_WEAK = re.compile(r"^(?P<ns>(?:[^:]*:)?)(?P<m>[lr])(?=[a-z])")


@dataclass(frozen=True)
class Side:
    """What a joint name says about its side.

    Attributes
    ----------
    side : {"left", "right"}
    partner : str
        The name with the marker swapped.
    convention : {"word", "prefix", "suffix", "weak"}
        Which convention matched (``"weak"``: a lower-case prefix, a side only when the
        partner exists).
    """

    side: Literal["left", "right"]
    partner: str
    convention: Literal["word", "prefix", "suffix", "weak"]


def _side(m: str) -> Literal["left", "right"]:
    return "left" if m[0] in "Ll" else "right"


def side_of(name: str) -> Side | None:
    """The side a joint name says, and its partner's name; None for a centre name.

    Examples
    --------
    >>> from slerp.edit import side_of
    >>> side_of("mixamorig:LeftHand")
    Side(side='left', partner='mixamorig:RightHand', convention='word')
    >>> side_of("RFingers").partner, side_of("thigh_l").partner, side_of("Hand.L").partner
    ('LFingers', 'thigh_r', 'Hand.R')
    >>> side_of("LowerBack") is None, side_of("lhumerus").convention
    (True, 'weak')
    """
    if not isinstance(name, str):
        raise TypeError(f"a joint name is a string, got {name!r}")
    m = _WORD.search(name)
    if m:
        word = m.group("a") or m.group("b")
        s, e = m.span()
        return Side(_side(word), name[:s] + _SWAP[word] + name[e:], "word")
    for rx, conv in ((_PREFIX, "prefix"), (_SUFFIX, "suffix"), (_WEAK, "weak")):
        m = rx.search(name)
        if m:
            s, e = m.span("m")
            mk = m.group("m")
            return Side(_side(mk), name[:s] + _SWAP[mk] + name[e:], conv)  # type: ignore[arg-type]
    return None


def without_side(name: str) -> str:
    """``name`` without the side marker :func:`side_of` finds in it (and the separator
    before a suffix marker); a centre name unchanged.

    Examples
    --------
    >>> from slerp.edit.sides import without_side
    >>> without_side("mixamorig:LeftForeArm"), without_side("Hand.L"), without_side("LFingers")
    ('mixamorig:ForeArm', 'Hand', 'Fingers')
    """
    s = side_of(name)
    if s is None:
        return name
    if s.convention == "word":
        m = _WORD.search(name)
        assert m is not None
        a, b = m.span()
        return name[:a] + name[b:]
    rx = {"prefix": _PREFIX, "suffix": _SUFFIX, "weak": _WEAK}[s.convention]
    m = rx.search(name)
    assert m is not None
    a, b = m.span("m")
    if s.convention == "suffix":
        a -= 1
    return name[:a] + name[b:]


def pair_joints(
    names: Sequence[str],
    pairs: Mapping[str, str] | None = None,
    parents: Sequence[int] | None = None,
) -> np.ndarray:
    """The left–right partner of every joint: ``sigma[j]`` (``j`` itself for a centre joint).

    Parameters
    ----------
    names : sequence of str
        The joints' names.
    pairs : mapping, optional
        Explicit pairs ``{name: partner}`` (each pair once or both ways; a name mapped to
        itself is a centre joint), used before and instead of the parser for those names.
    parents : sequence of int, optional
        The hierarchy: checked to be symmetric (the partner of a joint's parent is the parent
        of its partner), which mirroring needs.

    Raises
    ------
    InvalidArgumentError
        A name that says a side but has no partner (every such name listed), a pair naming a
        joint that is not there or a joint paired twice, an asymmetric hierarchy.

    Examples
    --------
    >>> from slerp.edit import pair_joints
    >>> pair_joints(["Hips", "LeftLeg", "RightLeg", "LFingers", "RFingers"]).tolist()
    [0, 2, 1, 4, 3]
    """
    names = list(names)
    index = {n: j for j, n in enumerate(names)}
    sigma = np.arange(len(names))
    fixed: set[int] = set()
    for a, b in (pairs or {}).items():
        for x in (a, b):
            if x not in index:
                raise bad("pairs", f"names {x!r}, which is not a joint of the skeleton")
        ia, ib = index[a], index[b]
        for i, other in ((ia, ib), (ib, ia)):
            if i in fixed and sigma[i] != other:
                raise bad(
                    "pairs",
                    f"pairs {names[i]!r} twice (with {names[sigma[i]]!r} and {names[other]!r})",
                )
            sigma[i] = other
            fixed.add(i)
    unpaired = []
    # numbered names (Fox's b_LeftUpperArm_09 / b_RightUpperArm_06): by the name without
    # its number, where that is unique
    stem: dict[str, list[int]] = {}
    for j, n in enumerate(names):
        stem.setdefault(_NUMBER.sub("", n), []).append(j)
    for j, n in enumerate(names):
        if j in fixed:
            continue
        s = side_of(n)
        if s is None:
            continue
        p = index.get(s.partner)
        if p is None:
            alike = stem.get(_NUMBER.sub("", s.partner), [])
            p = alike[0] if len(alike) == 1 and len(stem[_NUMBER.sub("", n)]) == 1 else None
        if p is None or p in fixed:
            if s.convention != "weak":
                unpaired.append(n)
            continue
        sigma[j] = p
    if unpaired:
        raise bad(
            "pairs",
            f"cannot be found for {len(unpaired)} joint(s) whose names say a side but whose "
            f"partner is not in the skeleton: {', '.join(map(repr, unpaired))} (give the "
            f"pairs explicitly, e.g. pairs={{{unpaired[0]!r}: ...}})",
        )
    if parents is not None:
        par = np.asarray(parents)
        for j in range(len(names)):
            pj = par[j]
            ps = par[sigma[j]]
            want = -1 if pj < 0 else sigma[pj]
            if ps != want:
                raise bad(
                    "pairs",
                    f"make an asymmetric hierarchy: {names[j]!r} pairs with "
                    f"{names[sigma[j]]!r} but their parents "
                    f"{names[pj] if pj >= 0 else None!r} and "
                    f"{names[ps] if ps >= 0 else None!r} are not partners",
                )
    return sigma
