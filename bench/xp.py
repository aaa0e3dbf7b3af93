"""Array-API rows (bench/XP.md): the dispatch's cost on numpy small calls, and JAX (jit, CPU)
and PyTorch (eager, CPU) beside the Rust core at N = 1e6 and on FK of CMU 01_01.

    .venv/bin/python bench/xp.py --markdown bench/XP.md

Small calls: each public function against a copy of itself without its dispatch lines (the
same source, compiled in the same module), interleaved, best of 7. Large calls: best of 5,
after one warm-up call (the jit compile is not counted, and reported apart).
"""

from __future__ import annotations

import argparse
import inspect
import platform
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

import numpy as np

import slerp

ROOT = Path(__file__).resolve().parents[1]


def best(f: Any, repeat: int = 5, number: int = 1) -> float:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            f()
        out.append((time.perf_counter() - t0) / number)
    return min(out)


def unhooked(fn: Any) -> Any:
    """``fn`` compiled again from its source without the two dispatch lines."""
    src = textwrap.dedent(inspect.getsource(fn))
    lines = src.splitlines()
    keep, skip = [], 0
    for line in lines:
        if skip:
            skip -= 1
            continue
        if "_xp.other(" in line:
            skip = 1  # the return line under it
            continue
        keep.append(line)
    body = "\n".join(keep)
    body = body[body.index("def ") :]  # no decorators (the overloads are gone)
    ns: dict[str, Any] = {}
    mod = sys.modules[fn.__module__]
    flags = __import__("__future__").annotations.compiler_flag
    exec(compile(body, f"<unhooked {fn.__name__}>", "exec", flags=flags), mod.__dict__, ns)
    return ns[fn.__name__]


def small_rows() -> list[tuple[str, float, float]]:
    q0 = np.array([0, 0, 0, 1.0])
    q1 = slerp.from_axis_angle([0, 0, 1], 1.0)
    calls = [
        ("slerp(q0, q1, 0.3)", slerp.slerp, (q0, q1, 0.3)),
        ("slerp(list, list, 0.3)", slerp.slerp, (q0.tolist(), q1.tolist(), 0.3)),
        ("multiply(p, q)", slerp.multiply, (q0, q1)),
        ("as_matrix(q)", slerp.as_matrix, (q1,)),
        ("rotate(q, v)", slerp.rotate, (q1, np.array([1.0, 2, 3]))),
        ("exp(q) (general path)", slerp.exp, (q1,)),
        ("as_6d(q) (general path)", slerp.as_6d, (q1,)),
        ("lerp(q0, q1, 0.3) (general path)", slerp.lerp, (q0, q1, 0.3)),
        (
            "slerp(q0[64], q1[64], 0.3)",
            slerp.slerp,
            (slerp.random(64, rng=1), slerp.random(64, rng=2), 0.3),
        ),
    ]
    rows = []
    n = 20000
    for label, fn, args in calls:
        raw = unhooked(fn)
        before, after = [], []
        for _ in range(15):
            before.append(best(lambda: raw(*args), repeat=1, number=n))
            after.append(best(lambda: fn(*args), repeat=1, number=n))
        rows.append((label, min(before) * 1e9, min(after) * 1e9))
    return rows


def large_rows(jax: Any, jnp: Any) -> list[tuple[str, str, float, float, float]]:
    n = 1_000_000
    q0 = slerp.random(n, rng=1)
    q1 = slerp.random(n, rng=2)
    t = np.random.default_rng(3).uniform(0, 1, n)
    rows = []
    for label, f, args in [
        ("slerp, N = 1e6", lambda a, b, s: slerp.slerp(a, b, s), (q0, q1, t)),
        ("as_matrix, N = 1e6", lambda a: slerp.as_matrix(a), (q0,)),
    ]:
        rust = best(lambda: f(*args))
        ja = [jnp.asarray(a) for a in args]
        jf = jax.jit(f)
        t0 = time.perf_counter()
        jf(*ja).block_until_ready()
        compile_s = time.perf_counter() - t0
        jt = best(lambda: jf(*ja).block_until_ready())
        rows.append((label, "jax.jit (CPU)", rust * 1e3, jt * 1e3, compile_s))
    return rows


def cmu() -> tuple[Any, Any]:
    import slerp.io as sio

    doc = sio.read(ROOT / "tests" / "data" / "bvh" / "cmu" / "01_01.bvh")
    clip = doc.clips[0]
    return clip, clip.skeleton


def fk_rows(jax: Any, jnp: Any) -> list[tuple[str, str, float, float, float]]:
    clip, sk = cmu()
    grid = np.linspace(clip.start, clip.end, 26_316)  # 38 joints × 26,316 = 1.0e6 transforms
    pose = clip.sample(grid)
    rust = best(lambda: slerp.forward_kinematics(sk, pose), repeat=3)

    def f(r: Any, t: Any, s: Any) -> Any:
        return slerp.forward_kinematics(sk, slerp.Pose(r, t, s))

    ja = [jnp.asarray(a) for a in (pose.rotations, pose.translations, pose.scales)]
    jf = jax.jit(f)
    t0 = time.perf_counter()
    jax.block_until_ready(jf(*ja))
    compile_s = time.perf_counter() - t0
    jt = best(lambda: jax.block_until_ready(jf(*ja)), repeat=3)
    ref = slerp.forward_kinematics(sk, pose)[1]
    assert np.allclose(np.asarray(jf(*ja)[1]), ref, atol=1e-9)
    return [
        (f"FK, 38 joints × {len(grid):,} poses", "jax.jit (CPU)", rust * 1e3, jt * 1e3, compile_s)
    ]


def training_rows(jax: Any, jnp: Any, torch: Any) -> list[tuple[str, float, float]]:
    """A training-style step: local rotations (the first 1,000 frames of 01_01, via the
    numpy ``Clip.sample``: the array-API ``Clip.sample`` is not there yet) as the
    parameters, ``normalize`` → FK → mean squared joint-position error against the clip's,
    value and gradient."""
    clip, sk = cmu()
    times = clip.start + np.arange(1000) / 120.0
    pose = clip.sample(times)
    target = slerp.forward_kinematics(sk, pose)[1]
    rot0 = pose.rotations + 0.01 * np.random.default_rng(4).normal(size=pose.rotations.shape)
    rows = []

    def loss(r: Any, t: Any, s: Any, tgt: Any) -> Any:
        p = slerp.forward_kinematics(sk, slerp.Pose(slerp.normalize(r), t, s))[1]
        d = p - tgt
        return (d * d).sum() / d.shape[0]

    ja = [jnp.asarray(a) for a in (rot0, pose.translations, pose.scales, target)]
    step = jax.jit(jax.value_and_grad(loss))
    t0 = time.perf_counter()
    jax.block_until_ready(step(*ja))
    compile_s = time.perf_counter() - t0
    rows.append(
        ("JAX jit, value_and_grad", best(lambda: jax.block_until_ready(step(*ja))) * 1e3, compile_s)
    )
    if torch is not None:
        tr = [
            torch.asarray(a, dtype=torch.float64)
            for a in (rot0, pose.translations, pose.scales, target)
        ]

        def tstep() -> None:
            r = tr[0].clone().requires_grad_(True)
            v = loss(r, tr[1], tr[2], tr[3])
            v.backward()

        tstep()
        rows.append(("PyTorch eager, backward", best(tstep) * 1e3, 0.0))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--markdown")
    args = ap.parse_args()
    import jax

    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp

    try:
        import torch
    except ImportError:
        torch = None
    small = small_rows()
    large = large_rows(jax, jnp) + fk_rows(jax, jnp)
    train = training_rows(jax, jnp, torch)
    out = [
        "# Array-API path: dispatch cost, JAX / PyTorch beside the Rust core",
        "",
        f"Made by `bench/xp.py` on {platform.machine()}, Python {platform.python_version()}, "
        f"JAX {jax.__version__}"
        + (f", PyTorch {torch.__version__}" if torch else "")
        + f", slerp threads {slerp.get_threads()}. float64 throughout. This machine is shared "
        "(2 cores, other builds running): ratios are indicative.",
        "",
        "## Small numpy calls: before / after the dispatch line",
        "",
        "The hook sits after the small-call path's refusal where there is one (a numpy call it",
        "takes pays nothing), and behind an inline `type(q) is np.ndarray` test in one-argument",
        "functions without one; the other general-path functions call `_xp.other` (~0.1–0.2 µs",
        "on a path of microseconds). Each row: the function against a copy of itself compiled",
        "without its dispatch lines, interleaved, best of 15, same process.",
        "",
        "| call | without dispatch (ns) | with (ns) | added (ns) |",
        "|---|---:|---:|---:|",
    ]
    out += [f"| `{a}` | {b:.0f} | {c:.0f} | {c - b:+.0f} |" for a, b, c in small]
    out += [
        "",
        "## Large calls (CPU)",
        "",
        "| call | peer | Rust core (ms) | peer (ms) | peer / Rust | jit compile (s) |",
        "|---|---|---:|---:|---:|---:|",
    ]
    out += [
        f"| {a} | {p} | {r:.1f} | {j:.1f} | {j / r:.1f}× | {c:.2f} |" for a, p, r, j, c in large
    ]
    out += [
        "",
        "## Training-style step: CMU 01_01, 38 joints × 1,000 frames, FK loss, value and gradient",
        "",
        "| step | ms per step | jit compile (s) |",
        "|---|---:|---:|",
    ]
    out += [f"| {a} | {b:.1f} | {c:.2f} |" for a, b, c in train]
    out += [
        "",
        "Notes: the load average of this shared machine (2 cores) was 6–13 during these runs,",
        "so every absolute number is inflated and the ratios move between runs (slerp under jit",
        "was 4.3× the core in the previous round's run, 11.6× in this one, same code). FK under",
        "jit runs by levels (joints of equal depth: one gather of the parents, elementwise",
        "composition), not one unrolled step per joint with batched 3×3 products (2,295× the",
        "core): XLA on CPU ran those matmuls item by item. The training step's poses come from",
        "the numpy `Clip.sample` (the array-API `Clip.sample` is not written; `Track` is).",
    ]
    text = "\n".join(out) + "\n"
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
