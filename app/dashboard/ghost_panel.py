"""The "Ghost controller" folder: a second controller run beside the main one (``ghost.py``).

Its widgets are the main controller folder's (type and gains, each gain shown only where the
type uses it, by the same rule: ``params.GAINS_BY_TYPE``) plus *Ghost on* and a note that says how the ghost
tracks or why it froze. Callbacks validate, clamp and hand over "ghost.<field>" values; a refused
or corrected value is written back to the widget (every client), as the main panel does.
"""

from __future__ import annotations

from .ghost import Ghost, GhostSettings, validated
from .params import CHOICES, CONTROLLER_GAINS, CONTROLLER_NOTES, GAIN_LABELS, RANGES, uses
from .widget_value import take_value


class GhostPanel:
    """The folder's widgets by ghost field, the values last accepted, and the note."""

    def __init__(self, server, inbox, refused, settings: GhostSettings | None = None):
        """``refused(event, message)``: tells the client its value was refused (the main panel's)."""
        s = settings if settings is not None else GhostSettings()
        gui = server.gui
        self.inbox, self._refused = inbox, refused
        self.refused = 0
        self.folder = gui.add_folder("Ghost controller", expand_by_default=False)
        with self.folder:
            self.handles = {
                "on": gui.add_checkbox("Ghost on", initial_value=s.on,
                                       hint="A second controller in lockstep: same reference, disturbances and "
                                            "wrist; drawn translucent, dashed in the plots"),
                "controller_type": gui.add_dropdown("Ghost type", options=list(CHOICES["controller_type"]),
                                                    initial_value=s.controller_type),
            }
            self.type_note = gui.add_markdown(CONTROLLER_NOTES.get(s.controller_type, ""))
            self.handles["log10_gamma"] = self._slider(gui, "Ghost " + GAIN_LABELS["log10_gamma"], "log10_gamma",
                                                       s.log10_gamma)
            self.gamma_text = gui.add_markdown(f"Γ = {10.0 ** s.log10_gamma:.3g}")
            self.handles["omega_c"] = self._slider(gui, "Ghost " + GAIN_LABELS["omega_c"], "omega_c", s.omega_c)
            self.handles["regressor"] = gui.add_dropdown("Ghost regressor", options=list(CHOICES["regressor"]),
                                                         initial_value=s.regressor)
            for key in ("gamma_a", "k_d", "payload_scale"):
                self.handles[key] = self._slider(gui, "Ghost " + GAIN_LABELS[key], key, getattr(s, key))
            self.note = gui.add_markdown("")
        self.good = s.as_dict()
        for field, handle in self.handles.items():
            self._wire(field, handle)
        self.show_for(s)

    @staticmethod
    def _slider(gui, label: str, key: str, value: float):
        r = RANGES[key]
        return gui.add_slider(label, min=r.low, max=r.high, step=r.step, initial_value=value)

    def _wire(self, field: str, handle) -> None:
        @handle.on_update
        def _(event) -> None:
            if event.client is None:  # the server's own echo of a value in force
                return
            taken = take_value(event, self.good, field, lambda raw: (validated(field, raw),) * 2, self._on_refused)
            if taken is None:
                return
            value = taken[0]
            self.show_for(GhostSettings(**self.good))
            self.inbox.put("ghost." + field, value)

    def _on_refused(self, event, message: str) -> None:
        self.refused += 1
        self._refused(event, message)

    # -- the simulation thread's side ---------------------------------------------------------
    def applied(self, ghost: Ghost) -> None:
        """Keep every client's widgets on the ghost settings in force."""
        s = ghost.settings
        self.good = s.as_dict()
        for field, handle in self.handles.items():
            if handle.value != self.good[field]:
                handle.value = self.good[field]
        self.show_for(s)

    def show_for(self, s: GhostSettings) -> None:
        """Γ and the regressor only where the ghost's type uses them; its gains only while it is on."""
        for key in CONTROLLER_GAINS:  # the gains the ghost's type uses, while it is on
            self.handles[key].visible = s.on and uses(s.controller_type, key)
        self.gamma_text.visible = self.handles["log10_gamma"].visible
        self.handles["controller_type"].visible = self.type_note.visible = s.on
        self.type_note.content = CONTROLLER_NOTES.get(s.controller_type, "")
        self.gamma_text.content = f"Γ = {10.0 ** s.log10_gamma:.3g}"

    def set_note(self, text: str) -> None:
        if self.note.content != text:
            self.note.content = text
