"""Building the report: choose the keys, measure, draw, write one HTML file atomically."""

from __future__ import annotations

import os
import re
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import slerp as sl
from slerp.errors import InvalidArgumentError
from slerp.report import compute, page
from slerp.report import viewer as vw

#: Where ``slerp demo`` writes the report, relative to the current directory.
DEFAULT_PATH = Path("artifacts") / "slerp-report.html"
#: At most this many keys are shown (figures, tables, viewer); longer tracks are thinned.
MAX_KEYS = 12


@dataclass
class ReportResult:
    """What :func:`build_report` wrote."""

    path: Path  #: the HTML file
    metrics: dict[str, float | None]  #: every number in the page, by name (as embedded)
    bytes: int = 0  #: size of the file
    seconds: float = 0.0  #: time the build took
    keys_total: int = 0  #: keys given
    keys_shown: list[int] = field(default_factory=list)  #: indices of the keys shown
    pair: tuple[int, int] | None = None  #: key indices of the two-rotation figures (None: built-in)
    skipped: dict[str, str] = field(default_factory=dict)  #: methods left out, and why
    source: str = ""  #: the sentence naming the keys


def builtin_keys() -> tuple[np.ndarray, np.ndarray]:
    """The built-in series of ``slerp demo``: times (s) ``(5,)`` and rotations ``(5, 4)``."""
    from slerp import demo

    return demo.SERIES_TIMES.copy(), sl.from_euler(demo.SEQ, demo.SERIES_EULER, degrees=True)


def builtin_pair() -> compute.Pair:
    """The built-in pair of ``slerp demo`` (intrinsic ZYX Euler angles, degrees)."""
    from slerp import demo

    q0 = sl.from_euler(demo.SEQ, demo.E0, degrees=True)
    q1 = sl.from_euler(demo.SEQ, demo.E1, degrees=True)
    src = (
        f"The two rotations are the built-in pair, ZYX Euler angles {demo.E0.tolist()}° and "
        f"{demo.E1.tolist()}°."
    )
    return compute.make_pair(q0, q1, src, e0=demo.E0, e1=demo.E1)


_ALIASES = {
    "lineuler": "lin_euler",
    "linmat": "lin_mat",
    "lerp": "lerp",
    "nlerp": "nlerp",
    "slerp": "slerp",
    "piecewiseslerp": "slerp",
    "squad": "squad",
    "bezier": "bezier",
    "beziertthird": "bezier",
    "bezierthird": "bezier",
    "bezierliteral": "bezier_literal",
}
ALL_METHODS = tuple(dict.fromkeys([*compute.PAIR_METHODS, *compute.SERIES_METHODS]))


def resolve_methods(methods: Any) -> tuple[list[str], list[str]]:
    """The two-rotation and keyframe methods selected by ``methods`` (None: all). Names are
    those of :data:`ALL_METHODS`, case-insensitive, or the lecture's (``LinEuler``,
    ``Bezier (literal)``, ...); a string may list several, separated by commas or spaces."""
    if methods is None:
        return list(compute.PAIR_METHODS), list(compute.SERIES_METHODS)
    if isinstance(methods, str):
        methods = [m for m in re.split(r"[,\s]+", methods) if m]
    chosen: list[str] = []
    for m in methods:
        if not isinstance(m, str):
            raise TypeError(f"methods must be names (strings), got {m!r}")
        key = _ALIASES.get(re.sub(r"[^a-z]", "", m.lower()))
        if key is None:
            raise InvalidArgumentError(
                f"unknown method {m!r} in methods; choose from {', '.join(ALL_METHODS)}"
            )
        if key not in chosen:
            chosen.append(key)
    if not chosen:
        raise InvalidArgumentError(f"methods is empty; choose from {', '.join(ALL_METHODS)}")
    pair = [m for m in compute.PAIR_METHODS if m in chosen]
    series = [m for m in compute.SERIES_METHODS if m in chosen]
    return pair, series


def _slug(name: str) -> str:
    s = re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")
    return s or "track"


def _extra_tracks(tracks: Any) -> dict[str, tuple[str, sl.Track]]:
    """User tracks by metric id: (label, Track)."""
    if tracks is None:
        return {}
    items = (
        list(tracks.items())
        if isinstance(tracks, Mapping)
        else [(f"track {i + 1} ({getattr(t, 'method', '?')})", t) for i, t in enumerate(tracks)]
        if isinstance(tracks, Sequence)
        else None
    )
    if items is None:
        raise TypeError("tracks must be a mapping name -> slerp.Track or a sequence of them")
    out: dict[str, tuple[str, sl.Track]] = {}
    for label, tr in items:
        if not isinstance(tr, sl.Track):
            raise TypeError(f"tracks[{label!r}] must be a slerp.Track, got {type(tr).__name__}")
        sid = "track_" + _slug(str(label))
        while sid in out:
            sid += "_"
        out[sid] = (str(label), tr)
    return out


def _write_atomic(path: Path, text: str) -> int:
    """Write ``text`` atomically, with the mode a plain write gives (``0666 & ~umask``)."""
    from slerp.io._atomic import write_atomic

    path.parent.mkdir(parents=True, exist_ok=True)
    data = text.encode("utf-8")
    write_atomic(path, data)
    return len(data)


def _clean(metrics: dict[str, float]) -> dict[str, float | None]:
    return {k: (float(v) if np.isfinite(v) else None) for k, v in metrics.items()}


def build_report(
    output_path: str | os.PathLike[str],
    *,
    keys: Any = None,
    times: Any = None,
    tracks: Any = None,
    methods: Any = None,
    title: str | None = None,
    source: str | None = None,
    clip: sl.Clip | None = None,
    clip_unit: str = "m",
    resample_fps: float = 10.0,
) -> ReportResult:
    """Write the report, one self-contained HTML file, to ``output_path`` (atomically: a
    temporary file in the same folder, then ``os.replace``); parent folders are created.

    Parameters
    ----------
    keys : array_like (K, 4), optional
        Key rotations (unit quaternions, x y z w), K ≥ 2; default the built-in set
        (:func:`builtin_keys`). More than :data:`MAX_KEYS` keys are thinned to MAX_KEYS,
        evenly spaced by index (first and last kept).
    times : array_like (K,), optional
        Key times in seconds, strictly increasing; default 0, 1, 2, ...
    tracks : mapping name -> slerp.Track, or sequence of slerp.Track, optional
        Extra curves to compare in the series section (evaluated over the keys' time range,
        which they must cover). Without ``keys``, the first track's keys are the keys.
    methods : sequence of str or str, optional
        Which methods to show (see :func:`resolve_methods`); default all. The chord-vs-angle
        figure (Lerp vs Slerp) is always shown.
    title : str, optional
        The page's title.
    source : str, optional
        One sentence naming where the keys come from (shown in the page).
    clip : slerp.Clip, optional
        Also show this clip's skeleton playing as a stick figure (section 6), beside the clip
        resampled at ``resample_fps`` keys per second with each of slerp, squad and bezier
        that ``methods`` selects (all three when it selects none of them), on one clock, with
        the per-joint error over time (:mod:`slerp.report.motion`).
    clip_unit : str
        The clip's length unit, as the page states it (default metres, glTF's).
    resample_fps : float
        Keys per second of the clip's resampled versions (default 10).

    The two-rotation sections use, for the built-in set, the built-in pair of ``slerp demo``;
    otherwise the first shown key and the shown key farthest from it.
    """
    t_start = time.perf_counter()
    pair_methods, series_methods = resolve_methods(methods)
    extra = _extra_tracks(tracks)
    notes: list[str] = []
    builtin = keys is None and not extra
    if keys is None and extra:
        first = next(iter(extra.values()))[1]
        keys, times = first.rotations, first.times if times is None else times
    if keys is None:
        times, keys = builtin_keys()
        source = source or (
            f"the built-in series of {len(keys)} keys and the built-in pair of slerp demo"
        )
    k_arr = np.asarray(keys, dtype=np.float64)
    if k_arr.ndim != 2 or k_arr.shape[1] != 4:
        raise InvalidArgumentError(f"keys must have shape (K, 4), got {k_arr.shape}")
    n_total = k_arr.shape[0]
    if n_total < 2:
        raise InvalidArgumentError(f"keys has {n_total} key(s): at least 2 are needed")
    t_arr = np.arange(n_total, dtype=np.float64) if times is None else np.asarray(times, float)
    # validates shapes, unit norms, finite and increasing times (slerp's own errors)
    sl.Track(t_arr, k_arr, "slerp")
    if compute.total_rotation(k_arr) == 0.0:
        raise InvalidArgumentError("keys are all one rotation: there is nothing to interpolate")
    idx = compute.pick_keys(t_arr, k_arr, MAX_KEYS)
    t_show, k_show = t_arr[idx], k_arr[idx]
    if len(idx) < n_total:
        notes.append(
            f"{len(idx)} of the {n_total} keys are shown (evenly spaced by index, first and "
            f"last kept), so that the figures stay readable."
        )
    source = source or f"{n_total} given keys"
    thin = (
        f"They are {len(idx)} of the track's {n_total} keys, evenly spaced by index."
        if len(idx) < n_total
        else ""
    )

    if builtin:
        pair = builtin_pair()
        pair_idx = None
    else:
        i, j = compute.pair_from_keys(k_show)
        ang = float(np.degrees(sl.angle_between(k_show[i], k_show[j])))
        which = f"key {i} and key {j}"
        if len(idx) < n_total:
            which = f"shown keys {i} and {j} (keys {idx[i]} and {idx[j]} of the {n_total})"
        pair = compute.make_pair(
            k_show[i],
            k_show[j],
            f"The two rotations are {which}: the first key, and the key farthest from it "
            f"({ang:.2f}°).",
        )
        pair_idx = (int(idx[i]), int(idx[j]))
    metrics = compute.analyse_pair(pair, pair_methods)

    series = compute.Series(times=t_show, keys=k_show, source=thin)
    sel_tracks = compute.series_tracks(t_show, k_show, series_methods)
    labels = {n: compute.SERIES_METHODS[n][2] for n in series_methods}
    for sid, (label, tr) in extra.items():
        sel_tracks[sid] = tr
        labels[sid] = label
    if sel_tracks:
        metrics.update(compute.analyse_series(series, sel_tracks, labels))

    # figures
    try:
        from slerp.report import figures as fg
    except ImportError as e:  # matplotlib is a dependency of the report only
        raise ImportError(
            f"the slerp report needs matplotlib ({e}); install it: pip install matplotlib"
        ) from e

    pair_colours = {n: fg.PAIR_STYLE[n][0] for n in compute.PAIR_METHODS}
    sstyle = fg.series_style(list(sel_tracks))
    series_colours = {n: c for n, (c, _) in sstyle.items()}
    figs = {"quarters": fg.fig_quarters(pair)}
    pair_axis = series_axis = 0
    if pair.methods:
        figs["pair_axis"], pair_axis = fg.fig_pair_axis(pair)
        figs["pair_quat"] = fg.fig_pair_quaternion(pair)
        figs["speed"] = fg.fig_speed(pair)
    if series.methods:
        figs["series_paths"], series_axis = fg.fig_series_paths(series, sstyle)
        figs["series_speed"] = fg.fig_series_speed(series, sstyle)
        figs["frames"] = fg.fig_frames(series)
    if {"squad", "bezier", "bezier_literal"} & set(series_methods):
        tcb, tcb_metrics = compute.tcb_demo()
        metrics.update(tcb_metrics)
        figs["tcb"] = fg.fig_tcb(tcb)

    datasets = []
    if pair.methods:
        datasets.append(vw.pair_dataset(pair, compute.PAIR_METHODS, pair_colours))
    if series.methods:
        datasets.append(vw.series_dataset(series, series_colours))

    motion = motion_data = None
    if clip is not None:
        from slerp.report import motion as mo

        if not isinstance(clip, sl.Clip):
            raise TypeError(f"clip must be a slerp.Clip, got {type(clip).__name__}")
        chosen = [m for m in mo.RESAMPLE_METHODS if m in series_methods] or list(
            mo.RESAMPLE_METHODS
        )
        motion = mo.analyse_motion(
            clip,
            clip_unit,
            methods=chosen,
            resample_fps=resample_fps,
            source=f"The clip {clip.name!r}: {len(clip.skeleton)} joints over "
            f"{clip.duration:g} s"
            + (" (a BVH does not state its length unit)." if clip_unit == "BVH units" else "."),
        )
        motion.labels = {n: compute.SERIES_METHODS[n][2] for n in chosen}
        mcol = {n: c for n, (c, _) in fg.series_style(chosen).items()}
        motion.colours = mcol
        metrics.update(mo.motion_metrics(motion))
        figs["motion_error"] = mo.fig_motion_error(motion, motion.labels, mcol)
        motion_data = {"datasets": [mo.motion_dataset(motion, motion.labels, mcol)]}

    clean = _clean(metrics)
    ctx = page.Context(
        title=title or "slerp report: interpolating rotations",
        source=source,
        pair=pair,
        series=series if series.methods else None,
        metrics=clean,
        figs=figs,
        pair_axis=pair_axis,
        series_axis=series_axis,
        viewer_data={"datasets": datasets},
        bundle=vw.bundle_text(),
        version=sl.__version__,
        notes=notes,
        motion=motion,
        motion_data=motion_data,
    )
    text = page.render(ctx, pair_colours, series_colours)
    path = Path(output_path)
    size = _write_atomic(path, text)
    return ReportResult(
        path=path,
        metrics=clean,
        bytes=size,
        seconds=time.perf_counter() - t_start,
        keys_total=n_total,
        keys_shown=[int(i) for i in idx],
        pair=pair_idx,
        skipped=dict(pair.skipped),
        source=source,
    )


def _track_rotation(rt: Any) -> float:
    rot = np.asarray(rt.rotations, dtype=np.float64)
    if rot.ndim != 2 or rot.shape[0] < 2:
        return -1.0
    return compute.total_rotation(sl.normalize(rot))


def pick_track(tracks: Sequence[Any], name: str | None, path: str = "the file") -> Any:
    """The track named ``name`` (exact, else case-insensitive), or by default the track with
    the largest total rotation (sum of the angles between consecutive keys; first on ties)."""
    if not tracks:
        raise InvalidArgumentError(f"{path} has no rotation tracks")
    if name is not None:
        for cmp in (lambda a: a, str.lower):
            hits = [t for t in tracks if cmp(str(t.name)) == cmp(name)]
            if hits:
                return hits[0]
        names = [str(t.name) for t in tracks]
        shown = ", ".join(repr(n) for n in names[:25]) + (" ..." if len(names) > 25 else "")
        raise InvalidArgumentError(f"{path} has no track named {name!r}; its tracks: {shown}")
    scores = [_track_rotation(t) for t in tracks]
    best = int(np.argmax(scores))
    if scores[best] < 0:
        raise InvalidArgumentError(f"{path} has no rotation track with 2 keys or more")
    return tracks[best]


def report_from_file(
    path: str | os.PathLike[str],
    output_path: str | os.PathLike[str],
    *,
    methods: Any = None,
    track: str | None = None,
    clip: str | None = None,
    resample_fps: float = 10.0,
    bvh_unit: Any = "cm",
) -> ReportResult:
    """The report for one rotation track of an animation file (any format
    :func:`slerp.io.read` reads): the track named ``track``, or the one with the largest total
    rotation. Its keys are normalised (files store them rounded) and thinned to
    :data:`MAX_KEYS` for the figures.

    Where the file has a skeleton (a joint hierarchy: glTF, BVH), the page also plays the
    clip named ``clip`` (default: the file's first clip) as a stick figure beside its
    versions resampled at ``resample_fps`` keys per second (see :func:`build_report`).
    Lengths are metres: a BVH's through ``bvh_unit`` (``"cm"``, the default, ``"m"``, ``"in"``
    or metres per BVH unit: see :func:`slerp.io.metres_per_bvh_unit`; checked for every file,
    it scales only the lengths of a format that is not in metres), or with ``bvh_unit=None``
    the BVH's own unit, which the file does not state."""
    from slerp import io as sio

    doc = sio.read(path)
    name = Path(path).name
    rt = pick_track(list(doc.tracks), track, name)
    keys = sl.normalize(np.asarray(rt.rotations, dtype=np.float64))
    times = np.asarray(rt.times, dtype=np.float64)
    if keys.shape[0] < 2:
        raise InvalidArgumentError(f"track {rt.name!r} of {name} has {keys.shape[0]} key: need 2")
    method = getattr(rt, "method", None)
    target = getattr(rt, "target", None)
    desc = f"track {rt.name!r}"
    if target and str(target) != str(rt.name):
        desc += f" (target {target})"
    src = (
        f"{desc} of {name}: {keys.shape[0]} keys over {times[-1] - times[0]:g} s"
        + (f", interpolated by the file as {method}" if method else "")
        + f" ({len(doc.tracks)} rotation track{'s' if len(doc.tracks) != 1 else ''} in the file)"
    )
    from slerp.report import motion as mo

    row = sio.formats.find(doc.format)
    unit = "m" if row is None or row.metres else f"{row.title} units"  # a BVH's own unit
    if bvh_unit is not None:  # the clips' lengths in metres
        clips, _ = sio.metric_clips(doc, bvh_unit)
        unit = "m"
    else:
        clips = doc.clips
    chosen = mo.pick_clip(clips, clip, name) if (clip is not None or clips) else None
    if chosen is not None and clip is None and not mo.has_hierarchy(chosen):
        chosen = None  # flat tracks (CSV, JSON): no skeleton to draw
    return build_report(
        output_path,
        keys=keys,
        times=times,
        methods=methods,
        title=f"slerp report: {name}, {rt.name}",
        source=src,
        clip=chosen,
        clip_unit=unit,
        resample_fps=resample_fps,
    )
