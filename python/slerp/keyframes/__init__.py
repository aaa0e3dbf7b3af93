"""Keyframe operations on the tracks of a document: summarize, resample, simplify.

These are what the ``slerp inspect``, ``slerp resample`` and ``slerp simplify`` commands do,
as functions on a :class:`slerp.io.Document` (read with :func:`slerp.io.read`). All
interpolation goes through :class:`slerp.Track` (one core call per array of query times),
obtained from each track with :meth:`slerp.io.RotationTrack.to_track`, glTF cubic splines
included.

>>> import numpy as np, slerp, slerp.io
>>> from slerp import keyframes
>>> t = np.linspace(0, 2, 41)
>>> keys = slerp.from_axis_angle([0, 0, 1], t)        # 1 rad/s about z for 2 s: 41 keys
>>> doc = slerp.io.Document([slerp.io.RotationTrack("spin", t, keys)], format="json")
>>> small, report = keyframes.simplify(doc, "0.1deg")  # a bare 0.1 is degrees too
>>> [(r.name, r.keys_before, r.keys_after, bool(r.max_error < 1e-12)) for r in report]
[('spin', 41, 2, True)]
>>> round(keyframes.summarize(small.tracks[0]).largest_step_deg, 6)   # 2 rad, one step
114.591559
>>> dense, _ = keyframes.resample(small, 10)
>>> len(dense.tracks[0])
21

Modules: :mod:`~slerp.keyframes.selection` (which tracks), :mod:`~slerp.keyframes.summaries`
(inspect), :mod:`~slerp.keyframes.resampling` and :mod:`~slerp.keyframes.simplification`,
each with its method described; :mod:`~slerp.keyframes.positions` (world joint positions
per frame, ``slerp positions``).
"""

from slerp.keyframes.conversion import ConvertResult, convert_to
from slerp.keyframes.positions import PositionsResult, frame_times, positions, positions_to
from slerp.keyframes.resampling import (
    MAX_SAMPLES,
    ResampledTrack,
    ResampleResult,
    resample,
    resample_times,
    resample_to,
)
from slerp.keyframes.selection import Progress, select
from slerp.keyframes.simplification import (
    ATTEMPTS,
    DENSE_CHECK,
    DENSE_LIMIT,
    DENSE_SAMPLES,
    SimplifiedTrack,
    SimplifyResult,
    output_refusal,
    simplify,
    simplify_keys,
    simplify_to,
)
from slerp.keyframes.summaries import (
    ClipSummary,
    DocumentSummary,
    JointSummary,
    SkeletonSummary,
    TrackSummary,
    summarize,
    summarize_document,
    summarize_skeleton,
)
from slerp.keyframes.world import (
    ChannelReduction,
    ClipSimplification,
    WorldSimplifyResult,
    clips_output_refusal,
    measure_clip,
    scale_clip,
    simplify_clip,
    simplify_clips_to,
)

__all__ = [
    "ATTEMPTS",
    "ChannelReduction",
    "ClipSimplification",
    "WorldSimplifyResult",
    "measure_clip",
    "scale_clip",
    "simplify_clip",
    "simplify_clips_to",
    "clips_output_refusal",
    "output_refusal",
    "DENSE_CHECK",
    "DENSE_LIMIT",
    "DENSE_SAMPLES",
    "MAX_SAMPLES",
    "ClipSummary",
    "ConvertResult",
    "DocumentSummary",
    "PositionsResult",
    "JointSummary",
    "Progress",
    "ResampleResult",
    "ResampledTrack",
    "SimplifiedTrack",
    "SimplifyResult",
    "SkeletonSummary",
    "TrackSummary",
    "convert_to",
    "frame_times",
    "positions",
    "positions_to",
    "resample",
    "resample_times",
    "resample_to",
    "select",
    "simplify",
    "simplify_keys",
    "simplify_to",
    "summarize",
    "summarize_document",
    "summarize_skeleton",
]
