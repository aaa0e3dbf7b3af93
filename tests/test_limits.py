"""No Rust panic from Python, and one sample limit for the API and the CLI (issue 23).

Every public function that takes a count, a rate or times, given huge ones: a clear
:class:`slerp.InvalidArgumentError` naming :data:`slerp.limits.MAX_SAMPLES` and how to raise
it, or — with the limit raised past what memory holds — :class:`MemoryError`; never
``pyo3_runtime.PanicException`` (a ``BaseException``: it would escape ``except Exception``
and fail these tests as it is). The memory cases run in a subprocess under an address-space
limit (``RLIMIT_AS``), so that "too large" is reached without taking the machine's memory."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import slerp
import slerp.io as sio
from slerp import keyframes, limits
from slerp.cli import main

DATA = Path(__file__).resolve().parent / "data"
CMU = DATA / "bvh" / "cmu" / "01_01.bvh"
FOX = DATA / "gltf" / "khronos" / "Fox.glb"

SK = slerp.Skeleton(["root", "arm"], [-1, 0], translations=[[0, 0, 0], [1, 0, 0]])
TURN = slerp.from_axis_angle([0, 0, 1], np.radians([0, 90, 120]))
CLIP = slerp.Clip(
    SK,
    rotations={"root": ([0.0, 1.0, 2.0], TURN)},
    translations={"arm": ([0.0, 2.0], [[0, 0, 0], [1, 1, 1]])},
)
TRACK = slerp.Track([0.0, 1.0, 2.0], TURN, "squad")
#: two billion times in 8 bytes (a broadcast view)
HUGE = np.broadcast_to(0.5, (2 * 10**9,))
LIMIT = "the limit is 10,000,000 samples: raise slerp.limits.MAX_SAMPLES"

CASES = {
    "Clip.resample(fps=1e8)": lambda: CLIP.resample(fps=1e8),
    "Clip.resample(fps=1e300)": lambda: CLIP.resample(fps=1e300),
    "Clip.resample(times=2e9)": lambda: CLIP.resample(times=HUGE),
    "Clip.sample(2e9 times)": lambda: CLIP.sample(HUGE),
    "Clip.sample(2e9 times, method)": lambda: CLIP.sample(HUGE, method="step"),
    "Clip.sample((2e5, 1e4) times)": lambda: CLIP.sample(np.broadcast_to(0.5, (200_000, 10_000))),
    "Clip spanning ±1e308 s, resample(fps=1)": lambda: slerp.Clip(
        SK, rotations={"root": ([-1e308, 1e308], TURN[:2])}
    ).resample(fps=1),
    "Track.sample(2e9)": lambda: TRACK.sample(2 * 10**9),
    "Track.sample(1e19)": lambda: TRACK.sample(10**19),
    "Track.sample(2e9, by=angle)": lambda: TRACK.sample(2 * 10**9, by="angle"),
    "random(1e19)": lambda: slerp.random(10**19),
    "resample(CMU, fps=1e9)": lambda: keyframes.resample(sio.read(CMU), 1e9),
    "positions(CMU, fps=1e6)": lambda: keyframes.positions(sio.read(CMU), fps=1e6),
    "positions(Fox, fps=1e300)": lambda: keyframes.positions(sio.read(FOX), fps=1e300),
}


@pytest.mark.parametrize("case", list(CASES))
def test_huge_counts_rates_and_times_are_refused_by_the_limit(case):
    with pytest.raises(slerp.InvalidArgumentError) as ei:
        CASES[case]()
    msg = str(ei.value)
    assert LIMIT in msg and "SLERP_MAX_SAMPLES" in msg and "\n" not in msg, msg


def test_other_huge_inputs_are_clear_errors_not_crashes():
    with pytest.raises(slerp.InvalidArgumentError, match=r"total_frames .* \[0, 2\*\*63\)"):
        slerp.allocate_frames(TURN, 10**30)
    with pytest.raises(slerp.TimesError, match="more than float64 holds"):
        slerp.Track([-1e308, 1e308], TURN[:2]).sample(10)


def test_the_limit_is_a_module_setting_read_at_each_call(monkeypatch):
    monkeypatch.setattr(limits, "MAX_SAMPLES", 2 * 30)
    with pytest.raises(slerp.InvalidArgumentError, match="the limit is 60 samples"):
        CLIP.sample(np.linspace(0, 2, 31))
    assert CLIP.sample(np.linspace(0, 2, 30)).rotations.shape == (30, 2, 4)
    with pytest.raises(slerp.InvalidArgumentError, match="the limit is 60 samples"):
        TRACK.sample(61)
    assert TRACK.sample(60)[0].shape == (60,)


def test_the_cli_says_the_same_in_one_line():
    res = CliRunner().invoke(
        main, ["positions", str(CMU), "-o", "unused.csv", "--fps", "1e6"], catch_exceptions=False
    )
    assert res.exit_code == 1
    (line,) = res.stderr.strip().splitlines()
    assert line.startswith("slerp: error: positions at fps 1e+06 gives") and LIMIT in line


@pytest.mark.parametrize(
    ("value", "ok"), [("123", 123), ("1_000", 1000), (" 7 ", 7), ("0", None), ("x", None)]
)
def test_the_environment_variable_sets_the_limit(value, ok):
    code = (
        "import slerp; from slerp import limits as l; print(l.MAX_SAMPLES)\n"
        "try:\n    slerp.Track([0.0, 1.0], slerp.random(2, rng=1)).sample(9)\n"
        "except slerp.InvalidArgumentError as e:\n    print(e)\n"
    )
    env = {"SLERP_MAX_SAMPLES": value, "PATH": ""}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr  # importing never fails
    lines = r.stdout.strip().splitlines()
    if ok is None:  # a bad value: every call the limit applies to says so
        assert lines[1].startswith("the environment variable SLERP_MAX_SAMPLES must be a posi")
    else:
        assert lines[0] == str(ok) and (len(lines) == 1) == (ok >= 9), lines


# --- past the limit, past the memory: MemoryError, never a panic ---------------------------------

PAST = textwrap.dedent(
    """
    import resource, sys
    import numpy as np
    import slerp
    resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))  # 1 GiB in all
    slerp.limits.MAX_SAMPLES = 10**15
    sk = slerp.Skeleton(["root", "arm"], [-1, 0], translations=[[0, 0, 0], [1, 0, 0]])
    turn = slerp.from_axis_angle([0, 0, 1], np.radians([0, 90, 120]))
    clip = slerp.Clip(sk, rotations={"root": ([0.0, 1.0, 2.0], turn)})
    big = np.zeros(40_000_000)  # 320 MB of times: poses of 2 joints need 6.4 GB
    huge = np.broadcast_to(0.5, (2 * 10**9,))
    track = slerp.Track([0.0, 1.0], turn[:2])
    cases = {
        "Clip.resample(fps=1e8)": lambda: clip.resample(fps=1e8),
        "Clip.sample(40e6 times)": lambda: clip.sample(big),
        "Clip.sample(40e6 times, step)": lambda: clip.sample(big, method="step"),
        "forward_kinematics": lambda: slerp.forward_kinematics(
            sk, slerp.Pose(np.broadcast_to(turn[0], (10**8, 2, 4)),
                           np.broadcast_to(0.0, (10**8, 2, 3)),
                           np.broadcast_to(1.0, (10**8, 2, 3)))),
        "Track.sample(1e9)": lambda: slerp.Track([0.0, 1.0], turn[:2]).sample(10**9),
        "as_matrix(big)": lambda: slerp.as_matrix(np.zeros((30_000_000, 4)) + [0, 0, 0, 1]),
        # arrays of times the caller gives (elementwise: as numpy, MemoryError without room)
        "Track(2e9 times)": lambda: track(huge),
        "Track.angular_velocity(2e9)": lambda: track.angular_velocity(huge),
        "slerp(2e9 t)": lambda: slerp.slerp(turn[0], turn[1], huge),
        "random(1e9)": lambda: slerp.random(10**9),
    }
    for name, f in cases.items():
        try:
            f()
            print(name, "|ok")
        except MemoryError as e:
            print(name, "|MemoryError")
        except Exception as e:
            print(name, "|" + type(e).__name__, str(e)[:200])
    """
)


def test_past_the_limit_memory_runs_out_as_memory_error_not_a_panic():
    r = subprocess.run([sys.executable, "-c", PAST], capture_output=True, text=True, timeout=300)
    assert "PanicException" not in r.stderr + r.stdout and "panicked" not in r.stderr, r.stderr
    assert r.returncode == 0, r.stderr[-3000:]
    lines = dict(line.split(" |", 1) for line in r.stdout.strip().splitlines())
    assert len(lines) == 10, r.stdout
    assert all(outcome == "MemoryError" for outcome in lines.values()), lines
