"""slerp against its peers, side by side in one process, on the same seeded inputs.

Run with ``make bench`` (installs the peers into .venv). Prints one table: operation, N,
dtype, threads, slerp's rate, each peer's rate and the ratio slerp/peer; beside each batch
row the bandwidth bound (bytes the operation must move ÷ the copy bandwidth measured in this
run) and slerp's rate as a fraction of it; then the machine. Medians of several runs after a
warm-up. ``--quick`` runs smaller sizes (for a smoke test); ``--markdown FILE`` also writes
the table as Markdown. ``--simd-paths`` also runs every kernel row on each narrower SIMD path
this CPU has (``SLERP_SIMD=avx2``, ``sse2``; a fresh interpreter each, no peers) and adds a
table of the rates per path, each with its ratio to the best peer of the widest path's run.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

import slerp

RNG_SEED = 20261213


def timeit(fn: Callable[[], object], repeat: int = 5, min_time: float = 0.05) -> float:
    """Median seconds per call, after one warm-up call; each sample loops to >= min_time."""
    fn()
    samples = []
    for _ in range(repeat):
        n = 0
        t0 = time.perf_counter()
        while True:
            fn()
            n += 1
            dt = time.perf_counter() - t0
            if dt >= min_time:
                break
        samples.append(dt / n)
    return statistics.median(samples)


def bandwidth(threads: int = 2) -> float:
    """Copy bandwidth in bytes/s (read + write counted), large arrays, one copy per thread at
    once (numpy releases the GIL while copying), so that the bound is the machine's, not one
    core's."""
    import threading

    n = 32 * 2**20 // threads
    src = [np.ones(n) for _ in range(threads)]
    dst = [np.empty_like(a) for a in src]

    def run() -> None:
        ts = [threading.Thread(target=np.copyto, args=(d, a)) for d, a in zip(dst, src)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()

    t = timeit(run, repeat=5, min_time=0.2)
    return 2 * sum(a.nbytes for a in src) / t


def units(rng, n, dtype=np.float64):
    q = rng.normal(size=(n, 4))
    return (q / np.linalg.norm(q, axis=1, keepdims=True)).astype(dtype)


@dataclass
class Row:
    op: str
    n: int
    dtype: str
    threads: int
    rate: float  # items/s
    peers: dict[str, float] = field(default_factory=dict)
    bytes_per_item: float | None = None


def peer_rates(
    fns: dict[str, Callable[[], object]], n: int, budget_n: int | None = None
) -> dict[str, float]:
    out = {}
    for name, (fn, m) in fns.items():
        try:
            out[name] = m / timeit(fn, repeat=3)
        except Exception as e:  # a peer that cannot do this row is reported, not fatal
            print(f"  ({name}: {type(e).__name__}: {e})", file=sys.stderr)
    return out


def two_point_rows(n: int, threads: int, with_peers: bool) -> list[Row]:
    rows = []
    rng = np.random.default_rng(RNG_SEED)
    for dt in (np.float64, np.float32):
        q0, q1 = units(rng, n, dt), units(rng, n, dt)
        t = rng.uniform(0, 1, n).astype(dt)
        isz = np.dtype(dt).itemsize
        for op, fn in (("slerp", slerp.slerp), ("nlerp", slerp.nlerp)):
            r = n / timeit(lambda fn=fn: fn(q0, q1, t))
            peers: dict[str, float] = {}
            if with_peers and dt == np.float64:
                peers = peer_rates(two_point_peers(op, q0, q1, t), n)
            rows.append(
                Row(f"{op} (pairs, own t)", n, np.dtype(dt).name, threads, r, peers, 13 * isz)
            )
        if dt == np.float64:
            r64 = rows[-2].rate
        else:
            # float32 in float32 arithmetic (opt-in), beside this run's float64 slerp
            r = n / timeit(lambda: slerp.slerp(q0, q1, t, arithmetic="storage"))
            rows.append(
                Row(
                    "slerp (pairs, own t), arithmetic='storage'",
                    n,
                    "float32",
                    threads,
                    r,
                    {"slerp float64": r64},
                    13 * isz,
                )
            )
    return rows


def two_point_peers(op, q0, q1, t):
    n = len(t)
    fns = {}
    m = min(n, 20000)
    try:
        import quaternion as npq

        a = npq.from_float_array(slerp.as_wxyz(q0))
        b = npq.from_float_array(slerp.as_wxyz(q1))
        if op == "slerp":
            fns["numpy-quaternion"] = (lambda: np.slerp_vectorized(a, b, t), n)
    except ImportError:
        pass
    try:
        import quaternionic

        qa = quaternionic.array(slerp.as_wxyz(q0))
        qb = quaternionic.array(slerp.as_wxyz(q1))
        if op == "slerp":
            fns["quaternionic"] = (lambda: quaternionic.slerp(qa, qb, t), n)
    except ImportError:
        pass
    try:
        from scipy.spatial.transform import Rotation

        ra, rb = Rotation.from_quat(q0[:m]), Rotation.from_quat(q1[:m])
        tm = t[:m]
        if op == "slerp":
            # scipy has no pairwise slerp: compose relative rotation ^ t (its algebra)
            fns["scipy (Rotation algebra)"] = (
                lambda: ra * Rotation.from_rotvec((ra.inv() * rb).as_rotvec() * tm[:, None]),
                m,
            )
    except ImportError:
        pass
    try:
        from pyglm import glm

        k = min(n, 20000)
        ga = [glm.quat(float(w), float(x), float(y), float(z)) for x, y, z, w in q0[:k]]
        gb = [glm.quat(float(w), float(x), float(y), float(z)) for x, y, z, w in q1[:k]]
        tk = [float(v) for v in t[:k]]
        f = glm.slerp if op == "slerp" else glm.lerp
        fns["PyGLM (loop)"] = (lambda: [f(x, y, s) for x, y, s in zip(ga, gb, tk)], k)
    except ImportError:
        pass
    fns["numpy (reference)"] = (
        (lambda: numpy_slerp(q0, q1, t)) if op == "slerp" else (lambda: numpy_nlerp(q0, q1, t)),
        n,
    )
    return fns


def numpy_slerp(q0, q1, t):
    d = np.einsum("ij,ij->i", q0, q1)
    s = np.where(d < 0, -1.0, 1.0)
    q1 = q1 * s[:, None]
    d = np.abs(d)
    om = np.arccos(np.clip(d, -1, 1))
    so = np.sin(om)
    small = so < 1e-12
    so = np.where(small, 1, so)
    a = np.where(small, 1 - t, np.sin((1 - t) * om) / so)
    b = np.where(small, t, np.sin(t * om) / so)
    return a[:, None] * q0 + b[:, None] * q1


def numpy_nlerp(q0, q1, t):
    d = np.einsum("ij,ij->i", q0, q1)
    q1 = q1 * np.where(d < 0, -1.0, 1.0)[:, None]
    r = (1 - t)[:, None] * q0 + t[:, None] * q1
    return r / np.linalg.norm(r, axis=1, keepdims=True)


def track_rows(k: int, m: int, threads: int, with_peers: bool) -> list[Row]:
    rng = np.random.default_rng(RNG_SEED + 1)
    steps = slerp.from_rotvec(rng.normal(size=(k - 1, 3)) * 0.3)
    keys = np.empty((k, 4))
    keys[0] = [0, 0, 0, 1]
    for i in range(1, k):
        keys[i] = slerp.multiply(keys[i - 1], steps[i - 1])
    times = np.cumsum(rng.uniform(0.5, 1.5, k))
    ts = np.sort(rng.uniform(times[0], times[-1], m))
    tu = rng.permutation(ts)
    # glTF tangents of the size a Catmull-Rom spline would have
    tan = np.gradient(keys, times, axis=0)
    rows = []
    for method in ("slerp", "squad", "bezier", "cubicspline", "rotation_spline"):
        kw = {"in_tangents": tan, "out_tangents": tan} if method == "cubicspline" else {}
        tr = slerp.Track(times, keys, method, **kw)
        for label, q in (("sorted", ts), ("unsorted", tu)):
            r = m / timeit(lambda q=q, tr=tr: tr(q))
            peers = {}
            if with_peers and label == "sorted":
                peers = peer_rates(track_peers(method, times, keys, q), m)
            rows.append(
                Row(f"track {method}, K={k}, {label}", m, "float64", threads, r, peers, 5 * 8)
            )
    # construction of the C2 spline (one track of K keys per item)
    r = 1 / timeit(lambda: slerp.Track(times, keys, "rotation_spline"))
    peers = {}
    if with_peers:
        try:
            from scipy.spatial.transform import Rotation, RotationSpline

            rot = Rotation.from_quat(keys)
            peers = peer_rates({"scipy RotationSpline": (lambda: RotationSpline(times, rot), 1)}, 1)
        except ImportError:
            pass
    rows.append(Row(f"build rotation_spline, K={k}", 1, "float64", threads, r, peers))
    return rows


def track_peers(method, times, keys, ts):
    fns = {}
    m = len(ts)
    try:
        from scipy.spatial.transform import Rotation, RotationSpline, Slerp

        if method == "slerp":
            s = Slerp(times, Rotation.from_quat(keys))
            fns["scipy Slerp"] = (lambda: s(ts), m)
        if method in ("squad", "rotation_spline"):
            sp = RotationSpline(times, Rotation.from_quat(keys))
            fns["scipy RotationSpline (cubic)"] = (lambda: sp(ts), m)
    except ImportError:
        pass
    try:
        import quaternion as npq

        if method == "squad":
            r = npq.from_float_array(slerp.as_wxyz(keys))
            fns["numpy-quaternion squad"] = (lambda: npq.squad(r, times, ts), m)
    except ImportError:
        pass
    return fns


def conversion_rows(n: int, threads: int, with_peers: bool) -> list[Row]:
    rng = np.random.default_rng(RNG_SEED + 2)
    q = units(rng, n)
    e = rng.uniform(-np.pi, np.pi, (n, 3))
    mat = slerp.as_matrix(q)
    rows = []
    cases = [
        ("from_euler ZYX", lambda: slerp.from_euler("ZYX", e), 3 * 8 + 32),
        ("as_euler ZYX", lambda: slerp.as_euler(q, "ZYX"), 32 + 24),
        ("from_matrix", lambda: slerp.from_matrix(mat), 72 + 32),
        ("as_matrix", lambda: slerp.as_matrix(q), 32 + 72),
    ]
    peers_for = {}
    if with_peers:
        from scipy.spatial.transform import Rotation

        r = Rotation.from_quat(q)
        peers_for = {
            "from_euler ZYX": {"scipy": (lambda: Rotation.from_euler("ZYX", e), n)},
            "as_euler ZYX": {"scipy": (lambda: r.as_euler("ZYX"), n)},
            "from_matrix": {"scipy": (lambda: Rotation.from_matrix(mat), n)},
            "as_matrix": {"scipy": (lambda: r.as_matrix(), n)},
        }
    for name, fn, b in cases:
        rate = n / timeit(fn)
        rows.append(
            Row(name, n, "float64", threads, rate, peer_rates(peers_for.get(name, {}), n), b)
        )
    return rows


def vector_rows(n: int, threads: int, with_peers: bool) -> list[Row]:
    """Rotating vectors, Euler angles of 1-2 axes, Wahba's problem, the mean, the angle."""
    rng = np.random.default_rng(RNG_SEED + 4)
    q = units(rng, n)
    v = rng.normal(size=(n, 3))
    e1 = rng.uniform(-np.pi, np.pi, (n, 1))
    e2 = rng.uniform(-np.pi, np.pi, (n, 2))
    m = 1000  # pairs per align_vectors problem (one problem per call, as scipy)
    a, b = rng.normal(size=(m, 3)), rng.normal(size=(m, 3))
    w = rng.uniform(0.1, 1.0, m)
    cases = [
        ("rotate (q v q*)", n, lambda: slerp.rotate(q, v), 32 + 24 + 24),
        ("rotate inverse", n, lambda: slerp.rotate(q, v, inverse=True), 32 + 24 + 24),
        ("from_euler z (1 axis)", n, lambda: slerp.from_euler("z", e1), 8 + 32),
        ("from_euler XY (2 axes)", n, lambda: slerp.from_euler("XY", e2), 16 + 32),
        (f"align_vectors ({m} weighted pairs/call)", m, lambda: slerp.align_vectors(a, b, w), None),
        ("mean (chordal)", n, lambda: slerp.mean(q), 32),
        ("magnitude", n, lambda: slerp.magnitude(q), 32 + 8),
    ]
    peers_for: dict[str, dict] = {}
    if with_peers:
        from scipy.spatial.transform import Rotation

        r = Rotation.from_quat(q)
        peers_for = {
            "rotate (q v q*)": {"scipy apply": (lambda: r.apply(v), n)},
            "rotate inverse": {"scipy apply": (lambda: r.apply(v, inverse=True), n)},
            "from_euler z (1 axis)": {"scipy": (lambda: Rotation.from_euler("z", e1), n)},
            "from_euler XY (2 axes)": {"scipy": (lambda: Rotation.from_euler("XY", e2), n)},
            f"align_vectors ({m} weighted pairs/call)": {
                "scipy": (lambda: Rotation.align_vectors(a, b, w), m)
            },
            "mean (chordal)": {"scipy": (lambda: r.mean(), n)},
            "magnitude": {"scipy": (lambda: r.magnitude(), n)},
        }
    rows = []
    for name, k, fn, nbytes in cases:
        rate = k / timeit(fn)
        rows.append(
            Row(name, k, "float64", threads, rate, peer_rates(peers_for.get(name, {}), k), nbytes)
        )
    return rows


def single_call_row(with_peers: bool) -> list[Row]:
    q0 = np.array([0, 0, 0, 1.0])
    q1 = slerp.from_axis_angle([0, 0, 1], 1.0)
    r = 1 / timeit(lambda: slerp.slerp(q0, q1, 0.3), repeat=5, min_time=0.2)
    peers = {}
    if with_peers:
        import quaternion as npq
        from pyglm import glm

        a, b = npq.quaternion(1, 0, 0, 0), npq.from_float_array(slerp.as_wxyz(q1))
        ga, gb = glm.quat(1, 0, 0, 0), glm.quat(*slerp.as_wxyz(q1))
        peers = peer_rates(
            {
                "numpy-quaternion": (lambda: npq.slerp_evaluate(a, b, 0.3), 1),
                "PyGLM": (lambda: glm.slerp(ga, gb, 0.3), 1),
            },
            1,
        )
    return [Row("one pair from Python (calls/s)", 1, "float64", 1, r, peers, None)]


def scaling_rows(sizes, with_peers: bool) -> list[Row]:
    rows = []
    rng = np.random.default_rng(RNG_SEED + 3)
    for n in sizes:
        q0, q1 = units(rng, n), units(rng, n)
        t = rng.uniform(0, 1, n)
        for th in (1, 2):
            slerp.set_threads(th)
            r = n / timeit(lambda: slerp.slerp(q0, q1, t))
            peers = {}
            if with_peers and th == 1:
                import quaternion as npq

                a = npq.from_float_array(slerp.as_wxyz(q0))
                b = npq.from_float_array(slerp.as_wxyz(q1))
                peers = peer_rates(
                    {"numpy-quaternion": (lambda: np.slerp_vectorized(a, b, t), n)}, n
                )
            rows.append(Row("scaling: slerp", n, "float64", th, r, peers, 13 * 8))
    slerp.set_threads(None)
    return rows


def fmt_rate(r: float) -> str:
    if r >= 1e6:
        return f"{r / 1e6:.1f} M/s"
    if r >= 1e3:
        return f"{r / 1e3:.1f} k/s"
    return f"{r:.0f} /s"


def render(rows: list[Row], bw: float) -> list[str]:
    lines = [
        "| operation | N | dtype | threads | slerp | peers (rate, slerp/peer) "
        "| bandwidth bound | of bound |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        peers = (
            "; ".join(f"{k} {fmt_rate(v)} ({r.rate / v:.1f}x)" for k, v in r.peers.items()) or "-"
        )
        if r.bytes_per_item:
            bound = bw / r.bytes_per_item
            b1, b2 = fmt_rate(bound), f"{100 * r.rate / bound:.0f}%"
        else:
            b1 = b2 = "-"
        lines.append(
            f"| {r.op} | {r.n:,} | {r.dtype} | {r.threads} | {fmt_rate(r.rate)} | {peers} "
            f"| {b1} | {b2} |"
        )
    return lines


def machine(bw: float) -> list[str]:
    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    import scipy

    vers = [f"slerp {slerp.__version__}", f"numpy {np.__version__}", f"scipy {scipy.__version__}"]
    for mod in ("quaternion", "quaternionic", "pyglm"):
        try:
            m = __import__(mod)
            vers.append(f"{mod} {getattr(m, '__version__', '?')}")
        except ImportError:
            pass
    return [
        f"- machine: {cpu}, {os.cpu_count()} logical cores, Python {platform.python_version()}",
        f"- copy bandwidth measured in this run: {bw / 1e9:.1f} GB/s (read + write)",
        f"- slerp threads by default: {slerp.get_threads()}; SIMD: {slerp._core.simd_level()}",
        "- versions: " + ", ".join(vers),
        f"- date: {time.strftime('%Y-%m-%d')}",
    ]


def simd_paths(quick: bool, rows: list[Row]) -> list[str]:
    """Every kernel row on each narrower SIMD path (a subprocess each), beside the widest path's
    rates from ``rows`` and each path's ratio to the row's best peer."""
    import json
    import subprocess
    import tempfile

    top = slerp._core.simd_level()
    levels = {"avx512": ["avx2", "sse2"], "avx2": ["sse2"]}.get(top, [])
    per: dict[str, dict[tuple[str, int, str, int], float]] = {}
    for lv in levels:
        with tempfile.NamedTemporaryFile(suffix=".json") as f:
            cmd = [sys.executable, __file__, "--no-peers", "--json", f.name]
            cmd += ["--quick"] if quick else []
            env = dict(os.environ, SLERP_SIMD=lv)
            subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
            data = json.load(open(f.name))
        per[lv] = {(d["op"], d["n"], d["dtype"], d["threads"]): d["rate"] for d in data}
    head = " | ".join(f"{x} (slerp/best peer)" for x in [top, *levels])
    lines = [
        f"| operation | N | dtype | threads | {head} |",
        "|---|---|---|---|" + "---|" * (1 + len(levels)),
    ]
    for r in rows:
        key = (r.op, r.n, r.dtype, r.threads)
        best = max(r.peers.values()) if r.peers else None
        cells = []
        for rate in [r.rate, *(per[lv].get(key) for lv in levels)]:
            if rate is None:
                cells.append("-")
            elif best:
                cells.append(f"{fmt_rate(rate)} ({rate / best:.1f}x)")
            else:
                cells.append(fmt_rate(rate))
        lines.append(f"| {r.op} | {r.n:,} | {r.dtype} | {r.threads} | " + " | ".join(cells) + " |")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="small sizes, for a smoke test")
    ap.add_argument("--markdown", help="also write the table to this Markdown file")
    ap.add_argument("--no-peers", action="store_true")
    ap.add_argument("--json", help="write the rows (op, n, dtype, threads, rate) to this file")
    ap.add_argument("--simd-paths", action="store_true", help="also each narrower SIMD path")
    args = ap.parse_args()
    peers = not args.no_peers
    n = 10**5 if args.quick else 10**6
    bw = bandwidth()
    th = slerp.get_threads()
    rows: list[Row] = []
    rows += two_point_rows(n, th, peers)
    rows += track_rows(1000, n, th, peers)
    rows += conversion_rows(n, th, peers)
    rows += vector_rows(n, th, peers)
    rows += single_call_row(peers)
    sizes = [10**3, 10**4, 10**5] if args.quick else [10**3, 10**4, 10**5, 10**6, 10**7]
    rows += scaling_rows(sizes, peers)
    if args.json:
        import json

        with open(args.json, "w") as f:
            json.dump(
                [{k: getattr(r, k) for k in ("op", "n", "dtype", "threads", "rate")} for r in rows],
                f,
            )
    out = render(rows, bw) + [""] + machine(bw)
    if args.simd_paths:
        out += ["", "SIMD paths (SLERP_SIMD), the same rows:", ""] + simd_paths(args.quick, rows)
    print("\n".join(out))
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(
                "# Benchmark results\n\n`make bench` (bench/peers.py). Rates are items per second,"
            )
            f.write(
                " medians of several runs after a warm-up;"
                " ratios are slerp/peer from the same run.\n\n"
            )
            f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
