"""Exceptions of the app package: every error a user's input can cause is an ``AppError``.

The CLI catches ``AppError`` alone and prints its first line (exit 2); the dashboard shows it in
a notification. Messages quote at most ``MAX_QUOTED`` characters of any value a user gave.
"""

from __future__ import annotations

MAX_QUOTED = 80


def quoted(value, limit: int = MAX_QUOTED) -> str:
    """``repr(value)`` cut to ``limit`` characters (an untrusted value never floods a message)."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


class AppError(ValueError):
    """Base class of every app error (scenario, CLI, dashboard arguments, strict YAML)."""


class ScenarioError(AppError):
    """A scenario file or override with an unknown, missing or malformed key.

    ``source`` is the file (or "--set"), ``key`` the dotted key.
    """

    def __init__(self, source: str, key: str, message: str):
        self.source = source
        self.key = key
        self.message = message
        super().__init__(f"{source}: key {quoted(key)}: {message}")


class UnknownScenario(AppError):
    def __init__(self, name: str, known: list[str]):
        self.name = name
        self.known = known
        super().__init__(f"unknown scenario {quoted(name)}: give a YAML path or one of: {', '.join(known)}")


class UsageError(AppError):
    """A command-line argument outside what is allowed."""


class DashboardArgumentError(AppError):
    """A ``l1arm dashboard`` argument outside what is allowed (robot, scenario, host, port)."""


class RunTooLarge(AppError):
    """A run whose steps or recorded trajectory would exceed the memory budget, named by key."""
