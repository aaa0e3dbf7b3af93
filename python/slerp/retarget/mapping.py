"""The joint mapping of a retarget: role → source joint(s) → target joint(s), what stayed
unmapped and what was ambiguous, and the JSON map file that overrides it."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from slerp.edit._base import bad
from slerp.retarget.roles import CHAINS, ROLES, RoleTable, recognise
from slerp.skeleton import Skeleton

__all__ = ["Mapping", "find_mapping", "read_map"]


@dataclass(frozen=True)
class Mapping:
    """Which source joints drive which target joints.

    Attributes
    ----------
    roles : dict
        Role → ``(source joints, target joints)`` for every role both skeletons have (a
        chain role's joints in order, either side possibly empty when the chest is mapped:
        the chain is distributed by fraction of its length).
    unmapped : dict
        Role → ``"source"``, ``"target"`` or ``"both"``: the skeleton(s) lacking it.
    ambiguous : dict
        ``"source"`` / ``"target"`` → role → candidate joints (left out).
    unmapped_target : tuple of str
        Target joints driven by no role: they keep their rest pose (IK helpers, sockets,
        accessories, fingers the source lacks), except poles and detached feet, which are placed.
    detached : frozenset of str
        Target roles that are IK controllers (placed every frame at their limb's end).
    poles : dict
        Target pole role → joint (placed in the knee's or elbow's plane every frame).
    from_file : bool
        Whether a map file gave any role.
    notes : dict
        Why each ambiguous role is ambiguous (``"source left_foot"`` → one line).
    """

    roles: dict[str, tuple[tuple[str, ...], tuple[str, ...]]]
    unmapped: dict[str, str]
    ambiguous: dict[str, dict[str, tuple[str, ...]]]
    unmapped_target: tuple[str, ...]
    detached: frozenset[str] = frozenset()
    poles: dict[str, str] = field(default_factory=dict)
    from_file: bool = False
    notes: dict[str, str] = field(default_factory=dict)

    def source(self, role: str) -> tuple[str, ...]:
        """The source joints of ``role`` (empty if unmapped)."""
        return self.roles.get(role, ((), ()))[0]

    def target(self, role: str) -> tuple[str, ...]:
        """The target joints of ``role`` (empty if unmapped)."""
        return self.roles.get(role, ((), ()))[1]

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready dict: the map file's form (``roles``) and what stayed out.

        Examples
        --------
        >>> from slerp.retarget import Mapping
        >>> m = Mapping({"head": (("Head",), ("head",))}, {"hips": "both"}, {}, ("prop",))
        >>> m.as_dict()["roles"]
        {'head': {'source': ['Head'], 'target': ['head']}}
        """
        return {
            "roles": {
                r: {"source": list(s), "target": list(t)} for r, (s, t) in self.roles.items()
            },
            "unmapped": dict(self.unmapped),
            "ambiguous": {
                side: {r: list(c) for r, c in roles.items()}
                for side, roles in self.ambiguous.items()
                if roles
            },
            "unmapped_target_joints": list(self.unmapped_target),
            "detached": sorted(self.detached),
            "poles": dict(self.poles),
        }


def read_map(path: Any) -> dict[str, Any]:
    """A map file's JSON (``{"roles": {role: {"source": [...], "target": [...]}}}``, the
    form :meth:`Mapping.as_dict` writes), checked for its shape (not yet against skeletons).

    Raises
    ------
    InvalidArgumentError
        Not JSON, not that shape, an unknown role (naming it).
    """
    p = Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise bad("map", f"{str(p)!r} cannot be read as JSON: {e}") from None
    roles = data.get("roles") if isinstance(data, dict) else None
    if not isinstance(roles, dict):
        raise bad("map", f"{str(p)!r} must hold an object with a 'roles' object")
    for role, v in roles.items():
        if role not in ROLES:
            raise bad("map", f"{str(p)!r} names role {role!r}, which is not one of {ROLES}")
        ok = isinstance(v, dict) and set(v) <= {"source", "target"}
        ok = ok and all(
            isinstance(v.get(k, []), list) and all(isinstance(n, str) for n in v.get(k, []))
            for k in ("source", "target")
        )
        if not ok:
            raise bad(
                "map",
                f"{str(p)!r}: role {role!r} must be {{'source': [names], 'target': [names]}}",
            )
    return dict(data)


def _apply_file(table: RoleTable, roles: dict[str, Any], key: str, sk: Skeleton) -> RoleTable:
    joints = dict(table.joints)
    amb = dict(table.ambiguous)
    detached = set(table.detached)
    for role, v in roles.items():
        if key not in v:
            continue
        names = tuple(v[key])
        for n in names:
            if n not in sk.names:
                raise bad(
                    "map",
                    f"role {role!r} names {key} joint {n!r}, which the {key} skeleton does "
                    f"not have",
                )
        if len(names) > 1 and role not in CHAINS:
            raise bad("map", f"role {role!r} is one joint, and the file gives {len(names)}")
        joints[role] = names
        amb.pop(role, None)
        detached.discard(role)
    seen: dict[str, str] = {}
    for role, names in joints.items():
        for n in names:
            if n in seen:
                raise bad("map", f"gives {key} joint {n!r} two roles ({seen[n]!r}, {role!r})")
            seen[n] = role
    return RoleTable(joints, amb, frozenset(detached), table.notes)


def find_mapping(source: Skeleton, target: Skeleton, map: Any = None) -> Mapping:
    """The roles of both skeletons (:func:`slerp.retarget.recognise`), paired.

    Parameters
    ----------
    source, target : Skeleton
    map : path or dict, optional
        A map file (or its parsed JSON): its roles replace the recognised ones, per side
        given; an empty list unmaps the role.

    Raises
    ------
    InvalidArgumentError
        A map file naming a joint a skeleton does not have (naming joint and skeleton), an
        unknown role, a joint given two roles.

    Examples
    --------
    >>> import slerp
    >>> from slerp.retarget import find_mapping
    >>> a = slerp.Skeleton(["root", "Head"], [-1, 0])
    >>> m = find_mapping(a, a, {"roles": {"head": {"source": ["Head"], "target": ["Head"]}}})
    >>> m.roles["head"]
    (('Head',), ('Head',))
    >>> try:
    ...     find_mapping(a, a, {"roles": {"head": {"source": ["Nose"]}}})
    ... except slerp.InvalidArgumentError as e:
    ...     print(e)
    map role 'head' names source joint 'Nose', which the source skeleton does not have
    """
    st, tt = recognise(source), recognise(target)
    from_file = False
    if map is not None:
        data = map if isinstance(map, dict) else read_map(map)
        roles = data.get("roles", {})
        st = _apply_file(st, roles, "source", source)
        tt = _apply_file(tt, roles, "target", target)
        from_file = bool(roles)
    mapped: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {}
    unmapped: dict[str, str] = {}
    have_chest = bool(st.joints.get("chest")) and bool(tt.joints.get("chest"))
    have_head = bool(st.joints.get("head")) and bool(tt.joints.get("head"))
    for role in ROLES:
        s, t = st.joints.get(role, ()), tt.joints.get(role, ())
        if role.endswith("_pole"):
            continue
        if role == "spine":
            ok = have_chest and bool(s or t)
        elif role == "neck":
            ok = have_chest and have_head and bool(t)
        else:
            ok = bool(s) and bool(t)
        if ok:
            mapped[role] = (s, t)
        elif not s or not t:
            unmapped[role] = "both" if not s and not t else ("source" if not s else "target")
    used = {n for _, t in mapped.values() for n in t}
    placed = {n for r, v in tt.joints.items() if r.endswith("_pole") for n in v}
    poles = {r: v[0] for r, v in tt.joints.items() if r.endswith("_pole") and v}
    rest = tuple(n for n in target.names if n not in used and n not in placed)
    notes = {f"source {r}": w for r, w in st.notes.items()}
    notes.update({f"target {r}": w for r, w in tt.notes.items()})
    return Mapping(
        mapped,
        unmapped,
        {"source": dict(st.ambiguous), "target": dict(tt.ambiguous)},
        rest,
        frozenset(r for r in tt.detached if r in mapped),
        poles,
        from_file,
        notes,
    )
