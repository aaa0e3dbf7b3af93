"""``slerp positions``: world joint positions per frame (:func:`slerp.keyframes.positions_to`,
through the ``"positions"`` operation of :mod:`slerp.batch`)."""

from __future__ import annotations

from typing import Any

import click

from slerp.batch import Result
from slerp.cli import common
from slerp.io import extension_of
from slerp.options import POSITIONS_FORMATS


@click.command(context_settings=common.CONTEXT)
@common.file_command("positions", in_place=False)
@common.guard
def positions(**params: Any) -> None:
    """Write the world position of every joint (keypoints) at every frame, in metres.

    Each clip is sampled (at --fps, or at its own key times) and composed through the
    skeleton (forward kinematics). OUT.csv: a column time and <joint>.position.x[m] .y[m]
    .z[m] per joint; OUT.json: {"layout": "slerp-positions", "unit": "m", "names",
    "parents", "times", "positions"}; OUT.npz: the arrays names, parents, times, positions
    (frames, joints, 3), unit, clip (np.load, no pickle). A BVH's lengths are converted with
    --bvh-unit. Several clips (glTF animations) give one file per clip, OUT_<clip>.

    Several files, folders (recursive, --glob) or - (paths on stdin) make OUT a folder: each
    output at its input's path below the inputs' common folder, with the extension of
    --out-format (default .csv).

    \b
    Examples:
      slerp positions 01_01.bvh -o 01_01.npz --bvh-unit 0.05644
      slerp positions Fox.glb -o walk.csv --clip Walk --joints 'b_Head_05,b_*Foot*'
      slerp positions 01_01.bvh -o 01_01.json --fps 30
      slerp positions mocap/ -o keypoints/ --out-format npz --jobs 4
    """
    if common.single(params["files"]) is not None and params["out"] is None:
        exts = [extension_of(f) for f in POSITIONS_FORMATS]
        raise common.Fail(f"positions needs -o OUT ({', '.join(exts[:-1])} or {exts[-1]})")
    common.run_command("positions", params, summary, lines, label="positions of")


def summary(file: str, r: Result) -> dict[str, Any]:
    """The one-file ``--json`` summary."""
    d = dict(r.details)
    return {"input": file, "from": d.pop("from"), "output": [str(p) for p in r.files], **d}


def lines(file: str, r: Result) -> list[str]:
    """The one-file text."""
    res = r.value
    unit = f"unit: {res.unit} (metres)"
    if res.source_unit is not None:
        unit += f", from BVH unit {res.source_unit}"
    return [
        *(f"clip {common.printable(n)!s}: {f} frame(s), {j} joint(s)" for n, f, j in res.clips),
        unit,
        f"wrote {common.files_text(r.files)}",
    ]
