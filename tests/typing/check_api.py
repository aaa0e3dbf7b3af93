"""Checked by ``mypy --strict`` (``make lint``), never run: the public signatures as a user's
type checker sees them.

Valid calls must pass; each misspelt option or wrong type is on a line with
``# type: ignore[<code>]``, and ``warn_unused_ignores`` (part of ``--strict``) turns an
ignore that is not needed (the call passed) into an error. ``assert_type`` pins the result
dtypes: float32 in, float32 out; anything else, float64.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from typing_extensions import assert_type

import slerp
from slerp.options import Extrapolate, Method

F64 = NDArray[np.float64]
F32 = NDArray[np.float32]

q64: F64 = np.array([0.0, 0.0, 0.0, 1.0])
q32: F32 = np.array([0.0, 0.0, 0.0, 1.0], dtype=np.float32)
v64: F64 = np.array([1.0, 0.0, 0.0])
m64: F64 = np.eye(3)
lst = [0.0, 0.0, 0.0, 1.0]

# --- results: float64 for lists and float64 arrays, float32 for float32 arrays ---------------
assert_type(slerp.slerp(q64, q64, 0.5), F64)
assert_type(slerp.slerp(lst, lst, [0.0, 0.5]), F64)
assert_type(slerp.slerp(q32, q32, 0.5), F32)
assert_type(slerp.nlerp(q32, q32, 0.5, "oriented"), F32)
assert_type(slerp.lerp(q64, q64, 0.25), F64)
assert_type(slerp.multiply(q32, q32), F32)
assert_type(slerp.multiply(q32, q64), F64)
assert_type(slerp.multiply(lst, q64), F64)
assert_type(slerp.conjugate(q32), F32)
assert_type(slerp.inverse(lst), F64)
assert_type(slerp.normalize(q64), F64)
assert_type(slerp.power(q32, 0.5), F32)
assert_type(slerp.unflip(q64[None]), F64)
assert_type(slerp.as_matrix(q64), F64)
assert_type(slerp.as_matrix(q32, homogeneous=True), F32)
assert_type(slerp.from_matrix(m64), F64)
assert_type(slerp.as_rotvec(q64, degrees=True), F64)
assert_type(slerp.from_rotvec(v64), F64)
assert_type(slerp.as_euler(q64, "ZYX", degrees=True), F64)
assert_type(slerp.from_euler("z", 90, degrees=True), F64)
assert_type(slerp.from_axis_angle(v64, 1.0), F64)
assert_type(slerp.lin_mat(m64, m64, 0.5), F64)
assert_type(slerp.slerp_nd(v64, v64, 0.5), F64)
axis, angle = slerp.as_axis_angle(q64)
assert_type(axis, F64)
d: np.float64 | F64 = slerp.dot(q64, q64)
a: np.float32 | F32 = slerp.angle_between(q32, q32)

# --- options are literals ----------------------------------------------------------------------
slerp.slerp(q64, q64, 0.5, path="oriented")
slerp.slerp(q64, q64, 0.5, path="shortest")  # type: ignore[call-overload]
slerp.nlerp(q64, q64, 0.5, "long")  # type: ignore[call-overload]
slerp.Track([0.0, 1.0], [lst, lst], "squad", extrapolate="cycle")
slerp.Track([0.0, 1.0], [lst, lst], "bezier", placement="literal")
slerp.Track([0.0, 1.0], [lst, lst], "squad", tension=0.5, continuity=[0.0, 0.1], bias=-1)
s_out, s_in = slerp.squad_controls([lst, lst], tension=0.5)
slerp.Track([0.0, 1.0], [lst, lst], "sqad")  # type: ignore[arg-type]
slerp.Track([0.0, 1.0], [lst, lst], extrapolate="wrap")  # type: ignore[arg-type]
slerp.Track([0.0, 1.0], [lst, lst], "bezier", placement="thirds")  # type: ignore[arg-type]
slerp.Track.from_euler([0, 1], "ZYX", [[0, 0, 0], [90, 0, 0]], True, "lin_euler")
slerp.Track.from_euler([0, 1], "ZYX", [[0, 0, 0]], True, "linear")  # type: ignore[arg-type]
slerp.Track.from_matrix([0, 1], [m64, m64], extrapolate="extend")
slerp.Track.from_matrix([0, 1], [m64, m64], extrapolate="repeat")  # type: ignore[arg-type]
track = slerp.Track([0.0, 1.0], [lst, lst])
track.sample(5, by="angle")
track.sample(5, by="distance")  # type: ignore[arg-type]
slerp.look_rotation(v64, forward_axis="+z")
slerp.look_rotation(v64, forward_axis="z")  # type: ignore[call-overload]

# an option held in a variable: a str is refused, a variable of the Literal type passes


def from_user(name: str) -> None:
    slerp.Track([0.0, 1.0], [lst, lst], name)  # type: ignore[arg-type]


method: Method = "squad"
extrapolate: Extrapolate = "clamp"
slerp.Track([0.0, 1.0], [lst, lst], method, extrapolate=extrapolate)

# --- wrong types ---------------------------------------------------------------------------------
slerp.slerp(q64, q64, 0.5, out=q32)  # type: ignore[arg-type]
slerp.as_matrix(q64, homogeneous="yes")  # type: ignore[call-overload]

# --- Euler sequences: three axes for as_euler / lin_euler, one to three for from_euler
slerp.as_euler(q64, "zxz")
slerp.from_euler("zx", [0.1, 0.2])
slerp.lin_euler(v64, v64, 0.5, "XYZ")
slerp.as_euler(q64, "XYZX")  # type: ignore[call-overload]
slerp.as_euler(q64, "ZZY")  # type: ignore[call-overload]
slerp.from_euler("zxY", v64)  # type: ignore[call-overload]
slerp.as_euler(q64, "z")  # type: ignore[call-overload]

# --- vectors ---------------------------------------------------------------------------------
assert_type(slerp.rotate(q64, v64), F64)
assert_type(slerp.rotate(q32, np.zeros(3, dtype=np.float32), inverse=True), F32)
assert_type(slerp.from_two_vectors(v64, [0.0, 1.0, 0.0]), F64)
assert_type(slerp.look_rotation([0.0, 0.0, -1.0]), F64)
qs = np.stack([q64, q64])
assert_type(slerp.mean(qs, axis=0), F64)
assert_type(slerp.random(3, rng=7), F64)
rot, rssd = slerp.align_vectors([v64], [v64])
assert_type(rot, F64)
assert_type(rssd, float)
slerp.rotate(q64, v64, inverse="yes")  # type: ignore[call-overload]

# --- names loaded on first use (PEP 562): the type checkers see them as the real ones --------
sk = slerp.Skeleton(["hip"], [-1])
assert_type(sk, slerp.Skeleton)
clip = slerp.Clip(sk, {"hip": slerp.Channel([0.0, 1.0], np.stack([q64, q64]))})
assert_type(clip, slerp.Clip)
slerp.blend(clip.sample([0.5]), clip.sample([0.5]), 0.5)
assert_type(slerp.parse_tolerance("1cm"), slerp.Tolerance)
small, result = slerp.simplify_clip(clip, 0.01)
assert_type(small, slerp.Clip)
assert_type(result, slerp.ClipSimplification)
slerp.simplify_clip("walk.glb", 0.01)  # type: ignore[arg-type]
_ = slerp.Skeleton(["hip"], [-1]).no_such_attribute  # type: ignore[attr-defined]
