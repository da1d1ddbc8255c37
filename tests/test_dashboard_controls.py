"""The dashboard's new controls and issue 11's dashboard items, against a real headless server."""

import math
import time

import numpy as np
import pytest
import yaml
from websockets.exceptions import InvalidStatus

from app.config import load_scenario, scenario_from_dict
from app.dashboard.app import DashboardApp
from app.dashboard.export import saved_scenario, scenario_yaml
from app.dashboard.allowed_values import MODES
from app.dashboard.settings import Settings
from app.dashboard.plot_buffer import PlotBuffer
from app.errors import DashboardArgumentError
from tests.headless_loop import headless, run
from tests.viser_client import ViserTestClient, free_port, wait_for

PLAY = ("❚❚ Pause", "▶ Play")


def _transfer(c: ViserTestClient, timeout: float = 10.0) -> tuple[str, bytes]:
    start = c.until(lambda m: m.get("type") == "FileTransferStartDownload", timeout=timeout)
    uuid, parts = start["transfer_uuid"], start["part_count"]
    c.until(lambda m: sum(1 for x in c.messages if x.get("type") == "FileTransferPart"
                          and x.get("transfer_uuid") == uuid) >= parts, timeout=timeout)
    chunks = sorted((m["part_index"], m["content"]) for m in c.messages
                    if m.get("type") == "FileTransferPart" and m.get("transfer_uuid") == uuid)
    return start["filename"], b"".join(c for _, c in chunks)


def test_play_pause_toggle_label_shows_the_state(dash, dash_client):
    """One Play/Pause button: a click pauses and its label becomes ▶ Play; another resumes (❚❚ Pause)."""
    c = dash_client
    uuid = c.gui_uuid_any(*PLAY)
    c.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": True}})
    assert wait_for(lambda: dash.loop.paused and dash.panel.play.label == "▶ Play")
    t = dash.loop.sim.t
    c.pump(0.3)
    assert dash.loop.sim.t == t
    c.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": True}})
    assert wait_for(lambda: not dash.loop.paused and dash.panel.play.label == "❚❚ Pause")
    assert wait_for(lambda: dash.loop.sim.t > t + 0.2)


def test_speed_choices_set_the_clock_rate(dash, dash_client):
    """The choices are ×1/8 … ×8; choosing ×4 makes the loop's target time run four times the wall clock and
    the run goes on. (That the loop follows its target: tests/test_dashboard_timing.py, on a controlled clock;
    the rate reached on this machine: `l1arm bench`.)"""
    c = dash_client
    m = c.until(lambda m: m.get("props", {}).get("label") == "Speed")
    assert m["props"]["options"] == ["×1/8", "×1/4", "×1/2", "×1", "×2", "×4", "×8"]
    c.set_gui("Speed", "×4")
    assert wait_for(lambda: dash.loop.settings.speed == 4.0)
    now = time.perf_counter()
    for _ in range(3):  # read again if the loop re-anchored its clock between the two readings
        t_now, t_later = dash.loop.target_time(now), dash.loop.target_time(now + 1.0)
        if dash.loop.target_time(now) == t_now:
            break
    assert t_later - t_now == pytest.approx(4.0)
    t0 = dash.loop.sim.t
    assert wait_for(lambda: dash.loop.sim.t > t0 + 0.5, timeout=30)


def test_hotkeys_are_registered_and_trigger_play_pause_reset_and_step(dash, dash_client):
    """space, r and → are registered commands (viser add_command); triggering them pauses, steps, resets
    (a Reset while paused stays paused: issue 21 item 8)."""
    c = dash_client
    c.until(lambda m: m.get("type") == "ReplayDoneMessage")
    cmds = {m["props"]["hotkey"]: m["uuid"] for m in c.messages if m.get("type") == "RegisterCommandMessage"}
    assert {"space", "R", "arrowright"} <= set(cmds)
    c.send({"type": "CommandTriggerMessage", "uuid": cmds["space"]})
    assert wait_for(lambda: dash.loop.paused)
    t = dash.loop.sim.t
    c.send({"type": "CommandTriggerMessage", "uuid": cmds["arrowright"]})
    assert wait_for(lambda: dash.loop.sim.t == pytest.approx(t + 0.001))
    c.send({"type": "CommandTriggerMessage", "uuid": cmds["R"]})
    assert wait_for(lambda: dash.loop.paused and dash.loop.sim.t < t, timeout=30)


@pytest.mark.parametrize("mode", MODES)
def test_saved_scenario_round_trips_through_the_strict_loader(mode):
    """The saved YAML loads back into the same Scenario, with a finite duration (the drag demo's hour: 30 s)."""
    s = Settings(mode=mode, robot="ur5", delay_ms=20.0, noise=0.01, alpha=-0.5).with_(log10_gamma=6.0, omega_c=9.0)
    sc = saved_scenario(s, load_scenario(mode).duration)
    back = scenario_from_dict(yaml.safe_load(scenario_yaml(sc)), "saved.yaml")
    assert back == sc
    assert back.duration <= 60.0 and back.controller.gamma == pytest.approx(1e6) and back.delay.seconds == 0.02


def test_save_scenario_downloads_yaml_that_l1arm_run_reproduces(dash, dash_client, tmp_path, capsys):
    """Save scenario sends a YAML file; `l1arm run FILE --json` runs it (exit 0) with the live settings."""
    from app.cli import main

    c = dash_client
    c.set_gui("Task", "trajectory tracking: step")
    c.set_gui("ωc [rad/s]", 9.0)
    assert wait_for(lambda: dash.loop.settings.mode == "step" and dash.loop.settings.controller.omega_c == 9.0)
    c.click("Save scenario (YAML for l1arm run)")
    name, content = _transfer(c)
    assert name == "l1arm-step-paper-arm.yaml"
    path = tmp_path / name
    path.write_bytes(content)
    assert yaml.safe_load(content)["controller"]["omega_c"] == 9.0
    capsys.readouterr()
    assert main(["run", str(path), "--set", "duration=2.0", "--json"]) == 0
    assert '"status": "ok"' in capsys.readouterr().out


def test_download_data_sends_the_plot_window_as_csv(dash, dash_client):
    """Download data sends the shown window as CSV: a header naming columns and units, rows within the window."""
    c = dash_client
    assert wait_for(lambda: dash.loop.sim.t > 1.0)
    c.click("Download data (CSV of the plot window)")
    name, content = _transfer(c)
    lines = content.decode().splitlines()
    assert name.endswith(".csv") and lines[0].startswith("t [s],q1 [rad]") and len(lines) > 20
    t = np.array([float(ln.split(",")[0]) for ln in lines[1:]])
    assert np.all(np.diff(t) > 0) and t[-1] - t[0] <= 10.0


def test_plot_window_choice_changes_the_window_sent(dash, dash_client):
    """Plot window 5 s sends at most 5 s of samples."""
    c = dash_client
    c.set_gui("Plot window", "5 s")
    c.set_gui("Speed", "×4")
    assert wait_for(lambda: dash.loop.window_s == 5.0)
    assert wait_for(lambda: dash.loop.sim.t > 7.0, timeout=15)
    win = dash.loop.plots.window(dash.loop.window_s)
    assert win["t"][-1] - win["t"][0] <= 5.0 and len(win["t"]) <= 200


def test_live_log_is_bounded_in_drag_mode(monkeypatch):
    """The default (drag) mode keeps no growing log: the plot ring stays at its size, nothing grows with time."""
    import functools
    import tracemalloc

    import app.dashboard.rewind as rewind_module
    from app.dashboard.history import History

    # the history (app/dashboard/history.py) replaces a snapshot every second: a 3 s one here, so that once
    # tracing has run 4 s every snapshot it holds was allocated under tracing and a replacement nets out (its
    # own 30 s bound is tested in tests/test_dashboard_history.py); the warm-up runs untraced (tracing slows
    # every allocation several times)
    monkeypatch.setattr(rewind_module, "History", functools.partial(History, history_s=3.0))
    loop = headless()
    run(loop, 32.0)  # past the 4 s initialisation, the plot ring (30 s) full
    tracemalloc.start()
    try:
        run(loop, 4.0)
        before = tracemalloc.take_snapshot()
        run(loop, 10.0)  # 10 000 periods: a record kept per period would be hundreds of kB
        grown = sum(s.size_diff for s in tracemalloc.take_snapshot().compare_to(before, "filename")
                    if s.size_diff > 0)
    finally:
        tracemalloc.stop()
    assert loop.rewind.history.history_s == 3.0
    assert len(loop.plots) == loop.plots.size == PlotBuffer(3).size
    assert grown < 100_000, f"{grown} B grew in 10 simulated s"


def test_refused_values_are_written_back_to_every_widget(dash):
    """NaN, ±inf, the string "false" for a checkbox, and a NaN or 4-vector wrist: each is refused, and the
    last good value is written back to the widget (or gizmo) of every client."""
    a, b = ViserTestClient(dash.port), ViserTestClient(dash.port)
    try:
        b.until(lambda m: m.get("type") == "ReplayDoneMessage")
        uuid = b.gui_uuid("ωc [rad/s]")
        for bad in (math.nan, math.inf, -math.inf):
            a.set_gui("ωc [rad/s]", bad)
            b.until(lambda m: m.get("type") == "GuiUpdateMessage" and m.get("uuid") == uuid
                    and m["updates"].get("value") == 12.0)
            b.messages.clear()
        assert dash.panel.controller.handles["omega_c"].value == 12.0 and dash.loop.sim.config.omega_c == 12.0
        a.set_gui("Base motion (eq. 30)", True)  # a real bool is taken
        assert wait_for(lambda: dash.loop.settings.base_motion is True)
        a.set_gui("Base motion (eq. 30)", "false")  # viser alone would cast it: bool("false") is True
        a.set_gui("Base motion (eq. 30)", False)  # then a real False, so we know the string was handled first
        assert wait_for(lambda: dash.loop.settings.base_motion is False)
        a.set_gui("Base motion (eq. 30)", "true")  # a string never flips the checkbox
        time.sleep(0.5)
        assert dash.panel.handles["base_motion"].value is False and dash.loop.settings.base_motion is False
        assert wait_for(lambda: dash.loop.sim.mode == "static", timeout=15)
        good = np.array(dash.scene.gizmo.position)

        def gizmo_back() -> bool:  # viser stores a malformed pose as it came until the callback replaces the gizmo
            shown = np.asarray(dash.scene.gizmo.position, dtype=float).reshape(-1)
            return shown.shape == (3,) and np.allclose(shown, good)

        for bad in ((math.nan, 0.0, 0.0), (0.1, 0.2, 0.3, 0.4)):
            a.send({"type": "TransformControlsUpdateMessage", "name": "/wrist_target", "wxyz": (1.0, 0.0, 0.0, 0.0),
                    "position": bad, "owner": ""})
            assert wait_for(gizmo_back)
        assert np.all(np.isfinite(dash.loop.sim.wrist_position()))
    finally:
        a.close()
        b.close()


def test_speed_and_slider_floods_through_the_server_lose_nothing(dash, dash_client):
    """60 Speed and ωc updates a second for 4 s through the websocket: the loop goes on stepping and ticking,
    raises nothing, ends with the last value sent in force, and its status keeps its measured figure.
    (Coalescing and timing under a flood on a controlled clock: tests/test_dashboard_timing.py; the
    real-time factor under a flood: `l1arm bench`.)"""
    c = dash_client
    c.until(lambda m: m.get("type") == "ReplayDoneMessage")
    speed, omega = c.gui_uuid("Speed"), c.gui_uuid("ωc [rad/s]")
    t0, ticks0, w0 = dash.loop.sim.t, dash.loop.ticks, time.monotonic()
    k = 0
    while time.monotonic() - w0 < 4.0:
        c.send({"type": "GuiUpdateMessage", "uuid": speed, "updates": {"value": "×1"}})
        c.send({"type": "GuiUpdateMessage", "uuid": omega, "updates": {"value": 10.0 + (k % 20) * 0.5}})
        k += 1
        c.pump(1.0 / 60.0)
    c.send({"type": "GuiUpdateMessage", "uuid": omega, "updates": {"value": 13.5}})
    assert wait_for(lambda: dash.loop.settings.controller.omega_c == 13.5, timeout=10)
    assert dash.loop.sim.t > t0 and dash.loop.ticks > ticks0 and dash.loop.errors == 0
    assert not dash.loop.halted_reason and "measured ×" in dash.loop.status_text()


def test_unbindable_host_is_a_one_line_error_before_anything_starts(capsys, monkeypatch):
    """`l1arm dashboard --host 999.1.1.1` (and an address not of this machine) exits 2 with one line, before a
    server or a simulation is built (no retry, no wait)."""
    import viser

    from app.cli import main

    def built(*_args, **_kwargs):
        raise AssertionError("a server was started for an address that cannot be bound")

    monkeypatch.setattr(viser, "ViserServer", built)
    for host in ("999.1.1.1", "192.0.2.1"):
        assert main(["dashboard", "--host", host]) == 2
        err = capsys.readouterr().err
        assert "--host" in err and err.count("\n") == 1
    with pytest.raises(DashboardArgumentError):
        DashboardApp(Settings(), host="999.1.1.1", port=free_port())


def _raw_handshake(port: int, host_header: str) -> str:
    """The status line of a websocket upgrade request sent by hand with the given Host header."""
    import socket

    import viser

    with socket.create_connection(("127.0.0.1", port), timeout=5) as s:
        s.sendall((f"GET / HTTP/1.1\r\nHost: {host_header}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                   "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
                   f"Sec-WebSocket-Protocol: viser-v{viser.__version__}\r\n\r\n").encode())
        return s.recv(200).decode(errors="replace")


def test_foreign_origin_handshake_is_refused(dash):
    """A websocket handshake from another site's page (Origin) or naming another host (DNS rebinding) gets 403."""
    for origin in ("http://evil.example", f"http://localhost:{dash.port + 1}"):
        with pytest.raises(InvalidStatus) as exc:
            ViserTestClient(dash.port, origin=origin)
        assert exc.value.response.status_code == 403
    assert _raw_handshake(dash.port, f"evil.example:{dash.port}").startswith("HTTP/1.1 403")
    assert _raw_handshake(dash.port, f"127.0.0.1:{dash.port}").startswith("HTTP/1.1 101")
    for origin in (f"http://127.0.0.1:{dash.port}", None):
        c = ViserTestClient(dash.port, origin=origin)
        c.until(lambda m: m.get("type") == "ReplayDoneMessage")
        c.close()
    assert dash.origin_policy.refused == 3


def test_allowed_origin_lets_a_proxied_dashboard_in():
    """--allow-origin https://robots.example.org admits that origin (and still refuses others)."""
    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True,
                       allowed_origins=("https://robots.example.org",))
    try:
        c = ViserTestClient(app.port, origin="https://robots.example.org")
        c.until(lambda m: m.get("type") == "ReplayDoneMessage")
        c.close()
        with pytest.raises(InvalidStatus):
            ViserTestClient(app.port, origin="https://evil.example")
    finally:
        app.stop()


def test_huge_text_value_is_not_echoed_whole_in_a_notification(dash, dash_client):
    """A 20 MB string sent to the Robot dropdown is refused; the notification quotes at most 80 characters of it."""
    c = dash_client
    c.set_gui("Robot", "x" * 20_000_000)
    m = c.until(lambda m: m.get("type") == "NotificationShowMessage" and "refused" in str(m).lower(), timeout=20)
    assert len(m["props"]["body"]) < 300
    assert dash.loop.settings.robot == "paper-arm"


def _choose_type(c, label: str, kind: str) -> None:
    """Choose ``kind`` in the controller-type dropdown ``label`` (the dropdown, not the folder of that name)."""
    dropdown = c.until(lambda m: m.get("type", "").startswith("GuiDropdown")
                       and m.get("props", {}).get("label") == label)["uuid"]
    c.send({"type": "GuiUpdateMessage", "uuid": dropdown, "updates": {"value": kind}})


@pytest.mark.parametrize("folder", ["main", "ghost"])
def test_two_gains_moved_back_to_back_both_arrive(dash, dash_client, folder):
    """Γ_a then K_D sent at once, 30 times over: every pair is in force afterwards, and the widgets show
    it. Each gain is handed over alone, and a value a browser set is not overwritten by an older one
    the simulation thread applies meanwhile (it lost about one change in five before: stop 25)."""
    c = dash_client
    prefix, loop = ("", lambda: dash.loop.settings.controller) if folder == "main" else \
        ("Ghost ", lambda: dash.loop.ghost.settings.controller)
    handles = (dash.panel.controller if folder == "main" else dash.panel.ghost.controller).handles
    if folder == "ghost":
        c.set_gui("Ghost on", True)
        assert wait_for(lambda: dash.loop.ghost.settings.on)
    _choose_type(c, "Ghost type" if folder == "ghost" else "Controller", "slotine-li")
    assert wait_for(lambda: loop().controller_type == "slotine-li")
    for i in range(30):
        gamma_a, k_d = 1.0 + i % 20, 1.0 + i % 7
        c.set_gui(prefix + "Γ_a (adaptation gain)", gamma_a)
        c.set_gui(prefix + "K_D [N m s/rad]", k_d)
        assert wait_for(lambda: (loop().gamma_a, loop().k_d) == (gamma_a, k_d)
                        and (handles["gamma_a"].value, handles["k_d"].value) == (gamma_a, k_d)), (i, loop())


def test_model_based_gains_act_live_and_are_saved(dash, dash_client, tmp_path, capsys):
    """Through the server: choosing slotine-li shows Γ_a and K_D, moving them changes the running
    controller's gains without a reset (same Simulation, time goes on) and the plant's servo follows
    K_D; out-of-range values are clamped; the saved YAML carries the section and `l1arm run` runs it."""
    from app.cli import main

    c = dash_client
    c.set_gui("Task", "trajectory tracking: sinusoid")
    assert wait_for(lambda: dash.loop.settings.mode == "sinusoid")
    _choose_type(c, "Controller", "slotine-li")
    folder = dash.panel.controller
    assert wait_for(lambda: dash.loop.sim.engine.kind == "slotine-li"  # the widgets are shown after the swap
                    and folder.handles["gamma_a"].visible and not folder.handles["log10_gamma"].visible)
    sim, t0 = dash.loop.sim, dash.loop.sim.t
    c.set_gui("Γ_a (adaptation gain)", 500.0)  # past the range's top: clamped
    c.set_gui("K_D [N m s/rad]", 8.0)
    # the simulation thread sets the config, then the servo: this thread waits for both
    assert wait_for(lambda: sim.config.slotine_li.k_d == 8.0 and sim.config.slotine_li.gamma_a == 50.0
                    and sim.engine.servo.tolist() == [-8.0])
    assert wait_for(lambda: sim.t > t0) and dash.loop.sim is sim  # the same run goes on (no reset)
    assert wait_for(lambda: folder.handles["gamma_a"].value == 50.0)
    c.click("Save scenario (YAML for l1arm run)")
    name, content = _transfer(c)
    saved = yaml.safe_load(content)["controller"]
    assert saved["type"] == "slotine-li" and saved["slotine_li"]["gamma_a"] == 50.0 and saved["slotine_li"]["k_d"] == 8.0
    path = tmp_path / name
    path.write_bytes(content)
    capsys.readouterr()
    assert main(["run", str(path), "--set", "duration=1.0", "--json"]) == 0
    assert '"controller": "slotine-li"' in capsys.readouterr().out
