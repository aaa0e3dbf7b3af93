"""The built wheel installs and runs like a library: a fresh venv, no Rust toolchain (issue 17).

One wheel per session: ``$SLERP_WHEEL`` if set (e.g. ``make wheel``'s ``dist/*.whl``), else
``maturin build --release`` into a temporary folder (cargo reuses the release build of
``make build``, so this costs a link and a zip). Each fresh venv gets the wheel and numpy
(and click, rich for ``[cli]``) from a local folder of wheels (``pip download`` of the pins of
requirements/dev.lock), installed with ``--no-index``, and runs with ``cargo``, ``rustc`` and
``maturin`` off ``PATH``. Select these tests with ``-m wheel``; skip them with ``-m 'not wheel'``.
"""

from __future__ import annotations

import email.parser
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import slerp

# one worker under pytest-xdist (`make test`): the session fixtures build one wheel and its venvs
pytestmark = [pytest.mark.wheel, pytest.mark.xdist_group("wheel")]

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements" / "dev.lock"
GLTF = ROOT / "tests" / "data" / "gltf" / "blender_io_roundtrip" / "01_cs_rotate.gltf"
TOOLS = ("cargo", "rustc", "maturin")
MATURIN = Path(sys.executable).parent / "maturin"


def _run(cmd: list[str | Path], **kw: Any) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)


def _check(r: subprocess.CompletedProcess[str]) -> subprocess.CompletedProcess[str]:
    assert r.returncode == 0, f"{r.args} exited {r.returncode}\n{r.stdout}\n{r.stderr}"
    return r


@pytest.fixture(scope="session")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    given = os.environ.get("SLERP_WHEEL")
    if given:
        path = Path(given)
        assert path.is_file(), f"SLERP_WHEEL={given} is not a file"
        return path
    out = tmp_path_factory.mktemp("wheel")
    _check(
        _run(
            [MATURIN, "build", "--release", "--out", out, "--interpreter", sys.executable],
            cwd=ROOT,
            timeout=3000,
        )
    )
    (whl,) = out.glob("*.whl")
    return whl


@pytest.fixture(scope="session")
def wheelhouse(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """numpy, click, rich and their dependencies as wheels, at the lock's versions."""
    d = tmp_path_factory.mktemp("wheelhouse")
    _check(
        _run(
            [sys.executable, "-m", "pip", "download", "-q", "--only-binary=:all:", "-d", d]
            + ["-c", LOCK, "numpy", "click", "rich"],
            timeout=600,
        )
    )
    return d


def _no_rust_env(venv: Path) -> dict[str, str]:
    """The environment of a user without a Rust toolchain: the venv first on PATH, no folder
    holding cargo, rustc or maturin, no PYTHONPATH, no other venv."""
    keep = [
        p
        for p in os.environ.get("PATH", "").split(os.pathsep)
        if p and not any((Path(p) / t).exists() for t in TOOLS)
    ]
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV", "PYTHONSTARTUP")
    }
    env["PATH"] = os.pathsep.join([str(venv / "bin"), *keep])
    for t in TOOLS:
        assert shutil.which(t, path=env["PATH"]) is None, t
    return env


def _make_venv(root: Path, wheel: Path, wheelhouse: Path, extras: str) -> Path:
    venv = root / "venv"
    _check(_run([sys.executable, "-m", "venv", "--without-pip", venv], timeout=300))
    target = f"{wheel}[{extras}]" if extras else str(wheel)
    _check(
        _run(
            [sys.executable, "-m", "pip", "--python", venv / "bin" / "python", "install", "-q"]
            + ["--no-index", "--find-links", wheelhouse, "--only-binary=:all:", target],
            timeout=600,
        )
    )
    return venv


@pytest.fixture(scope="session")
def bare_venv(tmp_path_factory: pytest.TempPathFactory, wheel: Path, wheelhouse: Path) -> Path:
    """``pip install slerp``: the wheel and numpy, nothing else."""
    return _make_venv(tmp_path_factory.mktemp("bare"), wheel, wheelhouse, "")


@pytest.fixture(scope="session")
def cli_venv(tmp_path_factory: pytest.TempPathFactory, wheel: Path, wheelhouse: Path) -> Path:
    """``pip install 'slerp[cli]'``."""
    return _make_venv(tmp_path_factory.mktemp("cli"), wheel, wheelhouse, "cli")


def _in(venv: Path, args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return _run(args, cwd=cwd, env=_no_rust_env(venv), timeout=300)


PROBE = """
import json, sys
import numpy as np
import slerp, slerp.io
q = slerp.slerp([0, 0, 0, 1.0], [0, 0, 1.0, 0], [0.0, 0.5, 1.0])
doc = slerp.io.read(sys.argv[1])
tr = doc.tracks[0]
print(json.dumps({
    "file": slerp.__file__,
    "version": slerp.__version__,
    "q": q.tolist(),
    "tracks": len(doc.tracks),
    "method": tr.method,
    "keys": tr.rotations.shape[0],
    "heavy": sorted({m.partition(".")[0] for m in sys.modules}
                    & {"matplotlib", "click", "rich", "scipy", "dask"}),
}))
"""


# --- the files ----------------------------------------------------------------------------------


def _metadata(wheel: Path) -> tuple[email.message.Message, list[str], str]:
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        (meta,) = [n for n in names if n.endswith(".dist-info/METADATA")]
        (eps,) = [n for n in names if n.endswith(".dist-info/entry_points.txt")]
        msg = email.parser.Parser().parsestr(z.read(meta).decode())
        return msg, names, z.read(eps).decode()


def test_wheel_is_abi3_and_requires_only_numpy(wheel: Path) -> None:
    assert re.fullmatch(r"slerp-0\.1\.0-cp310-abi3-[a-z0-9_.]+\.whl", wheel.name), wheel.name
    msg, names, eps = _metadata(wheel)
    requires = msg.get_all("Requires-Dist") or []
    unconditional = [r for r in requires if "extra ==" not in r]
    assert [re.split(r"[<>=!~ ;\[]", r)[0] for r in unconditional] == ["numpy"], requires
    by_extra: dict[str, list[str]] = {}
    for r in requires:
        m = re.search(r"""extra == ['"]([a-z]+)['"]""", r)
        if m:
            by_extra.setdefault(m.group(1), []).append(re.split(r"[<>=!~ ;\[]", r)[0])
    assert by_extra == {
        "cli": ["click", "rich"],
        "report": ["matplotlib"],
        "dask": ["dask"],
        "scipy": ["scipy"],
        "xp": ["array-api-compat"],
        "all": ["slerp"],
    }
    assert sorted(msg.get_all("Provides-Extra") or []) == [
        "all",
        "cli",
        "dask",
        "report",
        "scipy",
        "xp",
    ]
    assert msg["Requires-Python"] == ">=3.10"
    assert msg["License-Expression"] == "MIT OR Apache-2.0"
    assert sorted(msg.get_all("License-File") or []) == ["LICENSE-APACHE", "LICENSE-MIT"]
    assert any(n.endswith(".dist-info/licenses/LICENSE-MIT") for n in names)
    assert any(n.endswith(".dist-info/licenses/LICENSE-APACHE") for n in names)
    assert {u.split(",")[0] for u in msg.get_all("Project-URL") or []} >= {"Homepage", "Source"}
    assert "Typing :: Typed" in (msg.get_all("Classifier") or [])
    assert "quaternion" in (msg["Keywords"] or "")
    assert re.search(r"^slerp\s*=\s*slerp\.__main__:main$", eps, re.M), eps
    assert "slerp/py.typed" in names
    assert "slerp/report/assets/viewer.bundle.js" in names
    (core,) = [n for n in names if n.startswith("slerp/_core") and not n.endswith(".pyi")]
    assert core.endswith(".abi3.so"), core
    stubs = {"__init__", "f64", "f32", "small"}
    assert {f"slerp/_core/{s}.pyi" for s in stubs} <= set(names), "the _core stubs"


def test_sdist_holds_the_sources_and_licenses(tmp_path: Path) -> None:
    _check(_run([MATURIN, "sdist", "--out", tmp_path], cwd=ROOT, timeout=600))
    (sdist,) = tmp_path.glob("slerp-0.1.0.tar.gz")
    with tarfile.open(sdist) as t:
        names = {n.split("/", 1)[1] for n in t.getnames() if "/" in n}
    for f in (
        "pyproject.toml",
        "Cargo.toml",
        "Cargo.lock",
        "LICENSE-MIT",
        "LICENSE-APACHE",
        "README.md",
        "python/slerp/__init__.py",
        "crates/slerp-core/Cargo.toml",
        "crates/slerp-python/Cargo.toml",
        "crates/slerp-core/src/lib.rs",
        "crates/slerp-python/src/lib.rs",
        "python/slerp/report/assets/viewer.bundle.js",
        "python/slerp/py.typed",
    ):
        assert f in names, f


# --- installed into a fresh venv, no Rust on PATH -----------------------------------------------


def test_bare_install_runs_the_library_without_rust(bare_venv: Path, tmp_path: Path) -> None:
    r = _check(_in(bare_venv, ["python", "-c", PROBE, str(GLTF)], tmp_path))
    out = json.loads(r.stdout)
    assert Path(out["file"]).is_relative_to(bare_venv), out["file"]  # not the source tree
    assert out["version"] == slerp.__version__
    h = 0.5**0.5
    np.testing.assert_allclose(out["q"], [[0, 0, 0, 1], [0, 0, h, h], [0, 0, 1, 0]], atol=1e-15)
    assert (out["tracks"], out["method"], out["keys"]) == (1, "cubicspline", 3)
    assert out["heavy"] == []
    # only numpy came with it
    for mod in ("click", "rich", "matplotlib"):
        r = _in(bare_venv, ["python", "-c", f"import {mod}"], tmp_path)
        assert r.returncode == 1 and "ModuleNotFoundError" in r.stderr, (mod, r.stderr)


def test_bare_install_script_says_to_install_the_cli_extra(bare_venv: Path, tmp_path: Path) -> None:
    for args in (["slerp", "--help"], ["python", "-m", "slerp", "inspect", str(GLTF)]):
        r = _in(bare_venv, args, tmp_path)
        assert r.returncode == 1, (args, r.stdout, r.stderr)
        assert r.stderr == (
            "slerp: error: the slerp command line needs click, rich, which are not installed: "
            "pip install 'slerp[cli]'\n"
        )
    r = _in(bare_venv, ["python", "-c", "import slerp.report"], tmp_path)
    assert r.returncode == 1
    assert r.stderr.strip().splitlines()[-1] == (
        "slerp.extras.MissingExtraError: slerp.report needs matplotlib, which is not installed: "
        "pip install 'slerp[report]'"
    )


def test_cli_extra_gives_the_command_line(cli_venv: Path, tmp_path: Path) -> None:
    r = _check(_in(cli_venv, ["slerp", "--help"], tmp_path))
    assert r.stdout.startswith("Usage: slerp [OPTIONS] [COMMAND] [ARGS]...")
    for command in ("inspect", "resample", "simplify", "convert", "interpolate", "report"):
        assert re.search(rf"^\s+{command}\s", r.stdout, re.M), command
    r = _check(_in(cli_venv, ["slerp", "--version"], tmp_path))
    assert r.stdout.strip().endswith(slerp.__version__)
    r = _check(_in(cli_venv, ["slerp", "inspect", str(GLTF), "--json"], tmp_path))
    assert json.loads(r.stdout)["tracks"][0]["keys"] == 3
    # the report needs one more extra, and says so
    r = _in(cli_venv, ["slerp", "report", "-o", "r.html"], tmp_path)
    assert r.returncode == 1
    assert r.stderr == (
        "slerp: error: slerp report needs matplotlib, which is not installed: "
        "pip install 'slerp[report]'\n"
    )
    assert not (tmp_path / "r.html").exists()
