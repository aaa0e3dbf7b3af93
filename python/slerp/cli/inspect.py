"""``slerp inspect``: the summary of a file's rotation tracks
(:func:`slerp.keyframes.summarize_document`, through the ``"inspect"`` operation of
:mod:`slerp.batch`)."""

from __future__ import annotations

from typing import Any

import click

from slerp import keyframes
from slerp.batch import Result
from slerp.cli import common
from slerp.cli.common import printable


@click.command(context_settings=common.CONTEXT)
@common.file_command("inspect")
@common.guard
def inspect(**params: Any) -> None:
    """Show the rotation tracks of FILE (or of every file of folders, or of the paths on
    stdin with -).

    For each track: its keys, time range, the interpolation the file declares, the largest
    angle between consecutive keys (and when), the sign flips between consecutive keys
    (q·q' < 0, as stored), and the keys that were not of unit length (normalised on read).
    For a file with a skeleton (glTF, BVH, the clip tables), then the skeleton tree per
    clip: each joint indented by depth, with its channels (R rotation, T translation, S
    scale: interpolation and key count), and the clip's time range and duration.

    \b
    Examples:
      slerp inspect Fox.glb
      slerp inspect 01_01.bvh --track 'Left*'
      slerp inspect walk.csv --json
      slerp inspect mocap/ --glob '*.bvh' --jobs 4
    """
    common.run_command(
        "inspect",
        params,
        summary,
        lambda file, r: lines(file, r.value),
        label="reading",
        text=_text,
    )


def summary(file: str, r: Result) -> dict[str, Any]:
    """The one-file ``--json`` summary."""
    return {"file": file, **r.details}


def _text(r: Result) -> list[str]:
    return lines(str(r.input), r.value)


def lines(file: str, s: keyframes.DocumentSummary) -> list[str]:
    """The text ``slerp inspect`` prints for the summary ``s`` of ``file``."""
    lines = [f"{printable(file)}: {s.format}, {s.track_count} rotation track(s)"]
    if s.frame_time:
        pos = ", ".join(f"{printable(n)} ({' '.join(c)})" for n, c in s.positions)
        lines.append(
            f"  {s.frames} frames, frame time {s.frame_time:g} s ({1 / s.frame_time:.6g} fps); "
            f"positions: " + (pos or "none")
        )
    for w in s.warnings:
        lines.append(f"  warning: {printable(w)}")
    if s.tracks:
        shown = [printable(r.name) for r in s.tracks]
        wname = max(10, *(len(n) for n in shown))
        lines.append(
            f"  {'track':<{wname}}  {'keys':>6}  {'start':>9}  {'end':>9}  {'method':<11}  "
            f"{'largest step':>22}  {'flips':>5}  {'non-unit':>8}"
        )
        for name, r in zip(shown, s.tracks):
            at = "" if r.largest_step_at is None else f" at {r.largest_step_at:g} s"
            order = f" {r.seq}" if r.seq else ""
            lines.append(
                f"  {name:<{wname}}  {r.keys:>6}  {r.start:>9.6g}  {r.end:>9.6g}  "
                f"{r.method + order:<11}  {f'{r.largest_step_deg:.4g}°{at}':>22}  "
                f"{r.sign_flips:>5}  {r.non_unit_keys:>8}"
            )
    if s.skeleton is not None:
        lines += tree_lines(s.skeleton)
    return lines


_LETTER = {"rotation": "R", "translation": "T", "scale": "S"}


def tree_lines(sk: keyframes.SkeletonSummary) -> list[str]:
    """The skeleton tree, once per clip: each joint indented by its depth, with its channels
    (R/T/S, interpolation, keys) in that clip."""
    out = [f"  skeleton: {len(sk.joints)} joint(s), {len(sk.clips)} clip(s)"]
    shown = [("  " * j.depth) + printable(j.name) for j in sk.joints]
    width = max([10, *(len(n) for n in shown)])
    for c in sk.clips:
        out.append(
            f"  clip {printable(c.name)!r}: {c.start:.6g} to {c.end:.6g} s (duration "
            f"{c.duration:.6g} s), {sum(len(v) for v in c.channels.values())} channel(s)"
        )
        for k, name in enumerate(shown):
            chans = "  ".join(f"{_LETTER[p]} {m} {n}" for p, m, n in c.channels.get(k, []))
            out.append(f"    {name:<{width}}  {chans or '-'}".rstrip())
    return out
