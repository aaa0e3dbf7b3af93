"""The ``slerp`` command line."""

from __future__ import annotations

import click


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="slerp")
def main() -> None:
    """slerp: interpolate 3D rotations (Shoemake's slerp and friends).

    \b
    Examples:
      slerp demo        the lecture's two-rotation methods compared, in numbers
    """


@main.command()
def demo() -> None:
    """Compare LinEuler, LinMat, Lerp, nlerp and Slerp between a built-in pair of rotations.

    \b
    For t = 0, 0.25, 0.5, 0.75, 1 it prints the angle reached from the start, the angle of
    each step, and the distance of the (unnormalised) quaternion from the unit sphere.

    \b
    Example:
      slerp demo
    """
    from slerp.demo import print_table

    print_table()


if __name__ == "__main__":  # pragma: no cover
    main()
