"""What a worker does with one :class:`~slerp.batch.Task`: read the input, apply the
operation, write the output (atomically, through :mod:`slerp.io`), and turn whatever went
wrong into the :class:`~slerp.batch.Result`'s status and one-line message — so that one bad
file never stops the others.

:func:`execute` works on paths (the workers share the file system); :func:`pack` /
:func:`execute_packed` / :func:`unpack` send the input's bytes to a worker that has no access
to them, and bring the output's bytes back to be written here.
"""

from __future__ import annotations

import dataclasses
import os
import tempfile
import threading
import time
import warnings
from pathlib import Path

from slerp.batch.model import Result, Task
from slerp.errors import SlerpError
from slerp.extras import MissingExtraError
from slerp.io import FormatWarning, paths, read, transaction

__all__ = ["Payload", "execute", "execute_packed", "pack", "unpack"]

#: ``warnings.catch_warnings`` changes the warning state of the whole process: a worker that
#: runs several threads (a Dask worker with ``--nthreads 2``) runs slerp's tasks one at a time
#: so that each file's warnings are its own.
_WARNINGS = threading.Lock()

#: The input's files (its name first) and their bytes, relative to one folder.
Payload = dict[str, bytes]


def _one_line(s: object) -> str:
    return " ".join(str(s).split())


def _message(e: BaseException, path: Path) -> str:
    if isinstance(e, OSError) and not isinstance(e, SlerpError):
        what = e.strerror or str(e)
        msg = f"{e.filename}: {what}" if e.filename else what
    else:
        msg = str(e)
    msg = _one_line(msg)
    return msg if str(path) in msg else f"{path}: {msg}"


def execute(task: Task) -> Result:
    """Do ``task`` here: never raises for what goes wrong with the file (the result says it)."""
    t0 = time.perf_counter()
    res = Result(task.input, "ok", task.output)
    with _WARNINGS, warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", FormatWarning)
        try:
            res.size = task.input.stat().st_size
            doc = read(task.input, format=task.input_format)
            res.frames = max((len(t) for t in doc.tracks), default=0)
            opts = dict(task.options)
            if task.operation.writes:
                assert task.output is not None  # the plan gives every writing task an output
                task.output.parent.mkdir(parents=True, exist_ok=True)
            out = task.operation.apply(doc, task.output, **opts)
        except (SlerpError, OSError, MissingExtraError) as e:
            res.status, res.message = "bad input", _message(e, task.input)
        except Exception as e:  # noqa: BLE001 - a bug on one file is reported, the others go on
            res.status = "internal error"
            res.message = _message_str(
                _one_line(f"internal error: {type(e).__name__}: {e}"), task.input
            )
        else:
            res.files = list(out.files)
            res.keys_before, res.keys_after = out.keys_before, out.keys_after
            res.max_error = out.max_error
            res.details, res.value = out.details, out.value
    res.warnings = [_one_line(w.message) for w in caught if issubclass(w.category, FormatWarning)]
    for w in caught:  # anything else is not the file's: issued as it came
        if not issubclass(w.category, FormatWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    res.seconds = time.perf_counter() - t0
    return res


def _message_str(msg: str, path: Path) -> str:
    return msg if str(path) in msg else f"{path}: {msg}"


def pack(task: Task) -> Payload:
    """The input's files as bytes, for a worker without the file system: the file itself and,
    for a glTF, the files it refers to (found by reading it here with :func:`slerp.io.read`;
    a file that cannot be read is sent as it is, or not at all, and the worker reports it).
    The key ``""`` holds the input's own name."""
    main = Path(os.path.abspath(task.input))
    files = [main]
    if main.suffix.lower() in (".gltf", ".glb"):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", FormatWarning)
                doc = read(main, format=task.input_format)
        except (SlerpError, OSError):
            pass  # the worker reads it again and says why not
        else:
            files += sorted(f for f in paths.input_files(doc) if f != paths.resolve(main))
    base = Path(os.path.commonpath([f.parent for f in files]))
    payload: Payload = {"": main.relative_to(base).as_posix().encode()}
    for f in files:
        try:
            payload[f.relative_to(base).as_posix()] = f.read_bytes()
        except OSError:
            pass  # not sent: the worker finds it missing and says so
    return payload


def execute_packed(task: Task, payload: Payload) -> tuple[Result, Payload]:
    """Do ``task`` on a worker from its input's bytes (:func:`pack`), in a scratch folder;
    returns the result (with the input's and outputs' paths as the caller knows them) and the
    bytes of the files written, relative to the output's folder."""
    name = payload[""].decode()
    with tempfile.TemporaryDirectory(prefix="slerp-batch-") as tmp:
        src_dir, out_dir = Path(tmp, "in"), Path(tmp, "out")
        out_dir.mkdir()
        for rel, data in payload.items():
            if rel:
                (src_dir / rel).parent.mkdir(parents=True, exist_ok=True)
                (src_dir / rel).write_bytes(data)
        local_in = src_dir / name
        local_out = None if task.output is None else out_dir / task.output.name
        res = execute(dataclasses.replace(task, input=local_in, output=local_out))
        outputs: Payload = {}
        for f in res.files:
            outputs[Path(f).relative_to(out_dir).as_posix()] = Path(f).read_bytes()
    res.input, res.output = task.input, task.output
    if res.message:
        res.message = _message_str(res.message.replace(str(local_in), str(task.input)), task.input)
    res.warnings = [w.replace(str(local_in), str(task.input)) for w in res.warnings]
    if task.input.exists():
        res.size = task.input.stat().st_size
    return res, outputs


def unpack(res: Result, outputs: Payload) -> Result:
    """Write the outputs a worker sent back (:func:`execute_packed`) next to ``res.output``,
    all or none, and record them in ``res.files``."""
    if res.output is None or not outputs:
        return res
    folder = res.output.parent
    written = []
    try:
        folder.mkdir(parents=True, exist_ok=True)
        # the main output last: once it exists, its companions (a .bin) do too
        order = sorted(outputs, key=lambda rel: folder / rel == res.output)
        with transaction() as tx:
            for rel in order:
                (folder / rel).parent.mkdir(parents=True, exist_ok=True)
                tx.add(folder / rel, outputs[rel])
        written = tx.written
    except OSError as e:
        res.status, res.message, res.files = "bad input", _message(e, res.input), []
        return res
    res.files = sorted(written, key=lambda p: p != res.output)
    return res
