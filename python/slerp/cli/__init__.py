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

import importlib
from typing import Any

import click

from slerp.cli import common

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


class _Commands(dict):  # type: ignore[type-arg]
    """The group's commands by name, each module imported when its command is first looked
    up (``slerp retarget`` imports neither the report's nor the other commands' modules;
    ``--help`` lists them all)."""

    def __getitem__(self, name: str) -> click.Command:
        got = super().__getitem__(name)
        if isinstance(got, str):
            got = getattr(importlib.import_module(f"slerp.cli.{got}"), name)
            super().__setitem__(name, got)
        return got  # type: ignore[no-any-return]

    def get(self, name: str, default: Any = None) -> Any:
        return self[name] if name in self else default

    def values(self) -> list[click.Command]:  # type: ignore[override]
        return [self[k] for k in self]

    def items(self) -> list[tuple[str, click.Command]]:  # type: ignore[override]
        return [(k, self[k]) for k in self]


#: command → its module (each module's command is the function of the same name)
main.commands = _Commands(
    {
        c: c
        for c in (
            "demo",
            "report",
            "inspect",
            "resample",
            "simplify",
            "convert",
            "edit",
            "retarget",
            "interpolate",
            "positions",
        )
    }
)
