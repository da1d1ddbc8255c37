"""Soak: the default (drag) mode, the ghost on, under a flood of random slider values, choices, buttons and drags.

CI runs it for ``L1ARM_SOAK_SECONDS`` (default 60 s); by hand, ``L1ARM_SOAK_SECONDS=600`` gives the
10-minute run. Memory is measured after a warm-up (robots loaded, rings full) and at the end.
Measured once by hand (2026-12-14, default drag mode, one client attached, 10 minutes): RSS 169.4 MB
at start, 172.9 MB after 10 min (172.1 MB after 2 min: flat).
"""

import math
import os
import random
import time

import pytest

from app.dashboard.app import DashboardApp
from app.dashboard.allowed_values import MODE_LABELS, RANGES, SPEEDS
from app.dashboard.settings import Settings
from controllers import CONTROLLER_TYPES
from app.dashboard.load_deadline import load_stretch
from tests.viser_client import ViserTestClient, free_port, wait_for

SOAK_SECONDS = float(os.environ.get("L1ARM_SOAK_SECONDS", "60"))
RSS_GROWTH_BOUND_MB = 40.0  # after warm-up; a leak of one record per period would pass this in minutes
SLIDERS = {"log10 Γ": "log10_gamma", "ωc [rad/s]": "omega_c", "Delay [ms]": "delay_ms",
           "Velocity noise [rad/s]": "noise", "F_cr [N]": "f_cr", "V_cr [m/s]": "v_cr", "Step α [rad]": "alpha",
           "Ghost log10 Γ": "log10_gamma", "Ghost ωc [rad/s]": "omega_c"}
CHOICES = {"Controller": ["l1", "pd", "reference-system"], "Regressor": ["running-max", "instantaneous"],
           "Delay acts on": ["adaptive", "total"], "Speed": list(SPEEDS) + ["×1000", 3],
           "Plot window": ["5 s", "10 s", "30 s", "1 h"],
           "Ghost type": list(CONTROLLER_TYPES) + ["banana"], "Ghost regressor": ["running-max", "instantaneous", 7]}
BUTTONS = ["Reset", "Step (one period)", "Reset view", "Download data (CSV of the plot window)"]


def _rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return math.nan


@pytest.mark.soak
def test_default_mode_under_a_client_flood_keeps_serving_with_flat_memory():
    """Drag mode with the ghost on, random input ~20/s (values out of range, NaN, inf, wrong types, drags,
    buttons, ghost types and gains, the ghost rarely off and on) and a rare task change, the margin worker
    cancelled and restarted by the changes: no exception in the simulation thread or the ghost, the server
    serves, the ghost runs at the end, the margin searches ran, RSS grows less than the bound."""
    rng = random.Random(0)
    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True).start()
    c = ViserTestClient(app.port)
    try:
        c.until(lambda m: m.get("type") == "ReplayDoneMessage")
        labels = list(SLIDERS) + list(CHOICES) + BUTTONS + ["Task", "Robot", "Base motion (eq. 30)", "Ghost on"]
        uuids = {label: c.gui_uuid(label) for label in labels}
        uuids["play"] = c.gui_uuid_any("❚❚ Pause", "▶ Play")
        c.send({"type": "GuiUpdateMessage", "uuid": uuids["Ghost on"], "updates": {"value": True}})
        assert wait_for(lambda: app.loop.ghost.running)
        start = time.monotonic()
        warm = min(15.0, SOAK_SECONDS / 4)
        rss_warm = None
        actions = 0
        while time.monotonic() - start < SOAK_SECONDS:
            if rss_warm is None and time.monotonic() - start > warm:
                rss_warm = _rss_mb()
            r = rng.random()
            if r < 0.45:
                label = rng.choice(list(SLIDERS))
                lim = RANGES[SLIDERS[label]]
                value = rng.choice([rng.uniform(lim.low, lim.high), lim.high * 10, -1e9, math.nan, math.inf, "x"])
                c.send({"type": "GuiUpdateMessage", "uuid": uuids[label], "updates": {"value": value}})
            elif r < 0.6:
                label = rng.choice(list(CHOICES))
                c.send({"type": "GuiUpdateMessage", "uuid": uuids[label],
                        "updates": {"value": rng.choice(CHOICES[label])}})
            elif r < 0.61:  # rarely leave the default mode, and come back at once
                c.send({"type": "GuiUpdateMessage", "uuid": uuids["Task"],
                        "updates": {"value": rng.choice(list(MODE_LABELS.values()))}})
                c.send({"type": "GuiUpdateMessage", "uuid": uuids["Task"], "updates": {"value": MODE_LABELS["drag"]}})
            elif r < 0.62:
                c.send({"type": "GuiUpdateMessage", "uuid": uuids[rng.choice(["Base motion (eq. 30)", "Ghost on"])],
                        "updates": {"value": rng.choice([True, False, "false", 1])}})
            elif r < 0.66:
                label = rng.choice(BUTTONS + ["play"])
                c.send({"type": "GuiUpdateMessage", "uuid": uuids[label], "updates": {"value": True}})
            else:
                p = [rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-0.2, 0.7)]
                p = rng.choice([p, p, p, [math.nan, 0.0, 0.0], p + [1.0]])
                c.send({"type": "TransformControlsUpdateMessage", "name": "/wrist_target",
                        "wxyz": (1.0, 0.0, 0.0, 0.0), "position": tuple(p), "owner": ""})
            actions += 1
            c.pump(0.05)
            c.messages.clear()
        rss_end = _rss_mb()
        print(f"soak {SOAK_SECONDS:.0f} s, {actions} actions: RSS {rss_warm:.1f} MB after warm-up, {rss_end:.1f} MB at the end")
        assert app.loop.errors == 0 and app.loop.ghost.errors == 0
        assert app.margin.started >= 2  # the worker process was started, and restarted by the flood
        # a flood: 10 actions a second of expected CPU (each pumps 50 ms of the server's messages)
        assert actions * load_stretch() > 10 * SOAK_SECONDS, (actions, load_stretch())
        d = ViserTestClient(app.port)  # the server still serves a fresh client, and Reset still recovers the run
        d.until(lambda m: m.get("type") == "ReplayDoneMessage")
        d.set_gui("Ghost on", True)
        d.set_gui("Ghost type", "pd")
        sim_before = app.loop.sim
        d.click("Reset")
        assert wait_for(lambda: app.loop.sim is not sim_before, timeout=15)  # rebuilt from the initial state
        if app.loop.paused:  # the flood's last Pause or Step: a Reset keeps a user's pause, ▶ Play runs it
            d.send({"type": "GuiUpdateMessage", "uuid": uuids["play"], "updates": {"value": True}})
        assert wait_for(lambda: not app.loop.paused and app.loop.sim.t > 0.2, timeout=15)
        assert wait_for(lambda: app.loop.ghost.running and app.loop.ghost.sim.k == app.loop.sim.k, timeout=5)
        d.close()
        assert rss_end - rss_warm < RSS_GROWTH_BOUND_MB, f"RSS grew from {rss_warm:.0f} MB to {rss_end:.0f} MB"
    finally:
        c.close()
        app.stop()
