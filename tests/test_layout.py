"""The layout rules: the command line is a thin layer over public library calls (no module of
slerp/cli imports an underscore name of another package), slerp.io only reads and writes, and
option names come from slerp.options."""

from __future__ import annotations

import ast
from pathlib import Path

import click
import pytest

import slerp
import slerp.io
from slerp import keyframes, options
from slerp.cli import main

PKG = Path(slerp.__file__).resolve().parent
CLI = PKG / "cli"


def _private(part: str) -> bool:
    return part.startswith("_") and not (part.startswith("__") and part.endswith("__"))


def private_uses(source: str, package: str = "slerp.cli") -> list[str]:
    """Where ``source`` (a module of ``package``) imports, or reaches through an imported
    module, an underscore name that belongs to another package."""
    found = []
    imported: set[str] = set()  # local names bound to modules or names of other packages
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against the package
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            inside = mod == package or mod.startswith(package + ".")
            if not inside:
                if any(_private(p) for p in mod.split(".")):
                    found.append(f"line {node.lineno}: from {mod} import ...")
                for a in node.names:
                    if _private(a.name):
                        found.append(f"line {node.lineno}: from {mod} import {a.name}")
                    imported.add(a.asname or a.name)
        elif isinstance(node, ast.Import):
            for a in node.names:
                inside = a.name == package or a.name.startswith(package + ".")
                if not inside and any(_private(p) for p in a.name.split(".")):
                    found.append(f"line {node.lineno}: import {a.name}")
                if not inside:
                    imported.add(a.asname or a.name.split(".")[0])
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Attribute) and _private(node.attr):
            root = node.value
            while isinstance(root, ast.Attribute):
                root = root.value
            if isinstance(root, ast.Name) and root.id in imported:
                found.append(f"line {node.lineno}: {ast.unparse(node)}")
    return found


@pytest.mark.parametrize(
    "snippet",
    [
        "from slerp.io._model import UNIT_ERROR",
        "from slerp.io import _table",
        "from slerp._array import check_choice",
        "import slerp.io._gltf_write",
        "import slerp.io\nx = slerp.io._table.write_csv",
        "from slerp import io\nio._input_files(None)",
        "from .. import _core",
    ],
)
def test_the_checker_finds_private_imports(snippet):
    assert private_uses(snippet)


@pytest.mark.parametrize(
    "snippet",
    ["from slerp.cli import common", "from slerp.cli.common import Fail", "import slerp.io"],
)
def test_the_checker_allows_public_and_own_names(snippet):
    assert private_uses(snippet) == []


@pytest.mark.parametrize("path", sorted(CLI.glob("*.py")), ids=lambda p: p.name)
def test_no_cli_module_imports_a_private_name_of_another_package(path):
    assert private_uses(path.read_text(encoding="utf-8")) == []


def test_there_is_one_module_a_command():
    modules = {p.stem for p in CLI.glob("*.py")} - {"__init__", "__main__", "common"}
    assert modules == set(main.commands)


def test_io_only_reads_and_writes():
    assert not (PKG / "io" / "ops.py").exists()
    for name in ("resample", "simplify", "summarize", "select", "parse_tolerance"):
        assert not hasattr(slerp.io, name)
        assert hasattr(keyframes, name) or hasattr(slerp, name)


def _choices(command: str, option: str) -> tuple[str, ...]:
    (p,) = [p for p in main.commands[command].params if p.name == option]
    assert isinstance(p.type, click.Choice)
    return tuple(p.type.choices)


def test_cli_choices_come_from_slerp_options():
    assert _choices("resample", "method") == options.METHODS
    assert _choices("resample", "by") == options.SAMPLE_BY
    assert _choices("simplify", "method") == options.SIMPLIFY_METHODS
    assert _choices("inspect", "in_format") == options.FORMATS == slerp.io.FORMATS
    assert _choices("convert", "out_format") == options.FORMATS
    assert _choices("interpolate", "out_format") == options.TEXT_FORMATS
    assert set(_choices("interpolate", "method")) == set(options.METHODS) - {"cubicspline"}
