"""Every place the dashboard reaches into viser 1.1.1's private API, in one module.

- ``install_strict_checkboxes``: viser casts a GUI value to the widget's type before any callback
  sees it, so a checkbox sent the string "false" becomes ``bool("false") = True``. This wraps
  ``GuiApi._handle_gui_updates`` once per process: a value for a checkbox (a bool-valued input,
  read through ``handle._impl.value`` from ``GuiApi._gui_input_handle_from_uuid``) that is not a
  real bool is dropped, the widget keeps its value on every client, and the refusal is logged.
  Every other update goes to viser unchanged.
- ``set_slider_marks``: viser 1.1.1 has no public setter for a slider's marks after creation; the
  private prop ``_marks`` (a tuple of ``viser._messages.GuiSliderMark``) is synchronised like any prop.

``check()`` fails loudly, naming what moved, when a viser upgrade changes any of these
(tests/test_viser_internals.py runs it). The charts' explicit x range (plots.py) relies on the
client's handling of a tuple x range, which only a browser can check (tests/test_browser_charts.py).
"""

from __future__ import annotations

import inspect
import logging

import viser
from viser._gui_api import GuiApi
from viser._messages import GuiSliderMark, GuiSliderProps

from app.errors import AppError, quoted

log = logging.getLogger("l1arm.dashboard")
CHECKED_VERSION = "1.1.1"


class ViserInternalsChanged(AppError):
    """A private viser name the dashboard relies on is gone or changed shape."""


def check() -> None:
    """Raise ``ViserInternalsChanged`` naming every private name that is missing or changed."""
    missing = []
    handler = getattr(GuiApi, "_handle_gui_updates", None)
    if handler is None or not inspect.iscoroutinefunction(getattr(handler, "l1arm_original", handler)):
        missing.append("GuiApi._handle_gui_updates (an async method)")
    elif list(inspect.signature(getattr(handler, "l1arm_original", handler)).parameters) != \
            ["self", "client_id", "message"]:
        missing.append("GuiApi._handle_gui_updates(self, client_id, message)")
    if "_gui_input_handle_from_uuid" not in inspect.getsource(GuiApi.__init__):
        missing.append("GuiApi._gui_input_handle_from_uuid")
    if "_marks" not in getattr(GuiSliderProps, "__annotations__", {}):
        missing.append("GuiSliderProps._marks")
    if {"value", "label"} - set(getattr(GuiSliderMark, "__annotations__", {})):
        missing.append("GuiSliderMark(value, label)")
    if missing:
        raise ViserInternalsChanged(f"viser {viser.__version__} (checked against {CHECKED_VERSION}): expected "
                                    f"the private names {', '.join(missing)}; they changed")


def install_strict_checkboxes() -> None:
    original = GuiApi._handle_gui_updates
    if getattr(original, "l1arm_strict", False):
        return

    async def strict(self, client_id, message):
        handle = self._gui_input_handle_from_uuid.get(message.uuid, None)
        if handle is not None and "value" in message.updates:
            current, new = handle._impl.value, message.updates["value"]
            if isinstance(current, bool) and not isinstance(new, bool):
                log.warning("refused a non-boolean value %s for a checkbox", quoted(new))
                return  # not cast: the checkbox keeps its value, on every client
        return await original(self, client_id, message)

    strict.l1arm_strict = True
    strict.l1arm_original = original
    GuiApi._handle_gui_updates = strict


def set_slider_marks(slider, marks: tuple[tuple[float, str], ...]) -> None:
    """Replace ``slider``'s marks by (value, label) pairs (viser skips an unchanged value)."""
    slider._marks = tuple(GuiSliderMark(value=float(v), label=lab) for v, lab in marks)
