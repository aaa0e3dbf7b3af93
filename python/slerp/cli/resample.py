"""``slerp resample``: sample tracks at a frame rate (:func:`slerp.keyframes.resample_to`,
through the ``"resample"`` operation of :mod:`slerp.batch`)."""

from __future__ import annotations

from typing import Any

import click

from slerp.batch import Result
from slerp.cli import common


@click.command(context_settings=common.CONTEXT)
@common.file_command("resample")
@common.guard
def resample(**params: Any) -> None:
    """Sample whole clips densely at a frame rate, with a chosen method.

    Every channel of every clip (or of --clip NAME; or the tracks named with --track) —
    rotations, translations and scales — is evaluated at FPS samples per second from its
    first key to its last and written in the format of OUT: glTF as LINEAR samples (STEP
    stays STEP; other channels untouched), BVH as Euler channels in each joint's own order
    (all joints and the root translation on the new frame grid), CSV/JSON as keys (rotations
    only: a warning names the translations and scales not written). The summary says per
    clip how many channels of each path were resampled.

    Several files, folders (recursive, --glob) or - (paths on stdin) make OUT a folder: each
    output at its input's path below the inputs' common folder, done in --jobs processes (or
    on --scheduler's Dask workers), with a summary table; a bad file is reported and the
    others go on (exit 1 if any was bad, 2 on an internal error).

    \b
    Examples:
      slerp resample Fox.glb -o fox60.glb --fps 60 --method squad
      slerp resample 01_01.bvh -o 01_01_30.bvh --fps 30
      slerp resample Fox.glb -o walk30.bvh --fps 30 --clip Walk
      slerp resample walk.json -o dense.json --fps 120 --by angle --track hip
      slerp resample mocap/ -o mocap30/ --fps 30 --jobs 4
    """
    common.run_command("resample", params, summary, lines, label="resampling")


def summary(file: str, r: Result) -> dict[str, Any]:
    """The one-file ``--json`` summary."""
    return {"input": file, "output": [str(p) for p in r.files], **r.details}


def lines(file: str, r: Result) -> list[str]:
    """The one-file text."""
    res = r.value
    out = [
        f"{common.printable(t.name)}: {t.keys_before} -> {t.keys_after} keys" for t in res.tracks
    ]
    out += [
        f"{common.printable(v.name)} ({v.path}): {v.keys_before} -> {v.keys_after} keys"
        for v in res.vectors
    ]
    for c in res.clips():
        paths = ", ".join(f"{c[p]} {p}" for p in ("rotation", "translation", "scale") if c[p])
        out.append(
            f"clip {common.printable(c['name'])}: {paths} channel(s), "
            f"{c['keys_before']} -> {c['keys_after']} keys"
        )
    out.append(f"wrote {common.files_text(r.files)}")
    return out
