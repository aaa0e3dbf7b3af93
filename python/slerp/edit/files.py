"""Edits of a file's clips: :func:`edit_to`, what ``slerp edit`` runs (through the ``"edit"``
operation of :mod:`slerp.batch`).

The edited clips go back into the document with :func:`slerp.io.with_clips` (each replaces
the clip of its name; the rest of the file is kept) and are written atomically; with ``into``
they are added as new animations of another file of the same skeleton (a character's glTF:
its meshes, skins, materials and other animations kept byte for byte). What a document cannot
take is refused: a mirror whose mirrored rest offsets differ from the file's (an asymmetric
rig: the mirrored clip needs a skeleton of its own, which :func:`slerp.io.from_clips` writes to
a new file from Python).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from slerp.edit._base import C, bad, height, key_times
from slerp.edit.joins import close_loop, join
from slerp.edit.mirror import mirror as mirror_clip
from slerp.edit.placement import canonical as canonical_clip
from slerp.edit.root import split_root_motion
from slerp.edit.timing import retime
from slerp.edit.timing import reverse as reverse_clip
from slerp.edit.timing import trim as trim_clip
from slerp.io import (
    Document,
    formats,
    from_clips,
    metres_per_bvh_unit,
    paths,
    read,
    with_clips,
    write,
)
from slerp.keyframes.world import scale_clip
from slerp.skeleton import Skeleton

__all__ = ["EditFileResult", "edit_to"]


@dataclasses.dataclass(frozen=True)
class EditFileResult:
    """What :func:`edit_to` did.

    Attributes
    ----------
    document : Document
        The document written.
    files : list of Path
    clips : list of dict
        Per edited clip: ``name``, ``duration_before``, ``duration_after``, ``edits`` (each
        edit's one-line summary) and ``max_change`` (the largest of its edits' reported
        changes, in the file's length units).
    format : str
    """

    document: Document
    files: list[Path]
    clips: list[dict[str, Any]]
    format: str


def _rest_change(edited: C, original: Skeleton) -> tuple[float, float]:
    """How far a mirrored clip's rest is from the file's: (offsets, rotations)."""
    sk = edited.skeleton
    dt = float(np.max(np.abs(sk.translations - original.translations), initial=0.0))
    dr = float(np.max(np.abs(sk.rotations - original.rotations), initial=0.0))
    return dt, dr


def _symmetric(edited: C, original: Skeleton) -> bool:
    """Whether the mirrored rest equals the file's to rounding (1e-9 of the skeleton's size)."""
    dt, dr = _rest_change(edited, original)
    return dt <= 1e-9 * height(edited) and dr <= 1e-9


def _own_rest_refused(edited: C, original: Skeleton, name: str, why: str) -> Exception:
    dt, dr = _rest_change(edited, original)
    return bad(
        paths.option_name("mirror"),
        f"of clip {name!r} needs rest offsets of its own (the rig is not symmetric: its "
        f"mirrored rest differs by {dt:.3g} in offsets, {dr:.3g} in rotations), and {why}; "
        f"mirror it in Python and write it with slerp.io.from_clips",
    )


def _rebuilt(edited: C, skeleton: Skeleton, name: str) -> C:
    """``edited``'s channels on ``skeleton``, named ``name``, its edit reports kept."""
    chans: dict[str, dict[str | int, Any]] = {"rotations": {}, "translations": {}, "scales": {}}
    for (joint, path), c in edited.channels.items():
        chans[path + "s"][joint] = c
    out = type(edited)(
        skeleton, chans["rotations"], chans["translations"], chans["scales"], name=name
    )
    out._edits = edited.edits
    return out


def edit_to(
    path: Any,
    doc: Document,
    *,
    format: str | None = None,
    clip: str | None = None,
    trim: tuple[float, float] | None = None,
    speed: float | None = None,
    reverse: bool = False,
    mirror: bool = False,
    root_in_place: bool = False,
    canonical: bool = False,
    loop: float | None = None,
    append: Any = None,
    crossfade: float = 0.0,
    into: Any = None,
    name: str | None = None,
    in_place: bool = False,
) -> EditFileResult:
    """Edit ``doc``'s clips (every clip, or the one named ``clip``) and write the document to
    ``path``, atomically.

    In a file of frames (BVH in or out) the trim's ends and the loop's length are moved to
    the nearest frames, so that the result stays on the clip's frame grid. The edits run in
    this order, each the :mod:`slerp.edit` function of its name: ``trim``
    ``(start, end)`` seconds, ``retime(speed)``, ``reverse``, ``mirror`` (across the
    character's left–right plane), ``root_in_place`` (:func:`split_root_motion`, keeping the
    in-place clip), ``canonical``, ``close_loop(loop)``, and ``join`` with ``append``'s clip
    of the same name (else its first) over ``crossfade`` seconds.

    With ``into`` (a path or a :class:`~slerp.io.Document` of the same skeleton, such as the
    character's glTF) the edited clips are written as new animations of that file instead of
    back into ``doc``: the clip's own name, or ``name`` (one clip: choose it with ``clip``).
    A name the file already has is refused (its animation is never replaced), and ``path``
    may not be ``into`` itself (write a new file).

    Raises
    ------
    InvalidArgumentError
        No such clip; a clip the file cannot hold (see the module docs); an edit's own
        refusals (naming the argument).
    """
    out = paths.check_output(path, doc, in_place=in_place)
    target = doc
    opt = paths.option_name
    if into is not None:
        target = into if isinstance(into, Document) else read(into, bvh_unit=doc.bvh_unit)
        if paths.resolve(out) in paths.input_files(target):  # never over the file added to
            raise bad(opt("into"), f"is {out}, the file written: write the result to a new file")
    elif name is not None:
        raise bad(opt("name"), f"names the animation added with {opt('into')}")
    fmt = formats.for_path(out, format).name
    clips = doc.clips
    if clip is not None:
        names = [c.name for c in clips]
        if clip not in names:
            raise bad("clip", f"{clip!r} is not a clip of the file; its clips are {names}")
        clips = [c for c in clips if c.name == clip]
    if name is not None and len(clips) != 1:
        raise bad(
            opt("name"),
            f"names one animation, and {len(clips)} clips are edited: choose one with "
            f"{opt('clip')}",
        )
    if into is not None:
        have = {c.name for c in target.clips}
        for c in clips:
            new_name = name if name is not None else c.name
            if new_name in have:
                raise bad(
                    opt("into"),
                    f"already has an animation {new_name!r} (never replaced): give another "
                    f"{opt('name')}",
                )
    other = None
    if append is not None:
        other_doc = append if isinstance(append, Document) else read(append)
        other = {c.name: c for c in other_doc.clips}
        if not other:
            raise bad("append", "has no clip to append")
    # a file of frames (BVH) or an output of frames: the edits' times on the clip's frames
    framed = formats.get(doc.format).uniform_frames or formats.get(fmt).uniform_frames
    edited = []
    summary = []
    own_rest: list[Any] = []  # mirrored clips of an asymmetric rig: skeletons of their own
    for c in clips:
        e = c
        grid = key_times(c)
        if trim is not None:
            a, b = trim
            if framed:
                a, b = (float(grid[np.argmin(np.abs(grid - x))]) for x in (a, b))
            e = trim_clip(e, a, b, rebase=True)
        if speed is not None:
            e = retime(e, speed)
        if reverse:
            e = reverse_clip(e)
        if mirror:
            e = mirror_clip(e)
            if _symmetric(e, c.skeleton):
                e = _rebuilt(e, c.skeleton, e.name)  # the file's own skeleton
            else:
                own_rest.append(e)
        if root_in_place:
            e = split_root_motion(e)[0]
        if canonical:
            e = canonical_clip(e)
        if loop is not None:
            length = loop
            if framed and grid.shape[0] > 1:
                g = key_times(e)
                length = float(g[-1] - g[np.argmin(np.abs(g - (g[-1] - loop)))]) or loop
            e = close_loop(e, length)
        if other is not None:
            o = other.get(c.name) or next(iter(other.values()))
            e = join(e, o, crossfade)
        edited.append(e)
        summary.append(
            {
                "name": c.name,
                "duration_before": c.duration,
                "duration_after": e.duration,
                "edits": [str(r) for r in e.edits],
                "max_change": max((r.max_change for r in e.edits), default=0.0),
            }
        )
    if own_rest:
        row = formats.get(doc.format)
        e = own_rest[0]
        if not row.skeleton_only:
            raise _own_rest_refused(
                e,
                doc.clips[0].skeleton,
                e.name,
                (f"a {row.title} file binds more than the motion to its joints (meshes, skins)"),
            )
        if into is not None or len(edited) != len(doc.clips):
            raise _own_rest_refused(
                e,
                doc.clips[0].skeleton,
                e.name,
                "the file's other clips keep the old rest (edit every clip, no --into)",
            )
        # the file holds only the skeleton and its clips: the mirrored ones replace them all
        unit = doc.bvh_unit if doc.bvh_unit is not None else "cm"
        factor = 1.0 if row.metres else metres_per_bvh_unit(unit)
        new = from_clips([scale_clip(x, factor) for x in edited])
        files = write(out, new, format=fmt, bvh_unit=unit)
        return EditFileResult(new, files, summary, fmt)
    if into is None:
        new = with_clips(doc, edited)
    else:
        sk = target.skeleton
        if sk is None:
            raise bad(opt("into"), "has no skeleton to add the clips to")
        added = [_rebuilt(e, e.skeleton, name if name is not None else e.name) for e in edited]
        new = with_clips(target, added, add=True)
        for s_ in summary:
            s_["added_as"] = name if name is not None else s_["name"]
    files = write(out, new, format=fmt)
    return EditFileResult(new, files, summary, fmt)
