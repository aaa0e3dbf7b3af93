"""What the types promise at run time: no private parameter in the public signatures, the two
dtype stubs of the compiled module alike, and the submodules importable by name (stubtest
and ``mypy --strict tests/typing`` check the rest in ``make lint``)."""

from __future__ import annotations

import importlib
import inspect
import pydoc
from pathlib import Path

import pytest

import slerp

STUBS = Path(slerp.__file__).resolve().parent / "_core"


def test_help_of_track_shows_no_private_parameter() -> None:
    text = pydoc.render_doc(slerp.Track, renderer=pydoc.plaintext)
    assert "_angles" not in text
    for fn in (slerp.Track, slerp.Track.from_euler, slerp.Track.from_matrix, slerp.Track.sample):
        params = inspect.signature(fn).parameters
        assert not [p for p in params if p.startswith("_")], fn


def test_public_functions_have_no_private_parameter() -> None:
    for name in slerp.__all__:
        obj = getattr(slerp, name)
        if inspect.isfunction(obj):
            params = inspect.signature(obj).parameters
            assert not [p for p in params if p.startswith("_")], name


def test_the_float32_stub_is_the_float64_stub_with_its_dtype() -> None:
    f64 = (STUBS / "f64.pyi").read_text()
    f32 = (STUBS / "f32.pyi").read_text()
    swapped = f64.replace("float64", "@").replace("f64", "#")
    swapped = swapped.replace("@", "float32").replace("#", "f32")
    # the module docstrings name each other
    assert f32.splitlines()[1:] == swapped.splitlines()[1:]


@pytest.mark.parametrize("sub", ["f64", "f32", "small"])
def test_submodules_import_by_name(sub: str) -> None:
    mod = importlib.import_module(f"slerp._core.{sub}")
    assert mod is getattr(slerp._core, sub)
    assert mod.__name__ == f"slerp._core.{sub}"
    assert (STUBS / f"{sub}.pyi").is_file()


def test_lin_euler_tracks_keep_their_given_angles() -> None:
    # from_euler's private constructor path: the angles as given (here 350 degrees, not -10)
    tr = slerp.Track.from_euler([0, 1], "ZYX", [[0, 0, 0], [350, 0, 0]], True, "lin_euler")
    assert slerp.as_euler(tr(0.5), "ZYX", degrees=True).round(9)[0] == 175.0
    assert tr.method == "lin_euler"


def test_euler_sequence_literals_are_what_the_core_parses() -> None:
    from itertools import product

    from slerp import _core
    from slerp.options import AXES_SEQS, EULER_SEQS

    def parses(check: object, s: str) -> bool:
        try:
            check(s)  # type: ignore[operator]
        except slerp.InvalidArgumentError:
            return False
        return True

    words = ["".join(p) for n in range(0, 5) for p in product("xyzXYZw", repeat=n)]
    assert {w for w in words if parses(_core.f64.check_seq, w)} == set(EULER_SEQS)
    assert {w for w in words if parses(_core.f64.check_axes, w)} == set(AXES_SEQS)
