"""Clips made in code into files: :func:`from_clips` (public as :func:`slerp.io.from_clips`)
and the check of what a format can hold (:func:`check_holds`).

``from_clips(clips)`` makes a :class:`~slerp.io.Document` of format ``"clips"`` (the row
:data:`slerp.io.formats.CLIPS`, which no file has): the clips' one skeleton and, per clip
and channel, a rotation track (:attr:`Document.tracks`) or a translation / scale track
(:attr:`Document.vectors`), every key, method and tangent as the clip holds it. Lengths are
metres, as glTF's (``bvh_unit`` converts them when written as BVH). :func:`slerp.io.write`
writes it to every format that holds its channels, through the writers that files read
from a clip table take (one node hierarchy and one animation per clip in glTF; one BVH /
npz / wide CSV per clip; one JSON clip).

What a format cannot hold is refused before anything is written (:func:`check_holds`, asked
by :func:`slerp.io.encode` of a document of clips), naming the clip, the joint and the
channel:

* a channel path the row does not hold (:attr:`Format.channels <slerp.io.formats.Format>`:
  CSV / JSON hold rotations only, BVH no scale; a scale channel that is 1 throughout is
  held by every format) — unless ``drop`` names the path (``drop=True``: every path), then
  the channel is left out and the write's :class:`~slerp.io.FormatWarning` says so;
* an interpolation the row cannot declare (rotations: ``Format.interpolations``;
  translations and scales: ``Format.vector_interpolations``) — a file of samples (BVH, npz,
  wide CSV) plays its frames linearly, so a STEP or CUBICSPLINE channel there would play
  otherwise than the clip between keys: resample the clip first (:meth:`slerp.Clip.resample`).
  Not dropped by ``drop``: leaving a channel out is not what the caller asked.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from slerp.clip import Channel, Clip
from slerp.errors import InvalidArgumentError
from slerp.io._model import Document, FormatError, RotationTrack, VectorTrack
from slerp.io.formats import Format
from slerp.options import CHANNEL_PATHS
from slerp.track import Track

__all__ = ["check_holds", "drop_paths", "from_clips", "same_skeleton", "tracks_of"]

#: The name a clip without a name gets in a document (a file's animation needs one).
UNNAMED = "clip"


def same_skeleton(a: Any, b: Any) -> bool:
    """Whether skeletons ``a`` and ``b`` are one: joint names, parents, rest transforms."""
    return a is b or (
        tuple(a.names) == tuple(b.names)
        and np.array_equal(a.parents, b.parents)
        and np.array_equal(a.translations, b.translations)
        and np.array_equal(a.rotations, b.rotations)
        and np.array_equal(a.scales, b.scales)
    )


def rotation_parts(ch: Channel | Track, where: str) -> tuple[Any, ...]:
    """(times, keys, method, in-tangents, out-tangents, seq) of a clip's rotation channel."""
    if isinstance(ch, Track):
        if ch.placement not in (None, "third"):
            raise InvalidArgumentError(
                f"{where}: a bezier channel with placement {ch.placement!r} cannot be stored (a "
                f"file's track declares its method only, and reads back with 'third'): "
                f"resample it first"
            )
        a, b = (ch.in_tangents, ch.out_tangents) if ch.method == "cubicspline" else (None, None)
        return (ch.times, ch.rotations, ch.method, a, b, ch._seq)
    m = "slerp" if ch.interpolation is None else ch.interpolation
    a, b = (ch.in_tangents, ch.out_tangents) if m == "cubicspline" else (None, None)
    return ch.times, ch.values, m, a, b, None


def vector_parts(ch: Channel) -> tuple[Any, ...]:
    """(times, values, interpolation, in-tangents, out-tangents) of a translation / scale."""
    m = "linear" if ch.interpolation is None else ch.interpolation
    a, b = (ch.in_tangents, ch.out_tangents) if m == "cubicspline" else (None, None)
    return ch.times, ch.values, m, a, b


def tracks_of(clip: Clip, name: str, prefix: bool) -> tuple[list[RotationTrack], list[VectorTrack]]:
    """The document tracks of ``clip``'s channels, in its animation ``name`` (track names
    ``<joint>``, or ``<clip>/<joint>`` with ``prefix``)."""
    tracks: list[RotationTrack] = []
    vectors: list[VectorTrack] = []
    for (joint, path), ch in clip.channels.items():
        base = f"{name}/{joint}" if prefix else joint
        where = f"clip {name!r}, joint {joint!r}, {path} channel"
        if path == "rotation":
            times, q, method, a, b, seq = rotation_parts(ch, where)
            tracks.append(
                RotationTrack(
                    base,
                    times,
                    q,
                    method,
                    target=joint,
                    in_tangents=a,
                    out_tangents=b,
                    seq=seq,
                    animation=name,
                    joint=joint,
                )
            )
        else:
            assert isinstance(ch, Channel)  # a Clip holds Tracks on rotations only
            times, v, interp, a, b = vector_parts(ch)
            vectors.append(
                VectorTrack(
                    f"{base}.{path}",
                    np.array(times),
                    np.array(v),
                    path,
                    interp,
                    target=joint,
                    in_tangents=a,
                    out_tangents=b,
                    animation=name,
                    joint=joint,
                )
            )
    return tracks, vectors


def from_clips(clips: Clip | Iterable[Clip]) -> Document:
    """A document of clips made in code, for :func:`slerp.io.write` (see
    :mod:`slerp.io._from_clips`).

    Parameters
    ----------
    clips : Clip or iterable of Clip
        One or more clips of one skeleton (equal joint names, parents and rest transforms),
        with distinct names; a clip without a name is called ``"clip"``. Every channel —
        rotation, translation, scale; any method, STEP and CUBICSPLINE included — is kept
        as the clip holds it. Lengths are metres.

    Returns
    -------
    Document
        Of format ``"clips"``: written to a format that holds its channels, or refused
        naming the clip, joint and channel that it cannot hold (``write(..., drop=)`` leaves
        such channel paths out, with a warning).

    Raises
    ------
    TypeError
        Something that is not a :class:`slerp.Clip`.
    InvalidArgumentError
        No clip, two clips of one name, clips of different skeletons.

    Examples
    --------
    >>> import os, tempfile, numpy as np, slerp, slerp.io
    >>> sk = slerp.Skeleton(["hip", "knee"], [-1, 0], [[0, 1, 0], [0, -0.5, 0]])
    >>> walk = slerp.Clip(sk, rotations={"knee": ([0, 1], slerp.from_axis_angle([1, 0, 0],
    ...                   [0, 1]))}, translations={"hip": ([0, 1], [[0, 1, 0], [0, 1, 2]])},
    ...                   name="walk")
    >>> d = tempfile.mkdtemp()
    >>> [p.name for p in slerp.io.write(os.path.join(d, "walk.glb"), slerp.io.from_clips(walk))]
    ['walk.glb']
    >>> back = slerp.io.read(os.path.join(d, "walk.glb")).clips[0]
    >>> back.name, sorted(back.channels)
    ('walk', [('hip', 'translation'), ('knee', 'rotation')])
    >>> try:
    ...     slerp.io.write(os.path.join(d, "walk.csv"), slerp.io.from_clips(walk))
    ... except slerp.io.FormatError as e:
    ...     print(e.detail.split(";")[0])
    clip 'walk', joint 'hip', translation channel: csv holds rotation channels only
    >>> import shutil; shutil.rmtree(d)
    """
    given = [clips] if isinstance(clips, Clip) else list(clips)
    for k, c in enumerate(given):
        if not isinstance(c, Clip):
            raise TypeError(f"clips[{k}] must be a slerp.Clip, got {type(c).__name__}")
    if not given:
        raise InvalidArgumentError("clips: no clip to make a document of")
    sk = given[0].skeleton
    names: list[str] = []
    for k, c in enumerate(given):
        name = c.name or UNNAMED
        if name in names:
            raise InvalidArgumentError(f"clips[{k}]: two clips are named {name!r}")
        names.append(name)
        if not same_skeleton(sk, c.skeleton):
            raise InvalidArgumentError(
                f"clips[{k}] ({name!r}) has another skeleton than clips[0] ({names[0]!r}): joint "
                f"names, parents or rest transforms differ; a document holds one skeleton"
            )
    tracks: list[RotationTrack] = []
    vectors: list[VectorTrack] = []
    for c, name in zip(given, names):
        t, v = tracks_of(c, name, len(given) > 1)
        tracks += t
        vectors += v
    return Document(tracks=tracks, format="clips", skeleton=sk, vectors=vectors, animations=names)


def drop_paths(drop: Any) -> frozenset[str]:
    """The channel paths ``drop`` allows a write to leave out (``True``: all, ``False``:
    none, or an iterable of paths)."""
    if drop is True:
        return frozenset(CHANNEL_PATHS)
    if drop is False or drop is None:
        return frozenset()
    if isinstance(drop, str):
        drop = [drop]
    try:
        paths = frozenset(drop)
    except TypeError:
        raise TypeError(
            f"drop must be True, False or channel paths ({list(CHANNEL_PATHS)}), got {drop!r}"
        ) from None
    bad = sorted(str(p) for p in paths - set(CHANNEL_PATHS))
    if bad:
        raise InvalidArgumentError(
            f"drop: unknown channel path(s) {bad}; the paths are {list(CHANNEL_PATHS)}"
        )
    return paths


def _identity(path: str, v: np.ndarray) -> bool:
    """A scale of 1 throughout (held by a format without scales)."""
    return path == "scale" and bool(np.all(v == 1.0))


def check_holds(doc: Document, fmt: Format, drop: frozenset[str], keepers: list[str]) -> None:
    """Refuse (a :class:`FormatError` naming clip, joint and channel) what ``fmt`` cannot hold
    of a document of clips: a channel path it does not hold (unless ``drop`` has the path), an
    interpolation it cannot declare. ``keepers``: the formats that hold every path (for the
    message)."""
    items: list[tuple[str, str, str, str, np.ndarray]] = []
    for t in doc.tracks:
        items.append((t.animation or "", t.joint or t.target, "rotation", t.method, t.rotations))
    for v in doc.vectors:
        items.append((v.animation or "", v.joint or v.target, v.path, v.interpolation, v.values))
    for clip, joint, path, interp, values in items:
        where = f"clip {clip!r}, joint {joint!r}, {path} channel"
        if not fmt.holds(path):
            if path in drop or _identity(path, values):
                continue
            held = ", ".join(sorted(fmt.channels))
            others = ", ".join(keepers[:2]) + (", ..." if len(keepers) > 2 else "")
            raise FormatError(
                f"{where}: {fmt.name} holds {held} channels only; drop={[path]} leaves them out "
                f"({others} hold them)"
            )
        allowed = fmt.interpolations if path == "rotation" else fmt.vector_interpolations
        if interp not in allowed:
            raise FormatError(
                f"{where}: {fmt.name} cannot hold interpolation {interp!r} (it holds "
                f"{', '.join(allowed)}); resample the clip first (Clip.resample)"
            )
