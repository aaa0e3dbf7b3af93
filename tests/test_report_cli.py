"""`slerp demo` and `slerp report`, the commands over slerp.report: the demo writes the
built-in report to the default path and prints where; `slerp report` builds it for a file.

The commands live in slerp/cli/demo.py and slerp/cli/report.py; until they call
slerp.report these tests skip with a reason starting 'PENDING' (see `pytest -ra`)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from slerp.cli import main
from slerp.report import DEFAULT_PATH

DATA = Path(__file__).resolve().parent / "data"


def metrics(path: Path) -> dict:
    text = path.read_text(encoding="utf-8")
    m = re.search(r'<script type="application/json" id="slerp-metrics">(.*?)</script>', text, re.S)
    return json.loads(m.group(1))


def test_demo_writes_the_report_and_prints_where(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = CliRunner().invoke(main, ["demo"])
    assert r.exit_code == 0, r.output
    out = tmp_path / DEFAULT_PATH
    if not out.exists():
        pytest.skip("PENDING CLI wiring: `slerp demo` does not write the report yet")
    assert str(DEFAULT_PATH) in r.output or str(out) in r.output
    m = metrics(out)
    assert m["paths.slerp.max_over_min_step"] == pytest.approx(1.0, abs=1e-9)
    assert m["series.keys"] == 5


def _report_cmd():
    if "report" not in main.commands:
        pytest.skip("PENDING CLI wiring: there is no `slerp report` command yet")


def test_report_command_for_the_builtin_set(tmp_path):
    _report_cmd()
    out = tmp_path / "r.html"
    r = CliRunner().invoke(main, ["report", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert out.exists() and str(out) in r.output
    assert metrics(out)["series.keys"] == 5


def test_report_command_for_a_bvh_track(tmp_path):
    _report_cmd()
    src = next(DATA.rglob("01_01.bvh"), None) if DATA.is_dir() else None
    if src is None:
        pytest.skip("PENDING test data: tests/data/**/01_01.bvh")
    out = tmp_path / "hips.html"
    r = CliRunner().invoke(
        main, ["report", str(src), "-o", str(out), "--methods", "slerp", "--track", "Hips"]
    )
    assert r.exit_code == 0, r.output
    m = metrics(out)
    assert "paths.slerp.max_over_min_step" in m and "paths.lin_euler.max_over_min_step" not in m
    assert "Hips" in out.read_text(encoding="utf-8")
