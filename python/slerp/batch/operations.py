"""The built-in per-file operations — the library calls behind ``slerp inspect``, ``resample``,
``simplify`` (both modes), ``convert``, ``positions`` and ``report`` — and their options,
each declared once (:class:`~slerp.batch.spec.Option`).

The command line builds its options from these declarations and runs every file, one or many,
through :func:`slerp.batch.run` (:mod:`slerp.cli.common`); each ``apply`` makes the library
call with the checked options (:meth:`~slerp.batch.spec.Spec.call`), so a file done in a folder
run is byte for byte the file the one-file command writes, and the one-file summary comes
from the same :class:`~slerp.batch.Outcome`. Another operation plugs in by making an
:class:`~slerp.batch.Operation` of a module-level function (and, for the command line,
:func:`register`-ing it).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from slerp.batch.model import Operation, Outcome
from slerp.batch.spec import (
    Option,
    Spec,
    angle,
    boolean,
    choice,
    filter_bits,
    joint_tolerances,
    length,
    name_list,
    optional,
    positive,
    relabel,
    split_names,
    text,
    tolerance,
)
from slerp.errors import InvalidArgumentError
from slerp.io import (
    FORMATS,
    Document,
    describe_bvh_unit,
    extension_of,
    formats,
    metres_per_bvh_unit,
    same_family,
)
from slerp.limits import DEFAULT_MAX_SAMPLES
from slerp.options import (
    ANGLE_UNITS,
    COMPRESSIONS,
    LENGTH_UNITS,
    METHODS,
    POSITIONS_FORMATS,
    QUANTIZE,
    SAMPLE_BY,
    SIMPLIFY_METHODS,
)
from slerp.tolerance import Tolerance

__all__ = ["OPERATIONS", "get", "register"]


class _Keyframes:
    """:mod:`slerp.keyframes`, imported on first use (a command that needs none of it, such
    as ``slerp retarget``, does not pay for importing it)."""

    def __getattr__(self, name: str) -> Any:
        import slerp.keyframes

        return getattr(slerp.keyframes, name)


if TYPE_CHECKING:
    from slerp import keyframes
else:
    keyframes = _Keyframes()

#: ``progress(done, total)``, called as an operation's work on one file goes on.
Progress = Callable[[int, int], None]


# --- the options, once ---------------------------------------------------------------------


def _report_path(value: Any, label: str) -> str:
    """A report's path; the report needs the ``report`` extra, asked before any work."""
    from slerp.extras import require

    if not isinstance(value, (str, os.PathLike)):
        raise InvalidArgumentError(f"{label} must be a path, got {value!r}")
    require("report", feature=label)
    return os.fspath(value)


OUT_FORMAT = Option(
    "format",
    "--out-format",
    "Output format (default: from the extension of OUT).",
    kind="choice",
    choices=FORMATS,
    param="out_format",
    check=optional(choice(FORMATS)),
)
TRACKS = Option(
    "names",
    "--track",
    "Only this track (a name or a glob such as 'Survey/*'); repeatable.",
    multiple=True,
    metavar="NAME",
    check=name_list,
)
BVH_UNIT = Option(
    "bvh_unit",
    "--bvh-unit",
    "The length unit of a BVH (glTF and the outputs are metres): cm, m, in, or SCALE metres "
    "per BVH unit (CMU clips: 0.05644).",
    default="cm",
    show_default=True,
    metavar="cm|m|in|SCALE",
    check=relabel(metres_per_bvh_unit, "bvh_unit"),
)
COMPRESS = Option(
    "compress",
    "--compress",
    "glTF output: store the animation data compressed (meshopt: EXT_meshopt_compression, "
    "rotations through its quaternion filter; engines need the extension).",
    kind="choice",
    choices=COMPRESSIONS,
    check=optional(choice(COMPRESSIONS)),
)
COMPRESS_BITS = Option(
    "compress_bits",
    "--compress-bits",
    "With --compress meshopt: bits per rotation component of the quaternion filter (4..16).",
    default=16,
    show_default=True,
    kind="number",
    metavar="BITS",
    check=filter_bits,
)
SIMPLIFY_BITS = Option(
    "compress_bits",
    "--compress-bits",
    "With --compress meshopt: bits per rotation component of the quaternion filter (4..16); "
    "default: per channel (10..16; with --quantize int16, int8 or int16), the fewest whose "
    "rounding alone spends at most a third of the tolerance.",
    kind="number",
    metavar="BITS",
    check=optional(filter_bits),
)
TOLERANCE = Option(
    "tolerance",
    "--tolerance",
    "Largest error allowed at any original frame. An angle (0.1deg, 0.002rad, or a number of "
    "degrees) bounds each rotation track; a length (1cm, 2mm, 0.01m) bounds the object-space "
    "position of every joint and its shell vertices (whole clips).",
    required=True,
    metavar="ANGLE|LENGTH",
    units=(*ANGLE_UNITS, *LENGTH_UNITS),
    check=tolerance,
)

RESAMPLE = Spec(
    (
        Option(
            "fps",
            "--fps",
            f"Samples per second (at most {DEFAULT_MAX_SAMPLES:,} samples in all).",
            kind="number",
            required=True,
            check=positive,
        ),
        Option(
            "method",
            "--method",
            "Interpolation to sample with (default: each track's declared method).",
            kind="choice",
            choices=METHODS,
            check=optional(choice(METHODS)),
        ),
        Option(
            "by",
            "--by",
            "Samples uniform in time, or uniform in swept angle (same count).",
            default=SAMPLE_BY[0],
            kind="choice",
            choices=SAMPLE_BY,
            show_default=True,
            check=choice(SAMPLE_BY),
        ),
        Option(
            "keep_keys",
            "--keep-keys/--grid-only",
            "Also sample at the original key times, so the result passes through every key "
            "(default for keyframed input: glTF, CSV, JSON), or only on the frame grid (default "
            "for BVH input, whose frames are samples, not keys; BVH output is always grid only).",
            kind="switch",
            check=optional(boolean),
        ),
        Option(
            "clip",
            "--clip",
            "Only this clip (a glTF animation; a BVH's one clip is named after its file); the "
            "others are kept as they are.",
            metavar="NAME",
            check=optional(text),
        ),
        TRACKS,
        BVH_UNIT,
        OUT_FORMAT,
    )
)

SIMPLIFY = Spec(
    (
        dataclasses.replace(TOLERANCE, check=angle),
        Option(
            "method",
            "--method",
            "Interpolation the kept keys will be played with (glTF: slerp or step).",
            default=SIMPLIFY_METHODS[0],
            kind="choice",
            choices=SIMPLIFY_METHODS,
            show_default=True,
            check=choice(SIMPLIFY_METHODS),
        ),
        TRACKS,
        BVH_UNIT,
        OUT_FORMAT,
    )
)

SIMPLIFY_WORLD = Spec(
    (
        dataclasses.replace(TOLERANCE, check=length),
        Option(
            "shell",
            "--shell",
            "Length mode: the shell distance of the virtual vertices along each joint's axes.",
            default="3cm",
            show_default=True,
            metavar="LENGTH",
            units=LENGTH_UNITS,
            check=length,
        ),
        Option(
            "joint_tolerances",
            "--joint",
            "Length mode: this joint's own tolerance (repeatable).",
            multiple=True,
            metavar="NAME=LENGTH",
            param="joints",
            units=LENGTH_UNITS,
            check=joint_tolerances,
        ),
        BVH_UNIT,
        Option(
            "quantize",
            "--quantize",
            "Length mode, glTF output: rotations as normalised integers, inside the bound.",
            kind="choice",
            choices=QUANTIZE,
            check=optional(choice(QUANTIZE)),
        ),
        COMPRESS,
        SIMPLIFY_BITS,
        Option(
            "bvh_extras",
            "--bvh-extras/--no-bvh-extras",
            "Length mode, BVH to glTF: keep each node's extras.bvh (channel order, End "
            "Sites), which a later glTF to BVH conversion reads.",
            default=False,
            kind="switch",
            show_default=True,
            check=boolean,
        ),
        Option(
            "fold",
            "--fold/--no-fold",
            "Length mode, BVH to glTF: a channel that holds one value throughout goes into "
            "its node's rotation / translation instead (no channel, no keys); --no-fold "
            "keeps the nodes the BVH's offsets alone.",
            default=True,
            kind="switch",
            show_default=True,
            check=boolean,
        ),
        Option(
            "refit",
            "--refit/--no-refit",
            "Length mode: refit key values by least squares (fewer keys).",
            default=True,
            kind="switch",
            show_default=True,
            check=boolean,
        ),
        Option(
            "cubic",
            "--cubic",
            "Length mode, glTF output: write a channel as CUBICSPLINE where that keeps fewer "
            "keys within the bound (a cubic key stores 3 values: fewer keys, not always fewer "
            "bytes).",
            default=False,
            kind="flag",
            check=boolean,
        ),
        Option(
            "report",
            "--report",
            "Length mode: write an HTML page of the error over time per joint, keys marked.",
            metavar="HTML",
            check=optional(_report_path),
            passed=False,
            writes=True,
        ),
        OUT_FORMAT,
    )
)

CONVERT = Spec(
    (
        Option(
            "euler",
            "--euler",
            "BVH: every joint's channel order (e.g. ZXY); CSV/JSON: write Euler angles in SEQ "
            "(ZYX intrinsic, zyx extrinsic) instead of quaternions.",
            metavar="SEQ",
            check=optional(text),
        ),
        Option(
            "degrees",
            "--degrees/--radians",
            "Unit of CSV/JSON Euler angles.",
            default=True,
            kind="switch",
            show_default=True,
            check=boolean,
        ),
        BVH_UNIT,
        COMPRESS,
        COMPRESS_BITS,
        Option(
            "clip",
            "--clip",
            "Write only this clip (animation): glTF -> BVH, otherwise one BVH per clip; -> "
            "CSV/JSON, that clip's tracks.",
            metavar="NAME",
            check=optional(text),
        ),
        Option(
            "fps",
            "--fps",
            "BVH output: the frame rate of a clip whose keys lie on no frame grid (default: "
            "its own); the change sampling makes is reported. Clips on a grid keep it.",
            kind="number",
            check=optional(positive),
        ),
        TRACKS,
        OUT_FORMAT,
    )
)

POSITIONS = Spec(
    (
        Option(
            "fps",
            "--fps",
            "Frames per second (default: the clip's own key times; a BVH's frames).",
            kind="number",
            check=optional(positive),
        ),
        Option(
            "joints",
            "--joints",
            "Only these joints: names or globs, comma-separated or repeated (default: all).",
            multiple=True,
            metavar="NAMES",
            check=split_names,
        ),
        Option(
            "clip",
            "--clip",
            "Only this clip (glTF animation); otherwise one output per clip.",
            metavar="NAME",
            check=optional(text),
        ),
        BVH_UNIT,
        # the formats of a world-positions table (slerp.io.write_positions), not documents
        dataclasses.replace(
            OUT_FORMAT,
            choices=POSITIONS_FORMATS,
            check=optional(choice(POSITIONS_FORMATS)),
        ),
    )
)

INSPECT = Spec((TRACKS,))


def _span(value: Any, label: str) -> tuple[float, float] | None:
    """``"START:END"`` seconds (or a pair) → ``(start, end)``."""
    if value is None:
        return None
    if isinstance(value, str):
        parts = value.split(":")
        try:
            a, b = (float(x) for x in parts)
        except ValueError:
            raise InvalidArgumentError(
                f"{label} must be START:END in seconds (e.g. 1.5:4), got {value!r}"
            ) from None
    elif isinstance(value, (tuple, list)) and len(value) == 2:
        a, b = (positive_or_zero(x, label) for x in value)
    else:
        raise InvalidArgumentError(f"{label} must be START:END in seconds, got {value!r}")
    if not (math.isfinite(a) and math.isfinite(b)):
        raise InvalidArgumentError(f"{label} must be finite, got {value!r}")
    return (a, b)


def positive_or_zero(value: Any, label: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidArgumentError(f"{label} must be a number, got {value!r}")
    return float(value)


def _nonnegative(value: Any, label: str) -> float:
    v = positive_or_zero(value, label)
    if not (math.isfinite(v) and v >= 0):
        raise InvalidArgumentError(f"{label} must be a number >= 0, got {value!r}")
    return v


EDIT = Spec(
    (
        Option(
            "clip",
            "--clip",
            "Edit only this clip (animation); the others are kept (default: every clip).",
            metavar="NAME",
            check=optional(text),
        ),
        Option(
            "trim",
            "--trim",
            "Keep START:END seconds (moved to start at 0; on a BVH, to the nearest frames).",
            metavar="START:END",
            check=_span,
        ),
        Option(
            "speed",
            "--speed",
            "Play FACTOR times as fast (2: half the duration).",
            kind="number",
            metavar="FACTOR",
            check=optional(positive),
        ),
        Option(
            "reverse", "--reverse", "Play backwards.", default=False, kind="flag", check=boolean
        ),
        Option(
            "mirror",
            "--mirror",
            "Mirror across the character's left-right plane, left and right joints swapped "
            "(an asymmetric rig's mirrored rest offsets are written with it where the file "
            "holds only the skeleton and its clips, as a BVH).",
            default=False,
            kind="flag",
            check=boolean,
        ),
        Option(
            "root_in_place",
            "--root-in-place",
            "Take the root's ground travel and heading out (an in-place clip).",
            default=False,
            kind="flag",
            check=boolean,
        ),
        Option(
            "canonical",
            "--canonical",
            "Face +z, the root over the origin at the first frame, the lowest joint on the floor.",
            default=False,
            kind="flag",
            check=boolean,
        ),
        Option(
            "loop",
            "--loop",
            "Close the loop: blend the last SECONDS into the first pose.",
            kind="number",
            metavar="SECONDS",
            check=optional(positive),
        ),
        Option(
            "append",
            "--append",
            "Play this file's clip (of the same name, else its first) after each clip.",
            metavar="FILE",
            check=optional(text),
        ),
        Option(
            "crossfade",
            "--crossfade",
            "With --append: blend over SECONDS (default 0: the next clip one frame after).",
            kind="number",
            default=0.0,
            metavar="SECONDS",
            check=_nonnegative,
        ),
        Option(
            "into",
            "--into",
            "Add the edited clip as a new animation of this file of the same skeleton (a "
            "character's glTF: everything else in it kept byte for byte), written to OUT.",
            metavar="FILE",
            check=optional(text),
        ),
        Option(
            "name",
            "--name",
            "With --into: the new animation's name (default: the clip's own).",
            metavar="NAME",
            check=optional(text),
        ),
        OUT_FORMAT,
    )
)


RETARGET = Spec(
    (
        Option(
            "onto",
            "--onto",
            "The character (a glTF with a skeleton) whose file gets the retargeted clip as a "
            "new animation; everything else in it kept byte for byte, written to OUT.",
            metavar="CHARACTER",
            required=True,
            check=text,
        ),
        Option(
            "clip",
            "--clip",
            "Retarget only this clip of MOTION (default: every clip).",
            metavar="NAME",
            check=optional(text),
        ),
        Option(
            "name",
            "--name",
            "The new animation's name (default: the clip's own).",
            metavar="NAME",
            check=optional(text),
        ),
        Option(
            "map",
            "--map",
            'A JSON map file overriding roles: {"roles": {ROLE: {"source": [joints], '
            '"target": [joints]}}} (the form the --json summary\'s mapping has).',
            metavar="MAP.json",
            check=optional(text),
        ),
        Option(
            "source_up",
            "--source-up",
            "The motion's up axis (a Z-up motion is turned Y-up).",
            default="y",
            kind="choice",
            choices=("y", "z"),
            show_default=True,
            check=choice(("y", "z")),
        ),
        Option(
            "plant_feet",
            "--plant-feet",
            "Hold the feet where they landed during the motion's foot contacts (the hips "
            "moved so both stay within reach, then a two-bone IK on each leg; trades leg "
            "directions for contacts, reported).",
            default=False,
            kind="flag",
            check=boolean,
        ),
        BVH_UNIT,
        OUT_FORMAT,
    )
)

REPORT = Spec(
    (
        Option(
            "methods",
            "--methods",
            "Methods to show, comma-separated (e.g. 'slerp,squad,bezier'); default: all.",
            check=optional(text),
        ),
        Option(
            "track",
            "--track",
            "The track of FILE to show (default: the one that turns most).",
            check=optional(text),
        ),
        Option(
            "clip",
            "--clip",
            "The clip (animation) of FILE to play as a stick figure (default: the first).",
            check=optional(text),
        ),
        Option(
            "resample_fps",
            "--resample-fps",
            "Keys per second of the stick figure's resampled versions.",
            default=10.0,
            kind="number",
            show_default=True,
            check=positive,
        ),
        BVH_UNIT,
    )
)


# --- the operations ------------------------------------------------------------------------


def _keys(tracks: Sequence[Any], attr: str) -> int:
    return int(sum(getattr(r, attr) for r in tracks))


def _ticks(progress: Progress | None, count: Callable[[], int]) -> Callable[[], None] | None:
    """A callback for a library call that ticks once per item done (of ``count()``, asked
    only when there is a ``progress`` to tell), as ``progress``."""
    if progress is None:
        return None
    done = [0]
    total = count()
    progress(0, total)

    def tick() -> None:
        done[0] += 1
        progress(done[0], total)

    return tick


def inspect_file(doc: Document, out: Path | None, *, names: Sequence[str] | None = None) -> Outcome:
    """``slerp inspect``: :func:`slerp.keyframes.summarize_document`."""
    s = keyframes.summarize_document(doc, names)
    keys = _keys(s.tracks, "keys")
    return Outcome([], keys, keys, None, s.as_dict(), s)


def resample_file(
    doc: Document, out: Path, *, in_place: bool, progress: Progress | None = None, **options: Any
) -> Outcome:
    """``slerp resample``: :func:`slerp.keyframes.resample_to`."""
    res = keyframes.resample_to(
        out,
        doc,
        in_place=in_place,
        progress=_ticks(progress, lambda: len(doc.tracks)),
        **RESAMPLE.call(options),
    )
    details = {
        "fps": options["fps"],
        "method": options["method"] or "declared",
        "by": options["by"],
        "tracks": [
            {"name": r.name, "keys_before": r.keys_before, "keys_after": r.keys_after}
            for r in res.tracks
        ],
        "channels": [
            {
                "name": r.name,
                "path": r.path,
                "keys_before": r.keys_before,
                "keys_after": r.keys_after,
            }
            for r in res.vectors
        ],
        "clips": res.clips(),
    }
    before, after = _keys(res.tracks, "keys_before"), _keys(res.tracks, "keys_after")
    return Outcome(res.files, before, after, None, details, res)


def simplify_file(
    doc: Document, out: Path, *, in_place: bool, progress: Progress | None = None, **options: Any
) -> Outcome:
    """``slerp simplify --tolerance ANGLE``: :func:`slerp.keyframes.simplify_to`."""
    tol: Tolerance = options["tolerance"]
    res = keyframes.simplify_to(
        out,
        doc,
        in_place=in_place,
        progress=_ticks(progress, lambda: len(keyframes.select(doc, options["names"]))),
        **SIMPLIFY.call(options),
    )
    rows = res.tracks
    before, after = _keys(rows, "keys_before"), _keys(rows, "keys_after")
    details = {
        "tolerance_rad": tol.radians,
        "tolerance_deg": tol.degrees,
        "method": options["method"],
        "keys_before": before,
        "keys_after": after,
        "max_error_rad": res.max_error,
        "max_error_deg": math.degrees(res.max_error),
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
    return Outcome(res.files, before, after, res.max_error, details, res)


def clip_summary(res: Any) -> dict[str, Any]:
    """One clip of :func:`slerp.keyframes.simplify_clips_to`'s result as JSON-ready data."""
    rb, ra = res.keys("rotation")
    return {
        "clip": res.clip,
        "keys_before": res.keys_before,
        "keys_after": res.keys_after,
        "rotation_keys_before": rb,
        "rotation_keys_after": ra,
        "max_error_m": res.max_error,
        "joint": res.joint,
        "frame": res.frame,
        "time": res.time,
        "rounds": res.rounds,
        "attempts": res.attempts,
        "cubic_channels": res.cubic_channels,
        "quantize": res.quantize,
        "storage": None if res.storage is None else res.storage.as_dict(),
        "storage_text": None if res.storage is None else res.storage.describe(),
        "channel_storage": dict(res.channel_storage),
    }


def _source_unit(doc: Document, bvh_unit: Any) -> str | None:
    """How ``doc``'s lengths were read (``"cm (0.01 m per BVH unit)"``), or None where they
    are metres."""
    return _unit_of_format(doc.format, bvh_unit)


def _unit_of_format(fmt: str, bvh_unit: Any) -> str | None:
    """As :func:`_source_unit`, for a file of format ``fmt``: the format table says whether
    its lengths are metres (:attr:`slerp.io.formats.Format.metres`)."""
    row = formats.find(fmt)
    metres_per_bvh_unit(bvh_unit)  # a bad unit is an error whatever the format
    return None if row is None or row.metres else describe_bvh_unit(bvh_unit)


def simplify_world_file(
    doc: Document, out: Path, *, in_place: bool, progress: Progress | None = None, **options: Any
) -> Outcome:
    """``slerp simplify --tolerance LENGTH``: :func:`slerp.keyframes.simplify_clips_to`, and
    the HTML report when ``report`` names one (:func:`slerp.report.simplify_report`)."""
    res = keyframes.simplify_clips_to(
        out,
        doc,
        in_place=in_place,
        progress=_ticks(progress, lambda: len(doc.clips)),
        **SIMPLIFY_WORLD.call(options),
    )
    report = options["report"]
    if report is not None:
        from slerp.report import simplify_report

        simplify_report(report, res.clips)
    details = {
        "mode": "object-space",
        "tolerance_m": options["tolerance"].metres,
        "shell_m": options["shell"].metres,
        "quantize": options["quantize"],
        "compress": options["compress"],
        "cubic": options["cubic"],
        "bvh_unit": _source_unit(doc, options["bvh_unit"]),
        "bytes_before": res.bytes_before,
        "bytes_after": res.bytes_after,
        "max_error_m": res.max_error,
        "clips": [clip_summary(c) for c in res.clips],
        **({"report": report} if report is not None else {}),
    }
    before = sum(c.keys_before for c in res.clips)
    after = sum(c.keys_after for c in res.clips)
    return Outcome(res.files, before, after, res.max_error, details, res.clips, max_error_unit="m")


def convert_file(doc: Document, out: Path, *, in_place: bool, **options: Any) -> Outcome:
    """``slerp convert``: :func:`slerp.keyframes.convert_to`."""
    res = keyframes.convert_to(out, doc, in_place=in_place, **CONVERT.call(options))
    details: dict[str, Any] = {
        "from": res.source_format,
        "to": res.format,
        "tracks": res.tracks,
        "euler": options["euler"],
        "clips": res.clips,
    }
    unit = options["bvh_unit"]
    crossed = _source_unit(doc, unit) is not None or _unit_of_format(res.format, unit) is not None
    if crossed and not same_family(res.source_format, res.format):  # the unit was used
        details["bvh_unit"] = describe_bvh_unit(unit)
    return Outcome(res.files, res.keys, res.keys, None, details, res)


def positions_file(doc: Document, out: Path, *, in_place: bool, **options: Any) -> Outcome:
    """``slerp positions``: :func:`slerp.keyframes.positions_to`."""
    res = keyframes.positions_to(out, doc, in_place=in_place, **POSITIONS.call(options))
    details = {"from": doc.format, **res.as_dict()}
    del details["output"]
    return Outcome(res.files, None, None, None, details, res)


def report_file(doc: Document, out: Path, *, in_place: bool, **options: Any) -> Outcome:
    """``slerp report FILE``: :func:`slerp.report.report_from_file` (which reads the file
    itself: the page names it)."""
    from slerp.report import report_from_file

    if doc.path is None:  # pragma: no cover - the runner reads every input from a file
        raise InvalidArgumentError("the report is made from a file")
    r = report_from_file(doc.path, out, **REPORT.call(options))
    return Outcome([r.path], None, None, None, {"report": str(r.path)}, r)


def edit_file(doc: Document, out: Path, *, in_place: bool, **options: Any) -> Outcome:
    """``slerp edit``: :func:`slerp.edit.files.edit_to`."""
    from slerp.edit.files import edit_to

    res = edit_to(out, doc, in_place=in_place, **EDIT.call(options))
    # each clip's edits and their largest change, in the file's own length units
    details = {"from": doc.format, "to": res.format, "clips": res.clips}
    return Outcome(res.files, None, None, None, details, res.clips)


def retarget_file(doc: Document, out: Path, *, in_place: bool, **options: Any) -> Outcome:
    """``slerp retarget``: :func:`slerp.retarget.files.retarget_to`."""
    from slerp.retarget.files import retarget_to

    res = retarget_to(out, doc, in_place=in_place, **RETARGET.call(options))
    details = {"from": doc.format, "to": res.format, "onto": options["onto"], "clips": res.clips}
    return Outcome(res.files, None, None, None, details, res.clips)


def _positions_suffix(src: Path, options: Mapping[str, Any]) -> str:
    """A positions output's extension: ``--out-format``'s, else ``.csv``."""
    fmt = options.get("format")
    return ".csv" if fmt is None else extension_of(str(fmt))


def _report_suffix(src: Path, options: Mapping[str, Any]) -> str:
    return ".html"


def _simplify_refuses(dst: formats.Format, options: Mapping[str, Any]) -> str | None:
    return keyframes.output_refusal(dst, str(options.get("method") or "slerp"))


def _world_refuses(dst: formats.Format, options: Mapping[str, Any]) -> str | None:
    return keyframes.clips_output_refusal(dst)


#: The operations by name (what ``slerp.batch.run("resample", ...)`` looks up).
OPERATIONS: dict[str, Operation] = {
    "inspect": Operation("inspect", inspect_file, writes=False, spec=INSPECT),
    "resample": Operation("resample", resample_file, spec=RESAMPLE),
    "simplify": Operation("simplify", simplify_file, spec=SIMPLIFY, refuses=_simplify_refuses),
    "simplify_world": Operation(
        "simplify_world", simplify_world_file, spec=SIMPLIFY_WORLD, refuses=_world_refuses
    ),
    "convert": Operation("convert", convert_file, spec=CONVERT),
    "positions": Operation(
        "positions", positions_file, spec=POSITIONS, suffix=_positions_suffix, in_place=False
    ),
    "report": Operation("report", report_file, spec=REPORT, suffix=_report_suffix, in_place=False),
    "edit": Operation("edit", edit_file, spec=EDIT),
    "retarget": Operation("retarget", retarget_file, spec=RETARGET, in_place=False),
}


def register(op: Operation) -> Operation:
    """Make ``op`` known by its name to :func:`slerp.batch.run` (and return it).

    Raises
    ------
    InvalidArgumentError
        Another operation has that name.
    """
    if op.name in OPERATIONS and OPERATIONS[op.name] is not op:
        raise InvalidArgumentError(f"an operation named {op.name!r} is registered already")
    OPERATIONS[op.name] = op
    return op


def get(operation: str | Operation) -> Operation:
    """The :class:`~slerp.batch.Operation` ``operation`` names (or is)."""
    if isinstance(operation, Operation):
        return operation
    op = OPERATIONS.get(operation) if isinstance(operation, str) else None
    if op is None:
        names = ", ".join(repr(k) for k in OPERATIONS)
        raise InvalidArgumentError(f"operation must be one of {names} (got {operation!r})")
    return op
