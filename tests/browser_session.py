"""One dashboard in one headless Debian chromium (playwright, never `playwright install`), for the
browser test files; and the page-side readings they share (viser's uPlot testpoints)."""

from __future__ import annotations

import contextlib
import shutil
import tempfile
from pathlib import Path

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
    """Type ``value`` into the number box of the slider labelled ``label`` (sets the server value exactly)."""
    el_id = page.locator("label", has_text=label).first.get_attribute("for")
    box = page.locator(f'[id="{el_id}"]').locator("xpath=..").locator("input.mantine-NumberInput-input")
    box.fill(value)
    box.press("Enter")


def stall(page, ms: int) -> None:
    """Block the page's main thread for ``ms``, as a loaded machine does (updates pile up meanwhile)."""
    page.evaluate("ms => { const t = Date.now(); while (Date.now() - t < ms) {} }", ms)
