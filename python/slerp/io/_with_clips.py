"""Clips back into a document: :func:`with_clips` (public as :func:`slerp.io.with_clips`).

The inverse of :attr:`slerp.io.Document.clips`: a copy of the document whose channels are
those of the given clips, so that a clip changed with the library (resampled, simplified,
edited) is written back with :func:`slerp.io.write` while everything else of the file stays
as it was, byte for byte.

Data flow: ``doc.clips`` → your code → ``with_clips(doc, clips)`` → a new
:class:`~slerp.io.Document` (the input is not changed) → :func:`slerp.io.write`, whose glTF
writer re-encodes only the channels that changed (:mod:`slerp.io._gltf_write`).

* **Matching.** Each clip replaces the document's clip of the same name (glTF: the
  animation's name; BVH: the file's stem; CSV / JSON: the ``animation`` value). A name the
  document does not have is an :class:`~slerp.errors.InvalidArgumentError` naming it and the
  document's clips, unless ``add=True``: then the clip is added as a new animation after the
  file's (a format of many clips with a skeleton — glTF, a JSON clip, a document of clips;
  its skeleton must be ``doc.skeleton``; glTF: new samplers and channels on the joints'
  nodes, in one new animation, their data appended to buffer 0, so every accessor, buffer
  view and byte of the file stays as it was). So a typo cannot silently duplicate an
  animation, adding is asked for by name. The clip's skeleton must be the document's clip's
  (same joint names, parents and rest transforms): ``with_clips`` writes channels, not
  skeletons.
* **Per channel** (joint, path) of a clip: a channel the document has is replaced (its track
  keeps its name, target and place in the file; a channel whose keys, interpolation and
  tangents are those of the file stays untouched); a channel the document does not have is
  added to the clip's animation (glTF: a new sampler and channel on the joint's node); a
  channel of the document that the clip no longer has is removed from the animation (glTF;
  a CSV / JSON track is left out; a BVH's channels are fixed, so a BVH joint must keep
  them: an error). Rotation channels keep their method (:class:`slerp.Channel` interpolation
  or :class:`slerp.Track` method; glTF stores LINEAR = ``"slerp"``, STEP and CUBICSPLINE with
  tangents, and refuses the others when written); translation and scale channels their
  interpolation and tangents.
* **BVH** holds samples on one evenly spaced frame grid: the clip is sampled on the grid of
  its key times (:func:`slerp.io._rig.frame_grid`: all keys on one grid from 0, or all but
  an end that a resample added less than a frame after the last grid time — then the grid
  runs one frame past it, holding the end pose as glTF's clamp does), so each frame is the
  clip at that time, exactly its key where it has one; the frame time follows the grid.
* **What a format cannot hold** is not dropped silently: a :class:`~slerp.io.FormatWarning`
  names the joint and path — BVH: scales, translation axes without a position channel (the
  joint's ``OFFSET`` holds) where they move; CSV / JSON: translations and scales. A document
  of a format that holds translations and scales (:attr:`Format.channels
  <slerp.io.formats.Format>`) but read from no file (made in code, e.g. ``Document(tracks=[],
  format="glb", skeleton=sk)``) keeps them as new channels, written as a clip table's are.
* **quantize** ``"int16"`` / ``"int8"`` (:data:`slerp.options.QUANTIZE`): the rotation
  channels of the given clips are written to glTF as normalised integers (SHORT / BYTE,
  ``normalized: true``, ``c = round(f · 32767)`` resp. ``127``: KHR_animation's allowed
  rotation storage; it matters only when the document is written as glTF); None keeps each
  channel's storage as the file has it (FLOAT for new channels). A CUBICSPLINE channel whose
  tangents leave [-1, 1] cannot be stored so: it is written as FLOAT, with a warning.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Iterable
from typing import Any

import numpy as np

from slerp.clip import Channel, Clip
from slerp.errors import InvalidArgumentError
from slerp.io import formats
from slerp.io._from_clips import same_skeleton
from slerp.io._gltf_read import GltfChannel
from slerp.io._gltf_source import GltfSource
from slerp.io._model import (
    Document,
    FormatWarning,
    PositionTrack,
    RotationTrack,
    Storage,
    VectorTrack,
    origin_in,
)
from slerp.io._rig import frame_grid
from slerp.io._tracks import _same
from slerp.options import QUANTIZE
from slerp.track import Track

__all__ = ["QUANTIZE_TYPES", "with_clips"]

#: The glTF componentType of each ``quantize`` option (normalised signed integers).
QUANTIZE_TYPES = {"int16": 5122, "int8": 5120}


def _rotation_parts(ch: Channel | Track) -> tuple[Any, ...]:
    """(times, keys, method, in-tangents, out-tangents, seq) of a clip's rotation channel."""
    if isinstance(ch, Track):
        if ch.placement not in (None, "third"):
            raise InvalidArgumentError(
                f"clips: a bezier channel with placement {ch.placement!r} cannot be stored (a "
                f"file's track declares its method only, and reads back with 'third'): "
                f"resample it first"
            )
        return (ch.times, ch.rotations, ch.method, ch.in_tangents, ch.out_tangents, ch._seq)
    m = "slerp" if ch.interpolation is None else ch.interpolation
    return ch.times, ch.values, m, ch.in_tangents, ch.out_tangents, None


def _vector_parts(ch: Channel) -> tuple[Any, ...]:
    m = "linear" if ch.interpolation is None else ch.interpolation
    return ch.times, ch.values, m, ch.in_tangents, ch.out_tangents


def _check_skeleton(mine: Any, given: Any, name: str) -> None:
    if not same_skeleton(mine, given):
        raise InvalidArgumentError(
            f"clips: clip {name!r} has another skeleton than the document's clip of that name "
            f"(joint names, parents or rest transforms differ); with_clips writes channels, "
            f"not skeletons"
        )


def _unique(base: str, taken: set[str]) -> str:
    name, k = base, 1
    while name in taken:
        k += 1
        name = f"{base}#{k}"
    taken.add(name)
    return name


class _Edit:
    """The channel lists of the new document, edited clip by clip."""

    def __init__(self, doc: Document, quantize: str | None) -> None:
        self.doc = doc
        self.quantize = quantize
        self.tracks: list[RotationTrack | None] = list(doc.tracks)
        self.vectors: list[VectorTrack | None] = list(doc.vectors)
        self.positions: list[PositionTrack] = list(doc.positions)
        self.dropped = list(doc.dropped_channels)
        self.notes: list[str] = []
        self.default = doc.path.stem if doc.path is not None else ""
        self.names = {t.name for t in doc.tracks}
        self.vnames = {v.name for v in doc.vectors}
        self.gltf = isinstance(doc.source, GltfSource)
        row = formats.find(doc.format)
        #: BVH: samples on one frame grid, each joint's channels fixed, no scale
        self.frames = row is not None and row.uniform_frames
        self.fixed = row is not None and row.fixed_channels
        #: the channel paths the document's format holds (tracks made in memory: rotations)
        self.held = frozenset({"rotation"}) if row is None else row.channels
        self.title = row.title if row is not None else doc.format
        self.grid_step: float | None = None  # BVH: the new frame time
        #: the animations of the new document: the document's, then those added (add=True)
        self.animations = list(doc.animations)

    def holds(self, path: str) -> bool:
        return path in self.held

    def anim_of(self, tr: Any) -> str:
        a = getattr(tr, "animation", None)
        return self.default if a is None else a

    def apply(self, clip: Clip) -> None:
        name = clip.name
        items: list[tuple[str, int, Any]] = []
        for kind, seq in (("tracks", self.tracks), ("vectors", self.vectors)):
            items += [(kind, i, t) for i, t in enumerate(seq) if t is not None]
        items += [("positions", i, p) for i, p in enumerate(self.positions)]
        items = [it for it in items if self.anim_of(it[2]) == name]
        flat = self.doc.skeleton is None or any(t.joint is None for _, _, t in items)

        def label(t: Any) -> str:
            j = t.joint
            return str((j or getattr(t, "target", "") or t.name) if flat else j)

        have: dict[tuple[str, str], tuple[str, int]] = {}
        for kind, i, t in items:
            path = "rotation" if kind == "tracks" else "translation"
            have[(label(t), t.path if kind == "vectors" else path)] = (kind, i)
        given = self.bvh_frames(clip) if self.frames else clip.channels
        for (joint, path), ch in given.items():
            if path == "rotation":
                self.rotation(clip, joint, ch, have.get((joint, path)))
            else:
                assert isinstance(ch, Channel)  # Clip refuses a Track on a vector path
                if self.fixed and path == "translation":
                    self.bvh_translation(clip, joint, ch, have.get((joint, path)))
                elif self.holds(path) and not self.fixed:
                    self.vector(clip, joint, path, ch, have.get((joint, path)))
                elif path == "scale" and not self.holds(path):
                    if np.any(ch.values != 1.0):
                        self.note(clip, joint, path, f"{self.title} has no scale")
                else:
                    held = " and ".join(sorted(self.held))
                    self.note(clip, joint, path, f"{self.title} holds {held} channels only")
        for key, (kind, i) in have.items():
            if key not in given:
                self.drop(clip, key, kind, i)

    def bvh_frames(self, clip: Clip) -> dict[tuple[str, str], Channel | Track]:
        """A BVH's channels are samples on one frame grid (:func:`slerp.io._rig.frame_grid`):
        the clip's channels sampled there (at a key time, the key itself)."""
        chans = clip.channels
        if not chans:
            return chans
        ts = np.unique(np.concatenate([np.asarray(c.times) for c in chans.values()]))
        step, n = frame_grid(ts, clip.name, self.doc.path)
        # the keys themselves where they hold every frame (the file's own times, bit for bit)
        past = abs(ts[-1] / step - (n - 1)) > 1e-3  # the grid runs one frame past the end
        base = ts[:-1] if past else ts
        if len(base) == (n - 1 if past else n):
            grid = np.append(base, base[-1] + step) if past else base
        else:
            grid = np.arange(n) * step
        pose = clip.sample(grid)
        sk = clip.skeleton
        out: dict[tuple[str, str], Channel | Track] = {}
        for joint, path in chans:
            j = sk.index(joint)
            if path == "rotation":
                old = next((t for t in self.tracks if t is not None and t.joint == joint), None)
                out[(joint, path)] = Channel(
                    grid, pose.rotations[:, j], old.method if old is not None else "slerp"
                )
            elif path == "translation":
                out[(joint, path)] = Channel(grid, pose.translations[:, j], "linear")
            else:
                out[(joint, path)] = Channel(grid, pose.scales[:, j], "linear")
        self.grid_step = step
        return out

    def note(self, clip: Clip, joint: str, path: str, why: str) -> None:
        self.notes.append(f"clip {clip.name!r}: {why}: the {path} of joint {joint!r} is dropped")

    def storage(self, old: Storage) -> Storage:
        """The glTF storage of a rotation channel of the given clips: ``quantize``'s, or
        ``old``."""
        if self.quantize is None:
            return old
        return Storage(QUANTIZE_TYPES[self.quantize], True, self.quantize)

    def rotation(
        self, clip: Clip, joint: str, ch: Channel | Track, at: tuple[str, int] | None
    ) -> None:
        times, q, method, a, b, seq = _rotation_parts(ch)
        if method != "cubicspline":
            a = b = None
        if at is not None:
            old = self.tracks[at[1]]
            assert old is not None
            same = (
                old.method == method
                and _same(old.times, times)
                and _same(old.rotations, q)
                and _same(old.in_tangents, a)
                and _same(old.out_tangents, b)
                and (seq is None or seq == old.seq)
            )
            if same and self.quantize is None:
                return
            storage = self.storage(old.storage)
            if same:
                self.tracks[at[1]] = dataclasses.replace(old, storage=storage)
                return
            self.tracks[at[1]] = dataclasses.replace(
                old,
                times=times,
                rotations=q,
                method=method,
                in_tangents=a,
                out_tangents=b,
                seq=seq if seq is not None else old.seq,
                non_unit_keys=0,
                max_norm_error=0.0,
                storage=storage,
            )
            return
        if self.fixed:
            self.note(clip, joint, "rotation", f"the {self.title} joint has no rotation channels")
            return
        origin = self.gltf_add(clip, joint) if self.gltf else None
        anim = None if clip.name == self.default and not self.gltf else clip.name
        base = f"{clip.name}/{joint}" if len(self.animations) > 1 else joint
        self.tracks.append(
            RotationTrack(
                _unique(base, self.names),
                times,
                q,
                method,
                target=joint,
                in_tangents=a,
                out_tangents=b,
                seq=seq,
                animation=anim,
                joint=None if self.flat_doc else joint,
                storage=self.storage(Storage()),
                origin=origin,
            )
        )

    @property
    def flat_doc(self) -> bool:
        return self.doc.skeleton is None

    def gltf_add(self, clip: Clip, joint: str) -> GltfChannel:
        """The place of a channel added to the clip's animation, on the joint's node."""
        src = self.doc.source
        assert isinstance(src, GltfSource)
        ai = self.animations.index(clip.name)
        node = src.joint_nodes[joint]
        if "matrix" in src.json["nodes"][node]:
            raise InvalidArgumentError(
                f"clips: clip {clip.name!r} animates joint {joint!r}, whose glTF node "
                f"(nodes[{node}]) has a matrix: glTF animates only nodes with translation, "
                f"rotation and scale"
            )
        return GltfChannel(src, ai, node)

    def vector(
        self, clip: Clip, joint: str, path: str, ch: Channel, at: tuple[str, int] | None
    ) -> None:
        times, v, interp, a, b = _vector_parts(ch)
        if interp != "cubicspline":
            a = b = None
        if at is not None:
            old = self.vectors[at[1]]
            assert old is not None
            same = (
                old.interpolation == interp
                and _same(old.times, times)
                and _same(old.values, v)
                and _same(old.in_tangents, a)
                and _same(old.out_tangents, b)
            )
            if not same:
                self.vectors[at[1]] = dataclasses.replace(
                    old,
                    times=times,
                    values=v,
                    interpolation=interp,
                    in_tangents=a,
                    out_tangents=b,
                )
            return
        base = f"{clip.name}/{joint}" if len(self.animations) > 1 else joint
        origin = self.gltf_add(clip, joint) if self.gltf else None
        self.vectors.append(
            VectorTrack(
                _unique(base + ("" if self.gltf else f".{path}"), self.vnames),
                np.array(times),
                np.array(v),
                path,
                interp,
                target=joint,
                in_tangents=a,
                out_tangents=b,
                animation=clip.name,
                joint=joint,
                origin=origin,
            )
        )

    def bvh_translation(
        self, clip: Clip, joint: str, ch: Channel, at: tuple[str, int] | None
    ) -> None:
        times, v, interp, _, _ = _vector_parts(ch)
        sk = self.doc.skeleton
        offset = sk.translations[sk.index(joint)]
        axes = (
            []
            if at is None
            else ["xyz".index(c[0].lower()) for c in self.positions[at[1]].channels]
        )
        size = max(1.0, float(np.max(np.abs(v))))
        moving = [
            "xyz"[k]
            for k in range(3)
            if k not in axes and np.any(np.abs(v[:, k] - offset[k]) > 1e-9 * size)
        ]
        if moving:
            why = f"the {self.title} joint has no position channels for axis " + ", ".join(moving)
            self.note(clip, joint, "translation", why + " (its OFFSET holds)")
        if at is None:
            return
        old = self.positions[at[1]]
        vals = np.ascontiguousarray(v[:, axes])
        if not (_same(old.times, times) and _same(old.values, vals)):
            self.positions[at[1]] = dataclasses.replace(old, times=np.array(times), values=vals)

    def drop(self, clip: Clip, key: tuple[str, str], kind: str, i: int) -> None:
        joint, path = key
        if kind == "positions" or self.fixed:
            raise InvalidArgumentError(
                f"clips: clip {clip.name!r} has no {path} channel for joint {joint!r}, which the "
                f"{self.title} holds; a {self.title} joint's channels are fixed: give the clip a "
                f"constant channel"
            )
        seq: list[Any] = self.tracks if kind == "tracks" else self.vectors
        t = seq[i]
        seq[i] = None
        o = origin_in(t, GltfChannel, self.doc.source)
        if self.gltf and o is not None and o.channel is not None:
            self.dropped.append((o.animation, o.channel))

    def frame_time(self) -> float | None:
        ft = self.doc.frame_time
        step = self.grid_step
        if step is None:
            return ft
        return ft if ft is not None and abs(step - ft) <= 1e-9 * ft else step


def _check_add(doc: Document, clip: Clip, current: dict[str, Clip]) -> None:
    """Whether ``clip`` can be added to ``doc`` as a new animation (``add=True``)."""
    row = formats.find(doc.format)
    if row is None or row.clips != "many" or not row.skeleton or doc.skeleton is None:
        title = doc.format if row is None else row.title
        raise InvalidArgumentError(
            f"clips: clip {clip.name!r} cannot be added: a {title} document holds "
            f"{'one clip' if row is not None and row.clips == 'one' else 'no skeleton'} "
            f"(its clips are {list(current)}); write the clips to their own file "
            f"(slerp.io.from_clips)"
        )
    if not clip.channels and not row.empty_clips:
        raise InvalidArgumentError(
            f"clips: clip {clip.name!r} has no channels, and a {row.title} animation needs one"
        )
    if not clip.name:
        raise InvalidArgumentError("clips: a clip added to a document needs a name")
    if not same_skeleton(doc.skeleton, clip.skeleton):
        sk, mine = clip.skeleton, doc.skeleton
        unknown = [n for n in sk.names if n not in set(mine.names)]
        what = (
            f"joints the document lacks: {unknown[:8]}"
            if unknown
            else ("joint names, parents or rest transforms differ")
        )
        raise InvalidArgumentError(
            f"clips: clip {clip.name!r}, to be added, has another skeleton than the document's "
            f"({what}); an added clip animates the file's own skeleton (doc.skeleton)"
        )


def with_clips(
    doc: Document,
    clips: Clip | Iterable[Clip],
    *,
    quantize: str | None = None,
    add: bool = False,
) -> Document:
    """A copy of ``doc`` whose channels are those of ``clips`` (see :mod:`slerp.io._with_clips`).

    Parameters
    ----------
    doc : Document
        What :func:`slerp.io.read` returned (it is not changed).
    clips : Clip or iterable of Clip
        Clips named as the document's clips (``doc.clips``); each replaces that clip's
        rotation, translation and scale channels. The document's other clips stay as they
        are.
    quantize : {None, "int16", "int8"}
        glTF storage of the given clips' rotation outputs: normalised integers, or (None) the
        file's own storage.
    add : bool
        A clip whose name the document has not is added as a new animation, after the
        file's (glTF: a new animation of the clip's channels on the joints' nodes, every
        other byte of the file kept; a JSON clip, a document of clips), instead of an
        error. Its skeleton must be the document's (``doc.skeleton``).

    Returns
    -------
    Document
        Written with :func:`slerp.io.write`: in its own format only the channels that changed
        are re-encoded, everything else is kept byte for byte.

    Raises
    ------
    InvalidArgumentError
        A clip whose name the document has not, two clips of one name, another skeleton, a
        BVH channel left out, a bad ``quantize``.
    TypeError
        ``clips`` holds something that is not a :class:`slerp.Clip`.

    Examples
    --------
    >>> import os, tempfile, numpy as np, slerp, slerp.io
    >>> d = tempfile.mkdtemp()
    >>> t = slerp.io.RotationTrack("hip", [0.0, 1.0], slerp.from_axis_angle([0, 0, 1], [0, 1]))
    >>> _ = slerp.io.write(os.path.join(d, "hip.glb"), [t])
    >>> doc = slerp.io.read(os.path.join(d, "hip.glb"))
    >>> [c.name for c in doc.clips]
    ['slerp']
    >>> dense = slerp.io.with_clips(doc, [doc.clips[0].resample(fps=4)], quantize="int16")
    >>> _ = slerp.io.write(os.path.join(d, "dense.glb"), dense)
    >>> back = slerp.io.read(os.path.join(d, "dense.glb")).tracks[0]
    >>> len(back), back.storage.component_type          # 5122: SHORT, normalised
    (5, 5122)
    >>> import shutil; shutil.rmtree(d)
    """
    if isinstance(doc, Clip):
        raise TypeError(
            "with_clips(doc, clips): doc must be a slerp.io.Document, got a slerp.Clip; make a "
            "document of clips with slerp.io.from_clips(clips)"
        )
    if not isinstance(doc, Document):
        raise TypeError(f"doc must be a slerp.io.Document, got {type(doc).__name__}")
    if not isinstance(add, bool):
        raise TypeError(f"add must be True or False, got {add!r}")
    given = [clips] if isinstance(clips, Clip) else list(clips)
    for k, c in enumerate(given):
        if not isinstance(c, Clip):
            raise TypeError(f"clips[{k}] must be a slerp.Clip, got {type(c).__name__}")
    if quantize is not None and quantize not in QUANTIZE:
        raise InvalidArgumentError(
            f"quantize must be None or one of {list(QUANTIZE)}, got {quantize!r}"
        )
    current: dict[str, Clip] = {}
    for c in doc.clips:
        current.setdefault(c.name, c)
    seen: set[str] = set()
    for c in given:
        if c.name in seen:
            raise InvalidArgumentError(f"clips: two clips are named {c.name!r}")
        seen.add(c.name)
        if c.name not in current:
            if not add:
                raise InvalidArgumentError(
                    f"clips: the document has no clip named {c.name!r}; its clips are "
                    f"{list(current)} (add=True adds it as a new animation)"
                )
            _check_add(doc, c, current)
            continue
        _check_skeleton(current[c.name].skeleton, c.skeleton, c.name)
    edit = _Edit(doc, quantize)
    for c in given:
        if c.name not in current:
            edit.animations.append(c.name)
    for c in given:
        edit.apply(c)
    for msg in edit.notes:
        warnings.warn(FormatWarning(msg), stacklevel=2)
    return dataclasses.replace(
        doc,
        tracks=[t for t in edit.tracks if t is not None],
        vectors=[v for v in edit.vectors if v is not None],
        positions=edit.positions,
        dropped_channels=edit.dropped,
        frame_time=edit.frame_time(),
        warnings=list(doc.warnings),
        animations=edit.animations,
    )
