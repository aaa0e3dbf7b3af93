"""What every command shares: the group, the options, errors and exit codes, progress, output,
and the file commands: their click options, derived from the options each operation declares
once (:mod:`slerp.batch.spec`, :func:`file_command`), and their one path — one file through
:func:`slerp.batch.run_file`, or many through :func:`slerp.batch.run` (:func:`run_command`).

Exit codes: 0 success; 1 bad input (a file that is not what its format says, a file that
cannot be read or written, a bad option, an output refused because it would land on an input
or another output — with a one-line ``slerp: error: <what and where>`` on stderr); 2 an
internal error (a bug: please report it). With many inputs — files, folders (recursive,
``--glob``) and ``-`` (paths on stdin, one a line) — :func:`slerp.batch.run` does them with
``--jobs`` processes or on a Dask cluster (``--scheduler``), with one progress bar on a
terminal and a summary table at the end; ``-o`` then names an output folder; one bad file
never stops the others, each warning names its file, and the exit code is 2 if any file hit
an internal error, else 1 if any was bad input. One file prints the command's own summary,
made from the same :class:`slerp.batch.Result`. Progress bars (rich, on stderr) appear only
on work that runs past about a second, only on a terminal, and never with ``--quiet`` (which
also silences warnings) or ``--json``, which prints a machine-readable summary on stdout.
"""

from __future__ import annotations

import functools
import json
import math
import os
import re
import sys
import threading
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar

import click

import slerp.batch
from slerp.batch import Option, Result, Spec
from slerp.errors import SlerpError
from slerp.extras import MissingExtraError
from slerp.io import EXTENSIONS, FORMATS, FormatWarning, expand
from slerp.io.many import READABLE
from slerp.options import SEND

CONTEXT = {"help_option_names": ["-h", "--help"], "max_content_width": 100}

F = TypeVar("F", bound=Callable[..., Any])


def _usage_is_bad_input(e: click.UsageError) -> None:
    if not isinstance(e, click.exceptions.NoArgsIsHelpError):
        e.exit_code = 1  # type: ignore[misc]  # click reads it from the instance


class Group(click.Group):
    """A group whose usage errors (bad options) exit with 1, bad input, not click's 2."""

    def make_context(self, *args: Any, **kwargs: Any) -> click.Context:
        try:
            return super().make_context(*args, **kwargs)
        except click.UsageError as e:
            _usage_is_bad_input(e)
            raise

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except click.UsageError as e:
            _usage_is_bad_input(e)
            raise


class Fail(Exception):
    """A bad request found by a command itself: exits with ``code`` and the message."""

    def __init__(self, msg: str, code: int = 1) -> None:
        super().__init__(msg)
        self.code = code


def one_line(s: Any) -> str:
    """``s`` with every run of white space (newlines included) made one space."""
    return " ".join(str(s).split())


def printable(s: Any) -> str:
    """``s`` with every character that is not printable (a newline, a tab, an escape, ...)
    written as its Python escape, so that a name cannot break a line or a table.

    >>> printable("Hips\\nLeft"), printable("b_Hip_01")
    ('Hips\\\\nLeft', 'b_Hip_01')
    """
    text = str(s)
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _oserror(e: OSError) -> str:
    what = e.strerror or str(e)
    return f"{e.filename}: {what}" if e.filename else what


def guard(fn: F) -> F:
    """Run a command: warnings to stderr, errors to a one-line message and an exit code."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        code, msg = 0, None
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", FormatWarning)
            try:
                fn(*args, **kwargs)
            except (click.exceptions.Exit, click.ClickException, click.Abort):
                raise
            except Fail as e:
                code, msg = e.code, str(e)
            except SlerpError as e:
                code, msg = 1, str(e)
            except MissingExtraError as e:  # an optional dependency a command needs
                code, msg = 1, str(e)
            except OSError as e:
                code, msg = 1, _oserror(e)
            except Exception as e:  # noqa: BLE001 - anything else is a bug: exit 2
                code, msg = 2, f"internal error: {type(e).__name__}: {e}"
        for w in caught:
            if issubclass(w.category, FormatWarning):
                click.echo(f"slerp: warning: {one_line(w.message)}", err=True)
        if code:
            click.echo(f"slerp: error: {one_line(msg or '')}", err=True)
            raise click.exceptions.Exit(code)

    return wrapper  # type: ignore[return-value]


def emit(as_json: bool, quiet: bool, summary: dict[str, Any], lines: list[str]) -> None:
    """The summary as JSON (``--json``), or the text lines unless ``--quiet``."""
    if as_json:
        click.echo(json.dumps(summary, indent=2))
    elif not quiet:
        for ln in lines:
            click.echo(ln)


def deg(x: float) -> str:
    """An angle in radians, printed in degrees."""
    return f"{math.degrees(x):.6g}°"


def files_text(files: list[Path]) -> str:
    return ", ".join(printable(p) for p in files)


# --- numbers on the command line ------------------------------------------------------------------

# ASCII digits only: no "1_000", no digits of other scripts
_NUMBER = re.compile(
    r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?|[-+]?(?:inf|nan)", re.I | re.ASCII
)


def numbers(text: str, n: int, opt: str) -> list[float]:
    """``n`` finite numbers from ``text``, separated by commas or spaces; the error says which
    value is wrong and why."""
    parts = [p for p in text.replace(",", " ").split() if p]
    vals = []
    for i, p in enumerate(parts):
        if not _NUMBER.fullmatch(p):
            raise Fail(
                f"{opt} {text!r}: value {i + 1} ({p!r}) is not a number; expected {n} numbers "
                f"separated by commas"
            )
        v = float(p)
        if not math.isfinite(v):
            raise Fail(f"{opt} {text!r}: value {i + 1} ({p}) is not finite")
        vals.append(v)
    if len(vals) != n:
        raise Fail(f"{opt} {text!r}: expected {n} numbers, got {len(vals)}")
    return vals


class Count(click.ParamType):  # type: ignore[type-arg]  # generic from click 8.2 on
    """A whole number from ``minimum`` to ``maximum`` (``1000`` or ``1e3``); above the limit
    the error names it."""

    name = "integer"

    def __init__(self, minimum: int, maximum: int, unit: str) -> None:
        self.minimum, self.maximum, self.unit = minimum, maximum, unit

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> int:
        if isinstance(value, int) and not isinstance(value, bool):
            v = float(value)
        else:
            text = str(value).strip()
            if not _NUMBER.fullmatch(text):
                self.fail(f"{value!r} is not a whole number", param, ctx)
            v = float(text)
        if not math.isfinite(v) or v != math.floor(v):
            self.fail(f"{value!r} is not a whole number", param, ctx)
        if v < self.minimum:
            self.fail(f"{value} is below {self.minimum}", param, ctx)
        if v > self.maximum:
            self.fail(f"{value} is above the limit of {self.maximum:,} {self.unit}", param, ctx)
        return int(v)


# --- the file commands' options, from the operations' declarations --------------------------


def option(o: Option) -> Callable[[F], F]:
    """The click option of ``o`` (:class:`slerp.batch.Option`)."""
    kw: dict[str, Any] = {"help": o.help, "show_default": o.show_default}
    if o.metavar is not None:
        kw["metavar"] = o.metavar
    if o.kind == "switch":
        return click.option(o.flag, o.key, default=o.default, **kw)
    if o.kind == "flag":
        return click.option(o.flag, o.key, is_flag=True, default=bool(o.default), **kw)
    if o.kind == "number":
        kw["type"] = float
    elif o.kind == "choice":
        kw["type"] = click.Choice(o.choices)
    if o.multiple:
        return click.option(o.flag, o.key, multiple=True, **kw)
    return click.option(o.flag, o.key, default=o.default, required=o.required, **kw)


def _options(specs: Sequence[Spec]) -> list[Option]:
    """Every option of ``specs`` once (the first declaration of a name)."""
    seen: dict[str, Option] = {}
    for spec in specs:
        for o in spec.options:
            seen.setdefault(o.name, o)
    return list(seen.values())


def _reads() -> str:
    return " ".join(READABLE)


format_opt = click.option(
    "--format",
    "in_format",
    type=click.Choice(FORMATS),
    help="Input format (default: from the extension).",
)
output_opt = click.option(
    "-o",
    "--output",
    "out",
    metavar="OUT",
    help="The file to write; with several inputs, a folder or -, the output folder.",
)
in_place_opt = click.option(
    "--in-place", is_flag=True, help="Allow writing over the input (OUT defaults to FILE)."
)
quiet_opt = click.option(
    "-q", "--quiet", is_flag=True, help="No progress bar, no summary text, no warnings."
)
json_opt = click.option("--json", "as_json", is_flag=True, help="Print a JSON summary.")
files_arg = click.argument("files", nargs=-1, required=True, metavar="FILE...")


def batch_options(writes: bool = True) -> list[Callable[[F], F]]:
    """The options of many inputs: --glob, --jobs, --scheduler, --send and, for a command
    that writes, --resume."""
    opts = [
        click.option(
            "--glob",
            "globs",
            multiple=True,
            metavar="PATTERN",
            help=f"File names looked for in folders (default: the readable extensions "
            f"{_reads()}); repeatable. Files named are taken as they are.",
        ),
        click.option(
            "-j",
            "--jobs",
            type=Count(1, 4096, "processes"),
            help="With many inputs: files done in parallel processes (default: the cores).",
        ),
        click.option(
            "--scheduler",
            metavar="tcp://HOST:PORT",
            help="With many inputs: run the files on this Dask scheduler's workers (pip "
            "install 'slerp[dask]'); a single file runs here.",
        ),
        click.option(
            "--send",
            type=click.Choice(SEND),
            default=SEND[0],
            show_default=True,
            help="With --scheduler: the workers share this file system (paths), or get the "
            "inputs' bytes (outputs always come back to be checked and written here).",
        ),
    ]
    if writes:
        opts.append(
            click.option(
                "--resume",
                is_flag=True,
                help="Skip an input whose output exists and is newer than it.",
            )
        )
    return opts


def file_command(*operations: str, in_place: bool = True) -> Callable[[F], F]:
    """The parameters of a file command whose options are those ``operations`` declare
    (:data:`slerp.batch.OPERATIONS`): FILE..., -o, the operations' options, --format,
    --in-place (if ``in_place``), -q, --json, and the options of many inputs."""
    ops = [slerp.batch.OPERATIONS[name] for name in operations]
    writes = any(op.writes for op in ops)
    specs = [op.spec for op in ops if op.spec is not None]
    decorators: list[Callable[[F], F]] = [files_arg]
    if writes:
        decorators.append(output_opt)
    decorators += [option(o) for o in _options(specs)]
    decorators.append(format_opt)
    if writes and in_place:
        decorators.append(in_place_opt)
    decorators += [quiet_opt, json_opt, *batch_options(writes)]

    def decorate(fn: F) -> F:
        for d in reversed(decorators):
            fn = d(fn)
        return fn

    return decorate


def given(o: Option, value: Any) -> str | None:
    """How the command line named ``o`` if it was given a value other than its default,
    else None (a switch by the flag given: ``--no-refit``)."""
    if o.multiple:
        return o.flag if value else None
    if value == o.default:
        return None
    if o.kind == "switch":
        on, off = o.flag.split("/")
        return on if value else off
    return o.flag


def option_values(operation: str, params: dict[str, Any]) -> dict[str, Any]:
    """The options of ``operation`` from the command's click parameters, by name."""
    spec = slerp.batch.OPERATIONS[operation].spec
    assert spec is not None
    return {o.name: params[o.key] for o in spec.options if o.key in params}


_BARE = re.compile(
    r"(?:.*=)?[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?", re.ASCII | re.DOTALL
)


def detached_units(files: Sequence[str], options: Sequence[Option], params: dict[str, Any]) -> None:
    """``--tolerance 1 cm``: the unit, a word of its own, was taken for an input file; say
    so, and what was meant."""
    for o in options:
        if not o.units:
            continue
        values = params.get(o.key)
        for v in values if isinstance(values, tuple) else [values]:
            if not isinstance(v, str) or not _BARE.fullmatch(v.strip()):
                continue
            for f in files:
                if f in o.units and not os.path.lexists(f):
                    raise Fail(
                        f"{o.flag} {v} {f}: a space between the number and its unit makes "
                        f"{f!r} an input file; did you mean {o.flag} {v}{f}?"
                    )


# --- one file or many -----------------------------------------------------------------------

#: ``summary(file, result)`` and ``lines(file, result)``: a one-file command's JSON summary and
#: text, from its :class:`slerp.batch.Result`.
Summary = Callable[[str, Result], dict[str, Any]]
Lines = Callable[[str, Result], list[str]]


def single(files: Sequence[str]) -> str | None:
    """The one file of a one-file run (the command's own behaviour), else None: several
    inputs, a folder, or ``-``."""
    if len(files) == 1 and files[0] != "-" and not Path(files[0]).is_dir():
        return files[0]
    return None


def run_command(
    operation: str,
    params: dict[str, Any],
    summary: Summary,
    lines: Lines,
    *,
    label: str,
    text: Callable[[Result], list[str]] | None = None,
) -> None:
    """A file command: its options (``params``, click's) checked once and run through
    :func:`slerp.batch.run_file` for one file or :func:`slerp.batch.run` for many; then
    the one-file summary (``summary`` / ``lines``) or the folder table, and the exit code."""
    files: tuple[str, ...] = params["files"]
    op = slerp.batch.OPERATIONS[operation]
    assert op.spec is not None
    detached_units(files, op.spec.options, params)
    opts = option_values(operation, params)
    common = {
        "in_place": params.get("in_place", False),
        "input_format": params.get("in_format"),
        "resume": params.get("resume", False),
    }
    quiet, as_json = params["quiet"], params["as_json"]
    file = single(files)
    if file is None:
        run_many(
            operation,
            files,
            params.get("out"),
            quiet=quiet,
            as_json=as_json,
            jobs=params["jobs"],
            globs=params["globs"],
            scheduler=params["scheduler"],
            send=params["send"],
            text=text,
            **common,
            **opts,
        )
        return
    run_one(
        operation, file, params.get("out"), opts, summary, lines, label, quiet, as_json, **common
    )


def run_one(
    operation: str,
    file: str,
    out: str | None,
    opts: dict[str, Any],
    summary: Summary,
    lines: Lines,
    label: str,
    quiet: bool,
    as_json: bool,
    *,
    in_place: bool = False,
    input_format: str | None = None,
    resume: bool = False,
) -> Result:
    """One file through :func:`slerp.batch.run_file`: the progress bar of its work on a
    terminal, then its summary, its warnings and its error (exit 1, or 2 for a bug)."""
    with Activity(f"{label} {printable(file)}", quiet or as_json) as bar:
        r = slerp.batch.run_file(
            operation,
            file,
            out,
            input_format=input_format,
            in_place=in_place,
            resume=resume,
            progress=bar,
            spelling="cli",
            **opts,
        )
    if r.status == "skipped":
        emit(
            as_json,
            quiet,
            {"input": file, "output": out, "skipped": True},
            [f"{printable(out)} is newer than {printable(file)}: skipped"],
        )
    elif r.status == "ok":
        emit(as_json, quiet, summary(file, r), lines(file, r))
    if not quiet:
        for w in r.warnings:
            click.echo(f"slerp: warning: {printable(w)}", err=True)
    if r.status in ("bad input", "internal error"):
        raise Fail(r.reason or r.message or r.status, 2 if r.status == "internal error" else 1)
    return r


class Activity:
    """The progress of one file's work (rich, on stderr): what is done, a spinner, how much
    of it (``done/total`` tracks or clips, when the operation says) and the time so far. It
    appears once the work has run about a second, only on a terminal, never with --quiet or
    --json; call it as ``bar(done, total)``."""

    DELAY = 0.8

    def __init__(self, label: str, quiet: bool) -> None:
        self.label = label
        self.enabled = not quiet and sys.stdout.isatty() and sys.stderr.isatty()
        self.done, self.total = 0, 0
        self.bar: Any = None
        self.task: Any = None
        self._lock = threading.Lock()
        self._timer: threading.Timer | None = None

    def __enter__(self) -> Activity:
        if self.enabled:
            self._timer = threading.Timer(self.DELAY, self.start)
            self._timer.daemon = True
            self._timer.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start(self) -> None:
        """Show the bar now."""
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            SpinnerColumn,
            TextColumn,
            TimeElapsedColumn,
        )

        with self._lock:
            if self.bar is not None or not self.enabled:
                return
            self.bar = Progress(
                SpinnerColumn(),
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                console=Console(stderr=True),
                transient=True,
            )
            total = self.total if self.total > 1 else None
            self.task = self.bar.add_task(self.label, total=total, completed=self.done)
            self.bar.start()

    def __call__(self, done: int, total: int) -> None:
        with self._lock:
            self.done, self.total = done, total
            if self.bar is not None:
                self.bar.update(self.task, completed=done, total=total if total > 1 else None)

    def close(self) -> None:
        if self._timer is not None:
            self._timer.cancel()
        with self._lock:
            self.enabled = False
            if self.bar is not None:
                self.bar.stop()


def read_inputs(files: Sequence[str]) -> list[str]:
    """The inputs, with ``-`` replaced by the paths read from stdin (one a line)."""
    out: list[str] = []
    for f in files:
        if f == "-":
            out += [ln.strip() for ln in sys.stdin if ln.strip()]
        else:
            out.append(f)
    return out


class BatchBar:
    """One progress bar for a run (rich, on stderr): files done of all, files and frames per
    second, the time left. Only when stdout and stderr are terminals, never with --json or
    --quiet."""

    def __init__(self, total: int, label: str, enabled: bool) -> None:
        self.total, self.enabled = total, enabled and total > 0
        self.t0 = time.monotonic()
        self.files = self.frames = 0
        self.bar: Any = None
        if self.enabled:
            from rich.console import Console
            from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

            self.bar = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                TextColumn("{task.completed}/{task.total} files"),
                TextColumn("{task.fields[rate]}"),
                TimeRemainingColumn(),
                console=Console(stderr=True),
            )
            self.task = self.bar.add_task(label, total=total, rate="")
            self.bar.start()

    def __call__(self, res: Result) -> None:
        self.files += 1
        self.frames += res.frames
        if self.bar is None:
            return
        dt = max(time.monotonic() - self.t0, 1e-9)
        rate = f"{self.files / dt:.3g} files/s, {self.frames / dt:,.0f} frames/s"
        self.bar.update(self.task, completed=self.files, rate=rate)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


def _cell(v: Any) -> str:
    return "-" if v is None else str(v)


def cm(metres: float) -> str:
    """A length in metres, printed in centimetres."""
    return f"{metres * 100:.4g} cm"


def error_text(value: float | None, unit: str) -> str:
    """A largest error as the tables print it: degrees for an angle, cm for a length."""
    if value is None:
        return "-"
    return cm(value) if unit == "m" else deg(value)


def batch_table(results: list[Result], seconds: float) -> list[str]:
    """The summary: one row per file (status, keys before and after, largest error, the file
    and its output or message), then the totals."""
    rows = []
    for r in results:
        err = error_text(r.max_error, r.max_error_unit)
        if r.status == "ok" and r.output is not None:
            what = f"{printable(r.input)} -> {printable(r.output)}"
        elif r.status == "ok":
            what = printable(r.input)
        else:
            what = printable(r.message or r.input)
        rows.append((r.status, _cell(r.keys_before), _cell(r.keys_after), err, what))
    head = ("status", "keys before", "keys after", "max error", "file")
    w = [max([len(head[k]), *(len(row[k]) for row in rows)]) for k in range(4)]
    lines = [
        f"{head[0]:<{w[0]}}  {head[1]:>{w[1]}}  {head[2]:>{w[2]}}  {head[3]:>{w[3]}}  {head[4]}"
    ]
    for row in rows:
        lines.append(
            f"{row[0]:<{w[0]}}  {row[1]:>{w[1]}}  {row[2]:>{w[2]}}  {row[3]:>{w[3]}}  {row[4]}"
        )
    t = slerp.batch.totals(results)
    err = (
        ""
        if t.max_error is None
        else f"; largest error {error_text(t.max_error, t.max_error_unit)}"
    )
    rate = f"{t.files / seconds:.3g} files/s" if seconds > 0 and t.files else ""
    lines.append(
        f"total: {t.files} files: {t.ok} ok, {t.skipped} skipped, {t.bad_input} bad input, "
        f"{t.internal_error} internal error; keys {t.keys_before} -> {t.keys_after}{err}; "
        f"{t.size / 1e6:.3g} MB in {seconds:.3g} s" + (f" ({rate})" if rate else "")
    )
    return lines


def _named(message: str, path: Path) -> str:
    return message if str(path) in message else f"{path}: {message}"


def run_many(
    operation: str,
    files: Sequence[str],
    out: str | None,
    *,
    quiet: bool,
    as_json: bool,
    jobs: int | None,
    globs: Sequence[str],
    scheduler: str | None,
    send: str,
    resume: bool = False,
    in_place: bool = False,
    input_format: str | None = None,
    text: Callable[[Result], list[str]] | None = None,
    **opts: Any,
) -> None:
    """Run ``operation`` over many inputs and report: the bar, ``slerp: error:`` lines on
    stderr for the files that failed, their warnings (each naming its file; none with
    ``--quiet``), the table (or ``--json``), the exit code."""
    paths = read_inputs(files)
    glob = list(globs) or None
    if out is not None and not Path(out).is_dir() and Path(out).suffix.lower() in EXTENSIONS:
        raise Fail(
            f"-o {out}: with several inputs, a folder or -, -o names the output folder, and "
            f"{Path(out).name!r} looks like a file name; give a folder (use --out-format for "
            f"the outputs' format)"
        )
    total = len(expand(paths, glob, exclude=slerp.batch.excluded(paths, out)))
    if not total:
        looked = " ".join(glob) if glob else _reads()
        raise Fail(
            f"no input file: {', '.join(printable(p) for p in paths)} hold(s) no file named "
            f"{looked}; give --glob to look for others"
        )
    tty = sys.stdout.isatty() and sys.stderr.isatty()
    bar = BatchBar(total, operation, tty and not (quiet or as_json))
    client = None
    t0 = time.perf_counter()
    try:
        if scheduler:
            from slerp.batch.cluster import connect

            client = connect(scheduler)
        results = slerp.batch.run(
            operation,
            paths,
            out,
            jobs,
            client,
            send=send,
            glob=glob,
            input_format=input_format,
            in_place=in_place,
            resume=resume,
            progress=bar,
            spelling="cli",
            **opts,
        )
    finally:
        bar.close()
        if client is not None:
            client.close()
    seconds = time.perf_counter() - t0
    for r in results:
        if not quiet:
            for w in r.warnings:
                click.echo(f"slerp: warning: {printable(_named(w, r.input))}", err=True)
        if r.status in ("bad input", "internal error"):
            click.echo(f"slerp: error: {printable(r.message)}", err=True)
    if as_json:
        t = slerp.batch.totals(results)
        doc = {
            "operation": operation,
            "files": [_jsonable(r.as_dict()) for r in results],
            "totals": {**_jsonable(t.as_dict()), "seconds": seconds},
        }
        click.echo(json.dumps(doc, indent=2))
    elif not quiet:
        if text is not None:
            for r in results:
                if r.status == "ok":
                    for ln in text(r):
                        click.echo(ln)
        for ln in batch_table(results, seconds):
            click.echo(ln)
    code = slerp.batch.exit_code(results)
    if code:
        raise click.exceptions.Exit(code)


def _jsonable(d: dict[str, Any]) -> dict[str, Any]:
    err = d.get("max_error_rad")
    if err is not None:
        d["max_error_deg"] = math.degrees(err)
    return d
