"""DashboardApp: a viser server, the panel and scene, and the simulation thread that drives them."""

from __future__ import annotations

import viser

from .inbox import Inbox
from .loop import SimulationLoop
from .panel import Panel
from .params import Settings
from .scene import SceneView


class _View:
    """What the simulation thread publishes to (runs on the simulation thread)."""

    def __init__(self, app: "DashboardApp"):
        self.app = app

    def robot_changed(self, sim, settings) -> None:
        app = self.app
        app.scene.set_robot(sim.robot, settings.mode, sim.ee_position)
        app.panel.build_plots(sim.robot.nv)
        app.panel.attached.value = True

    def draw(self, snap) -> None:
        self.app.scene.draw(snap)

    def plot(self, buf, settings) -> None:
        self.app.panel.plot(buf, settings)

    def status(self, text: str) -> None:
        self.app.panel.set_status(text)

    def notify(self, title: str, body: str, error: bool = False) -> None:
        self.app.notifications.append((title, body))
        for client in self.app.server.get_clients().values():
            client.add_notification(title, body, auto_close_seconds=None if error else 4.0,
                                    color="red" if error else "blue")

    def settings_applied(self, settings) -> None:
        self.app.panel.settings_applied(settings)


class DashboardApp:
    def __init__(self, settings: Settings | None = None, host: str = "127.0.0.1", port: int = 8080,
                 test_mode: bool = False):
        self.settings = settings or Settings()
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.host = host
        self.notifications: list[tuple[str, str]] = []
        self.server.gui.configure_theme(control_width="large", titlebar_content=None, show_share_button=False)
        self.server.scene.set_up_direction("+z")
        if test_mode:
            self.server.scene.configure_environment_map(None)
            self.server.scene.configure_default_lights(True, cast_shadow=False)
        self.inbox = Inbox()
        self.panel = Panel(self.server, self.inbox, self.settings)
        self.scene = SceneView(self.server, self.inbox)
        self.loop = SimulationLoop(self.settings, self.inbox, _View(self))

        @self.server.on_client_connect
        def _(client) -> None:
            paper = self.loop.settings.robot == "paper-arm"
            client.camera.position = (0.55, -0.55, 0.4) if paper else (1.4, -1.4, 1.0)
            client.camera.look_at = (0.0, 0.0, 0.1) if paper else (0.0, 0.0, 0.3)

    @property
    def port(self) -> int:
        return self.server.get_port()

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

    def start(self) -> "DashboardApp":
        self.loop.start()
        return self

    def stop(self) -> None:
        self.loop.stop()
        self.server.stop()
