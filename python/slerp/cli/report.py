"""``slerp report``: the HTML report for a file's keys or the built-in set (:mod:`slerp.report`)."""

from __future__ import annotations

import click

from slerp.cli import common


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
@click.option(
    "--methods",
    default=None,
    help="Methods to show, comma-separated (e.g. 'slerp,squad,bezier'); default: all.",
)
@click.option(
    "--track",
    "track",
    default=None,
    help="The track of FILE to show (default: the one that turns most).",
)
@common.guard
def report(file: str | None, output: str, methods: str | None, track: str | None) -> None:
    """Build the HTML report for the keys of FILE (any format slerp reads), or for the
    built-in keyframe set when no FILE is given.

    \b
    One self-contained HTML file (works offline, from disk): the lecture's figures measured -
    LERP vs SLERP, the paths of every method on the sphere, speed profiles, a series of keys
    with slerp / squad / bezier, frames by angle - and a 3D viewer playing each method side
    by side.

    \b
    Examples:
      slerp report -o report.html
      slerp report Fox.glb -o fox.html --track 'Survey/b_Hip_01'
      slerp report 01_01.bvh -o hips.html --track Hips --methods slerp,squad
    """
    from slerp.report import build_report, report_from_file

    if file is None:
        if track is not None:
            raise common.Fail("--track needs a FILE to pick the track from")
        r = build_report(output, methods=methods)
    else:
        r = report_from_file(file, output, methods=methods, track=track)
    click.echo(f"report written to {common.printable(r.path)}")
