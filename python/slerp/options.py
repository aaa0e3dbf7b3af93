"""The names of every option, in one place.

Each option that takes one of a fixed set of names (an interpolation method, an extrapolation
rule, a path, a Bézier placement, ...) is named here once, twice over: as a ``Literal`` type
for type checkers (``mypy --strict`` and pyright reject ``Track(..., "sqad")``) and as a tuple
for run-time checks, the CLI's choices and the docs. The Rust core parses the same names; a
test checks that the core's parsers accept exactly these tuples, so the two cannot drift.

>>> from slerp.options import EXTRAPOLATE
>>> EXTRAPOLATE
('error', 'clamp', 'extend', 'cycle')
"""

from __future__ import annotations

from typing import Literal, get_args

__all__ = [
    "ANGLE_UNITS",
    "ARITHMETICS",
    "Arithmetic",
    "EXTRAPOLATE",
    "FORMATS",
    "LENGTH_UNITS",
    "FORWARD_AXES",
    "METHODS",
    "PATHS",
    "PLACEMENTS",
    "QUANTIZE",
    "SAMPLE_BY",
    "SEND",
    "SIMPLIFY_METHODS",
    "EULER_SEQS",
    "AXES_SEQS",
    "AxesSeq",
    "EulerSeq",
    "Extrapolate",
    "ForwardAxis",
    "Method",
    "Path",
    "Placement",
    "SampleBy",
    "Send",
    "SimplifyMethod",
    "TEXT_FORMATS",
    "AngleUnit",
    "Format",
    "LengthUnit",
    "TextFormat",
    "VECTOR_INTERPOLATIONS",
    "CHANNEL_PATHS",
    "BVH_UNITS",
    "BvhUnit",
    "VectorInterpolation",
    "ChannelPath",
    "Quantize",
    "POSITIONS_FORMATS",
    "PositionsFormat",
    "TWIST_ORDERS",
    "TwistOrder",
    "TRACK_FRAMES",
    "TrackFrame",
    "CLIP_FRAMES",
    "ClipFrame",
    "ADDITIVE_CONVENTIONS",
    "AdditiveConvention",
]

#: How a :class:`slerp.Track` interpolates between keys.
Method = Literal[
    "step",
    "nlerp",
    "slerp",
    "squad",
    "bezier",
    "lin_euler",
    "lin_mat",
    "cubicspline",
    "rotation_spline",
]
#: What a track does outside its keys' time range.
Extrapolate = Literal["error", "clamp", "extend", "cycle"]
#: Which of the two arcs between q0 and q1 an interpolator takes.
Path = Literal["short", "oriented"]
#: The arithmetic :func:`slerp.slerp` computes in: ``"float64"`` whatever the storage (the
#: default, float32 rounded once), or ``"storage"``: the inputs' own dtype (float32 natively).
Arithmetic = Literal["float64", "storage"]
#: Where spherical Bézier control points sit along the tangent.
Placement = Literal["third", "literal"]
#: How :meth:`slerp.Track.sample` spreads frames.
SampleBy = Literal["time", "angle"]
#: Which body axis :func:`slerp.look_rotation` turns towards ``forward`` (``"-z"``: cameras in
#: glTF, three.js and OpenGL; ``"+z"``: glTF models).
ForwardAxis = Literal["-z", "+z"]
#: A sequence of three Euler axes (:func:`slerp.as_euler`, :func:`slerp.lin_euler`, a
#: ``"lin_euler"`` track): upper case intrinsic (about the moving axes), lower case extrinsic,
#: no axis next to itself; proper (``"ZXZ"``) and Tait–Bryan (``"ZYX"``) sequences.
EulerSeq = Literal[
    "XYX",
    "XYZ",
    "XZX",
    "XZY",
    "YXY",
    "YXZ",
    "YZX",
    "YZY",
    "ZXY",
    "ZXZ",
    "ZYX",
    "ZYZ",
    "xyx",
    "xyz",
    "xzx",
    "xzy",
    "yxy",
    "yxz",
    "yzx",
    "yzy",
    "zxy",
    "zxz",
    "zyx",
    "zyz",
]
#: One to three Euler axes (:func:`slerp.from_euler`), with the same rules.
AxesSeq = Literal[
    "X",
    "Y",
    "Z",
    "x",
    "y",
    "z",
    "XY",
    "XZ",
    "YX",
    "YZ",
    "ZX",
    "ZY",
    "xy",
    "xz",
    "yx",
    "yz",
    "zx",
    "zy",
    "XYX",
    "XYZ",
    "XZX",
    "XZY",
    "YXY",
    "YXZ",
    "YZX",
    "YZY",
    "ZXY",
    "ZXZ",
    "ZYX",
    "ZYZ",
    "xyx",
    "xyz",
    "xzx",
    "xzy",
    "yxy",
    "yxz",
    "yzx",
    "yzy",
    "zxy",
    "zxz",
    "zyx",
    "zyz",
]
#: The methods key reduction (simplify) can target.
SimplifyMethod = Literal["slerp", "squad", "bezier", "nlerp", "step"]

#: The built-in file formats of :mod:`slerp.io`, as a type (the extension decides unless
#: ``format=`` says): rotation tracks (``"csv"``, ``"json"``), files with skeletons (glTF,
#: BVH), and the clip tables for data work (``"csv-wide"``: one row per frame;
#: ``"json-clip"``: clips with their hierarchy; ``"npz"``: numpy arrays). What each holds,
#: its extensions, reader and writer are its row of the format table,
#: :mod:`slerp.io.formats` (a test checks that its built-in rows are these names, in this
#: order); :data:`slerp.io.FORMATS` lists the table's rows, a format registered at run time
#: included.
Format = Literal["gltf", "glb", "bvh", "csv", "json", "csv-wide", "json-clip", "npz"]
#: The formats that are one self-contained text file (what ``slerp interpolate`` prints): the
#: built-in rows with ``text`` of :mod:`slerp.io.formats` (:data:`slerp.io.TEXT_FORMATS`).
TextFormat = Literal["csv", "json"]
#: How :func:`slerp.batch.run` sends files to a Dask cluster: as paths on a file system the
#: workers share, or as their bytes (outputs come back as bytes too).
Send = Literal["paths", "bytes"]
#: Units of an angle tolerance (:func:`slerp.parse_tolerance`; a bare number is degrees).
AngleUnit = Literal["deg", "°", "rad"]
#: Units of a length tolerance (:func:`slerp.parse_tolerance`).
LengthUnit = Literal["m", "cm", "mm"]

METHODS: tuple[Method, ...] = get_args(Method)
EXTRAPOLATE: tuple[Extrapolate, ...] = get_args(Extrapolate)
PATHS: tuple[Path, ...] = get_args(Path)
ARITHMETICS: tuple[Arithmetic, ...] = get_args(Arithmetic)
PLACEMENTS: tuple[Placement, ...] = get_args(Placement)
SAMPLE_BY: tuple[SampleBy, ...] = get_args(SampleBy)
SIMPLIFY_METHODS: tuple[SimplifyMethod, ...] = get_args(SimplifyMethod)
FORMATS: tuple[Format, ...] = get_args(Format)
TEXT_FORMATS: tuple[TextFormat, ...] = get_args(TextFormat)
ANGLE_UNITS: tuple[AngleUnit, ...] = get_args(AngleUnit)
LENGTH_UNITS: tuple[LengthUnit, ...] = get_args(LengthUnit)
FORWARD_AXES: tuple[ForwardAxis, ...] = get_args(ForwardAxis)
EULER_SEQS: tuple[EulerSeq, ...] = get_args(EulerSeq)
AXES_SEQS: tuple[AxesSeq, ...] = get_args(AxesSeq)

#: How a translation or scale channel of a :class:`slerp.Clip` interpolates (glTF's sampler
#: interpolations STEP, LINEAR, CUBICSPLINE).
VectorInterpolation = Literal["step", "linear", "cubicspline"]
#: The animated paths of a joint.
ChannelPath = Literal["rotation", "translation", "scale"]

#: The named length units of a BVH file (its unit is not in the file): centimetres (what most
#: exporters write, the default), metres, inches; a number instead is metres per BVH unit.
BvhUnit = Literal["cm", "m", "in"]

VECTOR_INTERPOLATIONS: tuple[VectorInterpolation, ...] = get_args(VectorInterpolation)
BVH_UNITS: tuple[BvhUnit, ...] = get_args(BvhUnit)
CHANNEL_PATHS: tuple[ChannelPath, ...] = get_args(ChannelPath)
SEND: tuple[Send, ...] = get_args(Send)

#: How :func:`slerp.io.with_clips` may store rotation outputs in a glTF: as normalised 16- or
#: 8-bit signed integers (SHORT / BYTE, ``normalized: true``).
Quantize = Literal["int16", "int8"]
QUANTIZE: tuple[Quantize, ...] = get_args(Quantize)
#: The storage codecs of whole glTF buffer views (``compress=``, ``--compress``).
Compression = Literal["meshopt"]
COMPRESSIONS: tuple[Compression, ...] = get_args(Compression)
#: The formats ``slerp positions`` writes (world joint positions per frame), by extension.
PositionsFormat = Literal["csv", "json", "npz"]
POSITIONS_FORMATS: tuple[PositionsFormat, ...] = get_args(PositionsFormat)

#: The order of the two factors of :func:`slerp.swing_twist`: ``q = swing ⊗ twist`` (the twist
#: acts first, in the body) or ``q = twist ⊗ swing``.
TwistOrder = Literal["swing_twist", "twist_swing"]
TWIST_ORDERS: tuple[TwistOrder, ...] = get_args(TwistOrder)
#: The frame of :meth:`slerp.Track.angular_velocity`: the space (fixed) frame, ``ω = 2 q̇ q*``,
#: or the body frame, ``R(q)ᵀ ω = 2 q* q̇`` (scipy's ``RotationSpline(t, 1)``).
TrackFrame = Literal["space", "body"]
TRACK_FRAMES: tuple[TrackFrame, ...] = get_args(TrackFrame)
#: The frame of a clip's joint rates (:func:`slerp.edit.angular_velocity`): the parent's
#: coordinates (the local rotation's space frame), the world's, or the joint's own (body).
ClipFrame = Literal["parent", "world", "body"]
CLIP_FRAMES: tuple[ClipFrame, ...] = get_args(ClipFrame)
#: How an additive clip stores its deltas (:func:`slerp.edit.make_additive`): slerp's
#: ``ref⁻¹ · q`` applied as ``base · delta^w``, or three.js's ``makeClipAdditive``.
AdditiveConvention = Literal["slerp", "threejs"]
ADDITIVE_CONVENTIONS: tuple[AdditiveConvention, ...] = get_args(AdditiveConvention)
#: the layouts of the 6D rotation representation (``slerp.as_6d``, ``slerp.from_6d``)
SixDLayout = Literal["columns", "rows", "interleaved"]
SIXD_LAYOUTS: tuple[SixDLayout, ...] = ("columns", "rows", "interleaved")
