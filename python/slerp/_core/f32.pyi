"""The float32 kernels of ``slerp._core`` (``slerp._core.f64`` has the same for float64).

Arguments are C-contiguous arrays of this dtype, flattened to ``(n, core...)``: an input holds
``n`` items or one (broadcast); ``out`` holds ``n`` and is written. Errors name the argument
and the flat item index (the Python layer relocates it into the user's array).
"""

from typing import Literal, TypeAlias

import numpy as np
from numpy.typing import NDArray

from slerp.options import ForwardAxis, Path, TwistOrder

__all__ = [
    "align_vectors",
    "angle_between",
    "angular_chain",
    "as_axis_angle",
    "as_euler",
    "as_matrix",
    "as_rotvec",
    "bisect",
    "check_axes",
    "check_forward_axis",
    "check_frames",
    "check_seq",
    "check_unit",
    "dlb",
    "dot",
    "double",
    "dq_as_exp_coords",
    "dq_as_matrix",
    "dq_blend",
    "dq_check_unit",
    "dq_from_exp_coords",
    "dq_from_matrix",
    "dq_from_rt",
    "dq_multiply",
    "dq_power",
    "dq_to_rt",
    "dq_transform",
    "dq_unary",
    "frames_apply",
    "frames_as_exp_coords",
    "frames_multiply",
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
    "heading",
    "look_rotation",
    "mean",
    "remove_heading",
    "swing_twist",
    "two_bone_ik",
    "multiply",
    "nlerp",
    "power",
    "rotate",
    "scipy_as_matrix",
    "scipy_compose",
    "scipy_from_matrix",
    "sclerp",
    "slerp",
    "slerp_native",
    "slerp_nd",
    "unary",
    "unflip",
]

_A: TypeAlias = NDArray[np.float32]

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
def slerp_native(out: _A, q0: _A, q1: _A, t: _A, path: Path) -> None: ...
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
def two_bone_ik(upper: _A, lower: _A, root: _A, mid: _A, end: _A, target: _A, pole: _A) -> None: ...
def align_vectors(out: _A, a: _A, b: _A, weights: _A | None = None) -> float:
    """One least-squares alignment problem: writes the rotation into `out` (1, 4) and
    returns the rssd."""

def mean(out: _A, q: _A, len: int, weights: _A | None = None) -> None: ...
def swing_twist(swing: _A, twist: _A, q: _A, axis: _A, order: TwistOrder) -> None: ...
def heading(out: _A, q: _A, up: _A, forward: _A) -> None: ...
def remove_heading(out: _A, q: _A, up: _A, forward: _A) -> None: ...
def angular_chain(
    out_w: _A,
    out_a: _A | None,
    q: _A,
    w: _A,
    a: _A | None,
    parents: NDArray[np.int64],
    frame: Literal["world", "body"],
) -> None:
    """World or body angular rates of a hierarchy (`frames × J` items, frame major)."""

def dq_from_rt(out: _A, r: _A, t: _A) -> None: ...
def dq_to_rt(r: _A, t: _A, s: _A) -> None: ...
def dq_multiply(out: _A, a: _A, b: _A) -> None: ...
def dq_unary(op: Literal["conjugate", "normalize"], out: _A, s: _A) -> None: ...
def dq_check_unit(s: _A) -> None: ...
def dq_transform(out: _A, s: _A, x: _A, inverse: bool) -> None: ...
def dq_from_matrix(out: _A, m: _A) -> None: ...
def dq_as_matrix(out: _A, s: _A) -> None: ...
def dq_as_exp_coords(out: _A, s: _A) -> None: ...
def dq_from_exp_coords(out: _A, x: _A) -> None: ...
def dq_power(out: _A, s: _A, u: _A) -> None: ...
def sclerp(out: _A, s0: _A, s1: _A, t: _A, path: Path) -> None: ...
def dlb(out: _A, s0: _A, s1: _A, t: _A, path: Path) -> None: ...
def dq_blend(out: _A, s: _A, weights: _A, len: int) -> None: ...
def check_frames(m: _A) -> None:
    """Matrices `(n, d, d)` (d = 3 or 4) that are proper frames: positive determinant,
    and for d = 4 the last row exactly [0, 0, 0, 1]."""

def frames_multiply(out: _A, a: _A, b: _A) -> None: ...
def frames_apply(out: _A, m: _A, x: _A, inverse: bool) -> None: ...
def frames_as_exp_coords(out: _A, m: _A) -> None: ...
def scipy_as_matrix(out: _A, q: _A) -> None:
    """Rotation matrices (n, 3, 3) of unit quaternions, scipy's homogeneous form."""

def scipy_from_matrix(out: _A, m: _A) -> None:
    """Quaternions (scipy's sign) of the rotations nearest to matrices (n, 3, 3)."""

def scipy_compose(out: _A, p: _A, q: _A) -> None:
    """`normalize(p q)`."""
