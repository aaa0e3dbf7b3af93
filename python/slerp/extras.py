"""The optional extras of ``pip install 'slerp[...]'``, and a clear error when one is missing.

``pip install slerp`` brings numpy only: enough for ``import slerp`` and :mod:`slerp.io`.
The rest is opt-in:

=========  ===========================  ================================================
extra      brings                       for
=========  ===========================  ================================================
``cli``    click, rich                  the ``slerp`` command (``python -m slerp``)
``report`` matplotlib                   :mod:`slerp.report`, ``slerp demo``, ``slerp report``
``dask``   dask, distributed            running jobs on a Dask cluster
``all``    all of the above
=========  ===========================  ================================================

A feature that needs an extra calls :func:`require` first; when a package is missing it
raises :class:`MissingExtraError` (an :class:`ImportError`) whose message says what to install.

>>> from slerp.extras import require, missing
>>> require("cli")            # click and rich are installed here: nothing happens
>>> missing("cli")
()
>>> require("plot")
Traceback (most recent call last):
    ...
slerp.errors.InvalidArgumentError: extra must be one of 'cli', 'report', 'dask', 'xp' (got 'plot')
"""

from __future__ import annotations

import importlib

from slerp.errors import InvalidArgumentError

#: Each extra and the top-level modules it must make importable.
EXTRAS: dict[str, tuple[str, ...]] = {
    "cli": ("click", "rich"),
    "report": ("matplotlib",),
    "dask": ("dask", "distributed"),
    "xp": ("array_api_compat",),
}

__all__ = ["EXTRAS", "MissingExtraError", "install_hint", "missing", "require"]


def install_hint(extra: str) -> str:
    """The command that installs ``extra``: ``pip install 'slerp[extra]'``.

    >>> install_hint("report")
    "pip install 'slerp[report]'"
    """
    _check(extra)
    return f"pip install 'slerp[{extra}]'"


class MissingExtraError(ImportError):
    """A feature needs packages of an extra that are not installed.

    ``extra`` is the extra's name, ``modules`` the modules that could not be imported; the
    message names the feature, the modules and the ``pip install`` command.
    """

    def __init__(self, extra: str, modules: tuple[str, ...], feature: str | None = None) -> None:
        self.extra = extra
        self.modules = modules
        self.feature = feature
        what = feature or f"the '{extra}' extra"
        names = ", ".join(modules)
        verb = "is" if len(modules) == 1 else "are"
        super().__init__(
            f"{what} needs {names}, which {verb} not installed: {install_hint(extra)}",
            name=modules[0] if modules else None,
        )


def missing(extra: str) -> tuple[str, ...]:
    """The modules of ``extra`` that cannot be imported here (empty: all there).

    A module counts as missing when importing it raises :class:`ImportError` (not installed, or
    installed without something it needs).
    """
    _check(extra)
    out = []
    for name in EXTRAS[extra]:
        try:
            importlib.import_module(name)
        except ImportError:
            out.append(name)
    return tuple(out)


def require(extra: str, feature: str | None = None) -> None:
    """Raise :class:`MissingExtraError` unless every module of ``extra`` imports.

    Parameters
    ----------
    extra : {'cli', 'report', 'dask', 'xp'}
        The extra the caller needs.
    feature : str, optional
        What needs it, for the message (e.g. ``"slerp report"``).

    Raises
    ------
    MissingExtraError
        Some module is missing; the message says ``pip install 'slerp[<extra>]'``.
    InvalidArgumentError
        ``extra`` is not an extra of slerp.
    """
    gone = missing(extra)
    if gone:
        raise MissingExtraError(extra, gone, feature)


def _check(extra: str) -> None:
    if extra not in EXTRAS:
        names = ", ".join(repr(k) for k in EXTRAS)
        raise InvalidArgumentError(f"extra must be one of {names} (got {extra!r})")
