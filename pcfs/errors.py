"""The `pcfs` exception tree.

Every error raised on purpose by this package derives from :class:`PcfsError`, so a caller
(the command line, the walking stack) can catch the package's errors without catching
programming mistakes.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable

__all__ = [
    "InvalidParameterError",
    "OutputPathError",
    "PcfsError",
    "UnknownControllerError",
    "check_at_most",
    "check_finite",
    "check_non_negative",
    "check_positive",
    "check_seed",
]


class PcfsError(Exception):
    """Base class of the errors raised by :mod:`pcfs`."""


class InvalidParameterError(PcfsError, ValueError):
    """A parameter has a value outside its valid range.

    Attributes:
        name: Name of the parameter, with its unit (e.g. ``"stiffness [N/m]"``).
        value: The offending value.
        requirement: What the value should satisfy (e.g. ``"> 0"``).
    """

    def __init__(self, name: str, value: object, requirement: str) -> None:
        self.name = name
        self.value = value
        self.requirement = requirement
        super().__init__(f"invalid {name}: {value!r} (must be {requirement})")

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:
        # Rebuilt from the constructor's arguments, not from ``args`` (the message), so
        # that the error comes back whole from a worker process.
        return type(self), (self.name, self.value, self.requirement)


class OutputPathError(PcfsError, ValueError):
    """An output file or folder that cannot be written where it was asked for.

    Attributes:
        option: The command-line option (or argument) that named it (e.g. ``"--plot"``).
        path: The path as given.
        reason: Why it cannot be written.
    """

    def __init__(self, option: str, path: object, reason: str) -> None:
        self.option = option
        self.path = path
        self.reason = reason
        super().__init__(f"{option} {path}: {reason}")

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:
        return type(self), (self.option, self.path, self.reason)


class UnknownControllerError(PcfsError, KeyError):
    """A controller name that is not registered; the message lists the known names."""

    def __init__(self, name: str, known: Iterable[str]) -> None:
        self.name = name
        self.known = tuple(sorted(known))
        super().__init__(name)

    def __reduce__(self) -> tuple[type, tuple[object, ...]]:
        return type(self), (self.name, self.known)

    def __str__(self) -> str:
        return f"unknown controller {self.name!r} (known: {', '.join(self.known)})"


def check_finite(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise :class:`InvalidParameterError` if not finite."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InvalidParameterError(name, value, "a real number") from None
    if not math.isfinite(value):
        raise InvalidParameterError(name, value, "finite")
    return value


def check_positive(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise if it is not finite and > 0."""
    value = check_finite(name, value)
    if value <= 0.0:
        raise InvalidParameterError(name, value, "> 0")
    return value


def check_non_negative(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise if it is not finite and >= 0."""
    value = check_finite(name, value)
    if value < 0.0:
        raise InvalidParameterError(name, value, ">= 0")
    return value


def check_at_most(name: str, value: float, limit: float) -> float:
    """Return ``value``, or raise if it is over ``limit`` (an upper bound of a range)."""
    if value > limit:
        raise InvalidParameterError(name, value, f"<= {limit:g}")
    return value


def check_seed(name: str, value: object) -> int:
    """Return ``value`` as an int, or raise if it is not an integer >= 0 (a random seed)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise InvalidParameterError(name, value, "an integer >= 0")
    return int(value)
