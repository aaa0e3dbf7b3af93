"""Reading the clip tables of :mod:`slerp.io._clip_tables` back: a JSON clip, a clip
``.npz`` and a wide CSV become a :class:`~slerp.io.Document` with a skeleton and its clip's
channels (see that module for the layouts). Every problem is a :class:`FormatError` naming
the JSON path, the array or the line; the ``.npz`` members' headers are checked before any
array is allocated (no object dtype, no more data declared than the member holds).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import itertools
import json
import re
import tokenize
import zlib
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from slerp.errors import SlerpError
from slerp.io._clip_tables import (
    _COMPONENTS,
    _METRIC,
    _UNIT,
    _WIDE_COL,
    JSON_CLIP,
    JSON_POSITIONS,
)
from slerp.io._files import load_json, parse_float
from slerp.io._model import Document, FormatError, RotationTrack, VectorTrack, normalise_keys
from slerp.options import CHANNEL_PATHS, METHODS, VECTOR_INTERPOLATIONS
from slerp.skeleton import Skeleton

if TYPE_CHECKING:
    import zipfile

__all__ = ["is_clip_json", "is_wide_csv", "read_json_clip", "read_npz", "read_wide_csv"]


# --- readers --------------------------------------------------------------------------------


def _track_name(joint: str, clip: str, several: bool) -> str:
    return f"{clip}/{joint}" if several else joint


def _make_document(
    path: Path,
    fmt: str,
    skeleton: Skeleton,
    clips: list[tuple[str, list[dict[str, Any]]]],
    source: Any,
) -> Document:
    """A document of ``clips`` ((name, channels)) on ``skeleton``; each channel a dict with
    joint, path, interpolation, times, values (already checked), tangents, seq, where."""
    several = len(clips) > 1
    tracks: list[RotationTrack] = []
    vectors: list[VectorTrack] = []
    for cname, chans in clips:
        for ch in chans:
            joint, p = ch["joint"], ch["path"]
            name = _track_name(joint, cname, several)
            if p == "rotation":
                where = ch.get("where") or joint

                def bad(i: int, norm: float | None, _w: str = where) -> FormatError:
                    what = "not finite" if norm is None else f"not unit (norm {norm:.6g})"
                    return FormatError(f"{_w}: key {i} is {what}", path)

                q, off, mx = normalise_keys(ch["values"], bad)
                tr = RotationTrack(
                    name=name,
                    times=ch["times"],
                    rotations=q,
                    method=ch["interpolation"],
                    target=joint,
                    in_tangents=ch.get("in_tangents"),
                    out_tangents=ch.get("out_tangents"),
                    seq=ch.get("seq"),
                    non_unit_keys=off,
                    max_norm_error=mx,
                    animation=cname,
                    joint=joint,
                )
                tr._remember()
                tracks.append(tr)
            else:
                vectors.append(
                    VectorTrack(
                        name=f"{name}.{p}",
                        times=ch["times"],
                        values=ch["values"],
                        path=p,
                        interpolation=ch["interpolation"],
                        target=joint,
                        in_tangents=ch.get("in_tangents"),
                        out_tangents=ch.get("out_tangents"),
                        animation=cname,
                        joint=joint,
                    )
                )
    doc = Document(
        tracks=tracks,
        format=fmt,
        path=path,
        source=source,
        skeleton=skeleton,
        vectors=vectors,
        animations=[n for n, _ in clips],
    )
    doc.clips  # noqa: B018 - build the clips once: a bad channel is an error now, not later
    return doc


def _skeleton(path: Path, where: str, names: Any, parents: Any, *rest: Any) -> Skeleton:
    try:
        return Skeleton(names, parents, *rest)
    except (SlerpError, TypeError) as e:
        raise FormatError(f"{where}: {e}", path) from None


# JSON clip


def is_clip_json(data: bytes) -> bool:
    """Whether ``data`` looks like a JSON clip or positions layout (``"layout"`` near the
    start)."""
    head = data[:200].decode("utf-8", "replace")
    return re.match(r'\s*\{\s*"layout"\s*:\s*"slerp-(clip|positions)"', head) is not None


def _array(x: Any, shape: tuple[int, ...], path: Path, where: str) -> np.ndarray:
    """``x`` as a float64 array of ``shape`` (−1: any length), finite, or a FormatError."""
    try:
        a = np.array(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise FormatError(f"{where} must be an array of numbers of shape {shape}", path) from None
    except OverflowError:  # an integer beyond float64 (JSON integers have any length)
        raise FormatError(f"{where} holds an integer beyond float64 (not finite)", path) from None
    if a.ndim != len(shape) or any(s not in (-1, n) for s, n in zip(shape, a.shape)):
        want = "(" + ", ".join("K" if s < 0 else str(s) for s in shape) + ")"
        raise FormatError(f"{where} must have shape {want}, got {a.shape}", path)
    if not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise FormatError(f"{where}[{', '.join(map(str, bad))}] is not finite", path)
    return a


def _times(x: Any, path: Path, where: str) -> np.ndarray:
    t = _array(x, (-1,), path, where)
    if t.shape[0] == 0:
        raise FormatError(f"{where} is empty: a channel needs at least one key", path)
    d = np.flatnonzero(np.diff(t) <= 0)
    if d.size:
        i = int(d[0]) + 1
        raise FormatError(
            f"{where}[{i}] ({float(t[i])!r}) is not after {where}[{i - 1}] "
            f"({float(t[i - 1])!r}): times must "
            f"strictly increase",
            path,
        )
    return t


def _unit(u: Any, path: Path, where: str) -> None:
    if u != _UNIT:
        raise FormatError(f"{where} is {u!r}; slerp's clip tables are in metres ('m')", path)


def read_json_clip(path: Path, data: bytes) -> Document:
    """A :class:`Document` (format ``"json-clip"``) of a JSON clip."""
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise FormatError(f"not UTF-8 text (byte {e.start})", path) from None

    def fail(msg: str, e: json.JSONDecodeError | None) -> FormatError:
        return FormatError(msg, path, e.lineno if e is not None else None)

    j = load_json(text, fail)
    if not isinstance(j, dict):
        raise FormatError("the top level must be an object", path)
    if j.get("layout") == JSON_POSITIONS:
        raise FormatError(
            "this JSON holds world joint positions (slerp positions), not a clip: load it "
            "with json; slerp reads clips (layout 'slerp-clip')",
            path,
        )
    if j.get("layout") != JSON_CLIP:
        raise FormatError(f"layout is {j.get('layout')!r}, not {JSON_CLIP!r}", path)
    _unit(j.get("unit"), path, "unit")
    unknown = sorted(set(j) - {"layout", "unit", "source_unit", "skeleton", "clips"})
    if unknown:
        raise FormatError(f"unknown key {unknown[0]!r} at the top level", path)
    s = j.get("skeleton")
    if not isinstance(s, dict):
        raise FormatError("skeleton must be an object", path)
    names = s.get("names")
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise FormatError("skeleton.names must be a list of strings", path)
    nj = len(names)
    parents = s.get("parents")
    if not isinstance(parents, list) or not all(
        isinstance(p, int) and not isinstance(p, bool) for p in parents
    ):
        raise FormatError("skeleton.parents must be a list of integers (-1: a root)", path)
    rest = [
        _array(s[k], (nj, n), path, f"skeleton.{k}") if k in s else None
        for k, n in (("translations", 3), ("rotations", 4), ("scales", 3))
    ]
    sk = _skeleton(path, "skeleton", names, parents, *rest)
    cl = j.get("clips")
    if not isinstance(cl, list):
        raise FormatError("clips must be a list", path)
    clips: list[tuple[str, list[dict[str, Any]]]] = []
    for ci, c in enumerate(cl):
        w = f"clips[{ci}]"
        if not isinstance(c, dict) or not isinstance(c.get("name"), str):
            raise FormatError(f"{w} must be an object with a string name", path)
        chans = c.get("channels")
        if not isinstance(chans, list):
            raise FormatError(f"{w}.channels must be a list", path)
        out = []
        for k, ch in enumerate(chans):
            out.append(_json_channel(ch, f"{w}.channels[{k}]", sk, path))
        clips.append((c["name"], out))
    if len({n for n, _ in clips}) != len(clips):
        raise FormatError("two clips have one name", path)
    return _make_document(path, "json-clip", sk, clips, None)


_CHANNEL_KEYS = {
    "joint",
    "path",
    "interpolation",
    "times",
    "values",
    "in_tangents",
    "out_tangents",
    "seq",
    "placement",
}


def _json_channel(ch: Any, w: str, sk: Skeleton, path: Path) -> dict[str, Any]:
    if not isinstance(ch, dict):
        raise FormatError(f"{w} must be an object", path)
    unknown = sorted(set(ch) - _CHANNEL_KEYS)
    if unknown:
        raise FormatError(f"{w}: unknown key {unknown[0]!r}", path)
    joint = ch.get("joint")
    if not isinstance(joint, str) or joint not in sk.names:
        raise FormatError(f"{w}.joint {joint!r} is not a joint of the skeleton", path)
    p = ch.get("path")
    if p not in CHANNEL_PATHS:
        raise FormatError(f"{w}.path must be one of {', '.join(CHANNEL_PATHS)}, got {p!r}", path)
    allowed = METHODS if p == "rotation" else VECTOR_INTERPOLATIONS
    interp = ch.get("interpolation")
    if interp not in allowed:
        raise FormatError(
            f"{w}.interpolation must be one of {', '.join(allowed)} for a {p}, got {interp!r}",
            path,
        )
    n = 4 if p == "rotation" else 3
    t = _times(ch.get("times"), path, f"{w}.times")
    d: dict[str, Any] = {
        "joint": joint,
        "path": p,
        "interpolation": interp,
        "times": t,
        "values": _array(ch.get("values"), (t.shape[0], n), path, f"{w}.values"),
        "where": w,
    }
    tans = [k for k in ("in_tangents", "out_tangents") if k in ch]
    if interp == "cubicspline":
        if len(tans) != 2:
            raise FormatError(
                f"{w}: a cubicspline channel needs in_tangents and out_tangents", path
            )
    elif tans:
        raise FormatError(f"{w}.{tans[0]} is only for interpolation 'cubicspline'", path)
    for k in tans:
        d[k] = _array(ch[k], (t.shape[0], n), path, f"{w}.{k}")
    for k in ("seq", "placement"):
        if k in ch:
            if p != "rotation" or not isinstance(ch[k], str):
                raise FormatError(f"{w}.{k} must be a string, on a rotation channel", path)
            d[k] = ch[k]
    if interp == "lin_euler" and "seq" not in d:
        raise FormatError(f"{w}: a lin_euler channel needs seq", path)
    if "placement" in d and (interp != "bezier" or d["placement"] != "third"):
        raise FormatError(
            f"{w}.placement: the rotation tracks a document holds use the default "
            "placement ('third', bezier only)",
            path,
        )
    return d


# npz


#: A member larger than this many times the .npz itself is refused (a zip bomb).
_NPZ_RATIO = 1000


def _npz_member(zf: zipfile.ZipFile, info: zipfile.ZipInfo, path: Path, cap: int) -> np.ndarray:
    """One ``.npy`` member, its header checked before any allocation: no object dtype (no
    pickle), and no more data declared than the member holds."""
    name = info.filename
    if info.file_size > cap:
        raise FormatError(f"member {name!r} unpacks to {info.file_size} bytes; refused", path)
    with zf.open(info) as f:
        version = np.lib.format.read_magic(f)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(f)
        elif version == (2, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(f)
        else:
            raise FormatError(f"member {name!r}: .npy version {version} is not read", path)
        if dtype.hasobject:
            raise FormatError(f"member {name!r} holds Python objects (pickle); refused", path)
        need = int(np.prod(shape, dtype=np.float64)) * dtype.itemsize
        if need > info.file_size:
            raise FormatError(
                f"member {name!r} declares shape {shape} ({need} bytes) but holds {info.file_size}",
                path,
            )
    with zf.open(info) as f:
        return np.lib.format.read_array(f, allow_pickle=False)


def _npz_arrays(path: Path, data: bytes) -> dict[str, np.ndarray]:
    import zipfile

    cap = _NPZ_RATIO * len(data) + (1 << 20)
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as zf:
            out = {}
            infos = zf.infolist()
            seen: set[str] = set()
            for info in infos:
                if info.filename in seen:
                    raise FormatError(f"member {info.filename!r} appears twice", path)
                seen.add(info.filename)
            # members that share their bytes (an "overlapping" zip) or unpack to more than
            # the ratio allows in all: work and memory beyond the file's size
            if sum(i.compress_size for i in infos) > len(data):
                raise FormatError(
                    "members overlap (their data adds up to more than the file)", path
                )
            if sum(i.file_size for i in infos) > cap:
                raise FormatError(
                    f"the members unpack to {sum(i.file_size for i in infos)} bytes, more than "
                    f"{_NPZ_RATIO} times the file; refused",
                    path,
                )
            for info in infos:
                if not info.filename.endswith(".npy"):
                    raise FormatError(f"member {info.filename!r} is not an .npy array", path)
                out[info.filename[:-4]] = _npz_member(zf, info, path, cap)
            return out
    except FormatError:
        raise
    except (
        ValueError,
        zipfile.BadZipFile,
        zlib.error,
        EOFError,
        OSError,
        SyntaxError,  # an .npy header numpy's literal parser refuses
        tokenize.TokenError,  # ... or its tokenizer (an unclosed bracket: found by make fuzz)
    ) as e:
        raise FormatError(f"not an .npz slerp reads ({type(e).__name__}: {e})", path) from None
    except (NotImplementedError, RuntimeError) as e:  # an unknown compression; encrypted
        raise FormatError(f"not an .npz slerp reads ({e})", path) from None


def _text(a: dict[str, np.ndarray], key: str, path: Path) -> str:
    v = a[key]
    if v.shape != () or v.dtype.kind != "U":
        raise FormatError(f"array {key!r} must be a 0-d unicode string, got {v.dtype} {v.shape}")
    return str(v)


def _float_array(a: dict[str, np.ndarray], key: str, shape: tuple[int, ...], path: Path) -> Any:
    v = a[key]
    if v.dtype.kind not in "fiu":
        raise FormatError(f"array {key!r} must hold numbers, got dtype {v.dtype}", path)
    return _array(v, shape, path, f"array {key!r}")


def read_npz(path: Path, data: bytes) -> Document:
    """A :class:`Document` (format ``"npz"``) of a clip ``.npz``."""
    a = _npz_arrays(path, data)
    if "positions" in a and "rotations" not in a:
        raise FormatError(
            "this .npz holds world joint positions (slerp positions), not a clip: load it "
            "with np.load",
            path,
        )
    need = ("names", "parents", "offsets", "times", "rotations", "translations")
    missing = [k for k in need if k not in a]
    if missing:
        raise FormatError(f"a clip .npz needs the arrays {', '.join(missing)}", path)
    if "unit" in a:
        _unit(_text(a, "unit", path), path, "array 'unit'")
    names_a = a["names"]
    if names_a.ndim != 1 or names_a.dtype.kind != "U":
        raise FormatError(f"array 'names' must be 1-D unicode, got {names_a.dtype}", path)
    names = [str(n) for n in names_a]
    nj = len(names)
    par = a["parents"]
    if par.shape != (nj,) or par.dtype.kind not in "iu":
        raise FormatError(f"array 'parents' must be ({nj},) integers, got {par.dtype}", path)
    offsets = _float_array(a, "offsets", (nj, 3), path)
    rr = _float_array(a, "rest_rotations", (nj, 4), path) if "rest_rotations" in a else None
    rs = _float_array(a, "rest_scales", (nj, 3), path) if "rest_scales" in a else None
    sk = _skeleton(path, "the skeleton", names, par.astype(np.int64), offsets, rr, rs)
    t = _times(a["times"], path, "array 'times'")
    m = t.shape[0]
    rot = _float_array(a, "rotations", (m, nj, 4), path)
    tra = _float_array(a, "translations", (m, nj, 3), path)
    sca = _float_array(a, "scales", (m, nj, 3), path) if "scales" in a else None
    clip = _text(a, "clip", path) if "clip" in a else path.stem
    chans = []
    for j, name in enumerate(names):
        for p, v, rest, interp in (
            ("rotation", rot, sk.rotations, "slerp"),
            ("translation", tra, sk.translations, "linear"),
            ("scale", sca, sk.scales, "linear"),
        ):
            if v is None or np.array_equal(v[:, j], np.broadcast_to(rest[j], v[:, j].shape)):
                continue
            chans.append(
                {
                    "joint": name,
                    "path": p,
                    "interpolation": interp,
                    "times": t,
                    "values": v[:, j],
                    "where": f"array {p + 's'!r}[:, {j}] ({name})",
                }
            )
    return _make_document(path, "npz", sk, [(clip, chans)], None)


# wide CSV


@dataclasses.dataclass
class WideSource:
    """What a wide CSV held beyond its clip: the world position columns (joint → (M, 3))."""

    positions: dict[str, np.ndarray]


def _csv_header(data: bytes) -> tuple[list[str], int, list[str]] | None:
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        return None
    lines = text.splitlines()
    hl = next((i for i, ln in enumerate(lines) if ln.strip()), None)
    if hl is None:
        return None
    try:
        header = next(csv.reader([lines[hl]]))
    except (csv.Error, StopIteration):
        return None
    return [h.strip() for h in header], hl, lines


def is_wide_csv(data: bytes) -> bool:
    """Whether the header of a CSV is a wide table's (``time`` and ``<joint>.<path>.<c>``
    columns): its first two columns are enough, read from the first 64 KiB."""
    text = data[: 1 << 16].decode("utf-8", "ignore").lstrip("\ufeff")
    line = next((ln for ln in text.splitlines() if ln.strip()), "")
    try:
        cols = [c.strip() for c in next(csv.reader([line]))]
    except (csv.Error, StopIteration):
        return False
    return len(cols) > 1 and cols[0] == "time" and _WIDE_COL.match(cols[1]) is not None


#: A body of plain ASCII numbers: ``float`` then reads every field as the strict parser would
#: (no ``_``, no other scripts' digits, no ``inf`` / ``nan``, which need letters).
_PLAIN = re.compile(r"[0-9eE+\-.,\s]*", re.ASCII)


def _fast_table(body: list[str], n: int) -> tuple[list[list[float]], list[int]] | None:
    """The rows of a body of plain numbers (None: anything else; the slow path then names
    the line and field that is wrong)."""
    text = "\n".join(body)
    if not _PLAIN.fullmatch(text):
        return None
    rows, lnos = [], []
    try:
        for k, ln in enumerate(body):
            if not ln.strip():
                continue
            parts = ln.split(",")
            if len(parts) != n:
                return None
            rows.append([float(x) for x in parts])
            lnos.append(k)
    except ValueError:
        return None
    return rows, lnos


def _slow_table(
    body: list[str], header: list[str], hl: int, path: Path
) -> tuple[list[list[float]], list[int]]:
    rows: list[list[float]] = []
    lnos: list[int] = []
    n = len(header)
    reader = csv.reader(body)
    for k in itertools.count():
        try:
            row = next(reader)
        except StopIteration:
            break
        except csv.Error as e:  # a quote left open, a field beyond the csv module's limit
            raise FormatError(f"not a CSV line ({e})", path, hl + 1 + reader.line_num) from None
        li = hl + 2 + k
        if not row or all(not x.strip() for x in row):
            continue
        if len(row) != n:
            raise FormatError(f"{len(row)} fields, the header has {n}", path, li)
        vals = []
        for ci, x in enumerate(row):
            try:
                v = parse_float(x.strip())
            except ValueError:
                raise FormatError(
                    f"{header[ci]} is {x.strip()!r}, not a number", path, li
                ) from None
            if not np.isfinite(v):
                raise FormatError(f"{header[ci]} is {x.strip()} (not finite)", path, li)
            vals.append(v)
        rows.append(vals)
        lnos.append(li)
    return rows, lnos


def read_wide_csv(path: Path, data: bytes) -> Document:
    """A :class:`Document` (format ``"csv-wide"``) of a wide CSV."""
    h = _csv_header(data)
    if h is None:
        raise FormatError("not UTF-8 text with a CSV header", path)
    header, hl, lines = h
    if not header or header[0] != "time":
        raise FormatError("a wide CSV starts with the column 'time'", path, hl + 1)
    cols: dict[str, dict[str, dict[str, int]]] = {}
    for i, hname in enumerate(header[1:], start=1):
        mt = _WIDE_COL.match(hname)
        if mt is None:
            raise FormatError(
                f"column {hname!r} is not <joint>.<rotation|translation|scale|position>.<x|y|z|w>",
                path,
                hl + 1,
            )
        joint, p, c, unit = mt.groups()
        if c not in _COMPONENTS[p] or (unit is not None) != (p in _METRIC):
            want = "[m]" if p in _METRIC else "no unit"
            raise FormatError(
                f"column {hname!r}: a {p} has components {', '.join(_COMPONENTS[p])} with {want}",
                path,
                hl + 1,
            )
        slot = cols.setdefault(joint, {}).setdefault(p, {})
        if c in slot:
            raise FormatError(f"column {hname!r} appears twice", path, hl + 1)
        slot[c] = i
    for joint, paths in cols.items():
        for p, comps in paths.items():
            if set(comps) != set(_COMPONENTS[p]):
                missing = sorted(set(_COMPONENTS[p]) - set(comps))
                raise FormatError(
                    f"joint {joint!r}: the {p} columns lack {', '.join(missing)}", path, hl + 1
                )
    n = len(header)
    body = lines[hl + 1 :]
    fast = _fast_table(body, n)
    if fast is not None:
        table = np.array(fast[0], dtype=np.float64).reshape(-1, n)
        lnos = [hl + 2 + k for k in fast[1]]
    if fast is None or not np.isfinite(table).all():  # (1e999 is plain digits: the slow
        rows, lnos = _slow_table(body, header, hl, path)  # path names the field)
        table = np.array(rows, dtype=np.float64).reshape(-1, n)
    if not len(table):
        raise FormatError("no data rows after the header", path, hl + 1)
    t = table[:, 0]
    d = np.flatnonzero(np.diff(t) <= 0)
    if d.size:
        i = int(d[0]) + 1
        raise FormatError(
            f"time {float(t[i])!r} is not after the previous row's {float(t[i - 1])!r}: times "
            f"must strictly increase",
            path,
            lnos[i],
        )
    if all(set(p) == {"position"} for p in cols.values()):
        raise FormatError(
            "this CSV holds world joint positions only (slerp positions), not a clip: load "
            "it with the csv module or numpy",
            path,
        )
    names = list(cols)
    sk = Skeleton(names, np.full(len(names), -1, dtype=np.int64))
    chans = []
    positions = {}
    for joint, paths in cols.items():
        for p, comps in paths.items():
            v = table[:, [comps[c] for c in _COMPONENTS[p]]]
            if p == "position":
                positions[joint] = v
                continue
            w = f"{joint}.{p} columns"
            chans.append(
                {
                    "joint": joint,
                    "path": p,
                    "interpolation": "slerp" if p == "rotation" else "linear",
                    "times": t,
                    "values": v,
                    "where": w,
                }
            )
    return _make_document(path, "csv-wide", sk, [(path.stem, chans)], WideSource(positions))
