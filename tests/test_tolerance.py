"""slerp.parse_tolerance: one unit convention for Python and the command line (a bare number
is degrees), angles and lengths told apart, clear errors for anything else."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import slerp
from slerp import Tolerance, keyframes, parse_tolerance
from slerp.options import ANGLE_UNITS, LENGTH_UNITS


@pytest.mark.parametrize(
    "text, value, kind",
    [
        ("0.1deg", math.radians(0.1), "angle"),
        ("0.1°", math.radians(0.1), "angle"),
        ("0.1 °", math.radians(0.1), "angle"),
        ("0.002rad", 0.002, "angle"),
        ("0.5", math.radians(0.5), "angle"),
        (" 1e-2 rad ", 0.01, "angle"),
        (".5deg", math.radians(0.5), "angle"),
        ("0", 0.0, "angle"),
        (2, math.radians(2), "angle"),
        (0.25, math.radians(0.25), "angle"),
        ("5mm", 0.005, "length"),
        ("1.5 cm", 0.015, "length"),
        ("0.01m", 0.01, "length"),
        ("2E-3m", 0.002, "length"),
    ],
)
def test_parse_tolerance(text, value, kind):
    tol = parse_tolerance(text)
    assert tol.kind == kind
    assert tol.value == pytest.approx(value, rel=1e-15, abs=0)


def test_a_bare_number_is_degrees_in_python_as_on_the_command_line():
    assert parse_tolerance(0.1) == parse_tolerance("0.1") == parse_tolerance("0.1deg")
    assert parse_tolerance(0.1).degrees == pytest.approx(0.1, rel=1e-15)
    assert parse_tolerance(0.1).radians == math.radians(0.1)


def test_a_tolerance_is_returned_as_it_is_and_kinds_do_not_mix():
    t = parse_tolerance("5mm")
    assert parse_tolerance(t) is t
    assert t.metres == 0.005
    with pytest.raises(slerp.InvalidArgumentError, match="is a length; an angle is needed"):
        _ = t.radians
    with pytest.raises(slerp.InvalidArgumentError, match="is an angle; a length is needed"):
        _ = parse_tolerance("1deg").metres
    with pytest.raises(slerp.InvalidArgumentError, match="m, cm, mm"):
        parse_tolerance("1deg", kind="length")
    with pytest.raises(slerp.InvalidArgumentError, match="deg, °, rad"):
        parse_tolerance("1mm", kind="angle")
    assert str(parse_tolerance("0.5deg")) == "0.5°" and str(t) == "0.005 m"


@pytest.mark.parametrize(
    "text, words",
    [
        ("", ["not a number with a unit"]),
        ("deg", ["not a number with a unit"]),
        ("-1deg", ["finite and >= 0"]),
        ("0.1 degrees", ["unknown unit 'degrees'", "deg, °, rad", "m, cm, mm"]),
        ("1 km", ["unknown unit 'km'"]),
        ("nan", ["not a number with a unit"]),
        ("inf", ["not a number with a unit"]),
        ("1e999deg", ["finite"]),
        ("1.2.3deg", ["not a number with a unit"]),
        ("1_000", ["not a number with a unit"]),
        ("\u0661deg", ["not a number with a unit"]),  # an Arabic-Indic digit one
        (-0.5, ["finite and >= 0"]),
        (float("nan"), ["finite"]),
    ],
)
def test_parse_tolerance_refuses(text, words):
    with pytest.raises(slerp.InvalidArgumentError) as e:
        parse_tolerance(text)
    for w in words:
        assert w in str(e.value)


@pytest.mark.parametrize("bad", [True, None, [1.0], b"1deg"])
def test_parse_tolerance_types(bad):
    with pytest.raises(TypeError, match="tolerance must be a number"):
        parse_tolerance(bad)


@given(
    st.floats(0, 1e6, allow_nan=False, allow_infinity=False),
    st.sampled_from([*ANGLE_UNITS, *LENGTH_UNITS]),
)
def test_every_unit_round_trips(x, unit):
    tol = parse_tolerance(f"{x!r}{unit}")
    scale = {"deg": math.pi / 180, "°": math.pi / 180, "rad": 1, "m": 1, "cm": 0.01, "mm": 0.001}
    assert tol.value == pytest.approx(x * scale[unit], rel=1e-15, abs=0)
    assert tol.kind == ("angle" if unit in ANGLE_UNITS else "length")


def test_simplify_takes_the_same_tolerances():
    t = np.linspace(0, 2, 201)
    q = slerp.from_axis_angle([0, 0, 1], np.sin(2 * t))
    ref = keyframes.simplify_keys(t, q, Tolerance(math.radians(0.2), "angle"))[0]
    for tol in (0.2, "0.2", "0.2deg", "0.2°", f"{math.radians(0.2)!r}rad"):
        np.testing.assert_array_equal(keyframes.simplify_keys(t, q, tol)[0], ref)
    # the one behaviour change: a number is degrees (it was radians), so 0.2 is 0.2°
    fine, coarse = keyframes.simplify_keys(t, q, 0.2)[0], keyframes.simplify_keys(t, q, "0.2rad")[0]
    assert len(fine) > len(coarse)
    with pytest.raises(slerp.InvalidArgumentError, match="is a length; simplify bounds"):
        keyframes.simplify_keys(t, q, "1mm")
