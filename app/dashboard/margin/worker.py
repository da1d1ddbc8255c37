"""The margin worker: the body of the low-priority child process that runs one critical-delay search.

It runs in a "spawn" process (a fresh interpreter: nothing of the server's threads or sockets) at
low priority (``worker_niceness``: the server's niceness + 10), so the live simulation keeps its
core: the server lowers the child's priority the moment it starts (``lower_priority``), before the
child's interpreter imports anything, and the child sets the same value again itself. It sends
messages back: first, when the job asks for it, the horizon-free margin (``linear_margin``: linearized at a
static hold, Floquet along a periodic reference) as ("linear", method, margin, ρ) or ("linear-failed", reason),
within seconds; then the simulated search, the background cross-check, as ("ok", bounded_max, unbounded_min,
runs) or ("failed", reason). It imports no viser.
"""

from __future__ import annotations

import os
import signal

from app.analysis.experiments import DelaySearchArgs, find_critical_delay
from app.analysis.linear_margin.margin import compute_margin
from app.analysis.parent_guard import die_with_parent

NICE = 10  # added to the server's niceness (lower priority)
MAX_NICENESS = 19  # Linux's lowest priority


def worker_niceness() -> int:
    """The niceness the worker runs at: this process's + NICE (at most MAX_NICENESS)."""
    return min(MAX_NICENESS, os.getpriority(os.PRIO_PROCESS, 0) + NICE)


def lower_priority(pid: int, niceness: int) -> None:
    """Set process ``pid``'s niceness (0: this process); a process that has already exited is left alone."""
    try:
        os.setpriority(os.PRIO_PROCESS, pid, niceness)
    except ProcessLookupError:
        pass


def first_line(exc: BaseException) -> str:
    """An error as one line for the label: its type and the first line of its message, at most 200 characters."""
    return (f"{type(exc).__name__}: {exc}".strip().splitlines() or ["error"])[0][:200]


def search(scenario, horizon_s: float, resolution_s: float, high_s: float):
    """The dashboard's search: the one `l1arm critical-delay` runs."""
    return find_critical_delay(scenario, DelaySearchArgs(horizon_s, resolution_s, high_s))


def linear(scenario):
    """The horizon-free margin: ("linear", method, margin [s], ρ)."""
    r = compute_margin(scenario, "auto")
    return ("linear", r.method, float(r.margin), float(r.rho))


def work(conn, scenario, horizon_s: float, resolution_s: float, high_s: float, niceness: int,
         search_fn=search, with_linear: bool = False, parent_pid: int | None = None) -> None:
    """The child's entry point: the linear margin (if asked), the search; send each outcome, close.
    A raised error is sent as a reason. With ``parent_pid`` (the server's) the child ends when the
    server does, however it ends."""
    if parent_pid is not None:
        die_with_parent(parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole process group: the server stops us
    lower_priority(0, niceness)  # the server did already; the same value again is allowed
    if with_linear:
        try:
            conn.send(linear(scenario))
        except Exception as exc:  # noqa: BLE001 - shown as "linearized: n/a (...)"; the search goes on
            conn.send(("linear-failed", first_line(exc)))
    try:
        found = search_fn(scenario, horizon_s, resolution_s, high_s)
        message = ("ok", float(found.bounded_max), float(found.unbounded_min), int(found.runs))
    except Exception as exc:  # noqa: BLE001 - sent to the dashboard, which says "margin: failed (...)"
        message = ("failed", first_line(exc))
    conn.send(message)
    conn.close()
