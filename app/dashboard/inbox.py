"""The hand-over between viser's callback threads and the simulation thread.

Callbacks only ``put`` validated values and ``command`` names; the simulation thread ``take``s
them between steps. The last value written wins.
"""

from __future__ import annotations

import threading


class Inbox:
    def __init__(self):
        self._lock = threading.Lock()
        self._values: dict[str, object] = {}
        self._commands: list[str] = []
        self.wake = threading.Event()

    def put(self, key: str, value) -> None:
        with self._lock:
            self._values[key] = value
        self.wake.set()

    def command(self, name: str) -> None:
        with self._lock:
            self._commands.append(name)
        self.wake.set()

    def holds(self, key: str) -> bool:
        """Whether a value for ``key`` waits to be taken."""
        with self._lock:
            return key in self._values

    def take(self) -> tuple[dict[str, object], list[str]]:
        with self._lock:
            values, commands = self._values, self._commands
            self._values, self._commands = {}, []
        return values, commands
