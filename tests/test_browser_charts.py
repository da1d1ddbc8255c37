"""The live charts in a real browser: every chart's x axis stays on its own data (issue 21 item 1)."""

import time

import pytest

from app.dashboard.app import DashboardApp
from app.dashboard.allowed_values import MODE_LABELS
from app.dashboard.settings import Settings
from tests.browser_session import CHARTS_JS, MARKS, browser_on, pick, stall
from tests.margin_stubs import cheap_job
from tests.viser_client import free_port, wait_for

pytestmark = MARKS


def _off_their_data(page, window_s: float) -> list[dict]:
    """The charts whose x range does not hold all their data or is not the plot window wide."""
    return [c for c in page.evaluate(CHARTS_JS)
            if not (c["min"] <= c["first"] and c["last"] <= c["max"]
                    and c["max"] - c["min"] == pytest.approx(window_s, rel=1e-3))]


def _caught_up(page, window_s: float) -> bool:
    """Whether every chart holds its data in a window ``window_s`` wide once the page has worked off what
    arrived while it stalled (10 s of load-stretched wall time; the drift this guards against stayed)."""
    return wait_for(lambda: not _off_their_data(page, window_s), timeout=10)


def _settle(page, app, done) -> None:
    """Wait for the server-side change ``done``, then stall the page twice while updates arrive (the
    drift came when the main thread fell behind) and let it catch up."""
    assert wait_for(done, timeout=15)
    for _ in range(2):
        stall(page, 600)
        time.sleep(0.4)
    time.sleep(0.6)  # two plot updates (5 Hz) after the last stall


def test_every_chart_x_range_holds_its_data_after_task_window_reset_and_ghost_changes():
    """After a task switch, a plot-window change, a Reset and a ghost change, each with the page's main
    thread stalled while updates arrive, every chart's x range holds all its data and is the plot window
    wide (viser 1.1.1's relative x bounds drifted to −18 s, 30,000 s, 1e5 s)."""
    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True, margin_job=cheap_job).start()
    try:
        with browser_on(app) as page:
            loop = app.loop
            time.sleep(2.0)
            old = loop.sim  # the settings change before the rebuild: wait for the new run
            pick(page, "Task", MODE_LABELS["sinusoid"])
            _settle(page, app, lambda: loop.sim is not old and loop.settings.mode == "sinusoid" and loop.sim.t > 1.0)
            assert wait_for(lambda: len(page.evaluate(CHARTS_JS)) == 4 and not _off_their_data(page, 10.0),
                            timeout=10), _off_their_data(page, 10.0)
            pick(page, "Plot window", "5 s")
            _settle(page, app, lambda: loop.window_s == 5.0 and loop.sim.t > 6.0)
            assert _caught_up(page, 5.0), _off_their_data(page, 5.0)
            page.get_by_role("button", name="Reset", exact=True).click()
            _settle(page, app, lambda: 1.0 < loop.sim.t < 5.0)
            assert _caught_up(page, 5.0), _off_their_data(page, 5.0)
            page.get_by_text("Ghost controller", exact=True).first.click()
            page.get_by_text("Ghost on", exact=True).click()
            _settle(page, app, lambda: loop.ghost.running)
            assert wait_for(lambda: len(page.evaluate(CHARTS_JS)) == 5, timeout=10)
            assert any(c["title"].startswith("tracking error") for c in page.evaluate(CHARTS_JS))
            assert _caught_up(page, 5.0), _off_their_data(page, 5.0)
    finally:
        app.stop()


#: each chart's box and its legend's box and overflow (viser's uPlot testpoints)
LEGENDS_JS = """() => Object.values((window.__viserTestpoints || {}).uplots || {}).map(v => {
    const root = v.chart.root.getBoundingClientRect(), l = v.chart.root.querySelector('.u-legend');
    const box = l.getBoundingClientRect();
    return {title: v.chart.root.querySelector('.u-title').textContent, inside: box.left >= root.left - 0.5
            && box.right <= root.right + 0.5 && box.bottom <= root.bottom + 0.5,
            overflow: l.scrollWidth - l.clientWidth, entries: l.querySelectorAll('.u-series').length};})"""


def test_at_1280x720_every_legend_of_a_7_joint_arm_with_a_ghost_fits_its_chart():
    """The widest legends (the panda's 7 joints, q and qd, u and the ghost's g1…g7) lie wholly in their
    charts at 1280×720 with both side panels, nothing scrolled or cut."""
    app = DashboardApp(Settings(robot="panda", mode="sinusoid"), host="127.0.0.1", port=free_port(),
                       test_mode=True, margin_job=cheap_job).start()
    try:
        with browser_on(app, 1280, 720) as page:
            page.get_by_text("Ghost controller", exact=True).first.click()
            page.get_by_text("Ghost on", exact=True).click()
            assert wait_for(lambda: app.plots.ghost and app.plots.n == 7, timeout=60)
            # once the page has laid out the rebuilt charts (u1…u7 and g1…g7 in the u chart's legend)
            assert wait_for(lambda: len(legends := page.evaluate(LEGENDS_JS)) == 5 and all(
                c["entries"] >= 14 for c in legends if c["title"].startswith("adaptive")), timeout=30)
            time.sleep(0.5)  # a settled layout: the check below is of the page at rest, not mid-reflow
            legends = page.evaluate(LEGENDS_JS)
            assert all(c["inside"] and c["overflow"] <= 0 for c in legends), legends
    finally:
        app.stop()
