"""``python -m slerp.cli``: the ``slerp`` command."""

from slerp.cli import main

main()
