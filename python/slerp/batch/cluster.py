"""The runner on a Dask cluster (``slerp.batch.run(..., client=...)``, ``--scheduler``).

Each file is one task (``pure=False``: run again, never taken from a cache). With
``send="paths"`` a task gets the paths and reads its input itself, on a file system the
workers share; with ``send="bytes"`` it gets the input's bytes
(:func:`slerp.batch.tasks.pack`). Either way it returns the files its operation would write,
as bytes, and they are checked and written here, in the order of the inputs
(:func:`slerp.batch.tasks.commit`), so that no two inputs' outputs collide and no input is
written over. A worker that dies mid-task loses nothing: the scheduler runs the task again
on another worker (up to its ``allowed-failures``, 3 by default), and since a worker writes
nothing, an output is complete or absent, never partial. A task lost more often than that is
reported as an internal error, and the other files go on.

dask is imported here only, through :func:`slerp.extras.require`, so that ``import slerp``
and ``import slerp.batch`` do not load it.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable
from typing import Any

from slerp.batch.model import Result, Task
from slerp.batch.tasks import Done, execute, execute_packed, pack
from slerp.extras import require

__all__ = ["connect", "run_on"]


def connect(address: str) -> Any:
    """A :class:`dask.distributed.Client` of the scheduler at ``address``
    (``tcp://HOST:PORT``).

    Raises
    ------
    MissingExtraError
        dask or distributed is not installed.
    OSError
        No scheduler answers there (distributed's own timeout).
    """
    require("dask", feature="--scheduler (a Dask cluster)")
    from distributed import Client

    return Client(address)  # type: ignore[no-untyped-call]


def run_on(client: Any, tasks: list[Task], send: str, finish: Callable[[Done], None]) -> None:
    """Run ``tasks`` on ``client``'s cluster, calling ``finish`` here with each one's
    :class:`~slerp.batch.tasks.Done`, in the tasks' order (a result stays on its worker
    until its turn)."""
    require("dask", feature="slerp.batch.run(client=...)")

    run_id = uuid.uuid4().hex[:12]
    futures: list[tuple[Task, Any]] = []
    for t in tasks:
        key = f"slerp-{t.operation.name}-{t.index}-{run_id}"
        if send == "bytes":
            fut = client.submit(execute_packed, t, pack(t), key=key, pure=False)
        else:
            fut = client.submit(execute, t, key=key, pure=False)
        futures.append((t, fut))
    try:
        for t, fut in futures:
            try:
                done = fut.result()
            except Exception as e:  # noqa: BLE001 - the cluster lost the task (KilledWorker,
                # a connection): reported for this file, the others go on
                why = f"internal error: the cluster lost the task ({type(e).__name__}: " + (
                    f"{' '.join(str(e).split())})"
                )
                done = Done(Result(t.input, "internal error", t.output, f"{t.input}: {why}"))
                done.result.reason = why
            finish(done)
    finally:
        client.cancel([f for _, f in futures if not f.done()])
