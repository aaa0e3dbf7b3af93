"""Light imports and optional extras: `import slerp` needs numpy only; a command whose extra is
missing says which to install and exits 1 (issue 17).

The missing packages are simulated in a subprocess by a meta-path finder, installed from a
``sitecustomize`` module, that makes importing them fail as if they were not installed.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import slerp.extras
from slerp.errors import InvalidArgumentError
from slerp.extras import EXTRAS, MissingExtraError, install_hint, missing, require

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
GLB = DATA / "gltf" / "khronos" / "BoxAnimated.glb"

#: Modules that must not be loaded by `import slerp` / `import slerp.io`.
HEAVY = ("matplotlib", "click", "rich", "scipy", "dask", "distributed")

BLOCKER = """
import importlib.abc
import sys

BLOCKED = set({blocked!r})


class _NotInstalled(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.partition(".")[0] in BLOCKED:
            raise ModuleNotFoundError(f"No module named {{name!r}}", name=name)
        return None


sys.meta_path.insert(0, _NotInstalled())
"""


def run_py(
    code: str, tmp_path: Path, blocked: tuple[str, ...] = ()
) -> subprocess.CompletedProcess[str]:
    """Run ``code`` in a fresh interpreter, with ``blocked`` top-level modules not importable."""
    site = tmp_path / "site"
    site.mkdir(exist_ok=True)
    (site / "sitecustomize.py").write_text(BLOCKER.format(blocked=sorted(blocked)))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(site), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )


def run_cli(
    args: list[str], tmp_path: Path, blocked: tuple[str, ...] = ()
) -> subprocess.CompletedProcess[str]:
    """``python -m slerp ARGS`` (the same ``main`` as the ``slerp`` script), with ``blocked``."""
    return run_py(
        f"import sys, runpy; sys.argv = ['slerp', *{args!r}]; "
        "runpy.run_module('slerp', run_name='__main__')",
        tmp_path,
        blocked,
    )


# --- import stays light ------------------------------------------------------------------------


def test_import_slerp_and_io_load_none_of_the_extras(tmp_path: Path) -> None:
    r = run_py(
        """
        import json, sys
        import slerp, slerp.io, slerp.extras
        print(json.dumps(sorted(m for m in sys.modules)))
        """,
        tmp_path,
    )
    assert r.returncode == 0, r.stderr
    loaded = {m.partition(".")[0] for m in json.loads(r.stdout)}
    assert "numpy" in loaded and "slerp" in loaded  # the probe sees real imports
    assert sorted(loaded & set(HEAVY)) == []


def test_slerp_and_io_work_with_every_extra_missing(tmp_path: Path) -> None:
    r = run_py(
        f"""
        import numpy as np, slerp, slerp.io
        q = slerp.slerp([0, 0, 0, 1.0], [0, 0, 1.0, 0], 0.5)
        doc = slerp.io.read({str(GLB)!r})
        print(np.round(q, 12).tolist(), len(doc.tracks), doc.tracks[0].rotations.shape)
        """,
        tmp_path,
        blocked=HEAVY,
    )
    assert r.returncode == 0, r.stderr
    h = 0.5**0.5
    assert r.stdout.split() == f"[0.0, 0.0, {h:.12f}, {h:.12f}] 1 (2, 4)".split()


# --- the helper itself -------------------------------------------------------------------------


def test_extras_table_matches_pyproject() -> None:
    tomllib = pytest.importorskip("tomllib")
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert meta["dependencies"] == ["numpy>=1.24"]
    opt = meta["optional-dependencies"]
    names = {
        extra: sorted(d.split(">")[0].split("[")[0].split("=")[0] for d in deps)
        for extra, deps in opt.items()
        if extra not in ("all", "scipy")
    }
    # dask[distributed] is the `distributed` package too
    assert names == {
        "cli": ["click", "rich"],
        "report": ["matplotlib"],
        "dask": ["dask"],
        "xp": ["array-api-compat"],
    }
    assert "dask[distributed]" in opt["dask"][0]
    assert sorted(EXTRAS) == sorted(names)
    assert opt["all"] == ["slerp[cli,report,dask,scipy,xp]"]
    assert meta["scripts"] == {"slerp": "slerp.__main__:main"}


def test_require_names_the_extra_and_the_modules(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(EXTRAS, "report", ("matplotlib", "surely_not_a_module_x"))
    assert missing("report") == ("surely_not_a_module_x",)
    with pytest.raises(MissingExtraError) as e:
        require("report", "slerp report")
    assert isinstance(e.value, ImportError)
    assert e.value.extra == "report" and e.value.modules == ("surely_not_a_module_x",)
    assert str(e.value) == (
        "slerp report needs surely_not_a_module_x, which is not installed: "
        "pip install 'slerp[report]'"
    )


def test_require_of_an_unknown_extra_is_an_argument_error() -> None:
    with pytest.raises(InvalidArgumentError, match="extra must be one of 'cli', 'report', 'dask'"):
        require("plots")
    assert install_hint("dask") == "pip install 'slerp[dask]'"
    assert slerp.extras.__all__ == [
        "EXTRAS",
        "MissingExtraError",
        "install_hint",
        "missing",
        "require",
    ]


def test_missing_extra_found_through_a_real_failed_import(tmp_path: Path) -> None:
    r = run_py(
        """
        from slerp.extras import MissingExtraError, missing, require
        print(missing("report"), missing("cli"))
        try:
            require("dask", "a Dask cluster")
        except MissingExtraError as e:
            print(e)
        """,
        tmp_path,
        blocked=("matplotlib", "dask"),
    )
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "('matplotlib',) ()"
    assert (
        # distributed imports dask: with dask gone, both are
        lines[1] == "a Dask cluster needs dask, distributed, which are not installed: "
        "pip install 'slerp[dask]'"
    )


# --- the library's report package ---------------------------------------------------------------


def test_import_slerp_report_without_matplotlib_says_which_extra(tmp_path: Path) -> None:
    r = run_py(
        """
        try:
            import slerp.report
        except ImportError as e:
            print(type(e).__name__, e.name, "|", e)
        """,
        tmp_path,
        blocked=("matplotlib",),
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == (
        "MissingExtraError matplotlib | slerp.report needs matplotlib, which is not installed: "
        "pip install 'slerp[report]'"
    )


# --- the command line ---------------------------------------------------------------------------


@pytest.mark.parametrize("command", [["report", "-o", "r.html"], ["demo"]])
def test_report_commands_without_matplotlib_exit_1_with_the_hint(
    tmp_path: Path, command: list[str]
) -> None:
    r = run_cli(command, tmp_path, blocked=("matplotlib",))
    assert r.returncode == 1, (r.stdout, r.stderr)
    assert r.stderr == (
        f"slerp: error: slerp {command[0]} needs matplotlib, which is not installed: "
        "pip install 'slerp[report]'\n"
    )
    assert r.stdout == ""
    assert not (tmp_path / "r.html").exists()


def test_other_commands_and_help_work_without_matplotlib(tmp_path: Path) -> None:
    r = run_cli(["inspect", str(GLB), "--json"], tmp_path, blocked=("matplotlib",))
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["tracks"][0]["keys"] == 2
    r = run_cli(["report", "--help"], tmp_path, blocked=("matplotlib",))
    assert r.returncode == 0, r.stderr
    assert "Usage: slerp report" in r.stdout


@pytest.mark.parametrize("blocked", [("click",), ("rich",), ("click", "rich", "matplotlib")])
def test_cli_without_the_cli_extra_exits_1_with_the_hint(
    tmp_path: Path, blocked: tuple[str, ...]
) -> None:
    for args in (["--help"], ["inspect", str(GLB)], ["report"]):
        r = run_cli(args, tmp_path, blocked=blocked)
        assert r.returncode == 1, (args, r.stdout, r.stderr)
        names = ", ".join(b for b in ("click", "rich") if b in blocked)
        verb = "is" if "," not in names else "are"
        assert r.stderr == (
            f"slerp: error: the slerp command line needs {names}, which {verb} not installed: "
            "pip install 'slerp[cli]'\n"
        )


def test_python_dash_m_slerp_runs_the_cli(tmp_path: Path) -> None:
    r = subprocess.run(
        [sys.executable, "-m", "slerp", "--version"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().endswith(slerp.__version__)
    r = subprocess.run(
        [sys.executable, "-m", "slerp", "interpolate", "--from", "0,0,0,1", "--to", "0,0,1,0"]
        + ["--steps", "2"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[2] == "0.5,0.0,0.0,0.7071067811865476,0.7071067811865476"
