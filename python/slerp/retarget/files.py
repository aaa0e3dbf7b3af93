"""Retargeting files: :func:`retarget_to`, what ``slerp retarget`` runs (through the
``"retarget"`` operation of :mod:`slerp.batch`): a motion file's clips retargeted onto a
character's skeleton and added to the character's file as new animations (its meshes, skins,
materials and other animations kept byte for byte), written to a new file."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any, Literal

from slerp.edit._base import bad
from slerp.io import Document, formats, metres_per_bvh_unit, paths, with_clips, write
from slerp.io._dispatch import read_rig
from slerp.retarget.core import RetargetReport, retarget
from slerp.retarget.mapping import find_mapping, read_map

__all__ = ["RetargetFileResult", "retarget_to"]


@dataclasses.dataclass(frozen=True)
class RetargetFileResult:
    """What :func:`retarget_to` did.

    Attributes
    ----------
    document : Document
        The character's document with the new animations, as written (read with
        :func:`slerp.io._dispatch.read_rig` when ``onto`` is a path: the character's own
        animations carried untouched, not decoded, so its clips are the added ones).
    files : list of Path
    clips : list of dict
        Per retargeted clip: ``name``, ``added_as``, ``frames``, ``duration``, ``scale``
        (target metres per source metre), ``mapping`` (:meth:`Mapping.as_dict`) and
        ``quality`` (:meth:`Quality.as_dict`, degrees).
    format : str
    """

    document: Document
    files: list[Path]
    clips: list[dict[str, Any]]
    format: str


def retarget_to(
    path: Any,
    doc: Document,
    *,
    onto: Any,
    format: str | None = None,
    clip: str | None = None,
    name: str | None = None,
    map: Any = None,
    source_up: Literal["y", "z"] = "y",
    plant_feet: bool = False,
    bvh_unit: Any = "cm",
    in_place: bool = False,
) -> RetargetFileResult:
    """Retarget ``doc``'s clips (or the one named ``clip``) onto the skeleton of ``onto``
    (a character's glTF, path or :class:`~slerp.io.Document`) with
    :func:`slerp.retarget.retarget` (``source_up``, ``plant_feet`` as it takes them), add
    them to it as new animations (each the clip's name, or ``name`` for one clip) and write
    it to ``path``, atomically.

    ``bvh_unit`` is the source's length unit where it is a BVH (the scale in the summary is
    target metres per source metre; the motion itself is scaled by the hip heights' ratio
    whatever the unit). A name the character already has is refused (never replaced), and
    ``path`` may be neither the motion nor the character (``in_place=True`` is refused: the
    batch runner passes it, always false for this operation).

    Raises
    ------
    InvalidArgumentError
        No such clip; a name taken; a character without a skeleton; a bad map file (naming
        the joint or role); :func:`~slerp.retarget.retarget`'s refusals.
    """
    if in_place:
        raise bad("in_place", "is refused: a retarget writes a new file, never over an input")
    out = paths.check_output(path, doc, in_place=False)
    opt = paths.option_name
    target = onto if isinstance(onto, Document) else read_rig(onto)
    if paths.resolve(out) in paths.input_files(target):
        raise bad(opt("onto"), f"is {out}, the file written: write the result to a new file")
    sk = target.skeleton
    if sk is None:
        raise bad(opt("onto"), "has no skeleton to retarget onto")
    fmt = formats.for_path(out, format).name
    clips = doc.clips
    if not clips:
        raise bad("file", "has no clip to retarget")
    if clip is not None:
        have = [c.name for c in clips]
        if clip not in have:
            raise bad("clip", f"{clip!r} is not a clip of the file; its clips are {have}")
        clips = [c for c in clips if c.name == clip]
    if name is not None and len(clips) != 1:
        raise bad(opt("name"), f"names one animation, and {len(clips)} clips are retargeted")
    taken = set(target.clip_sizes())
    data = read_map(map) if map is not None and not isinstance(map, dict) else map
    unit = 1.0
    if not formats.get(doc.format).metres:
        unit = metres_per_bvh_unit(bvh_unit if doc.bvh_unit is None else doc.bvh_unit)
    added = []
    summary = []
    for c in clips:
        new_name = name if name is not None else c.name
        if new_name in taken:
            raise bad(
                opt("onto"),
                f"already has an animation {new_name!r} (never replaced): give another "
                f"{opt('name')}",
            )
        taken.add(new_name)
        m = find_mapping(c.skeleton, sk, data)
        r = retarget(
            c,
            sk,
            mapping=m,
            source_up=source_up,
            name=new_name,
            plant_feet=plant_feet,
        )
        rep = r.edits[-1]
        assert isinstance(rep, RetargetReport) and rep.quality is not None
        added.append(r)
        summary.append(
            {
                "name": c.name,
                "added_as": new_name,
                "frames": int(rep.details["frames"]),
                "duration": r.duration,
                "scale": rep.scale / unit,
                "mapping": m.as_dict(),
                "quality": rep.quality.as_dict(),
                **({"plant_feet": rep.details["plant_feet"]} if plant_feet else {}),
            }
        )
    new = with_clips(target, added, add=True)
    files = write(out, new, format=fmt)
    return RetargetFileResult(new, files, summary, fmt)
