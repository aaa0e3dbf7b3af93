"""BVH (Biovision hierarchical motion capture) reading and writing.

Reading: the ``HIERARCHY`` (one or more ``ROOT``s, ``JOINT``s, ``End Site``s, each joint's
``OFFSET`` and ``CHANNELS``), then ``MOTION``: ``Frames:``, ``Frame Time:`` and one row of
numbers per frame. Each joint with three rotation channels gives one rotation track, named
after the joint, at times ``i · frame_time``; position channels (the root translation) are
kept as :class:`~slerp.io.PositionTrack`\\ s. CRLF line endings are fine; a ``Frames:`` count
that disagrees with the rows present gives a :class:`~slerp.io.FormatWarning` and the rows
are used (the count never sizes an allocation). A row with the wrong number of values, a
value that is not an ASCII number, a non-finite value, a joint with one or two rotation
channels, joints nested more than :data:`MAX_DEPTH` levels are errors naming the line.

**Channel order.** A joint's rotation channels, in file order, are its *intrinsic* Euler
sequence in slerp's (scipy's) naming: ``CHANNELS 3 Zrotation Xrotation Yrotation`` means
``R = R_z(a₁) · R_x(a₂) · R_y(a₃)`` acting on column vectors (child → parent), which is
``slerp.from_euler("ZXY", [a₁, a₂, a₃], degrees=True)``. Orders may differ between the joints of
one file; each track's ``seq`` says its joint's order.

Writing a document read from a BVH keeps its text: the hierarchy lines, each joint's channel
order, the position channels, and — for a joint whose track did not change — the very tokens
of its values, so a round trip without change is byte-identical. A changed joint's angles are
written in its own order (or the ``euler=`` order asked for), unwrapped so they do not jump by
whole turns between frames, with up to 6 decimals. New frames (a new frame grid: every track,
and the positions, must then share it, uniform from time 0) are rows joined by the file's
separator and line ending. A document from another format becomes a BVH whose ``ROOT`` is the
one track, or a ``ROOT root`` with no channels holding one joint per track, all offsets 0.
BVH frames start at 0 s and a file holds one clip: tracks that start later, or that come
from several animations, are written with a :class:`~slerp.io.FormatWarning` naming what is
dropped; a frame time that is not positive is refused.
"""

from __future__ import annotations

import codecs
import itertools
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import numpy as np

from slerp.convert import from_euler
from slerp.io._checks import check_tracks
from slerp.io._euler import continuous_euler, is_tait_bryan
from slerp.io._files import parse_float, parse_int
from slerp.io._model import (
    Document,
    FormatError,
    FormatWarning,
    HierarchyJoint,
    PositionTrack,
    RotationTrack,
    origin_in,
    unique_names,
)
from slerp.options import AxesSeq
from slerp.skeleton import Skeleton

_TOKEN = re.compile(r"\S+")
#: a character that a plain ASCII number or whitespace does not have (then each value is
#: checked with :func:`slerp.io._files.parse_float`, which refuses ``1_000`` and ``١٠``)
_NOT_PLAIN = re.compile(r"[^0-9eE+\-. \t]")
#: joints nested deeper than this are refused (real skeletons have about 30 levels)
MAX_DEPTH = 256


@dataclass
class Joint:
    name: str
    parent: int | None
    channels: list[str]
    col: int  # first column of this joint in the rows
    channels_line: int  # 0-based line index of its CHANNELS line (-1: none)
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def rotation_cols(self) -> list[int]:
        return [self.col + k for k, c in enumerate(self.channels) if c.lower().endswith("rotation")]

    def position_cols(self) -> list[int]:
        return [
            self.col + k for k, c in enumerate(self.channels) if not c.lower().endswith("rotation")
        ]

    def seq(self) -> str:
        return "".join(c[0].upper() for c in self.channels if c.lower().endswith("rotation"))


@dataclass
class BvhSource:
    path: Path
    raw: bytes
    lines: list[str]
    eol: str
    final_eol: bool
    joints: list[Joint]
    n_channels: int
    frames_line: int
    frame_time_line: int
    row_lines: list[int]  # 0-based line indices of the frame rows
    values: np.ndarray
    frame_time: float
    sep: str
    decimals: int | None = None
    bom: bytes = b""  # the file's byte-order mark, written back
    codec: str = "utf-8"  # its encoding, written back


def _fmt(x: float, decimals: int | None = None) -> str:
    """A value as the file writes them: ``decimals`` fixed decimals (the file's own), or up
    to 6 decimals with trailing zeros dropped."""
    if decimals is not None:
        s = f"{x:.{decimals}f}"
        return s[1:] if s.startswith("-") and not s.strip("-0.") else s
    s = f"{x:.6f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _decimals(lines: list[str], row_lines: list[int]) -> int | None:
    """The number of decimals the file writes (the most in its first rows), or None (then
    up to 6) when it writes fewer than 4."""
    d = 0
    for li in row_lines[:10]:
        for tok in lines[li].split():
            if "." in tok and "e" not in tok.lower():
                d = max(d, len(tok) - tok.index(".") - 1)
    return d if 4 <= d <= 9 else None


def bvh_name(name: str, space: str = " ") -> str:
    """``name`` as a BVH line holds it and the reader gives it back: whitespace (line breaks
    included) as one ``space``, a ``{`` on its own as ``_`` (it would open the joint), text
    that is not valid UTF-8 (a lone surrogate) escaped as ``\\ud800``, nothing as ``joint``."""
    text = name.encode("utf-8", "backslashreplace").decode("utf-8")
    return space.join("_" if t == "{" else t for t in text.split()) or "joint"


def check_depth(
    parents: np.ndarray,
    names: list[str] | tuple[str, ...],
    end_sites: set[int] | None = None,
    path: object = None,
) -> None:
    """Refuse (before anything is written) a skeleton whose joints nest deeper than
    :data:`MAX_DEPTH` levels, which the BVH reader refuses (``end_sites``: leaves written as
    End Sites, which do not count)."""
    depth: dict[int, int] = {}
    for j in range(len(parents)):
        if end_sites and j in end_sites:
            continue
        chain = []
        k = j
        while k >= 0 and k not in depth:
            chain.append(k)
            k = int(parents[k])
        d = depth.get(k, 0)
        for c in reversed(chain):
            d += 1
            depth[c] = d
        if depth[j] > MAX_DEPTH:
            raise FormatError(
                f"BVH holds joints nested at most {MAX_DEPTH} levels deep (slerp's limit for a "
                f"BVH skeleton): joint {names[j]!r} is {depth[j]} levels deep; write glTF, "
                f"json-clip, csv-wide or npz instead",
                path,
            )


def _fmt_time(x: float) -> str:
    return f"{x:.10g}"


def _decode(path: Path, data: bytes) -> tuple[str, bytes, str]:
    """The text of a BVH, the byte-order mark it starts with and the codec that wrote it
    (used to write it back the same way): UTF-8 (with or without a BOM), UTF-16 or UTF-32
    with a BOM, UTF-16 without one (recognised by its NUL bytes), else Latin-1 (one
    character per byte: every byte kept). Other NUL bytes are refused."""
    boms = (
        (codecs.BOM_UTF32_LE, "utf-32-le"),
        (codecs.BOM_UTF32_BE, "utf-32-be"),
        (codecs.BOM_UTF8, "utf-8"),
        (codecs.BOM_UTF16_LE, "utf-16-le"),
        (codecs.BOM_UTF16_BE, "utf-16-be"),
    )
    bom, codec = b"", ""
    for b, c in boms:
        if data.startswith(b):
            bom, codec = b, c
            break
    body = data[len(bom) :]
    if codec == "utf-8" and b"\0" in body:
        raise FormatError(
            f"not a text file: byte {body.index(0) + len(bom)} is NUL (a BVH is text)", path
        )
    if not codec and b"\0" in body:
        head = body[:4096]
        even, odd = head[0::2], head[1::2]
        if len(head) >= 2 and not odd.strip(b"\0") and b"\0" not in even:
            codec = "utf-16-le"  # ASCII text, each character followed by a NUL byte
        elif len(head) >= 2 and not even.strip(b"\0") and b"\0" not in odd:
            codec = "utf-16-be"
        else:
            raise FormatError(
                f"not a text file: byte {body.index(0) + len(bom)} is NUL (a BVH is text: "
                f"UTF-8, UTF-16 or Latin-1)",
                path,
            )
    if codec:
        try:
            text = body.decode(codec)
        except UnicodeDecodeError as e:
            raise FormatError(
                f"not {codec.upper()} text (byte {e.start + len(bom)}: {e.reason})", path
            ) from None
        if "\0" in text:
            raise FormatError(
                f"not a text file: character {text.index(chr(0))} of the {codec.upper()} text "
                f"is NUL (a BVH is text)",
                path,
            )
        return text, bom, codec
    try:
        return body.decode("utf-8"), b"", "utf-8"
    except UnicodeDecodeError:
        return body.decode("latin-1"), b"", "latin-1"


def parse(path: Path, data: bytes) -> tuple[Document, BvhSource]:
    text, bom, codec = _decode(path, data)
    eol = "\r\n" if "\r\n" in text else "\n"
    lines = text.splitlines()
    final_eol = text.endswith(("\n", "\r"))

    def err(msg: str, line: int | None) -> FormatError:
        return FormatError(msg, path, None if line is None else line + 1)

    # --- hierarchy --------------------------------------------------------------------------
    # tokenised once: the tokens and the line of each (linear in the text, whatever its lines)
    toks: list[str] = []
    tline: list[int] = []
    motion_line = None
    for li, ln in enumerate(lines):
        parts = ln.split()
        if parts and parts[0].upper() == "MOTION":
            motion_line = li
            break
        toks.extend(parts)
        tline.extend(itertools.repeat(li, len(parts)))
    if not toks or toks[0].upper() != "HIERARCHY":
        raise err("a BVH file starts with HIERARCHY", 0)
    if motion_line is None:
        inline = next((k for k, t in enumerate(toks) if t.upper() == "MOTION"), None)
        if inline is not None:
            raise err(
                "MOTION must begin a line of its own, followed by the 'Frames:' and 'Frame "
                "Time:' lines and one line per frame",
                tline[inline],
            )
        raise err("no MOTION section (the file is truncated?)", len(lines) - 1)
    joints: list[Joint] = []
    layout: list[tuple[str, int, tuple[float, ...] | None]] = []  # joints and End Sites, in order
    pos = 1
    col = 0

    def need(kw: str) -> tuple[str, int]:
        nonlocal pos
        if pos >= len(toks):
            raise err(f"expected {kw!r}, the hierarchy ends", motion_line)
        t = toks[pos]
        if t.upper() != kw.upper():
            raise err(f"expected {kw!r}, found {t!r}", tline[pos])
        pos += 1
        return t, tline[pos - 1]

    def numbers(n: int, what: str, line: int) -> list[float]:
        nonlocal pos
        out = []
        for _ in range(n):
            if pos >= len(toks):
                raise err(f"{what}: expected {n} numbers", line)
            try:
                out.append(parse_float(toks[pos]))
            except ValueError:
                raise err(f"{what}: {toks[pos]!r} is not a number", tline[pos]) from None
            pos += 1
        return out

    def joint(parent: int | None, depth: int = 1) -> None:
        nonlocal pos, col
        kw, li = toks[pos], tline[pos]
        if depth > MAX_DEPTH:
            raise err(
                f"joints nested deeper than {MAX_DEPTH} levels (slerp's limit for a skeleton)", li
            )
        pos += 1
        # the name: the rest of the keyword's line, up to its '{' (names may hold spaces)
        first = pos
        while pos < len(toks) and tline[pos] == li and toks[pos] != "{":
            pos += 1
        name = " ".join(toks[first:pos])
        if not name:
            raise err(f"{kw} without a name", li)
        need("{")
        _, oli = need("OFFSET")
        offset = numbers(3, "OFFSET", oli)
        channels: list[str] = []
        cli = -1
        if pos < len(toks) and toks[pos].upper() == "CHANNELS":
            cli = tline[pos]
            pos += 1
            try:
                n = parse_int(toks[pos])
            except (ValueError, IndexError):
                raise err("CHANNELS must be followed by a count", cli) from None
            pos += 1
            channels = toks[pos : pos + n]
            if len(channels) != n or any(t != cli for t in tline[pos : pos + n]):
                raise err(f"CHANNELS {n} lists {len(channels)} channels", cli)
            pos += n
            for c in channels:
                if c.lower() not in {f"{a}{k}" for a in "xyz" for k in ("rotation", "position")}:
                    raise err(f"unknown channel {c!r} of joint {name!r}", cli)
        me = len(joints)
        joints.append(Joint(name, parent, channels, col, cli, (offset[0], offset[1], offset[2])))
        layout.append(("joint", me, None))
        col += len(channels)
        rot = [c for c in channels if c.lower().endswith("rotation")]
        if rot and (len(rot) != 3 or len({c[0].lower() for c in rot}) != 3):
            raise err(
                f"joint {name!r} has rotation channels {rot}; slerp reads joints with 0 or 3 "
                f"(X, Y and Z, in any order)",
                cli,
            )
        while True:
            if pos >= len(toks):
                raise err(f"joint {name!r} is not closed by '}}'", motion_line)
            t = toks[pos].upper()
            if t == "}":
                pos += 1
                return
            if t == "JOINT":
                joint(me, depth + 1)
            elif t == "END":
                pos += 2  # End Site
                need("{")
                _, oli = need("OFFSET")
                layout.append(("end", me, tuple(numbers(3, "OFFSET", oli))))
                need("}")
            else:
                raise err(f"unexpected {toks[pos]!r} in joint {name!r}", tline[pos])

    while pos < len(toks):
        if toks[pos].upper() != "ROOT":
            raise err(f"expected ROOT, found {toks[pos]!r}", tline[pos])
        joint(None)
    if not joints:
        raise err("the hierarchy has no ROOT", 0)

    # --- motion -----------------------------------------------------------------------------
    li = motion_line + 1
    while li < len(lines) and not lines[li].strip():
        li += 1
    m = re.match(r"\s*Frames\s*:\s*(\S+)\s*$", lines[li]) if li < len(lines) else None
    if not m:
        raise err("expected 'Frames: N' after MOTION", min(li, len(lines) - 1))
    try:
        declared = parse_int(m.group(1))
    except ValueError:
        raise err(f"'Frames:' needs a whole number, got {m.group(1)!r}", li) from None
    frames_line = li
    li += 1
    m = re.match(r"\s*Frame\s+Time\s*:\s*(\S+)\s*$", lines[li]) if li < len(lines) else None
    if not m:
        raise err("expected 'Frame Time: seconds' after 'Frames:'", min(li, len(lines) - 1))
    try:
        ft = parse_float(m.group(1))
    except ValueError:
        raise err(f"'Frame Time:' needs a number, got {m.group(1)!r}", li) from None
    if not np.isfinite(ft) or ft <= 0:
        raise err(f"'Frame Time:' must be positive, got {m.group(1)}", li)
    frame_time_line = li
    row_lines = [k for k in range(li + 1, len(lines)) if lines[k].strip()]
    nch = col
    rows: list[list[str]] = []
    for k in row_lines:
        parts = lines[k].split()
        if len(parts) != nch:
            raise err(
                f"frame {len(rows)} has {len(parts)} values, the hierarchy declares {nch} "
                f"channels" + (" (truncated?)" if k == row_lines[-1] else ""),
                k,
            )
        rows.append(parts)
    if not rows:
        raise err("no frame rows after 'Frame Time:'", frame_time_line)
    if any(_NOT_PLAIN.search(lines[k]) for k in row_lines):
        for k, parts in zip(row_lines, rows):
            for c, p in enumerate(parts):
                try:
                    parse_float(p)
                except ValueError:
                    raise err(
                        f"value {c + 1} ({_channel_name(joints, c)}) is {p!r}, not a number", k
                    ) from None
    try:
        values = np.array(rows, dtype=np.float64)
    except ValueError:  # plain characters, yet not a number ("1e", "+-1"): find it
        for k, parts in zip(row_lines, rows):
            for c, p in enumerate(parts):
                try:
                    float(p)
                except ValueError:
                    raise err(
                        f"value {c + 1} ({_channel_name(joints, c)}) is {p!r}, not a number", k
                    ) from None
        raise  # pragma: no cover - numpy and float agree on what a number is
    fin = np.isfinite(values)
    if not fin.all():
        r, c = map(int, np.argwhere(~fin)[0])
        raise err(
            f"value {c + 1} ({_channel_name(joints, c)}) of frame {r} is {rows[r][c]} (not finite)",
            row_lines[r],
        )
    doc_warnings = []
    if declared != len(rows):
        msg = (
            f"{path}:{frames_line + 1}: 'Frames: {declared}' but {len(rows)} frame rows follow; "
            f"using the {len(rows)} rows"
        )
        warnings.warn(FormatWarning(msg), stacklevel=3)
        doc_warnings.append(msg)
    first = lines[row_lines[0]].strip()
    sep = "\t" if "\t" in first and " " not in first else " "
    src = BvhSource(
        path,
        data,
        lines,
        eol,
        final_eol,
        joints,
        nch,
        frames_line,
        frame_time_line,
        row_lines,
        values,
        ft,
        sep,
        _decimals(lines, row_lines),
        bom,
        codec,
    )
    times = np.arange(len(rows), dtype=np.float64) * ft
    tracks, positions = [], []
    names = unique_names([j.name for j in joints])
    skeleton = _skeleton(path, joints, names, layout)
    for ji, (j, name) in enumerate(zip(joints, names)):
        rc = j.rotation_cols()
        if rc:
            seq = j.seq()
            # the channels were checked (x/y/z rotation) as the hierarchy was read, and
            # from_euler checks the sequence again at run time
            q = from_euler(cast(AxesSeq, seq), values[:, rc], degrees=True)
            tr = RotationTrack(
                name=name,
                times=times,
                rotations=q,
                method="slerp",
                target=j.name,
                seq=seq,
                joint=name,
                origin=HierarchyJoint(src, ji),
            )
            tr._remember()
            tracks.append(tr)
        pc = j.position_cols()
        if pc:
            pt = PositionTrack(
                name=name,
                times=times,
                values=values[:, pc],
                channels=tuple(j.channels[c - j.col] for c in pc),
                joint=name,
                origin=HierarchyJoint(src, ji),
            )
            pt._remember()
            positions.append(pt)
    doc = Document(
        tracks=tracks,
        format="bvh",
        path=path,
        frame_time=ft,
        positions=positions,
        warnings=doc_warnings,
        source=src,
        skeleton=skeleton,
    )
    return doc, src


def _skeleton(
    path: Path,
    joints: list[Joint],
    names: list[str],
    layout: list[tuple[str, int, tuple[float, ...] | None]],
) -> Skeleton:
    """The BVH hierarchy as a :class:`slerp.Skeleton`, in file order: each joint with its
    ``OFFSET`` as rest translation, each End Site a leaf joint named ``<parent>_end`` (``_2``,
    ``_3`` … where that name is taken)."""
    taken = set(names)
    sk_names: list[str] = []
    parents: list[int] = []
    offsets: list[tuple[float, ...]] = []
    where: dict[int, int] = {}
    for kind, ji, end_off in layout:
        if kind == "joint":
            j = joints[ji]
            where[ji] = len(sk_names)
            sk_names.append(names[ji])
            parents.append(-1 if j.parent is None else where[j.parent])
            offsets.append(j.offset)
            continue
        base = f"{names[ji]}_end"
        cand, k = base, 1
        while cand in taken:
            k += 1
            cand = f"{base}_{k}"
        taken.add(cand)
        sk_names.append(cand)
        parents.append(where[ji])
        assert end_off is not None  # an End Site's entry carries its OFFSET
        offsets.append(end_off)
    off = np.array(offsets, dtype=np.float64)
    bad = ~np.isfinite(off).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise FormatError(f"the OFFSET of {sk_names[k]!r} is not finite ({off[k].tolist()})", path)
    return Skeleton(sk_names, np.array(parents, dtype=np.int64), off)


def _channel_name(joints: list[Joint], c: int) -> str:
    for j in joints:
        if j.col <= c < j.col + len(j.channels):
            return f"{j.name} {j.channels[c - j.col]}"
    return "?"  # pragma: no cover


def _grid(doc: Document, tracks: list[RotationTrack], positions: list[PositionTrack]) -> np.ndarray:
    items = [(t.name, t.times) for t in tracks] + [
        (p.name + " positions", p.times) for p in positions
    ]
    if not items:
        raise FormatError("nothing to write: a BVH needs at least one rotation track")
    n0, t0 = items[0]
    for n, t in items[1:]:
        if t.shape != t0.shape or not np.array_equal(t, t0):
            raise FormatError(
                f"BVH tracks share one frame grid, but {n0!r} has {len(t0)} keys in "
                f"[{t0[0]:g}, {t0[-1]:g}] and {n!r} has {len(t)} in [{t[0]:g}, {t[-1]:g}]; "
                f"resample them to one frame rate (slerp resample --fps N)"
            )
    return t0


def _frame_time(t: np.ndarray, hint: float | None) -> float:
    """The frame time of the grid ``t`` (``hint``, the document's, for a single frame), checked
    positive and finite; a grid that does not start at 0 s gives a warning (BVH cannot hold
    a start time)."""
    ft = _grid_step(t, hint)
    if not (np.isfinite(ft) and ft > 0):
        raise FormatError(f"BVH 'Frame Time:' must be a positive number of seconds, got {ft!r}")
    if t[0] != 0:
        warnings.warn(
            FormatWarning(
                f"BVH frames start at 0 s: the tracks start at {t[0]:g} s and are written "
                f"{t[0]:g} s earlier (the start time is dropped)"
            ),
            stacklevel=4,
        )
    return ft


def _grid_step(t: np.ndarray, hint: float | None) -> float:
    if len(t) < 2:
        return float(hint) if hint is not None else 1.0 / 30
    d = np.diff(t)
    dt = (t[-1] - t[0]) / (len(t) - 1)
    # evenly spaced up to float32 rounding of the times (a glTF stores them as float32)
    tol = max(1e-6 * dt, 2.5e-7 * float(np.max(np.abs(t))))
    if np.max(np.abs(d - dt)) > tol:
        i = int(np.argmax(np.abs(d - dt)))
        raise FormatError(
            f"BVH frames are evenly spaced, but key {i + 1} is {d[i]:g} s after key {i} where "
            f"the average step is {dt:g} s; resample to a frame rate first (--fps)"
        )
    if hint and abs(hint - dt) <= 1e-9 * dt:
        return hint
    return float(dt)


def write(
    doc: Document,
    out: Path,
    *,
    tracks: list[RotationTrack] | None = None,
    euler: str | None = None,
) -> bytes:
    """The bytes of ``doc`` as a BVH."""
    if euler is not None and not (euler.isupper() and is_tait_bryan(euler)):
        raise FormatError(
            f"BVH channel orders are intrinsic Tait-Bryan sequences such as 'ZXY', got "
            f"{euler!r} (for an extrinsic 'xyz' use its reverse, 'ZYX')"
        )
    src = doc.source if isinstance(doc.source, BvhSource) else None
    tracks = list(doc.tracks if tracks is None else tracks)
    check_tracks(tracks, "bvh")
    groups = list(dict.fromkeys(t.animation for t in tracks if t.animation is not None))
    if len(groups) > 1:
        warnings.warn(
            FormatWarning(
                f"BVH holds one clip: the animations {groups} are written as one and their "
                f"names are dropped"
            ),
            stacklevel=3,
        )
    if src is None:
        return _write_new(doc, tracks, euler)
    mine = {o.index: t for t in tracks if (o := origin_in(t, HierarchyJoint, src)) is not None}
    pos = {
        o.index: p for p in doc.positions if (o := origin_in(p, HierarchyJoint, src)) is not None
    }
    order_change = euler is not None and any(
        j.rotation_cols() and j.seq() != euler for j in src.joints
    )
    if (
        not order_change
        and not any(t.changed for t in mine.values())
        and not any(p.changed for p in pos.values())
        and len(mine) == sum(1 for j in src.joints if j.rotation_cols())
    ):
        return src.raw
    orig_times = np.arange(len(src.row_lines)) * src.frame_time
    grid = _grid(doc, list(mine.values()), list(pos.values()))
    same_grid = grid.shape == orig_times.shape and np.array_equal(grid, orig_times)
    n = len(grid)
    cols = np.empty((n, src.n_channels), dtype=object) if not same_grid else None
    replace: dict[int, list[str]] = {}  # column -> new tokens (same grid)
    lines = list(src.lines)
    for ji, j in enumerate(src.joints):
        rc, pc = j.rotation_cols(), j.position_cols()
        t = mine.get(ji)
        if rc:
            if t is None and not same_grid:
                raise FormatError(f"joint {j.name!r} has no track for the new frame grid")
            new_seq = euler or j.seq()
            if t is not None and (t.changed or new_seq != j.seq()):
                ref = None
                if new_seq == j.seq():  # stay on the file's own branch, frame by frame
                    idx = np.clip(np.rint(t.times / src.frame_time), 0, len(src.values) - 1)
                    ref = src.values[idx.astype(int)][:, rc]
                ang = continuous_euler(t.rotations, new_seq, True, ref)
                toks = [[_fmt(x, src.decimals) for x in ang[:, k]] for k in range(3)]
                for k, c in enumerate(rc):
                    if same_grid:
                        replace[c] = toks[k]
                    else:
                        assert cols is not None  # made when not same_grid
                        cols[:, c] = toks[k]
                if new_seq != j.seq():
                    lines[j.channels_line] = _channels_line(lines[j.channels_line], j, new_seq)
            elif not same_grid:  # pragma: no cover - t is None handled above
                raise FormatError(f"joint {j.name!r} has no track for the new frame grid")
        if pc:
            p = pos.get(ji)
            if p is not None and p.changed:
                for k, c in enumerate(pc):
                    ptoks = [_fmt(x, src.decimals) for x in p.values[:, k]]
                    if same_grid:
                        replace[c] = ptoks
                    else:
                        assert cols is not None  # made when not same_grid
                        cols[:, c] = ptoks
            elif not same_grid:
                raise FormatError(
                    f"joint {j.name!r}: its positions are on the old frame grid; resample them too"
                )
    if same_grid:
        rows = []
        for i, li in enumerate(src.row_lines):
            line = src.lines[li]
            if replace:
                spans = [m.span() for m in _TOKEN.finditer(line)]
                parts, last = [], 0
                for c, (a, b) in enumerate(spans):
                    if c in replace:
                        parts.append(line[last:a])
                        parts.append(replace[c][i])
                        last = b
                parts.append(line[last:])
                line = "".join(parts)
            rows.append(line)
        for li, line in zip(src.row_lines, rows):
            lines[li] = line
        body = lines
    else:
        assert cols is not None  # made when not same_grid
        ft = _frame_time(grid, doc.frame_time)
        lines[src.frames_line] = _replace_number(lines[src.frames_line], str(n))
        if ft != src.frame_time:
            lines[src.frame_time_line] = _replace_number(lines[src.frame_time_line], _fmt_time(ft))
        head = lines[: src.frame_time_line + 1]
        tail = lines[src.row_lines[-1] + 1 :]
        body = head + [src.sep.join(r) for r in cols.tolist()] + tail
    text = src.eol.join(body) + (src.eol if src.final_eol else "")
    return src.bom + text.encode(src.codec)


def _replace_number(line: str, new: str) -> str:
    m = list(_TOKEN.finditer(line))[-1]
    return line[: m.start()] + new + line[m.end() :]


def _channels_line(line: str, j: Joint, seq: str) -> str:
    spans = [m.span() for m in _TOKEN.finditer(line)]
    rot_names = iter(f"{a}rotation" for a in seq)
    parts, last = [], 0
    for k, c in enumerate(j.channels):
        a, b = spans[2 + k]
        if c.lower().endswith("rotation"):
            parts.append(line[last:a])
            parts.append(next(rot_names))
            last = b
    parts.append(line[last:])
    return "".join(parts)


def _write_new(doc: Document, tracks: list[RotationTrack], euler: str | None) -> bytes:
    grid = _grid(doc, tracks, [])
    ft = _frame_time(grid, doc.frame_time if doc.format == "bvh" else None)
    seqs = []
    for t in tracks:
        s = euler or (t.seq if t.seq and t.seq.isupper() and is_tait_bryan(t.seq) else "ZYX")
        seqs.append(s)
    out = ["HIERARCHY"]

    def block(kw: str, name: str, seq: str, ind: str) -> list[str]:
        return [
            f"{ind}{kw} {name}",
            f"{ind}{{",
            f"{ind}\tOFFSET 0.000000 0.000000 0.000000",
            f"{ind}\tCHANNELS 3 " + " ".join(f"{a}rotation" for a in seq),
            f"{ind}\tEnd Site",
            f"{ind}\t{{",
            f"{ind}\t\tOFFSET 0.000000 0.000000 0.000000",
            f"{ind}\t}}",
            f"{ind}}}",
        ]

    names = [bvh_name(t.name, "_") for t in tracks]
    if len(tracks) == 1:
        out += block("ROOT", names[0], seqs[0], "")
    else:
        out += ["ROOT root", "{", "\tOFFSET 0.000000 0.000000 0.000000", "\tCHANNELS 0"]
        for name, s in zip(names, seqs):
            out += block("JOINT", name, s, "\t")
        out.append("}")
    out += ["MOTION", f"Frames: {len(grid)}", f"Frame Time: {_fmt_time(ft)}"]
    ang = [continuous_euler(t.rotations, s, True) for t, s in zip(tracks, seqs)]
    allv = np.concatenate(ang, axis=1)
    out += [" ".join(_fmt(x) for x in row) for row in allv]
    return ("\n".join(out) + "\n").encode("utf-8")
