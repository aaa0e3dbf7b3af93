"""float32 slerp in float32 arithmetic (``arithmetic="storage"``) beside float64 slerp.

Run: ``.venv/bin/python bench/f32_storage.py`` (``SLERP_SIMD=avx2`` or ``sse2`` for a narrower
path). N = 10**6 pairs, own t, ``out=`` given; best of 7 calls, three interleaved rounds per
thread count, so each ratio compares rates taken moments apart on a loaded machine.
"""

from __future__ import annotations

import time

import numpy as np

import slerp


def best(f, k=7):
    b = 1e9
    for _ in range(k):
        s = time.perf_counter()
        f()
        b = min(b, time.perf_counter() - s)
    return b


def main(n: int = 10**6) -> None:
    rng = np.random.default_rng(1)
    q0 = slerp.normalize(rng.normal(size=(n, 4)))
    q1 = slerp.normalize(rng.normal(size=(n, 4)))
    t = rng.uniform(0, 1, n)
    a32, b32, t32 = q0.astype(np.float32), q1.astype(np.float32), t.astype(np.float32)
    o64, o32 = np.empty_like(q0), np.empty_like(a32)
    for th in (1, 2):
        slerp.set_threads(th)
        cells = []
        for _ in range(3):
            x = best(lambda: slerp.slerp(q0, q1, t, out=o64))
            y = best(lambda: slerp.slerp(a32, b32, t32, out=o32, arithmetic="storage"))
            cells.append(f"{n / x / 1e6:.0f} / {n / y / 1e6:.0f} M/s ({x / y:.2f}x)")
        print(f"{slerp.simd_level()}, {th} thread(s): f64 / f32 storage: " + "; ".join(cells))
    slerp.set_threads(None)


if __name__ == "__main__":
    main()
