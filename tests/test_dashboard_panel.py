"""The control panel against a real server: what it shows for each task and controller type, the status
box, and what a halt says."""

import pytest

from app.dashboard.app import DashboardApp
from app.dashboard.allowed_values import MODE_LABELS, MODES
from app.dashboard.settings import Settings
from controllers import CONTROLLER_TYPES
from tests.headless_loop import headless, run
from tests.viser_client import free_port, wait_for


def test_halt_notice_closes_on_reset_and_task_change_and_resume_says_why(dash, dash_client):
    """After a halt: Play says why it cannot resume; Reset and a new task remove the red notice and run."""
    c = dash_client
    c.set_gui("Task", MODE_LABELS["sinusoid"])
    assert wait_for(lambda: dash.loop.settings.mode == "sinusoid")
    c.set_gui("Speed", "×8")
    c.set_gui("Delay [ms]", 400.0)
    assert wait_for(lambda: bool(dash.loop.halted_reason), timeout=30)
    note = c.until(lambda m: m.get("type") == "NotificationShowMessage" and "diverged" in str(m))
    play = c.gui_uuid_any("❚❚ Pause", "▶ Play")
    c.send({"type": "GuiUpdateMessage", "uuid": play, "updates": {"value": True}})
    c.until(lambda m: m.get("type") == "NotificationShowMessage" and "Cannot resume" in str(m))
    assert dash.loop.paused
    c.set_gui("Delay [ms]", 0.0)
    assert wait_for(lambda: dash.loop.settings.delay_ms == 0.0)  # two callbacks: their order is not kept
    c.click("Reset")
    c.until(lambda m: m.get("type") == "RemoveNotificationMessage" and m.get("uuid") == note["uuid"])
    assert wait_for(lambda: not dash.loop.paused and dash.loop.sim.t > 0.5, timeout=10)
    c.set_gui("Delay [ms]", 400.0)
    assert wait_for(lambda: bool(dash.loop.halted_reason), timeout=30)
    halted = dash.loop.sim
    c.set_gui("Task", MODE_LABELS["step"])  # a new task after a halt runs, it does not start paused
    # a new run past 0.5 s ran (a paused one stays at 0); at 400 ms it may halt again later, at 2.7 s
    assert wait_for(lambda: dash.loop.settings.mode == "step" and dash.loop.sim is not halted
                    and dash.loop.sim.t > 0.5, timeout=10)


def test_status_has_fixed_height_and_shows_time_to_the_millisecond(dash, dash_client):
    """The status area always holds three rows in a fixed box; Step (one period) changes the shown time by 1 ms."""
    from app.dashboard.panel import STATUS_LINES

    c = dash_client
    assert wait_for(lambda: dash.loop.sim.t > 0.5)
    assert dash.panel.status.content.count('height:1.5em') == STATUS_LINES
    c.send({"type": "GuiUpdateMessage", "uuid": c.gui_uuid_any("❚❚ Pause", "▶ Play"), "updates": {"value": True}})
    assert wait_for(lambda: dash.loop.paused)
    t0 = dash.loop.sim.t
    c.click("Step (one period)")
    assert wait_for(lambda: dash.loop.sim.t == pytest.approx(t0 + 0.001))
    assert wait_for(lambda: f"t = {t0 + 0.001:.3f} s" in dash.panel.status.content)
    assert dash.panel.status.content.count('height:1.5em') == STATUS_LINES


@pytest.mark.parametrize("mode", MODES)
def test_controls_are_shown_only_where_they_apply(mode):
    """Step α only in the step task; the switching folder (F_cr, V_cr) only in drag and switching; Robot under Task."""
    app = DashboardApp(Settings(mode=mode), host="127.0.0.1", port=free_port(), test_mode=True)
    try:
        p = app.panel
        assert p.alpha.visible == (mode == "step")
        assert p.switching.visible == (mode in ("drag", "switching"))
        assert p.attached.visible == (mode == "drag")
    finally:
        app.stop()


@pytest.mark.parametrize("kind", CONTROLLER_TYPES)
def test_every_controller_type_is_offered_with_only_its_own_gains(kind):
    """The controller choice lists every type the scenario accepts; each gain shows only for the types
    that use it (Γ and the regressor for l1 and mrac, Γ_a and K_D for slotine-li, the payload scale
    for computed-torque), l1-pc says its adaptation rate is set by the control period, not by Γ,
    and each type runs live."""
    app = DashboardApp(Settings().with_(controller_type=kind), host="127.0.0.1", port=free_port(), test_mode=True)
    try:
        p = app.panel.controller
        assert tuple(p.handles["controller_type"].options) == CONTROLLER_TYPES
        assert p.handles["log10_gamma"].visible == p.handles["regressor"].visible == (kind in ("l1", "mrac"))
        assert p.gamma_text.visible == p.handles["log10_gamma"].visible
        assert p.handles["omega_c"].visible == (kind in ("l1", "l1-pc", "reference-system"))
        assert p.handles["gamma_a"].visible == p.handles["k_d"].visible == (kind == "slotine-li")
        assert p.handles["payload_scale"].visible == (kind == "computed-torque")
        if kind == "l1-pc":
            assert "not by Γ" in p.note.content
        loop = headless(controller_type=kind, mode="sinusoid", log10_gamma=4.0)  # mrac diverges at 1 ms from Γ = 1e5
        run(loop, 2.0)
        assert loop.sim.status == "ok" and loop.sim.controller.kind == kind
    finally:
        app.stop()


def test_every_controller_type_names_the_gains_it_uses():
    """GAINS_BY_TYPE covers exactly the controller types, names only gains the panel has, and every
    type has a note or is l1 (the panel says what the chosen type does)."""
    from app.dashboard.controller_settings import CONTROLLER_GAINS, CONTROLLER_NOTES, GAINS_BY_TYPE
    assert set(GAINS_BY_TYPE) == set(CONTROLLER_TYPES) == set(CONTROLLER_NOTES)
    assert all(set(g) <= set(CONTROLLER_GAINS) for g in GAINS_BY_TYPE.values())
    assert all(CONTROLLER_NOTES[k] for k in CONTROLLER_TYPES if k != "l1")


def test_save_and_download_save_at_once_and_their_note_closes_itself(dash, dash_client):
    """Save scenario and Download data each start a download saved at once (no link left in a notification
    that never closes) and show one note that closes itself within seconds."""
    c = dash_client
    c.until(lambda m: m.get("type") == "ReplayDoneMessage")
    for button, name in (("Save scenario (YAML for l1arm run)", ".yaml"),
                         ("Download data (CSV of the plot window)", ".csv")):
        c.click(button)
        start = c.until(lambda m: m.get("type") == "FileTransferStartDownload" and m["filename"].endswith(name))
        assert start["save_immediately"] is True
        note = c.until(lambda m: m.get("type") == "NotificationShowMessage" and start["filename"] in str(m))
        assert note["props"]["auto_close_seconds"] is not None and note["props"]["auto_close_seconds"] <= 5.0


def test_h_hides_both_side_panels_and_brings_them_back(dash, dash_client):
    """The H command minimizes the control panel and the plots panel (two collapse messages), and again
    expands both."""
    c = dash_client
    c.until(lambda m: m.get("type") == "ReplayDoneMessage")
    for collapsed in (True, False):
        c.messages.clear()
        dash.toggle_panels()
        assert dash.panels_hidden is collapsed
        c.until(lambda m: sum(1 for x in c.messages if x.get("type") == "GuiSetPanelCollapsedMessage"
                              and x.get("collapsed") is collapsed) >= 2)
