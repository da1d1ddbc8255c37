"""Calls run in spawned worker processes that end with their parent (``parent_guard``), results handed
to the parent as each finishes: what a local sweep (``sweep_run.execute``) and the report's margin jobs
(``app.commands.reproduce_margins_runs``) both run on."""

from __future__ import annotations

import multiprocessing
import os
import signal
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Callable

from .parent_guard import die_with_parent


def run_in_processes(calls: list[tuple[Callable, tuple]], workers: int, on_done: Callable[[int, object], None]) -> None:
    """Each ``(function, args)`` of ``calls`` on ``min(workers, len(calls))`` spawned processes;
    ``on_done(index, result)`` in this process as each finishes (in any order). On any error — a
    failing call, Ctrl-C, SIGTERM, a dead worker (``BrokenProcessPool``) — nothing queued starts, the
    running calls are stopped, and the error is raised here."""
    pool = ProcessPoolExecutor(max(1, min(workers, len(calls))), mp_context=multiprocessing.get_context("spawn"),
                               initializer=worker_init, initargs=(os.getpid(),))
    try:
        pending = {pool.submit(fn, *args): i for i, (fn, args) in enumerate(calls)}
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                on_done(pending.pop(future), future.result())
    except BaseException:
        stop_workers(pool)
        raise
    pool.shutdown()


def worker_init(parent_pid: int) -> None:
    """In a worker: Ctrl-C is the parent's to handle (it stops the workers and keeps what finished), and
    the worker ends with its parent, however the parent ends (``die_with_parent``)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent_pid)


def stop_workers(pool: ProcessPoolExecutor) -> None:
    """End the pool's running calls now and shut it down."""
    # concurrent.futures has no public way to stop a running call before Python 3.14's
    # terminate_workers(); the pool's own processes are ended by their handles, then it is shut down
    for process in list(getattr(pool, "_processes", {}).values()):
        process.terminate()
    pool.shutdown(wait=True, cancel_futures=True)
