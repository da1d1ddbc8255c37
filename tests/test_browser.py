"""The dashboard in a real browser: Debian chromium driven by playwright (never `playwright install`)."""

import re
import time
from pathlib import Path

import numpy as np
import pytest

from app.dashboard.app import DashboardApp
from app.dashboard.settings import Settings
from tests.browser_session import ARTIFACTS, MARKS, browser_on, fill_slider, page_pixel
from tests.margin_stubs import cheap_job
from tests.viser_client import free_port, wait_for

pytestmark = MARKS


@pytest.fixture(scope="module")
def browser_page():
    # the margin's searches cheap (3 s horizon): the page gets its number in seconds (the real ones: README)
    app = DashboardApp(Settings(), host="127.0.0.1", port=free_port(), test_mode=True, margin_job=cheap_job).start()
    try:
        with browser_on(app) as page:
            yield app, page
    finally:
        app.stop()


def test_page_draws_canvas_and_panel(browser_page):
    """The page shows the three.js canvas with a size and the panel's labels; a screenshot is saved."""
    app, page = browser_page
    box = page.locator('canvas[data-engine^="three.js"]').bounding_box()
    assert box["width"] > 400 and box["height"] > 300
    for label in ("log10 Γ", "ωc [rad/s]", "Delay [ms]", "F_cr [N]"):
        assert page.get_by_text(label, exact=True).count() >= 1
    time.sleep(1.5)
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "dashboard.png"))
    assert (ARTIFACTS / "dashboard.png").stat().st_size > 20_000


def test_q_and_u_plots_are_fully_visible_without_scrolling_at_1440x900(browser_page):
    """At 1440×900 the q/qd and u charts lie wholly inside the viewport, beside a 3D view at least 500 px wide."""
    app, page = browser_page
    time.sleep(2.0)
    for title in ("q (solid) and qd (dashed) [rad]", "adaptive torque u [N m]"):
        chart = page.locator("div.uplot").filter(has=page.get_by_text(title, exact=True)).first
        boxes = []  # the chart is redrawn with each plot update: read its box between two redraws
        assert wait_for(lambda: boxes.append(chart.bounding_box(timeout=2000)) or boxes[-1] is not None, timeout=20), title
        box = boxes[-1]
        assert box["y"] >= 0 and box["y"] + box["height"] <= 900 and box["x"] + box["width"] <= 1440, (title, box)
        assert box["height"] > 150
    view = page.locator('canvas[data-engine^="three.js"]').bounding_box()
    assert view["width"] >= 500 and view["height"] >= 800


def test_shown_time_stays_within_a_second_of_the_simulation(browser_page):
    """What the page shows (the status's t) is within a second of the simulation's time, sampled over 5 s:
    the simulation's time when the page is asked against the time the page shows (the page answers
    later still, so playwright's round trip under load is not counted as the page's lag)."""
    import re

    app, page = browser_page
    worst = 0.0
    for _ in range(10):
        asked = app.loop.sim.t
        text = page.locator("text=/^t = [0-9.]+ s/").first.inner_text()
        shown = float(re.match(r"t = ([0-9.]+) s", text).group(1))
        worst = max(worst, asked - shown)
        time.sleep(0.5)
    assert worst < 1.0, worst


def test_gamma_slider_changes_controller_gamma(browser_page):
    """Typing 6 into the log10 Γ slider's box sets the running controller's Γ to 1e6."""
    app, page = browser_page
    fill_slider(page, "log10 Γ", "6")
    assert wait_for(lambda: app.loop.sim.config.gamma == pytest.approx(1e6), timeout=10)
    fill_slider(page, "log10 Γ", "5")
    assert wait_for(lambda: app.loop.sim.config.gamma == pytest.approx(1e5), timeout=10)


def test_dragging_the_gizmo_moves_target_and_arm_follows(browser_page):
    """A real mouse drag of the wrist gizmo's x arrow moves the target, switches the mode to following (status too),
    and the arm moves to it."""
    app, page = browser_page
    sim = app.loop.sim
    assert wait_for(lambda: app.loop.sim.mode == "static", timeout=20)
    client = next(iter(app.server.get_clients().values()))
    cam = client.camera
    gizmo = app.scene.gizmo
    origin = np.array(gizmo.position)
    on_arrow = origin + np.array([0.85 * app.scene._gizmo_scale, 0.0, 0.0])
    start = page_pixel(page, cam, on_arrow)
    ahead = page_pixel(page, cam, on_arrow + [0.05, 0.0, 0.0])
    drags = app.scene.drags
    ee0 = sim.ee_position
    page.mouse.move(*start)
    page.mouse.down()
    page.mouse.move(*ahead, steps=8)
    page.mouse.up()
    assert wait_for(lambda: app.scene.drags > drags, timeout=5)
    assert wait_for(lambda: app.loop.sim.wrist_position()[0] - origin[0] > 0.01, timeout=5)  # moved along +x
    target = np.array(app.loop.sim.wrist_position())
    assert wait_for(lambda: any(w.to_mode == "follow" for w in app.loop.sim.supervisor.log), timeout=5)
    assert wait_for(lambda: "command following" in app.panel.status.content, timeout=5)
    assert wait_for(lambda: np.linalg.norm(app.loop.sim.ee_position - target) < 0.5 * np.linalg.norm(ee0 - target),
                    timeout=15)
    time.sleep(1.0)
    page.screenshot(path=str(ARTIFACTS / "dashboard_after_drag.png"))


def test_the_page_shows_the_real_time_factor_the_loop_measures(browser_page):
    """With a browser attached and the scene and plots streaming, the status in the page shows the
    real-time factor the loop measures (its "measured ×" figure matches the loop's own within a status
    period) and raises "cannot keep up" exactly when the loop says it is behind. The factor itself
    depends on free CPU: `l1arm bench` reports it (dashboard section); tests/test_dashboard_timing.py
    checks on a controlled clock that the loop keeps time when it can."""
    app, page = browser_page
    loop = app.loop
    status = page.get_by_text(re.compile(r"^t = [0-9.]+ s · real time")).first
    status.wait_for(timeout=15000)

    def consistent() -> bool:
        text = page.evaluate("() => document.body.innerText")
        shown = re.search(r"measured ×([0-9.]+)", text)
        return (shown is not None and abs(float(shown.group(1)) - loop.real_time_factor * loop.settings.speed) < 0.05
                and ("cannot keep up" in text) == loop.behind)

    assert wait_for(consistent, timeout=20, interval=0.1)
    print(f"real-time factor measured by the loop: {loop.real_time_factor:.3f} (reported, not asserted)")


def test_page_shows_the_delay_margin_at_1440x900(browser_page):
    """At 1440×900 the panel shows, under the delay slider, the margin's number for the settings in force (named in the
    label), wholly in view once scrolled to, and the delay slider carries a "margin" mark."""
    app, page = browser_page
    assert wait_for(lambda: app.margin.state.status == "done", timeout=60)
    shown = f"delay margin ≈ {app.margin.state.bounded_max_s * 1e3:.0f} ms (Γ = 1e5, ωc = 12, l1, drag task"
    label = page.get_by_text(re.compile(r"^delay margin ≈ [0-9]+ ms")).first
    label.wait_for(timeout=15000)
    assert label.inner_text().startswith(shown)
    label.scroll_into_view_if_needed()
    box = label.bounding_box()
    assert box["y"] >= 0 and box["y"] + box["height"] <= 900 and box["x"] + box["width"] <= 1440, box
    assert page.get_by_text("margin", exact=True).count() >= 1  # the mark under the delay slider
    page.screenshot(path=str(ARTIFACTS / "dashboard_margin.png"))


def _purple_pixels(page) -> int:
    """Pixels of the 3D view in the ghost's hue (red and blue well above green; the main arm, floor and
    gizmo arrows have few or none: counted before and after, not against zero)."""
    import io

    from PIL import Image

    box = page.locator('canvas[data-engine^="three.js"]').bounding_box()
    rgb = np.asarray(Image.open(io.BytesIO(page.screenshot(clip=box))).convert("RGB")).astype(int)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return int(((b - g > 40) & (r - g > 20)).sum())


_X_RANGES_JS = """() => Object.values((window.__viserTestpoints || {}).uplots || {}).map(v => [
    v.chart.root.querySelector('.u-title').textContent, v.chart.scales.x.min, v.chart.scales.x.max,
    v.chart.data[0][0], v.chart.data[0][v.chart.data[0].length - 1]])"""


def _charts_off_their_data(page, titles: tuple[str, ...]) -> list:
    """The charts (by title start) whose x range does not overlap their own data (viser's uPlot testpoints)."""
    return [c for c in page.evaluate(_X_RANGES_JS) if c[0].startswith(titles)
            and not (c[1] is not None and c[1] <= c[4] and c[2] >= c[3])]


def test_the_ghost_is_drawn_translucent_beside_the_arm(browser_page):
    """Ticking Ghost on in its folder runs a pd ghost beside the l1 arm: its arm's scene nodes exist
    and are shown, the 3D view gains ghost-purple pixels (it sags away from the arm), the rebuilt u
    chart and the new q − qd chart show their data (x range on it), the ghost keeps the main run's
    time; unticked, the purple goes. (Real time with the ghost on: `l1arm bench`, dashboard section.)"""
    app, page = browser_page
    loop = app.loop
    before = _purple_pixels(page)
    page.get_by_text("Ghost controller", exact=True).first.click()  # the folder (the Help text names it too)
    page.get_by_text("Ghost on", exact=True).click()
    assert wait_for(lambda: loop.ghost.running and app.scene.ghost_arm.shown, timeout=30)
    arm = app.scene.ghost_arm._vis
    assert arm.viewerRootNodeName == "/ghost" and arm.visualRootFrame.visible and len(arm.frames) > 0
    charts = ("adaptive torque u", "tracking error q − qd")
    assert wait_for(lambda: len(page.evaluate(_X_RANGES_JS)) == 5 and not _charts_off_their_data(page, charts),
                    timeout=30), _charts_off_their_data(page, charts)
    t0, w0 = loop.sim.t, time.perf_counter()
    # the pd ghost sags away from the arm it was forked from: 7 s of simulated time, however long that takes here
    assert wait_for(lambda: loop.ghost.sim is not None and loop.ghost.sim.t > t0 + 7.0, timeout=180, interval=0.2)
    rate = (loop.sim.t - t0) / (time.perf_counter() - w0)
    shown = _purple_pixels(page)
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "dashboard_ghost.png"))
    print(f"ghost on: real-time factor over 7 s simulated {rate:.3f} (reported, not asserted); purple pixels {before} -> {shown}")
    assert not loop.ghost.frozen_reason and loop.sim.t > t0
    assert shown > before + 2000
    page.get_by_text("Ghost on", exact=True).click()
    assert wait_for(lambda: loop.ghost.sim is None and not app.scene.ghost_arm.shown, timeout=10)
    assert wait_for(lambda: _purple_pixels(page) < before + 500, timeout=10)  # once the page has drawn it
