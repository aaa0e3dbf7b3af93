"""CSV and JSON: rotation keys as tables, for robots, trackers and spreadsheets.

CSV layout
----------
A header line, then one line per key. Columns, by name (any order):

* ``time`` — seconds; strictly increasing within a track;
* ``track`` — optional: the track's name, for several tracks in one file (their rows may be
  interleaved); without it the file holds one track named after the file;
* ``animation`` — optional: the animation (clip) each track belongs to (one per track; empty
  for none), so that a glTF's animations survive a trip through CSV;
* ``target`` — optional: the node or joint each track rotates (one per track; default: the
  track's name), written when a target differs from its track's name;
* the rotation, either ``x, y, z, w`` — a quaternion, scalar last (``w, x, y, z`` column order
  is fine, the names decide) — or three Euler-angle columns
  ``euler_<SEQ>_<deg|rad>_1``, ``..._2``, ``..._3``: angle k of sequence ``SEQ`` in scipy's
  naming (``ZYX`` upper case intrinsic, ``zyx`` lower case extrinsic), in degrees or radians.

Example::

    track,time,x,y,z,w
    hip,0,0,0,0,1
    hip,0.5,0,0,0.7071067811865476,0.7071067811865476

Any other column, a line with the wrong number of fields, a value that is not a finite
number (ASCII digits only: no ``1_000``, no Arabic-Indic digits), a time that does not
increase, a quaternion further than :data:`slerp.io.UNIT_ERROR` from unit length: an error
naming the line. Blank lines are
skipped. The method is not recorded (tracks read from CSV declare ``"slerp"``).

JSON layout
-----------
::

    {"tracks": [
      {"name": "hip", "target": "hip", "method": "slerp",
       "times": [0, 0.5],
       "rotations": [[0, 0, 0, 1], [0, 0, 0.7071067811865476, 0.7071067811865476]]},
      {"name": "knee", "times": [0, 1],
       "euler": {"seq": "ZYX", "unit": "deg", "angles": [[0, 0, 0], [90, 0, 0]]}}
    ]}

``name`` (default ``"track <i>"``), ``animation`` (the clip it belongs to), ``target`` and
``method`` (any of slerp's track methods,
or ``"cubicspline"`` with ``in_tangents`` and ``out_tangents``, lists of (x, y, z, w)) are
optional; exactly one of ``rotations`` and ``euler`` is required. Other keys, at the top or in
a track, are kept when the file is written back. Errors name the JSON path
(``tracks[0].rotations[3]``) or the line and column of a syntax error.

JSON is parsed strictly (``NaN`` and ``Infinity`` are not JSON) and at most
:data:`slerp.io._files.MAX_JSON_DEPTH` levels deep. Writers refuse what the readers would
(:mod:`slerp.io._checks`: non-finite or non-unit keys, times that do not strictly increase,
empty tracks, two CSV tracks of one name) before anything is written.

Writing: numbers as Python's shortest round-trip form (``repr``), so float64 values survive
exactly; a file read and written back without change is byte-identical, and the lines (CSV) or
objects (JSON) of unchanged tracks are kept as they were. With ``euler=SEQ`` the rotations are
written as Euler angles (degrees unless ``degrees=False``), unwrapped along each track.
"""

from __future__ import annotations

import copy
import csv
import io
import json
import re
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np

from slerp.convert import from_euler
from slerp.io._checks import check_tracks
from slerp.io._euler import continuous_euler
from slerp.io._files import load_json, parse_float
from slerp.io._model import (
    TRACK_METHODS,
    Document,
    FormatError,
    FormatWarning,
    Origin,
    RotationTrack,
    normalise_keys,
    origin_in,
    unique_names,
)
from slerp.options import EulerSeq

_EULER_COL = re.compile(r"^euler_([XYZxyz]{3})_(deg|rad)_([123])$")


def _check_seq(seq: str, err: Callable[[str], Exception]) -> None:
    from slerp.convert import _seq

    try:
        _seq(seq)
    except Exception as e:  # noqa: BLE001 - the core's message is the detail
        raise err(f"{seq!r} is not an Euler sequence ({e})") from None


@dataclass(frozen=True, eq=False)
class TableRows(Origin):
    """Where a track lives in a CSV (its ``lines``, as read) or JSON (its ``index`` in
    ``"tracks"``) file (``file``: its :class:`TableSource`), with its Euler angles as read
    (``euler_values`` in ``euler_unit``, for tracks stored as Euler angles)."""

    lines: tuple[str, ...] = ()
    index: int = -1
    euler_values: np.ndarray | None = None
    euler_unit: str | None = None


@dataclass
class TableSource:
    path: Path
    raw: bytes
    kind: str  # "csv" | "json"
    layout: tuple[str, ...] = ()  # ("quat",) or ("euler", seq, unit)
    header: str = ""
    eol: str = "\n"
    has_track_col: bool = False
    top: dict[str, Any] = field(default_factory=dict)


def _num(s: str) -> float:
    return parse_float(s)


def _rows_of(
    lines: list[str], first: int, err: Callable[[str, int], FormatError]
) -> Iterator[tuple[int, list[str]]]:
    """``(k, row)`` of the CSV ``lines`` (the k-th is line ``first + k``); a CSV syntax error
    or a field longer than the csv module's limit is a :class:`FormatError` naming the line."""
    reader = csv.reader(lines)
    k = 0
    while True:
        try:
            row = next(reader)
        except StopIteration:
            return
        except csv.Error as e:
            raise err(f"not a CSV line ({e})", first + reader.line_num - 1) from None
        k = reader.line_num - 1
        yield k, row


# --- CSV ------------------------------------------------------------------------------------


def read_csv(path: Path, data: bytes) -> Document:
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise FormatError(f"not UTF-8 text (byte {e.start})", path) from None
    eol = "\r\n" if "\r\n" in text else "\n"
    lines = text.splitlines()

    def err(msg: str, line: int) -> FormatError:
        return FormatError(msg, path, line)

    hl = next((i for i, ln in enumerate(lines) if ln.strip()), None)
    if hl is None:
        raise err("the file is empty: it needs a header such as 'time,x,y,z,w'", 1)
    hrows = [r for _, r in _rows_of([lines[hl]], hl + 1, err)]
    if not hrows:
        raise err("the header is not a CSV line", hl + 1)
    header = [h.strip() for h in hrows[0]]
    seen: set[str] = set()
    for h in header:  # (one pass: a header of many columns costs its length, not its square)
        if h in seen:
            raise err(f"column {h!r} appears twice in the header", hl + 1)
        seen.add(h)
    idx = {h: i for i, h in enumerate(header)}
    if "time" not in idx:
        raise err(f"the header needs a 'time' column, has {header}", hl + 1)
    quat = [c for c in ("x", "y", "z", "w") if c in idx]
    eul = {}
    for h in header:
        m = _EULER_COL.match(h)
        if m:
            eul[h] = m.groups()
    known = {"time", "track", "animation", "target", *quat, *eul}
    unknown = [h for h in header if h not in known]
    if unknown:
        raise err(
            f"column {unknown[0]!r} is not part of the layout (time, track, animation, target, "
            f"x, y, z, w or euler_<SEQ>_<deg|rad>_<1|2|3>)",
            hl + 1,
        )
    if quat and eul:
        raise err("the header has both quaternion and Euler columns; use one", hl + 1)
    if quat:
        if len(quat) != 4:
            raise err(
                f"quaternion columns x, y, z, w are all needed, the header has {quat}", hl + 1
            )
        layout: tuple[str, ...] = ("quat",)
        rot_cols = [idx[c] for c in ("x", "y", "z", "w")]
    elif eul:
        kinds = {(s, u) for s, u, _ in eul.values()}
        ks = sorted(k for _, _, k in eul.values())
        if len(kinds) != 1 or ks != ["1", "2", "3"]:
            raise err(
                "Euler columns must be euler_<SEQ>_<unit>_1, _2 and _3 of one sequence and unit",
                hl + 1,
            )
        seq, unit = next(iter(kinds))
        _check_seq(seq, lambda m: err(m, hl + 1))
        layout = ("euler", seq, unit)
        rot_cols = [idx[f"euler_{seq}_{unit}_{k}"] for k in "123"]
    else:
        raise err("the header names no rotation columns (x, y, z, w or euler_...)", hl + 1)
    tcol = idx["time"]
    kcol = idx.get("track")
    acol = idx.get("animation")
    gcol = idx.get("target")
    per_track: dict[str, dict[str, tuple[str, int]]] = {"animation": {}, "target": {}}
    n = len(header)
    groups: dict[str, list[tuple[int, float, list[float], str]]] = {}
    for k, row in _rows_of(lines[hl + 1 :], hl + 2, err):
        li = hl + 2 + k
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != n:
            raise err(f"{len(row)} fields, the header has {n}", li)
        name = row[kcol].strip() if kcol is not None else path.stem
        for col, what in ((acol, "animation"), (gcol, "target")):
            if col is not None:
                a = row[col].strip()
                was = per_track[what].setdefault(name, (a, li))
                if was[0] != a:
                    raise err(
                        f"track {name!r} has {what} {a!r} here but {was[0]!r} on line "
                        f"{was[1]}: a track has one {what}",
                        li,
                    )
        vals = []
        for c in [tcol, *rot_cols]:
            s = row[c].strip()
            try:
                num = _num(s)
            except ValueError:
                raise err(f"{header[c]} is {s!r}, not a number", li) from None
            if not np.isfinite(num):
                raise err(f"{header[c]} is {s} (not finite)", li)
            vals.append(num)
        g = groups.setdefault(name, [])
        if g and vals[0] <= g[-1][1]:
            raise err(
                f"time {vals[0]!r} of track {name!r} is not after its previous time "
                f"{g[-1][1]!r} (line {g[-1][0]}): times must strictly increase",
                li,
            )
        g.append((li, vals[0], vals[1:], lines[li - 1]))
    if not groups:
        raise err("no data rows after the header", hl + 1)
    src = TableSource(path, data, "csv", layout, lines[hl], eol, kcol is not None)
    tracks = []
    for name, g in groups.items():
        t = np.array([r[1] for r in g])
        v = np.array([r[2] for r in g])
        if layout[0] == "quat":

            def bad(
                i: int,
                norm: float | None,
                _g: list[tuple[int, float, list[float], str]] = g,
            ) -> FormatError:
                what = "not finite" if norm is None else f"not a unit quaternion (norm {norm:.6g})"
                return err(f"x, y, z, w is {what}", _g[i][0])

            q, off, mx = normalise_keys(v, bad)
            seq = None
        else:
            # layout[1] passed _check_seq when the header was read
            q = from_euler(cast(EulerSeq, layout[1]), v, degrees=layout[2] == "deg")
            off, mx, seq = 0, 0.0, layout[1]
        tr = RotationTrack(
            name=name,
            times=t,
            rotations=q,
            method="slerp",
            target=(per_track["target"][name][0] or name)
            if gcol is not None
            else (name if kcol is not None else ""),
            animation=(per_track["animation"][name][0] or None) if acol is not None else None,
            seq=seq,
            non_unit_keys=off,
            max_norm_error=mx,
            origin=TableRows(
                src,
                lines=tuple(r[3] for r in g),
                euler_values=v if seq else None,
                euler_unit=layout[2] if seq else None,
            ),
        )
        tr._remember()
        tracks.append(tr)
    return Document(tracks=tracks, format="csv", path=path, source=src)


def _r(x: float) -> str:
    return repr(float(x))


def _layout(euler: str | None, degrees: bool) -> tuple[str, ...]:
    return ("quat",) if euler is None else ("euler", euler, "deg" if degrees else "rad")


def _rows(t: RotationTrack, layout: tuple[str, ...]) -> np.ndarray:
    if layout[0] == "quat":
        return t.rotations
    ref = None
    o = t.origin if isinstance(t.origin, TableRows) else None
    ev = o.euler_values if o is not None else None
    read = t.as_read
    unit = (o.euler_unit if o is not None else None) or "deg"
    if ev is not None and t.seq == layout[1] and read is not None and len(ev):
        # the file's own angles at the nearest key read, converted to the output unit
        idx = np.clip(np.searchsorted(read.times, t.times), 0, len(ev) - 1)
        ref = ev[idx]
        if unit != layout[2]:
            ref = np.degrees(ref) if layout[2] == "deg" else np.radians(ref)
    return continuous_euler(t.rotations, layout[1], layout[2] == "deg", ref)


def _warn_cubic(t: RotationTrack, fmt: str) -> None:
    if t.method not in ("slerp",):
        warnings.warn(
            FormatWarning(
                f"track {t.name!r}: {fmt.upper()} does not record the method ({t.method!r}); "
                f"its keys are written, a reader will interpolate them with slerp"
                + ("; use JSON to keep it" if fmt == "csv" else "")
            ),
            stacklevel=4,
        )


def write_csv(
    doc: Document,
    tracks: list[RotationTrack] | None = None,
    euler: str | None = None,
    degrees: bool = True,
    stem: str | None = None,
) -> bytes:
    """The CSV of ``tracks``; ``stem``, the written file's name without its extension: a
    single track named otherwise gets a ``track`` column, so that reading the file back gives
    it its own name (without the column a reader names it after the file)."""
    tracks = list(doc.tracks if tracks is None else tracks)
    src = doc.source if isinstance(doc.source, TableSource) and doc.source.kind == "csv" else None
    check_tracks(tracks, "csv")
    if euler is not None:
        _check_seq(euler, FormatError)
    if src is not None and euler is None:
        layout = src.layout
    else:
        layout = _layout(euler, degrees)
    src_cols = [h.strip() for h in src.header.split(",")] if src is not None else []
    want_anim = any(t.animation is not None for t in tracks)
    want_target = any(t.target and t.target != t.name for t in tracks)
    keep = (
        src is not None
        and layout == src.layout
        and ("animation" in src_cols or not want_anim)
        and ("target" in src_cols or not want_target)
    )
    if keep and src is not None:
        mine = [t for t in tracks if origin_in(t, TableRows, src) is not None]
        if len(mine) == len(tracks) == len(doc.tracks) and not any(t.changed for t in tracks):
            if [t.name for t in tracks] == [t.name for t in _orig_order(src, doc)]:
                return src.raw
    renamed = stem is not None and len(tracks) == 1 and tracks[0].name != stem
    multi = len(tracks) > 1 or renamed or (src is not None and src.has_track_col)
    eol = src.eol if src is not None else "\n"
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator=eol)
    if keep and src is not None:
        buf.write(src.header + eol)
        hdr = next(csv.reader([src.header]))
        hdr = [h.strip() for h in hdr]
    else:
        hdr = (["track"] if multi or want_target else []) + (["animation"] if want_anim else [])
        hdr += (["target"] if want_target else []) + ["time"]
        if layout[0] == "quat":
            hdr += ["x", "y", "z", "w"]
        else:
            hdr += [f"euler_{layout[1]}_{layout[2]}_{k}" for k in "123"]
        w.writerow(hdr)
    if "track" not in hdr and len(tracks) > 1:  # pragma: no cover - multi sets the column
        raise FormatError("several tracks need a 'track' column")
    rcols = (
        ["x", "y", "z", "w"]
        if layout[0] == "quat"
        else [f"euler_{layout[1]}_{layout[2]}_{k}" for k in "123"]
    )
    for t in tracks:
        _warn_cubic(t, "csv")
        rows = origin_in(t, TableRows, src)
        if keep and rows is not None and not t.changed:
            for ln in rows.lines:
                buf.write(ln + eol)
            continue
        vals = _rows(t, layout)
        for i in range(len(t)):
            rec = {
                "track": t.name,
                "animation": t.animation or "",
                "target": t.target if t.target != t.name else "",
                "time": _r(t.times[i]),
            }
            rec.update({c: _r(v) for c, v in zip(rcols, vals[i])})
            w.writerow([rec[h] for h in hdr])
    return buf.getvalue().encode("utf-8", "backslashreplace")


def _orig_order(src: TableSource, doc: Document) -> list[RotationTrack]:
    return [t for t in doc.tracks if origin_in(t, TableRows, src) is not None]


# --- JSON -----------------------------------------------------------------------------------


def _array(
    x: Any, shape_tail: tuple[int, ...], where: str, err: Callable[[str, str], FormatError]
) -> np.ndarray:
    if not isinstance(x, list):
        raise err(f"must be a list, got {type(x).__name__}", where)
    bad_type = None
    for i, v in enumerate(x):
        items = v if shape_tail else [v]
        if shape_tail and (not isinstance(v, list) or len(v) != shape_tail[0]):
            raise err(f"must be a list of {shape_tail[0]} numbers", f"{where}[{i}]")
        for c in items:
            if isinstance(c, bool) or not isinstance(c, (int, float)):
                bad_type = (i, c)
                break
            if isinstance(c, int) and not -1e308 < c < 1e308:
                raise err("is not finite (an integer beyond float64)", f"{where}[{i}]")
        if bad_type:
            r = repr(bad_type[1])
            raise err(f"{r if len(r) <= 60 else r[:57] + '...'} is not a number", f"{where}[{i}]")
    if not x:
        return np.zeros((0,) + shape_tail)
    a = np.array(x, dtype=np.float64).reshape((len(x),) + shape_tail)
    fin = np.isfinite(a.reshape(len(x), -1)).all(axis=1)
    if not fin.all():
        raise err("is not finite", f"{where}[{int(np.argmax(~fin))}]")
    return a


def read_json(path: Path, data: bytes) -> Document:
    def err(msg: str, where: str | None = None) -> FormatError:
        return FormatError(msg, path, where)

    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise err(f"not UTF-8 text (byte {e.start})") from None

    def fail(msg: str, e: json.JSONDecodeError | None) -> FormatError:
        if e is None:
            return FormatError(f"invalid JSON: {msg}", path)
        return FormatError(f"invalid JSON: {msg} (column {e.colno})", path, e.lineno)

    top = load_json(text, fail)
    if not isinstance(top, dict) or not isinstance(top.get("tracks"), list):
        raise err('the top level must be an object with a "tracks" list (see slerp.io docs)')
    src = TableSource(path, data, "json", top=top)
    tracks, names = [], []
    for i, d in enumerate(top["tracks"]):
        w = f"tracks[{i}]"
        if not isinstance(d, dict):
            raise err("must be an object", w)
        name = d.get("name", f"track {i}")
        if not isinstance(name, str):
            raise err("name must be a string", w + ".name")
        method = d.get("method", "slerp")
        if not isinstance(method, str) or method not in TRACK_METHODS:
            raise err(f"method must be one of {list(TRACK_METHODS)}, got {method!r}", w + ".method")
        t = _array(d.get("times"), (), w + ".times", err)
        if len(t) == 0:
            raise err("needs at least one time", w + ".times")
        dt = np.diff(t)
        if (dt <= 0).any():
            k = int(np.argmax(dt <= 0)) + 1
            raise err(
                f"times must strictly increase: {t[k]!r} is not after {t[k - 1]!r}",
                f"{w}.times[{k}]",
            )
        has_q, has_e = "rotations" in d, "euler" in d
        if has_q == has_e:
            raise err('needs exactly one of "rotations" and "euler"', w)
        seq = None
        ev = None
        if has_q:
            v = _array(d["rotations"], (4,), w + ".rotations", err)

            def bad(k: int, norm: float | None, _w: str = w) -> FormatError:
                what = "not finite" if norm is None else f"not a unit quaternion (norm {norm:.6g})"
                return err(f"is {what}", f"{_w}.rotations[{k}]")

            if len(v) != len(t):
                raise err(f"has {len(v)} keys, times has {len(t)}", w + ".rotations")
            q, off, mx = normalise_keys(v, bad)
        else:
            eu = d["euler"]
            if not isinstance(eu, dict):
                raise err("must be an object with seq, unit and angles", w + ".euler")
            seq = eu.get("seq")
            unit = eu.get("unit", "deg")
            if not isinstance(seq, str) or not re.fullmatch(r"[XYZxyz]{3}", seq):
                raise err("seq must be a string such as 'ZYX'", w + ".euler.seq")

            def seq_err(m: str, _w: str = w) -> FormatError:
                return err(m, _w + ".euler.seq")

            _check_seq(seq, seq_err)
            if not isinstance(unit, str) or unit not in ("deg", "rad"):
                raise err(f"unit must be 'deg' or 'rad', got {unit!r}", w + ".euler.unit")
            ev = _array(eu.get("angles"), (3,), w + ".euler.angles", err)
            if len(ev) != len(t):
                raise err(f"has {len(ev)} keys, times has {len(t)}", w + ".euler.angles")
            # seq passed the pattern and _check_seq just above
            q = from_euler(cast(EulerSeq, seq), ev, degrees=unit == "deg")
            off, mx = 0, 0.0
        tang: dict[str, np.ndarray] = {}
        for key in ("in_tangents", "out_tangents"):
            if key in d:
                a = _array(d[key], (4,), f"{w}.{key}", err)
                if len(a) != len(t):
                    raise err(f"has {len(a)} keys, times has {len(t)}", f"{w}.{key}")
                tang[key] = a
        if method == "cubicspline" and len(tang) != 2:
            raise err("a cubicspline track needs in_tangents and out_tangents", w)
        if method == "cubicspline" and len(t) < 2:
            raise err("a cubicspline track needs at least 2 keys", w)
        anim = d.get("animation")
        if anim is not None and not isinstance(anim, str):
            raise err(f"animation must be a string, got {type(anim).__name__}", w + ".animation")
        target = d.get("target", "")
        if not isinstance(target, str):
            raise err(f"target must be a string, got {type(target).__name__}", w + ".target")
        tr = RotationTrack(
            name=name,
            times=t,
            rotations=q,
            method=method,
            target=target,
            seq=seq,
            non_unit_keys=off,
            max_norm_error=mx,
            animation=anim,
            in_tangents=tang.get("in_tangents"),
            out_tangents=tang.get("out_tangents"),
            origin=TableRows(
                src,
                index=i,
                euler_values=ev,
                euler_unit=d["euler"].get("unit", "deg") if has_e else None,
            ),
        )
        tracks.append(tr)
        names.append(name)
    for tr, n in zip(tracks, unique_names(names)):
        tr.name = n
        tr._remember()
    return Document(tracks=tracks, format="json", path=path, source=src)


def _track_dict(
    t: RotationTrack, layout: tuple[str, ...], base: dict[str, Any] | None
) -> dict[str, Any]:
    d: dict[str, Any] = copy.deepcopy(base) if base else {}
    d["name"] = t.name
    if t.animation is not None:
        d["animation"] = t.animation
    else:
        d.pop("animation", None)
    if t.target or "target" in d:
        d["target"] = t.target
    d["method"] = t.method
    d["times"] = [float(x) for x in t.times]
    d.pop("rotations", None)
    d.pop("euler", None)
    if layout[0] == "quat":
        d["rotations"] = t.rotations.tolist()
    else:
        ang = _rows(t, layout)
        d["euler"] = {"seq": layout[1], "unit": layout[2], "angles": ang.tolist()}
    for k in ("in_tangents", "out_tangents"):
        v = getattr(t, k)
        d.pop(k, None)
        if v is not None and t.method == "cubicspline":
            d[k] = v.tolist()
    return d


def _dump(x: Any, ind: str = "") -> str:
    """JSON with one line per key (arrays of numbers stay on one line)."""
    if isinstance(x, dict):
        if not x:
            return "{}"
        inner = ind + "  "
        items = [
            f"{inner}{json.dumps(k, ensure_ascii=False)}: {_dump(v, inner)}" for k, v in x.items()
        ]
        return "{\n" + ",\n".join(items) + "\n" + ind + "}"
    if isinstance(x, list):
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in x):
            return "[" + ", ".join(json.dumps(v) for v in x) + "]"
        if not x:
            return "[]"
        inner = ind + "  "
        return "[\n" + ",\n".join(inner + _dump(v, inner) for v in x) + "\n" + ind + "]"
    return json.dumps(x, ensure_ascii=False)


def write_json(
    doc: Document,
    tracks: list[RotationTrack] | None = None,
    euler: str | None = None,
    degrees: bool = True,
) -> bytes:
    tracks = list(doc.tracks if tracks is None else tracks)
    src: TableSource | None = (
        doc.source if isinstance(doc.source, TableSource) and doc.source.kind == "json" else None
    )
    check_tracks(tracks, "json")
    if euler is not None:
        _check_seq(euler, FormatError)
    if (
        src is not None
        and euler is None
        and len(tracks) == len(doc.tracks)
        and all(origin_in(t, TableRows, src) is not None and not t.changed for t in tracks)
        and [cast(TableRows, t.origin).index for t in tracks] == list(range(len(src.top["tracks"])))
    ):
        return src.raw
    top: dict[str, Any] = {k: v for k, v in src.top.items()} if src is not None else {}
    out = []
    for t in tracks:
        base = None
        rows = origin_in(t, TableRows, src)
        if rows is not None and src is not None:
            base = src.top["tracks"][rows.index]
            if not t.changed and euler is None:
                out.append(base)
                continue
        if euler is not None:
            layout = _layout(euler, degrees)
        elif base is not None and "euler" in base:
            layout = ("euler", base["euler"]["seq"], base["euler"].get("unit", "deg"))
        else:
            layout = ("quat",)
        out.append(_track_dict(t, layout, base))
    top["tracks"] = out
    if src is None:
        top = {"tracks": out}
    return (_dump(top) + "\n").encode("utf-8", "backslashreplace")
