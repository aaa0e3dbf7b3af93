"""``slerp simplify``: fewer keys within a tolerance — an angle per track
(:func:`slerp.keyframes.simplify_to`, the ``"simplify"`` operation of :mod:`slerp.batch`) or a
length in object space for whole clips (:func:`slerp.keyframes.simplify_clips_to`, the
``"simplify_world"`` operation)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from slerp.batch import OPERATIONS, Result
from slerp.cli import common
from slerp.errors import InvalidArgumentError
from slerp.tolerance import parse_tolerance

#: Each mode's operation, and what the other mode's options are refused with.
MODES = {"angle": "simplify", "length": "simplify_world"}
#: Why an angle-mode option does not apply to a length tolerance.
_ANGLE_ONLY = {
    "method": "plays rotations by slerp (glTF LINEAR)",
    "names": "bounds whole clips",
}


@click.command(context_settings=common.CONTEXT)
@common.file_command("simplify_world", "simplify")
@common.guard
def simplify(**params: Any) -> None:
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
    every = [o for m in MODES.values() for o in _spec(m).options]
    common.detached_units(params["files"], every, params)
    try:
        tol = parse_tolerance(params["tolerance"], name="--tolerance")
    except InvalidArgumentError as e:
        raise common.Fail(str(e)) from None
    mode = MODES[tol.kind]
    _other_mode(mode, params)
    if mode == "simplify":
        common.run_command(mode, params, summary, lines, label="simplifying")
    else:
        common.run_command(mode, params, world_summary, world_lines, label="simplifying")


def _spec(operation: str) -> Any:
    return OPERATIONS[operation].spec


def _other_mode(mode: str, params: dict[str, Any]) -> None:
    """Refuse an option of the other mode, given (not at its default)."""
    mine = set(_spec(mode).names)
    other = next(m for m in MODES.values() if m != mode)
    given = [
        (o.name, flag)
        for o in _spec(other).options
        if o.name not in mine and (flag := common.given(o, params[o.key]))
    ]
    if not given:
        return
    if mode == "simplify":
        raise common.Fail(
            f"{', '.join(f for _, f in given)} applies to a length tolerance (object-space "
            f"mode, e.g. --tolerance 1cm); an angle tolerance bounds each rotation track"
        )
    name, flag = given[0]
    raise common.Fail(
        f"{flag} applies to an angle tolerance; a length tolerance "
        f"{_ANGLE_ONLY.get(name, 'bounds whole clips')}"
    )


def summary(file: str, r: Result) -> dict[str, Any]:
    """The one-file ``--json`` summary of angle mode."""
    return {"input": file, "output": [str(p) for p in r.files], **r.details}


def lines(file: str, r: Result) -> list[str]:
    """The one-file text of angle mode."""
    d = r.details
    out = [
        f"{common.printable(t['name'])}: {t['keys_before']} -> {t['keys_after']} keys, max "
        f"error {common.deg(t['max_error_rad'])}"
        for t in d["tracks"]
    ]
    out.append(
        f"total: {d['keys_before']} -> {d['keys_after']} keys; largest error "
        f"{common.deg(d['max_error_rad'])} (tolerance {common.deg(d['tolerance_rad'])}), "
        f"measured on the file written"
    )
    out.append(f"wrote {common.files_text(r.files)}")
    return out


def _written(r: Result) -> list[Path]:
    """The simplified file(s), without the report."""
    report = r.details.get("report")
    return [p for p in r.files if report is None or str(p) != str(report)]


def world_summary(file: str, r: Result) -> dict[str, Any]:
    """The one-file ``--json`` summary of length mode."""
    return {"input": file, "output": [str(p) for p in _written(r)], **r.details}


def world_lines(file: str, r: Result) -> list[str]:
    """The one-file text of length mode."""
    d = r.details
    out = []
    for c in d["clips"]:
        out.append(
            f"{common.printable(c['clip'])}: {c['keys_before']} -> {c['keys_after']} keys "
            f"(rotation {c['rotation_keys_before']} -> {c['rotation_keys_after']})"
            + (f", {c['cubic_channels']} channels CUBICSPLINE" if d["cubic"] else "")
            + f"; largest error {common.cm(c['max_error_m'])} at "
            f"{common.printable(c['joint'])}, frame {c['frame']} (t = {c['time']:.6g} s)"
        )
        if c.get("storage_text"):
            out.append(f"  storage: {c['storage_text']}")
        if c.get("channel_storage"):
            counts: dict[str, int] = {}
            for q in c["channel_storage"].values():
                counts[q] = counts.get(q, 0) + 1
            parts = ", ".join(f"{q} ×{n}" for q, n in sorted(counts.items()))
            out.append(f"  sparse keys stored as: {parts}")
    unit = f"; BVH unit {d['bvh_unit']}" if d["bvh_unit"] else ""
    out.append(
        f"total: {d['bytes_before']} -> {d['bytes_after']} bytes; largest error "
        f"{common.cm(d['max_error_m'])} (tolerance {common.cm(d['tolerance_m'])}, shell "
        f"{common.cm(d['shell_m'])}{', ' + d['quantize'] if d['quantize'] else ''}{unit}), "
        f"measured on the file written"
    )
    out.append(f"wrote {common.files_text(_written(r))}")
    if "report" in d:
        out.append(f"report {common.printable(d['report'])}")
    return out
