"""``slerp report``: the HTML report for a file's keys or the built-in set (:mod:`slerp.report`;
a FILE goes through the ``"report"`` operation of :mod:`slerp.batch`, like every file
command: its output is planned, never over the input)."""

from __future__ import annotations

from typing import Any

import click

from slerp.batch import OPERATIONS, Result
from slerp.cli import common


def _options(fn: Any) -> Any:
    spec = OPERATIONS["report"].spec
    assert spec is not None
    for o in reversed(spec.options):
        fn = common.option(o)(fn)
    return fn


@click.command(context_settings=common.CONTEXT)
@click.argument("file", required=False, type=click.Path(dir_okay=False))
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False),
    default="report.html",
    show_default=True,
    help="The HTML file to write.",
)
@_options
@common.guard
def report(file: str | None, output: str, **params: Any) -> None:
    """Build the HTML report for the keys of FILE (any format slerp reads), or for the
    built-in keyframe set when no FILE is given.

    \b
    One self-contained HTML file (works offline, from disk): the lecture's figures measured -
    LERP vs SLERP, the paths of every method on the sphere, speed profiles, a series of keys
    with slerp / squad / bezier, frames by angle - and a 3D viewer playing each method side
    by side. For a file with a skeleton (glTF, BVH), its clip plays as a stick figure beside
    the clip resampled at --resample-fps keys per second with slerp, squad and Bezier, on
    one clock, with the per-joint error over time (lengths in metres: a BVH's through --bvh-unit).

    \b
    Examples:
      slerp report -o report.html
      slerp report Fox.glb -o fox.html --track 'Survey/b_Hip_01'
      slerp report 01_01.bvh -o hips.html --track Hips --methods slerp,squad
      slerp report Fox.glb -o walk.html --clip Walk --resample-fps 5
    """
    opts = common.option_values("report", params)
    if file is None:
        from slerp.report import build_report

        if opts["track"] is not None or opts["clip"] is not None:
            raise common.Fail("--track and --clip need a FILE to pick from")
        r = build_report(output, methods=opts["methods"])
        click.echo(f"report written to {common.printable(r.path)}")
        return
    common.run_one("report", file, output, opts, _summary, _lines, "reporting", False, False)


def _summary(file: str, r: Result) -> dict[str, Any]:
    return {"input": file, **r.details}


def _lines(file: str, r: Result) -> list[str]:
    return [f"report written to {common.printable(r.details['report'])}"]
