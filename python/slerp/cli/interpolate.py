"""``slerp interpolate``: frames between two rotations, on stdout (:class:`slerp.Track`)."""

from __future__ import annotations

from typing import cast

import click
import numpy as np

import slerp
import slerp.io
from slerp.cli import common
from slerp.options import METHODS, TEXT_FORMATS, AxesSeq, Method

#: The most steps one call prints (each a line of output).
MAX_STEPS = 10_000_000
#: The methods two keys can be played with (glTF's cubic spline needs tangents).
METHODS_2 = tuple(m for m in METHODS if m != "cubicspline")


def _quaternion(text: str, opt: str) -> np.ndarray:
    q = np.array(common.numbers(text, 4, opt))
    n = float(np.linalg.norm(q))
    if abs(n - 1) > slerp.io.UNIT_ERROR:
        raise common.Fail(f"{opt} {text!r} is not a unit quaternion x,y,z,w (norm {n:.6g})")
    return q / n


@click.command(context_settings=common.CONTEXT)
@click.option("--from", "q_from", required=True, metavar="Q", help="Start: x,y,z,w (or Euler).")
@click.option("--to", "q_to", required=True, metavar="Q", help="End: x,y,z,w (or Euler).")
@click.option(
    "--steps",
    type=common.Count(1, MAX_STEPS, "steps"),
    required=True,
    help=f"Steps: N+1 frames, t = k/N (N at most {MAX_STEPS:,}).",
)
@click.option("--method", type=click.Choice(METHODS_2), default="slerp", show_default=True)
@click.option(
    "--euler",
    metavar="SEQ",
    help="--from/--to are Euler angles in SEQ (ZYX intrinsic, zyx extrinsic); frames are "
    "printed as Euler angles in SEQ too.",
)
@click.option("--degrees", is_flag=True, help="Euler angles in degrees (default radians).")
@click.option(
    "--format",
    "out_format",
    type=click.Choice(TEXT_FORMATS),
    default=TEXT_FORMATS[0],
    show_default=True,
    help="Output layout (see slerp.io: time,x,y,z,w or time,euler_SEQ_unit_1..3).",
)
@click.option("--json", "as_json", is_flag=True, help="Same as --format json.")
@common.guard
def interpolate(
    q_from: str,
    q_to: str,
    steps: int,
    method: str,
    euler: str | None,
    degrees: bool,
    out_format: str,
    as_json: bool,
) -> None:
    """Interpolate between two rotations; frames as CSV or JSON on stdout.

    Quaternions are x,y,z,w (scalar last; normalised if within 0.0077 of unit length).
    Frames are at t = 0, 1/N, ..., 1.

    \b
    Examples:
      slerp interpolate --from 0,0,0,1 --to 0,0,1,0 --steps 4
      slerp interpolate --from 0,0,0 --to 90,0,0 --euler ZYX --degrees --steps 3 --json
      slerp interpolate --from 0,0,0 --to 120,40,-30 --euler ZYX --degrees --steps 8 \\
          --method lin_euler
    """
    if euler is not None:
        a = common.numbers(q_from, 3, "--from")
        b = common.numbers(q_to, 3, "--to")
        tr = slerp.Track.from_euler(
            [0.0, 1.0], cast(AxesSeq, euler), [a, b], degrees=degrees, method=cast(Method, method)
        )
    else:
        if method == "lin_euler":
            raise common.Fail("--method lin_euler interpolates Euler angles: give --euler SEQ")
        qs = [_quaternion(q_from, "--from"), _quaternion(q_to, "--to")]
        tr = slerp.Track([0.0, 1.0], np.stack(qs), cast(Method, method))
    t = np.linspace(0.0, 1.0, steps + 1)
    rt = slerp.io.RotationTrack(name="interpolated", times=t, rotations=tr(t), method="slerp")
    fmt = "json" if as_json else out_format
    data = slerp.io.dumps([rt], fmt, euler=euler, degrees=degrees)
    click.echo(data.decode("utf-8"), nl=False)
