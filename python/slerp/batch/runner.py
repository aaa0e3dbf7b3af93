"""The runner: plan the outputs of many inputs (:func:`plan`), then run the tasks here, in
parallel processes, or on a Dask cluster (:func:`run`)."""

from __future__ import annotations

import concurrent.futures as cf
import inspect
import multiprocessing
import os
from collections.abc import Callable, Iterable
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any, NamedTuple

from slerp.batch import operations
from slerp.batch.model import Operation, Result, Task
from slerp.batch.tasks import execute
from slerp.errors import InvalidArgumentError
from slerp.io import expand
from slerp.io.many import default_jobs
from slerp.io.paths import resolve
from slerp.options import SEND

__all__ = ["Plan", "excluded", "plan", "run"]

#: Called with each file's :class:`~slerp.batch.Result` as it finishes (a progress bar).
OnResult = Callable[[Result], None]


class Plan(NamedTuple):
    """What :func:`plan` found: every input file (in order), the tasks, the skipped files."""

    files: list[Path]
    tasks: list[Task]
    skipped: list[Result]


def _abs(p: Any) -> Path:
    return Path(os.path.abspath(p))


def root_of(inputs: list[Path]) -> Path:
    """The folder the output tree mirrors: the common path of the folders given and of the
    folders of the files given."""
    tops = [_abs(p) if p.is_dir() else _abs(p).parent for p in inputs]
    return Path(os.path.commonpath(tops))


def excluded(inputs: Iterable[Any], out_dir: Any) -> list[Path]:
    """The output folder when it lies inside an input folder (its files are outputs, not
    inputs); nothing when it is an input folder itself (outputs beside their inputs)."""
    if out_dir is None:
        return []
    o = _abs(out_dir)
    for p in inputs:
        d = _abs(p)
        if o != d and o.is_relative_to(d) and Path(p).is_dir():
            return [o]
    return []


def _check_options(op: Operation, options: dict[str, Any], in_place: bool) -> dict[str, Any]:
    if op.writes:
        options = {**options, "in_place": in_place}
    try:
        inspect.signature(op.apply).bind(None, None, **options)
    except TypeError as e:
        raise InvalidArgumentError(f"{op.name}: {e}") from None
    return op.check(options) if op.check is not None else options


def plan(
    operation: str | Operation,
    inputs: Iterable[Any],
    out_dir: Any = None,
    *,
    glob: str | Iterable[str] | None = None,
    input_format: str | None = None,
    in_place: bool = False,
    resume: bool = False,
    **options: Any,
) -> Plan:
    """The files of a run, the tasks (one per file to be done) and the results of the
    files that are skipped (``resume``), without running anything. See :func:`run`.

    Raises
    ------
    InvalidArgumentError
        A bad option; no output folder for an operation that writes (and not ``in_place``);
        an output folder for one that does not; two inputs with one output; an output that
        is its input and not ``in_place``; ``resume`` with ``in_place``.
    FileNotFoundError
        An input does not exist.
    """
    op = operations.get(operation)
    opts = _check_options(op, dict(options), in_place)
    given = [Path(inputs)] if isinstance(inputs, (str, os.PathLike)) else [Path(p) for p in inputs]
    out = None if out_dir is None else Path(out_dir)
    if not op.writes and out is not None:
        raise InvalidArgumentError(f"{op.name} writes nothing: give no output folder")
    if op.writes and out is None and not in_place:
        raise InvalidArgumentError(
            "no output folder: give -o OUTDIR (out_dir=...), or --in-place (in_place=True) "
            "to write each file over its input"
        )
    if out is not None and out.exists() and not out.is_dir():
        raise InvalidArgumentError(f"{out} is a file; the output of many inputs is a folder")
    if resume and in_place and out is None:
        raise InvalidArgumentError("resume compares each output with its input: give -o OUTDIR")
    files = expand(given, glob, exclude=excluded(given, out))
    root = root_of(given) if given else Path.cwd()
    tasks: list[Task] = []
    skipped: list[Result] = []
    seen: dict[Path, Path] = {}
    for i, f in enumerate(files):
        dst: Path | None = None
        if op.writes:
            if out is None:
                dst = f
            else:
                rel = _abs(f).relative_to(root)
                dst = out / rel.with_suffix(op.suffix(f, opts))
            key = resolve(dst)
            if key in seen:
                raise InvalidArgumentError(
                    f"{seen[key]} and {f} would both be written to {dst}; give --out-format "
                    f"or run them apart"
                )
            seen[key] = f
            if key == resolve(f) and not in_place:
                raise InvalidArgumentError(
                    f"{dst} would be written over its input; choose another output folder or "
                    f"pass --in-place (in_place=True)"
                )
            if resume and dst.exists() and dst.stat().st_mtime_ns > f.stat().st_mtime_ns:
                skipped.append(Result(f, "skipped", dst, f"{f}: {dst} is newer; skipped"))
                continue
        tasks.append(Task(i, f, dst, op, opts, input_format))
    return Plan(files, tasks, skipped)


def _pool_broke(task: Task, e: BaseException) -> Result:
    return Result(
        task.input,
        "internal error",
        task.output,
        f"{task.input}: internal error: a worker process died ({type(e).__name__}: {e})",
    )


def _run_local(tasks: list[Task], jobs: int, on_result: OnResult) -> None:
    if jobs == 1 or len(tasks) <= 1:
        for t in tasks:
            on_result(execute(t))
        return
    # spawn: a fresh interpreter per worker (fork is unsafe in a process that has threads)
    ctx = multiprocessing.get_context("spawn")
    pool = cf.ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), mp_context=ctx)
    try:
        futures = {pool.submit(execute, t): t for t in tasks}
        for f in cf.as_completed(futures):
            try:
                res = f.result()
            except BrokenProcessPool as e:  # a worker was killed (memory, a signal)
                res = _pool_broke(futures[f], e)
            on_result(res)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def run(
    operation: str | Operation,
    inputs: Iterable[Any],
    out_dir: Any = None,
    jobs: int | None = None,
    client: Any = None,
    *,
    send: str = "paths",
    glob: str | Iterable[str] | None = None,
    input_format: str | None = None,
    in_place: bool = False,
    resume: bool = False,
    progress: OnResult | None = None,
    **options: Any,
) -> list[Result]:
    """Run a per-file operation over many files: here, in parallel processes, or on a Dask
    cluster; one :class:`~slerp.batch.Result` per input file, in the order of the inputs.

    Parameters
    ----------
    operation : {"inspect", "resample", "simplify", "convert"} or Operation
        What to do to each file (:data:`slerp.batch.OPERATIONS`, or an
        :class:`~slerp.batch.Operation` of your own).
    inputs : str, os.PathLike or an iterable of them
        Files and folders; folders are searched recursively for ``glob``
        (:func:`slerp.io.expand`).
    out_dir : str or os.PathLike, optional
        The output folder of an operation that writes: each input's output is at its path
        below the inputs' common folder (the folders given, the folders of the files given),
        mirrored under ``out_dir``, with the extension of ``format`` if given. Files below
        ``out_dir`` are never inputs.
    jobs : int, optional
        Processes to run in (default: the cores); ``1`` runs here, one file after another.
    client : dask.distributed.Client, optional
        Run on this Dask cluster instead (``jobs`` is then the cluster's business). Needs
        the ``dask`` extra (``pip install 'slerp[dask]'``).
    send : {"paths", "bytes"}
        With ``client``: send the workers paths (they share this file system) or the
        input's bytes (outputs then come back as bytes and are written here).
    glob : str or iterable of str, optional
        The file names looked for in folders (default :data:`slerp.io.many.READABLE`).
    input_format : str, optional
        The format of every input (default: each file's extension).
    in_place : bool
        Allow writing over the inputs (with no ``out_dir``: each file is its own output).
    resume : bool
        Skip an input whose output exists and is newer than it (writes are atomic, so an
        existing output is complete); it is reported ``"skipped"``.
    progress : callable, optional
        Called here with each result as it comes (in the order the files finish).
    **options
        The operation's own options, e.g. ``fps=30`` for ``"resample"``, ``tolerance="0.1deg"``
        for ``"simplify"``, ``format="json"`` (the output format) for any that writes.

    Returns
    -------
    list of Result
        Status ``"ok"``, ``"skipped"``, ``"bad input"`` (the file is not what its format
        says, cannot be read or written, or the operation refuses it: the message says why)
        or ``"internal error"`` (a bug, or a worker lost three times on a cluster). One bad
        file never stops the others; :func:`slerp.batch.exit_code` is the command line's.
        A local worker process that dies (a signal, out of memory) breaks its pool: the files
        not done by then are reported as internal errors, not run again (a Dask cluster runs
        them again elsewhere).

    Raises
    ------
    InvalidArgumentError
        A bad option or output folder (see :func:`plan`): nothing is run.
    FileNotFoundError
        An input does not exist: nothing is run.
    MissingExtraError
        ``client`` without the ``dask`` extra.

    Examples
    --------
    >>> import pathlib, tempfile, slerp.batch
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> (d / "in" / "legs").mkdir(parents=True)
    >>> row = "time,x,y,z,w" + chr(10) + "0,0,0,0,1" + chr(10) + "1,0,0,1,0" + chr(10)
    >>> _ = (d / "in" / "hip.csv").write_text(row)
    >>> _ = (d / "in" / "legs" / "knee.csv").write_text(row)
    >>> _ = (d / "in" / "legs" / "bad.csv").write_text("time,x,y" + chr(10))
    >>> results = slerp.batch.run("resample", [d / "in"], d / "out", jobs=1, fps=4)
    >>> for r in results:
    ...     print(r.input.name, r.status, r.keys_before, r.keys_after)
    hip.csv ok 2 5
    bad.csv bad input None None
    knee.csv ok 2 5
    >>> sorted(p.relative_to(d / "out").as_posix() for p in (d / "out").rglob("*.csv"))
    ['hip.csv', 'legs/knee.csv']
    >>> slerp.batch.exit_code(results)
    1
    >>> [r.status for r in slerp.batch.run("resample", [d / "in"], d / "out", jobs=1,
    ...                                      resume=True, fps=4)]
    ['skipped', 'bad input', 'skipped']
    >>> import shutil; shutil.rmtree(d)
    """
    if send not in SEND:
        raise InvalidArgumentError(f"send must be one of {SEND} (got {send!r})")
    n = default_jobs() if jobs is None else jobs
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InvalidArgumentError(f"jobs must be a whole number of at least 1, got {jobs!r}")
    files, tasks, skipped = plan(
        operation,
        inputs,
        out_dir,
        glob=glob,
        input_format=input_format,
        in_place=in_place,
        resume=resume,
        **options,
    )
    by_input: dict[Path, Result] = {}

    def done(res: Result) -> None:
        by_input[res.input] = res
        if progress is not None:
            progress(res)

    for r in skipped:
        done(r)
    if client is not None:
        from slerp.batch.cluster import run_on

        run_on(client, tasks, send, done)
    else:
        _run_local(tasks, n, done)
    order = {f: i for i, f in enumerate(files)}
    return sorted(by_input.values(), key=lambda r: order[r.input])
