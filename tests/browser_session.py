"""One dashboard in one headless Debian chromium (playwright, never `playwright install`), for the
browser test files; and the page-side readings they share (viser's uPlot testpoints)."""

from __future__ import annotations

import contextlib
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

from app.dashboard.load_deadline import load_stretch
from tests.viser_client import wait_for

CHROMIUM = "/usr/bin/chromium"
ARTIFACTS = Path(__file__).resolve().parent.parent / "test-artifacts"
ARGS = ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage"]
MARKS = [pytest.mark.browser, pytest.mark.skipif(shutil.which(CHROMIUM) is None,
                                                 reason="Debian chromium is not installed")]

#: every chart's title, x range and first and last x datum (viser's uPlot testpoints)
CHARTS_JS = """() => Object.values((window.__viserTestpoints || {}).uplots || {}).map(v => ({
    title: v.chart.root.querySelector('.u-title').textContent, min: v.chart.scales.x.min,
    max: v.chart.scales.x.max, first: v.chart.data[0][0], last: v.chart.data[0][v.chart.data[0].length - 1],
    created: v.createCount}))"""


@contextlib.contextmanager
def browser_on(app, width: int = 1440, height: int = 900):
    """A page showing ``app`` (started), once the viewer is up and the server saw it connect."""
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(tempfile.mkdtemp(), executable_path=CHROMIUM, headless=True,
                                                   viewport={"width": width, "height": height}, args=ARGS)
        # playwright's waits (30 s by default) stretched by the machine's load, as wait_for's are
        ctx.set_default_timeout(30000 * load_stretch())
        try:
            page = ctx.new_page()
            page.goto(app.url)
            page.wait_for_selector('canvas[data-engine^="three.js"]')
            page.get_by_text("Reset", exact=True).first.wait_for()
            assert wait_for(lambda: len(app.server.get_clients()) > 0, timeout=15)
            yield page
        finally:
            ctx.close()


def pick(page, label: str, option: str) -> None:
    """Choose ``option`` in the dropdown labelled ``label``."""
    page.get_by_role("combobox", name=label, exact=True).click()
    page.get_by_role("option", name=option, exact=True).click()


def fill_slider(page, label: str, value: str) -> None:
    """Type ``value`` into the number box of the slider labelled ``label`` as a user does — select its text,
    then key by key, then Enter — which sets the server value exactly. (Playwright's ``fill`` inserts the
    whole text at once, which Mantine's number box can turn into "-0" for "-2" once the server has set the
    slider's value: measured, the rewind slider's second use in a page.)"""
    el_id = page.locator("label", has_text=label).first.get_attribute("for")
    box = page.locator(f'[id="{el_id}"]').locator("xpath=..").locator("input.mantine-NumberInput-input")
    box.select_text()
    box.press_sequentially(value)
    box.press("Enter")


def page_pixel(page, camera, p_world) -> np.ndarray:
    """The page's pixel (CSS) of a world point [m], through viser's OpenCV-style camera (vertical fov)."""
    w, x, y, z = camera.wxyz
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    pc = R.T @ (np.asarray(p_world) - np.asarray(camera.position))
    width, height = camera.image_width, camera.image_height
    f = 0.5 * height / np.tan(0.5 * camera.fov)
    pixel = np.array([width / 2 + f * pc[0] / pc[2], height / 2 + f * pc[1] / pc[2]])
    canvas = page.locator('canvas[data-engine^="three.js"]').bounding_box()
    return pixel * [canvas["width"] / width, canvas["height"] / height] + [canvas["x"], canvas["y"]]


def stall(page, ms: int) -> None:
    """Block the page's main thread for ``ms``, as a loaded machine does (updates pile up meanwhile)."""
    page.evaluate("ms => { const t = Date.now(); while (Date.now() - t < ms) {} }", ms)
