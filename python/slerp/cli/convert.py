"""``slerp convert``: between formats and Euler orders (:func:`slerp.keyframes.convert_to`,
through the ``"convert"`` operation of :mod:`slerp.batch`)."""

from __future__ import annotations

from typing import Any

import click

from slerp.batch import Result
from slerp.cli import common


@click.command(context_settings=common.CONTEXT)
@common.file_command("convert")
@common.guard
def convert(**params: Any) -> None:
    """Convert between formats and Euler orders.

    The same format in and out (and no --euler) is a lossless round trip: an unchanged file
    comes out byte for byte. Between formats the rotation tracks are carried over (a BVH
    from another format needs tracks sharing one evenly spaced frame grid: resample first);
    BVH <-> glTF carries whole clips on the skeleton: the hierarchy, offsets (scaled by
    --bvh-unit), root motion (translations) and each joint's channel order (a BVH has no
    scale: a warning names the joints); a glTF with several animations becomes one BVH per
    clip unless --clip picks one. CSV/JSON hold rotations: a warning names the translations
    and scales not written. The summary says per clip which channels were written.

    Several files, folders (recursive, --glob) or - (paths on stdin) make OUT a folder: each
    output at its input's path below the inputs' common folder, done in --jobs processes (or
    on --scheduler's Dask workers), with a summary table; a bad file is reported and the
    others go on (exit 1 if any was bad, 2 on an internal error).

    \b
    Examples:
      slerp convert 01_01.bvh -o 01_01.json
      slerp convert 01_01.bvh -o 01_01_xyz.bvh --euler XYZ
      slerp convert walk.csv -o walk.glb
      slerp convert 01_01.bvh -o 01_01.glb --bvh-unit 0.05644
      slerp convert Fox.glb -o walk.bvh --clip Walk
      slerp convert Fox.glb -o fox.csv --euler ZYX --degrees --track 'Walk/*'
      find . -name '*.bvh' | slerp convert - -o json/ --out-format json
    """
    common.run_command("convert", params, summary, lines, label="converting")


def summary(file: str, r: Result) -> dict[str, Any]:
    """The one-file ``--json`` summary."""
    return {"input": file, "output": [str(p) for p in r.files], **r.details}


def lines(file: str, r: Result) -> list[str]:
    """The one-file text."""
    d = r.details
    return [
        f"{d['tracks']} track(s): {d['from']} -> {d['to']}",
        *[
            f"clip {common.printable(c['name'])}: "
            + ", ".join(f"{c[p]} {p}" for p in ("rotation", "translation", "scale"))
            + " channel(s) written"
            for c in d["clips"]
        ],
        f"wrote {common.files_text(r.files)}",
        *([f"BVH unit: {d['bvh_unit']}"] if "bvh_unit" in d else []),
    ]
