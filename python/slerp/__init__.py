"""slerp: interpolation of 3D rotations after Ken Shoemake.

Quaternions are numpy arrays of shape (..., 4) in **(x, y, z, w)** order (scalar last, as
scipy, glTF, three.js and Eigen's storage), Hamilton product, active rotations. ``q`` and
``-q`` are the same rotation.

>>> import numpy as np, slerp
>>> q0 = slerp.from_euler("ZYX", [0, 0, 0], degrees=True)
>>> q1 = slerp.from_euler("ZYX", [90, 0, 0], degrees=True)
>>> np.degrees(slerp.angle_between(q0, slerp.slerp(q0, q1, 0.25))).round(9)
np.float64(22.5)

The array functions load with the package; what they do not need loads on first use (PEP 562):
clips and skeletons (``slerp.Clip``, ``slerp.Skeleton``, ...), tolerances
(``slerp.parse_tolerance``) and the keyframes operations (``slerp.simplify_clip``,
``slerp.ClipSimplification``). ``import slerp`` loads neither :mod:`slerp.io` nor
:mod:`slerp.keyframes`.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from slerp._core import __version__
from slerp._threads import get_threads, set_threads, simd_level
from slerp.algebra import (
    angle_between,
    canonical,
    conjugate,
    dot,
    exp,
    inverse,
    log,
    multiply,
    normalize,
    power,
    unflip,
)
from slerp.convert import (
    as_6d,
    as_axis_angle,
    as_euler,
    as_matrix,
    as_rotvec,
    as_wxyz,
    from_6d,
    from_axis_angle,
    from_euler,
    from_matrix,
    from_rotvec,
    from_scipy,
    from_wxyz,
    to_scipy,
)
from slerp.decompose import heading, remove_heading, swing_twist
from slerp.errors import (
    DegenerateError,
    InvalidArgumentError,
    NonFiniteError,
    NotUnitError,
    SlerpError,
    TimesError,
)
from slerp.interp import lerp, lin_euler, lin_mat, nlerp, slerp, slerp_nd
from slerp.rigid import (
    RigidTrack,
    dlb,
    dlb_blend,
    dq_as_exp_coords,
    dq_as_matrix,
    dq_as_rt,
    dq_from_exp_coords,
    dq_from_matrix,
    dq_from_rt,
    dq_inverse,
    dq_multiply,
    dq_normalize,
    dq_power,
    dq_transform,
    sclerp,
)
from slerp.series import (
    allocate_frames,
    bezier_controls,
    bisect,
    double,
    local_speed,
    squad_controls,
)
from slerp.track import METHODS, Track
from slerp.vectors import (
    align_vectors,
    from_two_vectors,
    look_rotation,
    magnitude,
    mean,
    random,
    rotate,
    two_bone_ik,
)

__all__ = [
    "get_threads",
    "set_threads",
    "simd_level",
    "METHODS",
    "Track",
    "Tolerance",
    "parse_tolerance",
    "Channel",
    "Clip",
    "Pose",
    "Skeleton",
    "blend",
    "forward_kinematics",
    "allocate_frames",
    "bezier_controls",
    "bisect",
    "double",
    "local_speed",
    "squad_controls",
    "DegenerateError",
    "InvalidArgumentError",
    "NonFiniteError",
    "NotUnitError",
    "SlerpError",
    "TimesError",
    "__version__",
    "angle_between",
    "as_6d",
    "as_axis_angle",
    "as_euler",
    "as_matrix",
    "as_rotvec",
    "as_wxyz",
    "canonical",
    "conjugate",
    "dot",
    "exp",
    "from_6d",
    "from_axis_angle",
    "from_euler",
    "from_matrix",
    "from_rotvec",
    "from_scipy",
    "from_wxyz",
    "inverse",
    "lerp",
    "lin_euler",
    "lin_mat",
    "log",
    "multiply",
    "nlerp",
    "normalize",
    "power",
    "slerp",
    "slerp_nd",
    "to_scipy",
    "unflip",
    "align_vectors",
    "heading",
    "remove_heading",
    "swing_twist",
    "from_two_vectors",
    "look_rotation",
    "magnitude",
    "mean",
    "random",
    "rotate",
    "two_bone_ik",
    # rigid motions (unit dual quaternions: real part then dual part, each x y z w)
    "RigidTrack",
    "dlb",
    "dlb_blend",
    "dq_as_exp_coords",
    "dq_as_matrix",
    "dq_as_rt",
    "dq_from_exp_coords",
    "dq_from_matrix",
    "dq_from_rt",
    "dq_inverse",
    "dq_multiply",
    "dq_normalize",
    "dq_power",
    "dq_transform",
    "sclerp",
]
__all__ += ["ClipSimplification", "simplify_clip"]

#: The names loaded on first use, and their modules.
_LAZY = {
    "Channel": "slerp.clip",
    "Clip": "slerp.clip",
    "Pose": "slerp.skeleton",
    "Skeleton": "slerp.skeleton",
    "blend": "slerp.skeleton",
    "forward_kinematics": "slerp.skeleton",
    "Tolerance": "slerp.tolerance",
    "parse_tolerance": "slerp.tolerance",
    # whole-clip simplification under an object-space bound
    "ClipSimplification": "slerp.keyframes.world",
    "simplify_clip": "slerp.keyframes.world",
}

if TYPE_CHECKING:  # what the type checkers see (at run time: __getattr__)
    from slerp import edit as edit
    from slerp import retarget as retarget
    from slerp.clip import Channel, Clip
    from slerp.keyframes.world import ClipSimplification, simplify_clip
    from slerp.skeleton import Pose, Skeleton, blend, forward_kinematics
    from slerp.tolerance import Tolerance, parse_tolerance


#: Subpackages loaded on first use as ``slerp.<name>``.
_LAZY_MODULES = ("edit", "retarget")


def __getattr__(name: str) -> Any:
    if name in _LAZY_MODULES:
        return importlib.import_module(f"slerp.{name}")
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'slerp' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # once: the next look-up finds it
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY, *_LAZY_MODULES})
