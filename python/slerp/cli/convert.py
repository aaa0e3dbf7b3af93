"""``slerp convert``: between formats and Euler orders (:func:`slerp.io.write`)."""

from __future__ import annotations

import click

import slerp.io
from slerp import keyframes
from slerp.cli import common


@click.command(context_settings=common.CONTEXT)
@common.file_arg
@common.output_opt
@click.option(
    "--euler",
    metavar="SEQ",
    help="BVH: every joint's channel order (e.g. ZXY); CSV/JSON: write Euler angles in SEQ "
    "(ZYX intrinsic, zyx extrinsic) instead of quaternions.",
)
@click.option(
    "--degrees/--radians", default=True, show_default=True, help="Unit of CSV/JSON Euler angles."
)
@click.option(
    "--bvh-unit",
    "bvh_unit",
    default="cm",
    show_default=True,
    metavar="cm|m|in|SCALE",
    help="The length unit of a BVH (glTF is metres): cm, m, in, or SCALE metres per BVH unit "
    "(CMU clips: 0.05644).",
)
@click.option(
    "--clip",
    "clip",
    metavar="NAME",
    help="glTF -> BVH: write only this clip (animation); otherwise one BVH per clip.",
)
@common.track_opt
@common.format_opt
@common.out_format_opt
@common.in_place_opt
@common.quiet_opt
@common.json_opt
@common.guard
def convert(
    file: str,
    out: str | None,
    euler: str | None,
    degrees: bool,
    bvh_unit: str,
    clip: str | None,
    names: tuple[str, ...],
    in_format: str | None,
    out_format: str | None,
    in_place: bool,
    quiet: bool,
    as_json: bool,
) -> None:
    """Convert between formats and Euler orders.

    The same format in and out (and no --euler) is a lossless round trip: an unchanged file
    comes out byte for byte. Between formats the rotation tracks are carried over (a BVH
    from another format needs tracks sharing one evenly spaced frame grid: resample first);
    BVH <-> glTF carries the skeleton: the hierarchy, offsets (scaled by --bvh-unit), root
    motion and each joint's channel order; a glTF with several animations becomes one BVH
    per clip unless --clip picks one.

    \b
    Examples:
      slerp convert 01_01.bvh -o 01_01.json
      slerp convert 01_01.bvh -o 01_01_xyz.bvh --euler XYZ
      slerp convert walk.csv -o walk.glb
      slerp convert 01_01.bvh -o 01_01.glb --bvh-unit 0.05644
      slerp convert Fox.glb -o walk.bvh --clip Walk
      slerp convert Fox.glb -o fox.csv --euler ZYX --degrees --track 'Walk/*'
    """
    doc = slerp.io.read(file, format=in_format)
    dst = common.output_path(file, out, in_place, doc)
    ofmt = slerp.io.format_of(dst, out_format)
    chosen = keyframes.select(doc, list(names))
    own = slerp.io.same_family(doc.format, ofmt)
    # in its own format a document keeps every track (the others as they were); --track
    # picks what another format gets
    subset = None if len(chosen) == len(doc.tracks) and own else chosen
    if subset is not None and own and ofmt not in slerp.io.TEXT_FORMATS:
        raise common.Fail(
            "--track with the same format in and out would drop nothing from a "
            f"{ofmt.upper()} (its other channels are kept); convert to CSV or JSON"
        )
    if subset is not None and {id(t) for t in subset} == {id(t) for t in doc.tracks}:
        subset = None  # the whole document: a glTF skeleton goes to BVH by clips
    written = slerp.io.write(
        dst,
        doc,
        format=ofmt,
        tracks=subset,
        euler=euler,
        degrees=degrees,
        bvh_unit=bvh_unit,
        clip=clip,
    )
    summary = {
        "input": file,
        "output": [str(p) for p in written],
        "from": doc.format,
        "to": ofmt,
        "tracks": len(chosen),
        "euler": euler,
    }
    if "bvh" in (doc.format, ofmt) and doc.format != ofmt:
        summary["bvh_unit"] = slerp.io.describe_bvh_unit(bvh_unit)
    common.emit(
        as_json,
        quiet,
        summary,
        [
            f"{len(chosen)} track(s): {doc.format} -> {ofmt}",
            f"wrote {common.files_text(written)}",
            *([f"BVH unit: {summary['bvh_unit']}"] if "bvh_unit" in summary else []),
        ],
    )
