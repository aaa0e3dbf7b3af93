"""The Khronos glTF-Validator from the tests: ``validate(paths)`` runs the pinned npm package
(tools/gltf-validator, installed by ``make test`` with ``npm ci``) through its tiny node script
and returns one report per file: ``{"file", "numErrors", "numWarnings", "errors": [...]}``.

Without node or the installed package the callers skip with a loud reason (they fail under
``CI``), like the browser test."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

TOOL = Path(__file__).resolve().parent.parent / "tools" / "gltf-validator"


def _available() -> str | None:
    """None when the validator can run, else why not."""
    if shutil.which("node") is None:
        return "node is not installed"
    if not (TOOL / "node_modules" / "gltf-validator").is_dir():
        return f"the glTF-Validator is not installed (run: cd {TOOL} && npm ci)"
    return None


def require() -> None:
    why = _available()
    if why is not None:
        if os.environ.get("CI"):
            pytest.fail(f"glTF-Validator needed under CI: {why}")
        pytest.skip(f"!! glTF-Validator tests SKIPPED: {why}")


def validate(paths: list[Path]) -> list[dict]:
    require()
    r = subprocess.run(
        ["node", str(TOOL / "validate.js"), *map(str, paths)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    reports = [json.loads(line) for line in r.stdout.splitlines() if line.strip()]
    assert len(reports) == len(paths), (r.stdout, r.stderr)
    return reports


def assert_valid(paths: list[Path]) -> None:
    """Every file validates with 0 errors (the messages name the first few otherwise)."""
    for rep in validate(paths):
        assert rep["numErrors"] == 0, (rep["file"], rep.get("fatal"), rep["errors"][:5])
