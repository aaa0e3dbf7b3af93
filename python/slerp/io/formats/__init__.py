"""The format table: one row (:class:`Format`) per file format, saying how a file of it is
recognised, read and written, and what it can hold.

Everything that depends on a format asks its row — :func:`slerp.io.read` and
:func:`slerp.io.write` dispatch through it, :mod:`slerp.keyframes` and the command line ask
what a format holds (``fmt.holds("translation")``, ``fmt.skeleton``, ``fmt.clips == "many"``,
``fmt.uniform_frames``, ...) and never compare a format's name, and every list of formats or
extensions (:data:`slerp.io.FORMATS`, :data:`slerp.io.EXTENSIONS`, the folders' file patterns,
the command line's choices) is a view of the table.

>>> import slerp.io
>>> from slerp.io import formats
>>> g = formats.get("glb")
>>> g.family, g.extensions, g.holds("scale"), g.clips, g.interpolations
('gltf', ('.glb',), True, 'many', ('slerp', 'step', 'cubicspline'))
>>> formats.for_path("walk.bvh").uniform_frames, formats.get("csv").holds("translation")
(True, False)
>>> formats.names()[:5], formats.readable_extensions()
(('gltf', 'glb', 'bvh', 'csv', 'json'), ('.gltf', '.glb', '.bvh', '.csv', '.json', '.npz'))

A new format is one module (its reader and writer) plus one row given to :func:`register`
(see ARCHITECTURE.md, "How to add a format"). The built-in rows are the families'
(:mod:`slerp.io.formats.gltf`, :mod:`~slerp.io.formats.bvh`, :mod:`~slerp.io.formats.tracks`,
:mod:`~slerp.io.formats.clip_tables`), registered when :mod:`slerp.io` is imported.

Recognising a file: by its extension (the row that owns it), unless ``format=`` names the
row; a row with a ``sniff`` claims a file of an extension it shares with another row by its
content (a ``.csv`` whose header is a wide table's is ``"csv-wide"``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from slerp.errors import InvalidArgumentError
from slerp.io._model import Document, FormatError, RotationTrack, as_path
from slerp.io._units import DEFAULT_BVH_UNIT
from slerp.options import CHANNEL_PATHS, METHODS, VECTOR_INTERPOLATIONS

__all__ = [
    "CLIPS",
    "Format",
    "WriteOptions",
    "extension_of",
    "find",
    "for_path",
    "get",
    "holding",
    "holds",
    "names",
    "owners",
    "readable_extensions",
    "register",
    "rows",
    "same_family",
    "sniffed",
]

#: ``read(path, data)``: the document of a file's bytes (its problems: :class:`FormatError`).
Reader = Callable[[Path, bytes], Document]
#: ``write(doc, out, options)``: the files (path, bytes) that hold ``doc`` written at ``out``.
Writer = Callable[[Document, Path, "WriteOptions"], list[tuple[Path, bytes]]]
#: ``dropped(doc, to)``: what a document of this format loses written as another family's
#: format ``to``, one sentence per kind of data (each becomes a :class:`FormatWarning`).
Dropped = Callable[[Document, "Format"], list[str]]


@dataclass(frozen=True)
class WriteOptions:
    """The options of one write (:func:`slerp.io.write`'s keywords), as a writer gets them;
    ``protect`` holds the files the write must not replace (the document's inputs)."""

    tracks: list[RotationTrack] | None = None
    euler: str | None = None
    degrees: bool = True
    bvh_unit: Any = DEFAULT_BVH_UNIT
    clip: str | None = None
    world: bool = False
    protect: frozenset[Path] = frozenset()
    compress: str | None = None
    compress_bits: int = 16
    fps: float | None = None


@dataclass(frozen=True)
class Format:
    """One row of the format table.

    Attributes
    ----------
    name : str
        The format's name (``format=``, ``--format``), lower case: ``"glb"``.
    family : str
        Formats of one family read and write one model: a document written to its own family
        keeps what it does not model (:func:`same_family`; glTF and GLB are one).
    title : str
        How messages name it (``"glTF"``, ``"BVH"``).
    extensions : tuple of str
        Its file extensions, lower case with the dot; a written file gets the first.
    read, write : callable
        The reader ``read(path, data) -> Document`` and the writer ``write(doc, out, options)
        -> [(path, bytes), ...]`` (every file a write makes; ``options`` a
        :class:`WriteOptions`); ``write`` None for a format that is only read.
    description : str
        One line for the help and the docs.
    sniff : callable, optional
        ``sniff(data) -> bool``: claims a file of an extension this row shares with the
        extension's owner by its content (a wide CSV's header); ``None``: the row owns its
        extensions.
    channels : frozenset of str
        The channel paths it holds: ``"rotation"``, ``"translation"``, ``"scale"``.
    skeleton : bool
        It holds a joint hierarchy with rest transforms.
    clips : {"one", "many"}
        How many clips (animations) one file holds.
    interpolations : tuple of str
        The rotation methods (slerp's names) a file can declare.
    vector_interpolations : tuple of str
        The translation / scale interpolations (``"step"``, ``"linear"``, ``"cubicspline"``)
        a file can declare (a format of sampled frames holds ``"linear"`` only: it plays
        its samples linearly).
    method_recorded : bool
        A file records each track's method (else tracks read back as ``interpolations[0]``,
        whatever was written: CSV).
    uniform_frames : bool
        It holds samples on one evenly spaced frame grid from time 0 only (BVH).
    shared_times : bool
        All channels of a clip share one time grid (the clip's key times): it cannot hold
        keys chosen per channel.
    fixed_channels : bool
        Its joints have a fixed set of channels (BVH's ``CHANNELS``): a write changes their
        values, never adds or removes one.
    codecs : tuple of str
        The storage of rotation keys it allows (``"float32"``, the normalised integers
        ``"int16"``, ``"int8"``, ``"uint16"``, ``"uint8"``; ``"float64"`` for shortest
        round-trip decimals or arrays; ``"decimal"`` for a fixed number of decimals).
    compressions : tuple of str
        The storage codecs of whole buffers a write can apply (``compress=``, the command
        line's ``--compress``): glTF's ``"meshopt"`` (``EXT_meshopt_compression``).
    keeps : str
        What a document read from it keeps untouched when written back to its family.
    text : bool
        One self-contained text file: :func:`slerp.io.dumps` writes it.
    metres : bool
        Its lengths are metres (else the file's own unit, ``bvh_unit``).
    selects_tracks : bool
        Its writer writes exactly the rotation tracks it is given (``tracks=``), also in its
        own family; in the other formats a document keeps its other channels.
    empty_clips : bool
        It can hold a clip without channels.
    world_columns : bool
        ``write(world=True)`` adds each joint's world positions.
    with_clips : bool
        :func:`slerp.io.with_clips` puts a clip's every channel (rotation, translation, scale)
        back into a document read from it, each channel with its own keys (glTF; the others
        take their rotation tracks, or samples on their frame grid).
    skeleton_only : bool
        A file of it holds a skeleton and its clips and nothing else (no meshes or skins
        bound to its joints): clips with a skeleton of their own (a mirrored asymmetric rest)
        can replace the file's whole content, written as a document of clips, losing nothing.
    companions : bool
        A file of it may refer to other files (a glTF's buffers and images), which a reader
        reads beside it and a copy of it must carry along.
    dropped : callable, optional
        What a document of this format loses written as another family's format (e.g. the
        glTF channels slerp carries untouched), for the warnings of :func:`slerp.io.write`.
    read_rig : callable, optional
        ``read_rig(path, data) -> Document``: the file's skeleton and clip names without
        decoding its animations (a document with no tracks whose write carries the file's
        animations untouched): what adding a clip to a character needs
        (:func:`slerp.retarget.retarget_to`). ``None``: :attr:`read` reads the whole file.
    """

    name: str
    family: str
    title: str
    extensions: tuple[str, ...]
    read: Reader
    write: Writer | None
    description: str
    sniff: Callable[[bytes], bool] | None = None
    channels: frozenset[str] = frozenset({"rotation"})
    skeleton: bool = False
    clips: Literal["one", "many"] = "many"
    interpolations: tuple[str, ...] = ("slerp",)
    vector_interpolations: tuple[str, ...] = ("linear",)
    method_recorded: bool = True
    uniform_frames: bool = False
    shared_times: bool = False
    fixed_channels: bool = False
    codecs: tuple[str, ...] = ("float64",)
    compressions: tuple[str, ...] = ()
    keeps: str = ""
    text: bool = False
    metres: bool = True
    selects_tracks: bool = False
    empty_clips: bool = True
    world_columns: bool = False
    with_clips: bool = False
    companions: bool = False
    skeleton_only: bool = False
    dropped: Dropped | None = field(default=None, compare=False)
    read_rig: Reader | None = field(default=None, compare=False)

    def holds(self, path: str) -> bool:
        """Whether it holds channels of ``path`` (``"rotation"``, ``"translation"``,
        ``"scale"``)."""
        return path in self.channels


_ROWS: dict[str, Format] = {}


def _not_a_file(path: Path, data: bytes) -> Document:
    raise FormatError("a document of clips is made in memory (slerp.io.from_clips), not read", path)


#: What a document made of clips in memory holds (:func:`slerp.io.from_clips`, its format
#: ``"clips"``): a skeleton and its clips, every channel, every method, lengths in metres (as
#: glTF). Not a row of the table (no file is of it): :func:`find` answers it for ``"clips"``.
CLIPS = Format(
    name="clips",
    family="clips",
    title="clips",
    extensions=(".clips",),
    read=_not_a_file,
    write=None,
    description="a skeleton and its clips, made in memory",
    channels=frozenset(CHANNEL_PATHS),
    skeleton=True,
    clips="many",
    interpolations=METHODS,
    vector_interpolations=VECTOR_INTERPOLATIONS,
    codecs=("float64",),
    with_clips=True,
    skeleton_only=True,
)
#: The names of documents made in memory: ``"tracks"`` (rotation tracks, no row) and
#: ``"clips"``.
_IN_MEMORY: dict[str, Format] = {"clips": CLIPS}
_IN_MEMORY_NAMES = ("tracks", "clips")


def _check_row(row: Format) -> None:
    def bad(what: str) -> InvalidArgumentError:
        return InvalidArgumentError(f"format row {row.name!r}: {what}")

    if not isinstance(row, Format):
        raise TypeError(f"register takes a slerp.io.formats.Format, got {type(row).__name__}")
    if not row.name or row.name != row.name.strip().lower() or row.name.startswith("."):
        raise bad("the name must be non-empty lower case, without a leading dot")
    if row.name in _ROWS:
        raise bad("a format of this name is registered already")
    if row.name in _IN_MEMORY_NAMES:
        raise bad(f"{row.name!r} names documents made in memory")
    if not row.extensions:
        raise bad("it needs at least one extension")
    for e in row.extensions:
        if not (e.startswith(".") and len(e) > 1 and e == e.lower() and "/" not in e):
            raise bad(f"extension {e!r} must be lower case and start with a dot")
        owner = owners().get(e)
        if row.sniff is None and owner is not None:
            raise bad(
                f"extension {e!r} belongs to {owner.name!r}; a row that shares an extension "
                f"needs a sniff (a test of the content)"
            )
    unknown = set(row.channels) - set(CHANNEL_PATHS)
    if "rotation" not in row.channels or unknown:
        raise bad(f"channels must hold 'rotation' and be among {list(CHANNEL_PATHS)}")
    if row.clips not in ("one", "many"):
        raise bad(f"clips must be 'one' or 'many', got {row.clips!r}")
    if not row.interpolations or set(row.interpolations) - set(METHODS):
        raise bad(f"interpolations must be among {list(METHODS)}")
    if not row.vector_interpolations or set(row.vector_interpolations) - set(VECTOR_INTERPOLATIONS):
        raise bad(f"vector_interpolations must be among {list(VECTOR_INTERPOLATIONS)}")
    if not callable(row.read) or not (row.write is None or callable(row.write)):
        raise bad("read (and write, unless None) must be callables")


def register(row: Format) -> Format:
    """Add ``row`` to the table (its name and extensions then work everywhere: :func:`read
    <slerp.io.read>`, :func:`write <slerp.io.write>`, folders, the command line when imported
    after this).

    Raises
    ------
    InvalidArgumentError
        The name is taken or malformed, an extension is malformed or owned by another row
        (without a ``sniff``), or a capability is out of range.
    """
    _check_row(row)
    _ROWS[row.name] = row
    return row


def rows() -> tuple[Format, ...]:
    """Every row, in the order registered."""
    return tuple(_ROWS.values())


def names() -> tuple[str, ...]:
    """The names of the formats, in the order registered."""
    return tuple(_ROWS)


def find(name: str) -> Format | None:
    """The row named ``name``; for ``"clips"`` (a document made of clips in memory,
    :func:`slerp.io.from_clips`) :data:`CLIPS`; None for another name (``"tracks"``, rotation
    tracks made in memory)."""
    row = _ROWS.get(name)
    return _IN_MEMORY.get(name) if row is None else row


def get(name: Any) -> Format:
    """The row named ``name`` (case and a leading dot ignored).

    Raises
    ------
    FormatError
        No format has that name (the message lists them).
    """
    f = str(name).lower().lstrip(".")
    row = _ROWS.get(f)
    if row is None:
        raise FormatError(f"unknown format {name!r}; the formats are {', '.join(names())}")
    return row


def owners() -> dict[str, Format]:
    """Each extension and the row that owns it (the first without a ``sniff`` that has it)."""
    out: dict[str, Format] = {}
    for row in _ROWS.values():
        if row.sniff is None:
            for e in row.extensions:
                out.setdefault(e, row)
    return out


def readable_extensions() -> tuple[str, ...]:
    """Every extension a readable row has, once each, in the order registered."""
    return tuple(dict.fromkeys(e for r in _ROWS.values() for e in r.extensions))


def for_path(path: Any, format: str | None = None) -> Format:
    """The row for ``path``: ``format``'s if given, else the owner of its extension.

    Raises
    ------
    FormatError
        An unknown ``format``, or an extension no row has.
    """
    p = as_path(path)
    if format is not None:
        return get(format)
    row = owners().get(p.suffix.lower())
    if row is None:
        raise FormatError(
            f"cannot tell the format from the extension {p.suffix!r}; use one of "
            f"{', '.join(owners())} or name the format ({', '.join(names())})",
            p,
        )
    return row


def sniffed(path: Any, data: bytes) -> Format:
    """The row of a file called ``path`` holding ``data``: a row with its extension whose
    ``sniff`` claims the content, else the extension's owner (:func:`for_path`)."""
    ext = as_path(path).suffix.lower()
    for row in _ROWS.values():
        if row.sniff is not None and ext in row.extensions and row.sniff(data):
            return row
    return for_path(path)


def extension_of(name: str) -> str:
    """The extension a file of format ``name`` gets (``"csv-wide"`` → ``".csv"``)."""
    return get(name).extensions[0]


def same_family(a: str, b: str) -> bool:
    """Whether formats ``a`` and ``b`` (names) are one family (a document read as ``a`` and
    written as ``b`` keeps what it does not model)."""
    if a == b:
        return True
    ra, rb = _ROWS.get(a), _ROWS.get(b)
    return ra is not None and rb is not None and ra.family == rb.family


def holds(name: str, path: str) -> bool:
    """Whether format ``name`` holds channels of ``path`` (``"translation"`` ...)."""
    return get(name).holds(path)


def holding(paths: Iterable[str]) -> tuple[Format, ...]:
    """The rows that hold every channel path of ``paths``."""
    want = set(paths)
    return tuple(r for r in _ROWS.values() if want <= r.channels)
