"""The built-in per-file operations: the library calls behind ``slerp inspect``, ``resample``,
``simplify`` and ``convert``, each returning an :class:`~slerp.batch.Outcome`.

Each ``apply`` makes exactly the library call the one-file command makes, with the same
arguments, so a file done by the runner is byte for byte the file the one-file command
writes. Another operation plugs in by making an :class:`~slerp.batch.Operation` of a
module-level function (and, for the command line, :func:`register`-ing it).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from slerp.batch.model import Operation, Outcome
from slerp.errors import InvalidArgumentError
from slerp.io import Document, extension_of, metres_per_bvh_unit
from slerp.keyframes import (
    convert_to,
    positions_to,
    resample_to,
    simplify_clips_to,
    simplify_to,
    summarize_document,
)
from slerp.tolerance import Tolerance, parse_tolerance

__all__ = ["OPERATIONS", "get", "register"]


def _keys(tracks: Sequence[Any], attr: str) -> int:
    return int(sum(getattr(r, attr) for r in tracks))


def inspect_file(doc: Document, out: Path | None, *, names: Sequence[str] | None = None) -> Outcome:
    """``slerp inspect``: :func:`slerp.keyframes.summarize_document`."""
    s = summarize_document(doc, names)
    keys = _keys(s.tracks, "keys")
    return Outcome([], keys, keys, None, s.as_dict(), s)


def _check_fps(options: dict[str, Any]) -> dict[str, Any]:
    fps: Any = options.get("fps")
    real = not isinstance(fps, bool) and isinstance(fps, numbers.Real)
    if not (real and math.isfinite(fps) and fps > 0):
        raise InvalidArgumentError(f"fps must be a positive number, got {fps!r}")
    return options


def resample_file(
    doc: Document,
    out: Path,
    *,
    fps: float,
    method: str | None = None,
    by: str = "time",
    keep_keys: bool | None = None,
    names: Sequence[str] | None = None,
    format: str | None = None,
    in_place: bool = False,
    clip: str | None = None,
) -> Outcome:
    """``slerp resample``: :func:`slerp.keyframes.resample_to`."""
    res = resample_to(
        out,
        doc,
        fps,
        format=format,
        method=method,
        by=by,
        keep_keys=keep_keys,
        names=names,
        in_place=in_place,
        clip=clip,
    )
    details = {
        "fps": fps,
        "method": method or "declared",
        "by": by,
        "tracks": [
            {"name": r.name, "keys_before": r.keys_before, "keys_after": r.keys_after}
            for r in res.tracks
        ],
    }
    before, after = _keys(res.tracks, "keys_before"), _keys(res.tracks, "keys_after")
    return Outcome(res.files, before, after, None, details, res.tracks)


def _check_tolerance(options: dict[str, Any]) -> dict[str, Any]:
    tol = options.get("tolerance")
    if not isinstance(tol, Tolerance):
        options = {**options, "tolerance": parse_tolerance(tol, kind="angle", name="tolerance")}
    return options


def simplify_file(
    doc: Document,
    out: Path,
    *,
    tolerance: Tolerance,
    method: str = "slerp",
    names: Sequence[str] | None = None,
    format: str | None = None,
    in_place: bool = False,
) -> Outcome:
    """``slerp simplify``: :func:`slerp.keyframes.simplify_to`."""
    res = simplify_to(
        out, doc, tolerance, format=format, method=method, names=names, in_place=in_place
    )
    rows = res.tracks
    details = {
        "tolerance_rad": res.tolerance,
        "method": method,
        "tracks": [
            {
                "name": r.name,
                "keys_before": r.keys_before,
                "keys_after": r.keys_after,
                "max_error_rad": r.max_error,
            }
            for r in rows
        ],
    }
    before, after = _keys(rows, "keys_before"), _keys(rows, "keys_after")
    return Outcome(res.files, before, after, res.max_error, details, rows)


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
    }


def simplify_world_file(
    doc: Document,
    out: Path,
    *,
    tolerance: Tolerance,
    shell: Tolerance,
    joint_tolerances: dict[str, Tolerance] | None = None,
    bvh_unit: Any = "cm",
    quantize: str | None = None,
    refit: bool = True,
    cubic: bool = False,
    format: str | None = None,
    in_place: bool = False,
) -> Outcome:
    """``slerp simplify --tolerance LENGTH``: :func:`slerp.keyframes.simplify_clips_to`."""
    res = simplify_clips_to(
        out,
        doc,
        tolerance,
        shell=shell,
        joint_tolerances=joint_tolerances,
        bvh_unit=bvh_unit,
        quantize=quantize,
        refit=refit,
        cubic=cubic,
        format=format,
        in_place=in_place,
    )
    details = {
        "tolerance_m": tolerance.metres,
        "shell_m": shell.metres,
        "quantize": quantize,
        "bytes_before": res.bytes_before,
        "bytes_after": res.bytes_after,
        "clips": [clip_summary(c) for c in res.clips],
    }
    before = sum(c.keys_before for c in res.clips)
    after = sum(c.keys_after for c in res.clips)
    # the runner's max_error is an angle (radians): the metres are in details
    return Outcome(res.files, before, after, None, details, res.clips)


def convert_file(
    doc: Document,
    out: Path,
    *,
    euler: str | None = None,
    degrees: bool = True,
    names: Sequence[str] | None = None,
    format: str | None = None,
    in_place: bool = False,
    clip: str | None = None,
) -> Outcome:
    """``slerp convert``: :func:`slerp.keyframes.convert_to`."""
    res = convert_to(
        out,
        doc,
        format=format,
        euler=euler,
        degrees=degrees,
        names=names,
        in_place=in_place,
        clip=clip,
    )
    details = {"from": res.source_format, "to": res.format, "tracks": res.tracks, "euler": euler}
    return Outcome(res.files, res.keys, res.keys, None, details, None)


def positions_file(
    doc: Document,
    out: Path,
    *,
    fps: float | None = None,
    joints: Sequence[str] | None = None,
    clip: str | None = None,
    bvh_unit: Any = "cm",
    format: str | None = None,
    in_place: bool = False,
) -> Outcome:
    """``slerp positions``: :func:`slerp.keyframes.positions_to`."""
    res = positions_to(
        out,
        doc,
        fps=fps,
        joints=joints,
        clip=clip,
        bvh_unit=bvh_unit,
        format=format,
        in_place=in_place,
    )
    return Outcome(res.files, None, None, None, res.as_dict(), None)


def _positions_suffix(src: Path, options: Mapping[str, Any]) -> str:
    """A positions output's extension: ``--out-format``'s, else ``.csv``."""
    fmt = options.get("format")
    return ".csv" if fmt is None else extension_of(str(fmt))


def _check_positions(options: dict[str, Any]) -> dict[str, Any]:
    if options.get("fps") is not None:
        _check_fps(options)
    metres_per_bvh_unit(options.get("bvh_unit", "cm"))
    return options


#: The operations by name (what ``slerp.batch.run("resample", ...)`` looks up).
OPERATIONS: dict[str, Operation] = {
    "inspect": Operation("inspect", inspect_file, writes=False),
    "resample": Operation("resample", resample_file, check=_check_fps),
    "simplify": Operation("simplify", simplify_file, check=_check_tolerance),
    "simplify_world": Operation("simplify_world", simplify_world_file),
    "convert": Operation("convert", convert_file),
    "positions": Operation(
        "positions", positions_file, check=_check_positions, suffix=_positions_suffix
    ),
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
