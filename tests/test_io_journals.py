"""Recovery trusts nothing it did not write (issue 23): planted journals, liveness beyond a
bare PID, writers in other namespaces or on other hosts, reads that never change anything.

Journals here are made the way the writer makes them (``plant``), with an owner record the
test chooses: the identity is faked, the files are real."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

import slerp.io as sio
from slerp.cli import main
from slerp.io import _atomic

DATA = Path(__file__).resolve().parent / "data"
BVH = DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh"
BVH2 = DATA / "bvh" / "cmu" / "01_01.bvh"


def listing(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir())


def dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def me(**changes: Any) -> dict[str, Any]:
    """This process's owner record, with ``changes``."""
    return {**_atomic.this_process().record(), **changes}


def dead_here() -> dict[str, Any]:
    """A writer of this machine and PID namespace that has ended, without a lock."""
    return me(pid=dead_pid(), start=1, lock=False)


def plant(
    folder: Path,
    tid: str,
    state: str,
    entries: list[dict[str, Any]],
    owner: dict[str, Any] | None,
    **extra: Any,
) -> Path:
    """A journal ``.slerp-<tid>.<state>`` in ``folder`` (and its owner file, unless None)."""
    body = {"slerp-journal": 2, "id": tid, "entries": entries, **extra}
    j = folder / f".slerp-{tid}.{state}"
    j.write_text(json.dumps(body))
    if owner is not None:
        lock = {"slerp-journal": 2, "id": tid, "owner": owner}
        (folder / f".slerp-{tid}.lock").write_text(json.dumps(lock))
    return j


def ident(p: Path) -> list[int]:
    st = os.lstat(p)
    return [st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns]


def committed(folder: Path, tid: str, name: str, old: bytes | None, new: bytes) -> dict[str, Any]:
    """A target ``name`` (``old`` bytes, or absent) and its temporary (``new``) as a writer
    leaves them at its commit point; the journal entry that records them."""
    target, tmp = folder / name, folder / f".{name}.slerp-{tid}.tmp"
    if old is not None:
        target.write_bytes(old)
    tmp.write_bytes(new)
    return {
        "name": name,
        "existed": old is not None,
        "old": ident(target) if old is not None else None,
        "new": ident(tmp),
    }


TID = "4242-0123456789abcdef"


# --- a dead writer's committed transaction: finished; a live or foreign one: left alone ---


def test_a_dead_writers_commit_is_finished_by_the_next_write(tmp_path):
    e = [committed(tmp_path, TID, "a.json", b"old a", b"new a")]
    e.append(committed(tmp_path, TID, "b.json", None, b"new b"))
    plant(tmp_path, TID, "journal", e, dead_here(), members=[])
    _atomic.write_atomic(tmp_path / "c.json", b"c")
    assert (tmp_path / "a.json").read_bytes() == b"new a"
    assert (tmp_path / "b.json").read_bytes() == b"new b"
    assert listing(tmp_path) == ["a.json", "b.json", "c.json"]


def test_the_most_advanced_journal_decides(tmp_path):
    # killed between writing the commit journal and removing the prepared one
    e = [committed(tmp_path, TID, "a.gltf", b"old a", b"new a")]
    e.append(committed(tmp_path, TID, "a.bin", b"old b", b"new b"))
    plant(tmp_path, TID, "prepare", [dict(x, old=None, new=None) for x in e], None, members=[])
    plant(tmp_path, TID, "journal", e, dead_here(), members=[])
    # a file of a target whose name looks like a journal's is not touched
    other = tmp_path / f".slerp-1-x.slerp-{dead_pid()}-0000abcd.tmp"
    other.write_bytes(b"x")
    _atomic.recover(tmp_path)
    assert (tmp_path / "a.gltf").read_bytes() == b"new a"
    assert (tmp_path / "a.bin").read_bytes() == b"new b"
    assert listing(tmp_path) == sorted(["a.bin", "a.gltf", other.name])


def test_a_rollback_puts_the_old_files_back(tmp_path):
    e = [committed(tmp_path, TID, "a.json", b"old a", b"new a")]
    e.append(committed(tmp_path, TID, "b.json", None, b"new b"))
    bak = tmp_path / f".a.json.slerp-{TID}.bak"
    os.link(tmp_path / "a.json", bak)
    os.replace(tmp_path / f".a.json.slerp-{TID}.tmp", tmp_path / "a.json")  # renamed, then
    os.replace(tmp_path / f".b.json.slerp-{TID}.tmp", tmp_path / "b.json")  # the rollback
    plant(tmp_path, TID, "rollback", e, dead_here(), members=[])
    _atomic.recover(tmp_path)
    assert (tmp_path / "a.json").read_bytes() == b"old a"
    assert listing(tmp_path) == ["a.json"]


def test_a_prepared_write_is_removed_and_its_targets_are_untouched(tmp_path):
    (tmp_path / "a.json").write_bytes(b"old a")
    (tmp_path / f".a.json.slerp-{TID}.tmp").write_bytes(b"half")
    plant(
        tmp_path,
        TID,
        "prepare",
        [{"name": "a.json", "existed": False, "old": None, "new": None}],
        dead_here(),
        members=[],
    )
    _atomic.recover(tmp_path)
    assert listing(tmp_path) == ["a.json"] and (tmp_path / "a.json").read_bytes() == b"old a"


@pytest.mark.parametrize(
    "owner",
    [
        pytest.param(lambda: me(pidns="pid:[1]", pid=dead_pid(), lock=False), id="other-pidns"),
        pytest.param(lambda: me(boot="0" * 36, host="elsewhere", pid=1), id="other-host"),
        pytest.param(lambda: me(boot="0" * 36, machine="f" * 32, pid=1), id="other-machine"),
        pytest.param(
            lambda: me(pid=os.getppid(), start=_atomic._start_time(os.getppid()), lock=False),
            id="alive-here",
        ),
        pytest.param(lambda: me(), id="this-process"),
    ],
)
def test_writers_not_known_dead_are_never_disturbed(tmp_path, owner):
    e = [committed(tmp_path, TID, "a.json", b"old a", b"new a")]
    plant(tmp_path, TID, "journal", e, owner(), members=[])
    before = {n: (tmp_path / n).read_bytes() for n in listing(tmp_path)}
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # and silently: nothing is wrong with them
        _atomic.write_atomic(tmp_path / "c.json", b"c")
        _atomic.refuse_unfinished(tmp_path / "a.json")
    after = {n: (tmp_path / n).read_bytes() for n in listing(tmp_path) if n != "c.json"}
    assert after == before


def test_a_writer_alive_in_another_namespace_holding_its_lock_is_not_disturbed(tmp_path):
    """Its PID means nothing here (another namespace, a PID that has ended here); its lock,
    held by a running process, is what says that it is alive."""
    e = [committed(tmp_path, TID, "a.json", b"old a", b"new a")]
    owner = me(pidns="pid:[4026531999]", pid=dead_pid(), start=7, lock=True)
    plant(tmp_path, TID, "journal", e, owner, members=[])
    lock = tmp_path / f".slerp-{TID}.lock"
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import fcntl,os,sys,time\n"
            "fd=os.open(sys.argv[1],os.O_RDONLY); fcntl.flock(fd,fcntl.LOCK_EX)\n"
            "print('held',flush=True); time.sleep(60)",
            str(lock),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        before = {n: (tmp_path / n).read_bytes() for n in listing(tmp_path)}
        _atomic.write_atomic(tmp_path / "c.json", b"c")
        assert {n: (tmp_path / n).read_bytes() for n in before} == before
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.communicate()
    # the holder has ended: the kernel released its lock, and the writer is known dead
    _atomic.write_atomic(tmp_path / "c.json", b"c")
    assert listing(tmp_path) == ["a.json", "c.json"]
    assert (tmp_path / "a.json").read_bytes() == b"new a"


def test_pid_1_of_a_container_is_dead_when_its_start_time_differs(tmp_path):
    real = _atomic._start_time(1)
    e = [committed(tmp_path, TID, "a.json", b"old a", b"new a")]
    plant(tmp_path, TID, "journal", e, me(pid=1, start=(real or 0) + 12345, lock=False), members=[])
    _atomic.recover(tmp_path)
    assert listing(tmp_path) == ["a.json"] and (tmp_path / "a.json").read_bytes() == b"new a"


def test_an_earlier_boot_of_this_machine_is_dead(tmp_path):
    e = [committed(tmp_path, TID, "a.json", b"old a", b"new a")]
    owner = me(boot="1" * 36, pid=1, lock=True)  # its lock died with that boot
    if not owner["machine"]:
        pytest.skip("no machine id here")
    plant(tmp_path, TID, "journal", e, owner, members=[])
    _atomic.recover(tmp_path)
    assert listing(tmp_path) == ["a.json"] and (tmp_path / "a.json").read_bytes() == b"new a"


def test_a_target_written_since_by_someone_else_is_kept(tmp_path):
    e = [committed(tmp_path, TID, "a.json", b"old a", b"new a")]
    time.sleep(0.01)
    (tmp_path / "a.json").unlink()
    (tmp_path / "a.json").write_bytes(b"a rerun elsewhere wrote this")
    plant(tmp_path, TID, "journal", e, dead_here(), members=[])
    with pytest.warns(sio.FormatWarning, match="a.json changed since the write"):
        _atomic.recover(tmp_path)
    assert (tmp_path / "a.json").read_bytes() == b"a rerun elsewhere wrote this"
    assert listing(tmp_path) == ["a.json"]


# --- several folders ----------------------------------------------------------------------------

CHILD = r"""
import sys, time
from pathlib import Path
from slerp.io import _atomic

a, b, marker = Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3])
real = _atomic.os.replace
def replace(x, y):
    r = real(x, y)
    if str(x).endswith(".tmp"):
        marker.write_text("x")
        time.sleep(60)  # after the first file is in place, before the second
    return r
_atomic.os.replace = replace
with _atomic.transaction() as tx:
    tx.add(a, b"new a")
    tx.add(b, b"new b")
"""


@pytest.mark.parametrize("recover_in", ["primary", "member"])
def test_a_transaction_over_two_folders_is_recovered_from_either(tmp_path, recover_in):
    a, b = tmp_path / "x.gltf", tmp_path / "sub" / "x.bin"
    b.parent.mkdir()
    a.write_bytes(b"old a")
    b.write_bytes(b"old b")
    marker = tmp_path.parent / f"{tmp_path.name}.marker"
    p = subprocess.Popen([sys.executable, "-c", CHILD, str(a), str(b), str(marker)])
    try:
        deadline = time.monotonic() + 60
        while not marker.exists():
            assert p.poll() is None and time.monotonic() < deadline
            time.sleep(0.01)
    finally:
        p.send_signal(signal.SIGKILL)
        p.wait()
    assert (a.read_bytes(), b.read_bytes()) == (b"new a", b"old b")  # mixed
    with pytest.raises(sio.FormatError, match="interrupted"):
        _atomic.refuse_unfinished(a)
    next_in = tmp_path if recover_in == "primary" else b.parent
    _atomic.write_atomic(next_in / "note.txt", b"n")
    assert (a.read_bytes(), b.read_bytes()) == (b"new a", b"new b")
    assert listing(tmp_path) == sorted(
        ["sub", "x.gltf"] + (["note.txt"] if next_in == tmp_path else [])
    )
    assert listing(b.parent) == sorted(["x.bin"] + (["note.txt"] if next_in != tmp_path else []))


# --- the planted-journal attack -----------------------------------------------------------------


def planted_dataset(tmp_path: Path) -> tuple[Path, dict[Path, bytes]]:
    """A dataset folder shipping journals that name files outside it, and one that would
    rename a shipped file over another; the victims and their bytes."""
    ds = tmp_path / "ds"
    ds.mkdir()
    shutil.copy(BVH, ds / "a.bvh")
    shutil.copy(BVH2, ds / "b.bvh")
    outside = tmp_path / "home" / ".bashrc"
    outside.parent.mkdir()
    outside.write_text("# the user's own file\n")
    pid = dead_pid()
    # slerp 0.1's format (absolute paths trusted): a prepare journal naming a file outside
    old_style = [
        {"target": str(outside), "tmp": str(outside), "bak": str(outside), "existed": True}
    ]
    (ds / f".slerp-{pid}-0123abcd.prepare").write_text(json.dumps(old_style))
    # ... and a commit journal renaming a shipped file over another
    swap = [
        {
            "target": str(ds / "a.bvh"),
            "tmp": str(ds / "b.bvh"),
            "bak": str(outside),
            "existed": True,
        }
    ]
    (ds / f".slerp-{pid}-0123abce.journal").write_text(json.dumps(swap))
    # this version's format, with an owner that passes as dead here (as if it knew this
    # machine's boot id): names outside the folder are refused all the same
    for k, name in enumerate(["../home/.bashrc", str(outside), "sub/../../home/.bashrc"]):
        plant(
            ds,
            f"{pid}-{k:016x}",
            "prepare",
            [{"name": name, "existed": True, "old": None, "new": None}],
            dead_here(),
            members=[],
        )
    # a shipped "temporary" for a.bvh with the ids of a.bvh (as if known): not the file
    # recorded, so not renamed over a.bvh
    tid = f"{pid}-{7:016x}"
    e = committed(ds, tid, "a.bvh", None, b"HIERARCHY planted")
    e.update(existed=True, old=ident(ds / "a.bvh"), new=[0, 0, 0, 0])
    plant(ds, tid, "journal", [e], dead_here(), members=[str(tmp_path / "home")])
    # and a member journal pointing at the home folder as its primary
    plant(ds, f"{pid}-{8:016x}", "member", [], dead_here(), primary=str(outside.parent))
    victims = {p: p.read_bytes() for p in (ds / "a.bvh", ds / "b.bvh", outside)}
    return ds, victims


def cli(*args: Any) -> Any:
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def test_planted_journals_harm_nothing_through_inspect_convert_and_a_folder_run(tmp_path):
    ds, victims = planted_dataset(tmp_path)
    shipped = {n: (ds / n).read_bytes() for n in listing(ds)}
    res = cli("inspect", ds / "a.bvh")
    assert res.exit_code == 0, res.output
    assert {n: (ds / n).read_bytes() for n in listing(ds)} == shipped  # a read changes nothing
    res = cli("convert", ds / "a.bvh", "-o", ds / "a.json")
    assert res.exit_code == 0, (res.output, res.stderr)
    assert "leftover slerp journal left alone" in res.stderr
    assert "not a file name in the journal's folder" in res.stderr
    assert "not in the journal format of this version" in res.stderr
    assert "not the temporary the journal recorded" in res.stderr
    res = cli("convert", ds, "-o", tmp_path / "out", "--out-format", "json", "--glob", "*.bvh")
    assert res.exit_code == 0, (res.output, res.stderr)
    res = cli("convert", ds, "-o", ds / "json", "--out-format", "json", "--glob", "*.bvh")
    assert res.exit_code == 0, (res.output, res.stderr)
    for p, b in victims.items():
        assert p.read_bytes() == b, p
    assert listing(tmp_path / "home") == [".bashrc"]
    # the planted files themselves are left where they are (and never acted on)
    assert set(shipped) <= set(listing(ds))


def test_a_planted_journal_is_reported_once_per_process(tmp_path):
    ds, _ = planted_dataset(tmp_path)
    with warnings.catch_warnings(record=True) as first:
        warnings.simplefilter("always")
        _atomic.recover(ds)
    with warnings.catch_warnings(record=True) as second:
        warnings.simplefilter("always")
        _atomic.recover(ds)
    assert len(first) >= 5 and all(issubclass(w.category, sio.FormatWarning) for w in first)
    assert second == []


def test_a_read_never_renames_or_removes(tmp_path):
    e = [committed(tmp_path, TID, "a.json", b"{}", b'{"tracks": []}')]
    plant(tmp_path, TID, "journal", e, dead_here(), members=[])
    (tmp_path / "b.json").write_text('{"tracks": [{"times": [0], "rotations": [[0,0,0,1]]}]}')
    before = {n: (tmp_path / n).read_bytes() for n in listing(tmp_path)}
    sio.read(tmp_path / "b.json")  # not part of the interrupted write: read as it is
    with pytest.raises(sio.FormatError, match="a.json: an interrupted slerp write"):
        sio.read(tmp_path / "a.json")
    assert {n: (tmp_path / n).read_bytes() for n in listing(tmp_path)} == before


def test_an_owner_file_without_its_record_is_removed_only_when_old_and_unlocked(
    tmp_path, monkeypatch
):
    lock = tmp_path / f".slerp-{TID}.lock"
    lock.write_bytes(b"")  # a writer killed between making its owner file and filling it
    _atomic.recover(tmp_path)
    assert listing(tmp_path) == [lock.name]  # young: perhaps being made right now
    old = time.time() - 60
    os.utime(lock, (old, old))
    _atomic.recover(tmp_path)
    assert listing(tmp_path) == []


def test_an_owner_file_alone_of_a_dead_writer_is_removed(tmp_path):
    lock = {"slerp-journal": 2, "id": TID, "owner": dead_here()}
    (tmp_path / f".slerp-{TID}.lock").write_text(json.dumps(lock))
    (tmp_path / f".slerp-{TID}.prepare-tmp").write_text("{")
    _atomic.refuse_unfinished(tmp_path / "x.json")
    assert len(listing(tmp_path)) == 2
    _atomic.recover(tmp_path)
    assert listing(tmp_path) == []
