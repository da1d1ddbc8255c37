"""Whether the dashboard can listen on a host: a one-line error instead of viser's endless retries."""

from __future__ import annotations

import errno
import socket

from app.errors import DashboardArgumentError, quoted

RESOLVE_TIMEOUT_S = 3.0


def check_bindable(host: str, port: int) -> None:
    """Raise ``DashboardArgumentError`` if ``host`` cannot be bound (unknown name, not an address of
    this machine). A busy port is not an error here: viser moves to the next free one and the
    dashboard reports the port it really serves."""
    if not 0 < port < 65536:
        raise DashboardArgumentError(f"--port: expected 1..65535, got {port}")
    old = socket.getdefaulttimeout()
    socket.setdefaulttimeout(RESOLVE_TIMEOUT_S)
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except (socket.gaierror, UnicodeError, OSError) as exc:
        raise DashboardArgumentError(f"--host: cannot resolve {quoted(host)} ({exc})") from None
    finally:
        socket.setdefaulttimeout(old)
    family, kind, proto, _, addr = infos[0]
    with socket.socket(family, kind, proto) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(addr)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                return
            raise DashboardArgumentError(f"--host: cannot listen on {quoted(host)} ({exc.strerror})") from None
