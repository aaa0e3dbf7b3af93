"""SLERP_SIMD: one machine runs every SIMD path of the kernels, and they give the same bits.

Each path runs in a fresh interpreter (the variable is read once, at the first kernel call);
the results of the narrower paths must equal the widest path's byte for byte (no FMA is used
anywhere, so only the vector width differs).
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

import slerp

SCRIPT = r"""
import sys
import numpy as np
import slerp
rng = np.random.default_rng(7)
n = 1000
q0 = slerp.normalize(rng.normal(size=(n, 4)))
q1 = slerp.normalize(rng.normal(size=(n, 4)))
t = rng.uniform(-1.0, 2.0, n)
v = rng.normal(size=(n, 3))
keys = slerp.unflip(slerp.normalize(rng.normal(size=(40, 4))))
out = [
    slerp.slerp(q0, q1, t), slerp.nlerp(q0, q1, t), slerp.multiply(q0, q1),
    slerp.as_matrix(q0), slerp.from_matrix(slerp.as_matrix(q1)), slerp.as_euler(q0, "ZYX"),
    slerp.from_euler("XYZ", v), slerp.rotate(q0, v), slerp.as_rotvec(q1),
    slerp.from_rotvec(v), slerp.magnitude(q0), slerp.mean(q0),
    slerp.slerp(q0.astype(np.float32), q1.astype(np.float32), t.astype(np.float32)),
    slerp.slerp(q0.astype(np.float32), q1.astype(np.float32), t.astype(np.float32),
                arithmetic="storage"),
    slerp.Track(np.arange(40.0), keys, "squad")(rng.uniform(0, 39, n)),
    slerp.Track(np.arange(40.0), keys, "rotation_spline")(rng.uniform(0, 39, n)),
]
sys.stdout.write(slerp.simd_level() + "\n")
sys.stdout.buffer.write(b"".join(np.ascontiguousarray(a).tobytes() for a in out))
"""

PATHS = {"avx512": ("avx512", "avx2", "sse2"), "avx2": ("avx2", "sse2"), "sse2": ("sse2",)}


def _run(level: str | None) -> tuple[str, bytes]:
    env = dict(os.environ)
    env.pop("SLERP_SIMD", None)
    if level is not None:
        env["SLERP_SIMD"] = level
    r = subprocess.run(
        [sys.executable, "-c", SCRIPT], env=env, capture_output=True, check=False, timeout=120
    )
    assert r.returncode == 0, r.stderr.decode()
    name, _, data = r.stdout.partition(b"\n")
    return name.decode(), data


def test_every_path_gives_the_same_bits() -> None:
    top = slerp.simd_level()
    if top not in PATHS:
        pytest.skip(f"no narrower SIMD path on {top}")
    ref_name, ref = _run(None)
    assert ref_name == top
    for level in PATHS[top][1:]:
        name, data = _run(level)
        assert name == level
        assert data == ref, f"SLERP_SIMD={level} changes the results"


@pytest.mark.parametrize("value", ["avx-2", "AVX2", "neon", "portable-ish"])
def test_a_bad_value_is_refused_at_import(value: str) -> None:
    env = dict(os.environ, SLERP_SIMD=value)
    r = subprocess.run(
        [sys.executable, "-c", "import slerp"], env=env, capture_output=True, timeout=60
    )
    assert r.returncode != 0
    err = r.stderr.decode()
    assert "InvalidArgumentError" in err
    assert f"SLERP_SIMD={value!r}".replace("'", '"') in err


def test_a_path_the_cpu_lacks_is_refused() -> None:
    top = slerp.simd_level()
    if top == "avx512" or top not in PATHS:
        pytest.skip("this CPU runs every x86_64 path")
    env = dict(os.environ, SLERP_SIMD="avx512")
    r = subprocess.run(
        [sys.executable, "-c", "import slerp"], env=env, capture_output=True, timeout=60
    )
    assert r.returncode != 0
    assert "this CPU does not have" in r.stderr.decode()


def test_empty_means_the_widest() -> None:
    assert _run("")[0] == slerp.simd_level()
