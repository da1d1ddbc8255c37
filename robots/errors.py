"""Exceptions of the robots package: each names what was expected and what came."""

from __future__ import annotations


class RobotError(ValueError):
    """Base class of the robots package's errors."""


class UnknownRobot(RobotError):
    """A robot name that is not in the catalog."""

    def __init__(self, name: str, known: list[str]):
        self.name = name
        self.known = list(known)
        super().__init__(f"unknown robot {name!r}; the catalog has: {', '.join(self.known)}")


class InvalidRobotEntry(RobotError):
    """A catalog entry with a missing, unknown or malformed field."""

    def __init__(self, robot: str, key: str, message: str):
        self.robot = robot
        self.key = key
        super().__init__(f"robot {robot!r}, key {key!r}: {message}")


class DimensionError(RobotError):
    """A joint vector of the wrong length."""

    def __init__(self, what: str, expected: int, got: int):
        self.what = what
        self.expected = expected
        self.got = got
        super().__init__(f"{what}: expected {expected} values, got {got}")
