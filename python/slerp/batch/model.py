"""The batch runner's model: an :class:`Operation` (what is done to one file), the
:class:`Outcome` it returns, the :class:`Task` the runner sends to a worker and the
:class:`Result` it gets back, and the :class:`Totals` of a run."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, NamedTuple

if TYPE_CHECKING:
    from slerp.batch.spec import Spec
    from slerp.io.formats import Format

__all__ = [
    "STATUSES",
    "ErrorUnit",
    "Operation",
    "Outcome",
    "Result",
    "Status",
    "Task",
    "Totals",
    "exit_code",
    "totals",
]

#: What became of one file: done; skipped (``resume``: its output is newer than it); not
#: readable or not processable as asked (a :class:`~slerp.errors.SlerpError`, an
#: :class:`OSError`, a missing extra); or a bug (any other exception, or a lost worker).
Status = Literal["ok", "skipped", "bad input", "internal error"]
STATUSES: tuple[Status, ...] = ("ok", "skipped", "bad input", "internal error")
#: The unit of an operation's largest error: radians (an angle) or metres (a length).
ErrorUnit = Literal["rad", "m"]


@dataclasses.dataclass
class Outcome:
    """What an operation's ``apply`` returns for one file.

    Attributes
    ----------
    files : list of Path
        The files written (empty for an operation that only reads).
    keys_before, keys_after : int or None
        Keys of the tracks worked on, before and after.
    max_error : float or None
        The largest error where the operation measures one, in ``max_error_unit``.
    details : dict
        JSON-ready values: what the one-file command's ``--json`` tells.
    value : object
        The operation's own report (e.g. a :class:`slerp.keyframes.DocumentSummary`); it
        travels back from the worker, so it should be small and picklable.
    max_error_unit : {"rad", "m"}
        The unit of ``max_error``: an angle (radians) or a length (metres).
    """

    files: list[Path] = dataclasses.field(default_factory=list)
    keys_before: int | None = None
    keys_after: int | None = None
    max_error: float | None = None
    details: dict[str, Any] = dataclasses.field(default_factory=dict)
    value: Any = None
    max_error_unit: ErrorUnit = "rad"


def _same_suffix(src: Path, options: Mapping[str, Any]) -> str:
    from slerp.io import extension_of

    fmt = options.get("format")
    return src.suffix if fmt is None else extension_of(str(fmt))


@dataclasses.dataclass(frozen=True)
class Operation:
    """A per-file operation the runner can run: ``apply(doc, out, **options)`` gets the
    :class:`~slerp.io.Document` read from one input and the path of its output (``None``
    for an operation that does not write), and returns an :class:`Outcome`.

    Attributes
    ----------
    name : str
        Its name (``"resample"``).
    apply : callable
        A module-level function (workers import it by name). An operation that writes also
        gets ``in_place=`` (whether it may write over its input).
    writes : bool
        Whether it writes one output per input (then the runner needs an output folder).
    check : callable, optional
        ``check(options) -> options``: validates (and normalises) the options once, before
        any file is read; raises :class:`~slerp.errors.InvalidArgumentError`. (An operation
        with a ``spec`` is checked by it first.)
    suffix : callable, optional
        ``suffix(input, options) -> str``: the extension of an input's output (default: the
        extension of the format ``options["format"]`` names, else the input's own).
    spec : Spec, optional
        Its options (:class:`~slerp.batch.spec.Spec`): checked, defaults filled in, before any
        file is read; without one the options are those ``apply`` takes.
    in_place : bool
        Whether it may write over its input when asked (``in_place=True``).
    refuses : callable, optional
        ``refuses(format, options) -> str | None``: why it cannot write the format
        (a :class:`slerp.io.formats.Format` row) whatever the document, or None. A folder run
        asks it once per output format, before any file is read, and refuses the run once,
        naming the formats it takes (see :func:`slerp.batch.plan`).

    ``apply`` may also take ``progress``: ``progress(done, total)``, called as the work on
    one file goes on, when the file runs here (a one-file command's progress bar).
    """

    name: str
    apply: Callable[..., Outcome]
    writes: bool = True
    check: Callable[[dict[str, Any]], dict[str, Any]] | None = None
    suffix: Callable[[Path, Mapping[str, Any]], str] = _same_suffix
    spec: Spec | None = None
    in_place: bool = True
    refuses: Callable[[Format, Mapping[str, Any]], str | None] | None = None


@dataclasses.dataclass(frozen=True)
class Task:
    """One file's work, as sent to a worker."""

    index: int
    input: Path
    output: Path | None
    operation: Operation
    options: Mapping[str, Any]
    input_format: str | None = None
    #: how its messages name options: ``"python"`` keywords or ``"cli"`` flags
    spelling: Literal["python", "cli"] = "python"


@dataclasses.dataclass
class Result:
    """What became of one input file.

    Attributes
    ----------
    input : Path
    status : {"ok", "skipped", "bad input", "internal error"}
    output : Path or None
        The output planned for it (``None`` for an operation that does not write).
    message : str or None
        Why it is not ``"ok"``, in one line naming the file (``"skipped"``: up to date).
    reason : str or None
        The same, as the error itself said it (``message`` adds the file's name where the
        error did not give it).
    files : list of Path
        The files written.
    keys_before, keys_after : int or None
    max_error : float or None
        Where the operation measures an error, in ``max_error_unit``.
    max_error_unit : {"rad", "m"}
        Radians (an angle) or metres (a length).
    frames : int
        Frames of the input (its longest track's keys), for the progress rate.
    size : int
        Bytes of the input file.
    seconds : float
        Time the worker spent on it.
    warnings : list of str
        The :class:`~slerp.io.FormatWarning` messages of reading and writing it.
    details : dict
        The operation's JSON-ready report (:attr:`Outcome.details`).
    value : object
        The operation's own report (:attr:`Outcome.value`).
    """

    input: Path
    status: Status
    output: Path | None = None
    message: str | None = None
    files: list[Path] = dataclasses.field(default_factory=list)
    keys_before: int | None = None
    keys_after: int | None = None
    max_error: float | None = None
    frames: int = 0
    size: int = 0
    seconds: float = 0.0
    warnings: list[str] = dataclasses.field(default_factory=list)
    details: dict[str, Any] = dataclasses.field(default_factory=dict)
    value: Any = dataclasses.field(default=None, repr=False)
    reason: str | None = None
    max_error_unit: ErrorUnit = "rad"

    @property
    def ok(self) -> bool:
        """Whether the file was done (or was already up to date)."""
        return self.status in ("ok", "skipped")

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready values (``--json``)."""
        return {
            "input": str(self.input),
            "status": self.status,
            "message": self.message,
            "output": None if self.output is None else str(self.output),
            "files": [str(p) for p in self.files],
            "keys_before": self.keys_before,
            "keys_after": self.keys_after,
            f"max_error_{self.max_error_unit}": self.max_error,
            "frames": self.frames,
            "bytes": self.size,
            "seconds": self.seconds,
            "warnings": list(self.warnings),
            "details": self.details,
        }


class Totals(NamedTuple):
    """The sums of a run (:func:`totals`)."""

    files: int
    ok: int
    skipped: int
    bad_input: int
    internal_error: int
    keys_before: int
    keys_after: int
    max_error: float | None
    frames: int
    size: int
    max_error_unit: ErrorUnit = "rad"

    def as_dict(self) -> dict[str, Any]:
        d = self._asdict()
        d[f"max_error_{d.pop('max_error_unit')}"] = d.pop("max_error")
        d["bytes"] = d.pop("size")
        return d


def totals(results: Sequence[Result]) -> Totals:
    """Counts by status, keys before and after, the largest error (of the unit of the
    first file done that measured one), frames and bytes of the files done.

    >>> from pathlib import Path
    >>> from slerp.batch import Result, totals
    >>> rs = [Result(Path("a.bvh"), "ok", keys_before=10, keys_after=4, max_error=0.01),
    ...       Result(Path("b.bvh"), "bad input", message="b.bvh: truncated")]
    >>> t = totals(rs)
    >>> (t.files, t.ok, t.bad_input, t.keys_before, t.keys_after, t.max_error)
    (2, 1, 1, 10, 4, 0.01)
    """
    done = [r for r in results if r.status == "ok"]
    measured = [r for r in done if r.max_error is not None]
    unit: ErrorUnit = measured[0].max_error_unit if measured else "rad"
    errs = [r.max_error for r in measured if r.max_error is not None and r.max_error_unit == unit]
    return Totals(
        len(results),
        len(done),
        sum(r.status == "skipped" for r in results),
        sum(r.status == "bad input" for r in results),
        sum(r.status == "internal error" for r in results),
        sum(r.keys_before or 0 for r in done),
        sum(r.keys_after or 0 for r in done),
        max(errs) if errs else None,
        sum(r.frames for r in done),
        sum(r.size for r in done),
        unit,
    )


def exit_code(results: Sequence[Result]) -> int:
    """The command line's exit code for a run: 2 if any file hit an internal error, else 1
    if any was bad input, else 0.

    >>> from pathlib import Path
    >>> from slerp.batch import Result, exit_code
    >>> exit_code([Result(Path("a"), "ok"), Result(Path("b"), "bad input")])
    1
    """
    statuses = {r.status for r in results}
    if "internal error" in statuses:
        return 2
    return 1 if "bad input" in statuses else 0
