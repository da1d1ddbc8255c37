"""``l1arm dashboard``: serve the interactive dashboard until interrupted."""

from __future__ import annotations

import logging
import time

from app.errors import DashboardArgumentError, quoted
from robots import robot_names

from .margin.map import load_margin_map
from .allowed_values import MODES
from .settings import Settings


def settings_from_args(robot: str | None, scenario: str) -> Settings:
    if robot is not None and robot not in robot_names():
        raise DashboardArgumentError(f"--robot: unknown robot {quoted(robot)}; the catalog has: {', '.join(robot_names())}")
    if scenario not in MODES:
        raise DashboardArgumentError(f"--scenario: expected one of {' | '.join(MODES)}, got {quoted(scenario)}")
    return Settings(mode=scenario, robot=robot or "paper-arm")


def serve(robot: str | None, scenario: str, host: str, port: int, test_mode: bool = False,
          allowed_origins: tuple[str, ...] = (), margin_map: str | None = None,
          allowed_hosts: tuple[str, ...] = ()) -> int:
    if not 0 < port < 65536:
        raise DashboardArgumentError(f"--port: expected 1..65535, got {port}")
    for origin in allowed_origins:
        if not origin.startswith(("http://", "https://")):
            raise DashboardArgumentError(f"--allow-origin: expected http://HOST[:PORT] or https://..., got {quoted(origin)}")
    settings = settings_from_args(robot, scenario)
    the_map = None if margin_map is None else load_margin_map(margin_map)  # before the server: a bad DIR is one line
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    from .app import DashboardApp

    app = DashboardApp(settings, host=host, port=port, test_mode=test_mode, allowed_origins=allowed_origins,
                       margin_map=the_map, allowed_hosts=allowed_hosts).start()
    moved = "" if app.port == port else f" (port {port} was busy)"
    print(f"l1arm dashboard: serving {app.url}{moved} — Ctrl-C to stop", flush=True)
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        app.stop()
    return 0
