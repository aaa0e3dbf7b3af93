"""BVH in and out: the three sample files, the channel-order convention checked against hand-built
matrix products, byte-identical round trips, changed joints written in their own order with
the other joints' text untouched, CRLF, a wrong frame count, and bad files."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import slerp
import slerp.io as sio

DATA = Path(__file__).resolve().parent / "data" / "bvh"
CMU = DATA / "cmu/01_01.bvh"
FREE = DATA / "bvh_python_tests/test_freebvh.bvh"
BANK = DATA / "bvh_python_tests/test_mocapbank.bvh"


def naive_bvh(path: Path):
    """An independent, minimal parse: joints (name, channels) in order and the value rows."""
    text = path.read_text()
    head, motion = re.split(r"^\s*MOTION\s*$", text, maxsplit=1, flags=re.M)
    joints = []
    for m in re.finditer(
        r"(ROOT|JOINT)\s+(\S+)\s*\{\s*OFFSET[^\n]*\n\s*CHANNELS\s+(\d+)([^\n]*)", head
    ):
        joints.append((m.group(2), m.group(4).split()))
    lines = [ln for ln in motion.strip().splitlines()]
    frames = int(lines[0].split(":")[1])
    ft = float(lines[1].split(":")[1])
    rows = np.array([[float(x) for x in ln.split()] for ln in lines[2:] if ln.strip()])
    return joints, frames, ft, rows


def R(axis: str, deg: float) -> np.ndarray:
    a = np.radians(deg)
    c, s = np.cos(a), np.sin(a)
    return {
        "X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


@pytest.mark.parametrize(
    "path, joints, frames, ft, order",
    [
        (CMU, 31, 2752, 0.0083333, "ZYX"),
        (FREE, 55, 69, 0.0333333, "ZYX"),
        (BANK, 19, 455, 0.033333, "ZXY"),
    ],
)
def test_sample_files(path, joints, frames, ft, order):
    doc = sio.read(path)
    assert doc.format == "bvh" and doc.frame_time == ft
    assert len(doc.tracks) == joints
    assert {len(t) for t in doc.tracks} == {frames}
    assert {t.method for t in doc.tracks} == {"slerp"}
    assert {t.seq for t in doc.tracks} == {order}
    np.testing.assert_array_equal(doc.tracks[0].times, np.arange(frames) * ft)
    assert [p.channels for p in doc.positions] == [("Xposition", "Yposition", "Zposition")]
    # every joint's rotation = the BVH matrix product of its channels, in file order
    names, nframes, nft, rows = naive_bvh(path)
    assert nframes == frames and nft == ft and len(names) == joints
    col = 0
    rng = np.random.default_rng(0)
    for (name, chans), tr in zip(names, doc.tracks):
        assert tr.name == name == tr.target
        rot = [(k, c[0]) for k, c in enumerate(chans) if c.endswith("rotation")]
        for f in rng.choice(frames, 5, replace=False):
            m = np.eye(3)
            for k, axis in rot:
                m = m @ R(axis, rows[f, col + k])
            np.testing.assert_allclose(slerp.as_matrix(tr.rotations[f]), m, atol=1e-12)
        col += len(chans)
    assert col == rows.shape[1]


def test_channel_order_is_intrinsic_in_file_order():
    # one joint by hand: "Zrotation Xrotation Yrotation" 30 40 50 is Rz(30) Rx(40) Ry(50)
    bvh = (
        "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
        " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n30 40 50\n"
    )
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "a.bvh"
        p.write_text(bvh)
        (tr,) = sio.read(p).tracks
    assert tr.seq == "ZXY"
    m = R("Z", 30) @ R("X", 40) @ R("Y", 50)
    np.testing.assert_allclose(slerp.as_matrix(tr.rotations[0]), m, atol=1e-15)
    # ... which is slerp's (and scipy's) intrinsic "ZXY"
    np.testing.assert_allclose(
        tr.rotations[0], slerp.from_euler("ZXY", [30, 40, 50], degrees=True), atol=1e-15
    )
    # and child-to-parent: the end site (0, 1, 0) lands at m @ (0, 1, 0)
    v = slerp.as_matrix(tr.rotations[0]) @ [0, 1, 0]
    np.testing.assert_allclose(v, m[:, 1], atol=1e-15)


@pytest.mark.parametrize("path", [CMU, FREE, BANK])
def test_unchanged_round_trip_is_byte_identical(tmp_path, path):
    out = tmp_path / path.name
    sio.write(out, sio.read(path))
    assert out.read_bytes() == path.read_bytes()


def test_crlf_file_keeps_crlf(tmp_path):
    doc = sio.read(BANK)
    tr = doc.tracks[3]
    q = slerp.multiply(slerp.from_axis_angle([0, 1, 0], 0.2), tr.rotations)
    doc.replace(tr, tr.with_keys(tr.times, q))
    out = tmp_path / "o.bvh"
    sio.write(out, doc)
    data = out.read_bytes()
    assert data.count(b"\r\n") == BANK.read_bytes().count(b"\r\n")
    assert b"\n" not in data.replace(b"\r\n", b"")


def tokens(path):
    return [ln.split() for ln in Path(path).read_text().splitlines()]


def test_changing_one_joint_keeps_the_other_tokens(tmp_path):
    doc = sio.read(CMU)
    names, _, _, rows = naive_bvh(CMU)
    tr = doc.track("LeftLeg")
    q = slerp.multiply(tr.rotations, slerp.from_axis_angle([1, 0, 0], np.radians(10)))
    doc.replace(tr, tr.with_keys(tr.times, q))
    out = tmp_path / "o.bvh"
    sio.write(out, doc)
    a, b = CMU.read_text().splitlines(), out.read_text().splitlines()
    assert len(a) == len(b)
    col = sum(len(c) for n, c in names[: [n for n, _ in names].index("LeftLeg")])
    first_row = a.index("Frame Time: .0083333") + 1
    assert a[:first_row] == b[:first_row]
    for la, lb in zip(a[first_row:], b[first_row:]):
        ta, tb = la.split(), lb.split()
        assert ta[:col] == tb[:col] and ta[col + 3 :] == tb[col + 3 :]
    back = sio.read(out)
    got = back.track("LeftLeg").rotations
    assert np.max(slerp.angle_between(got, q)) < 1e-5  # 4 decimals of a degree
    for t0, t1 in zip(sio.read(CMU).tracks, back.tracks):
        if t0.name != "LeftLeg":
            np.testing.assert_array_equal(t0.rotations, t1.rotations)
    np.testing.assert_array_equal(back.positions[0].values, doc.positions[0].values)


def test_changed_angles_follow_the_file_branch_and_style(tmp_path):
    # rewrite every joint with its own keys: the tokens come back as written
    doc = sio.read(CMU)
    for t in list(doc.tracks):
        doc.replace(t, t.with_keys(t.times, t.rotations.copy() * -1))  # same rotations
    out = tmp_path / "o.bvh"
    sio.write(out, doc)
    a, b = naive_bvh(CMU)[3], naive_bvh(out)[3]
    # the same numbers at the file's 4 decimals, on the file's own Euler branch, every frame
    # (CMU's middle angle leaves [-90, 90] at places; "-0.0000" reads back as 0.0000)
    np.testing.assert_array_equal(a, b)
    assert all(len(x) == len(y) for x, y in zip(tokens(CMU), tokens(out)))


def test_euler_order_change(tmp_path):
    out = tmp_path / "xyz.bvh"
    sio.write(out, sio.read(BANK), euler="XYZ")
    back = sio.read(out)
    assert {t.seq for t in back.tracks} == {"XYZ"}
    text = out.read_text()
    assert "CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation" in text
    for t0, t1 in zip(sio.read(BANK).tracks, back.tracks):
        assert np.max(slerp.angle_between(t0.rotations, t1.rotations)) < 1e-4
    with pytest.raises(sio.FormatError, match="intrinsic"):
        sio.write(tmp_path / "bad.bvh", sio.read(BANK), euler="xyz")


def small_bvh(rows, frames=None, orders=("ZXY", "XYZ"), ft="0.5", eol="\n"):
    o1, o2 = orders
    lines = [
        "HIERARCHY",
        "ROOT hip",
        "{",
        "  OFFSET 0 0 0",
        "  CHANNELS 6 Xposition Yposition Zposition " + " ".join(f"{c}rotation" for c in o1),
        "  JOINT knee",
        "  {",
        "    OFFSET 0 -1 0",
        "    CHANNELS 3 " + " ".join(f"{c}rotation" for c in o2),
        "    End Site",
        "    {",
        "      OFFSET 0 -1 0",
        "    }",
        "  }",
        "}",
        "MOTION",
        f"Frames: {len(rows) if frames is None else frames}",
        f"Frame Time: {ft}",
    ] + [" ".join(str(x) for x in r) for r in rows]
    return (eol.join(lines) + eol).encode()


ROWS = [[0, 1, 2, 10, 20, 30, 40, 50, 60], [0.5, 1, 2, 15, 25, 35, 45, 55, 65]]


def test_orders_can_differ_between_joints(tmp_path):
    p = tmp_path / "m.bvh"
    p.write_bytes(small_bvh(ROWS))
    doc = sio.read(p)
    hip, knee = doc.tracks
    assert (hip.seq, knee.seq) == ("ZXY", "XYZ")
    np.testing.assert_allclose(
        slerp.as_matrix(hip.rotations[1]), R("Z", 15) @ R("X", 25) @ R("Y", 35), atol=1e-15
    )
    np.testing.assert_allclose(
        slerp.as_matrix(knee.rotations[1]), R("X", 45) @ R("Y", 55) @ R("Z", 65), atol=1e-15
    )
    # written back with a change: each joint keeps its own order
    doc.replace(knee, knee.with_keys(knee.times, knee.rotations[::-1]))
    sio.write(tmp_path / "o.bvh", doc)
    text = (tmp_path / "o.bvh").read_text()
    assert "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation" in text
    assert "CHANNELS 3 Xrotation Yrotation Zrotation" in text
    assert text.splitlines()[-2].split() == ["0", "1", "2", "10", "20", "30", "45", "55", "65"]


def test_frame_count_disagreeing_with_the_rows_warns_and_uses_the_rows(tmp_path):
    p = tmp_path / "f.bvh"
    p.write_bytes(small_bvh(ROWS, frames=5, eol="\r\n"))
    with pytest.warns(sio.FormatWarning, match="'Frames: 5' but 2 frame rows"):
        doc = sio.read(p)
    assert len(doc.tracks[0]) == 2 and doc.warnings
    with pytest.warns(sio.FormatWarning):
        sio.write(tmp_path / "same.bvh", sio.read(p))
    assert (tmp_path / "same.bvh").read_bytes() == p.read_bytes()


def bad(tmp_path, data: bytes, *words):
    p = tmp_path / "bad.bvh"
    p.write_bytes(data)
    with pytest.raises(sio.FormatError) as ei:
        sio.read(p)
    msg = str(ei.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, msg
    return msg


def test_bad_files_name_the_line(tmp_path):
    good = small_bvh(ROWS)
    n_head = 18  # lines before the first row
    bad(tmp_path, small_bvh([ROWS[0], ROWS[1][:-1]]), f"bad.bvh:{n_head + 2}:", "8 values", "9")
    bad(tmp_path, good[:-12], f":{n_head + 2}:", "truncated")
    bad(tmp_path, small_bvh([ROWS[0], [*ROWS[1][:4], "nan", *ROWS[1][5:]]]), "not finite", "hip")
    bad(tmp_path, small_bvh([ROWS[0], [*ROWS[1][:4], "x1", *ROWS[1][5:]]]), "'x1'", "not a number")
    bad(tmp_path, small_bvh(ROWS, ft="0"), "Frame Time", "positive")
    bad(tmp_path, good.split(b"MOTION")[0], "no MOTION")
    bad(
        tmp_path, good.replace(b"Zrotation Xrotation Yrotation", b"Zrotation Xrotation"), "CHANNELS"
    )
    bad(
        tmp_path,
        good.replace(
            b"CHANNELS 3 Xrotation Yrotation Zrotation", b"CHANNELS 2 Xrotation Yrotation"
        ),
        "rotation channels",
    )
    bad(tmp_path, b"HIERARCH\n", "starts with HIERARCHY")


def test_writing_a_new_grid_needs_every_joint(tmp_path):
    p = tmp_path / "m.bvh"
    p.write_bytes(small_bvh(ROWS))
    doc = sio.read(p)
    hip = doc.tracks[0]
    doc.replace(hip, hip.with_keys([0, 0.25, 0.5], slerp.normalize(np.ones((3, 4)))))
    with pytest.raises(sio.FormatError, match="share one frame grid"):
        sio.write(tmp_path / "o.bvh", doc)
    assert not (tmp_path / "o.bvh").exists()


def test_tracks_from_another_format_make_a_new_bvh(tmp_path):
    q = slerp.from_euler("ZYX", [[0, 0, 0], [30, 10, 5], [60, 20, 10]], degrees=True)
    tracks = [sio.RotationTrack("a b", [0, 0.1, 0.2], q), sio.RotationTrack("c", [0, 0.1, 0.2], q)]
    sio.write(tmp_path / "n.bvh", tracks)
    back = sio.read(tmp_path / "n.bvh")
    assert [t.name for t in back.tracks] == ["a_b", "c"]
    assert back.frame_time == pytest.approx(0.1)
    assert np.max(slerp.angle_between(back.tracks[0].rotations, q)) < 1e-7
    sio.write(tmp_path / "one.bvh", tracks[:1], euler="XZY")
    (one,) = sio.read(tmp_path / "one.bvh").tracks
    assert one.seq == "XZY" and np.max(slerp.angle_between(one.rotations, q)) < 1e-7
    uneven = [sio.RotationTrack("a", [0, 0.1, 0.3], q)]
    with pytest.raises(sio.FormatError, match="evenly spaced"):
        sio.write(tmp_path / "u.bvh", uneven)
