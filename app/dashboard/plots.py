"""The live plots: uPlot charts in a panel docked beside the 3D view, fed decimated windows.

Each update sends at most ``MAX_POINTS`` float32 points per series (``PlotBuffer.window``). The y
ranges are chosen here (rounded up to 1, 2 or 5 × 10^k and changed only when the data leave them
or shrink far inside), so the ticks stay put and the top tick is never clipped; r̃ is drawn in a
power-of-ten unit written in its title, so its ticks read as plain numbers.

The x range is explicit too, sent with every update (``x_range``: the plot window, the data inside
it): viser 1.1.1's uPlot component otherwise keeps an auto x scale at the *relative* bounds it last
had, and when the browser's main thread falls behind it reads stale bounds, so the axis drifted off
the data (−18 s while the data were at 0–6 s, 1e5 s after a Reset) until the page was reloaded. A
fixed x range takes that code path out (``auto: false``: the component leaves it alone).

While the ghost runs, its torque is dashed in the u chart (same colours, g1…) and a third chart
shows the tracking error q − qd of the main run (solid) beside the ghost's (dashed); a frozen
ghost's lines stop (NaN samples). Turning it on or off rebuilds the charts, each starting with
the data of the moment (not a placeholder at t = 0).
"""

from __future__ import annotations

import math

import numpy as np
from viser import uplot

COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2"]
PLOT_HEIGHT_PX = 250
R_TILDE_TITLE = "prediction error r̃"
GHOST_DASH = [6, 4]
#: the smallest y span each chart draws, in its unit: a zero or round-off signal (pd's u ≡ 0, r̃ of
#: 1e-18 rad/s in a static hold) is drawn flat on a readable axis, not as ticks "0, 0, -0"
SPAN_FLOOR = {"q": 1e-3, "u": 0.1, "error": 1e-3, "force": 1e-3, "r_tilde": 1.0}  # [rad], [N m], …
R_TILDE_FLOOR = 1e-9  # [rad/s] a smaller r̃ is round-off: drawn in rad/s, flat on a span of 1


def nice_ceiling(x: float) -> float:
    """The smallest 1, 2 or 5 × 10^k that is ≥ x (x > 0)."""
    k = math.floor(math.log10(x))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10.0 ** k >= x * (1 - 1e-12):
            return m * 10.0 ** k
    return 10.0 ** (k + 1)


def next_range(current: tuple[float, float] | None, lo: float, hi: float,
               floor: float = 1e-3) -> tuple[float, float]:
    """A y range holding [lo, hi] with some headroom, its ends on a grid of 1, 2 or 5 × 10^k (about
    four ticks), at least ``floor`` wide; ``current`` if it still holds the data and is not over 4×
    too wide (so the axis does not move at every update)."""
    span = max(hi - lo, 0.05 * max(abs(lo), abs(hi)), floor)
    if current is not None:
        c_lo, c_hi = current
        if c_lo <= lo and hi <= c_hi and (c_hi - c_lo) <= 4.0 * span * 1.3:
            return current
    step = nice_ceiling(span / 4.0)
    bottom = math.floor((lo - 0.08 * span) / step) * step
    top = math.ceil((hi + 0.08 * span) / step) * step
    return (bottom, top)


def x_range(t: np.ndarray, window_s: float) -> tuple[float, float]:
    """[s] the x axis of a window: ``window_s`` wide, holding every sample of ``t`` (ascending): from
    the first sample while the data fill less than the window, then ending at the newest."""
    first, last = float(t[0]), float(t[-1])
    low = max(first, last - window_s)
    return (low, low + window_s)


def _series(label, color, width=1.5, dash=None):
    s = uplot.Series(label=label, stroke=color, width=width)
    if dash:
        s["dash"] = dash
    return s


def _scales(x: tuple[float, float], y: tuple[float, float]) -> dict:
    return {"x": uplot.Scale(time=False, auto=False, range=x), "y": uplot.Scale(auto=False, range=y)}


class PlotsView:
    """The charts of one robot (n joints); ``update`` pushes a window of a ``PlotBuffer``."""

    def __init__(self, server, container):
        self.server = server
        self.container = container  # the tab they live in
        self.handles: dict[str, object] = {}
        self.n: int | None = None
        self._ranges: dict[str, tuple[float, float]] = {}  # y, by chart
        self._x: dict[str, tuple[float, float]] = {}  # the x range each chart was last sent
        self._r_exp = 0
        self.updates = 0
        self.ghost = False  # the charts carry the ghost's series

    def build(self, n: int, ghost: bool = False, first: dict[str, tuple] | None = None,
              x: tuple[float, float] = (0.0, 1.0)) -> None:
        """The charts of an n-joint arm, with the ghost's series if ``ghost``; ``first``: each chart's
        data to start with (default: a placeholder), ``x`` its x range [s]."""
        if (self.n, self.ghost) == (n, ghost):
            return
        for h in self.handles.values():
            h.remove()
        self.handles, self._ranges, self._x = {}, {}, {}
        first = first or {}
        zeros = np.zeros(2, dtype=np.float32)
        t = uplot.Series(label="t [s]")
        q = [t]
        short = n > 4  # "d1" for qd1, so that the legend of a 7-joint arm stays on one line
        for j in range(n):
            q += [_series(f"q{j + 1}", COLORS[j % 7]),
                  _series(f"{'d' if short else 'qd'}{j + 1}", COLORS[j % 7], 1.0, [6, 4])]
        ghosts = [_series(f"g{j + 1}", COLORS[j % 7], 1.2, GHOST_DASH) for j in range(n)] if ghost else []
        charts = {
            "q": ("q (solid) and qd (dashed) [rad]" if not short else "q (solid) and qd (dashed: d1…) [rad]", q),
            "u": ("adaptive torque u [N m]" + ("; dashed (g1…): the ghost's" if ghost else ""),
                  [t] + [_series(f"u{j + 1}", COLORS[j % 7], 1.2) for j in range(n)] + ghosts),
        }
        if ghost:  # third, so that the q and u charts stay where they are
            charts["error"] = ("tracking error q − qd [rad]; dashed (g1…): the ghost's",
                               [t] + [_series(f"e{j + 1}", COLORS[j % 7], 1.2) for j in range(n)] + ghosts)
        charts["force"] = ("|F| [N] (red), |v_ee| [m/s] (blue); dashed: F_cr, V_cr",
                           [t, _series("|F|", "#d62728"), _series("F_cr", "#d62728", 1.0, [4, 4]),
                            _series("|v_ee|", "#1f77b4"), _series("V_cr", "#1f77b4", 1.0, [4, 4])])
        charts["r_tilde"] = (self._r_title(), [t] + [_series(f"r̃{j + 1}", COLORS[j % 7], 1.2) for j in range(n)])
        with self.container:
            for key, (title, series) in charts.items():
                self.handles[key] = self.server.gui.add_uplot(
                    first.get(key, tuple([zeros] * len(series))), tuple(series), title=title, height=PLOT_HEIGHT_PX,
                    padding=(14, 18, 0, 0), legend=uplot.Legend(live=False),
                    axes=(uplot.Axis(label="t [s]", size=36), uplot.Axis(size=58)),
                    scales=_scales(x, (-1.0, 1.0)))
                self._x[key] = x
        self.n, self.ghost = n, ghost

    def _r_title(self) -> str:
        return f"{R_TILDE_TITLE} [{'rad/s' if self._r_exp == 0 else f'10^{self._r_exp} rad/s'}]"

    def _blank(self, n: int, ghost: bool, t0: float, window_s: float) -> None:
        """Every chart empty (NaN series) on the x range [t0, t0 + window_s] [s]."""
        self.build(n, ghost)
        t = np.full(2, t0, dtype=np.float32)
        nan = np.full(2, np.nan, dtype=np.float32)
        x = (t0, t0 + window_s)
        with self.server.atomic():
            for key, handle in self.handles.items():
                handle.data = tuple([t] + [nan] * (len(handle.data) - 1))
                self._x[key] = x
                handle.scales = _scales(x, self._ranges.get(key, (-1.0, 1.0)))

    def _set_ranges(self, key: str, cols: list[np.ndarray], x: tuple[float, float]) -> None:
        """Send the chart's x range and its y range (kept unless the data left it) where they changed."""
        finite = [f for f in (c[np.isfinite(c)] for c in cols) if f.size]  # a frozen ghost's gap is NaN
        y = self._ranges.get(key, (-1.0, 1.0))
        if finite:
            lo = float(min(np.min(c) for c in finite))
            hi = float(max(np.max(c) for c in finite))
            y = next_range(self._ranges.get(key), lo, hi, SPAN_FLOOR[key])
        if (x, y) != (self._x.get(key), self._ranges.get(key)):
            self._x[key], self._ranges[key] = x, y
            self.handles[key].scales = _scales(x, y)

    def update(self, win: dict[str, np.ndarray], f_cr: float, v_cr: float, ghost: bool = False,
               window_s: float = 10.0) -> None:
        """Push a window (``window_s`` [s]: the plot window, the x axis's width); ``ghost``: a ghost
        runs (its series are drawn)."""
        t = win["t"]
        if not self.handles:
            return
        n = win["q"].shape[1]
        if len(t) < 2:  # a run just restarted (Reset while paused): no line yet, none of the last run's
            self._blank(n, ghost, float(t[0]) if len(t) else 0.0, window_s)
            return
        rebuild = (self.n, self.ghost) != (n, ghost)
        q_cols = []
        for j in range(n):
            q_cols += [win["q"][:, j], win["qd"][:, j]]
        u_cols = [win["u"][:, j] for j in range(n)] + ([win["ghost_u"][:, j] for j in range(n)] if ghost else [])
        charts = [("q", q_cols), ("u", u_cols)]
        if ghost:  # the tracking errors, the main run's and the ghost's
            e = win["q"] - win["qd"]
            charts.append(("error", [e[:, j] for j in range(n)] + [win["ghost_e"][:, j] for j in range(n)]))
        ones = np.ones_like(t)
        f_cols = [win["force"], np.float32(f_cr) * ones, win["speed"], np.float32(v_cr) * ones]
        r = win["r_tilde"]
        peak = float(np.max(np.abs(r))) if r.size else 0.0
        if not math.isfinite(peak):
            exp = self._r_exp
        else:  # round-off below R_TILDE_FLOOR is drawn as the flat line it is
            exp = 3 * math.floor(math.log10(peak) / 3) if peak >= R_TILDE_FLOOR else 0
        if exp != self._r_exp:
            self._r_exp = exp
            self._ranges.pop("r_tilde", None)
            if not rebuild:  # a rebuilt chart starts with the new title
                self.handles["r_tilde"].title = self._r_title()
        charts += [("force", f_cols), ("r_tilde", [(r[:, j] * np.float32(10.0 ** -exp)) for j in range(n)])]
        x = x_range(t, window_s)
        self.build(n, ghost, {key: tuple([t] + cols) for key, cols in charts}, x)
        with self.server.atomic():
            for key, cols in charts:
                self.handles[key].data = tuple([t] + cols)
                self._set_ranges(key, cols, x)
        self.updates += 1
