"""slerp.batch.run on a Dask cluster (a LocalCluster on the loopback, 2 worker processes):
the same bytes as the local run, with paths or with bytes sent, and a worker killed mid-run
loses no file (the scheduler runs its tasks again; outputs are complete or absent)."""

from __future__ import annotations

import faulthandler
import json
import os
import shutil
import signal
from pathlib import Path

import pytest

import slerp.batch

distributed = pytest.importorskip("distributed")

# one worker under pytest-xdist (`make test`): the module's LocalCluster (two processes) starts once
pytestmark = pytest.mark.xdist_group("dask")

DATA = Path(__file__).resolve().parent / "data"
BANK = DATA / "bvh/bvh_python_tests/test_mocapbank.bvh"
FREE = DATA / "bvh/bvh_python_tests/test_freebvh.bvh"
CUBE = DATA / "gltf/blender_io_roundtrip/03_animated_cube.gltf"


@pytest.fixture(scope="module")
def client():
    faulthandler.dump_traceback_later(300, exit=True)  # a hung cluster fails, never hangs
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=50,
    )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()
    faulthandler.cancel_dump_traceback_later()


@pytest.fixture
def folder(tmp_path):
    d = tmp_path / "in"
    (d / "a").mkdir(parents=True)
    (d / "b").mkdir()
    for k in range(3):
        shutil.copy(BANK, d / "a" / f"bank{k}.bvh")
    shutil.copy(FREE, d / "b/free.bvh")
    shutil.copy(CUBE, d / "b")
    shutil.copy(CUBE.with_suffix(".bin"), d / "b")
    (d / "b/cut.bvh").write_bytes(FREE.read_bytes()[:20000])
    return d


def contents(folder: Path) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*") if p.is_file()
    }


def summary(results):
    return [(r.input, r.status, r.keys_before, r.keys_after, r.message) for r in results]


@pytest.mark.parametrize("send", ["paths", "bytes"])
def test_the_cluster_writes_the_bytes_of_the_local_run(client, tmp_path, folder, send):
    local = slerp.batch.run("resample", [folder], tmp_path / "local", jobs=1, fps=20)
    remote = slerp.batch.run(
        "resample", [folder], tmp_path / "dask", client=client, send=send, fps=20
    )
    assert summary(remote) == [
        (r.input, r.status, r.keys_before, r.keys_after, r.message) for r in local
    ]
    assert [r.status for r in remote].count("bad input") == 1
    assert "cut.bvh" in next(r.message for r in remote if r.status == "bad input")
    assert contents(tmp_path / "dask") == contents(tmp_path / "local")
    assert "b/03_animated_cube.bin" in contents(tmp_path / "dask")  # the .gltf's buffer too


def test_a_worker_killed_mid_run_loses_no_file(client, tmp_path, folder):
    for k in range(3, 10):  # more files than workers: tasks queued and running when it dies
        shutil.copy(BANK, folder / "a" / f"bank{k}.bvh")
    local = slerp.batch.run("convert", [folder], tmp_path / "local", jobs=1, format="json")
    pids = client.run(os.getpid)
    killed = []

    def kill_one(res):
        if not killed:
            pid = next(iter(pids.values()))
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    remote = slerp.batch.run(
        "convert", [folder], tmp_path / "dask", client=client, format="json", progress=kill_one
    )
    assert killed
    assert summary(remote) == summary(local)
    got, want = contents(tmp_path / "dask"), contents(tmp_path / "local")
    # every output complete (byte for byte the local one); at most stray temporary files of
    # the write the killed worker did not finish, never a partial output under its name
    assert {k: v for k, v in got.items() if not k.endswith(".tmp")} == want
    client.wait_for_workers(2, timeout=60)  # the nanny restarted it, for the next test


def test_the_command_line_on_a_scheduler(client, tmp_path, folder):
    from click.testing import CliRunner

    from slerp.cli import main

    address = client.scheduler.address
    args = ["simplify", str(folder), "--tolerance", "0.5deg", "--out-format", "json", "--json"]
    here = CliRunner().invoke(main, [*args, "-o", str(tmp_path / "here"), "-j", "1"])
    there = CliRunner().invoke(
        main, [*args, "-o", str(tmp_path / "there"), "--scheduler", address, "--send", "bytes"]
    )
    assert here.exit_code == there.exit_code == 1, there.stderr  # cut.bvh is bad input
    assert contents(tmp_path / "there") == contents(tmp_path / "here")
    a, b = json.loads(here.stdout), json.loads(there.stdout)
    assert a["totals"]["ok"] == b["totals"]["ok"] == 5
    assert a["totals"]["max_error_rad"] == b["totals"]["max_error_rad"]
