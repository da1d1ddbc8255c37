"""The control panel: folders of widgets grouped by what they act on, shown only where they apply.

Callbacks validate, clamp and hand values over (``Inbox``); whatever they refuse or correct is
written back to the widget (the last good value), so no client keeps or spreads a refused value.
"""

from __future__ import annotations

import html

from robots import robot_names

from .allowed_values import (CHOICES, MODE_LABELS, MODES, RANGES, SPEED_LABELS, choose, clamp,
                             clamp_number, flag)
from .controller_folder import ControllerFolder
from .ghost_panel import GhostPanel
from .help import HELP_MD
from .history import HISTORY_S
from .plot_buffer import PLOT_SAMPLE_S
from .push import PUSH_N, PUSH_S
from .settings import REBUILD, Settings
from .plot_buffer import WINDOWS_S
from .widget_value import WidgetValues

STATUS_LINES = 3  # the status area always has this many lines, so the panel below never moves
WINDOW_LABELS = {f"{w:g} s": w for w in WINDOWS_S}


def push_hint() -> str:
    forces = ", ".join(f"{robot} {n:g} N" for robot, n in PUSH_N.items())
    return (f"A force pulse at the end effector for {PUSH_S:g} s, horizontal and sideways ({forces}); the "
            "controller is not told: the plots show its recovery")


def status_html(lines: list[str]) -> str:
    """Exactly ``STATUS_LINES`` one-line rows in a box of fixed height (a long row is cut with …,
    its whole text in the row's tooltip), so the panel below never moves."""
    rows = [ln for ln in lines if ln][:STATUS_LINES]
    rows += [""] * (STATUS_LINES - len(rows))
    cells = "".join(
        f'<div title="{html.escape(r)}" style="white-space:nowrap;overflow:hidden;text-overflow:ellipsis;'
        f'height:1.5em;{"font-weight:600;" if i == 0 else ""}">{html.escape(r) or "&nbsp;"}</div>'
        for i, r in enumerate(rows))
    return f'<div style="height:{1.5 * STATUS_LINES}em;overflow:hidden;font-size:0.82em;padding:0 0.5em">{cells}</div>'


class Panel:
    def __init__(self, server, inbox, settings: Settings):
        self.server = server
        self.inbox = inbox
        self.refused = 0
        gui = server.gui
        self.handles: dict[str, object] = {}  # settings key -> widget
        self.values = WidgetValues(inbox)  # settings key -> the widget value last accepted
        self.status = gui.add_html(status_html(["starting…"]))
        with gui.add_folder("Run"):
            self.play = gui.add_button("❚❚ Pause")
            self.step = gui.add_button("Step (one period)")
            self.reset = gui.add_button("Reset")
            self.push = gui.add_button("Push (p)", hint=push_hint())
            self._add("speed", gui.add_dropdown("Speed", options=list(SPEED_LABELS.values()),
                                                initial_value=SPEED_LABELS[settings.speed]), SPEED_LABELS[settings.speed])
            self.rewind = gui.add_slider("Rewind [s]", min=-HISTORY_S, max=0.0, step=PLOT_SAMPLE_S, initial_value=0.0,
                                         hint="Pauses and shows the run that many seconds ago (← / → step 20 ms)")
            self.values.good["rewind"] = 0.0  # a command, not a setting: written back from history_shown
            self.branch = gui.add_button("Branch from here", hint="Resume from the instant shown with the settings on "
                                         "the panel (change one before or after); the original run goes on as the ghost")
            self.history_note = gui.add_markdown("")
        with gui.add_folder("Task and robot"):
            self._add("mode", gui.add_dropdown("Task", options=[MODE_LABELS[m] for m in MODES],
                                               initial_value=MODE_LABELS[settings.mode]), MODE_LABELS[settings.mode])
            self._add("robot", gui.add_dropdown("Robot", options=robot_names(), initial_value=settings.robot),
                      settings.robot)
            self.alpha = self._slider("Step α [rad]", "alpha", settings.alpha)
        with gui.add_folder("Controller"):
            self.controller = ControllerFolder(gui, settings.controller, inbox, self._refused)
        self.ghost = GhostPanel(server, inbox, self._notify_refused)  # its own folder, right after the controller's
        with gui.add_folder("Disturbances"):
            self.delay = self._slider("Delay [ms]", "delay_ms", settings.delay_ms)
            # the live delay margin (margin.view.MarginView writes it) and the --margin-map folder
            self.margin_label = gui.add_markdown("delay margin: not computed yet")
            self.margin_map = gui.add_folder("Margin map", visible=False)
            self._add("applies_to", gui.add_dropdown("Delay acts on", options=list(CHOICES["applies_to"]),
                                                     initial_value=settings.applies_to), settings.applies_to)
            self._slider("Velocity noise [rad/s]", "noise", settings.noise)
            self._add("base_motion", gui.add_checkbox("Base motion (eq. 30)", initial_value=settings.base_motion),
                      settings.base_motion)
        self.switching = gui.add_folder("Switching (command following)")
        with self.switching:
            self._slider("F_cr [N]", "f_cr", settings.f_cr)
            self._slider("V_cr [m/s]", "v_cr", settings.v_cr)
            self._add("paper_rule", gui.add_checkbox("Paper's rule (no hysteresis)", initial_value=settings.paper_rule),
                      settings.paper_rule)
            self.rule_text = gui.add_markdown(self._rule_md(settings))
            self.attached = gui.add_checkbox("Wrist attached", initial_value=True)
            self.values.good["attached"] = True
        with gui.add_folder("View and export"):
            self.reset_view = gui.add_button("Reset view")
            self.light = gui.add_checkbox("Light rendering (no environment map or shadows)", initial_value=False)
            self.save_scenario = gui.add_button("Save scenario (YAML for l1arm run)")
            self.download = gui.add_button("Download data (CSV of the plot window)")
        with gui.add_folder("Help", expand_by_default=False):
            gui.add_markdown(HELP_MD)
        self._wire()
        self.show_for(settings)

    def _add(self, key, handle, good):
        self.handles[key] = handle
        self.values.good[key] = good
        return handle

    def _slider(self, label, key, value):
        r = RANGES[key]
        return self._add(key, self.server.gui.add_slider(label, min=r.low, max=r.high, step=r.step,
                                                         initial_value=value), value)

    @staticmethod
    def _rule_md(s: Settings) -> str:
        if s.paper_rule:
            return "Follow above F_cr or V_cr; static below both (the paper's rule)."
        k = 1.0 - s.hysteresis
        return (f"Follow above F_cr or V_cr; static once |F| < {k * s.f_cr:.4g} N and |v_ee| < {k * s.v_cr:.4g} m/s"
                f" ({s.hysteresis:.0%} hysteresis, ≥ {s.min_dwell:g} s in a mode).")

    # -- callbacks: validate, clamp, hand over, write the accepted value back ----------------
    def _wire(self) -> None:
        for key, handle in self.handles.items():
            self._wire_value(key, handle)
        self._wire_value("attached", self.attached)
        for button, command in ((self.play, "toggle"), (self.step, "step"), (self.reset, "reset"), (self.push, "push")):
            button.on_click(lambda _, c=command: self.inbox.command(c))

        @self.rewind.on_update
        def _(event) -> None:
            self.values.take(event, "rewind", lambda raw: (min(0.0, max(-HISTORY_S, clamp_number("rewind", raw))),) * 2,
                             self._refused, hand_over=lambda offset: self.inbox.command(f"scrub:{offset}"))

    def _validate(self, key, raw):
        """(the settings value, the widget value) for a raw widget value; RefusedValue if refused."""
        if key in RANGES:
            v = clamp(key, raw)
            return v, v
        if key in ("base_motion", "paper_rule", "attached"):
            v = flag(key, raw)
            return v, v
        if key == "mode":
            mode = next((m for m in MODES if MODE_LABELS[m] == raw), None)
            return choose("mode", mode), raw
        if key == "speed":
            return {v: k for k, v in SPEED_LABELS.items()}[choose("speed", raw)], raw
        v = choose(key, raw)
        return v, v

    def _wire_value(self, key, handle) -> None:
        @handle.on_update
        def _(event):
            taken = self.values.take(event, key, lambda raw: self._validate(key, raw), self._refused)
            if taken is not None and key in REBUILD:  # a rebuild takes seconds (meshes): say so at once
                self.set_status([f"loading {taken[1]}…", "", ""])

    def _refused(self, event, message: str) -> None:
        self.refused += 1
        self._notify_refused(event, message)

    def _notify_refused(self, event, message: str) -> None:
        clients = [event.client] if getattr(event, "client", None) is not None else \
            list(self.server.get_clients().values())
        for c in clients:
            c.add_notification("Value refused", message, auto_close_seconds=4.0, color="yellow")

    # -- the simulation thread's side -------------------------------------------------------------
    def settings_applied(self, s: Settings) -> None:
        """Keep every client's widgets on the values in force (several browsers drive one simulation)."""
        for key, handle in self.handles.items():
            v = getattr(s, key)
            shown = MODE_LABELS[v] if key == "mode" else SPEED_LABELS[v] if key == "speed" else v
            self.values.in_force(key, handle, shown)
        self.controller.applied(s.controller)
        self.rule_text.content = self._rule_md(s)
        self.show_for(s)

    def show_for(self, s: Settings) -> None:
        """Show only the controls that act in the chosen task."""
        self.alpha.visible = s.mode == "step"
        self.controller.show_for(s.controller, s.robot)  # only the gains the chosen type uses
        self.ghost.set_robot(s.robot)
        self.switching.visible = s.mode in ("drag", "switching")
        self.attached.visible = s.mode == "drag"

    def history_shown(self, offset_s: float, span_s: float, paused: bool) -> None:
        """The rewind slider on the instant shown; the note says how far back one can go."""
        self.values.in_force("rewind", self.rewind, round(offset_s, 3))  # not over a value on its way
        self.branch.visible = paused and offset_s < 0.0
        text = (f"Rewound {-offset_s:.2f} s: ← / → step, *Branch from here* resumes from this instant, ▶ returns "
                f"to now." if offset_s < 0.0 else f"History: the last {span_s:.0f} s (pause, then ← or the slider)."
                if paused else "")
        if self.history_note.content != text:
            self.history_note.content = text

    def set_attached(self, attached: bool) -> None:
        self.values.in_force("attached", self.attached, attached)

    def run_state(self, paused: bool) -> None:
        label = "▶ Play" if paused else "❚❚ Pause"
        if self.play.label != label:
            self.play.label = label

    def set_status(self, lines: list[str]) -> None:
        text = status_html(lines)
        if self.status.content != text:
            self.status.content = text
