"""What the dashboard streams to browsers: light enough for a slow renderer, and several clients at once."""

import pytest

from app.dashboard.app import DashboardApp
from app.dashboard.settings import Settings
from tests.viser_client import ViserTestClient, free_port, wait_for


@pytest.mark.parametrize("robot", ["paper-arm", "panda"])
def test_updates_are_light_enough_for_a_slow_renderer(robot):
    """Over 5 s: ≤ 200 KB/s on the wire in all and ≤ 10 plot updates per second (3 and 7 joints)."""
    dash = DashboardApp(Settings(robot=robot), host="127.0.0.1", port=free_port(), test_mode=True).start()
    c = ViserTestClient(dash.port)
    try:
        c.until(lambda m: m.get("type") == "ReplayDoneMessage")
        c.pump(2.0)
        plots = {m["uuid"] for m in c.messages if m.get("type") == "GuiUplotMessage"}
        b0 = c.bytes_received
        got = c.pump(5.0)
        rate = (c.bytes_received - b0) / 5.0
        plot_updates = sum(1 for m in got if m.get("type") == "GuiUpdateMessage" and m.get("uuid") in plots
                           and "data" in m.get("updates", {}))
        print(f"wire: {rate / 1000:.0f} KB/s, {plot_updates / len(plots) / 5.0:.1f} updates/s per plot")
        assert rate < 200_000, f"{rate / 1000:.0f} KB/s"
        assert 0 < plot_updates / len(plots) / 5.0 <= 10.0
    finally:
        c.close()
        dash.stop()


def test_three_clients_are_each_served_while_the_run_goes_on(dash):
    """With three clients receiving everything, each keeps receiving scene and plot updates, the simulation
    keeps stepping and nothing raises. (The real-time factor with clients attached depends on free CPU:
    `l1arm bench`, dashboard section.)"""
    import threading

    clients = [ViserTestClient(dash.port) for _ in range(3)]
    stop = threading.Event()
    got = [0, 0, 0]

    def drain(k, c):
        while not stop.is_set():
            got[k] += len(c.pump(0.2, keep=False))

    threads = [threading.Thread(target=drain, args=(k, c)) for k, c in enumerate(clients)]
    for t in threads:
        t.start()
    try:
        assert wait_for(lambda: min(got) > 0, timeout=60)
        before, t0 = list(got), dash.loop.sim.t
        assert wait_for(lambda: all(g > b for g, b in zip(got, before)) and dash.loop.sim.t > t0, timeout=60)
        assert dash.loop.errors == 0 and not dash.loop.halted_reason
        print(f"three clients: real-time factor {dash.loop.real_time_factor:.3f} (reported, not asserted)")
    finally:
        stop.set()
        for t in threads:
            t.join()
        for c in clients:
            c.close()
