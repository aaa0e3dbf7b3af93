"""The layout rules: the command line is a thin layer over public library calls (no module of
slerp/cli imports an underscore name of another package), slerp.io only reads and writes, and
option names come from slerp.options."""

from __future__ import annotations

import ast
import subprocess
import sys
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


# --- the module graph ------------------------------------------------------------------------


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PKG.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


#: every module of the package (the compiled ``slerp._core`` by its stubs)
MODULES = {_module_name(p): p for p in sorted(PKG.rglob("*.py"))}
MODULES.update({_module_name(p): p for p in sorted(PKG.rglob("*.pyi")) if "_core" in p.parts})


def _type_checking(node: ast.AST) -> bool:
    t = getattr(node, "test", None)
    return isinstance(node, ast.If) and (
        (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING")
        or (isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")
    )


def imports_of(module: str, source: str) -> set[str]:
    """The modules of the package that ``module`` imports, at its top or in a function (the
    lazy imports count), but not under ``if TYPE_CHECKING:`` (never run). ``from a import
    b`` is an import of module ``a.b`` when there is one, else of ``a``; a package's parent
    packages, which Python imports first, are not counted (as import-linter counts)."""
    tree = ast.parse(source)
    skipped = {id(n) for t in ast.walk(tree) if _type_checking(t) for n in ast.walk(t)}
    is_pkg = MODULES[module].name.startswith("__init__.")
    out: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name in MODULES)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".") if is_pkg else module.split(".")[:-1]
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            for a in node.names:
                sub = f"{mod}.{a.name}"
                out.add(sub if sub in MODULES else mod)
    return {m for m in out if m in MODULES and m != module}


def import_graph() -> dict[str, set[str]]:
    return {
        m: (imports_of(m, p.read_text(encoding="utf-8")) if p.suffix == ".py" else set())
        for m, p in MODULES.items()
    }


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_cycle_finder_finds_a_lazy_import_circle():
    a = "slerp.io._model"
    src = "def clips(self):\n    from slerp.io._clips import clips_of\n"
    graph = {m: set() for m in MODULES}
    graph[a] = imports_of(a, src)
    graph["slerp.io._clips"] = imports_of("slerp.io._clips", "from slerp.io._model import X")
    assert cycles(graph) == [["slerp.io._clips", "slerp.io._model"]]
    guarded = (
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from slerp.io import _clips\n"
    )
    assert imports_of(a, guarded) == set()
    assert imports_of("slerp.io", "from . import formats, paths") == {
        "slerp.io.formats",
        "slerp.io.paths",
    }


def test_no_import_circle_among_the_modules():
    graph = import_graph()
    assert len(graph) > 60  # the whole package, cli/, batch/, report/ included
    assert graph["slerp.io._model"] >= {"slerp.io._clips", "slerp.io._tracks"}
    assert cycles(graph) == []


# --- formats: asked of the table, never compared by name --------------------------------------

#: The format packages: the table, each family's module and the readers and writers behind
#: them. Only these may name a format.
FORMAT_PACKAGES = (
    ("io/formats/",)
    + tuple(
        f"io/_{m}.py"
        for m in (
            "gltf_read",
            "gltf_source",
            "gltf_write",
            "gltf_files",
            "bvh",
            "rig",
            "table",
            "clip_tables",
            "clip_readers",
        )
    )
    + ("io/_checks.py",)
)

#: Comparisons of format names outside the format packages that another change removes (the
#: command line and the batch runner are being rewritten to one path per command): each is
#: (module, code). The test fails on any other, and on these once they are gone and still
#: listed.
PENDING: set[tuple[str, str]] = set()


def _strings(node: ast.AST | None) -> list[str]:
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [node.value]
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return [s for e in node.elts for s in _strings(e)]
    return []


def format_names_compared(source: str, names: set[str]) -> list[str]:
    """The comparisons (``==``, ``!=``, ``in``), ``match`` cases and dict literals of
    ``source`` that hold a format's name."""
    found = []
    for node in ast.walk(ast.parse(source)):
        hit: list[str] = []
        if isinstance(node, ast.Compare):
            hit = [s for o in (node.left, *node.comparators) for s in _strings(o) if s in names]
        elif isinstance(node, ast.Dict):
            hit = [s for k in node.keys for s in _strings(k) if s in names]
        elif isinstance(node, ast.match_case) and isinstance(node.pattern, ast.MatchValue):
            hit = [s for s in _strings(node.pattern.value) if s in names]
        if hit:
            found.append(ast.unparse(node))
    return found


@pytest.mark.parametrize(
    "snippet",
    [
        'if doc.format == "bvh": pass',
        'x = fmt in ("gltf", "glb")',
        "ext = {'csv-wide': '.csv'}",
        'match fmt:\n    case "npz":\n        pass',
    ],
)
def test_the_checker_finds_format_names(snippet):
    assert format_names_compared(snippet, set(slerp.io.FORMATS))


def test_no_module_outside_the_format_packages_compares_a_format_name():
    names = set(slerp.io.FORMATS)
    found = set()
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(PKG).as_posix()
        if rel.startswith(FORMAT_PACKAGES):
            continue
        found |= {(rel, code) for code in format_names_compared(path.read_text("utf-8"), names)}
    assert found - PENDING == set(), "ask slerp.io.formats what the format holds"
    assert PENDING - found == set(), "gone: take them off PENDING"


def test_slerp_io_has_no_untyped_side_channel():
    """The tracks carry what their reader records as named, typed fields (``joint``,
    ``storage``, ``origin``, ``as_read``): no ``dict[str, Any]`` (or ``Any``) field, no
    ``source=`` given to a track, no ``.source[...]`` / ``.source.get(...)`` look-up in
    slerp.io."""
    import typing

    from slerp.io import _tracks

    for cls in (_tracks.RotationTrack, _tracks.VectorTrack, _tracks.PositionTrack):
        hints = typing.get_type_hints(cls)
        assert "source" not in hints
        for name, hint in hints.items():
            assert hint is not typing.Any, (cls.__name__, name)
            assert typing.get_origin(hint) is not dict, (cls.__name__, name, hint)
    tracks = {"RotationTrack", "VectorTrack", "PositionTrack"}
    for path in sorted((PKG / "io").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text("utf-8"))):
            where = f"{path.name}:{getattr(node, 'lineno', 0)}"
            if isinstance(node, ast.Call):
                f = node.func
                name = f.id if isinstance(f, ast.Name) else getattr(f, "attr", "")
                if name in tracks:
                    assert "source" not in {k.arg for k in node.keywords}, where
            if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Attribute):
                assert node.value.attr != "source", where
            if isinstance(node, ast.Attribute) and node.attr in ("get", "setdefault", "update"):
                inner = node.value
                assert not (isinstance(inner, ast.Attribute) and inner.attr == "source"), where


# --- import slerp at the array layer -----------------------------------------------------------


def test_import_slerp_loads_neither_io_nor_keyframes():
    code = (
        "import sys, slerp\n"
        "heavy = sorted(m for m in sys.modules if m.startswith(('slerp.io', 'slerp.keyframes',"
        " 'slerp.clip', 'slerp.skeleton', 'slerp.tolerance')))\n"
        "print(heavy)\n"
        "slerp.simplify_clip, slerp.Skeleton\n"
        "print('slerp.keyframes' in sys.modules, 'slerp.io' in sys.modules)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.split("\n")[:2] == ["[]", "True True"]


def test_the_lazy_names_are_public_and_load_on_first_use():
    lazy = slerp._LAZY
    assert set(lazy) <= set(slerp.__all__) <= set(dir(slerp))
    for name, module in lazy.items():
        value = getattr(slerp, name)
        assert value is getattr(sys.modules[module], name)
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        slerp.nothing  # noqa: B018


def test_architecture_says_how_to_add_a_format_in_at_most_25_lines():
    text = (PKG.parent.parent / "ARCHITECTURE.md").read_text(encoding="utf-8")
    head = "## How to add a format"
    assert head in text
    section = text.split(head, 1)[1].split("\n## ", 1)[0]
    lines = section.strip("\n").splitlines()
    assert 5 <= len(lines) <= 25
    assert "formats.register" in section and "Format(" in section


def test_architecture_is_a_map_of_at_most_250_lines():
    """ARCHITECTURE.md holds the parts, the data flow and the decisions in a line or two each;
    the long form and the measurements live in bench/ (issue 24)."""
    text = (PKG.parent.parent / "ARCHITECTURE.md").read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 250
    for head in (
        "## Parts",
        "## Data flow of one call",
        "## Data flow of a file command",
        "## Decisions",
    ):
        assert head in text
    assert (PKG.parent.parent / "bench" / "DESIGN_NOTES.md").is_file()
