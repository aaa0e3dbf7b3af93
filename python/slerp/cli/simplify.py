"""``slerp simplify``: fewer keys within a tolerance (:func:`slerp.keyframes.simplify_to`)."""

from __future__ import annotations

import math

import click

import slerp.io
from slerp import keyframes
from slerp.cli import common
from slerp.errors import InvalidArgumentError
from slerp.options import SIMPLIFY_METHODS
from slerp.tolerance import parse_tolerance


@click.command(context_settings=common.CONTEXT)
@common.files_arg
@common.output_opt
@click.option(
    "--tolerance",
    required=True,
    metavar="ANGLE",
    help="Largest error allowed at any original frame: 0.1deg, 0.002rad, or a number of degrees.",
)
@click.option(
    "--method",
    type=click.Choice(SIMPLIFY_METHODS),
    default=SIMPLIFY_METHODS[0],
    show_default=True,
    help="Interpolation the kept keys will be played with (glTF: slerp or step).",
)
@common.track_opt
@common.format_opt
@common.out_format_opt
@common.in_place_opt
@common.quiet_opt
@common.json_opt
@common.batch_options()
@common.guard
def simplify(
    files: tuple[str, ...],
    out: str | None,
    tolerance: str,
    method: str,
    names: tuple[str, ...],
    in_format: str | None,
    out_format: str | None,
    in_place: bool,
    quiet: bool,
    as_json: bool,
    globs: tuple[str, ...],
    jobs: int | None,
    scheduler: str | None,
    send: str,
    resume: bool,
) -> None:
    """Remove keyframes while staying within an angular tolerance.

    Keeps as few keys as the search finds such that re-interpolating them with METHOD stays
    within the tolerance of the track at every original frame (a true bound, checked at all
    of them — not only against each key's neighbours; a curve between keys that METHOD does
    not follow, such as a glTF cubic spline, is checked between its keys too); first and last
    keys are kept. The largest error reported is measured on the written file itself, read
    back. BVH stores a frame every frame time, so write the result as glTF, CSV or JSON.

    Several files, folders (recursive, --glob) or - (paths on stdin) make OUT a folder: each
    output at its input's path below the inputs' common folder, done in --jobs processes (or
    on --scheduler's Dask workers), with a summary table; a bad file is reported and the
    others go on (exit 1 if any was bad, 2 on an internal error).

    \b
    Examples:
      slerp simplify Fox.glb -o fox_small.glb --tolerance 0.1deg
      slerp simplify 01_01.bvh -o 01_01.json --tolerance 0.5deg --method squad
      slerp simplify clips/ -o small/ --tolerance 0.1deg --out-format json
    """
    file = common.single(files)
    try:
        tol = parse_tolerance(tolerance, kind="angle", name="--tolerance")
    except InvalidArgumentError as e:
        raise common.Fail(str(e)) from None
    if file is None:
        common.run_many(
            "simplify",
            files,
            out,
            quiet=quiet,
            as_json=as_json,
            jobs=jobs,
            globs=globs,
            resume=resume,
            scheduler=scheduler,
            send=send,
            in_place=in_place,
            in_format=in_format,
            tolerance=tol,
            method=method,
            names=list(names),
            format=out_format,
        )
        return
    if common.skipped(resume, file, out, as_json, quiet):
        return
    doc = slerp.io.read(file, format=in_format)
    dst = common.output_path(file, out, in_place, doc)
    prog = common.Progress(len(keyframes.select(doc, list(names))), "simplifying", quiet)
    try:
        res = keyframes.simplify_to(
            dst,
            doc,
            tol,
            format=out_format,
            method=method,
            names=list(names),
            in_place=in_place,
            progress=prog,
        )
    finally:
        prog.close()
    rows = res.tracks
    total_a = sum(r.keys_before for r in rows)
    total_b = sum(r.keys_after for r in rows)
    worst = res.max_error
    summary = {
        "input": file,
        "output": [str(p) for p in res.files],
        "tolerance_rad": tol.radians,
        "tolerance_deg": tol.degrees,
        "method": method,
        "keys_before": total_a,
        "keys_after": total_b,
        "max_error_rad": worst,
        "max_error_deg": math.degrees(worst),
        "tracks": [
            {
                "name": r.name,
                "keys_before": r.keys_before,
                "keys_after": r.keys_after,
                "max_error_rad": r.max_error,
                "max_error_deg": math.degrees(r.max_error),
            }
            for r in rows
        ],
    }
    lines = [
        f"{common.printable(r.name)}: {r.keys_before} -> {r.keys_after} keys, max error "
        f"{common.deg(r.max_error)}"
        for r in rows
    ]
    lines.append(
        f"total: {total_a} -> {total_b} keys; largest error {common.deg(worst)} (tolerance "
        f"{common.deg(tol.radians)}), measured on the file written"
    )
    lines.append(f"wrote {common.files_text(res.files)}")
    common.emit(as_json, quiet, summary, lines)
