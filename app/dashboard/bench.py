"""``l1arm bench``'s dashboard section: the real-time factor the live run reaches on this machine.

A real dashboard (127.0.0.1, the default drag task and the real margin worker) with one headless
client attached (``probe_client``) is measured over ``seconds`` of wall time in three phases:
alone, with the ghost on (pd), and under a slider flood (60 Speed and ωc messages a second through
the websocket, as tests/test_dashboard_controls.py sends). Each phase reports the simulated seconds
per wall second over the phase, the slowest and mean of the loop's own 1 s factors sampled at
4 Hz, whether "cannot keep up" was raised, and the dashboard process's CPU share. These figures
depend on free CPU: they are reported, never asserted (tests check the behaviour on a controlled
clock: tests/test_dashboard_timing.py).
"""

from __future__ import annotations

import contextlib
import io
import time

from .app import DashboardApp
from .probe_client import ProbeClient, free_port
from .settings import Settings

PHASES = ("alone", "ghost on (pd)", "slider flood (60/s)")


def _measure(app: DashboardApp, client: ProbeClient, seconds: float, flood: tuple[str, str] | None) -> dict:
    loop = app.loop
    t0, w0, c0 = loop.sim.t, time.perf_counter(), time.process_time()
    factors, behind, k = [], False, 0
    next_sample = w0
    while (now := time.perf_counter()) - w0 < seconds:
        if flood is not None:
            speed, omega = flood
            client.send({"type": "GuiUpdateMessage", "uuid": speed, "updates": {"value": "×1"}})
            client.send({"type": "GuiUpdateMessage", "uuid": omega, "updates": {"value": 10.0 + (k % 20) * 0.5}})
            k += 1
        client.pump(1.0 / 60.0, keep=False)
        if now >= next_sample:
            next_sample = now + 0.25
            factors.append(loop.real_time_factor)
            behind = behind or loop.behind
    wall = time.perf_counter() - w0
    return {"real_time_factor": (loop.sim.t - t0) / wall / loop.settings.speed, "wall_s": wall,
            "slowest_1s_factor": min(factors), "mean_1s_factor": sum(factors) / len(factors),
            "cannot_keep_up_seen": behind, "dashboard_cpu_share": (time.process_time() - c0) / wall,
            "messages_sent": 2 * k, "halted": loop.halted_reason}


def dashboard_bench(seconds: float = 10.0) -> dict:
    """The three phases on the default settings, one dashboard; stopped afterwards."""
    with contextlib.redirect_stdout(io.StringIO()):  # viser's banner would break `l1arm bench --json`
        app = DashboardApp(Settings(), host="127.0.0.1", port=free_port()).start()  # full rendering, real margin worker
    client = ProbeClient(app.port)
    try:
        client.until(lambda m: m.get("type") == "ReplayDoneMessage", timeout=60)
        client.pump(2.0, keep=True)  # the first scene and meshes
        rows = {PHASES[0]: _measure(app, client, seconds, None)}
        client.set_gui("Ghost on", True)
        client.pump(1.0, keep=False)
        rows[PHASES[1]] = _measure(app, client, seconds, None)
        client.set_gui("Ghost on", False)
        flood = (client.gui_uuid("Speed"), client.gui_uuid("ωc [rad/s]"))
        rows[PHASES[2]] = _measure(app, client, seconds, flood)
    finally:
        client.close()
        with contextlib.redirect_stdout(io.StringIO()):
            app.stop()
    return {"seconds": seconds, "task": app.settings.mode, "robot": app.settings.robot, "phases": rows}


def format_dashboard(d: dict) -> str:
    lines = [f"dashboard ({d['robot']}, {d['task']} task, one headless client, {d['seconds']:g} s per phase; "
             "1.00 = keeps the wall clock)"]
    for name, r in d["phases"].items():
        lines.append(f"  {name:20s} real time ×{r['real_time_factor']:.3f}  1 s windows: slowest "
                     f"{r['slowest_1s_factor']:.3f}, mean {r['mean_1s_factor']:.3f}"
                     f"{'  (cannot keep up raised)' if r['cannot_keep_up_seen'] else ''}  "
                     f"dashboard CPU {r['dashboard_cpu_share']:.2f} cores")
    return "\n".join(lines)
