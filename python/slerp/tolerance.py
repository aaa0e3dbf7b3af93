"""Tolerances with units: one parser for Python and the command line.

A tolerance is a number with a unit. Angles: ``deg`` (or ``°``) and ``rad``; lengths: ``m``,
``cm`` and ``mm``. **A bare number means degrees**, as a Python number or as text, so
``simplify(doc, 0.1)``, ``simplify(doc, "0.1deg")`` and ``slerp simplify --tolerance 0.1``
all mean a tenth of a degree. :func:`parse_tolerance` returns a :class:`Tolerance`, which
says which kind it is and holds the value in radians or metres.

>>> from slerp import parse_tolerance
>>> parse_tolerance("0.1deg")
Tolerance(value=0.0017453292519943296, kind='angle', text='0.1deg')
>>> parse_tolerance(2).degrees, parse_tolerance("0.002 rad").radians
(2.0, 0.002)
>>> parse_tolerance("5mm").metres, parse_tolerance("5mm").kind
(0.005, 'length')
>>> parse_tolerance("0.1 degrees")  # doctest: +IGNORE_EXCEPTION_DETAIL
Traceback (most recent call last):
slerp.errors.InvalidArgumentError: tolerance '0.1 degrees': unknown unit 'degrees'; ...
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any, Literal

from slerp.errors import InvalidArgumentError
from slerp.options import ANGLE_UNITS, LENGTH_UNITS

__all__ = ["Tolerance", "ToleranceLike", "parse_tolerance"]

#: What kind of quantity a tolerance bounds.
Kind = Literal["angle", "length"]

_SCALE = {"deg": math.pi / 180, "°": math.pi / 180, "rad": 1.0, "m": 1.0, "cm": 0.01, "mm": 0.001}
assert set(_SCALE) == {*ANGLE_UNITS, *LENGTH_UNITS}
# ASCII digits only (no "1_000", no other scripts' digits), one optional exponent
_NUMBER = re.compile(
    r"\s*([-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?)\s*([A-Za-z°]*)\s*", re.ASCII
)
_UNITS_TEXT = f"{', '.join(ANGLE_UNITS)} (angles) or {', '.join(LENGTH_UNITS)} (lengths)"


@dataclass(frozen=True)
class Tolerance:
    """A parsed tolerance: ``value`` in radians (``kind == "angle"``) or metres
    (``kind == "length"``), and the ``text`` it was parsed from (not compared: ``"0.1"`` and
    ``"0.1deg"`` are equal tolerances).

    Use :attr:`radians` / :attr:`degrees` or :attr:`metres`: each raises
    :class:`~slerp.errors.InvalidArgumentError` for the other kind, so an angle is never taken
    for a length.
    """

    value: float
    kind: Kind
    text: str = field(default="", compare=False)

    def _need(self, kind: Kind) -> float:
        if self.kind != kind:
            raise InvalidArgumentError(
                f"tolerance {self.text or self.value!r} is {_a(self.kind)}; {_a(kind)} is "
                f"needed here ({_units_of(kind)})"
            )
        return self.value

    @property
    def radians(self) -> float:
        """The angle in radians."""
        return self._need("angle")

    @property
    def degrees(self) -> float:
        """The angle in degrees."""
        return math.degrees(self._need("angle"))

    @property
    def metres(self) -> float:
        """The length in metres."""
        return self._need("length")

    def __str__(self) -> str:
        if self.kind == "angle":
            return f"{math.degrees(self.value):.6g}°"
        return f"{self.value:.6g} m"


#: What :func:`parse_tolerance` accepts.
ToleranceLike = Tolerance | str | float | int


def _a(kind: Kind) -> str:
    return "an angle" if kind == "angle" else "a length"


def _units_of(kind: Kind) -> str:
    return ", ".join(ANGLE_UNITS if kind == "angle" else LENGTH_UNITS)


def parse_tolerance(value: Any, *, kind: Kind | None = None, name: str = "tolerance") -> Tolerance:
    """A :class:`Tolerance` from a number with a unit.

    Parameters
    ----------
    value : str, float, int or Tolerance
        ``"0.1deg"``, ``"0.1°"``, ``"0.002rad"``, ``"5mm"``, ``"1.5 cm"``, ``"0.01m"``, or a
        bare number (Python number or text) **in degrees**. A :class:`Tolerance` is returned as
        it is.
    kind : {"angle", "length"}, optional
        Require this kind: a tolerance of the other kind raises.
    name : str
        The argument's name in error messages (the CLI passes ``"--tolerance"``).

    Returns
    -------
    Tolerance

    Raises
    ------
    InvalidArgumentError
        Not a number with a known unit, negative, not finite, or not of ``kind``.
    TypeError
        Neither a number, a string nor a :class:`Tolerance`.
    """
    if isinstance(value, Tolerance):
        tol = value
    elif isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise TypeError(
            f"{name} must be a number (degrees), a string such as '0.1deg' or a Tolerance, "
            f"got {type(value).__name__}"
        )
    elif isinstance(value, (int, float)):
        v = float(value)
        _check(v, value, name)
        tol = Tolerance(math.radians(v), "angle", f"{value!r}")
    else:
        m = _NUMBER.fullmatch(value)
        if not m:
            raise InvalidArgumentError(
                f"{name} {value!r} is not a number with a unit such as 0.1deg, 0.002rad or 5mm "
                f"(a bare number is degrees)"
            )
        unit = m.group(2) or "deg"
        if unit not in _SCALE:
            raise InvalidArgumentError(
                f"{name} {value!r}: unknown unit {unit!r}; use {_UNITS_TEXT}; a bare number is "
                f"degrees"
            )
        v = float(m.group(1))
        _check(v, value, name)
        k: Kind = "angle" if unit in ANGLE_UNITS else "length"
        scaled = math.radians(v) if unit in ("deg", "°") else v * _SCALE[unit]
        tol = Tolerance(scaled, k, value.strip())
    if kind is not None and tol.kind != kind:
        raise InvalidArgumentError(
            f"{name} {tol.text or tol.value!r} is {_a(tol.kind)}; {_a(kind)} is needed here "
            f"({_units_of(kind)})"
        )
    return tol


def _check(v: float, given: Any, name: str) -> None:
    if not math.isfinite(v) or v < 0:
        raise InvalidArgumentError(f"{name} must be finite and >= 0, got {given!r}")
