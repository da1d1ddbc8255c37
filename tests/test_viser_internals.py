"""The private viser names the dashboard relies on (app/dashboard/viser_internals.py) are still there."""

import pytest

from app.dashboard import viser_internals
from app.dashboard.viser_internals import ViserInternalsChanged, check


def test_the_private_viser_names_the_dashboard_uses_are_still_there():
    """check() passes on the installed viser (it names each one that moved, so an upgrade fails here first)."""
    check()


def test_check_names_what_moved(monkeypatch):
    """With a slider's private marks gone, check() raises naming them and the version it was checked on."""
    monkeypatch.setattr(viser_internals.GuiSliderProps, "__annotations__", {})
    with pytest.raises(ViserInternalsChanged, match=r"checked against 1\.1\.1\): expected the private names "
                                                    r"GuiSliderProps\._marks; they changed"):
        check()


def test_the_checkbox_guard_is_installed_once_and_keeps_viser_handler_underneath():
    """install_strict_checkboxes wraps viser's handler once (a second call keeps the same wrapper)."""
    viser_internals.install_strict_checkboxes()
    first = viser_internals.GuiApi._handle_gui_updates
    viser_internals.install_strict_checkboxes()
    assert viser_internals.GuiApi._handle_gui_updates is first and first.l1arm_strict
    check()  # the wrapped handler's original still has viser's signature
