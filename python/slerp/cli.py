"""The ``slerp`` command line.

Exit codes: 0 success; 1 bad input (a file that is not what its format says, a file that
cannot be read or written, a bad option — with a one-line ``slerp: error: <what and where>``
on stderr); 2 an internal error (a bug: please report it). Outputs are written atomically and
never over the input unless ``--in-place`` is given. Progress bars (rich, on stderr) appear
only on work that runs past about a second, only when stdout is a terminal, and never with
``--quiet``; ``--json`` prints a machine-readable summary on stdout instead of text.
"""

from __future__ import annotations

import functools
import json
import math
import sys
import tempfile
import time
import warnings
from pathlib import Path
from typing import Any

import click

_CTX = {"help_option_names": ["-h", "--help"], "max_content_width": 100}


def _usage_is_bad_input(e: click.UsageError) -> None:
    if not isinstance(e, click.exceptions.NoArgsIsHelpError):
        e.exit_code = 1


class _Group(click.Group):
    """A group whose usage errors (bad options) exit with 1, bad input, not click's 2."""

    def make_context(self, *args: Any, **kwargs: Any) -> click.Context:
        try:
            return super().make_context(*args, **kwargs)
        except click.UsageError as e:
            _usage_is_bad_input(e)
            raise

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except click.UsageError as e:
            _usage_is_bad_input(e)
            raise


@click.group(cls=_Group, context_settings=_CTX)
@click.version_option(package_name="slerp")
def main() -> None:
    """slerp: interpolate 3D rotations (Shoemake's slerp and friends).

    \b
    Examples:
      slerp demo        the lecture's two-rotation methods compared, in numbers
      slerp inspect walk.bvh
      slerp resample Fox.glb -o fox60.glb --fps 60 --method squad
      slerp simplify 01_01.bvh -o 01_01.json --tolerance 0.1deg
      slerp convert 01_01.bvh -o 01_01.csv --euler ZYX --degrees
      slerp interpolate --from 0,0,0,1 --to 0,0,1,0 --steps 4 --method slerp

    Exit codes: 0 success, 1 bad input (a one-line "slerp: error: ..." on stderr), 2 internal
    error. Outputs are written atomically and never over the input without --in-place.
    """


# --- shared machinery ---------------------------------------------------------------------------


class _Fail(Exception):
    def __init__(self, msg: str, code: int = 1) -> None:
        super().__init__(msg)
        self.code = code


def _one_line(s: str) -> str:
    return " ".join(str(s).split())


def _oserror(e: OSError) -> str:
    what = e.strerror or str(e)
    return f"{e.filename}: {what}" if e.filename else what


def _guard(fn):
    """Run a command: warnings to stderr, errors to a one-line message and an exit code."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        from slerp.errors import SlerpError
        from slerp.io import FormatWarning

        code, msg = 0, None
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", FormatWarning)
            try:
                fn(*args, **kwargs)
            except (click.exceptions.Exit, click.ClickException, click.Abort):
                raise
            except _Fail as e:
                code, msg = e.code, str(e)
            except SlerpError as e:
                code, msg = 1, str(e)
            except OSError as e:
                code, msg = 1, _oserror(e)
            except Exception as e:  # noqa: BLE001 - anything else is a bug: exit 2
                code, msg = 2, f"internal error: {type(e).__name__}: {e}"
        for w in caught:
            if issubclass(w.category, FormatWarning):
                click.echo(f"slerp: warning: {_one_line(w.message)}", err=True)
        if code:
            click.echo(f"slerp: error: {_one_line(msg or '')}", err=True)
            raise click.exceptions.Exit(code)

    return wrapper


class _Progress:
    """A rich progress bar on stderr that appears only once the work has run ~1 s, only on a
    terminal, never with --quiet."""

    def __init__(self, total: int, label: str, quiet: bool) -> None:
        self.total, self.label = total, label
        self.enabled = not quiet and sys.stdout.isatty() and total > 1
        self.t0 = time.monotonic()
        self.done = 0
        self.bar: Any = None
        self.task: Any = None

    def __call__(self) -> None:
        self.done += 1
        if not self.enabled:
            return
        if self.bar is None and time.monotonic() - self.t0 > 0.8:
            from rich.console import Console
            from rich.progress import Progress

            self.bar = Progress(console=Console(stderr=True), transient=True)
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=self.total, completed=self.done)
        elif self.bar is not None:
            self.bar.update(self.task, completed=self.done)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


def _read(path: str, fmt: str | None):
    import slerp.io

    return slerp.io.read(path, format=fmt)


def _output(src: str, out: str | None, in_place: bool, doc) -> Path:
    """The output path, refusing to overwrite an input without --in-place."""
    from slerp.io import _input_files
    from slerp.io._gltf_write import _resolve

    if out is None:
        if not in_place:
            raise _Fail("no output: give -o OUT (or --in-place to overwrite the input)")
        return Path(src)
    p = Path(out)
    if not in_place:
        inputs = {_resolve(f) for f in _input_files(doc)} | {_resolve(Path(src))}
        if _resolve(p) in inputs:
            raise _Fail(f"{out} is the input; pass --in-place to overwrite it")
    return p


def _same_family(a: str, b: str) -> bool:
    return a == b or {a, b} == {"gltf", "glb"}


def _write(out: Path, doc, fmt: str | None, *, tracks=None, euler=None, degrees=True):
    import slerp.io

    ofmt = slerp.io.format_of(out, fmt)
    if not _same_family(doc.format, ofmt) and tracks is None:
        tracks = doc.tracks
    return slerp.io.write(out, doc, format=ofmt, tracks=tracks, euler=euler, degrees=degrees)


def _emit(as_json: bool, quiet: bool, summary: dict, lines: list[str]) -> None:
    if as_json:
        click.echo(json.dumps(summary, indent=2))
    elif not quiet:
        for ln in lines:
            click.echo(ln)


def _deg(x: float) -> str:
    return f"{math.degrees(x):.6g}°"


_format_opt = click.option(
    "--format",
    "in_format",
    type=click.Choice(["gltf", "glb", "bvh", "csv", "json"]),
    help="Input format (default: from the extension).",
)
_out_format_opt = click.option(
    "--out-format",
    type=click.Choice(["gltf", "glb", "bvh", "csv", "json"]),
    help="Output format (default: from the extension of OUT).",
)
_output_opt = click.option("-o", "--output", "out", metavar="OUT", help="The file to write.")
_in_place_opt = click.option(
    "--in-place", is_flag=True, help="Allow writing over the input (OUT defaults to FILE)."
)
_quiet_opt = click.option("-q", "--quiet", is_flag=True, help="No progress bar, no summary text.")
_json_opt = click.option("--json", "as_json", is_flag=True, help="Print a JSON summary.")
_track_opt = click.option(
    "--track",
    "names",
    multiple=True,
    metavar="NAME",
    help="Only this track (a name or a glob such as 'Survey/*'); repeatable.",
)


# --- inspect ------------------------------------------------------------------------------------


@main.command()
@click.argument("file", type=click.Path(dir_okay=False))
@_format_opt
@_track_opt
@_json_opt
@_guard
def inspect(file: str, in_format: str | None, names: tuple[str, ...], as_json: bool) -> None:
    """Show the rotation tracks of FILE.

    For each track: its keys, time range, the interpolation the file declares, the largest
    angle between consecutive keys (and when), the sign flips between consecutive keys
    (q·q' < 0, as stored), and the keys that were not of unit length (normalised on read).

    \b
    Examples:
      slerp inspect Fox.glb
      slerp inspect 01_01.bvh --track 'Left*'
      slerp inspect walk.csv --json
    """
    from slerp.io import ops

    doc = _read(file, in_format)
    rows = [ops.summarize(t) for t in ops.select(doc, list(names))]
    summary: dict[str, Any] = {
        "file": file,
        "format": doc.format,
        "tracks": [r.as_dict() for r in rows],
    }
    lines = [f"{file}: {doc.format}, {len(doc.tracks)} rotation track(s)"]
    if doc.frame_time:
        summary["frame_time"] = doc.frame_time
        summary["positions"] = [
            {"name": p.name, "channels": list(p.channels)} for p in doc.positions
        ]
        n = max(len(t) for t in doc.tracks) if doc.tracks else 0
        lines.append(
            f"  {n} frames, frame time {doc.frame_time:g} s ({1 / doc.frame_time:.6g} fps); "
            f"positions: "
            + (", ".join(f"{p.name} ({' '.join(p.channels)})" for p in doc.positions) or "none")
        )
    for w in doc.warnings:
        lines.append(f"  warning: {w}")
    if rows:
        wname = max(10, *(len(r.name) for r in rows))
        lines.append(
            f"  {'track':<{wname}}  {'keys':>6}  {'start':>9}  {'end':>9}  {'method':<11}  "
            f"{'largest step':>22}  {'flips':>5}  {'non-unit':>8}"
        )
        for r in rows:
            at = "" if r.largest_step_at is None else f" at {r.largest_step_at:g} s"
            order = f" {r.seq}" if r.seq else ""
            lines.append(
                f"  {r.name:<{wname}}  {r.keys:>6}  {r.start:>9.6g}  {r.end:>9.6g}  "
                f"{r.method + order:<11}  {f'{r.largest_step_deg:.4g}°{at}':>22}  "
                f"{r.sign_flips:>5}  {r.non_unit_keys:>8}"
            )
    _emit(as_json, False, summary, lines)


# --- resample -----------------------------------------------------------------------------------

_METHODS = ["step", "nlerp", "slerp", "squad", "bezier", "lin_euler", "lin_mat", "cubicspline"]


@main.command()
@click.argument("file", type=click.Path(dir_okay=False))
@_output_opt
@click.option("--fps", type=float, required=True, help="Samples per second.")
@click.option(
    "--method",
    type=click.Choice(_METHODS),
    help="Interpolation to sample with (default: each track's declared method).",
)
@click.option(
    "--by",
    type=click.Choice(["time", "angle"]),
    default="time",
    show_default=True,
    help="Samples uniform in time, or uniform in swept angle (same count).",
)
@click.option(
    "--keep-keys/--grid-only",
    default=None,
    help="Also sample at the original key times, so the result passes through every key "
    "(default for keyframed input: glTF, CSV, JSON), or only on the frame grid (default for "
    "BVH input, whose frames are samples, not keys; BVH output is always grid only).",
)
@_track_opt
@_format_opt
@_out_format_opt
@_in_place_opt
@_quiet_opt
@_json_opt
@_guard
def resample(
    file: str,
    out: str | None,
    fps: float,
    method: str | None,
    by: str,
    keep_keys: bool | None,
    names: tuple[str, ...],
    in_format: str | None,
    out_format: str | None,
    in_place: bool,
    quiet: bool,
    as_json: bool,
) -> None:
    """Sample rotation tracks densely at a frame rate, with a chosen method.

    Every rotation track (or those named with --track) is evaluated at FPS samples per
    second from its first key to its last and written in the format of OUT: glTF as
    LINEAR samples (other channels untouched), BVH as Euler channels in each joint's own
    order (all joints and the root translation on the new frame grid), CSV/JSON as keys.

    \b
    Examples:
      slerp resample Fox.glb -o fox60.glb --fps 60 --method squad
      slerp resample 01_01.bvh -o 01_01_30.bvh --fps 30
      slerp resample walk.json -o dense.json --fps 120 --by angle --track hip
    """
    import slerp.io
    from slerp.io import ops

    if not (math.isfinite(fps) and fps > 0):
        raise _Fail(f"--fps must be a positive number, got {fps:g}")
    doc = _read(file, in_format)
    dst = _output(file, out, in_place, doc)
    ofmt = slerp.io.format_of(dst, out_format)
    chosen = ops.select(doc, list(names))
    uniform = ofmt == "bvh"
    if keep_keys is None:
        keep_keys = doc.format != "bvh"
    if uniform and doc.format != "bvh":
        keep_keys = False
    prog = _Progress(len(doc.tracks), "resampling", quiet)
    try:
        if uniform and doc.format == "bvh":
            new, report = ops.resample(
                doc, fps, method=method, by=by, names=list(names), uniform=True, progress=prog
            )
        else:
            new, report = ops.resample(
                doc,
                fps,
                method=method,
                by=by,
                names=list(names),
                keep_keys=keep_keys,
                uniform=False,
                progress=prog,
            )
    finally:
        prog.close()
    subset = None
    if not _same_family(doc.format, ofmt):
        keep = {t.name for t in chosen}
        subset = [t for t in new.tracks if t.name in keep]
    written = _write(dst, new, out_format, tracks=subset)
    summary = {
        "input": file,
        "output": [str(p) for p in written],
        "fps": fps,
        "method": method or "declared",
        "by": by,
        "tracks": [{"name": n, "keys_before": a, "keys_after": b} for n, a, b in report],
    }
    lines = [f"{n}: {a} -> {b} keys" for n, a, b in report]
    lines.append(f"wrote {', '.join(str(p) for p in written)}")
    _emit(as_json, quiet, summary, lines)


# --- simplify -----------------------------------------------------------------------------------


def _measure(files, out: Path, fmt: str, method: str, originals) -> dict[str, float]:
    """Largest error of each simplified track measured on the encoded output itself: the files
    are written to a scratch folder, read back, and interpolated with ``method`` at every
    original key time."""
    import numpy as np

    import slerp
    import slerp.io

    res = {}
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        for p, data in files:
            rel = Path(p).resolve().relative_to(out.resolve().parent)
            (root / rel).parent.mkdir(parents=True, exist_ok=True)
            (root / rel).write_bytes(data)
        back = slerp.io.read(root / out.name, format=fmt)
        by = {t.name: t for t in back.tracks}
        for t in originals:
            b = by.get(t.name)
            if b is None:  # pragma: no cover - the writer keeps names
                raise _Fail(f"track {t.name!r} is missing from the written file", 2)
            tr = b.to_track(method=method if len(b) > 1 else None)
            res[t.name] = float(np.max(slerp.angle_between(tr(t.times), t.rotations)))
    return res


@main.command()
@click.argument("file", type=click.Path(dir_okay=False))
@_output_opt
@click.option(
    "--tolerance",
    required=True,
    metavar="ANGLE",
    help="Largest error allowed at any original frame: 0.1deg, 0.002rad, or a number of degrees.",
)
@click.option(
    "--method",
    type=click.Choice(["slerp", "squad", "bezier", "nlerp", "step"]),
    default="slerp",
    show_default=True,
    help="Interpolation the kept keys will be played with (glTF: slerp or step).",
)
@_track_opt
@_format_opt
@_out_format_opt
@_in_place_opt
@_quiet_opt
@_json_opt
@_guard
def simplify(
    file: str,
    out: str | None,
    tolerance: str,
    method: str,
    names: tuple[str, ...],
    in_format: str | None,
    out_format: str | None,
    in_place: bool,
    quiet: bool,
    as_json: bool,
) -> None:
    """Remove keyframes while staying within an angular tolerance.

    Keeps as few keys as the search finds such that re-interpolating them with METHOD stays
    within the tolerance of the track at every original frame (a true bound, checked at all
    of them — not only against each key's neighbours); first and last keys are kept. The
    largest error reported is measured on the written file itself, read back. BVH stores a
    frame every frame time, so write the result as glTF, CSV or JSON.

    \b
    Examples:
      slerp simplify Fox.glb -o fox_small.glb --tolerance 0.1deg
      slerp simplify 01_01.bvh -o 01_01.json --tolerance 0.5deg --method squad
    """
    import slerp.io
    from slerp.io import ops

    try:
        tol = ops.parse_tolerance(tolerance)
    except ValueError as e:
        raise _Fail(f"--tolerance: {e}") from None
    doc = _read(file, in_format)
    dst = _output(file, out, in_place, doc)
    ofmt = slerp.io.format_of(dst, out_format)
    if ofmt == "bvh":
        raise _Fail(
            "BVH stores one frame every frame time, so it cannot hold simplified keys; "
            "write glTF, CSV or JSON (-o out.glb / out.csv / out.json)"
        )
    if ofmt in ("gltf", "glb") and method not in ("slerp", "step"):
        raise _Fail(
            f"glTF has no {method} interpolation (LINEAR is slerp, STEP is step); use "
            f"--method slerp, or write JSON, which records the method"
        )
    chosen = ops.select(doc, list(names))
    subset_names = {t.name for t in chosen}
    target = tol
    for _attempt in range(4):
        prog = _Progress(len(chosen), "simplifying", quiet)
        try:
            new, report = ops.simplify(doc, target, method=method, names=list(names), progress=prog)
        finally:
            prog.close()
        subset = None
        if not _same_family(doc.format, ofmt):
            subset = [t for t in new.tracks if t.name in subset_names]
        files = slerp.io.encode(dst, new, format=ofmt, tracks=subset)
        measured = _measure(files, dst, ofmt, method, chosen)
        worst = max(measured.values(), default=0.0)
        if worst <= tol:
            break
        # storage rounding (float32, normalised integers) pushed a frame over: tighten
        target = max(0.0, target - (worst - tol) - 1e-9)
    else:
        raise _Fail(
            f"the output format's rounding keeps the error at {_deg(worst)}, above the "
            f"tolerance {_deg(tol)}",
        )
    written = slerp.io.write(dst, new, format=ofmt, tracks=subset)
    rows = [(n, a, b, measured[n]) for n, a, b, _ in report]
    total_a = sum(r[1] for r in rows)
    total_b = sum(r[2] for r in rows)
    summary = {
        "input": file,
        "output": [str(p) for p in written],
        "tolerance_rad": tol,
        "tolerance_deg": math.degrees(tol),
        "method": method,
        "keys_before": total_a,
        "keys_after": total_b,
        "max_error_rad": worst,
        "max_error_deg": math.degrees(worst),
        "tracks": [
            {
                "name": n,
                "keys_before": a,
                "keys_after": b,
                "max_error_rad": e,
                "max_error_deg": math.degrees(e),
            }
            for n, a, b, e in rows
        ],
    }
    lines = [f"{n}: {a} -> {b} keys, max error {_deg(e)}" for n, a, b, e in rows]
    lines.append(
        f"total: {total_a} -> {total_b} keys; largest error over all original frames "
        f"{_deg(worst)} (tolerance {_deg(tol)})"
    )
    lines.append(f"wrote {', '.join(str(p) for p in written)}")
    _emit(as_json, quiet, summary, lines)


# --- convert ------------------------------------------------------------------------------------


@main.command()
@click.argument("file", type=click.Path(dir_okay=False))
@_output_opt
@click.option(
    "--euler",
    metavar="SEQ",
    help="BVH: every joint's channel order (e.g. ZXY); CSV/JSON: write Euler angles in SEQ "
    "(ZYX intrinsic, zyx extrinsic) instead of quaternions.",
)
@click.option(
    "--degrees/--radians", default=True, show_default=True, help="Unit of CSV/JSON Euler angles."
)
@_track_opt
@_format_opt
@_out_format_opt
@_in_place_opt
@_quiet_opt
@_json_opt
@_guard
def convert(
    file: str,
    out: str | None,
    euler: str | None,
    degrees: bool,
    names: tuple[str, ...],
    in_format: str | None,
    out_format: str | None,
    in_place: bool,
    quiet: bool,
    as_json: bool,
) -> None:
    """Convert between formats and Euler orders.

    The same format in and out (and no --euler) is a lossless round trip: an unchanged file
    comes out byte for byte. Between formats the rotation tracks are carried over (a BVH
    from another format needs tracks sharing one evenly spaced frame grid: resample first).

    \b
    Examples:
      slerp convert 01_01.bvh -o 01_01.json
      slerp convert 01_01.bvh -o 01_01_xyz.bvh --euler XYZ
      slerp convert walk.csv -o walk.glb
      slerp convert Fox.glb -o fox.csv --euler ZYX --degrees --track 'Walk/*'
    """
    import slerp.io
    from slerp.io import ops

    doc = _read(file, in_format)
    dst = _output(file, out, in_place, doc)
    ofmt = slerp.io.format_of(dst, out_format)
    chosen = ops.select(doc, list(names))
    subset = None if (_same_family(doc.format, ofmt) and not names) else chosen
    if subset is not None and _same_family(doc.format, ofmt):
        subset = None if len(chosen) == len(doc.tracks) else chosen
        if subset is not None and ofmt in ("gltf", "glb", "bvh"):
            raise _Fail(
                "--track with the same format in and out would drop nothing from a "
                f"{ofmt.upper()} (its other channels are kept); convert to CSV or JSON"
            )
    written = slerp.io.write(
        dst,
        doc,
        format=ofmt,
        tracks=subset if subset is not None else None,
        euler=euler,
        degrees=degrees,
    )
    summary = {
        "input": file,
        "output": [str(p) for p in written],
        "from": doc.format,
        "to": ofmt,
        "tracks": len(chosen),
        "euler": euler,
    }
    _emit(
        as_json,
        quiet,
        summary,
        [
            f"{len(chosen)} track(s): {doc.format} -> {ofmt}",
            f"wrote {', '.join(map(str, written))}",
        ],
    )


# --- interpolate --------------------------------------------------------------------------------


def _numbers(text: str, n: int, opt: str) -> list[float]:
    parts = [p for p in text.replace(",", " ").split() if p]
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise _Fail(f"{opt} {text!r}: expected {n} numbers separated by commas") from None
    if len(vals) != n or not all(math.isfinite(v) for v in vals):
        raise _Fail(f"{opt} {text!r}: expected {n} finite numbers, got {len(vals)}")
    return vals


@main.command()
@click.option("--from", "q_from", required=True, metavar="Q", help="Start: x,y,z,w (or Euler).")
@click.option("--to", "q_to", required=True, metavar="Q", help="End: x,y,z,w (or Euler).")
@click.option(
    "--steps", type=click.IntRange(min=1), required=True, help="Steps: N+1 frames, t = k/N."
)
@click.option(
    "--method",
    type=click.Choice(["step", "nlerp", "slerp", "squad", "bezier", "lin_euler", "lin_mat"]),
    default="slerp",
    show_default=True,
)
@click.option(
    "--euler",
    metavar="SEQ",
    help="--from/--to are Euler angles in SEQ (ZYX intrinsic, zyx extrinsic); frames are "
    "printed as Euler angles in SEQ too.",
)
@click.option("--degrees", is_flag=True, help="Euler angles in degrees (default radians).")
@click.option(
    "--format",
    "out_format",
    type=click.Choice(["csv", "json"]),
    default="csv",
    show_default=True,
    help="Output layout (see slerp.io: time,x,y,z,w or time,euler_SEQ_unit_1..3).",
)
@click.option("--json", "as_json", is_flag=True, help="Same as --format json.")
@_guard
def interpolate(
    q_from: str,
    q_to: str,
    steps: int,
    method: str,
    euler: str | None,
    degrees: bool,
    out_format: str,
    as_json: bool,
) -> None:
    """Interpolate between two rotations; frames as CSV or JSON on stdout.

    Quaternions are x,y,z,w (scalar last; normalised if within 0.0077 of unit length).
    Frames are at t = 0, 1/N, ..., 1.

    \b
    Examples:
      slerp interpolate --from 0,0,0,1 --to 0,0,1,0 --steps 4
      slerp interpolate --from 0,0,0 --to 90,0,0 --euler ZYX --degrees --steps 3 --json
      slerp interpolate --from 0,0,0 --to 120,40,-30 --euler ZYX --degrees --steps 8 \\
          --method lin_euler
    """
    import numpy as np

    import slerp
    from slerp.io import Document, RotationTrack, _table
    from slerp.io._model import UNIT_ERROR

    if euler is not None:
        a = _numbers(q_from, 3, "--from")
        b = _numbers(q_to, 3, "--to")
        tr = slerp.Track.from_euler([0.0, 1.0], euler, [a, b], degrees=degrees, method=method)
    else:
        if method == "lin_euler":
            raise _Fail("--method lin_euler interpolates Euler angles: give --euler SEQ")
        qs = []
        for opt, text in (("--from", q_from), ("--to", q_to)):
            q = np.array(_numbers(text, 4, opt))
            n = float(np.linalg.norm(q))
            if abs(n - 1) > UNIT_ERROR:
                raise _Fail(f"{opt} {text!r} is not a unit quaternion x,y,z,w (norm {n:.6g})")
            qs.append(q / n)
        tr = slerp.Track([0.0, 1.0], np.stack(qs), method)
    t = np.linspace(0.0, 1.0, steps + 1)
    q = tr(t)
    rt = RotationTrack(name="interpolated", times=t, rotations=q, method="slerp")
    doc = Document(tracks=[rt], format="tracks")
    fmt = "json" if as_json else out_format
    if fmt == "csv":
        data = _table.write_csv(doc, None, euler, degrees)
    else:
        data = _table.write_json(doc, None, euler, degrees)
    click.echo(data.decode("utf-8"), nl=False)


# --- the lecture, seen: demo and report ----------------------------------------------------------


@main.command()
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False),
    default=None,
    help="Where to write the report (default: artifacts/slerp-report.html).",
)
@_guard
def demo(output: str | None) -> None:
    """The lecture's methods on built-in rotations: tables here, the full report in a browser.

    \b
    Prints, between two rotations, LinEuler, LinMat, Lerp, nlerp and Slerp at t = 0, 0.25,
    0.5, 0.75, 1 (angle reached, angle of each step, distance from the unit sphere); through a
    series of keys, piecewise slerp, squad and bezier (angular speed on both sides of each key)
    and the frames allocated by angle. Then writes the HTML report (figures, numbers, a 3D
    viewer) for the same built-in set and prints where.

    \b
    Example:
      slerp demo
      slerp demo -o /tmp/slerp.html
    """
    from slerp.demo import print_series, print_table
    from slerp.report import DEFAULT_PATH, build_report

    print_table()
    print_series()
    r = build_report(output or DEFAULT_PATH)
    click.echo(f"report written to {r.path} (open it in a browser)")


@main.command()
@click.argument("file", required=False, type=click.Path(dir_okay=False))
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False),
    default="report.html",
    show_default=True,
    help="The HTML file to write.",
)
@click.option(
    "--methods",
    default=None,
    help="Methods to show, comma-separated (e.g. 'slerp,squad,bezier'); default: all.",
)
@click.option(
    "--track",
    "track",
    default=None,
    help="The track of FILE to show (default: the one that turns most).",
)
@_guard
def report(file: str | None, output: str, methods: str | None, track: str | None) -> None:
    """Build the HTML report for the keys of FILE (any format slerp reads), or for the
    built-in keyframe set when no FILE is given.

    \b
    One self-contained HTML file (works offline, from disk): the lecture's figures measured -
    LERP vs SLERP, the paths of every method on the sphere, speed profiles, a series of keys
    with slerp / squad / bezier, frames by angle - and a 3D viewer playing each method side
    by side.

    \b
    Examples:
      slerp report -o report.html
      slerp report Fox.glb -o fox.html --track 'Survey/b_Hip_01'
      slerp report 01_01.bvh -o hips.html --track Hips --methods slerp,squad
    """
    from slerp.report import build_report, report_from_file

    if file is None:
        if track is not None:
            raise _Fail("--track needs a FILE to pick the track from")
        r = build_report(output, methods=methods)
    else:
        r = report_from_file(file, output, methods=methods, track=track)
    click.echo(f"report written to {r.path}")


if __name__ == "__main__":  # pragma: no cover
    main()
