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
    """Compare the lecture's methods on built-in rotations.

    \b
    Between two rotations: LinEuler, LinMat, Lerp, nlerp and Slerp at t = 0, 0.25, 0.5,
    0.75, 1 - the angle reached from the start, the angle of each step, and the distance of
    the (unnormalised) quaternion from the unit sphere.
    Through a series of keys: piecewise slerp, squad and bezier - the angular speed on both
    sides of each key - and the frames allocated to each interval by angle.

    \b
    Example:
      slerp demo
    """
    from slerp.demo import print_series, print_table

    print_table()
    print_series()


if __name__ == "__main__":  # pragma: no cover
    main()
