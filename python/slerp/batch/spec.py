"""Each operation's options, declared once: an :class:`Option` says an option's name, how the
command line spells it and what it takes, its default and how its value is checked; a
:class:`Spec` is an operation's options. From it come the command's click options
(:mod:`slerp.cli.common`), the check :func:`slerp.batch.run` makes before any file is read
(:meth:`Spec.check`) and the keyword arguments of the library call the operation makes
(:meth:`Spec.call`) — so adding an option is one edit, and the one-file command and a folder
run cannot take different options.

>>> spec = Spec((Option("fps", "--fps", "Samples per second.", kind="number", required=True,
...                     check=positive),))
>>> spec.check({"fps": 30})
{'fps': 30.0}
>>> for spelling in ("python", "cli"):
...     try:
...         spec.check({"fps": -1}, spelling)
...     except InvalidArgumentError as e:
...         print(e)
fps must be a positive number, got -1
--fps must be a positive number, got -1
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Literal

from slerp.errors import InvalidArgumentError
from slerp.tolerance import Tolerance, parse_tolerance

__all__ = [
    "Option",
    "Spec",
    "Spelling",
    "boolean",
    "choice",
    "joint_tolerances",
    "length",
    "name_list",
    "optional",
    "positive",
    "text",
    "tolerance",
]

#: How messages name an option: as a Python keyword (``fps``) or a command-line flag
#: (``--fps``).
Spelling = Literal["python", "cli"]

#: ``check(value, label) -> value``: the value checked (and normalised); an error names the
#: option by ``label`` (as the caller spells it).
Check = Callable[[Any, str], Any]

Kind = Literal["text", "number", "choice", "switch", "flag"]


@dataclasses.dataclass(frozen=True)
class Option:
    """One option of an operation.

    Attributes
    ----------
    name : str
        Its keyword (``slerp.batch.run(..., bvh_unit=...)``) and, unless ``passed`` is false,
        the keyword of the library call.
    flag : str
        How the command line spells it (``"--bvh-unit"``; a switch ``"--refit/--no-refit"``).
    help : str
        The command line's help text.
    default : object
        The value when it is not given (the library call's own default).
    check : callable, optional
        ``check(value, label) -> value`` (see :data:`Check`); the module's helpers
        (:func:`positive`, :func:`choice`, ...) make the common ones.
    kind : {"text", "number", "choice", "switch", "flag"}
        What the command line takes: a word, a number, one of ``choices``, a ``--x/--no-x``
        switch, or a flag with no value.
    choices : tuple of str
        The values of a ``"choice"``.
    multiple : bool
        Repeatable on the command line (the value is a tuple).
    required : bool
        Must be given (no default).
    metavar : str, optional
        The value's name in the help.
    show_default : bool
        Show the default in the help.
    param : str, optional
        click's name of the parameter, where it is not ``name`` (``--out-format`` is
        ``out_format`` for click, ``format`` for the call).
    units : tuple of str
        The units its value may end with: a value given as a bare number with one of these
        as the next word (``--tolerance 1 cm``) is a typo the command line points out.
    passed : bool
        Given to the library call; false for what the operation uses itself (a report).
    writes : bool
        Its value is a path the operation writes (planned with the output, never over an
        input).
    """

    name: str
    flag: str
    help: str
    default: Any = None
    check: Check | None = None
    kind: Kind = "text"
    choices: tuple[str, ...] = ()
    multiple: bool = False
    required: bool = False
    metavar: str | None = None
    show_default: bool = False
    param: str | None = None
    units: tuple[str, ...] = ()
    passed: bool = True
    writes: bool = False

    @property
    def key(self) -> str:
        """click's parameter name."""
        return self.param or self.name

    def label(self, spelling: Spelling = "python") -> str:
        """The option as messages name it: ``bvh_unit`` or ``--bvh-unit``."""
        return self.flag.split("/")[0] if spelling == "cli" else self.name


@dataclasses.dataclass(frozen=True)
class Spec:
    """An operation's options (:class:`Option`), each declared once."""

    options: tuple[Option, ...] = ()

    def __post_init__(self) -> None:
        names = [o.name for o in self.options]
        if len(set(names)) != len(names):
            raise ValueError(f"an option is declared twice: {names}")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.options)

    def check(self, given: Mapping[str, Any], spelling: Spelling = "python") -> dict[str, Any]:
        """Every option's value, checked and normalised, defaults filled in.

        Raises
        ------
        InvalidArgumentError
            An option it does not have, a required one missing, a bad value: the message
            names the option as ``spelling`` writes it.
        TypeError
            A value of the wrong type (from the option's check).
        """
        unknown = [k for k in given if k not in self.names]
        if unknown:
            raise InvalidArgumentError(
                f"unexpected keyword argument {unknown[0]!r}; the options are "
                f"{', '.join(self.names) or 'none'}"
            )
        out: dict[str, Any] = {}
        for o in self.options:
            if o.name not in given or (o.required and given[o.name] is None):
                if o.required:
                    raise InvalidArgumentError(f"{o.label(spelling)} is required")
                value = o.default
            else:
                value = given[o.name]
            out[o.name] = o.check(value, o.label(spelling)) if o.check is not None else value
        return out

    def call(self, options: Mapping[str, Any]) -> dict[str, Any]:
        """The keyword arguments of the library call: the options it takes."""
        return {o.name: options[o.name] for o in self.options if o.passed}

    def writes(self, options: Mapping[str, Any]) -> list[Any]:
        """The paths given to options that name a file the operation writes."""
        return [options[o.name] for o in self.options if o.writes and options.get(o.name)]


# --- checks --------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class optional:  # noqa: N801 - used as a function: optional(positive)
    """``check``, with ``None`` allowed (and kept). (Checks are module-level functions or
    small objects like this one, so that a task and its operation can go to a worker.)"""

    check: Check

    def __call__(self, value: Any, label: str) -> Any:
        return None if value is None else self.check(value, label)


def positive(value: Any, label: str) -> float:
    """A positive finite number, as a float."""
    real = not isinstance(value, bool) and isinstance(value, numbers.Real)
    if not (real and math.isfinite(value) and value > 0):
        raise InvalidArgumentError(f"{label} must be a positive number, got {value!r}")
    return float(value)


def filter_bits(value: Any, label: str) -> int:
    """The bits per component of meshopt's quaternion filter: an integer in 4..16 (a float
    of such a value, as the command line parses numbers, is taken)."""
    real = not isinstance(value, bool) and isinstance(value, numbers.Real)
    if not (real and math.isfinite(value) and float(value).is_integer() and 4 <= value <= 16):
        raise InvalidArgumentError(f"{label} must be an integer in 4..16, got {value!r}")
    return int(value)


def boolean(value: Any, label: str) -> bool:
    """``True`` or ``False``."""
    if not isinstance(value, bool):
        raise InvalidArgumentError(f"{label} must be True or False, got {value!r}")
    return value


def text(value: Any, label: str) -> str:
    """A string."""
    if not isinstance(value, str):
        raise InvalidArgumentError(f"{label} must be a string, got {value!r}")
    return value


@dataclasses.dataclass(frozen=True)
class choice:  # noqa: N801 - used as a function: choice(SAMPLE_BY)
    """One of ``choices``."""

    choices: tuple[str, ...]

    def __init__(self, choices: Sequence[str]) -> None:
        object.__setattr__(self, "choices", tuple(choices))

    def __call__(self, value: Any, label: str) -> Any:
        if not isinstance(value, str) or value not in self.choices:
            raise InvalidArgumentError(
                f"{label} must be one of {', '.join(self.choices)}, got {value!r}"
            )
        return value


def name_list(value: Any, label: str) -> list[str] | None:
    """Names or globs: a string, or a sequence of them (``None`` or empty: all)."""
    items = [value] if isinstance(value, str) else value
    if items is None:
        return None
    if not isinstance(items, Sequence) or not all(isinstance(v, str) for v in items):
        raise InvalidArgumentError(f"{label} must be names (strings), got {value!r}")
    return list(items) or None


def split_names(value: Any, label: str) -> list[str] | None:
    """Names or globs, each string also split at commas (``--joints 'Hips,Left*'``)."""
    items = name_list(value, label)
    if items is None:
        return None
    return [w.strip() for v in items for w in v.split(",") if w.strip()] or None


def tolerance(value: Any, label: str) -> Tolerance:
    """A tolerance of either kind (:func:`slerp.parse_tolerance`)."""
    return parse_tolerance(value, name=label)


def angle(value: Any, label: str) -> Tolerance:
    """An angle tolerance."""
    return parse_tolerance(value, kind="angle", name=label)


def length(value: Any, label: str) -> Tolerance:
    """A length tolerance."""
    return parse_tolerance(value, kind="length", name=label)


def joint_tolerances(value: Any, label: str) -> dict[str, Tolerance] | None:
    """Per-joint lengths: a mapping of joint names to lengths, or ``NAME=LENGTH`` strings
    (the command line's ``--joint Head=5mm``, repeatable); ``None`` or empty: none."""
    if value is None:
        return None
    if isinstance(value, Mapping):
        pairs = list(value.items())
    elif isinstance(value, (list, tuple)):
        pairs = []
        for item in value:
            name, sep, v = str(item).rpartition("=") if isinstance(item, str) else ("", "", "")
            if not sep or not name:
                raise InvalidArgumentError(f"{label} {item!r}: give NAME=LENGTH, e.g. Head=5mm")
            pairs.append((name, v))
    else:
        raise InvalidArgumentError(
            f"{label} must map joint names to lengths (or be NAME=LENGTH strings), got {value!r}"
        )
    out: dict[str, Tolerance] = {}
    for name, v in pairs:
        if not isinstance(name, str):
            raise InvalidArgumentError(f"{label}: a joint name must be a string, got {name!r}")
        out[name] = parse_tolerance(v, kind="length", name=f"{label} {name}")
    return out or None


@dataclasses.dataclass(frozen=True)
class relabel:  # noqa: N801 - used as a function: relabel(metres_per_bvh_unit, "bvh_unit")
    """A library validator ``check(value)`` whose messages begin with ``keyword``, with the
    option's label instead; the value is kept as given."""

    check: Callable[[Any], Any]
    keyword: str

    def __call__(self, value: Any, label: str) -> Any:
        try:
            self.check(value)
        except InvalidArgumentError as e:
            msg = str(e)
            if msg.startswith(self.keyword):
                msg = label + msg[len(self.keyword) :]
            raise InvalidArgumentError(msg) from None
        return value
