"""A headless viser websocket client: what ``l1arm bench`` (dashboard section) and the tests connect
with instead of a browser.

Frames: two little-endian uint64 sizes, zstd-compressed msgpack {"messages": [...]}, raw buffers.
The client first sends a ViewerCameraMessage, or the server stores values but skips callbacks.
Only viser's own dependencies (websockets, msgspec, zstandard) are used.
"""

from __future__ import annotations

import socket
import time

import msgspec
import viser
import zstandard
from websockets.sync.client import connect

from app.errors import AppError

from .load_deadline import LoadScaledDeadline


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port free on ``host`` now (the OS's choice)."""
    with socket.socket() as s:
        s.bind((host, 0))
        return s.getsockname()[1]


class ProbeClient:
    """One websocket connection to a dashboard; keeps every message it received (``messages``)."""

    def __init__(self, port: int, origin: str | None = None, host: str = "127.0.0.1", **connect_args):
        # No keepalive pings from the probe: on a starved machine a pong can take longer than websockets'
        # 20 s default and the client would close a healthy connection (1011); the server pings on its own.
        connect_args = {"ping_interval": None, "open_timeout": 10, **connect_args}
        self.ws = connect(f"ws://{host}:{port}", subprotocols=["viser-v" + viser.__version__], max_size=None,
                          origin=origin, **connect_args)
        self._dctx = zstandard.ZstdDecompressor()
        self.messages: list[dict] = []
        self.bytes_received = 0  # [B] on the wire (compressed frames)
        self.send({"type": "ViewerCameraMessage", "wxyz": (1.0, 0.0, 0.0, 0.0), "position": (0.5, -0.5, 0.4),
                   "fov": 1.0, "near": 0.01, "far": 100.0, "image_height": 800, "image_width": 1280,
                   "look_at": (0.0, 0.0, 0.1), "up_direction": (0.0, 0.0, 1.0)})

    def send(self, message: dict) -> None:
        self.ws.send(msgspec.msgpack.encode(message))

    def _decode(self, raw: bytes) -> list[dict]:
        inner = int.from_bytes(raw[0:8], "little")
        comp = int.from_bytes(raw[8:16], "little")
        payload = self._dctx.decompress(raw[16:16 + comp], max_output_size=inner)
        return msgspec.msgpack.decode(payload)["messages"]

    def pump(self, seconds: float, keep: bool = True) -> list[dict]:
        """Receive for ``seconds``; return the messages received in that time (kept unless ``keep`` is False)."""
        got = []
        end = time.monotonic() + seconds
        while True:
            left = end - time.monotonic()
            if left <= 0:
                break
            try:
                raw = self.ws.recv(timeout=left)
            except TimeoutError:
                break
            if isinstance(raw, bytes):
                self.bytes_received += len(raw)
                got += self._decode(raw)
        if keep:
            self.messages += got
        return got

    def until(self, predicate, timeout: float = 10.0) -> dict:
        """The first message (kept or new) for which ``predicate`` holds, waiting ``timeout`` s of expected CPU
        (a LoadScaledDeadline: longer in wall time on a busy machine); AppError when none comes."""
        deadline = LoadScaledDeadline(timeout)
        for m in self.messages:
            if predicate(m):
                return m
        while not deadline.expired():
            for m in self.pump(0.2):
                if predicate(m):
                    return m
        raise AppError(f"probe client: expected a matching message within {timeout:g} s of CPU "
                       f"({deadline.wall_s:.0f} s wall on this machine's load), got none")

    def gui_uuid(self, label: str) -> str:
        m = self.until(lambda m: m.get("type", "").startswith("Gui") and m.get("props", {}).get("label") == label)
        return m["uuid"]

    def gui_uuid_any(self, *labels: str) -> str:
        m = self.until(lambda m: m.get("type", "").startswith("Gui") and m.get("props", {}).get("label") in labels)
        return m["uuid"]

    def set_gui(self, label: str, value) -> None:
        self.send({"type": "GuiUpdateMessage", "uuid": self.gui_uuid(label), "updates": {"value": value}})

    def click(self, label: str) -> None:
        self.send({"type": "GuiUpdateMessage", "uuid": self.gui_uuid(label), "updates": {"value": True}})

    def close(self) -> None:
        self.ws.close()
