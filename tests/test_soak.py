"""Soak: a few minutes of random slider changes, choices, buttons and drags against a live dashboard."""

import math
import os
import random
import time

import numpy as np
import pytest

from app.dashboard.app import DashboardApp
from app.dashboard.params import MODE_LABELS, RANGES, Settings
from tests.viser_client import ViserTestClient, free_port, wait_for

SOAK_SECONDS = float(os.environ.get("L1ARM_SOAK_SECONDS", "120"))
SLIDERS = {"log10 Γ": "log10_gamma", "ωc [rad/s]": "omega_c", "Delay [ms]": "delay_ms",
           "Velocity noise [rad/s]": "noise", "F_cr [N]": "f_cr", "V_cr [m/s]": "v_cr", "Speed ×": "speed",
           "Step α [rad]": "alpha"}
CHOICES = {"Controller": ["l1", "pd", "reference-system"], "Regressor": ["running-max", "instantaneous"],
           "Delay acts on": ["adaptive", "total"], "Task": list(MODE_LABELS.values())}


def _rss_mb() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return math.nan


@pytest.mark.soak
def test_random_use_for_minutes_keeps_serving_with_bounded_memory():
    """Random input for minutes: no exception in the simulation thread, the server serves, memory stays bounded."""
    rng = random.Random(0)
    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True).start()
    c = ViserTestClient(app.port)
    try:
        c.until(lambda m: m.get("type") == "ReplayDoneMessage")
        uuids = {label: c.gui_uuid(label) for label in list(SLIDERS) + list(CHOICES) + ["Reset", "Pause", "Resume",
                                                                                      "Step (one period)", "Robot"]}
        start = time.monotonic()
        rss_warm = None
        actions = 0
        while time.monotonic() - start < SOAK_SECONDS:
            if rss_warm is None and time.monotonic() - start > min(20.0, SOAK_SECONDS / 3):
                rss_warm = _rss_mb()
            r = rng.random()
            if r < 0.45:
                label = rng.choice(list(SLIDERS))
                lim = RANGES[SLIDERS[label]]
                value = rng.choice([rng.uniform(lim.low, lim.high), lim.high * 10, -1e9, math.nan, math.inf])
                c.send({"type": "GuiUpdateMessage", "uuid": uuids[label], "updates": {"value": value}})
            elif r < 0.6:
                label = rng.choice(list(CHOICES))
                c.send({"type": "GuiUpdateMessage", "uuid": uuids[label],
                        "updates": {"value": rng.choice(CHOICES[label])}})
            elif r < 0.62:
                c.send({"type": "GuiUpdateMessage", "uuid": uuids["Robot"],
                        "updates": {"value": rng.choice(["paper-arm", "paper-arm", "ur5", "panda", "/etc/passwd"])}})
            elif r < 0.7:
                label = rng.choice(["Reset", "Pause", "Resume", "Resume", "Step (one period)"])
                c.send({"type": "GuiUpdateMessage", "uuid": uuids[label], "updates": {"value": True}})
            else:
                p = np.array([rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-0.2, 0.7)])
                c.send({"type": "TransformControlsUpdateMessage", "name": "/wrist_target",
                        "wxyz": (1.0, 0.0, 0.0, 0.0), "position": tuple(p.tolist()), "owner": ""})
            actions += 1
            c.pump(0.05)
            c.messages.clear()
        rss_end = _rss_mb()
        assert app.loop.errors == 0
        assert actions > 100
        # the server still serves a fresh client, and Reset still recovers the run
        d = ViserTestClient(app.port)
        d.until(lambda m: m.get("type") == "ReplayDoneMessage")
        d.click("Reset")
        d.click("Resume")
        t0 = app.loop.sim.t
        assert wait_for(lambda: app.loop.sim.t > t0 + 0.2 or app.loop.sim.t < t0, timeout=15)
        d.close()
        assert rss_end - rss_warm < 200.0, f"RSS grew from {rss_warm:.0f} MB to {rss_end:.0f} MB"
    finally:
        c.close()
        app.stop()
