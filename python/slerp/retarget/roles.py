"""Humanoid roles of a skeleton's joints, recognised from names and topology together.

Names say what a joint is *like* (a lower arm, a foot); the hierarchy says which joint plays
the role. Each name is reduced to its stem (the namespace ``mixamorig:``, the side marker that
:func:`slerp.edit.side_of` finds, digits and separators taken out, lower case: ``LeftUpLeg``
→ ``upleg``, ``Hand.L`` → ``hand``) and the stem to a *class* by keywords. Then, per side:

- the **lower leg** is the one joint of the side whose class is ``lower_leg`` (``Leg``,
  ``LowerLeg``, ``shin``, ``calf``, ``Knee``); the **upper leg** its parent; the **foot** its
  child of class ``foot`` (or its only child), else the side's one ``foot`` joint elsewhere
  in the hierarchy (an IK controller, as in Blender rigs exported to glTF); the **toes** the
  foot's child of class ``toes``;
- the **lower arm** the one joint of class ``lower_arm`` (``ForeArm``, ``LowerArm``,
  ``Elbow``); the **upper arm** its parent, *whatever its name* (mocapbank's
  ``LeftShoulder`` → ``LeftElbow``: the shoulder joint is the upper arm); the **clavicle**
  the upper arm's parent when it is a joint of the same side (CMU's and Mixamo's
  ``LeftShoulder``, mocapbank's ``LeftCollar``); the **hand** the lower arm's child of class
  ``hand`` (``Hand``, ``Wrist``);
- a **pole** (class ``pole``: ``PoleTarget.L``) belongs to the knee or the elbow it is
  nearer to at rest.

Then the centre: the **hips** are the lowest common ancestor of the two upper legs, the
**chest** that of the two arms (clavicles, else upper arms), the **spine** the joints between
them, the **head** the chest's descendant of class ``head`` (else the end of its centre
chain) and the **neck** the joints between chest and head. A role whose evidence is
contradictory (two lower arms on one side, a chest that is no descendant of the hips) is
*ambiguous*: left out and reported by name, with its candidates.

**Fingers** are chains, per side: from each child of class ``finger`` of the hand (else of
the lower arm: ``robot.glb``'s palms hang off ``LowerArm.L``) down its only finger child,
end sites left out. A chain is the ``thumb``, ``index``, ``middle``, ``ring`` or ``pinky``
that one of its names says (``LeftHandIndex1``, ``Palm1.L`` → ``Index.L``, Unity's
``Left Little Proximal``); one chain that names no finger (CMU's ``LeftFingerBase`` →
``LFingers``) plays the middle finger, the hand's central chain. Two chains of one finger,
several unnamed ones, or one named like two fingers are ambiguous.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from slerp.edit.sides import side_of, without_side
from slerp.skeleton import Skeleton, forward_kinematics

__all__ = ["CHAINS", "FINGERS", "ROLES", "RoleTable", "is_metacarpal", "recognise", "stem"]

_LIMB = ("clavicle", "upper_arm", "lower_arm", "hand", "upper_leg", "lower_leg", "foot", "toes")
#: Every role, in order. ``spine`` and ``neck`` are chains (several joints, hips to chest and
#: chest to head, exclusive); every other role is one joint. Poles are IK helpers, placed,
#: not mapped from the source.
ROLES: tuple[str, ...] = (
    "hips",
    "spine",
    "chest",
    "neck",
    "head",
    *(f"{s}_{r}" for s in ("left", "right") for r in _LIMB),
    *(f"{s}_{r}_pole" for s in ("left", "right") for r in ("knee", "elbow")),
    *(f"{s}_{f}" for s in ("left", "right") for f in ("thumb", "index", "middle", "ring", "pinky")),
)
#: The finger roles (chains, one per finger and side).
FINGERS = frozenset(
    f"{s}_{f}" for s in ("left", "right") for f in ("thumb", "index", "middle", "ring", "pinky")
)
#: The roles that are chains of joints.
CHAINS = frozenset({"spine", "neck"}) | FINGERS
_FINGER_KIND: tuple[tuple[str, str], ...] = (
    ("thumb", r"thumb|pollex"),
    ("index", r"index|pointer"),
    ("middle", r"middle"),
    ("ring", r"ring"),
    ("pinky", r"pinky|little|small"),
)

# a stem's class, by the first rule that matches (order matters: "forearm" before "arm")
_CLASSES: tuple[tuple[str, str], ...] = (
    ("helper", r"twist|roll|end$|top|eye|jaw|nub|socket|prop|weapon"),
    ("pole", r"pole|target|ik"),
    ("finger", r"thumb|index|middle|ring|pinky|little|finger|palm|digit|metacarpal"),
    ("toes", r"toe|ball"),
    ("foot", r"foot|ankle"),
    ("upper_leg", r"upleg|upperleg|thigh|femur"),
    ("lower_leg", r"lowerleg|shin|calf|knee|tibia|leg"),
    ("hip", r"hip"),
    ("hand", r"hand|wrist"),
    ("lower_arm", r"forearm|lowerarm|elbow|radius|ulna"),
    ("upper_arm", r"upperarm|uparm|humerus|arm"),
    ("clavicle", r"clavicle|collar|shoulder"),
    ("head", r"head"),
    ("neck", r"neck"),
    ("spine", r"spine|chest|torso|abdomen|back|waist|belly"),
    ("hips", r"hips|pelvis|root"),
)


def stem(name: str) -> str:
    """A joint name without namespace, side marker, digits and separators, lower case.

    Examples
    --------
    >>> from slerp.retarget import stem
    >>> stem("mixamorig:LeftUpLeg"), stem("Hand.L"), stem("RFingers"), stem("Spine1")
    ('upleg', 'hand', 'fingers', 'spine')
    """
    base = without_side(name)
    base = base.rsplit(":", 1)[-1]
    return re.sub(r"[^a-z]", "", base.lower())


def is_metacarpal(name: str) -> bool:
    """Whether a finger chain's first joint is named as the hand's bone of that finger (a
    palm, a metacarpal, CMU's ``LeftFingerBase``), not its first phalanx.

    Examples
    --------
    >>> from slerp.retarget.roles import is_metacarpal
    >>> is_metacarpal("Palm1.L"), is_metacarpal("LeftFingerBase"), is_metacarpal("LeftHandIndex1")
    (True, True, False)
    """
    return re.search(r"palm|metacarpal|carpal|base", stem(name)) is not None


def _class(name: str) -> str | None:
    st = stem(name)
    for cls, rx in _CLASSES:
        if re.search(rx, st):
            return cls
    return None


@dataclass(frozen=True)
class RoleTable:
    """The roles recognised in one skeleton.

    Attributes
    ----------
    joints : dict
        Role → joint names (one for a joint role, the chain in order, hips side first, for
        ``spine`` and ``neck``; a chain may be empty).
    ambiguous : dict
        Role → the candidate joint names for a role left out because its evidence
        disagrees (why is in :attr:`notes`).
    detached : frozenset of str
        Roles whose joint is not a descendant of the limb it ends (IK controllers, such as a
        Blender rig's ``Foot.L`` under the root): placed every frame, not only rotated.
    notes : dict
        Role → one line saying why it is ambiguous.
    """

    joints: dict[str, tuple[str, ...]]
    ambiguous: dict[str, tuple[str, ...]] = field(default_factory=dict)
    detached: frozenset[str] = frozenset()
    notes: dict[str, str] = field(default_factory=dict)


def _ancestors(parents: np.ndarray, j: int) -> list[int]:
    out = []
    while j >= 0:
        out.append(j)
        j = int(parents[j])
    return out


def _lca(parents: np.ndarray, a: int, b: int) -> int | None:
    aa = _ancestors(parents, a)
    for x in _ancestors(parents, b):
        if x in aa:
            return x
    return None


def recognise(skeleton: Skeleton) -> RoleTable:
    """The humanoid roles of ``skeleton``'s joints (see the module docs for the rules).

    Examples
    --------
    >>> import slerp
    >>> from slerp.retarget import recognise
    >>> names = ["Hips", "Spine", "Chest", "Neck", "Head",
    ...          "LeftShoulder", "LeftElbow", "LeftWrist",
    ...          "RightShoulder", "RightElbow", "RightWrist",
    ...          "LeftHip", "LeftKnee", "LeftAnkle", "RightHip", "RightKnee", "RightAnkle"]
    >>> parents = [-1, 0, 1, 2, 3, 2, 5, 6, 2, 8, 9, 0, 11, 12, 0, 14, 15]
    >>> t = recognise(slerp.Skeleton(names, parents))
    >>> t.joints["left_upper_arm"], t.joints["spine"], t.joints["left_clavicle"]
    (('LeftShoulder',), ('Spine',), ())
    """
    names = skeleton.names
    par = skeleton.parents
    nj = len(names)
    children: list[list[int]] = [[] for _ in range(nj)]
    for j in range(nj):
        if par[j] >= 0:
            children[int(par[j])].append(j)
    cls = [_class(n) for n in names]
    sides = [side_of(n) for n in names]
    side = [s.side if s is not None else None for s in sides]
    joints: dict[str, tuple[str, ...]] = {r: () for r in ROLES}
    ambiguous: dict[str, tuple[str, ...]] = {}
    notes: dict[str, str] = {}
    detached: set[str] = set()
    _, rest_pos = forward_kinematics(skeleton, skeleton.rest_pose())
    rest_pos = np.asarray(rest_pos)
    found: dict[str, int] = {}
    finger_chains: dict[str, tuple[str, ...]] = {}

    def _fingers(sd: str, base: int, names: Sequence[str], children: list[list[int]],
                 cls: list[str | None]) -> None:  # fmt: skip
        chains: dict[str, list[tuple[str, ...]]] = {}
        for c in children[base]:
            if cls[c] != "finger":
                continue
            chain = [c]
            while True:
                nxt = [k for k in children[chain[-1]] if cls[k] == "finger"]
                if len(nxt) != 1:
                    break
                chain.append(nxt[0])
            kinds = {
                kind for j in chain for kind, rx in _FINGER_KIND if re.search(rx, stem(names[j]))
            }
            if len(kinds) > 1:  # one chain named like two fingers: each role reported
                for kind in sorted(kinds):
                    ambiguous[f"{sd}_{kind}"] = tuple(names[j] for j in chain)
                    notes[f"{sd}_{kind}"] = "one finger chain is named like several fingers"
                continue
            kind = kinds.pop() if kinds else ""
            chains.setdefault(kind, []).append(tuple(names[j] for j in chain))
        if "" in chains and "middle" not in chains:  # an unnamed chain: the middle finger
            chains["middle"] = chains.pop("")
        for kind, cs in chains.items():
            role = f"{sd}_{kind}"
            if kind == "" or role in ambiguous:
                continue
            if len(cs) == 1:
                finger_chains[role] = cs[0]
            else:
                ambiguous[role] = tuple(n for c in cs for n in c)
                notes[role] = (
                    "several finger chains of this side are named like it, or name no finger"
                )

    def unique(role: str, cands: list[int], why: str) -> int | None:
        if len(cands) == 1:
            return cands[0]
        if len(cands) > 1:
            ambiguous[role] = tuple(names[c] for c in cands)
            notes[role] = why
        return None

    def set_role(role: str, j: int | None) -> None:
        if j is not None:
            joints[role] = (names[j],)
            found[role] = j

    for sd in ("left", "right"):
        mine = [j for j in range(nj) if side[j] == sd]
        # legs
        low = unique(
            f"{sd}_lower_leg",
            [j for j in mine if cls[j] == "lower_leg"],
            "several joints of this side are named like a lower leg",
        )
        if low is not None:
            set_role(f"{sd}_lower_leg", low)
            up = int(par[low])
            if up >= 0 and side[up] == sd:
                set_role(f"{sd}_upper_leg", up)
            kids = [c for c in children[low] if cls[c] == "foot"]
            if not kids and len(children[low]) == 1 and cls[children[low][0]] is None:
                kids = children[low]
            foot = kids[0] if len(kids) == 1 else None
            if foot is None and not children[low]:
                sub = set(_subtree(children, low))
                foot = unique(
                    f"{sd}_foot",
                    [j for j in mine if cls[j] == "foot" and j not in sub],
                    "several joints of this side are named like a foot",
                )
                if foot is not None:
                    detached.add(f"{sd}_foot")
            set_role(f"{sd}_foot", foot)
            if foot is not None:
                toes = [c for c in children[foot] if cls[c] == "toes"]
                set_role(f"{sd}_toes", toes[0] if len(toes) == 1 else None)
        # arms
        low = unique(
            f"{sd}_lower_arm",
            [j for j in mine if cls[j] == "lower_arm"],
            "several joints of this side are named like a lower arm",
        )
        if low is not None:
            set_role(f"{sd}_lower_arm", low)
            up = int(par[low])
            if up >= 0 and side[up] == sd:
                set_role(f"{sd}_upper_arm", up)
                cl = int(par[up])
                if cl >= 0 and side[cl] == sd and cls[cl] in (None, "clavicle"):
                    set_role(f"{sd}_clavicle", cl)
            hands = [c for c in children[low] if cls[c] == "hand"]
            set_role(f"{sd}_hand", hands[0] if len(hands) == 1 else None)
            _fingers(sd, hands[0] if len(hands) == 1 else low, names, children, cls)
        # poles: to the knee or the elbow nearer at rest
        for p in (j for j in mine if cls[j] == "pole"):
            near = {
                k: float(np.linalg.norm(rest_pos[p] - rest_pos[found[f"{sd}_lower_{x}"]]))
                for k, x in (("knee", "leg"), ("elbow", "arm"))
                if f"{sd}_lower_{x}" in found
            }
            if near:
                role = f"{sd}_{min(near, key=near.__getitem__)}_pole"
                if role in found:
                    ambiguous[role] = (names[found.pop(role)], names[p])
                    notes[role] = "two pole joints of this side are nearest to it"
                    joints[role] = ()
                elif role not in ambiguous:
                    set_role(role, p)
    for role, chain in finger_chains.items():
        joints[role] = chain
    # the centre
    legs = [found.get(f"{s}_upper_leg") for s in ("left", "right")]
    hips = _lca(par, legs[0], legs[1]) if None not in legs else None  # type: ignore[arg-type]
    arm_tops = [found.get(f"{s}_clavicle", found.get(f"{s}_upper_arm")) for s in ("left", "right")]
    chest = _lca(par, arm_tops[0], arm_tops[1]) if None not in arm_tops else None  # type: ignore[arg-type]
    if hips is not None and chest is not None and hips not in _ancestors(par, chest):
        ambiguous["chest"] = (names[chest],)
        notes["chest"] = "the arms' common ancestor is not above the hips' spine"
        chest = None
    set_role("hips", hips)
    if chest is not None:
        set_role("chest", chest)
        if hips is not None:
            path = _ancestors(par, chest)
            joints["spine"] = tuple(names[j] for j in reversed(path[1 : path.index(hips)]))
        below = [j for j in _subtree(children, chest) if side[j] is None and j != chest]
        heads = [j for j in below if cls[j] == "head"]
        head = heads[0] if len(heads) == 1 else None
        if len(heads) > 1:  # the highest one (a head's own helpers are below it)
            tops = [h for h in heads if not any(a in heads for a in _ancestors(par, h)[1:])]
            head = unique("head", tops, "several centre joints are named like a head")
        if head is None and not heads:  # the end of the centre chain from the chest
            j = chest
            while True:
                nxt = [c for c in children[j] if side[c] is None and cls[c] != "helper"]
                if len(nxt) != 1:
                    break
                j = nxt[0]
            head = j if j != chest else None
        if head is not None:
            set_role("head", head)
            path = _ancestors(par, head)
            joints["neck"] = tuple(names[j] for j in reversed(path[1 : path.index(chest)]))
    return RoleTable(joints, ambiguous, frozenset(detached), notes)


def _subtree(children: Sequence[Sequence[int]], j: int) -> list[int]:
    out = [j]
    i = 0
    while i < len(out):
        out.extend(children[out[i]])
        i += 1
    return out
