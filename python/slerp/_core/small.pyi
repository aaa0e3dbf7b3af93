"""The small-call fast path (ARCHITECTURE.md): the everyday calls on one quaternion (or one
batch shape) without the Python layer's broadcasting machinery.

Each function takes the user's arguments as they came and returns the float64 result (a numpy
scalar for a 0-d one), or None when they are anything but exact float64 numpy arrays
(aligned, C-contiguous, one batch shape) or lists / tuples of Python numbers of the core
shape, with options of the exact types and valid values: the caller then runs the general
path. Core errors are raised as the general path's, before relocation. Where a function
takes ``cls`` (the scipy façade's ``Rotation``), the result is a new instance of it (no
``__init__``) holding the quaternions as its ``_quat``.
"""

from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "as_euler",
    "dq1",
    "dq2",
    "dq_from_rt",
    "dq_pair",
    "dq_transform",
    "frames1",
    "frames2",
    "from_euler",
    "from_matrix",
    "from_rotvec",
    "pair",
    "quat1",
    "quat2",
    "rotate",
    "scipy_approx_equal",
    "scipy_as_euler",
    "scipy_from_matrix",
]

def quat2(op: Literal[0, 1, 2, 3], p: object, q: object, cls: type | None = None) -> Any | None:
    """``multiply`` (0), ``dot`` (1), ``angle_between`` (2), scipy's composition
    ``normalize(p q)`` (3)."""

def quat1(
    op: Literal[0, 1, 2, 3, 4, 5, 6], q: object, flag: object, cls: type | None = None
) -> Any | None:
    """``conjugate`` (0), ``inverse`` (1), ``normalize`` (2), ``magnitude`` (3),
    ``as_matrix`` (4, ``flag`` homogeneous), ``as_rotvec`` (5, ``flag`` degrees), scipy's
    homogeneous-form ``as_matrix`` (6)."""

def as_euler(q: object, seq: object, degrees: object) -> NDArray[np.float64] | None: ...
def from_euler(
    seq: object, angles: object, degrees: object, cls: type | None = None
) -> Any | None: ...
def from_matrix(m: object) -> NDArray[np.float64] | None: ...
def from_rotvec(v: object, degrees: object, cls: type | None = None) -> Any | None: ...
def rotate(q: object, v: object, inverse: object) -> NDArray[np.float64] | None: ...
def scipy_approx_equal(p: object, q: object, tol: object) -> NDArray[np.bool_] | None:
    """``angle(p, q) < tol`` of one batch shape (at most 4096 items; shape (1,) for one
    pair), ``tol`` a float."""

def scipy_as_euler(
    q: object, seq: object, degrees: object
) -> tuple[NDArray[np.float64], bool] | None:
    """``as_euler``, and whether any middle angle is within scipy's 1e-7 rad of gimbal
    lock."""

def scipy_from_matrix(m: object, cls: type | None = None) -> Any | None:
    """scipy's ``from_matrix`` of (..., 3, 3): scipy's sign, a non-positive determinant
    refused."""

def pair(
    op: Literal[0, 1], q0: object, q1: object, t: object, short: bool
) -> NDArray[np.float64] | None:
    """``slerp`` (0) / ``nlerp`` (1) on the short or the oriented path."""

def dq2(op: Literal[0], a: object, b: object) -> NDArray[Any] | None:
    """``dq_multiply`` (0) of dual quaternions (..., 8)."""

def dq1(op: Literal[0, 1, 2, 3, 4], s: object) -> Any | None:
    """``dq_inverse`` (0), ``dq_normalize`` (1), ``dq_as_matrix`` (2), ``dq_as_exp_coords``
    (3), ``dq_as_rt`` (4, a tuple) of dual quaternions (..., 8)."""

def dq_from_rt(q: object, t: object) -> NDArray[Any] | None: ...
def dq_transform(s: object, x: object, inverse: object) -> NDArray[Any] | None: ...
def dq_pair(
    op: Literal[0, 1], s0: object, s1: object, t: object, short: bool
) -> NDArray[Any] | None:
    """``sclerp`` (0) / ``dlb`` (1), on the short path or (``short`` false) the oriented one."""

def frames1(op: Literal[0, 1], m: object) -> NDArray[Any] | None:
    """``dq_from_matrix`` (0), the scipy façade's ``frames_as_exp_coords`` (1) of 4×4
    homogeneous matrices (..., 4, 4)."""

def frames2(
    op: Literal[0, 1], a: object, b: object, inverse: object, cls: type | None = None
) -> Any | None:
    """The scipy façade's ``frames_multiply(a, b)`` (0) and ``frames_apply(a, b, inverse)``
    (1) of matrices ``a`` (..., 4, 4) and matrices or vectors ``b``."""
