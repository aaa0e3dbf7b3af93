"""The runner on a Dask cluster (``slerp.batch.run(..., client=...)``, ``--scheduler``).

Each file is one task (``pure=False``: run again, never taken from a cache). With
``send="paths"`` a task gets the paths and reads and writes them itself, atomically, on a file
system the workers share; with ``send="bytes"`` it gets the input's bytes
(:func:`slerp.batch.tasks.pack`) and returns the output's, written here. A worker that dies
mid-task loses nothing: the scheduler runs the task again on another worker (up to its
``allowed-failures``, 3 by default), and since every output is written atomically an output
is complete or absent, never partial (a worker killed in the middle of a write may leave
its hidden temporary file, ``.NAME.*.tmp``, beside the output). A task lost more often than
that is reported as an internal error, and the other files go on.

dask is imported here only, through :func:`slerp.extras.require`, so that ``import slerp``
and ``import slerp.batch`` do not load it.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable
from typing import Any

from slerp.batch.model import Result, Task
from slerp.batch.tasks import execute, execute_packed, pack, unpack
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


def run_on(client: Any, tasks: list[Task], send: str, on_result: Callable[[Result], None]) -> None:
    """Run ``tasks`` on ``client``'s cluster, calling ``on_result`` here with each result as
    it comes back."""
    require("dask", feature="slerp.batch.run(client=...)")
    from distributed import as_completed

    run_id = uuid.uuid4().hex[:12]
    futures: dict[Any, Task] = {}
    for t in tasks:
        key = f"slerp-{t.operation.name}-{t.index}-{run_id}"
        if send == "bytes":
            fut = client.submit(execute_packed, t, pack(t), key=key, pure=False)
        else:
            fut = client.submit(execute, t, key=key, pure=False)
        futures[fut] = t
    try:
        for fut in as_completed(futures):  # type: ignore[no-untyped-call]
            t = futures[fut]
            try:
                value = fut.result()
            except Exception as e:  # noqa: BLE001 - the cluster lost the task (KilledWorker,
                # a connection): reported for this file, the others go on
                res = Result(
                    t.input,
                    "internal error",
                    t.output,
                    f"{t.input}: internal error: the cluster lost the task "
                    f"({type(e).__name__}: {' '.join(str(e).split())})",
                )
            else:
                res = unpack(*value) if send == "bytes" else value
            on_result(res)
    finally:
        client.cancel([f for f in futures if not f.done()])
