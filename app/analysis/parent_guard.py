"""A child process that ends with its parent, however the parent ends (SIGTERM, SIGKILL, a crash).

``die_with_parent(parent_pid)`` is called first thing in a child (a sweep's pool worker, the
dashboard's margin worker). On Linux the kernel sends the child SIGKILL when its parent ends
(``prctl(PR_SET_PDEATHSIG)``, through ctypes); everywhere, a daemon thread also checks every
``POLL_S`` whether the parent is still ``parent_pid`` (an orphan is re-parented: to init,
launchd or a sub-reaper) and ends the process when it is not. Nothing a child writes is lost:
the parent writes every file.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time

POLL_S = 0.5  # [s] between the watcher's checks
PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def _kernel_guard() -> bool:
    """Ask Linux to SIGKILL this process when its parent thread ends; whether it was set."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):  # no libc symbol: the watcher thread alone
        return False


def _watch(parent_pid: int) -> None:
    while os.getppid() == parent_pid:
        time.sleep(POLL_S)
    os._exit(1)  # the parent is gone: nothing to hand the results to


def die_with_parent(parent_pid: int) -> None:
    """End this process when ``parent_pid`` (its parent) ends; at once if it has already."""
    _kernel_guard()
    if os.getppid() != parent_pid:  # it died before the guard was set
        os._exit(1)
    threading.Thread(target=_watch, args=(parent_pid,), name="l1arm-parent-watch", daemon=True).start()
