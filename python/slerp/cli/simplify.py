"""``slerp simplify``: fewer keys within a tolerance — an angle per track
(:func:`slerp.keyframes.simplify_to`) or a length in object space for whole clips
(:func:`slerp.keyframes.simplify_clips_to`)."""

from __future__ import annotations

import math
from typing import Any

import click

import slerp.io
from slerp import keyframes
from slerp.batch.operations import clip_summary
from slerp.cli import common
from slerp.errors import InvalidArgumentError
from slerp.options import QUANTIZE, SIMPLIFY_METHODS
from slerp.tolerance import Tolerance, parse_tolerance


@click.command(context_settings=common.CONTEXT)
@common.files_arg
@common.output_opt
@click.option(
    "--tolerance",
    required=True,
    metavar="ANGLE|LENGTH",
    help="Largest error allowed at any original frame. An angle (0.1deg, 0.002rad, or a number "
    "of degrees) bounds each rotation track; a length (1cm, 2mm, 0.01m) bounds the "
    "object-space position of every joint and its shell vertices (whole clips).",
)
@click.option(
    "--shell",
    default="3cm",
    show_default=True,
    metavar="LENGTH",
    help="Length mode: the shell distance of the virtual vertices along each joint's axes.",
)
@click.option(
    "--joint",
    "joints",
    multiple=True,
    metavar="NAME=LENGTH",
    help="Length mode: this joint's own tolerance (repeatable).",
)
@click.option(
    "--bvh-unit",
    "bvh_unit",
    default="cm",
    show_default=True,
    metavar="cm|m|in|SCALE",
    help="Length mode: the length unit of a BVH input (CMU clips: 0.05644).",
)
@click.option(
    "--quantize",
    type=click.Choice(QUANTIZE),
    default=None,
    help="Length mode, glTF output: rotations as normalised integers, inside the bound.",
)
@click.option(
    "--refit/--no-refit",
    default=True,
    show_default=True,
    help="Length mode: refit key values by least squares (fewer keys).",
)
@click.option(
    "--cubic",
    is_flag=True,
    default=False,
    help="Length mode, glTF output: write a channel as CUBICSPLINE where that keeps fewer "
    "keys within the bound (a cubic key stores 3 values: fewer keys, not always fewer bytes).",
)
@click.option(
    "--report",
    "report",
    default=None,
    metavar="HTML",
    help="Length mode: write an HTML page of the error over time per joint, keys marked.",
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
    shell: str,
    joints: tuple[str, ...],
    bvh_unit: str,
    quantize: str | None,
    refit: bool,
    cubic: bool,
    report: str | None,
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

    A length tolerance (1cm) simplifies whole clips instead, under one object-space bound (the
    Animation Compression Library's metric): at every original frame, the position of every
    joint and of its three shell vertices (--shell along its local axes) stays within the
    tolerance of the original, measured by forward kinematics of the whole skeleton; rotation,
    translation and scale channels are all reduced, keys refitted, and the bound measured on
    the file written (--quantize int16 included). BVH lengths are taken in --bvh-unit.

    \b
    Examples:
      slerp simplify 01_01.bvh -o 01_01.glb --tolerance 1cm --bvh-unit 0.05644 --quantize int16
      slerp simplify Fox.glb -o fox_small.glb --tolerance 2mm --joint b_Head_05=1mm
      slerp simplify Fox.glb -o fox_small.glb --tolerance 0.1deg
      slerp simplify 01_01.bvh -o 01_01.json --tolerance 0.5deg --method squad
      slerp simplify clips/ -o small/ --tolerance 0.1deg --out-format json
    """
    file = common.single(files)
    try:
        tol = parse_tolerance(tolerance, name="--tolerance")
        if tol.kind == "length":
            world = _world_options(shell, joints, method, names)
        else:
            _angle_only(shell, joints, quantize, refit, report, cubic)
    except InvalidArgumentError as e:
        raise common.Fail(str(e)) from None
    # what run_many takes for many inputs, whichever mode
    many: dict[str, Any] = {
        "quiet": quiet,
        "as_json": as_json,
        "jobs": jobs,
        "globs": globs,
        "resume": resume,
        "scheduler": scheduler,
        "send": send,
        "in_place": in_place,
        "in_format": in_format,
    }
    if tol.kind == "length":
        opts = {
            "tolerance": tol,
            "bvh_unit": bvh_unit,
            "quantize": quantize,
            "refit": refit,
            "cubic": cubic,
            **world,
        }
        if file is None:
            if report is not None:
                raise common.Fail("--report is for one input file")
            common.run_many("simplify_world", files, out, **many, format=out_format, **opts)
            return
        _one_world(file, out, in_format, out_format, in_place, quiet, as_json, resume, report, opts)
        return
    if file is None:
        common.run_many(
            "simplify",
            files,
            out,
            **many,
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


def _world_options(
    shell: str, joints: tuple[str, ...], method: str, names: tuple[str, ...]
) -> dict[str, Any]:
    if method != SIMPLIFY_METHODS[0]:
        raise InvalidArgumentError(
            "--method applies to an angle tolerance; a length tolerance plays rotations by "
            "slerp (glTF LINEAR)"
        )
    if names:
        raise InvalidArgumentError(
            "--track applies to an angle tolerance; a length tolerance bounds whole clips"
        )
    per: dict[str, Tolerance] = {}
    for item in joints:
        name, sep, value = item.rpartition("=")
        if not sep or not name:
            raise InvalidArgumentError(f"--joint {item!r}: give NAME=LENGTH, e.g. Head=5mm")
        per[name] = parse_tolerance(value, kind="length", name=f"--joint {name}")
    return {
        "shell": parse_tolerance(shell, kind="length", name="--shell"),
        "joint_tolerances": per or None,
    }


def _angle_only(
    shell: str,
    joints: tuple[str, ...],
    quantize: str | None,
    refit: bool,
    report: str | None,
    cubic: bool = False,
) -> None:
    given = [
        name
        for name, on in (
            ("--shell", shell != "3cm"),
            ("--joint", bool(joints)),
            ("--quantize", quantize is not None),
            ("--no-refit", not refit),
            ("--report", report is not None),
            ("--cubic", cubic),
        )
        if on
    ]
    if given:
        raise InvalidArgumentError(
            f"{', '.join(given)} applies to a length tolerance (object-space mode, e.g. "
            f"--tolerance 1cm); an angle tolerance bounds each rotation track"
        )


def _one_world(
    file: str,
    out: str | None,
    in_format: str | None,
    out_format: str | None,
    in_place: bool,
    quiet: bool,
    as_json: bool,
    resume: bool,
    report: str | None,
    opts: dict[str, Any],
) -> None:
    if common.skipped(resume, file, out, as_json, quiet):
        return
    doc = slerp.io.read(file, format=in_format)
    dst = common.output_path(file, out, in_place, doc)
    prog = common.Progress(len(doc.clips), "simplifying clips", quiet)
    try:
        res = keyframes.simplify_clips_to(
            dst, doc, format=out_format, in_place=in_place, progress=prog, **opts
        )
    finally:
        prog.close()
    tol: Tolerance = opts["tolerance"]
    if report is not None:
        from slerp.report import simplify_report

        simplify_report(report, res.clips)
    summary = {
        "input": file,
        "output": [str(p) for p in res.files],
        "mode": "object-space",
        "tolerance_m": tol.metres,
        "shell_m": opts["shell"].metres,
        "quantize": opts["quantize"],
        "cubic": opts["cubic"],
        "bvh_unit": slerp.io.describe_bvh_unit(opts["bvh_unit"]) if doc.format == "bvh" else None,
        "bytes_before": res.bytes_before,
        "bytes_after": res.bytes_after,
        "max_error_m": res.max_error,
        "clips": [clip_summary(c) for c in res.clips],
        **({"report": report} if report is not None else {}),
    }
    lines = []
    for c in res.clips:
        rb, ra = c.keys("rotation")
        lines.append(
            f"{common.printable(c.clip)}: {c.keys_before} -> {c.keys_after} keys (rotation "
            f"{rb} -> {ra})"
            + (f", {c.cubic_channels} channels CUBICSPLINE" if opts["cubic"] else "")
            + f"; largest error {_cm(c.max_error)} at "
            f"{common.printable(c.joint)}, frame {c.frame} (t = {c.time:.6g} s)"
        )
    unit = f"; BVH unit {summary['bvh_unit']}" if summary["bvh_unit"] else ""
    lines.append(
        f"total: {res.bytes_before} -> {res.bytes_after} bytes; largest error "
        f"{_cm(res.max_error)} (tolerance {_cm(tol.metres)}, shell {_cm(opts['shell'].metres)}"
        f"{', ' + opts['quantize'] if opts['quantize'] else ''}{unit}), measured on the file "
        f"written"
    )
    lines.append(f"wrote {common.files_text(res.files)}")
    if report is not None:
        lines.append(f"report {common.printable(report)}")
    common.emit(as_json, quiet, summary, lines)


def _cm(metres: float) -> str:
    return f"{metres * 100:.4g} cm"
