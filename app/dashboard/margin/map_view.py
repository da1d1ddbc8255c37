"""The "Margin map" folder: the heatmap drawn once (matplotlib, a PNG in memory, an <img> data URI) and the
current (Γ, ωc) as a marker laid over it in HTML, so a moved slider re-sends a small page, never re-renders.

Updates are rate-limited (``MIN_INTERVAL_S``): a burst of slider values is shown at most that often,
and the last value of the burst is always shown (a trailing timer).
"""

from __future__ import annotations

import base64
import html
import io
import math
import threading
import time

import numpy as np

from .view import gamma_text
from .map import MarginMap, marker_fraction
from ..settings import Settings

MIN_INTERVAL_S = 0.25  # [s] between two updates of the map's marker
FIG_IN = (3.2, 2.6)  # [in] at DPI
DPI = 100
MAX_ANNOTATED = 64  # cells: up to this many carry their value [ms]
CELL_PT = 7.5  # cell text [pt]: ~10 px at the panel's width (5 pt was ~7 px, too small to read)
RING_PX = 30  # the marker ring's diameter: it circles the cell's number instead of covering it


def render_png(m: MarginMap) -> tuple[bytes, tuple[float, float, float, float]]:
    """The heatmap as PNG bytes, and the axes' box in the image as fractions (left, bottom, width, height)."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=FIG_IN, dpi=DPI)
    ax = fig.add_axes((0.17, 0.17, 0.6, 0.72))
    cax = fig.add_axes((0.8, 0.17, 0.04, 0.72))
    ge, oe = m.edges()
    mesh = ax.pcolormesh(ge, oe, m.delays_s * 1e3, cmap="viridis", shading="flat")
    if m.delays_s.size <= MAX_ANNOTATED:
        bright = np.nanmin(m.delays_s) + 0.6 * (np.nanmax(m.delays_s) - np.nanmin(m.delays_s))  # viridis: yellow
        for i, w in enumerate(m.omega_cs):
            for j, g in enumerate(m.log10_gammas):
                d = m.delays_s[i, j]
                if not math.isnan(d):
                    ax.text(g, w, f"{d * 1e3:.0f}", ha="center", va="center", fontsize=CELL_PT,
                            color="black" if d > bright else "white")
    fig.colorbar(mesh, cax=cax).set_label("critical delay [ms]", fontsize=7)
    cax.tick_params(labelsize=6)
    ax.set_xlim(ge[0], ge[-1])
    ax.set_ylim(oe[0], oe[-1])
    ax.set_xlabel("log10 Γ", fontsize=7)
    ax.set_ylabel("ωc [rad/s]", fontsize=7)
    ax.tick_params(labelsize=6)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    box = ax.get_position()
    return buf.getvalue(), (box.x0, box.y0, box.width, box.height)


def marker_html(m: MarginMap, png_b64: str, axes_box, log10_gamma: float, omega_c: float, mode: str = "") -> str:
    """The map with a ring around (log10 Γ, ωc), a line with the cell's delay first, what it was computed on,
    and why it can differ from the live label (another horizon, and for another task another scenario)."""
    fx, fy = marker_fraction(m, log10_gamma, omega_c)
    x0, y0, w, h = axes_box
    left, top = 100.0 * (x0 + fx * w), 100.0 * (1.0 - (y0 + fy * h))
    d = m.nearest(log10_gamma, omega_c)
    where = f"Γ = {gamma_text(10.0 ** log10_gamma)}, ωc = {omega_c:g}"
    value = "no value" if math.isnan(d) else f"{d * 1e3:.0f} ms"
    note = f"{value} here ({where})" if m.inside(log10_gamma, omega_c) else \
        f"{value} in the nearest cell ({where} is outside the map; ring on its edge)"
    task = m.caption.split(",")[0]
    why = (f"simulated search on {task} over the map's horizon; the live label is the horizon-free margin (or a search "
           "over its own horizon): a longer horizon finds a smaller delay")
    if mode and task != mode:
        why = f"another task: this map is for {task}, the live label for {mode}. " + why
    r = RING_PX
    ring = (f'<div style="position:absolute;left:{left:.2f}%;top:{top:.2f}%;width:{r}px;height:{r}px;'
            f'margin:-{r // 2 + 2}px 0 0 -{r // 2 + 2}px;border:2px solid #ff3b30;border-radius:50%;'
            'box-shadow:0 0 0 1px white"></div>')
    return (f'<div style="position:relative;width:100%"><img src="data:image/png;base64,{png_b64}" '
            f'style="width:100%;display:block" alt="critical delay over Γ and ωc">{ring}</div>'
            f'<div style="font-size:0.85em;padding:0 0.5em"><b>{html.escape(note)}</b><br>'
            f'<span style="opacity:0.7" title="{html.escape(why)}">{html.escape(m.caption)}; '
            f'{html.escape(why)}</span></div>')


class MarginMapView:
    """Owns the folder's HTML element; ``show(settings)`` moves the marker (rate-limited, last value kept)."""

    def __init__(self, gui, folder, margin_map: MarginMap, settings: Settings):
        png, self.axes_box = render_png(margin_map)
        self.map = margin_map
        self._png_b64 = base64.b64encode(png).decode("ascii")
        self._lock = threading.Lock()
        self._wanted = (settings.controller.log10_gamma, settings.controller.omega_c, settings.mode)
        self.shown = self._wanted
        self._last = 0.0  # time.monotonic() of the last update
        self._timer: threading.Timer | None = None
        with folder:
            self.html = gui.add_html(self._page(*self.shown))
        folder.visible = True

    def _page(self, log10_gamma: float, omega_c: float, mode: str = "") -> str:
        return marker_html(self.map, self._png_b64, self.axes_box, log10_gamma, omega_c, mode)

    def show(self, settings: Settings) -> None:
        with self._lock:
            self._wanted = (settings.controller.log10_gamma, settings.controller.omega_c, settings.mode)
            if self._wanted == self.shown or self._timer is not None:
                return  # nothing new, or the pending update will show it
            wait = self._last + MIN_INTERVAL_S - time.monotonic()
            if wait > 0:
                self._timer = threading.Timer(wait, self._flush)
                self._timer.daemon = True
                self._timer.start()
                return
        self._flush()

    def _flush(self) -> None:
        with self._lock:
            self._timer = None
            self.shown, self._last = self._wanted, time.monotonic()
            self.html.content = self._page(*self.shown)

    def stop(self) -> None:
        with self._lock:
            if self._timer is not None:
                self._timer.cancel()
                self._timer = None
