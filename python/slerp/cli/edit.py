"""``slerp edit``: trim, retime, reverse, mirror, root motion, canonical form, loops and
joins of a file's clips (:func:`slerp.edit.files.edit_to`, through the ``"edit"`` operation of
:mod:`slerp.batch`)."""

from __future__ import annotations

from typing import Any

import click

from slerp.batch import Result
from slerp.cli import common


@click.command(context_settings=common.CONTEXT)
@common.file_command("edit")
@common.guard
def edit(**params: Any) -> None:
    """Edit the clips of a file: the everyday edits of slerp.edit, in one pass.

    Each clip (or --clip NAME) is, in this order: trimmed (--trim START:END, then moved to
    start at 0), retimed (--speed), reversed, mirrored across the character's left-right
    plane (left and right joints paired by their names), taken in place (--root-in-place:
    the root's ground travel and heading out), put in canonical form (facing +z, over the
    origin, on the floor), looped (--loop SECONDS: the end blended into the first pose) and
    followed by another file's clip (--append FILE, --crossfade SECONDS). In a BVH the trim
    and the loop fall on frames. The summary lists each clip's edits and, where an edit is
    not exact, the largest change it made (in the file's length units) where it should have
    changed nothing. --into CHARACTER.glb adds the edited clip to that file (of the same
    skeleton) as a new animation (--name NAME), everything else in it kept, written to OUT.

    Several files, folders (recursive, --glob) or - (paths on stdin) make OUT a folder, done
    in --jobs processes (or on --scheduler's Dask workers), as the other file commands.

    \b
    Examples:
      slerp edit 01_01.bvh -o start.bvh --trim 0:4
      slerp edit Fox.glb -o fox.glb --clip Walk --speed 1.5 --loop 0.2
      slerp edit walk.bvh -o walk_loop.bvh --root-in-place --canonical --loop 0.25
      slerp edit a.bvh -o ab.bvh --append b.bvh --crossfade 0.5
      slerp edit Fox.glb -o fox2.glb --clip Walk --reverse --into Fox.glb --name WalkBack
      slerp edit mocap/ -o edited/ --trim 1:3 --jobs 4
    """
    common.run_command("edit", params, summary, lines, label="editing")


def summary(file: str, r: Result) -> dict[str, Any]:
    """The one-file ``--json`` summary."""
    return {"input": file, "output": [str(p) for p in r.files], **r.details}


def lines(file: str, r: Result) -> list[str]:
    """The one-file text."""
    out = []
    for c in r.details.get("clips", []):
        out.append(
            f"clip {common.printable(c['name'])}: {c['duration_before']:.6g} s -> "
            f"{c['duration_after']:.6g} s; "
            + "; ".join(
                [*c["edits"]]
                + ([f"added as {common.printable(c['added_as'])}"] if "added_as" in c else [])
            )
        )
    out.append(f"wrote {common.files_text(r.files)}")
    return out
