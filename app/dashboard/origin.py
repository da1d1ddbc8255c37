"""Refuse websocket handshakes from other sites (a page elsewhere driving the dashboard, DNS rebinding).

A browser always sends ``Origin``; a page from another site cannot forge it. The dashboard's
websocket takes a handshake only if its ``Host`` header names the bound address (for a wildcard
bind, 0.0.0.0 or ::, one of this machine's interface addresses, localhost, or a name given with
``--allow-host``: a DNS-rebinding page's own name is none of these) and its ``Origin``, when present, is the dashboard's own (``http://`` + Host) or one
given with ``--allow-origin`` (a proxy in front of the dashboard). Clients that send no Origin
(scripts, tests) are not browsers a page could steer, and are let in.

viser has no hook for this; it serves through ``websockets.asyncio.server.serve`` with its own
``process_request`` (the static files). ``checked_serve`` wraps that call, for the moment viser
binds, so the check runs before viser's: the patch is scoped to the construction and serialised.
"""

from __future__ import annotations

import contextlib
import http
import ipaddress
import socket
import threading

import psutil

import websockets.asyncio.server as ws_server
from websockets.datastructures import Headers
from websockets.http11 import Response

_PATCH_LOCK = threading.Lock()
LOOPBACK_NAMES = ("127.0.0.1", "localhost", "[::1]")
WILDCARDS = ("0.0.0.0", "::", "")


class OriginPolicy:
    """Which Host and Origin headers a handshake may carry (``refusal`` says why one is refused)."""

    def __init__(self, host: str, allowed_origins: tuple[str, ...] = (), allowed_hosts: tuple[str, ...] = ()):
        self.host = host
        self.allowed_origins = tuple(o.rstrip("/").lower() for o in allowed_origins)
        self.allowed_hosts = tuple(h.strip().lower() for h in allowed_hosts)
        self.refused = 0

    def _host_names(self) -> tuple[str, ...]:
        """Names the Host header may give."""
        if self.host in WILDCARDS:
            return tuple({*LOOPBACK_NAMES, *interface_names(), *self.allowed_hosts})
        try:
            loopback = ipaddress.ip_address(self.host).is_loopback
        except ValueError:
            loopback = self.host == "localhost"
        name = f"[{self.host}]" if ":" in self.host else self.host
        return tuple({name.lower(), *(LOOPBACK_NAMES if loopback else ()), *self.allowed_hosts})

    def refusal(self, host_header: str | None, origin: str | None, port: int) -> str | None:
        """None if the handshake may proceed, else the reason it may not."""
        host_header = (host_header or "").strip().lower()
        name, _, given_port = host_header.rpartition(":") if not host_header.endswith("]") else (host_header, "", "")
        if not name:
            name, given_port = host_header, ""
        names = self._host_names()
        if name not in names or given_port not in ("", str(port)):
            return f"Host {host_header[:80]!r} does not name the dashboard's address (use --allow-host to allow a name)"
        if origin is None:
            return None
        origin = origin.strip().rstrip("/").lower()
        if origin in self.allowed_origins:
            return None
        if origin in (f"http://{host_header}", f"https://{host_header}"):
            return None
        return f"Origin {origin[:80]!r} is not the dashboard's own (use --allow-origin to allow it)"

    def process_request(self, connection, request):
        """The ``websockets`` hook: a 403 response refuses the handshake."""
        if request.headers.get("Upgrade", "").lower() != "websocket":
            return None
        port = connection.local_address[1] if connection.local_address else 0
        hosts, origins = request.headers.get_all("Host"), request.headers.get_all("Origin")
        if len(hosts) != 1 or len(origins) > 1:
            why = "expected one Host header and at most one Origin header"
        else:
            why = self.refusal(hosts[0], origins[0] if origins else None, port)
        if why is None:
            return None
        self.refused += 1
        return Response(http.HTTPStatus.FORBIDDEN, "Forbidden", Headers({"Content-Type": "text/plain"}),
                        (why + "\n").encode())


def interface_names() -> tuple[str, ...]:
    """This machine's interface addresses as a Host header gives them (IPv6 in brackets)."""
    names = []
    for addresses in psutil.net_if_addrs().values():
        for a in addresses:
            if a.family == socket.AF_INET:
                names.append(a.address)
            elif a.family == socket.AF_INET6:
                names.append(f"[{a.address.split('%', 1)[0].lower()}]")
    return tuple(names)


@contextlib.contextmanager
def checked_serve(policy: OriginPolicy):
    """While open, every ``websockets`` server started runs ``policy`` before its own request hook."""
    original = ws_server.serve

    def serve(handler, *args, process_request=None, **kwargs):
        def chained(connection, request):
            refused = policy.process_request(connection, request)
            if refused is not None or process_request is None:
                return refused
            return process_request(connection, request)

        return original(handler, *args, process_request=chained, **kwargs)

    with _PATCH_LOCK:
        ws_server.serve = serve
        try:
            yield
        finally:
            ws_server.serve = original
