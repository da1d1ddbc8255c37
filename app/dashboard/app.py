"""DashboardApp: a viser server, the panel, plots and scene, and the simulation thread that drives them."""

from __future__ import annotations

import gc
import time

import viser

from app.config import load_scenario

from .address import check_bindable
from .export import saved_scenario, scenario_yaml
from .inbox import Inbox
from .loop import SimulationLoop
from .margin.service import MarginService
from .margin.view import MarginView
from .margin.map import MarginMap
from .margin.map_view import MarginMapView
from .origin import OriginPolicy, checked_serve
from .panel import WINDOW_LABELS, Panel
from .allowed_values import MODE_LABELS, flag
from .settings import Settings
from .plot_buffer import points_for
from .plots import PlotsView
from .running_rms import rms_text
from .scene import SceneView
from .viser_internals import install_strict_checkboxes

CONTROL_WIDTH_PX = 310
PLOTS_WIDTH_PX = 440
PLOTS_LABEL = "Live"  # the plots' folder ("Live — loading ur5…" while a robot or task loads)


def _set_content(handle, text: str) -> None:
    if handle.content != text:
        handle.content = text


DOWNLOAD_NOTE_S = 3.0  # [s] the "saved" note closes itself after this


def _download(client, filename: str, text: str) -> None:
    """Save ``text`` in the browser's downloads at once (no link left open), with a note that closes itself."""
    client.send_file_download(filename, text.encode(), save_immediately=True)
    client.add_notification("Downloaded", f"{filename} ({len(text.encode()) / 1000:.1f} kB) is in your downloads.",
                            auto_close_seconds=DOWNLOAD_NOTE_S, color="green")


class _View:
    """What the simulation thread publishes to (runs on the simulation thread)."""

    def __init__(self, app: "DashboardApp"):
        self.app = app
        self._halt_notes: list = []
        self._ghost_on = False  # the plots draw the ghost's series

    def loading(self, settings, changed) -> None:
        """A new task or robot is being built (meshes: seconds): the status, the margin label and the
        plots say so at once, not the figures of the run on its way out."""
        what = settings.robot if "robot" in changed else MODE_LABELS[settings.mode]
        app = self.app
        app.panel.set_status([f"loading {what}…", "", ""])
        app.margin_view.hold(f"delay margin: after {what} loads…")
        app.plots_tab.label = f"Live — loading {what}…"

    def robot_changed(self, sim, settings) -> None:
        app = self.app
        if app.scene.robot is not sim.robot:  # framed first: its meshes appear, over seconds, in view
            app.scene.frame(app.server.get_clients().values(), sim.robot)
        app.scene.set_robot(sim.robot, settings.mode, sim.ee_position)
        app.plots.build(sim.robot.nv, self._ghost_on)
        if app.plots_tab.label != PLOTS_LABEL:
            app.plots_tab.label = PLOTS_LABEL

    def draw(self, snap, trail=None) -> None:
        self.app.scene.draw(snap, time.perf_counter(), trail)

    def plot(self, buf, settings, window_s, end=None) -> None:
        ghost = self._ghost_on
        self.app.plots.update(buf.window(window_s, points_for(buf.n, ghost), end), settings.f_cr, settings.v_cr,
                              ghost, window_s)

    def history(self, rewind, paused) -> None:
        self.app.panel.history_shown(rewind.offset_s, rewind.history.span_s, paused)

    def running(self, rms, ghost_rms, pace) -> None:
        app = self.app
        _set_content(app.rms, rms_text(rms, ghost_rms))
        loop = app.loop
        speed = loop.settings.speed
        text = "paused" if loop.paused else f"real time ×{pace.real_time_factor * speed:.2f}"
        _set_content(app.hud, f'<div style="font-size:0.85em;padding:0 0.4em">t = {loop.sim.t:.2f} s · {text}</div>')

    def ghost_applied(self, ghost) -> None:
        self._ghost_on = ghost.settings.on
        self.app.panel.ghost.applied(ghost)
        if ghost.settings.on:
            self.app.scene.ghost_arm.prepare()  # its meshes, before the loop re-anchors time

    def ghost_status(self, note: str) -> None:
        self.app.panel.ghost.set_note(note)

    def status(self, lines, paused) -> None:
        self.app.panel.set_status(lines)
        self.app.panel.run_state(paused)

    def notify(self, title: str, body: str, error: bool = False) -> None:
        self.app.notifications.append((title, body))
        del self.app.notifications[:-20]
        for client in self.app.server.get_clients().values():
            note = client.add_notification(title, body, auto_close_seconds=None if error else 4.0,
                                           color="red" if error else "blue")
            if error:
                self._halt_notes.append(note)

    def clear_halt_notices(self) -> None:
        notes, self._halt_notes = self._halt_notes, []
        for note in notes:
            note.remove()

    def settings_applied(self, settings) -> None:
        self.app.panel.settings_applied(settings)
        self.app.margin.request(settings)  # shown once released: the new settings' margin, no flash of the old
        self.app.margin_view.release()
        if self.app.margin_map is not None:
            self.app.margin_map.show(settings)

    def attached_applied(self, attached: bool) -> None:
        self.app.panel.set_attached(attached)

    def send_csv(self, client_id, text: str) -> None:
        client = self.app.server.get_clients().get(int(client_id))
        if client is not None:
            _download(client, "l1arm-plot-window.csv", text)


class DashboardApp:
    def __init__(self, settings: Settings | None = None, host: str = "127.0.0.1", port: int = 8080,
                 test_mode: bool = False, allowed_origins: tuple[str, ...] = (), margin_job=None,
                 margin_map: MarginMap | None = None, allowed_hosts: tuple[str, ...] = ()):
        self.settings = settings or Settings()
        install_strict_checkboxes()  # before the server: a checkbox sent "false" must not become True
        check_bindable(host, port)
        self.origin_policy = OriginPolicy(host, tuple(allowed_origins), tuple(allowed_hosts))
        with checked_serve(self.origin_policy):
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.host = host
        self.notifications: list[tuple[str, str]] = []
        gui = self.server.gui
        gui.configure_theme(control_width="large", titlebar_content=None, show_share_button=False)
        self.server.scene.set_up_direction("+z")
        gui.main_panel.dock_left()
        gui.main_panel.set_width(CONTROL_WIDTH_PX)
        self.light = test_mode
        self._apply_light(test_mode)
        self.inbox = Inbox()
        self.panel = Panel(self.server, self.inbox, self.settings)
        self.plots_panel = gui.add_panel()
        with self.plots_panel.add_tab("Plots"):
            self.window = gui.add_dropdown("Plot window", options=list(WINDOW_LABELS), initial_value="10 s")
            self.rms = gui.add_markdown("")  # the running RMS of q − qd since Reset, main run and ghost
            self.plots_tab = gui.add_folder(PLOTS_LABEL, expand_by_default=True)
        self.plots_panel.dock_right()
        self.plots_panel.set_width(PLOTS_WIDTH_PX)
        self.hud_panel = gui.add_panel()  # the 3D view's top-left corner: time and the real-time factor
        with self.hud_panel.add_tab("Run"):
            self.hud = gui.add_html("")
        self.hud_panel.float(x=-12, y=12, width=230)
        self.panels_hidden = False
        self.plots = PlotsView(self.server, self.plots_tab)
        self.scene = SceneView(self.server, self.inbox)
        self.margin_view = MarginView(self.panel.margin_label, self.panel.delay)
        self.margin = MarginService(self.margin_view.show, margin_job)  # margin_job: Settings -> MarginJob
        self.margin_map = None if margin_map is None else MarginMapView(gui, self.panel.margin_map, margin_map,
                                                                         self.settings)
        self.loop = SimulationLoop(self.settings, self.inbox, _View(self))
        self._wire()

    def _apply_light(self, light: bool) -> None:
        """Light rendering: no environment map, no shadows (for slow, software WebGL)."""
        scene = self.server.scene
        if light:
            scene.configure_environment_map(None)
            scene.configure_default_lights(True, cast_shadow=False)
        else:
            scene.configure_environment_map()
            scene.configure_default_lights(True, cast_shadow=True)

    def _wire(self) -> None:
        server, panel, inbox = self.server, self.panel, self.inbox
        panel.light.value = self.light

        @server.on_client_connect
        def _(client) -> None:
            self.scene.watch(client)
            self.scene.frame([client])

        panel.reset_view.on_click(lambda event: self.scene.frame([event.client]))

        @panel.light.on_update
        def _(event) -> None:
            if event.client is None:
                return
            try:
                self.light = flag("light rendering", event.target.value)
            except ValueError:
                panel.light.value = self.light
                return
            self._apply_light(self.light)

        @self.window.on_update
        def _(event) -> None:
            if event.client is None:
                return
            if event.target.value not in WINDOW_LABELS:
                self.window.value = f"{self.loop.window_s:g} s"
                return
            inbox.put("window_s", WINDOW_LABELS[event.target.value])

        @panel.save_scenario.on_click
        def _(event) -> None:
            s = self.loop.settings
            text = scenario_yaml(saved_scenario(s, load_scenario(s.mode).duration))
            _download(event.client, f"l1arm-{s.mode}-{s.robot}.yaml", text)

        panel.download.on_click(lambda event: inbox.command(f"download:{event.client.client_id}"))
        panel.branch.on_click(lambda _: inbox.command("branch"))
        for label, hotkey, command in (("Play / pause", "space", "toggle"), ("Reset", "R", "reset"),
                                       ("Step one period (paused in the history: forward)", "arrowright", "step"),
                                       ("Back through the history", "arrowleft", "back"),
                                       ("Push the end effector", "P", "push")):
            handle = self.server.gui.add_command(label, hotkey=hotkey)
            handle.on_trigger(lambda _, c=command: inbox.command(c))
        self.server.gui.add_command("Hide / show the side panels", hotkey="H").on_trigger(
            lambda _: self.toggle_panels())

    def toggle_panels(self) -> None:
        """Minimize both side panels (the 3D view takes the screen), or bring them back."""
        self.panels_hidden = not self.panels_hidden
        for panel in (self.server.gui.main_panel, self.plots_panel):
            panel.minimize() if self.panels_hidden else panel.expand()

    @property
    def port(self) -> int:
        return self.server.get_port()

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

    def start(self) -> "DashboardApp":
        gc.freeze()  # the robots and meshes loaded so far are never garbage: keep full collections short
        self.margin.start().request(self.settings)
        self.loop.start()
        return self

    def stop(self) -> None:
        self.margin.stop()
        if self.margin_map is not None:
            self.margin_map.stop()
        self.loop.stop()
        self.server.stop()
