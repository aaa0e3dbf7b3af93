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
    """The SIMD code path the kernels take: ``"avx512"``, ``"avx2"``, ``"sse2"`` (x86_64's
    baseline) or ``"portable"`` (other machines).

    It is the widest path the CPU has, unless the environment variable ``SLERP_SIMD`` names a
    narrower one (``SLERP_SIMD=avx2`` or ``SLERP_SIMD=sse2``, read once when slerp is
    imported), so that one machine can measure every path. The results are the same bits on
    every path (no fused multiply-add is used); only the speed differs. A ``SLERP_SIMD`` that
    is not a path name, or names a path the CPU lacks, makes ``import slerp`` raise
    :class:`~slerp.InvalidArgumentError`.

    Examples
    --------
    >>> import slerp
    >>> slerp.simd_level() in ("avx512", "avx2", "sse2", "portable")
    True
    """
    return str(_core.simd_level())


def _check_simd_env() -> None:
    """Raise when ``SLERP_SIMD`` cannot be honoured (the core then takes the widest path)."""
    problem = _core.simd_env_error()
    if problem is not None:
        raise InvalidArgumentError(problem)


_check_simd_env()
