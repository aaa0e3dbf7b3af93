"""One source of option names: slerp.options against the core's enums."""

import numpy as np
import pytest

import slerp
from slerp import _core, options


@pytest.mark.parametrize(
    "option, names",
    [
        ("method", options.METHODS),
        ("extrapolate", options.EXTRAPOLATE),
        ("path", options.PATHS),
        ("placement", options.PLACEMENTS),
        ("twist_order", options.TWIST_ORDERS),
    ],
)
def test_options_are_the_core_names(option, names):
    assert tuple(_core.OPTION_NAMES[option]) == names


def test_core_parse_errors_list_exactly_the_names():
    t = np.array([0.0, 1.0])
    k = np.array([[0, 0, 0, 1.0], [0, 0, 0, 1.0]])
    with pytest.raises(slerp.errors.InvalidArgumentError) as e:
        _core.Track(t, k, "sqad", "error")
    for name in options.METHODS:
        assert f"'{name}'" in str(e.value)
    with pytest.raises(slerp.errors.InvalidArgumentError) as e:
        _core.Track(t, k, "slerp", "loop")
    for name in options.EXTRAPOLATE:
        assert f"'{name}'" in str(e.value)


def test_track_checks_its_options_against_slerp_options():
    keys = [[0, 0, 0, 1.0], [0, 0, 0, 1.0]]
    for m in options.METHODS:
        if m in ("cubicspline",):
            continue
        kw = {"seq": "XYZ"} if m == "lin_euler" else {}
        slerp.Track([0, 1], keys, m, **kw)
    with pytest.raises(slerp.errors.InvalidArgumentError, match="must be one of"):
        slerp.Track([0, 1], keys, "sqad")
