"""``slerp demo``: the lecture's methods in numbers, then the report (:mod:`slerp.demo`)."""

from __future__ import annotations

import click

from slerp.cli import common


@click.command(context_settings=common.CONTEXT)
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False),
    default=None,
    help="Where to write the report (default: artifacts/slerp-report.html).",
)
@common.guard
def demo(output: str | None) -> None:
    """The lecture's methods on built-in rotations: tables here, the full report in a browser.

    \b
    Prints, between two rotations, LinEuler, LinMat, Lerp, nlerp and Slerp at t = 0, 0.25,
    0.5, 0.75, 1 (angle reached, angle of each step, distance from the unit sphere); through a
    series of keys, piecewise slerp, squad and bezier (angular speed on both sides of each key)
    and the frames allocated by angle. Then writes the HTML report (figures, numbers, a 3D
    viewer) for the same built-in set and prints where.

    \b
    Example:
      slerp demo
      slerp demo -o /tmp/slerp.html
    """
    from slerp.demo import print_series, print_table
    from slerp.report import DEFAULT_PATH, build_report

    print_table()
    print_series()
    r = build_report(output or DEFAULT_PATH)
    click.echo(f"report written to {common.printable(r.path)} (open it in a browser)")
