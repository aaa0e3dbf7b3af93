"""Length units between BVH and glTF.

glTF lengths are metres (glTF 2.0, "Coordinate System and Units"); a BVH file does not say
its unit, so conversions take it as ``bvh_unit``: ``"cm"`` (the default: most BVH exporters,
Blender's and MotionBuilder's, write centimetres), ``"m"``, ``"in"``, or a positive number of
metres per BVH unit (the CMU clips use the ASF unit, 1/0.45 inch: ``0.05644``). The names are
:data:`slerp.options.BVH_UNITS`.

>>> from slerp.io._units import metres_per_unit
>>> metres_per_unit("cm"), metres_per_unit("in"), metres_per_unit(0.05644)
(0.01, 0.0254, 0.05644)
"""

from __future__ import annotations

import math
from typing import Any

from slerp.errors import InvalidArgumentError
from slerp.options import BVH_UNITS

__all__ = ["DEFAULT_BVH_UNIT", "describe", "metres_per_unit"]

DEFAULT_BVH_UNIT = "cm"
_METRES = {"cm": 0.01, "m": 1.0, "in": 0.0254}
assert set(_METRES) == set(BVH_UNITS)


def metres_per_unit(bvh_unit: Any) -> float:
    """Metres per BVH unit for ``bvh_unit`` (a name of :data:`slerp.options.BVH_UNITS` or a
    positive finite number, also given as a string such as ``"0.05644"``)."""
    if isinstance(bvh_unit, str):
        if bvh_unit in _METRES:
            return _METRES[bvh_unit]
        try:
            value = float(bvh_unit)
        except ValueError:
            raise InvalidArgumentError(
                f"bvh_unit must be one of {', '.join(BVH_UNITS)} or metres per BVH unit (a "
                f"positive number), got {bvh_unit!r}"
            ) from None
    elif isinstance(bvh_unit, (int, float)) and not isinstance(bvh_unit, bool):
        value = float(bvh_unit)
    else:
        raise TypeError(f"bvh_unit must be a unit name or a number, got {bvh_unit!r}")
    if not (math.isfinite(value) and value > 0):
        raise InvalidArgumentError(f"bvh_unit must be positive and finite, got {bvh_unit!r}")
    return value


def describe(bvh_unit: Any) -> str:
    """``"cm (0.01 m per BVH unit)"``: the unit as outputs state it."""
    m = metres_per_unit(bvh_unit)
    name = bvh_unit if isinstance(bvh_unit, str) and bvh_unit in _METRES else f"{m:g} m"
    return f"{name} ({m:g} m per BVH unit)"
