"""The live charts' axes, decided on the server: the x range of each update and the y ranges' units."""

import numpy as np
import pytest

from app.dashboard.app import DashboardApp
from app.dashboard.settings import Settings
from app.dashboard.plots import x_range
from tests.viser_client import free_port


@pytest.mark.parametrize("first, last, window", [(0.0, 3.2, 10.0), (20.0, 30.0, 10.0), (20.02, 30.0, 10.0),
                                                 (100.0, 129.98, 30.0)])
def test_x_range_is_the_window_wide_and_holds_every_sample(first, last, window):
    """The x range sent with an update is the plot window wide and holds the first and the last sample."""
    t = np.linspace(first, last, 50)
    lo, hi = x_range(t, window)
    assert hi - lo == pytest.approx(window) and lo <= first and last <= hi


def test_every_update_sends_its_x_range_with_the_data():
    """Each chart's scales carry an explicit x range (auto off) matching the data of the update just sent."""
    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True)
    try:
        n = 3
        for t0 in (0.0, 40.0, 2.0):  # forward, then back (a Reset)
            t = np.linspace(t0, t0 + 12.0, 100, dtype=np.float32)
            z = np.zeros((100, n), dtype=np.float32)
            win = {"t": t, "q": z, "qd": z, "u": z, "r_tilde": z, "force": t * 0, "speed": t * 0}
            app.plots.update(win, 0.05, 0.05, window_s=10.0)
            for key, handle in app.plots.handles.items():
                x = handle.scales["x"]
                assert x["auto"] is False and tuple(x["range"]) == x_range(t, 10.0), key
    finally:
        app.stop()


def test_r_tilde_plot_is_drawn_in_a_readable_unit():
    """r̃ of a few 1e-6 rad/s is drawn in 10^-6 rad/s with a range of a few units, not one tick on a band."""
    from app.dashboard.plots import next_range

    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True)
    try:
        n = 3
        t = np.linspace(0.0, 1.0, 50, dtype=np.float32)
        r = (3e-6 * np.sin(np.outer(t, np.ones(n)) * 20)).astype(np.float32)
        z = np.zeros((50, n), dtype=np.float32)
        win = {"t": t, "q": z, "qd": z, "u": z, "r_tilde": r, "force": t * 0, "speed": t * 0}
        app.plots.update(win, 0.05, 0.05)
        assert app.plots.handles["r_tilde"].title.endswith("[10^-6 rad/s]")
        lo, hi = app.plots._ranges["r_tilde"]
        assert -5 <= lo < -2.9 and 2.9 < hi <= 5
        assert next_range(None, -5.1, -0.01)[1] >= 0.0  # the top of u's range is above its data: no clipped tick
    finally:
        app.stop()


def test_a_zero_or_round_off_signal_is_drawn_flat_on_a_readable_axis():
    """pd's u ≡ 0 gets a y range 0.1 N m wide around 0 (ticks ±0.05, not "0, 0, -0"); r̃ of 1e-18 rad/s
    stays in rad/s on a span of 1 (round-off is not drawn as a signal in 10^-18 rad/s)."""
    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True)
    try:
        n = 3
        t = np.linspace(0.0, 1.0, 50, dtype=np.float32)
        z = np.zeros((50, n), dtype=np.float32)
        win = {"t": t, "q": z, "qd": z, "u": z, "r_tilde": z + np.float32(1e-18), "force": t * 0, "speed": t * 0}
        app.plots.update(win, 0.05, 0.05)
        lo, hi = app.plots._ranges["u"]
        assert lo < 0.0 < hi and hi - lo >= 0.1 and hi - lo <= 0.2
        assert app.plots.handles["r_tilde"].title.endswith("[rad/s]")
        lo, hi = app.plots._ranges["r_tilde"]
        assert hi - lo >= 1.0
    finally:
        app.stop()


@pytest.mark.parametrize("samples", [0, 1])
def test_a_window_of_under_two_samples_blanks_the_charts(samples):
    """After a Reset while paused the window has 0 or 1 sample: every chart drops the previous run's
    data (only NaN beyond the time column), its x range starts at the new run's first sample."""
    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True)
    try:
        n = 3

        def win(t):
            z = np.ones((len(t), n), dtype=np.float32)
            return {"t": t, "q": z, "qd": z, "u": z, "r_tilde": z, "force": t * 0 + 1, "speed": t * 0 + 1}

        app.plots.update(win(np.linspace(0.0, 12.0, 100, dtype=np.float32)), 0.05, 0.05, window_s=10.0)
        app.plots.update(win(np.zeros(samples, dtype=np.float32)), 0.05, 0.05, window_s=10.0)
        for key, handle in app.plots.handles.items():
            assert all(np.all(np.isnan(np.asarray(c))) for c in handle.data[1:]), key
            assert tuple(handle.scales["x"]["range"]) == (0.0, 10.0), key
    finally:
        app.stop()
