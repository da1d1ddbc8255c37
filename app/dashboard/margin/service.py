"""MarginService: the live delay margin, computed in a low-priority background process.

At most one search runs, in a daemon "spawn" process (``worker.work``), so the live
simulation keeps its thread and core. ``request(settings)`` is called whenever settings are
applied: if the margin's key (``job.margin_key``) changed, the running search is
terminated at once and a new one starts after ``debounce_s`` without another change (dragging a
slider starts one search, not twenty). A result is shown only if its key is still the current
one; a worker that raises or dies is "failed (reason)", the server carries on. The last
``CACHE_SIZE`` results are kept, so going back to earlier settings shows their margin at once.

The service's own thread starts, polls and reaps the process, and calls ``on_change(state)``
on every change of state and every ``refresh_s`` (the label says how long ago it was computed).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import multiprocessing
import os
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass
from typing import Callable

from app.errors import AppError

from .job import MarginJob
from .worker import first_line, lower_priority, search, work, worker_niceness
from ..settings import Settings

log = logging.getLogger("l1arm.dashboard.margin")

DEBOUNCE_S = 0.5  # [s] a changed setting must stay this long before a search starts
POLL_S = 0.05  # [s] the service thread's period
REFRESH_S = 1.0  # [s] on_change is called at least this often
CACHE_SIZE = 16  # results kept by key
JOIN_S = 2.0  # [s] to wait for a terminated worker before killing it
STATUSES = ("idle", "computing", "done", "failed")


@dataclass(frozen=True)
class MarginState:
    """What the label shows: the status, the job it is for, and its outcome."""

    status: str = "idle"
    job: MarginJob | None = None
    bounded_max_s: float = math.nan  # [s] the largest delay found bounded
    unbounded_min_s: float = math.nan  # [s] the smallest found unbounded (inf: none up to the search's end)
    runs: int = 0
    reason: str = ""  # why it failed
    finished_at: float = 0.0  # time.monotonic() when the outcome arrived
    linear_method: str = ""  # "linear" or "floquet" once the horizon-free margin arrived; "" before
    linear_s: float = math.nan  # [s] the horizon-free margin
    linear_rho: float = math.nan  # the ρ it holds
    linear_reason: str = ""  # why there is none (the search still runs)
    started_at: float = 0.0  # time.monotonic() when the computation started (the label shows progress)

    def __post_init__(self):
        if self.status not in STATUSES:
            raise AppError(f"margin status: expected one of {' | '.join(STATUSES)}, got {self.status!r}")
        if self.status != "idle" and self.job is None:
            raise AppError(f"margin status {self.status!r}: expected the job it is for, got none")


@dataclass
class _Running:
    job: MarginJob
    process: multiprocessing.process.BaseProcess
    conn: object  # the parent's end of the pipe
    started_at: float


class MarginService:
    """Explicit state: ``state`` (shown), the job wanted next, the one running, the results cache."""

    def __init__(self, on_change: Callable[[MarginState], None], job_for: Callable[[Settings], MarginJob] = None,
                 debounce_s: float = DEBOUNCE_S, refresh_s: float = REFRESH_S, search_fn=search):
        if not (math.isfinite(debounce_s) and debounce_s >= 0 and math.isfinite(refresh_s) and refresh_s > 0):
            raise AppError(f"margin service: expected debounce >= 0 and refresh > 0 s, got {debounce_s!r}, {refresh_s!r}")
        self._on_change = on_change
        self._job_for = job_for or MarginJob.for_settings
        self.debounce_s, self.refresh_s = float(debounce_s), float(refresh_s)
        self._search_fn = search_fn
        self._ctx = multiprocessing.get_context("spawn")
        self._lock = threading.RLock()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.state = MarginState()
        self._current: MarginJob | None = None  # the job of the settings in force
        self._due = math.inf  # time.monotonic() at which the current job may start
        self._running: _Running | None = None
        self._dying: list = []  # terminated processes not yet reaped
        self._cache: OrderedDict[tuple, MarginState] = OrderedDict()
        self.started = self.cancelled = self.discarded = 0  # counts, for tests and the log
        self._last_call = 0.0

    # -- life cycle ----------------------------------------------------------------------
    def start(self) -> "MarginService":
        self._thread = threading.Thread(target=self._run, name="l1arm-margin", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        with self._lock:
            self._cancel()
            self._reap(block=True)

    @property
    def current_job(self) -> MarginJob | None:
        """The job of the settings in force (the only one whose outcome is shown)."""
        with self._lock:
            return self._current

    @property
    def running_process(self):
        """The worker process of the search running now, or None."""
        with self._lock:
            return None if self._running is None else self._running.process

    # -- the simulation thread's side ------------------------------------------------------
    def request(self, settings: Settings) -> None:
        """The settings in force; a new margin key cancels the running search and schedules one."""
        job = self._job_for(settings)
        with self._lock:
            if self._current is not None and job.key == self._current.key:
                return
            self._current = job
            cached = self._cache.get(job.key)
            self._cancel()  # the running search was for the old key (it always is the current job's)
            if cached is not None:
                self._cache.move_to_end(job.key)
                self._due = math.inf
                self._show(MarginState(**{**cached.__dict__, "job": job}))
                return
            self._due = time.monotonic() + self.debounce_s
            self._show(MarginState("computing", job))
        self._wake.set()

    # -- the service thread ---------------------------------------------------------------------
    def _run(self) -> None:
        while not self._stop.is_set():
            self._wake.wait(POLL_S)
            self._wake.clear()
            try:
                with self._lock:
                    due = self._tick(time.monotonic())
                if due is not None:
                    self._start(due)
            except Exception as exc:  # noqa: BLE001 - the margin fails, the dashboard carries on
                log.exception("margin service raised")
                with self._lock:  # the running job is always the current one: a change cancels it
                    if self._current is not None:
                        self._show(MarginState("failed", self._current, reason=first_line(exc)))
                    self._due = math.inf

    def _tick(self, now: float) -> MarginJob | None:
        """Collect, refresh; the job whose debounce has passed, if no search runs."""
        self._reap(block=False)
        if self._running is not None:
            self._collect(now)
        if now - self._last_call >= self.refresh_s:
            self._show(self.state)
        if self._running is None and self._current is not None and now >= self._due:
            self._due = math.inf
            return self._current
        return None

    def _start(self, job: MarginJob) -> None:
        """Build the job's scenario outside the lock (its YAML takes milliseconds: the simulation thread's
        ``request`` must not wait on it), then launch it if it is still the one wanted."""
        try:
            scenario = job.scenario()
        except Exception as exc:  # noqa: BLE001 - e.g. settings the scenario refuses: shown, not raised
            with self._lock:
                if self._current is job:
                    self._show(MarginState("failed", job, reason=first_line(exc)))
            return
        with self._lock:
            if self._current is job and self._running is None:
                self._launch(job, scenario, time.monotonic())

    def _launch(self, job: MarginJob, scenario, now: float) -> None:
        parent, child = self._ctx.Pipe(duplex=False)
        niceness = worker_niceness()
        process = self._ctx.Process(target=work, name="l1arm-margin-worker", daemon=True,
                                    args=(child, scenario, job.horizon_s, job.resolution_s, job.high_s, niceness,
                                          self._search_fn, job.linear, os.getpid()))
        process.start()
        lower_priority(process.pid, niceness)  # before its interpreter imports anything (a second of CPU)
        child.close()
        self._running = _Running(job, process, parent, now)
        self._show(MarginState("computing", job, started_at=now))
        self.started += 1
        log.info("margin: search %d started (pid %s)", self.started, process.pid)

    def _collect(self, now: float) -> None:
        run = self._running
        if run.conn.poll():
            try:
                message = run.conn.recv()
            except (EOFError, OSError):
                message = ("failed", f"the worker exited with code {run.process.exitcode} before answering")
            if message[0] in ("linear", "linear-failed"):  # the horizon-free value; the search goes on
                head = self.state if self.state.job is run.job else MarginState("computing", run.job)
                if message[0] == "linear":
                    head = dataclasses.replace(head, linear_method=message[1], linear_s=message[2],
                                               linear_rho=message[3])
                else:
                    head = dataclasses.replace(head, linear_reason=str(message[1]))
                if self._current is not None and run.job.key == self._current.key:
                    self._show(head)
                return
        elif not run.process.is_alive():
            message = ("failed", f"the worker exited with code {run.process.exitcode} before answering")
        else:
            return
        self._running = None
        self._dying.append(run.process)
        run.conn.close()
        lin = {k: getattr(self.state, k) for k in ("linear_method", "linear_s", "linear_rho", "linear_reason",
                                                   "started_at")} if self.state.job is run.job else {}
        if message[0] == "ok":
            state = MarginState("done", run.job, message[1], message[2], message[3], finished_at=now, **lin)
            self._cache[run.job.key] = state
            while len(self._cache) > CACHE_SIZE:
                self._cache.popitem(last=False)
        else:
            state = MarginState("failed", run.job, reason=str(message[1]), finished_at=now, **lin)
        if self._current is not None and run.job.key == self._current.key:
            self._show(state)
        else:
            self.discarded += 1  # for settings no longer in force: never shown

    def _cancel(self) -> None:
        run, self._running = self._running, None
        if run is not None:
            run.process.terminate()
            run.conn.close()
            self._dying.append(run.process)
            self.cancelled += 1

    def _reap(self, block: bool) -> None:
        alive = []
        for p in self._dying:
            p.join(JOIN_S if block else 0)
            if p.is_alive() and block:
                p.kill()
                p.join(JOIN_S)
            if p.is_alive():
                alive.append(p)
        self._dying = alive

    def _show(self, state: MarginState) -> None:
        self.state = state
        self._last_call = time.monotonic()
        self._on_change(state)
