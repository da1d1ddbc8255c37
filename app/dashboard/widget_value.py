"""A browser's value for a widget, taken the way every folder of the panel takes it: validated,
clamped or refused on the server, and the accepted (or last good) value written back to the widget,
so that no client keeps or spreads a value the server did not take."""

from __future__ import annotations

from .allowed_values import RefusedValue


def take_value(event, good: dict, key: str, validate, refused):
    """(value, shown) for ``event``'s widget value, or None if refused.

    ``validate(raw)`` gives (the value handed over, the value the widget shows) or raises
    ``RefusedValue``; ``good[key]`` is the widget value last accepted (updated here);
    ``refused(event, message)`` tells the client why.
    """
    handle, raw = event.target, event.target.value
    try:
        value, shown = validate(raw)
    except RefusedValue as exc:
        handle.value = good[key]  # the last good value, on every client
        refused(event, str(exc))
        return None
    if not (type(shown) is type(raw) and shown == raw):
        handle.value = shown  # viser does not clamp: correct every client's widget
    good[key] = shown
    return value, shown
