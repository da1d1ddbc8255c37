"""``--scheduler tcp://HOST:PORT``: a sweep's units on a Dask distributed cluster.

The cluster's workers must have l1arm installed (the same version): a unit is sent as a call of
``sweep_run.run_unit`` with its scenarios, and its rows come back. ``distributed`` is imported only
when a scheduler is given.
"""

from __future__ import annotations

import re

from app.errors import UsageError, quoted

_ADDRESS = re.compile(r"^tcp://[A-Za-z0-9.\-]+:[0-9]{1,5}$|^tcp://\[[0-9A-Fa-f:]+\]:[0-9]{1,5}$")
CONNECT_TIMEOUT_S = 10.0


def check_address(address: str) -> str:
    if not _ADDRESS.match(address) or not 1 <= int(address.rsplit(":", 1)[1]) <= 65535:
        raise UsageError(f"--scheduler: expected tcp://HOST:PORT, got {quoted(address)}")
    return address


def connect(address: str):
    """A ``distributed.Client`` on the scheduler at ``address``; a ``UsageError`` if none answers."""
    check_address(address)
    from distributed import Client  # only with --scheduler

    try:
        return Client(address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise UsageError(f"--scheduler {address}: cannot connect ({quoted(str(exc), 120)})") from None


def worker_threads(client) -> int:
    """The cluster's worker threads now (what --json reports as workers)."""
    return sum(client.nthreads().values())
