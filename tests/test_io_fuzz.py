"""The readers under fuzzing (issue 10, "What the tests must show"): a seeded, bounded run of
tests/fuzz_readers.py — structure-aware mutations and truncations of the sample files, every
format — in which every outcome is a read or a FormatError. Each case runs in a worker
process under a memory limit and a per-case alarm that only a hang or a blow-up would hit.
``make fuzz`` runs the same fuzzer for 10^6 cases."""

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
        assert outs.get("FormatError", 0) > 50 and outs.get("read", 0) > 10, (fmt, outs)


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


@pytest.mark.parametrize("fmt", fr.FORMATS)
def test_mutations_are_seeded(fmt):
    import random

    seeds = fr.seeds()
    _, data, _ = seeds[fmt][0]
    a = [fr.case_bytes(random.Random(f"s{k}"), fmt, data) for k in range(20)]
    b = [fr.case_bytes(random.Random(f"s{k}"), fmt, data) for k in range(20)]
    assert a == b and len(set(a)) > 10
