"""The controller's widgets (type, note, gains, Γ as text): one class, built for the main run's
"Controller" folder and for the ghost's.

Each gain is shown only where the chosen type uses it (``ControllerSettings.uses``). A browser's
value is clamped or chosen (``controller_value``) and handed over alone, under the field's own name
("k_d", or "ghost.k_d" for the ghost's folder: ``Settings.with_`` folds it into the controller), so two
gains moved at once both arrive; a refused or corrected value is written back to the widget on every
client (``WidgetValues``).
"""

from __future__ import annotations

from .allowed_values import CHOICES, RANGES, RefusedValue, choose, clamp
from .controller_settings import (CONTROLLER_FIELDS, CONTROLLER_GAINS, CONTROLLER_NOTES, GAIN_LABELS,
                                  ControllerSettings, gamma_text)
from .widget_value import WidgetValues


def controller_value(name: str, raw):
    """A controller field's value from a browser: chosen (type, regressor) or clamped (gains)."""
    if name in ("controller_type", "regressor"):
        return choose(name, raw)
    if name in RANGES and name in CONTROLLER_FIELDS:
        return clamp(name, raw)
    raise RefusedValue("controller setting", name, "one of " + " | ".join(CONTROLLER_FIELDS))


KEPT_HINT = "Each gain keeps its value when the type changes (a gain the type does not use is hidden, not reset)"


class ControllerFolder:
    """The widgets of one controller; each accepted change goes to ``inbox`` as ``key_prefix + field``."""

    def __init__(self, gui, settings: ControllerSettings, inbox, refused, prefix: str = "",
                 type_label: str = "Controller", key_prefix: str = ""):
        """``refused(event, message)`` tells the client its value was refused; ``prefix`` starts each
        gain's label ("Ghost " for the ghost's folder), ``key_prefix`` each inbox key ("ghost.")."""
        self.settings, self._refused = settings, refused
        self.values = WidgetValues(inbox, key_prefix)
        self.refused = 0
        self._robot, self._shown = "paper-arm", True
        self.handles: dict[str, object] = {
            "controller_type": gui.add_dropdown(type_label, options=list(CHOICES["controller_type"]),
                                                initial_value=settings.controller_type, hint=KEPT_HINT)}
        self.note = gui.add_markdown(CONTROLLER_NOTES[settings.controller_type])
        self.handles["log10_gamma"] = self._slider(gui, prefix + GAIN_LABELS["log10_gamma"], "log10_gamma", settings)
        self.gamma_text = gui.add_markdown(f"Γ = {gamma_text(settings.gamma)}")
        self.handles["omega_c"] = self._slider(gui, prefix + GAIN_LABELS["omega_c"], "omega_c", settings)
        self.handles["regressor"] = gui.add_dropdown(prefix + "regressor" if prefix else "Regressor",
                                                     options=list(CHOICES["regressor"]),
                                                     initial_value=settings.regressor)
        for key in ("gamma_a", "k_d", "payload_scale"):
            self.handles[key] = self._slider(gui, prefix + GAIN_LABELS[key], key, settings)
        self.values.good.update(settings.as_dict())  # the widget values last accepted
        for name, handle in self.handles.items():
            self._wire(name, handle)

    @staticmethod
    def _slider(gui, label: str, key: str, settings: ControllerSettings):
        r = RANGES[key]
        return gui.add_slider(label, min=r.low, max=r.high, step=r.step, initial_value=getattr(settings, key))

    def _wire(self, name: str, handle) -> None:
        @handle.on_update
        def _(event) -> None:
            taken = self.values.take(event, name, lambda raw: (controller_value(name, raw),) * 2, self._on_refused)
            if taken is not None:  # shown at once as the browser set it (the simulation thread confirms)
                self.settings = self.settings.with_(**{name: taken[0]})
                self.show_for(self.settings, self._robot, self._shown)

    def _on_refused(self, event, message: str) -> None:
        self.refused += 1
        self._refused(event, message)

    # -- the simulation thread's side ---------------------------------------------------------
    def applied(self, settings: ControllerSettings) -> None:
        """Keep every client's widgets on the controller in force (but a browser's value still on its way)."""
        self.settings = settings
        for name, value in settings.as_dict().items():
            self.values.in_force(name, self.handles[name], value)

    def show_for(self, settings: ControllerSettings, robot: str, shown: bool = True) -> None:
        """Only the gains the type uses (on this robot), and nothing unless ``shown``."""
        self._robot, self._shown = robot, shown
        for key in CONTROLLER_GAINS:
            self.handles[key].visible = shown and settings.uses(key, robot)
        self.handles["controller_type"].visible = self.note.visible = shown
        self.gamma_text.visible = self.handles["log10_gamma"].visible
        self.gamma_text.content = f"Γ = {gamma_text(settings.gamma)}"
        self.note.content = CONTROLLER_NOTES[settings.controller_type]
