"""What a worker does with one :class:`~slerp.batch.Task`: read the input, apply the
operation with its writes captured (:func:`slerp.io.paths.capture`: the files it would write,
as bytes, nothing written yet), and turn whatever went wrong into the
:class:`~slerp.batch.Result`'s status and one-line message — so that one bad file never stops
the others. The runner checks the captured files against every other file of the run and
writes them (:func:`commit`), in the process that holds the plan.

:func:`execute` works on paths (the workers share the file system); :func:`pack` /
:func:`execute_packed` send the input's bytes to a worker that has no access to them.
"""

from __future__ import annotations

import dataclasses
import inspect
import os
import tempfile
import threading
import time
import warnings
from collections.abc import Callable
from pathlib import Path

from slerp.batch.model import Result, Status, Task
from slerp.batch.outputs import Collision, OutputPlan
from slerp.errors import SlerpError
from slerp.extras import MissingExtraError
from slerp.io import FormatWarning, formats, paths, read, transaction

__all__ = ["Done", "Payload", "commit", "execute", "execute_packed", "fail", "pack"]

#: ``warnings.catch_warnings`` changes the warning state of the whole process: a worker that
#: runs several threads (a Dask worker with ``--nthreads 2``) runs slerp's tasks one at a time
#: so that each file's warnings are its own.
_WARNINGS = threading.Lock()


@dataclasses.dataclass
class Done:
    """A task done by a worker: its result, the files its operation would write (captured,
    ``(path, bytes)`` in the order it wrote them) and the files its input was read from (a
    ``.gltf``'s buffers: never to be written over)."""

    result: Result
    files: list[tuple[Path, bytes]] = dataclasses.field(default_factory=list)
    inputs: list[Path] = dataclasses.field(default_factory=list)


@dataclasses.dataclass
class Payload:
    """An input's files as bytes, for a worker without the file system: ``files`` maps each
    path relative to ``base`` (the input's folder, or one above it for a ``.gltf`` whose
    buffers lie elsewhere) to its bytes; ``name`` is the input's own."""

    name: str
    base: Path
    files: dict[str, bytes]


def _one_line(s: object) -> str:
    return " ".join(str(s).split())


def _reason(e: BaseException) -> str:
    if isinstance(e, OSError) and not isinstance(e, SlerpError):
        what = e.strerror or str(e)
        return _one_line(f"{e.filename}: {what}" if e.filename else what)
    return _one_line(e)


def _named(msg: str, path: Path) -> str:
    return msg if str(path) in msg else f"{path}: {msg}"


def fail(res: Result, status: Status, reason: str) -> Result:
    """``res`` made ``status`` (``"bad input"`` or ``"internal error"``) for ``reason``."""
    res.status = status
    res.reason = reason
    res.message = _named(reason, res.input)
    res.files = []
    res.keys_before = res.keys_after = res.max_error = None
    res.details, res.value = {}, None
    return res


def _takes_progress(apply: Callable[..., object]) -> bool:
    try:
        return "progress" in inspect.signature(apply).parameters
    except (TypeError, ValueError):  # pragma: no cover - a builtin without a signature
        return False


def execute(task: Task, progress: Callable[[int, int], None] | None = None) -> Done:
    """Do ``task`` here, its writes captured: never raises for what goes wrong with the file
    (the result says it). ``progress(done, total)`` goes to an operation that takes it."""
    t0 = time.perf_counter()
    res = Result(task.input, "ok", task.output)
    done = Done(res)
    with (
        _WARNINGS,
        warnings.catch_warnings(record=True) as caught,
        paths.capture() as files,
        paths.spelled(task.spelling),
    ):
        warnings.simplefilter("always", FormatWarning)
        try:
            res.size = task.input.stat().st_size
            doc = read(task.input, format=task.input_format)
            done.inputs = sorted(paths.input_files(doc))
            res.frames = max((len(t) for t in doc.tracks), default=0)
            opts = dict(task.options)
            if progress is not None and _takes_progress(task.operation.apply):
                opts["progress"] = progress
            out = task.operation.apply(doc, task.output, **opts)
        except (SlerpError, OSError, MissingExtraError) as e:
            fail(res, "bad input", _reason(e))
        except Exception as e:  # noqa: BLE001 - a bug on one file is reported, the others go on
            fail(res, "internal error", _one_line(f"internal error: {type(e).__name__}: {e}"))
        else:
            res.files = list(out.files)
            res.keys_before, res.keys_after = out.keys_before, out.keys_after
            res.max_error, res.max_error_unit = out.max_error, out.max_error_unit
            res.details, res.value = out.details, out.value
            done.files = list(files)
    res.warnings = [_one_line(w.message) for w in caught if issubclass(w.category, FormatWarning)]
    for w in caught:  # anything else is not the file's: issued as it came
        if not issubclass(w.category, FormatWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    res.seconds = time.perf_counter() - t0
    return done


def commit(done: Done, plan: OutputPlan, *, make_dirs: bool = False) -> Result:
    """Write what ``done`` captured, all files or none, once ``plan`` allows every one of
    them (:meth:`slerp.batch.outputs.OutputPlan.check`); a refusal or a failed write makes the
    result ``"bad input"`` and leaves every file as it was. ``make_dirs`` creates the
    folders of the files (a folder run's mirrored tree); otherwise only a companion's (as
    :func:`slerp.io.write` does)."""
    res = done.result
    plan.add_input(res.input, done.inputs)
    if res.status != "ok" or not done.files:
        return res
    try:
        plan.check(res.input, [p for p, _ in done.files])
        with transaction() as tx:
            for k, (p, data) in enumerate(done.files):
                if make_dirs or k:
                    p.parent.mkdir(parents=True, exist_ok=True)
                tx.add(p, data)
    except Collision as e:
        return fail(res, "bad input", f"{e}; nothing was written for it")
    except OSError as e:
        return fail(res, "bad input", _reason(e))
    plan.record(res.input, tx.written)
    listed = [Path(p) for p in res.files]
    keys = {paths.resolve(p) for p in listed}
    res.files = listed + [p for p in tx.written if paths.resolve(p) not in keys]
    return res


def pack(task: Task) -> Payload:
    """The input's files as bytes, for a worker without the file system: the file itself
    and, for a format whose files refer to others (:attr:`slerp.io.formats.Format.companions`:
    a glTF's buffers and images), the files it refers to, found by reading it here with
    :func:`slerp.io.read` (a file that cannot be read is sent as it is, or not at all, and
    the worker reports it)."""
    main = Path(os.path.abspath(task.input))
    files = [main]
    try:
        companions = formats.for_path(main, task.input_format).companions
    except SlerpError:
        companions = True  # not known by its name: read it here to find out
    if not companions:
        return _payload(main, files)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FormatWarning)
            doc = read(main, format=task.input_format)
    except (SlerpError, OSError):
        pass  # the worker reads it again and says why not
    else:
        files += sorted(f for f in paths.input_files(doc) if f != paths.resolve(main))
    return _payload(main, files)


def _payload(main: Path, files: list[Path]) -> Payload:
    base = Path(os.path.commonpath([f.parent for f in files]))
    data: dict[str, bytes] = {}
    for f in files:
        try:
            data[f.relative_to(base).as_posix()] = f.read_bytes()
        except OSError:
            pass  # not sent: the worker finds it missing and says so
    return Payload(main.relative_to(base).as_posix(), base, data)


def _moved(path: Path, old: Path, new: Path) -> Path:
    try:
        return new / Path(path).relative_to(old)
    except ValueError:
        return Path(path)


def execute_packed(task: Task, payload: Payload) -> Done:
    """Do ``task`` on a worker from its input's bytes (:func:`pack`), in a scratch folder;
    the result, the captured files and the input's files come back with the paths the
    caller knows."""
    with tempfile.TemporaryDirectory(prefix="slerp-batch-") as tmp:
        src_dir, out_dir = Path(tmp, "in"), Path(tmp, "out")
        out_dir.mkdir()
        for rel, data in payload.files.items():
            (src_dir / rel).parent.mkdir(parents=True, exist_ok=True)
            (src_dir / rel).write_bytes(data)
        local_in = src_dir / payload.name
        local_out = None if task.output is None else out_dir / task.output.name
        done = execute(dataclasses.replace(task, input=local_in, output=local_out))
    res = done.result
    here = task.output.parent if task.output is not None else out_dir
    done.files = [(_moved(p, out_dir, here), b) for p, b in done.files]
    done.inputs = [_moved(p, src_dir.resolve(), payload.base) for p in done.inputs]
    res.files = [_moved(p, out_dir, here) for p in res.files]
    res.input, res.output = task.input, task.output
    for attr in ("message", "reason"):
        msg = getattr(res, attr)
        if msg:
            setattr(res, attr, msg.replace(str(local_in), str(task.input)))
    if res.message:
        res.message = _named(res.message, task.input)
    res.warnings = [w.replace(str(local_in), str(task.input)) for w in res.warnings]
    if task.input.exists():
        res.size = task.input.stat().st_size
    return done
