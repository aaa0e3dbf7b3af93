"""What one call may make from a count, a rate or a span of times.

A count (``Track.sample(n)``), a rate (``Clip.resample(fps=...)``, ``slerp.keyframes.resample``,
``positions``) or an array of times against many joints (``Clip.sample``) asks for output
that its argument does not hold: ``fps=1e8`` on a 2 s clip is 200 million poses. Every such
call counts its *samples* — one value of one track or joint at one time (a pose of J joints at
M times is M × J samples) — before anything is allocated, and refuses more than
:data:`MAX_SAMPLES` with an :class:`~slerp.errors.InvalidArgumentError` naming the limit and
how to raise it. The command line has the same limit (it calls these functions).

:data:`MAX_SAMPLES` is a module setting, read at each call: ``slerp.limits.MAX_SAMPLES =
10**9`` raises it for this process; the environment variable ``SLERP_MAX_SAMPLES`` sets its
value when slerp is imported (so also for the ``slerp`` command; a value that is not a
positive whole number makes every call the limit applies to raise that, until the setting is
assigned). Beyond what memory holds, a call raises :class:`MemoryError` — never a Rust panic.

>>> import numpy as np, slerp
>>> clip = slerp.Clip(slerp.Skeleton(["a"], [-1]),
...                   scales={"a": ([0.0, 2.0], [[1, 1, 1], [2, 2, 2]])})
>>> try:
...     clip.resample(fps=1e8)
... except slerp.InvalidArgumentError as e:
...     print(e)  # doctest: +NORMALIZE_WHITESPACE
Clip.resample(fps=1e+08) gives 2e+08 samples (2e+08 frames); the limit is 10,000,000
samples: raise slerp.limits.MAX_SAMPLES (or set SLERP_MAX_SAMPLES) to allow more
>>> slerp.limits.MAX_SAMPLES = 10**9   # this process allows more
>>> slerp.limits.MAX_SAMPLES = slerp.limits.DEFAULT_MAX_SAMPLES
"""

from __future__ import annotations

import math
import os

from slerp.errors import InvalidArgumentError

__all__ = ["DEFAULT_MAX_SAMPLES", "MAX_SAMPLES", "check_samples", "frame_count"]

#: The default of :data:`MAX_SAMPLES`: 10 million samples are 320 MB of float64 quaternions
#: (a clip's poses, with translations and scales, 800 MB).
DEFAULT_MAX_SAMPLES = 10_000_000


def _from_environment() -> tuple[int, str | None]:
    """The limit ``SLERP_MAX_SAMPLES`` sets, and what is wrong with it (then the default
    stands in, and every call the limit applies to raises that problem instead)."""
    raw = os.environ.get("SLERP_MAX_SAMPLES")
    if raw is None or not raw.strip():
        return DEFAULT_MAX_SAMPLES, None
    s = raw.strip().replace("_", "")
    if not s.isascii() or not s.isdigit() or int(s) < 1:
        return DEFAULT_MAX_SAMPLES, (
            f"the environment variable SLERP_MAX_SAMPLES must be a positive whole number of "
            f"samples, got {raw!r}"
        )
    return int(s), None


#: The most samples one call makes (see the module's text). A module setting: assign to it.
MAX_SAMPLES: int
MAX_SAMPLES, _ENV_PROBLEM = _from_environment()


def check_samples(count: float, what: str, detail: str = "") -> None:
    """Raise :class:`~slerp.errors.InvalidArgumentError` when ``count`` samples (a float: it
    may be huge or infinite) are more than :data:`MAX_SAMPLES`; ``what`` names the call and
    ``detail`` says how the count comes about."""
    limit = MAX_SAMPLES
    if _ENV_PROBLEM is not None and limit == DEFAULT_MAX_SAMPLES:  # (not set here since)
        raise InvalidArgumentError(_ENV_PROBLEM)
    if count <= limit:  # (False for NaN)
        return
    how = f" ({detail})" if detail else ""
    raise InvalidArgumentError(
        f"{what} gives {count:.3g} samples{how}; the limit is {limit:,} samples: raise "
        f"slerp.limits.MAX_SAMPLES (or set SLERP_MAX_SAMPLES) to allow more"
    )


def frame_count(duration: float, fps: float, what: str, per_frame: int = 1) -> int:
    """The frames ``start + k / fps`` within ``duration`` seconds, ``floor(duration · fps)
    + 1`` (up to 1e-9 of a frame), checked with ``per_frame`` samples each (the joints of a
    pose) against :data:`MAX_SAMPLES` before anything is allocated (also when the duration
    overflows, as a clip spanning ±1e308 s does)."""
    frames = math.floor(duration * fps + 1e-9) + 1 if math.isfinite(duration * fps) else math.inf
    check_samples(
        frames * max(per_frame, 1),
        what,
        f"{frames:.6g} frames × {per_frame} joints" if per_frame != 1 else f"{frames:.6g} frames",
    )
    return int(frames)
