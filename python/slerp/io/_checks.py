"""What every writer checks before it writes anything: a writer never writes what the readers
reject. :func:`check_tracks` raises a :class:`FormatError` naming the track, the key and what
is wrong; the writers call it before encoding, so a refused write leaves no file.
"""

from __future__ import annotations

import numpy as np

from slerp.io._model import UNIT_ERROR, FormatError, RotationTrack

F32_MAX = float(np.finfo(np.float32).max)


def check_tracks(tracks: list[RotationTrack], fmt: str) -> None:
    """Refuse tracks that the reader of ``fmt`` would reject (see the module's text)."""
    what = fmt.upper() if fmt != "gltf" else "glTF"
    if not tracks and fmt in ("csv", "bvh"):  # a glTF or JSON of no tracks reads back
        raise FormatError(f"nothing to write: a {what} file needs at least one rotation track")
    for t in tracks:
        _check_track(t, what)
    if fmt == "csv":
        seen: dict[str, int] = {}
        for i, t in enumerate(tracks):
            if t.name in seen:
                raise FormatError(
                    f"tracks {seen[t.name]} and {i} are both named {t.name!r}: a CSV tells its "
                    f"tracks apart by name; rename one"
                )
            seen[t.name] = i
            if any(c in t.name for c in "\r\n") or t.name != t.name.strip():
                raise FormatError(
                    f"track {t.name!r}: a CSV track name cannot hold a line break or start or "
                    f"end with spaces (the reader strips them)"
                )


def _check_track(t: RotationTrack, what: str) -> None:
    name = f"track {t.name!r}"
    n = len(t.times)
    if n == 0:
        raise FormatError(f"{name} has no keys; a {what} track needs at least one")
    fin = np.isfinite(t.times)
    if not fin.all():
        i = int(np.argmax(~fin))
        raise FormatError(f"{name}: time {i} is {float(t.times[i])} (not finite)")
    d = np.diff(t.times)
    if (d <= 0).any():
        i = int(np.argmax(d <= 0)) + 1
        rel = "equal to" if d[i - 1] == 0 else "before"
        raise FormatError(
            f"{name}: time {i} ({float(t.times[i])!r}) is {rel} time {i - 1} "
            f"({float(t.times[i - 1])!r}); times must strictly increase"
        )
    if what == "glTF":
        big = np.abs(t.times) > F32_MAX
        if big.any():
            i = int(np.argmax(big))
            raise FormatError(
                f"{name}: time {i} ({float(t.times[i])!r} s) does not fit glTF's float32 times "
                f"(at most {F32_MAX:.7g})"
            )
        if (t.times < 0).any():
            i = int(np.argmax(t.times < 0))
            raise FormatError(
                f"{name}: time {i} is negative ({float(t.times[i])!r}); glTF times are >= 0"
            )
    q = t.rotations
    bad = ~np.isfinite(q).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise FormatError(f"{name}: rotation {i} is not finite ({q[i].tolist()})")
    norm = np.sqrt(np.einsum("ij,ij->i", q, q))
    err = np.abs(norm - 1.0)
    far = err > UNIT_ERROR
    if far.any():
        i = int(np.argmax(far))
        scale = float(np.max(np.abs(q[i]))) or 1.0  # |q| without overflow
        big = float(np.linalg.norm(q[i] / scale)) * scale
        raise FormatError(
            f"{name}: rotation {i} is not a unit quaternion (norm {big:.6g}, the readers "
            f"allow |norm - 1| <= {UNIT_ERROR}); normalise it first"
        )
    for k in ("in_tangents", "out_tangents"):
        v = getattr(t, k)
        if v is not None and t.method == "cubicspline" and not np.isfinite(v).all():
            i = int(np.argmax(~np.isfinite(v).all(axis=1)))
            raise FormatError(f"{name}: {k[:-1].replace('_', '-')} {i} is not finite")
    if t.method == "cubicspline" and n < 2:
        raise FormatError(f"{name}: a cubicspline track needs at least 2 keys")
