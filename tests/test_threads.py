"""Arrays shared between threads (issue 10 item 1).

One thread writes an array with ``out=`` while others read it: numpy's semantics, never an
error in itself and never a ``pyo3_runtime.PanicException`` (rust-numpy's borrow registry
raised ``AlreadyBorrowed`` from the fast path, the general path and the ``out=`` writer).
The writer always writes the same unit quaternions, so every read sees valid input and every
call must succeed. Bounded loops, no timing.
"""

from __future__ import annotations

import threading

import numpy as np

import slerp
from conftest import random_unit

# above the size where kernels release the GIL (4,096 items on the fast path) and run
# threaded (32 Ki items), so that the threads really overlap inside the kernels
N = 40_000
ROUNDS = 30


def _hammer(jobs):
    errors: list[BaseException] = []
    start = threading.Barrier(len(jobs))

    def run(job):
        try:
            start.wait()
            for _ in range(ROUNDS):
                job()
        except BaseException as e:  # noqa: BLE001 - a PanicException is a BaseException
            errors.append(e)

    threads = [threading.Thread(target=run, args=(j,)) for j in jobs]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return errors


def test_out_writer_and_readers_share_an_array():
    rng = np.random.default_rng(0)
    a, b = random_unit(rng, N), random_unit(rng, N)
    x = slerp.slerp(a, b, 0.3)  # X holds valid quaternions, and is rewritten with the same
    t = rng.uniform(0, 1, N)
    ts = t.reshape(N)
    jobs = [
        lambda: slerp.slerp(a, b, 0.3, out=x),  # the out= writer
        lambda: slerp.slerp(x, b, 0.3),  # the fast path reads X
        lambda: slerp.slerp(x, b, ts),  # the fast path with an array t
        lambda: slerp.slerp(x, b[:1], 0.3),  # the general path (broadcast)
        lambda: slerp.nlerp(x, b, 0.7, path="oriented"),
        lambda: slerp.lerp(x, b, 0.5),
        lambda: slerp.multiply(x, b),
        lambda: slerp.as_matrix(x),
        lambda: slerp.rotate(x, a[:, :3]),
        lambda: slerp.angle_between(x, b),
    ]
    errors = _hammer(jobs)
    assert not errors, errors[:3]
    np.testing.assert_array_equal(x, slerp.slerp(a, b, 0.3))


def test_two_out_writers_of_one_array():
    rng = np.random.default_rng(1)
    a, b = random_unit(rng, N), random_unit(rng, N)
    x = np.empty_like(a)
    ref = slerp.slerp(a, b, 0.5)
    errors = _hammer([lambda: slerp.slerp(a, b, 0.5, out=x)] * 3)
    assert not errors, errors[:3]
    np.testing.assert_array_equal(x, ref)


def test_tracks_and_series_read_shared_arrays():
    rng = np.random.default_rng(2)
    keys = random_unit(rng, 200)
    times = np.linspace(0.0, 1.0, 200)
    tr = slerp.Track(times, keys, "squad")
    q = np.ascontiguousarray(tr(np.linspace(0, 1, N)))
    t = np.linspace(0.0, 1.0, N)
    jobs = [
        lambda: tr(t),
        lambda: tr.angular_velocity(t[:2000]),
        lambda: slerp.local_speed(q),
        lambda: slerp.Track(times, keys, "slerp"),
        lambda: slerp.slerp(keys[:1], keys[1:2], t[:, None][:, 0], out=None),
        lambda: slerp.mean(q[:5000]),
    ]
    errors = _hammer(jobs)
    assert not errors, errors[:3]
