"""WidgetValues: the hand-over of a browser's widget values between viser's callback threads and the
simulation thread (app/dashboard/widget_value.py), in the interleavings viser allows: viser stores a
browser's value on the handle first and runs the callback later on a thread pool."""

import time
from types import SimpleNamespace

import pytest

from app.dashboard.allowed_values import RefusedValue, clamp
from app.dashboard.inbox import Inbox
from app.dashboard.widget_value import IN_FLIGHT_S, WidgetValues


class Handle:
    """A viser input handle's two attributes WidgetValues reads: its value and when it was set."""

    def __init__(self, value):
        self._value, self.update_timestamp, self.writes = value, 0.0, []

    @property
    def value(self):
        return self._value

    @value.setter
    def value(self, v):
        self._value, self.update_timestamp = v, time.time()
        self.writes.append(v)

    def from_browser(self, v, age_s: float = 0.0):
        """What viser does on its event loop before any callback: store the value, stamp the time."""
        self._value, self.update_timestamp = v, time.time() - age_s


def _values(key="k_d", value=5.0, prefix=""):
    inbox = Inbox()
    values = WidgetValues(inbox, prefix)
    values.good[key] = value
    return inbox, values, Handle(value)


def _take(values, handle, key="k_d", refusals=None):
    event = SimpleNamespace(target=handle, client=object())
    return values.take(event, key, lambda raw: (clamp(key, raw),) * 2,
                       lambda ev, msg: (refusals if refusals is not None else []).append(msg))


def test_a_value_in_force_is_written_when_no_browser_value_waits():
    """With nothing on its way, the simulation thread's value in force reaches the widget."""
    inbox, values, handle = _values()
    values.in_force("k_d", handle, 8.0)
    assert handle.value == 8.0 and values.good["k_d"] == 8.0 and handle.writes == [8.0]


def test_a_browser_value_set_before_its_callback_runs_is_not_overwritten():
    """Viser stored the browser's 8 on the handle; the simulation thread applies an older 5 before the
    callback runs: the handle keeps 8, and the callback then hands 8 over (the lost update of stop 25)."""
    inbox, values, handle = _values()
    handle.from_browser(8.0)
    values.in_force("k_d", handle, 5.0)
    assert handle.value == 8.0 and handle.writes == []
    assert _take(values, handle) == (8.0, 8.0)
    assert inbox.take()[0] == {"k_d": 8.0}


def test_a_value_waiting_in_the_inbox_is_not_undone_on_screen():
    """Taken and handed over but not applied yet: an apply of the older value in between leaves the
    widget and the last accepted value on the browser's value; the next apply writes what is in force."""
    inbox, values, handle = _values(prefix="ghost.")
    handle.from_browser(8.0)
    _take(values, handle)
    assert inbox.holds("ghost.k_d")
    values.in_force("k_d", handle, 5.0)
    assert handle.value == 8.0 and values.good["k_d"] == 8.0
    inbox.take()
    values.in_force("k_d", handle, 8.0)
    assert handle.value == 8.0 and handle.writes == []


def test_a_refused_value_in_flight_falls_back_to_the_value_in_force():
    """A browser's value the callback refuses, with an apply between its arrival and its callback: the
    widget is written back to the value the simulation put in force meanwhile, not the one before."""
    inbox, values, handle = _values()
    handle.from_browser("eight")
    values.in_force("k_d", handle, 6.0)
    refusals = []
    assert _take(values, handle, refusals=refusals) is None
    assert handle.value == 6.0 and len(refusals) == 1 and not inbox.holds("k_d")


def test_a_value_whose_callback_never_came_stops_counting_after_its_time():
    """A browser value older than IN_FLIGHT_S that no callback took (its client left) is no longer in
    flight: the value in force is written over it."""
    inbox, values, handle = _values()
    handle.from_browser(8.0, age_s=IN_FLIGHT_S + 1.0)
    assert not values.in_flight("k_d", handle)
    values.in_force("k_d", handle, 5.0)
    assert handle.value == 5.0
    handle.from_browser(9.0)
    assert values.in_flight("k_d", handle)
    assert not values.in_flight("k_d", handle, now=time.time() + IN_FLIGHT_S + 1.0)


def test_take_refuses_without_handing_over():
    """A refused value (NaN: the range refuses it) writes the last good one back and puts nothing in the inbox."""
    inbox, values, handle = _values()
    with pytest.raises(RefusedValue):
        clamp("k_d", float("nan"))
    handle.from_browser(float("nan"))
    assert _take(values, handle) is None and handle.value == 5.0 and inbox.take()[0] == {}


def test_the_servers_own_echo_is_not_taken():
    """viser runs the callbacks when the server assigns a value (event.client None): nothing is handed
    over and the last accepted value stays."""
    inbox, values, handle = _values()
    handle.value = 8.0
    event = SimpleNamespace(target=handle, client=None)
    assert values.take(event, "k_d", lambda raw: (clamp("k_d", raw),) * 2, lambda ev, msg: None) is None
    assert values.good["k_d"] == 5.0 and not inbox.holds("k_d")


def test_a_command_widget_hands_over_to_its_command_and_is_kept_in_flight_too():
    """The rewind slider's value goes to its command, not the inbox, and the value the simulation thread
    writes back (the instant shown) does not overwrite a browser's value before its callback ran."""
    inbox, values, handle = _values("rewind", 0.0)
    handle.from_browser(-2.0)
    values.in_force("rewind", handle, 0.0)  # a publish while paused, before the callback
    sent = []
    event = SimpleNamespace(target=handle, client=object())
    assert values.take(event, "rewind", lambda raw: (float(raw),) * 2, lambda ev, msg: None,
                       hand_over=sent.append) == (-2.0, -2.0)
    assert sent == [-2.0] and inbox.take()[0] == {}
