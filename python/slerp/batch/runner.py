"""The runner: plan the outputs of many inputs (:func:`plan`) or of one (:func:`plan_file`),
then run the tasks here, in parallel processes, or on a Dask cluster (:func:`run`,
:func:`run_file`), and write what each one made once every file of it is allowed
(:class:`slerp.batch.outputs.OutputPlan`)."""

from __future__ import annotations

import collections
import concurrent.futures as cf
import inspect
import multiprocessing
import os
import pickle
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any, NamedTuple

from slerp.batch import operations
from slerp.batch.model import Operation, Result, Task
from slerp.batch.outputs import Collision, OutputPlan
from slerp.batch.spec import Spelling
from slerp.batch.tasks import Done, commit, execute
from slerp.errors import InvalidArgumentError
from slerp.io import expand, format_of, formats
from slerp.io.formats import builtin
from slerp.io.many import default_jobs
from slerp.io.paths import resolve
from slerp.options import SEND

__all__ = ["Plan", "excluded", "plan", "plan_file", "run", "run_file"]

#: Called with each file's :class:`~slerp.batch.Result` as it is done (a progress bar).
OnResult = Callable[[Result], None]
#: ``progress(done, total)`` of the work on one file (a one-file command's bar).
Within = Callable[[int, int], None]


class Plan(NamedTuple):
    """What :func:`plan` found: every input file (in order), the tasks, the skipped files,
    the plan of every file the run writes, and whether the outputs' folders are made."""

    files: list[Path]
    tasks: list[Task]
    skipped: list[Result]
    writes: OutputPlan
    make_dirs: bool


def _abs(p: Any) -> Path:
    return Path(os.path.abspath(p))


def _say(spelling: Spelling, cli: str, python: str) -> str:
    return cli if spelling == "cli" else python


def root_of(inputs: list[Path]) -> Path:
    """The folder the output tree mirrors: the common path of the folders given and of the
    folders of the files given."""
    tops = [_abs(p) if p.is_dir() else _abs(p).parent for p in inputs]
    return Path(os.path.commonpath(tops))


def excluded(inputs: Iterable[Any], out_dir: Any) -> list[Path]:
    """The output folder when it lies inside an input folder (its files are outputs, not
    inputs), symbolic links resolved; nothing when it is an input folder itself (outputs
    beside their inputs)."""
    if out_dir is None:
        return []
    o = resolve(out_dir)
    for p in inputs:
        d = resolve(p)
        if o != d and o.is_relative_to(d) and Path(p).is_dir():
            return [o]
    return []


def _check_options(
    op: Operation, options: dict[str, Any], in_place: bool, spelling: Spelling
) -> dict[str, Any]:
    if in_place and not op.in_place:
        raise InvalidArgumentError(
            f"{op.name} does not write over its input: "
            + _say(spelling, "--in-place does not apply", "in_place=True does not apply")
        )
    if op.spec is not None:
        options = op.spec.check(options, spelling)
    if op.writes:
        options = {**options, "in_place": in_place}
    if op.spec is None:
        try:
            inspect.signature(op.apply).bind(None, None, **options)
        except TypeError as e:
            raise InvalidArgumentError(f"{op.name}: {e}") from None
    return op.check(options) if op.check is not None else options


def _refusal(op: Operation, fmt: str, options: Mapping[str, Any]) -> str | None:
    """Why ``op`` refuses to write ``fmt`` whatever the document (its ``refuses``, asked of the
    format's row), or None."""
    if op.refuses is None:
        return None
    why = op.refuses(formats.get(fmt), options)
    return None if why is None else " ".join(why.split())


def _preflight(
    op: Operation, tasks: list[Task], options: Mapping[str, Any], spelling: Spelling
) -> None:
    """A folder run of an operation that refuses some output formats: refused once, before
    any file is read, naming the formats it takes."""
    if op.refuses is None or not tasks or "format" not in options:
        return
    by_format: dict[str, list[Task]] = {}
    for t in tasks:
        assert t.output is not None
        by_format.setdefault(format_of(t.output, options.get("format")), []).append(t)
    for fmt, group in by_format.items():
        why = _refusal(op, fmt, options)
        if why is None:
            continue
        takes = [f for f in formats.names() if _refusal(op, f, options) is None]
        n = len(group)
        what = f"{group[0].input}" + (f" and {n - 1} other input(s)" if n > 1 else "")
        flag = _say(spelling, "--out-format", "format=")
        raise InvalidArgumentError(
            f"{what} would be written as {fmt}: {why.split('; ')[0]}; pass {flag} with one "
            f"of {', '.join(takes)}"
        )


def plan(
    operation: str | Operation,
    inputs: Iterable[Any],
    out_dir: Any = None,
    *,
    glob: str | Iterable[str] | None = None,
    input_format: str | None = None,
    in_place: bool = False,
    resume: bool = False,
    spelling: Spelling = "python",
    **options: Any,
) -> Plan:
    """The files of a run, the tasks (one per file to be done) and the results of the
    files that are skipped (``resume``), without running anything. See :func:`run`.

    Raises
    ------
    InvalidArgumentError
        A bad option; no output folder for an operation that writes (and not ``in_place``);
        an output folder for one that does not; two inputs with one output; an output that
        is an input and not ``in_place``; ``resume`` with ``in_place``; an output format the
        operation cannot write (said once, with the formats it takes).
    FileNotFoundError
        An input does not exist.
    """
    op = operations.get(operation)
    opts = _check_options(op, dict(options), in_place, spelling)
    given = [Path(inputs)] if isinstance(inputs, (str, os.PathLike)) else [Path(p) for p in inputs]
    out = None if out_dir is None else Path(out_dir)
    if not op.writes and out is not None:
        raise InvalidArgumentError(f"{op.name} writes nothing: give no output folder")
    if op.writes and out is None and not in_place:
        raise InvalidArgumentError(
            "no output folder: "
            + _say(
                spelling,
                "give -o OUTDIR, or --in-place to write each file over its input",
                "give out_dir=..., or in_place=True to write each file over its input",
            )
        )
    if out is not None and out.exists() and not out.is_dir():
        raise InvalidArgumentError(f"{out} is a file; the output of many inputs is a folder")
    if resume and in_place and out is None:
        raise InvalidArgumentError(
            "resume compares each output with its input: "
            + _say(spelling, "give -o OUTDIR", "give out_dir=...")
        )
    named = op.spec.writes(opts) if op.spec is not None else []
    if named:
        raise InvalidArgumentError(
            f"{_say(spelling, '--report', 'report=')} names one file: it is for one input "
            f"file (run_file), not for a folder run"
        )
    files = expand(given, glob, exclude=excluded(given, out))
    root = root_of(given) if given else Path.cwd()
    writes = OutputPlan(files, in_place=in_place)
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
                    f"{seen[key]} and {f} would both be written to {dst}; give "
                    f"{_say(spelling, '--out-format', 'format=')} or run them apart"
                )
            seen[key] = f
            if key == resolve(f) and not in_place:
                raise InvalidArgumentError(
                    f"{dst} would be written over its input; choose another output folder or "
                    f"pass {_say(spelling, '--in-place', 'in_place=True')}"
                )
            try:
                writes.reserve(dst, f)
            except Collision as e:
                raise InvalidArgumentError(f"{e}; nothing was done") from None
            if resume and dst.exists() and dst.stat().st_mtime_ns > f.stat().st_mtime_ns:
                skipped.append(Result(f, "skipped", dst, f"{f}: {dst} is newer; skipped"))
                continue
        tasks.append(Task(i, f, dst, op, opts, input_format, spelling))
    _preflight(op, tasks, opts, spelling)
    return Plan(files, tasks, skipped, writes, True)


def plan_file(
    operation: str | Operation,
    input: Any,
    output: Any = None,
    *,
    input_format: str | None = None,
    in_place: bool = False,
    resume: bool = False,
    spelling: Spelling = "python",
    **options: Any,
) -> Plan:
    """The one task of a one-file run: ``input`` to ``output`` (a file), or over ``input``
    with ``in_place``; its options checked and every file the user named for it planned
    before anything is read. See :func:`run_file`.

    Raises
    ------
    InvalidArgumentError
        A bad option; no output for an operation that writes (and not ``in_place``); an
        output for one that does not; an output, or another file named for it (a report),
        that is the input or names one file twice.
    """
    op = operations.get(operation)
    opts = _check_options(op, dict(options), in_place, spelling)
    src = Path(input)
    dst: Path | None = None
    if not op.writes and output is not None:
        raise InvalidArgumentError(f"{op.name} writes nothing: give no output")
    if op.writes:
        if output is None and not in_place:
            raise InvalidArgumentError(
                "no output: "
                + _say(
                    spelling,
                    "give -o OUT, or --in-place to overwrite the input",
                    "give output=..., or in_place=True to overwrite the input",
                )
            )
        dst = src if output is None else Path(output)
    writes = OutputPlan([src], in_place=in_place)
    if dst is not None:
        if resolve(dst) == resolve(src) and not in_place:
            hint = (
                f"pass {_say(spelling, '--in-place', 'in_place=True')} to overwrite it"
                if op.in_place
                else "choose another output"
            )
            raise InvalidArgumentError(f"{dst} is the input; {hint}")
        named: list[Any] = []
        if op.spec is not None:
            for o in op.spec.options:
                value = opts.get(o.name)
                if not o.writes or not value:
                    continue
                what = f"{o.label(spelling)} {value}"
                if resolve(value) == resolve(src):
                    raise InvalidArgumentError(f"{what} is the input; choose another name")
                if resolve(value) == resolve(dst):
                    raise InvalidArgumentError(
                        f"{what} is the output ({_say(spelling, '-o', 'output=')}) too; "
                        f"choose another name"
                    )
                named.append(value)
        writes.reserve(dst, src, named)
        if resume and dst.is_file() and src.exists():
            if dst.stat().st_mtime_ns > src.stat().st_mtime_ns:
                skip = Result(src, "skipped", dst, f"{src}: {dst} is newer; skipped")
                return Plan([src], [], [skip], writes, False)
    task = Task(0, src, dst, op, opts, input_format, spelling)
    return Plan([src], [task], [], writes, False)


def run_file(
    operation: str | Operation,
    input: Any,
    output: Any = None,
    *,
    input_format: str | None = None,
    in_place: bool = False,
    resume: bool = False,
    progress: Within | None = None,
    spelling: Spelling = "python",
    **options: Any,
) -> Result:
    """Run a per-file operation on one file, here: what a one-file command does, and the
    same path as a folder run's (:func:`run`) — the options checked once, the file read,
    the operation applied with its writes captured, every file it would write checked
    (never an input, nor a file named twice, nor an existing companion it did not make:
    :class:`slerp.batch.outputs.OutputPlan`) and only then written, all or none.

    Parameters
    ----------
    operation : str or Operation
        As :func:`run`.
    input : str or os.PathLike
        The file.
    output : str or os.PathLike, optional
        The file to write (its extension picks the format unless ``format=`` says); with
        ``in_place`` and no output, the input itself. Its folder must exist.
    input_format, in_place, resume, spelling, **options
        As :func:`run`; ``resume`` skips a file whose output is newer.
    progress : callable, optional
        ``progress(done, total)`` as the operation's work on the file goes on (tracks or
        clips done), for an operation that reports it.

    Returns
    -------
    Result
        Its status says what became of it (a bad file is ``"bad input"``, not an exception).

    Raises
    ------
    InvalidArgumentError
        A bad option or output (see :func:`plan_file`): nothing is read.

    Examples
    --------
    >>> import pathlib, tempfile, slerp.batch
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "hip.csv").write_text("time,x,y,z,w" + chr(10) + "0,0,0,0,1" + chr(10)
    ...                                + "1,0,0,1,0" + chr(10))
    >>> r = slerp.batch.run_file("resample", d / "hip.csv", d / "hip.json", fps=4)
    >>> r.status, r.keys_before, r.keys_after, [p.name for p in r.files]
    ('ok', 2, 5, ['hip.json'])
    >>> try:
    ...     slerp.batch.run_file("convert", d / "hip.csv", d / "hip.csv")
    ... except slerp.InvalidArgumentError as e:
    ...     print(str(e).split(" is ")[1])
    the input; pass in_place=True to overwrite it
    >>> import shutil; shutil.rmtree(d)
    """
    p = plan_file(
        operation,
        input,
        output,
        input_format=input_format,
        in_place=in_place,
        resume=resume,
        spelling=spelling,
        **options,
    )
    if p.skipped:
        return p.skipped[0]
    return commit(execute(p.tasks[0], progress), p.writes, make_dirs=False)


def _pool_broke(task: Task, e: BaseException) -> Result:
    return Result(
        task.input,
        "internal error",
        task.output,
        f"{task.input}: internal error: a worker process died ({type(e).__name__}: {e})",
        reason=f"internal error: a worker process died ({type(e).__name__}: {e})",
    )


def _sendable_formats(jobs: int) -> tuple[formats.Format, ...]:
    """The plugin rows of the format table, checked to reach spawned workers: each must pickle
    (its functions importable by name), or the run is refused naming it."""
    rows = tuple(r for r in formats.rows() if not any(r is b for b in builtin.ROWS))
    for row in rows:
        try:
            pickle.dumps(row)
        except (pickle.PicklingError, AttributeError, TypeError) as e:
            raise InvalidArgumentError(
                f"format {row.name!r}, registered in this process, cannot reach the worker "
                f"processes of jobs={jobs}: its functions must be importable by name "
                f"(defined at the top of a module, not a lambda or a local function) ({e}); "
                "register it from a module, or run with jobs=1"
            ) from e
    return rows


def _adopt_formats(rows: tuple[formats.Format, ...]) -> None:
    """A worker's start: the parent's plugin rows registered here too (those its own imports
    did not register already)."""
    for row in rows:
        if formats.find(row.name) is None:
            formats.register(row)


def _run_local(tasks: list[Task], jobs: int, finish: Callable[[Done], None]) -> None:
    """Run ``tasks`` and hand each one's :class:`~slerp.batch.tasks.Done` to ``finish`` in
    the tasks' order; with ``jobs > 1`` in spawned processes, at most ``4 * jobs`` ahead of
    the one finished last (so that what waits to be written stays small)."""
    if jobs == 1 or len(tasks) <= 1:
        for t in tasks:
            finish(execute(t))
        return
    plugins = _sendable_formats(jobs)
    # spawn: a fresh interpreter per worker (fork is unsafe in a process that has threads)
    ctx = multiprocessing.get_context("spawn")
    pool = cf.ProcessPoolExecutor(
        max_workers=min(jobs, len(tasks)),
        mp_context=ctx,
        initializer=_adopt_formats,
        initargs=(plugins,),
    )
    queue: collections.deque[tuple[Task, cf.Future[Done] | BaseException]] = collections.deque()
    todo = iter(tasks)

    def submit() -> None:
        t = next(todo, None)
        if t is None:
            return
        try:
            queue.append((t, pool.submit(execute, t)))
        except BrokenProcessPool as e:  # the pool broke earlier: no more workers
            queue.append((t, e))

    try:
        for _ in range(4 * jobs):
            submit()
        while queue:
            t, f = queue.popleft()
            if isinstance(f, BaseException):
                done = Done(_pool_broke(t, f))
            else:
                try:
                    done = f.result()
                except BrokenProcessPool as e:  # a worker was killed (memory, a signal)
                    done = Done(_pool_broke(t, e))
            finish(done)
            submit()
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
    spelling: Spelling = "python",
    **options: Any,
) -> list[Result]:
    """Run a per-file operation over many files: here, in parallel processes, or on a Dask
    cluster; one :class:`~slerp.batch.Result` per input file, in the order of the inputs.

    Parameters
    ----------
    operation : {"inspect", "resample", "simplify", "simplify_world", "convert", \
"positions", "report"} or Operation
        What to do to each file (:data:`slerp.batch.OPERATIONS`, or an
        :class:`~slerp.batch.Operation` of your own).
    inputs : str, os.PathLike or an iterable of them
        Files and folders; folders are searched recursively for ``glob``
        (:func:`slerp.io.expand`).
    out_dir : str or os.PathLike, optional
        The output folder of an operation that writes: each input's output is at its path
        below the inputs' common folder (the folders given, the folders of the files given),
        mirrored under ``out_dir``, with the extension of ``format`` if given. Files below
        ``out_dir`` (links resolved) are never inputs.
    jobs : int, optional
        Processes to run in (default: the cores); ``1`` runs here, one file after another.
    client : dask.distributed.Client, optional
        Run on this Dask cluster instead (``jobs`` is then the cluster's business). Needs
        the ``dask`` extra (``pip install 'slerp[dask]'``).
    send : {"paths", "bytes"}
        With ``client``: send the workers paths (they share this file system) or the
        input's bytes.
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
        Called here with each result as it is done, in the order of the inputs.
    spelling : {"python", "cli"}
        How messages name the options: Python keywords (``in_place=True``) or the command
        line's flags (``--in-place``).
    **options
        The operation's own options, e.g. ``fps=30`` for ``"resample"``, ``tolerance="0.1deg"``
        for ``"simplify"``, ``format="json"`` (the output format) for any that writes; every
        one is checked before any file is read.

    Returns
    -------
    list of Result
        Status ``"ok"``, ``"skipped"``, ``"bad input"`` (the file is not what its format
        says, cannot be read or written, the operation refuses it, or a file it would write
        is refused: the message says why) or ``"internal error"`` (a bug, or a worker lost
        three times on a cluster). One bad file never stops the others;
        :func:`slerp.batch.exit_code` is the command line's. A local worker process that
        dies (a signal, out of memory) breaks its pool: the files not done by then are
        reported as internal errors, not run again (a Dask cluster runs them again
        elsewhere).

    Every file an input's work writes — its output, the files per clip beside it, a
    ``.gltf``'s buffers — is made by the worker as bytes, then checked here, in the order of
    the inputs, against the inputs and every other output of the run
    (:class:`slerp.batch.outputs.OutputPlan`) and written in one transaction: an output is never
    written over an input or another input's output (the later input is refused, naming
    both), nor over an existing companion the run did not make.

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
    p = plan(
        operation,
        inputs,
        out_dir,
        glob=glob,
        input_format=input_format,
        in_place=in_place,
        resume=resume,
        spelling=spelling,
        **options,
    )
    by_input: dict[Path, Result] = {}

    def done(res: Result) -> None:
        by_input[res.input] = res
        if progress is not None:
            progress(res)

    def finish(d: Done) -> None:
        done(commit(d, p.writes, make_dirs=p.make_dirs))

    for r in p.skipped:
        done(r)
    if client is not None:
        from slerp.batch.cluster import run_on

        run_on(client, p.tasks, send, finish)
    else:
        _run_local(p.tasks, n, finish)
    order = {f: i for i, f in enumerate(p.files)}
    return sorted(by_input.values(), key=lambda r: order[r.input])
