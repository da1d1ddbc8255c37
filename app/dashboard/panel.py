"""The control panel: folders of widgets whose callbacks validate, clamp and hand values over."""

from __future__ import annotations

import numpy as np
from viser import uplot

from robots import robot_names

from .params import MODE_LABELS, MODES, RANGES, RefusedValue, Settings, choose, clamp

COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2"]


def _from_server(event) -> bool:
    """viser calls update callbacks synchronously when the server itself assigns a value (echoes of
    settings already in force, clamping corrections): those must not be handed over again."""
    return event.client is None


class Panel:
    def __init__(self, server, inbox, settings: Settings):
        self.server = server
        self.inbox = inbox
        self.refused = 0
        gui = server.gui
        self.handles = {}
        self.status = gui.add_markdown("starting…")
        with gui.add_folder("What am I looking at?", expand_by_default=False):
            gui.add_markdown(
                "**Drag-to-command**: pull the arrows of the target at the end effector. The wrist (orange)"
                " pulls the end effector through a spring, F = k_s (p_wrist − p_ee) (red line). Above F_cr the"
                " supervisor switches to *command following* (qd from eq. 35); when force and speed fall below"
                " F_cr and V_cr it returns to *static positioning*.  \n"
                "Blue trail: end effector; orange trail: wrist. Plots: the last 10 s.  \n"
                "Try a delay near 200 ms in the sinusoid, or `pd` against `l1`.")
        with gui.add_folder("Run"):
            self.pause = gui.add_button("Pause")
            self.resume = gui.add_button("Resume")
            self.step = gui.add_button("Step (one period)")
            self.reset = gui.add_button("Reset")
            self.speed = self._slider("Speed ×", "speed", settings.speed)
        with gui.add_folder("Mode"):
            self.mode = gui.add_dropdown("Task", options=[MODE_LABELS[m] for m in MODES],
                                         initial_value=MODE_LABELS[settings.mode])
            self.alpha = self._slider("Step α [rad]", "alpha", settings.alpha)
        with gui.add_folder("Controller"):
            self.controller_type = gui.add_dropdown("Controller", options=["l1", "pd", "reference-system"],
                                                    initial_value=settings.controller_type)
            self.log10_gamma = self._slider("log10 Γ", "log10_gamma", settings.log10_gamma)
            self.gamma_text = gui.add_markdown(self._gamma_md(settings.log10_gamma))
            self.omega_c = self._slider("ωc [rad/s]", "omega_c", settings.omega_c)
            self.regressor = gui.add_dropdown("Regressor", options=["running-max", "instantaneous"],
                                              initial_value=settings.regressor)
        with gui.add_folder("Disturbances"):
            self.delay_ms = self._slider("Delay [ms]", "delay_ms", settings.delay_ms)
            self.applies_to = gui.add_dropdown("Delay acts on", options=["adaptive", "total"],
                                               initial_value=settings.applies_to)
            self.noise = self._slider("Velocity noise [rad/s]", "noise", settings.noise)
            self.base_motion = gui.add_checkbox("Base motion (eq. 30)", initial_value=settings.base_motion)
        with gui.add_folder("Switching"):
            self.f_cr = self._slider("F_cr [N]", "f_cr", settings.f_cr)
            self.v_cr = self._slider("V_cr [m/s]", "v_cr", settings.v_cr)
            self.robot = gui.add_dropdown("Robot", options=robot_names(), initial_value=settings.robot)
            self.attached = gui.add_checkbox("Wrist attached", initial_value=True)
        self.plots_folder = gui.add_folder("Plots")
        self.plots: dict[str, object] = {}
        self._plot_n = None
        self._wire()

    def _slider(self, label, key, value):
        r = RANGES[key]
        h = self.server.gui.add_slider(label, min=r.low, max=r.high, step=r.step, initial_value=value)
        self.handles[key] = h
        return h

    @staticmethod
    def _gamma_md(log10_gamma: float) -> str:
        return f"Γ = {10.0 ** log10_gamma:.3g}"

    # -- callbacks: validate, clamp, hand over ------------------------------------------------
    def _wire(self) -> None:
        for key, handle in self.handles.items():
            self._wire_slider(key, handle)

        @self.mode.on_update
        def _(event):
            if _from_server(event):
                return
            label = event.target.value
            mode = next((m for m in MODES if MODE_LABELS[m] == label), None)
            self._hand_over("mode", mode, event)

        for key, handle in (("controller_type", self.controller_type), ("regressor", self.regressor),
                            ("applies_to", self.applies_to), ("robot", self.robot)):
            self._wire_choice(key, handle)

        @self.base_motion.on_update
        def _(event):
            if _from_server(event):
                return
            self.inbox.put("base_motion", bool(event.target.value))

        @self.attached.on_update
        def _(event):
            if _from_server(event):
                return
            self.inbox.put("attached", bool(event.target.value))

        self.pause.on_click(lambda _: self.inbox.command("pause"))
        self.resume.on_click(lambda _: self.inbox.command("resume"))
        self.step.on_click(lambda _: self.inbox.command("step"))
        self.reset.on_click(lambda _: self.inbox.command("reset"))

    def _wire_slider(self, key, handle) -> None:
        @handle.on_update
        def _(event):
            if _from_server(event):
                return
            raw = event.target.value
            value = self._accept(key, raw, clamp, event)
            if value is None:
                return
            if value != raw:
                handle.value = value  # viser does not clamp: correct every client's widget
            if key == "log10_gamma":
                self.gamma_text.content = self._gamma_md(value)
            self.inbox.put(key, value)

    def _wire_choice(self, key, handle) -> None:
        @handle.on_update
        def _(event):
            if _from_server(event):
                return
            self._hand_over(key, event.target.value, event)

    def _hand_over(self, key, value, event=None) -> None:
        value = self._accept(key, value, choose, event)
        if value is not None:
            self.inbox.put(key, value)

    def _accept(self, key, value, validate, event):
        """``validate(key, value)``, or None after telling the browser why the value was refused."""
        try:
            return validate(key, value)
        except RefusedValue as exc:
            self.refused += 1
            self._notify_refused(event, str(exc))
            return None

    def _notify_refused(self, event, message: str) -> None:
        clients = [event.client] if event is not None and getattr(event, "client", None) is not None else \
            list(self.server.get_clients().values())
        for c in clients:
            c.add_notification("Value refused", message, auto_close_seconds=4.0, color="yellow")

    def settings_applied(self, s: Settings) -> None:
        """Keep every client's widgets on the values in force (several browsers drive one simulation)."""
        for key, handle in self.handles.items():
            v = getattr(s, key)
            if handle.value != v:
                handle.value = v
        if self.mode.value != MODE_LABELS[s.mode]:
            self.mode.value = MODE_LABELS[s.mode]
        for key in ("controller_type", "regressor", "applies_to", "robot"):
            h = getattr(self, key)
            if h.value != getattr(s, key):
                h.value = getattr(s, key)

    # -- live plots (uPlot) -------------------------------------------------------------------
    def build_plots(self, n: int) -> None:
        if self._plot_n == n:
            return
        for h in self.plots.values():
            h.remove()
        self.plots = {}
        gui = self.server.gui
        x = np.zeros(2)
        axes = (uplot.Axis(label="t [s]"), uplot.Axis())
        scales = {"x": uplot.Scale(time=False, auto=True)}  # seconds, not dates
        with self.plots_folder:
            series = [uplot.Series(label="t [s]")]
            for j in range(n):
                series.append(uplot.Series(label=f"q{j + 1}", stroke=COLORS[j % 7], width=1.5))
                series.append(uplot.Series(label=f"q{j + 1}d", stroke=COLORS[j % 7], width=1.0, dash=[6, 4]))
            self.plots["q"] = gui.add_uplot(tuple([x] * (1 + 2 * n)), tuple(series), title="q (solid) vs qd (dashed) [rad]",
                                            axes=axes, scales=scales, aspect=1.6)
            series = [uplot.Series(label="t [s]")] + [uplot.Series(label=f"u{j + 1}", stroke=COLORS[j % 7], width=1.2)
                                                       for j in range(n)]
            self.plots["u"] = gui.add_uplot(tuple([x] * (1 + n)), tuple(series), title="adaptive torque u [N m]",
                                            axes=axes, scales=scales, aspect=1.6)
            series = [uplot.Series(label="t [s]"),
                      uplot.Series(label="|F| [N]", stroke="#d62728", width=1.5),
                      uplot.Series(label="F_cr", stroke="#d62728", width=1.0, dash=[4, 4]),
                      uplot.Series(label="|v_ee| [m/s]", stroke="#1f77b4", width=1.5),
                      uplot.Series(label="V_cr", stroke="#1f77b4", width=1.0, dash=[4, 4])]
            self.plots["force"] = gui.add_uplot(tuple([x] * 5), tuple(series), title="force and end-effector speed",
                                                axes=axes, scales=scales, aspect=1.6)
            series = [uplot.Series(label="t [s]")] + [uplot.Series(label=f"r̃{j + 1}", stroke=COLORS[j % 7], width=1.2)
                                                       for j in range(n)]
            self.plots["r_tilde"] = gui.add_uplot(tuple([x] * (1 + n)), tuple(series), title="prediction error r̃",
                                                  axes=axes, scales=scales, aspect=1.6)
        self._plot_n = n

    def plot(self, buf, settings: Settings) -> None:
        a = buf.arrays()
        t = a["t"]
        if len(t) < 2 or not self.plots:
            return
        n = a["q"].shape[1]
        with self.server.atomic():
            cols = [t]
            for j in range(n):
                cols += [a["q"][:, j], a["qd"][:, j]]
            self.plots["q"].data = tuple(cols)
            self.plots["u"].data = tuple([t] + [a["u"][:, j] for j in range(n)])
            ones = np.ones_like(t)
            self.plots["force"].data = (t, a["force"], settings.f_cr * ones, a["speed"], settings.v_cr * ones)
            self.plots["r_tilde"].data = tuple([t] + [a["r_tilde"][:, j] for j in range(n)])

    def set_status(self, text: str) -> None:
        if self.status.content != text:
            self.status.content = text
