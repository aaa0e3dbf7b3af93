"""The ``slerp`` command line: one module a command, each a parser of options over public
library calls (:mod:`slerp.io`, :mod:`slerp.keyframes`, :mod:`slerp.report`, :class:`slerp.Track`).

=================  =====================================================================
module             command
=================  =====================================================================
``inspect``        ``slerp inspect``: :func:`slerp.keyframes.summarize_document`
``resample``       ``slerp resample``: :func:`slerp.keyframes.resample_to`
``simplify``       ``slerp simplify``: :func:`slerp.keyframes.simplify_to`
``convert``        ``slerp convert``: :func:`slerp.io.read` / :func:`slerp.io.write`
``edit``           ``slerp edit``: :func:`slerp.edit.files.edit_to`
``retarget``       ``slerp retarget``: :func:`slerp.retarget.files.retarget_to`
``interpolate``    ``slerp interpolate``: :class:`slerp.Track`, :func:`slerp.io.dumps`
``positions``      ``slerp positions``: :func:`slerp.keyframes.positions_to`
``demo``           ``slerp demo``: :mod:`slerp.demo` and the report
``report``         ``slerp report``: :mod:`slerp.report`
``common``         the group, shared options, errors and exit codes, progress, output,
                   the file commands' options and their one path through slerp.batch
=================  =====================================================================

Exit codes: 0 success; 1 bad input (a one-line ``slerp: error: <what and where>`` on stderr);
2 an internal error (a bug). The file commands (``inspect``, ``resample``, ``simplify``,
``convert``, ``positions``, ``report FILE``) take their options from the operations of
:mod:`slerp.batch`, declared once, and run through it: one file with
:func:`slerp.batch.run_file`, several files, folders and ``-`` (paths on stdin) with
:func:`slerp.batch.run` (``common.run_command``); one bad file never stops the others, and the
exit code is the worst of the files'. Every file a command writes is planned and checked
before any is written, all atomically, never over an input unless ``--in-place`` is given.
``slerp`` with no command prints the help.
"""

from __future__ import annotations

import click

from slerp.cli import (
    common,
    convert,
    demo,
    edit,
    inspect,
    interpolate,
    positions,
    report,
    resample,
    retarget,
    simplify,
)

__all__ = ["main"]


@click.group(cls=common.Group, context_settings=common.CONTEXT, invoke_without_command=True)
@click.version_option(package_name="slerp")
@click.pass_context
def main(ctx: click.Context) -> None:
    """slerp: interpolate 3D rotations (Shoemake's slerp and friends).

    \b
    Examples:
      slerp demo        the lecture's two-rotation methods compared, in numbers
      slerp inspect walk.bvh
      slerp resample Fox.glb -o fox60.glb --fps 60 --method squad
      slerp simplify 01_01.bvh -o 01_01.json --tolerance 0.1deg
      slerp convert 01_01.bvh -o 01_01.csv --euler ZYX --degrees
      slerp resample mocap/ -o mocap30/ --fps 30 --jobs 4   (folders: outputs mirror the tree)
      slerp interpolate --from 0,0,0,1 --to 0,0,1,0 --steps 4 --method slerp
      slerp positions 01_01.bvh -o 01_01.npz --bvh-unit 0.05644   (world joint positions)

    Exit codes: 0 success, 1 bad input (a one-line "slerp: error: ..." on stderr), 2 internal
    error. Outputs are written atomically and never over the input without --in-place.
    """
    if ctx.invoked_subcommand is None:
        click.echo(ctx.get_help())


main.add_command(demo.demo)
main.add_command(report.report)
main.add_command(inspect.inspect)
main.add_command(resample.resample)
main.add_command(simplify.simplify)
main.add_command(convert.convert)
main.add_command(edit.edit)
main.add_command(retarget.retarget)
main.add_command(interpolate.interpolate)
main.add_command(positions.positions)
