"""The "Ghost controller" folder: a second controller run beside the main one (``ghost.py``).

Its widgets are *Ghost on*, the controller folder's (``ControllerFolder``, the class the main
"Controller" folder is built from: type and gains, each gain shown only where the type uses it)
and a note that says how the ghost tracks or why it froze. Accepted values are handed over as
"ghost.on" and "ghost.<controller field>" ("ghost.k_d"); a refused or corrected value is written back to the widget
(every client), as the main panel does.
"""

from __future__ import annotations

from .allowed_values import flag
from .controller_folder import ControllerFolder
from .ghost import Ghost, GhostSettings
from .widget_value import WidgetValues


class GhostPanel:
    """The folder's widgets, the values last accepted, and the note."""

    def __init__(self, server, inbox, refused, settings: GhostSettings | None = None):
        """``refused(event, message)``: tells the client its value was refused (the main panel's)."""
        s = settings if settings is not None else GhostSettings()
        gui = server.gui
        self._refused = refused
        self.refused = 0
        self.robot = "paper-arm"
        self.folder = gui.add_folder("Ghost controller", expand_by_default=False)
        with self.folder:
            self.on = gui.add_checkbox("Ghost on", initial_value=s.on,
                                       hint="A second controller in lockstep: same reference, disturbances and "
                                            "wrist; drawn translucent, dashed in the plots")
            self.controller = ControllerFolder(gui, s.controller, inbox, self._on_refused, prefix="Ghost ",
                                               type_label="Ghost type", key_prefix="ghost.")
            self.note = gui.add_markdown("")
        self.values = WidgetValues(inbox, "ghost.")
        self.values.good["on"] = s.on

        @self.on.on_update
        def _(event) -> None:
            taken = self.values.take(event, "on", lambda raw: (flag("ghost on", raw),) * 2, self._on_refused)
            if taken is not None:
                self.controller.show_for(self.controller.settings, self.robot, taken[0])

        self.show_for(s)

    def _on_refused(self, event, message: str) -> None:
        self.refused += 1
        self._refused(event, message)

    # -- the simulation thread's side ---------------------------------------------------------
    def applied(self, ghost: Ghost) -> None:
        """Keep every client's widgets on the ghost settings in force."""
        s = ghost.settings
        self.values.in_force("on", self.on, s.on)
        self.controller.applied(s.controller)
        self.show_for(s)

    def set_robot(self, robot: str) -> None:
        """The main run's robot (the payload scale shows only where the robot has a payload)."""
        if robot != self.robot:
            self.robot = robot
            self.controller.show_for(self.controller.settings, robot, self.values.good["on"])

    def show_for(self, s: GhostSettings) -> None:
        """The ghost's type and the gains it uses, only while it is on."""
        self.controller.show_for(s.controller, self.robot, s.on)

    def set_note(self, text: str) -> None:
        if self.note.content != text:
            self.note.content = text
