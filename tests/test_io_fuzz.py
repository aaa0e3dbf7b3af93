"""The readers under fuzzing (issue 10, "What the tests must show"; issue 23: the clip,
positions and batch surfaces, the clip tables): a seeded, bounded run of
tests/fuzz_readers.py — structure-aware mutations and truncations of the sample files, every
format — in which every outcome is a read or a FormatError (past the read: a SlerpError of a
surface, a batch result "ok" or "bad input"). Each case runs in a worker process under a
memory limit and a per-case alarm that only a hang or a blow-up would hit. ``make fuzz``
runs the same fuzzer for 10^6 cases per format."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import fuzz_readers as fr

HERE = Path(__file__).resolve().parent


def test_every_reader_under_fuzzing():
    r = subprocess.run(
        [
            sys.executable,
            str(HERE / "fuzz_readers.py"),
            "--cases",
            "3000",
            "--seed",
            "0",
            "--jobs",
            "2",
        ],
        capture_output=True,
        text=True,
        timeout=1200,
        check=False,
    )
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    assert summary["failures"] == 0, summary["examples"]
    assert r.returncode == 0, r.stderr[-2000:]
    assert summary["cases"] == 3000
    for fmt in fr.FORMATS:  # every format fuzzed, and the mutations neither all fail nor all pass
        outs = summary["counts"][fmt]
        reads = sum(n for o, n in outs.items() if o.startswith("read"))
        assert outs.get("FormatError", 0) > 50 and reads > 10, (fmt, outs)
    every = {o for outs in summary["counts"].values() for o in outs}
    assert {"read", "read, positions refused"} <= every, every  # the surfaces were reached


def test_the_fuzzer_reports_other_outcomes(tmp_path, monkeypatch):
    import slerp.io as sio

    data = (HERE / "data" / "bvh" / "bvh_python_tests" / "test_freebvh.bvh").read_bytes()
    assert fr.run_case("bvh", data, tmp_path) == "read"
    assert fr.run_case("bvh", data[:100], tmp_path) == "FormatError"

    def boom(path):
        raise TypeError("unhashable")

    monkeypatch.setattr(sio, "read", boom)
    assert fr.run_case("bvh", data, tmp_path) == "FAIL TypeError: unhashable"

    def hang(path):
        time.sleep(30)

    monkeypatch.setattr(sio, "read", hang)
    old = signal.signal(signal.SIGALRM, fr._on_alarm)
    try:
        assert fr.run_case("bvh", data, tmp_path, seconds=1) == "FAIL hang (> 1 s)"
    finally:
        signal.signal(signal.SIGALRM, old)


def test_the_fuzzer_takes_a_file_through_clips_positions_and_a_batch_job(tmp_path, monkeypatch):
    import slerp
    import slerp.batch.tasks as tasks
    from slerp import keyframes

    data = (HERE / "data" / "bvh" / "bvh_python_tests" / "test_freebvh.bvh").read_bytes()
    assert fr.run_case("bvh", data, tmp_path) == "read"
    assert (tmp_path / "batch" / "case.json").exists()  # the batch job wrote its output

    real_positions = keyframes.positions

    def refuse(doc, **kw):
        raise slerp.InvalidArgumentError("no")

    monkeypatch.setattr(keyframes, "positions", refuse)
    assert fr.run_case("bvh", data, tmp_path) == "read, positions refused"

    def crash(doc, **kw):
        raise ZeroDivisionError("bug")

    monkeypatch.setattr(keyframes, "positions", crash)
    assert fr.run_case("bvh", data, tmp_path) == "FAIL ZeroDivisionError: bug"
    monkeypatch.setattr(keyframes, "positions", real_positions)

    real_sample = slerp.Clip.sample

    def bad_sample(self, *a, **kw):
        raise KeyError("joint")

    monkeypatch.setattr(slerp.Clip, "sample", bad_sample)
    assert fr.run_case("bvh", data, tmp_path).startswith("FAIL KeyError")
    monkeypatch.setattr(slerp.Clip, "sample", real_sample)

    def internal(task):
        from slerp.batch.model import Result
        from slerp.batch.tasks import Done

        return Done(Result(task.input, "internal error", task.output, message="boom"))

    monkeypatch.setattr(tasks, "execute", internal)
    monkeypatch.setattr("slerp.batch.runner.execute", internal)
    out = fr.run_case("bvh", data, tmp_path)
    assert out.startswith("FAIL batch internal error"), out


@pytest.mark.parametrize("fmt", fr.FORMATS)
def test_mutations_are_seeded(fmt):
    import random

    seeds = fr.seeds()
    _, data, _ = seeds[fmt][0]
    a = [fr.case_bytes(random.Random(f"s{k}"), fmt, data) for k in range(20)]
    b = [fr.case_bytes(random.Random(f"s{k}"), fmt, data) for k in range(20)]
    assert a == b and len(set(a)) > 10


#: failures the long runs found (format, seed, case), each fixed: a float32 signalling NaN
#: raising numpy's "invalid value" on its cast (glTF), a carried channel whose target node is
#: a list (glTF writer: unhashable), a CSV field beyond the csv module's limit (wide CSV), an
#: .npy header with an unclosed bracket (numpy's tokenizer raised TokenError: npz, seed 23), a
#: time of 1e999 in plain digits (wide CSV's fast parse gave inf, then NaN: seed 26)
FOUND = [
    ("glb", 1, 18721),
    ("glb", 1, 26841),
    ("csv-wide", 1, 69310),
    ("npz", 23, 504655),
    ("npz", 23, 505375),
    ("csv-wide", 26, 55150),
]


@pytest.mark.parametrize(("fmt", "seed", "case"), FOUND)
def test_cases_the_long_runs_found(tmp_path, fmt, seed, case):
    old = signal.signal(signal.SIGALRM, fr._on_alarm)
    try:
        out = fr.replay(fmt, seed, case, tmp_path)
    finally:
        signal.signal(signal.SIGALRM, old)
    assert not out.startswith("FAIL"), out
