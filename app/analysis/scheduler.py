"""``--scheduler tcp://HOST:PORT``: a sweep's units on a Dask distributed cluster.

The cluster's workers must have l1arm installed (the same version): a unit is sent as a call of
``sweep_run.run_unit`` with its scenarios, and its rows come back. ``distributed`` is imported only
when a scheduler is given. Nothing waits without bound: before the client connects, a probe
opens the address (``CONNECT_TIMEOUT_S``) and waits ``HANDSHAKE_TIMEOUT_S`` for the greeting a
Dask scheduler sends first (a length-prefixed message), so an address that accepts and never
answers, or answers something else (an HTTP server), is one line naming it. A cluster that has
no worker for ``WORKER_WAIT_S`` (``--wait-for-workers``) ends the sweep with a message; the
finished units are kept.
"""

from __future__ import annotations

import re
import socket
import struct
import time

from app.errors import AppError, UsageError, quoted

_ADDRESS = re.compile(r"^tcp://[A-Za-z0-9.\-]+:[0-9]{1,5}$|^tcp://\[[0-9A-Fa-f:]+\]:[0-9]{1,5}$")
CONNECT_TIMEOUT_S = 10.0  # [s] to open the TCP connection
HANDSHAKE_TIMEOUT_S = 10.0  # [s] for the scheduler's first message
MAX_GREETING_BYTES = 1 << 20  # a Dask handshake is a few hundred bytes
WORKER_WAIT_S = 120.0  # [s] a cluster without workers is waited for this long
POLL_S = 1.0  # [s]


class NoWorkers(AppError):
    def __init__(self, address: str, waited: float):
        super().__init__(f"--scheduler {address}: the cluster has had no workers for {waited:.0f} s; gave up "
                         "(--wait-for-workers S waits longer); the finished batches are kept: --resume continues")


def check_address(address: str) -> str:
    if not _ADDRESS.match(address) or not 1 <= int(address.rsplit(":", 1)[1]) <= 65535:
        raise UsageError(f"--scheduler: expected tcp://HOST:PORT, got {quoted(address)}")
    return address


def probe(address: str) -> None:
    """Open ``address`` and read the scheduler's greeting; a ``UsageError`` naming it if it is not one."""
    host, port = address.removeprefix("tcp://").rsplit(":", 1)
    host = host.strip("[]")
    try:
        sock = socket.create_connection((host, int(port)), timeout=CONNECT_TIMEOUT_S)
    except OSError as exc:
        raise UsageError(f"--scheduler {address}: cannot connect ({exc.strerror or exc})") from None
    try:
        sock.settimeout(HANDSHAKE_TIMEOUT_S)
        head = b""
        while len(head) < 8:
            chunk = sock.recv(8 - len(head))
            if not chunk:
                raise UsageError(f"--scheduler {address}: closed the connection without answering "
                                 "(not a Dask scheduler?)")
            head += chunk
    except (socket.timeout, TimeoutError):
        raise UsageError(f"--scheduler {address}: accepted the connection but sent no Dask greeting within "
                         f"{HANDSHAKE_TIMEOUT_S:g} s (not a Dask scheduler?)") from None
    except OSError as exc:
        raise UsageError(f"--scheduler {address}: {exc.strerror or exc}") from None
    finally:
        sock.close()
    (size,) = struct.unpack("<Q", head)
    if not 0 < size <= MAX_GREETING_BYTES:
        raise UsageError(f"--scheduler {address}: answered, but not as a Dask scheduler does (its first bytes "
                         f"{quoted(head)} are not a Dask message)")


def connect(address: str):
    """A ``distributed.Client`` on the scheduler at ``address``; a ``UsageError`` if none answers."""
    check_address(address)
    probe(address)
    from distributed import Client  # only with --scheduler

    try:
        return Client(address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise UsageError(f"--scheduler {address}: cannot connect ({quoted(str(exc), 120)})") from None


def worker_threads(client) -> int:
    """The cluster's worker threads now (what --json reports as workers)."""
    return sum(client.nthreads().values())


def run_on_cluster(client, calls, on_done, on_wait, wait_s: float | None = None) -> None:
    """Submit each (function, args) of ``calls``; ``on_done(result)`` as each finishes. While the cluster
    has no worker, ``on_wait(message)``; after ``wait_s`` [s] (``WORKER_WAIT_S``) of that, ``NoWorkers``."""
    wait_s = WORKER_WAIT_S if wait_s is None else wait_s
    pending = {client.submit(fn, *args, pure=False) for fn, args in calls}
    idle_since = None
    try:
        while pending:
            done = {f for f in pending if f.done()}
            if not done:
                time.sleep(POLL_S)
            for future in done:
                pending.discard(future)
                on_done(future.result())
            if done or client.nthreads():
                idle_since = None
                continue
            idle_since = time.monotonic() if idle_since is None else idle_since
            idle = time.monotonic() - idle_since
            on_wait(f"the cluster has no workers (for {idle:.0f} s; giving up after {wait_s:g} s)")
            if idle >= wait_s:
                raise NoWorkers(client.scheduler.address, idle)
    finally:
        client.cancel(list(pending))
