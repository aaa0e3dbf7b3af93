"""Writers never write what readers reject (issue 10, item 6): the error says what and where,
and nothing is written. Each case here was written before the fix."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import slerp.io as sio
from slerp.io import Document, RotationTrack

ID = [0.0, 0.0, 0.0, 1.0]
Q90 = [0.0, 0.0, np.sqrt(0.5), np.sqrt(0.5)]


def track(name="hip", times=(0.0, 1.0), rots=(ID, Q90), **kw) -> RotationTrack:
    return RotationTrack(
        name=name, times=np.array(times, float), rotations=np.array(rots, float), **kw
    )


BAD = {
    "nan rotation": (track(rots=(ID, [np.nan, 0, 0, 1])), ("rotation 1", "not finite")),
    "non-unit": (track(rots=(ID, [0, 0, 0, 2.0])), ("rotation 1", "not a unit", "norm 2")),
    "huge": (track(rots=(ID, [0, 0, 0, 1e300])), ("rotation 1", "norm 1e+300")),
    "decreasing": (track(times=(1.0, 0.5)), ("time 1", "before time 0")),
    "duplicate": (track(times=(0.5, 0.5)), ("time 1", "equal to time 0")),
    "nan time": (track(times=(0.0, np.nan)), ("time 1", "not finite")),
    "empty": (track(times=(), rots=np.zeros((0, 4))), ("no keys",)),
}


@pytest.mark.parametrize("fmt", ["json", "csv", "bvh", "gltf", "glb"])
@pytest.mark.parametrize("case", list(BAD))
def test_bad_tracks_are_refused_and_nothing_written(tmp_path, fmt, case):
    tr, words = BAD[case]
    out = tmp_path / f"o.{fmt}"
    with pytest.raises(sio.FormatError) as ei:
        sio.write(out, [tr])
    msg = str(ei.value)
    assert "'hip'" in msg, msg
    for w in words:
        assert w in msg, msg
    assert list(tmp_path.iterdir()) == []


def test_gltf_times_beyond_float32(tmp_path):
    with pytest.raises(sio.FormatError, match=r"time 1 \(1e\+300 s\) does not fit glTF's float32"):
        sio.write(tmp_path / "o.gltf", [track(times=(0.0, 1e300))])
    assert list(tmp_path.iterdir()) == []
    sio.write(tmp_path / "o.json", [track(times=(0.0, 1e300))])  # JSON holds float64


@pytest.mark.parametrize("ft", [-1.0, 0.0, np.nan])
def test_bvh_frame_time_must_be_positive(tmp_path, ft):
    doc = Document(tracks=[track(times=(0.0,), rots=(ID,))], format="bvh", frame_time=ft)
    with pytest.raises(sio.FormatError, match="Frame Time:' must be a positive"):
        sio.write(tmp_path / "o.bvh", doc)
    assert list(tmp_path.iterdir()) == []


def test_duplicate_csv_names(tmp_path):
    with pytest.raises(sio.FormatError, match="tracks 0 and 1 are both named 'hip'"):
        sio.write(tmp_path / "o.csv", [track(), track()])
    with pytest.raises(sio.FormatError, match="line break"):
        sio.write(tmp_path / "o.csv", [track("a\nb"), track()])
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("fmt", ["json", "csv", "bvh", "gltf", "glb"])
def test_what_is_written_reads_back(tmp_path, fmt):
    tr = track(times=(0.0, 0.5, 1.0), rots=(ID, Q90, ID))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sio.write(tmp_path / f"o.{fmt}", [tr])
    back = sio.read(tmp_path / f"o.{fmt}").tracks[0]
    np.testing.assert_allclose(back.times, tr.times, atol=1e-6)
    np.testing.assert_allclose(np.abs((back.rotations * tr.rotations).sum(1)), 1, atol=1e-6)


def test_bvh_warns_when_it_drops_a_start_time(tmp_path):
    tr = track(times=(1.25, 1.5, 1.75), rots=(ID, Q90, ID))
    with pytest.warns(sio.FormatWarning, match="start at 1.25 s.*dropped"):
        sio.write(tmp_path / "o.bvh", [tr])
    assert sio.read(tmp_path / "o.bvh").tracks[0].times[0] == 0


def test_bvh_warns_when_it_merges_animations(tmp_path):
    a = track("a", animation="Walk")
    b = track("b", animation="Run")
    with pytest.warns(sio.FormatWarning, match=r"\['Walk', 'Run'\].*dropped"):
        sio.write(tmp_path / "o.bvh", [a, b])


def test_path_does_not_matter(tmp_path):
    # refused before any folder or file is touched, even for a companion in a new folder
    with pytest.raises(sio.FormatError):
        sio.write(tmp_path / "new" / "o.gltf", [BAD["non-unit"][0]])
    assert not (tmp_path / "new").exists() or list((tmp_path / "new").iterdir()) == []
    assert Path(tmp_path).exists()
