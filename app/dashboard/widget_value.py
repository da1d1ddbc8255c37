"""A browser's value for a widget, taken the way every folder of the panel takes it: validated,
clamped or refused on the server, and the accepted (or last good) value written back to the widget,
so that no client keeps or spreads a value the server did not take.

``WidgetValues`` is the one place a folder keeps its widgets' last accepted values: viser's callback
threads take a browser's value and hand it over through the ``Inbox``; the simulation thread writes
the values in force back. Both sides hold one lock, and a value a browser set that the simulation
has not taken yet is not overwritten by an older one in force (it would be lost or, for a moment,
undone on every screen).
"""

from __future__ import annotations

import threading
import time

from .allowed_values import RefusedValue

IN_FLIGHT_S = 5.0  # [s] of wall time a browser's value may wait for its callback (a busy thread pool)


class WidgetValues:
    """The widget values last accepted (key → shown value) of one folder, and their hand-over: an
    accepted value goes to ``inbox`` as ``prefix + key``."""

    def __init__(self, inbox, prefix: str = ""):
        self.good: dict[str, object] = {}
        self._inbox, self._prefix = inbox, prefix
        # reentrant: viser runs a widget's callbacks synchronously when the server assigns its value
        self._lock = threading.RLock()

    def take(self, event, key: str, validate, refused, hand_over=None):
        """A callback's side: (value, shown) for ``event``'s widget value, taken and handed over — put in
        the inbox, or given to ``hand_over(value)`` (a command) — or None: refused, or the server's own
        echo (viser runs a widget's callbacks synchronously when the server assigns its value).

        ``validate(raw)`` gives (the value handed over, the value the widget shows) or raises
        ``RefusedValue``; a refused value writes the last good one back and ``refused(event, message)``
        tells the client why; a corrected one (viser does not clamp) is written back to every client.
        """
        if event.client is None:
            return None
        with self._lock:
            handle, raw = event.target, event.target.value
            try:
                value, shown = validate(raw)
            except RefusedValue as exc:
                handle.value = self.good[key]  # the last good value, on every client
                refused(event, str(exc))
                return None
            if not (type(shown) is type(raw) and shown == raw):
                handle.value = shown
            self.good[key] = shown
            if hand_over is None:
                self._inbox.put(self._prefix + key, value)
            else:
                hand_over(value)
            return value, shown

    def in_force(self, key: str, handle, shown) -> None:
        """The simulation thread's side: ``handle`` shows ``shown``, the value in force, unless a
        browser's newer value is on its way: still in the inbox (the next pass applies it and comes back
        here), or set on the handle with its callback not run yet (``in_flight``)."""
        with self._lock:
            if self._inbox.holds(self._prefix + key):
                return
            keep = self.in_flight(key, handle)
            self.good[key] = shown  # what a refused in-flight value falls back to
            if not keep and handle.value != shown:
                handle.value = shown

    def in_flight(self, key: str, handle, now: float | None = None) -> bool:
        """Whether ``handle`` holds a browser's value its callback has not taken yet: viser stores the
        value on its event loop and runs the callback later on a thread pool, which reads it back from
        the handle, so a write in between would lose it. A value older than ``IN_FLIGHT_S`` whose
        callback never came (its client left at once) no longer counts."""
        now = time.time() if now is None else now
        return handle.value != self.good[key] and now - handle.update_timestamp < IN_FLIGHT_S
