"""The float64 kernels of ``slerp._core`` (``slerp._core.f32`` has the same for float32).

Arguments are C-contiguous arrays of this dtype, flattened to ``(n, core...)``: an input holds
``n`` items or one (broadcast); ``out`` holds ``n`` and is written. Errors name the argument
and the flat item index (the Python layer relocates it into the user's array).
"""

from typing import Literal, TypeAlias

import numpy as np
from numpy.typing import NDArray

from slerp.options import ForwardAxis, Path

__all__ = [
    "align_vectors",
    "angle_between",
    "as_axis_angle",
    "as_euler",
    "as_matrix",
    "as_rotvec",
    "bisect",
    "check_axes",
    "check_forward_axis",
    "check_seq",
    "check_unit",
    "dot",
    "double",
    "from_axis_angle",
    "from_euler",
    "from_euler_axes",
    "from_matrix",
    "from_rotvec",
    "from_two_vectors",
    "glm",
    "lerp",
    "lin_euler",
    "lin_mat",
    "look_rotation",
    "mean",
    "multiply",
    "nlerp",
    "power",
    "rotate",
    "slerp",
    "slerp_nd",
    "unary",
    "unflip",
]

_A: TypeAlias = NDArray[np.float64]

def multiply(out: _A, p: _A, q: _A) -> None: ...
def dot(out: _A, p: _A, q: _A) -> None: ...
def angle_between(out: _A, p: _A, q: _A) -> None: ...
def unary(
    op: Literal["conjugate", "inverse", "normalize", "exp", "log", "canonical"], out: _A, q: _A
) -> None:
    """Unary quaternion maps selected by name."""

def power(out: _A, q: _A, t: _A) -> None: ...
def check_unit(q: _A) -> None: ...
def double(out: _A, p: _A, q: _A) -> None: ...
def bisect(out: _A, p: _A, q: _A) -> None: ...
def unflip(out: _A, q: _A, len: int) -> None: ...
def slerp(out: _A, q0: _A, q1: _A, t: _A, path: Path) -> None: ...
def nlerp(out: _A, q0: _A, q1: _A, t: _A, path: Path) -> None: ...
def lerp(out: _A, q0: _A, q1: _A, t: _A) -> None: ...
def slerp_nd(out: _A, p0: _A, p1: _A, t: _A) -> None: ...
def glm(op: Literal["mix", "slerp", "lerp"], out: _A, x: _A, y: _A, a: _A) -> None: ...
def from_euler(out: _A, angles: _A, seq: str, degrees: bool) -> None: ...
def as_euler(out: _A, q: _A, seq: str, degrees: bool) -> None: ...
def check_seq(seq: str) -> bool:
    """Check a 3-axis Euler sequence; True when it is intrinsic."""

def lin_euler(out: _A, e0: _A, e1: _A, t: _A) -> None: ...
def from_matrix(out: _A, m: _A) -> None: ...
def as_matrix(out: _A, q: _A) -> None: ...
def lin_mat(out: _A, m0: _A, m1: _A, t: _A, project: bool) -> None: ...
def from_axis_angle(out: _A, axis: _A, angle: _A, degrees: bool) -> None: ...
def as_axis_angle(axis: _A, angle: _A, q: _A, degrees: bool) -> None: ...
def from_rotvec(out: _A, v: _A, degrees: bool) -> None: ...
def as_rotvec(out: _A, q: _A, degrees: bool) -> None: ...
def rotate(out: _A, q: _A, v: _A, inverse: bool) -> None: ...
def from_euler_axes(out: _A, angles: _A, seq: str, degrees: bool) -> None:
    """Euler angles of a sequence of 1 to 3 axes, `angles` of shape (n, len(seq))."""

def check_axes(seq: str) -> int:
    """The number of axes of a sequence of 1 to 3 axes (an error for anything else)."""

def from_two_vectors(out: _A, a: _A, b: _A) -> None: ...
def check_forward_axis(axis: ForwardAxis) -> None: ...
def look_rotation(out: _A, forward: _A, up: _A, axis: ForwardAxis) -> None: ...
def align_vectors(out: _A, a: _A, b: _A, weights: _A | None = None) -> float:
    """One least-squares alignment problem: writes the rotation into `out` (1, 4) and
    returns the rssd."""

def mean(out: _A, q: _A, len: int, weights: _A | None = None) -> None: ...
