"""Thread and SIMD settings of the Rust kernels."""

from __future__ import annotations

from slerp import _core
from slerp.errors import InvalidArgumentError


def set_threads(n: int | None = None) -> None:
    """Limit the threads the batch kernels use; ``None`` restores the default (every core).

    Kernels run on the calling thread below 32,768 items whatever this says: threads only
    pay for themselves on larger batches.

    Examples
    --------
    >>> import slerp
    >>> slerp.set_threads(1); slerp.get_threads()
    1
    >>> slerp.set_threads(None)
    """
    if n is not None and (not isinstance(n, int) or isinstance(n, bool) or n < 1):
        raise InvalidArgumentError(f"n must be a positive integer or None, got {n!r}")
    _core.set_threads(n)


def get_threads() -> int:
    """The number of threads the batch kernels use."""
    return int(_core.get_threads())


def simd_level() -> str:
    """The SIMD code path the kernels take on this machine: ``"avx512"``, ``"avx2"``,
    ``"sse2"`` or ``"portable"``. The results are the same on every path (no fused
    multiply-add is used); only the speed differs."""
    return str(_core.simd_level())
