"""The clip tables for data work (slerp.io._clip_tables): wide CSV, JSON clip and .npz —
written from BVH and glTF documents, loaded by plain numpy / csv / json, read back by slerp,
and world positions checked against an FK written here in numpy."""

from __future__ import annotations

import csv
import io
import json
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest

import bvh_skeleton
import slerp
import slerp.io as sio
from slerp import keyframes

DATA = Path(__file__).resolve().parent / "data"
FOX = DATA / "gltf/khronos/Fox.glb"
FIGURE = DATA / "gltf/khronos/RiggedFigure.glb"
CMU = DATA / "bvh/cmu/01_01.bvh"
CMU_UNIT = 0.05644


@pytest.fixture(scope="module")
def cmu():
    return sio.read(CMU)


@pytest.fixture(scope="module")
def fox():
    return sio.read(FOX)


def quat_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of unit quaternions (..., 4), x y z w: written out."""
    x, y, z, w = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def numpy_fk(parents, rotations, translations, scales=None) -> np.ndarray:
    """World positions (M, J, 3) from local T·R·S per frame, parents before children."""
    m, nj = rotations.shape[:2]
    lin = quat_matrix(rotations)
    if scales is not None:
        lin = lin * scales[..., None, :]
    wl = np.zeros((m, nj, 3, 3))
    wp = np.zeros((m, nj, 3))
    for j, p in enumerate(parents):
        if p < 0:
            wl[:, j], wp[:, j] = lin[:, j], translations[:, j]
        else:
            wl[:, j] = wl[:, p] @ lin[:, j]
            wp[:, j] = np.einsum("mab,mb->ma", wl[:, p], translations[:, j]) + wp[:, p]
    return wp


def axis_matrix(axis: str, deg: np.ndarray) -> np.ndarray:
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    rows = {
        "X": [[o, z, z], [z, c, -s], [z, s, c]],
        "Y": [[c, z, s], [z, o, z], [-s, z, c]],
        "Z": [[c, -s, z], [s, c, z], [z, z, o]],
    }[axis]
    return np.moveaxis(np.array(rows), (0, 1), (-2, -1))


def bvh_world_positions(path: Path, metres: float) -> tuple[list[str], np.ndarray]:
    """A BVH's world joint positions (M, J, 3) in metres, from its own text (the parser of
    tests/bvh_skeleton.py) and rotation matrices multiplied in channel order."""
    b = bvh_skeleton.parse(path)
    m = b.motion.shape[0]
    nj = len(b.names)
    wl = np.zeros((m, nj, 3, 3))
    wp = np.zeros((m, nj, 3))
    for j, p in enumerate(b.parents):
        r = np.broadcast_to(np.eye(3), (m, 3, 3)).copy()
        t = np.tile(np.array(b.offsets[j], dtype=np.float64), (m, 1))
        for col, ch in zip(b.columns(j), b.channels[j]):
            if ch.endswith("rotation"):
                r = r @ axis_matrix(ch[0].upper(), b.motion[:, col])
            else:
                t[:, "XYZ".index(ch[0].upper())] = b.motion[:, col]
        if p < 0:
            wl[:, j], wp[:, j] = r, t
        else:
            wl[:, j] = wl[:, p] @ r
            wp[:, j] = np.einsum("mab,mb->ma", wl[:, p], t) + wp[:, p]
    return b.names, wp * metres


def scale_of(pos: np.ndarray) -> float:
    return float(np.ptp(pos.reshape(-1, 3), axis=0).max())


# --- npz ------------------------------------------------------------------------------------


def test_npz_of_cmu_loads_with_numpy_alone_and_matches_an_independent_fk(cmu, tmp_path):
    (p,) = sio.write(tmp_path / "01_01.npz", cmu, bvh_unit=CMU_UNIT)
    with np.load(p, allow_pickle=False) as z:
        a = {k: z[k] for k in z.files}
    assert a["names"].dtype.kind == "U" and a["parents"].dtype == np.int64
    assert str(a["unit"]) == "m" and str(a["clip"]) == "01_01"
    assert "0.05644" in str(a["source_unit"])
    m, nj = a["rotations"].shape[:2]
    assert a["times"].shape == (m,) and a["positions"].shape == (m, nj, 3)
    assert a["offsets"].shape == (nj, 3) and a["translations"].shape == (m, nj, 3)
    names, ref = bvh_world_positions(CMU, CMU_UNIT)
    assert a["names"].tolist() == names
    assert m == ref.shape[0] == 2752
    tol = 1e-9 * scale_of(ref)
    np.testing.assert_allclose(a["positions"], ref, rtol=0, atol=tol)
    # the local arrays compose into the same world positions
    fk = numpy_fk(a["parents"], a["rotations"], a["translations"], a["scales"])
    np.testing.assert_allclose(fk, a["positions"], rtol=0, atol=tol)
    np.testing.assert_allclose(a["times"], np.arange(m) * cmu.frame_time, rtol=0, atol=1e-12)


def test_npz_bytes_are_reproducible_and_read_back(cmu, tmp_path):
    (a,) = sio.write(tmp_path / "a.npz", cmu)
    (b,) = sio.write(tmp_path / "b.npz", cmu)
    assert a.read_bytes() == b.read_bytes()  # fixed zip dates: same clip, same bytes
    back = sio.read(a)
    assert back.format == "npz" and back.animations == ["01_01"]
    (clip,) = back.clips
    (orig,) = sio.metric_clips(cmu)[0]
    ts = np.load(a)["times"]
    p0, p1 = orig.sample(ts), clip.sample(ts)
    np.testing.assert_array_equal(p1.rotations, p0.rotations)
    np.testing.assert_allclose(p1.translations, p0.translations, rtol=0, atol=1e-15)
    assert clip.skeleton.names == orig.skeleton.names


def test_npz_refuses_pickled_objects(tmp_path):
    p = tmp_path / "obj.npz"
    np.savez(p, names=np.array([{"a": 1}], dtype=object))
    with pytest.raises(sio.FormatError, match="obj.npz: member 'names.npy' holds Python objects"):
        sio.read(p)


def test_npz_member_declaring_more_than_it_holds_is_refused_before_allocating(tmp_path):
    big = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        big, {"descr": "<f8", "fortran_order": False, "shape": (10**13,)}
    )
    p = tmp_path / "bomb.npz"
    with zipfile.ZipFile(p, "w") as zf:
        zf.writestr("times.npy", big.getvalue() + b"\0" * 64)
    with pytest.raises(
        sio.FormatError, match=r"member 'times.npy' declares shape \(10000000000000,\)"
    ):
        sio.read(p)


def test_npz_missing_array_and_bad_shape_are_named(tmp_path):
    p = tmp_path / "bad.npz"
    np.savez(p, names=np.array(["a"]), parents=np.array([-1]), times=np.array([0.0]))
    with pytest.raises(sio.FormatError, match="needs the arrays offsets, rotations, translations"):
        sio.read(p)
    np.savez(
        p,
        names=np.array(["a"]),
        parents=np.array([-1]),
        offsets=np.zeros((1, 3)),
        times=np.array([0.0, 1.0]),
        rotations=np.zeros((2, 1, 3)),
        translations=np.zeros((2, 1, 3)),
    )
    with pytest.raises(sio.FormatError, match=r"array 'rotations' must have shape \(2, 1, 4\)"):
        sio.read(p)


def test_several_clips_give_one_npz_per_clip_with_a_warning(fox, tmp_path):
    with pytest.warns(sio.FormatWarning, match="one per clip .*fox_Survey.npz"):
        files = sio.write(tmp_path / "fox.npz", fox)
    assert [f.name for f in files] == ["fox_Survey.npz", "fox_Walk.npz", "fox_Run.npz"]
    (one,) = sio.write(tmp_path / "walk.npz", fox, clip="Walk")
    assert str(np.load(one)["clip"]) == "Walk"
    with pytest.raises(sio.FormatError, match="no clip named 'Jog'"):
        sio.write(tmp_path / "jog.npz", fox, clip="Jog")


def test_gltf_npz_positions_match_numpy_fk_of_the_sampled_pose(tmp_path):
    doc = sio.read(FIGURE)
    (p,) = sio.write(tmp_path / "fig.npz", doc)
    a = np.load(p)
    (clip,) = doc.clips
    pose = clip.sample(a["times"])
    np.testing.assert_array_equal(a["rotations"], pose.rotations)
    ref = numpy_fk(clip.skeleton.parents, pose.rotations, pose.translations, pose.scales)
    np.testing.assert_allclose(a["positions"], ref, rtol=0, atol=1e-12 * scale_of(ref))


# --- JSON clip ------------------------------------------------------------------------------


def test_json_clip_holds_the_hierarchy_and_round_trips_byte_for_byte(fox, tmp_path):
    (p,) = sio.write(tmp_path / "fox.json", fox, format="json-clip")
    j = json.loads(p.read_text())
    assert j["layout"] == "slerp-clip" and j["unit"] == "m"
    sk = fox.skeleton
    assert j["skeleton"]["names"] == list(sk.names)
    assert j["skeleton"]["parents"] == sk.parents.tolist()
    assert [c["name"] for c in j["clips"]] == ["Survey", "Walk", "Run"]
    ch = j["clips"][1]["channels"][0]
    assert set(ch) >= {"joint", "path", "interpolation", "times", "values"}
    back = sio.read(p)  # a .json with this layout is read as a JSON clip
    assert back.format == "json-clip" and back.animations == ["Survey", "Walk", "Run"]
    for a, b in zip(fox.clips, back.clips):
        assert a.name == b.name and a.channels.keys() == b.channels.keys()
        ts = np.linspace(a.start, a.end, 37)
        np.testing.assert_array_equal(a.sample(ts).rotations, b.sample(ts).rotations)
        np.testing.assert_array_equal(a.sample(ts).translations, b.sample(ts).translations)
    (q,) = sio.write(tmp_path / "again.json", back, format="json-clip")
    assert q.read_bytes() == p.read_bytes()


def test_json_clip_of_bvh_is_in_metres_and_states_the_unit(cmu, tmp_path):
    (p,) = sio.write(tmp_path / "c.json", cmu, format="json-clip", bvh_unit="in")
    j = json.loads(p.read_text())
    assert j["unit"] == "m" and j["source_unit"].startswith("in (0.0254 m")
    np.testing.assert_allclose(
        j["skeleton"]["translations"], cmu.skeleton.translations * 0.0254, rtol=1e-15
    )
    back = sio.read(p)
    _, pos = slerp.forward_kinematics(back.skeleton, back.clips[0].sample([0.0, 1.0]))
    (orig,) = sio.metric_clips(cmu, "in")[0]
    _, ref = slerp.forward_kinematics(orig.skeleton, orig.sample([0.0, 1.0]))
    np.testing.assert_allclose(pos, ref, rtol=0, atol=1e-12)


def test_json_clip_keeps_cubicspline_and_step(tmp_path):
    sk = slerp.Skeleton(["a", "b"], [-1, 0], translations=[[0, 0, 0], [1, 0, 0]])
    q = slerp.from_axis_angle([0, 0, 1], [0.0, 1.0, 2.0])
    tan = np.zeros((3, 4))
    clip_tracks = [
        sio.RotationTrack(
            "a",
            [0.0, 1.0, 2.0],
            q,
            "cubicspline",
            in_tangents=tan,
            out_tangents=tan,
            joint="a",
        ),
        sio.RotationTrack("b", [0.0, 2.0], q[[0, 2]], "step", joint="b"),
    ]
    doc = sio.Document(clip_tracks, "json-clip", skeleton=sk)
    (p,) = sio.write(tmp_path / "k.json", doc, format="json-clip")
    back = sio.read(p)
    assert [t.method for t in back.tracks] == ["cubicspline", "step"]
    np.testing.assert_array_equal(back.tracks[0].in_tangents, tan)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda j: j.update(unit="cm"), "unit is 'cm'"),
        (lambda j: j["skeleton"].update(parents=[0]), "skeleton: .*"),
        (lambda j: j["clips"][0]["channels"][0].update(joint="nope"), r"channels\[0\]\.joint"),
        (lambda j: j["clips"][0]["channels"][0]["times"].reverse(), r"channels\[0\]\.times\[1\]"),
        (lambda j: j["clips"][0]["channels"][0].update(interpolation="linear"), "interpolation"),
        (
            lambda j: j["clips"][0]["channels"][0]["values"][0].__setitem__(3, 2.0),
            r"channels\[0\]: key 0 is not unit",
        ),
    ],
)
def test_json_clip_errors_name_the_place(tmp_path, edit, message):
    sk = slerp.Skeleton(["a"], [-1])
    q = slerp.from_axis_angle([0, 0, 1], [0.0, 1.0])
    tr = sio.RotationTrack("a", [0.0, 1.0], q, joint="a")
    (p,) = sio.write(tmp_path / "e.json", sio.Document([tr], "json-clip", skeleton=sk))
    j = json.loads(p.read_text())
    edit(j)
    p.write_text(json.dumps(j))
    with pytest.raises(sio.FormatError, match=message):
        sio.read(p)


# --- wide CSV -------------------------------------------------------------------------------


def test_wide_csv_parses_with_the_csv_module(cmu, tmp_path):
    (p,) = sio.write(tmp_path / "w.csv", cmu, format="csv-wide", world=True, bvh_unit=CMU_UNIT)
    with p.open(newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], np.array(rows[1:], dtype=np.float64)
    assert head[0] == "time"
    assert head[1:5] == [f"Hips.rotation.{c}" for c in "xyzw"]
    assert head[5:8] == [f"Hips.translation.{c}[m]" for c in "xyz"]
    assert head[8:11] == [f"Hips.position.{c}[m]" for c in "xyz"]
    assert body.shape == (2752, 1 + 38 * 10)
    names, ref = bvh_world_positions(CMU, CMU_UNIT)
    for j, name in enumerate(names):
        k = head.index(f"{name}.position.x[m]")
        np.testing.assert_allclose(body[:, k : k + 3], ref[:, j], rtol=0, atol=1e-9)


def test_wide_csv_reads_back_with_every_joint_as_a_root(fox, tmp_path):
    (p,) = sio.write(tmp_path / "walk.csv", fox, format="csv-wide", clip="Walk", world=True)
    back = sio.read(p)  # the header tells a wide table from a per-track CSV
    assert back.format == "csv-wide"
    (clip,) = back.clips
    (orig,) = [c for c in fox.clips if c.name == "Walk"]
    ts = keyframes.frame_times(orig)
    assert np.all(clip.skeleton.parents == -1)
    pa, pb = orig.sample(ts), clip.sample(ts)
    np.testing.assert_array_equal(pa.rotations, pb.rotations)
    np.testing.assert_array_equal(pa.translations, pb.translations)
    _, wp = slerp.forward_kinematics(orig.skeleton, pa)
    got = back.source.positions["b_Head_05"]
    np.testing.assert_array_equal(got, wp[:, orig.skeleton.index("b_Head_05")])
    (q,) = sio.write(tmp_path / "again.csv", back, format="csv-wide")
    assert (
        q.read_text().splitlines()[1].split(",")[:5] == p.read_text().splitlines()[1].split(",")[:5]
    )


def test_wide_csv_errors_name_the_line(tmp_path):
    p = tmp_path / "w.csv"
    head = "time," + ",".join(f"a.rotation.{c}" for c in "xyzw")
    p.write_text(head + "\n0,0,0,0,1\n1,0,0,x,1\n")
    with pytest.raises(sio.FormatError, match=r"w.csv:3: a.rotation.z is 'x'"):
        sio.read(p)
    p.write_text(head + "\n0,0,0,0,1\n0,0,0,0,1\n")
    with pytest.raises(sio.FormatError, match=r"w.csv:3: time 0.0 is not after"):
        sio.read(p)
    p.write_text("time,a.rotation.x,a.rotation.y\n0,0,0\n")
    with pytest.raises(sio.FormatError, match="the rotation columns lack w, z"):
        sio.read(p)
    # plain digits that overflow float64 (make fuzz, seed 26, case 55150: a time of 1e999)
    p.write_text(head + "\n0,0,0,0,1\n1e999,0,0,0,1\n")
    with pytest.raises(sio.FormatError, match=r"w.csv:3: time is 1e999 \(not finite\)"):
        sio.read(p)
    p.write_text(head + "\n0,0,0,0,1\n1,0,-1e999,0,1\n")
    with pytest.raises(sio.FormatError, match=r"w.csv:3: a.rotation.y is -1e999 \(not finite\)"):
        sio.read(p)


# --- options --------------------------------------------------------------------------------


def test_clip_formats_refuse_options_they_cannot_honour(cmu, tmp_path):
    with pytest.raises(sio.FormatError, match="stores quaternions"):
        sio.write(tmp_path / "a.npz", cmu, euler="ZXY")
    with pytest.raises(sio.FormatError, match="holds whole clips, not a subset"):
        sio.write(tmp_path / "a.npz", cmu, tracks=cmu.tracks[:2])
    with pytest.raises(sio.FormatError, match="world= adds position columns"):
        sio.write(tmp_path / "a.npz", cmu, world=True)
    with pytest.raises(sio.FormatError, match="world= adds position columns"):
        sio.write(tmp_path / "a.bvh", cmu, world=True)


def test_formats_and_extensions():
    assert {"csv-wide", "json-clip", "npz"} <= set(slerp.options.FORMATS)
    assert sio.format_of("x.npz") == "npz"
    assert sio.extension_of("csv-wide") == ".csv"
    assert sio.extension_of("json-clip") == ".json"


def test_writes_are_atomic(cmu, tmp_path, monkeypatch):
    (p,) = sio.write(tmp_path / "a.npz", cmu)
    before = p.read_bytes()

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(zipfile.ZipFile, "writestr", boom)
    with pytest.raises(OSError, match="disk full"):
        sio.write(tmp_path / "a.npz", cmu)
    assert p.read_bytes() == before
    assert sorted(x.name for x in tmp_path.iterdir()) == ["a.npz"]


# --- positions ------------------------------------------------------------------------------


def test_positions_equal_forward_kinematics_and_the_independent_fk(cmu):
    (t,) = keyframes.positions(cmu, bvh_unit=CMU_UNIT)
    assert t.unit == "m" and t.source_unit.startswith("0.05644 m")
    (clip,) = sio.metric_clips(cmu, CMU_UNIT)[0]
    _, wp = slerp.forward_kinematics(clip.skeleton, clip.sample(t.times))
    np.testing.assert_array_equal(t.positions, wp)
    names, ref = bvh_world_positions(CMU, CMU_UNIT)
    assert t.names == names
    np.testing.assert_allclose(t.positions, ref, rtol=0, atol=1e-9 * scale_of(ref))


def test_positions_joint_subset_fps_and_parents(fox):
    (t,) = keyframes.positions(fox, clip="Walk", fps=10, joints=["b_Hip_01", "b_Neck_04"])
    assert t.names == ["b_Hip_01", "b_Neck_04"] and t.parents.tolist() == [-1, 0]
    (walk,) = [c for c in fox.clips if c.name == "Walk"]
    np.testing.assert_allclose(np.diff(t.times), 0.1, rtol=0, atol=1e-12)
    assert t.times[-1] <= walk.end
    _, wp = slerp.forward_kinematics(walk.skeleton, walk.sample(t.times))
    k = [walk.skeleton.index(n) for n in t.names]
    np.testing.assert_array_equal(t.positions, wp[:, k])
    with pytest.raises(slerp.InvalidArgumentError, match="no joint named 'b_Tail'"):
        keyframes.positions(fox, joints=["b_Tail"])
    assert len(keyframes.positions(fox, joints=["b_Tail*"])[0].names) == 3


@pytest.mark.parametrize("ext", [".csv", ".json", ".npz"])
def test_positions_files_hold_the_same_numbers(cmu, tmp_path, ext):
    res = keyframes.positions_to(tmp_path / f"p{ext}", cmu, joints=["Head", "LeftHand"])
    (t,) = keyframes.positions(cmu, joints=["Head", "LeftHand"])
    (p,) = res.files
    if ext == ".npz":
        z = np.load(p, allow_pickle=False)
        got, unit, names = z["positions"], str(z["unit"]), z["names"].tolist()
    elif ext == ".json":
        j = json.loads(p.read_text())
        assert j["layout"] == "slerp-positions" and j["source_unit"].startswith("cm")
        got, unit, names = np.array(j["positions"]), j["unit"], j["names"]
    else:
        rows = list(csv.reader(io.StringIO(p.read_text())))
        assert rows[0][1] == "Head.position.x[m]"
        got = np.array(rows[1:], dtype=float)[:, 1:].reshape(len(rows) - 1, 2, 3)
        unit, names = "m", ["Head", "LeftHand"]
    assert unit == "m" and names == ["Head", "LeftHand"]
    np.testing.assert_array_equal(got, t.positions)
    with pytest.raises(sio.FormatError, match="world joint positions"):
        with warnings.catch_warnings():
            sio.read(p)


def test_a_fortran_ordered_channel_samples_as_its_values():
    """A column slice of a table (``table[:, [k, k+1, k+2]]``) is Fortran-ordered: the
    channel must hold its rows, not read the memory transposed (it did: translations came
    out silently wrong, rotations failed as not unit)."""
    table = np.random.default_rng(3).normal(size=(6, 9))
    ts = np.arange(6.0)
    v = table[:, [3, 4, 5]]
    assert not v.flags.c_contiguous
    q = np.asfortranarray(slerp.from_axis_angle([0, 0, 1], ts / 7))
    sk = slerp.Skeleton(["a"], [-1])
    clip = slerp.Clip(sk, rotations={"a": (ts, q)}, translations={"a": (ts, v)})
    pose = clip.sample(ts)
    np.testing.assert_array_equal(pose.translations[:, 0], v)
    np.testing.assert_array_equal(pose.rotations[:, 0], q)


# --- nothing dropped silently ---------------------------------------------------------------

CUBE = DATA / "gltf/blender_io_roundtrip/03_animated_cube.gltf"


def _cube_with_carried_channels(tmp_path: Path) -> Path:
    j = json.loads(CUBE.read_text())
    node = j["animations"][0]["channels"][0]["target"]["node"]
    j["animations"][0]["channels"] += [
        {"sampler": 0, "target": {"node": node, "path": "weights"}},
        {
            "sampler": 0,
            "target": {
                "path": "pointer",
                "extensions": {"KHR_animation_pointer": {"pointer": "/materials/0/alpha"}},
            },
        },
    ]
    (tmp_path / "03_animated_cube.bin").write_bytes(
        (CUBE.parent / "03_animated_cube.bin").read_bytes()
    )
    p = tmp_path / "cube.gltf"
    p.write_text(json.dumps(j))
    return p


@pytest.mark.parametrize("out", ["c.npz", "c.json", "c.csv", "c.bvh"])
def test_carried_gltf_channels_dropped_by_another_format_are_named(tmp_path, out):
    doc = sio.read(_cube_with_carried_channels(tmp_path))
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        sio.write(tmp_path / out, doc)
    (msg,) = [str(x.message) for x in w if "untouched" in str(x.message)]
    assert "2 glTF channel(s)" in msg and "'weights', node" in msg
    assert "pointer /materials/0/alpha" in msg
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sio.write(tmp_path / "same.gltf", doc)  # within glTF they are carried: no warning


def test_whole_documents_to_per_track_tables_name_the_dropped_channels(cmu, fox, tmp_path):
    with pytest.warns(sio.FormatWarning, match=r"BVH position channels of 1 joint\(s\) \('Hips'\)"):
        sio.write(tmp_path / "c.json", cmu)
    with pytest.warns(sio.FormatWarning, match="translation channels of 1 joint"):
        sio.write(tmp_path / "f.csv", fox)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sio.write(tmp_path / "c.npz", cmu)  # the clip tables keep them
        sio.write(tmp_path / "sub.json", cmu, tracks=cmu.tracks[:3])  # chosen: no warning


def test_a_clip_table_writes_a_bvh_with_the_hierarchy(cmu, tmp_path):
    (p,) = sio.write(tmp_path / "c.npz", cmu, bvh_unit="m")
    back = sio.read(p)
    (b,) = sio.write(tmp_path / "c.bvh", back, bvh_unit="m")
    again = sio.read(b)
    assert again.skeleton.names[:3] == cmu.skeleton.names[:3]
    (orig,) = cmu.clips
    (rt,) = again.clips
    ts = np.arange(0, 2752, 97) * cmu.frame_time
    _, p0 = slerp.forward_kinematics(orig.skeleton, orig.sample(ts))
    _, p1 = slerp.forward_kinematics(rt.skeleton, rt.sample(ts))
    k = [rt.skeleton.index(n) for n in orig.skeleton.names]
    np.testing.assert_allclose(p1[:, k], p0, rtol=0, atol=1e-6 * scale_of(p0))


def test_resample_and_simplify_into_clip_tables(cmu, tmp_path):
    res = keyframes.resample_to(tmp_path / "r.npz", cmu, 30)
    (p,) = res.files
    z = np.load(p)
    # every frame of the 30 fps grid (the position channel may keep its own frames until
    # resample acts on whole clips: the table then holds both, the union of key times)
    grid = np.arange(688) / 30.0
    k = np.searchsorted(z["times"], grid - 1e-9)
    np.testing.assert_allclose(z["times"][k], grid, rtol=0, atol=1e-9)
    assert z["positions"].shape == (z["times"].shape[0], 38, 3)
    s = keyframes.simplify_to(tmp_path / "s.json", cmu, "1deg", format="json-clip")
    assert s.max_error <= np.radians(1) and sio.read(s.files[0]).format == "json-clip"
    with pytest.raises(sio.FormatError, match="npz holds a clip sampled at every key time"):
        keyframes.simplify_to(tmp_path / "s.npz", cmu, "1deg")


# --- hostile input --------------------------------------------------------------------------


def _mutate(rng, b: bytes) -> bytes:
    k, i = rng.randrange(5), rng.randrange(len(b))
    if k == 0:
        return b[:i]
    if k == 1:
        ba = bytearray(b)
        for _ in range(rng.randint(1, 8)):
            ba[rng.randrange(len(ba))] = rng.randrange(256)
        return bytes(ba)
    if k == 2:
        tok = rng.choice([b"-1", b"0", b"1e308", b"nan", b"null", b"[]", b"{}", b'"x"', b","])
        return b[:i] + tok + b[i + rng.randrange(4) :]
    if k == 3:
        j = rng.randrange(len(b))
        return b[:i] + b[j : j + rng.randrange(50)] + b[i:]
    return b[:i] + b[i + rng.randrange(1, 30) :]


def test_mutated_clip_tables_read_or_raise_format_error(fox, tmp_path):
    """A seeded fuzz of the three readers: every outcome is a read (that writes back) or a
    FormatError — no other exception, no numpy warning (pytest makes warnings errors)."""
    import random

    seeds = {}
    for ext, fmt in ((".json", "json-clip"), (".csv", "csv-wide"), (".npz", "npz")):
        (p,) = sio.write(tmp_path / f"seed{ext}", fox, format=fmt, clip="Walk")
        seeds[ext] = p.read_bytes()
    rng = random.Random(7)
    outcomes: dict[tuple[str, str], int] = {}
    for _ in range(120):
        for ext, data in seeds.items():
            m = data
            for _ in range(rng.randint(1, 3)):
                m = _mutate(rng, m)
            p = tmp_path / f"case{ext}"
            p.write_bytes(m)
            try:
                doc = sio.read(p)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", sio.FormatWarning)
                    sio.encode(tmp_path / f"out{ext}", doc)
                out = "read"
            except sio.FormatError:
                out = "FormatError"
            outcomes[ext, out] = outcomes.get((ext, out), 0) + 1
    for ext in seeds:
        assert outcomes.get((ext, "FormatError"), 0) > 50, outcomes
