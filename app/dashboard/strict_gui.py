"""viser casts a GUI value to the widget's type before any callback sees it: a checkbox sent the
string "false" becomes ``bool("false") = True``. Refuse such values at the door instead.

``install()`` wraps viser's handler of GUI updates once per process: a value for a checkbox
(a bool-valued input) that is not a real bool is dropped, the widget keeps its value on every
client, and the refusal is logged. Every other update goes to viser unchanged.
"""

from __future__ import annotations

import logging

from viser._gui_api import GuiApi

from app.errors import quoted

log = logging.getLogger("l1arm.dashboard")


def install() -> None:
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
    GuiApi._handle_gui_updates = strict
