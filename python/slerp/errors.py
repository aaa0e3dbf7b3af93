"""Exceptions raised by slerp.

Every exception for bad input derives from :class:`SlerpError`, which is a :class:`ValueError`.
Each carries three attributes:

``arg``
    the name of the argument at fault (``"q0"``, ``"t"``, ...);
``index``
    the numpy index (a tuple) of the first offending item of that argument, or ``None``;
``detail``
    the message without its location.

Wrong *types* (a string where numbers are expected, a complex array) raise :class:`TypeError`.
"""

from slerp._core import (
    DegenerateError,
    InvalidArgumentError,
    NonFiniteError,
    NotUnitError,
    SlerpError,
    TimesError,
)

__all__ = [
    "DegenerateError",
    "InvalidArgumentError",
    "NonFiniteError",
    "NotUnitError",
    "SlerpError",
    "TimesError",
]
