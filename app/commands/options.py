"""Options and argument types more than one command shares (argparse ``type=`` callables raise
``ArgumentTypeError``: the parser turns it into one line, exit 2)."""

from __future__ import annotations

import argparse
import math

from app.errors import quoted


def _positive(name: str, convert, expected: str):
    def parse(text: str):
        try:
            x = convert(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}: expected {expected}, got {quoted(text)}") from None
        if not (x > 0 and math.isfinite(x)):
            raise argparse.ArgumentTypeError(f"{name}: expected {expected}, got {quoted(text)}")
        return x

    return parse


def positive_float(name: str):
    """A finite number > 0."""
    return _positive(name, float, "a finite number > 0")


def positive_int(name: str):
    """An integer >= 1 (any size: a command caps it where more would not help)."""
    return _positive(name, int, "an integer >= 1")


def add_overrides(parser) -> None:
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario key (repeatable)")


def finite_or_none(x: float) -> float | None:
    return x if math.isfinite(x) else None
