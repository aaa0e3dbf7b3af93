"""The command line: `slerp demo` prints the lecture's comparison table."""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
from click.testing import CliRunner

import slerp
from slerp.cli import main
from slerp.demo import METHODS, TS, rows


def test_demo_rows_show_the_lecture_claims():
    r = rows()
    assert len(r) == len(METHODS) * len(TS)
    by = {m: [x for x in r if x.method == m] for m in METHODS}
    slerp_steps = [x.step_angle for x in by["Slerp"][1:]]
    lerp_steps = [x.step_angle for x in by["Lerp"][1:]]
    # Slerp: equal angles; Lerp / nlerp: equal chords, unequal angles; Lerp leaves the sphere
    assert max(slerp_steps) - min(slerp_steps) < 1e-9
    assert max(lerp_steps) / min(lerp_steps) > 1.1
    assert max(x.off_sphere for x in by["Lerp"]) > 0.1
    assert max(x.off_sphere for x in by["Slerp"]) < 1e-15
    # everyone starts and ends at the same two rotations
    for m in METHODS:
        assert by[m][0].angle_from_start == 0
        assert abs(by[m][-1].angle_from_start - by["Slerp"][-1].angle_from_start) < 1e-9


def test_demo_command_prints_table(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(main, ["demo"], terminal_width=140)
    assert res.exit_code == 0, res.output
    for m in METHODS:
        assert m in res.output
    # the Slerp step angle printed equals the library's value
    total = np.degrees(
        slerp.angle_between(
            slerp.from_euler("ZYX", [0, 0, 0], degrees=True),
            slerp.from_euler("ZYX", [120, 40, -30], degrees=True),
        )
    )
    assert f"{total / 4:.6f}" in res.output


def test_console_script_installed():
    out = subprocess.run(
        [sys.executable, "-m", "slerp.cli", "--help"], capture_output=True, text=True, check=True
    ).stdout
    assert re.search(r"demo\s+The lecture's methods", out)
    assert re.search(r"report\s+Build the HTML report", out)


def test_demo_series_shows_jumps_for_slerp_only(tmp_path):
    from slerp.demo import key_speeds

    ks = key_speeds()
    for r in ks:
        jump = abs(r.after - r.before)
        if r.method == "slerp":
            assert jump > 1.0
        else:
            assert jump <= 1e-9 * r.after
    res = CliRunner().invoke(main, ["demo", "-o", str(tmp_path / "r.html")], terminal_width=140)
    assert res.exit_code == 0, res.output
    assert (tmp_path / "r.html").exists()
    assert "frames allocated by angle" in res.output
    assert f"{ks[0].after:.6f}" in res.output
