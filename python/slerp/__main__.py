"""``python -m slerp`` and the ``slerp`` script: the command line, or what to install for it.

The ``slerp`` script is installed with the package, but the command line needs the ``cli``
extra (click, rich), and ``slerp demo`` / ``slerp report`` also the ``report`` extra
(matplotlib). When one is missing, the script says which to install, on one line on stderr,
and exits 1::

    $ slerp report Fox.glb -o fox.html
    slerp: error: slerp report needs matplotlib, which is not installed: pip install 'slerp[report]'

``--help`` of every command works with the ``cli`` extra alone.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from slerp.extras import MissingExtraError, require

__all__ = ["COMMAND_EXTRAS", "main"]

#: The commands that need an extra beyond ``cli``, and which.
COMMAND_EXTRAS: dict[str, str] = {"demo": "report", "report": "report"}

_HELP = frozenset({"-h", "--help"})


def _command(args: Sequence[str]) -> str | None:
    """The command named in ``args``: the first argument that is not an option."""
    for a in args:
        if a == "--":
            return None
        if not a.startswith("-"):
            return a
    return None


def main(argv: Sequence[str] | None = None) -> None:
    """Run the command line on ``argv`` (default: ``sys.argv[1:]``); exit with its code.

    Exits 1 with ``slerp: error: ... pip install 'slerp[<extra>]'`` on stderr when the
    command's extra is not installed.
    """
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        require("cli", "the slerp command line")
        command = _command(args)
        extra = COMMAND_EXTRAS.get(command or "")
        if extra is not None and _HELP.isdisjoint(args):
            require(extra, f"slerp {command}")
    except MissingExtraError as e:
        print(f"slerp: error: {e}", file=sys.stderr)
        raise SystemExit(1) from None

    from slerp.cli import main as cli

    cli.main(args=args, prog_name="slerp")


if __name__ == "__main__":
    main()
