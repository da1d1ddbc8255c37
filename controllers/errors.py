"""Exceptions of the controllers package: each names the parameter, what was expected and what came."""

from __future__ import annotations


class ControllerError(ValueError):
    """Base class of the controllers package's errors."""


class InvalidParameter(ControllerError):
    """A controller, filter or reference parameter outside its allowed range."""

    def __init__(self, name: str, value, expected: str):
        self.name = name
        self.value = value
        self.expected = expected
        super().__init__(f"{name}: expected {expected}, got {value!r}")


def check_positive(name: str, value, allow_zero: bool = False) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InvalidParameter(name, value, "a number") from None
    ok = x >= 0.0 if allow_zero else x > 0.0
    if not (x == x and abs(x) != float("inf") and ok):
        raise InvalidParameter(name, value, "a finite number >= 0" if allow_zero else "a finite number > 0")
    return x
