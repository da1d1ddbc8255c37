"""``--margin-map DIR``: the critical delay over (Γ, ωc) read from a ``l1arm sweep margin-map --out DIR`` folder.

Only the folder named on the command line is read (results.csv, and spec.yaml for the caption);
nothing from a browser names a path. Every check fails with one line naming the path and what was
expected. ``marker_fraction`` places the current (Γ, ωc) on the rendered map (margin_map_view).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from app.errors import DashboardArgumentError, quoted
from app.outputs.sweep_files import RESULTS_CSV, SPEC

GAMMA, OMEGA_C, DELAY = "controller.gamma", "controller.omega_c", "critical_delay"
FLAG = "--margin-map"


def _fail(path: Path, expected: str, got: str) -> DashboardArgumentError:
    return DashboardArgumentError(f"{FLAG} {quoted(str(path))}: expected {expected}, got {got}")


@dataclass(frozen=True)
class MarginMap:
    """The critical delay [s] on a (log10 Γ, ωc) grid; NaN where no cell ran or it was unbounded at 0."""

    log10_gammas: tuple[float, ...]  # increasing
    omega_cs: tuple[float, ...]  # [rad/s] increasing
    delays_s: np.ndarray  # (len(omega_cs), len(log10_gammas)), read-only
    caption: str  # what the map was computed on (scenario, horizon, folder)

    def __post_init__(self):
        shape = (len(self.omega_cs), len(self.log10_gammas))
        if self.delays_s.shape != shape or min(shape) < 1:
            raise DashboardArgumentError(f"margin map: expected a {shape} grid of delays, got {self.delays_s.shape}")
        self.delays_s.setflags(write=False)

    def edges(self) -> tuple[np.ndarray, np.ndarray]:
        """The cells' edges along log10 Γ and ωc (midway between values; a lone value gets ± half a unit)."""
        return _edges(self.log10_gammas), _edges(self.omega_cs)

    def nearest(self, log10_gamma: float, omega_c: float) -> float:
        """[s] the delay of the cell the point lies in (the nearest cell if outside the map)."""
        ge, oe = self.edges()
        i = int(np.clip(np.searchsorted(oe, omega_c) - 1, 0, len(self.omega_cs) - 1))
        j = int(np.clip(np.searchsorted(ge, log10_gamma) - 1, 0, len(self.log10_gammas) - 1))
        return float(self.delays_s[i, j])

    def inside(self, log10_gamma: float, omega_c: float) -> bool:
        ge, oe = self.edges()
        return bool(ge[0] <= log10_gamma <= ge[-1] and oe[0] <= omega_c <= oe[-1])


def _edges(values: tuple[float, ...]) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def marker_fraction(m: MarginMap, log10_gamma: float, omega_c: float) -> tuple[float, float]:
    """Where (log10 Γ, ωc) lies in the map's axes, as fractions (0..1 from the left, 0..1 from the bottom),
    clipped to the axes' box (a point outside the map sits on its edge)."""
    ge, oe = m.edges()
    fx = (log10_gamma - ge[0]) / (ge[-1] - ge[0])
    fy = (omega_c - oe[0]) / (oe[-1] - oe[0])
    return float(np.clip(fx, 0.0, 1.0)), float(np.clip(fy, 0.0, 1.0))


def _number(path: Path, row: int, column: str, text: str | None, positive: bool) -> float:
    if text is None:  # csv gives None for the columns of a row cut short
        raise _fail(path, f"a number in column {column}", f"a row cut short (row {row})")
    try:
        x = float(text)
    except ValueError:
        raise _fail(path, f"a number in column {column}", f"{quoted(text)} in row {row}") from None
    if not math.isfinite(x) or (positive and x <= 0):
        raise _fail(path, f"a finite number{' > 0' if positive else ''} in column {column}", f"{quoted(text)} in row {row}")
    return x


def _caption(folder: Path) -> str:
    spec_path = folder / SPEC
    if not spec_path.is_file():
        return f"from {folder} (no {SPEC})"
    try:
        spec = yaml.safe_load(spec_path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise _fail(spec_path, "the spec a sweep wrote (YAML)", type(exc).__name__) from None
    if not isinstance(spec, dict):
        raise _fail(spec_path, "the spec a sweep wrote (a mapping)", type(spec).__name__)
    search = spec.get("critical_delay") if isinstance(spec.get("critical_delay"), dict) else {}
    horizon = search.get("horizon", (spec.get("set") or {}).get("duration", "the scenario's"))
    return f"{spec.get('scenario', '?')}, {horizon} s horizon, from {folder}"


def load_margin_map(folder) -> MarginMap:
    """The map in ``folder``; DashboardArgumentError (one line) if it is not a margin-map sweep's output."""
    folder = Path(folder)
    if not folder.exists():
        raise _fail(folder, "the folder of `l1arm sweep margin-map --out DIR`", "no such folder")
    if not folder.is_dir():
        raise _fail(folder, "the folder of `l1arm sweep margin-map --out DIR`", "a file")
    path = folder / RESULTS_CSV
    if not path.is_file():
        raise _fail(folder, f"{RESULTS_CSV} in it (what `l1arm sweep --out` writes)", "no results")
    try:
        cells = _read_cells(path)
    except UnicodeDecodeError as exc:
        raise _fail(path, "UTF-8 text (the results.csv a sweep writes)", f"a byte that is not UTF-8 at offset "
                                                                          f"{exc.start}") from None
    except csv.Error as exc:
        raise _fail(path, "CSV (the results.csv a sweep writes)", quoted(str(exc))) from None
    if not cells:
        raise _fail(path, "at least one result row", "none")
    gammas = tuple(sorted({g for g, _ in cells}))
    omegas = tuple(sorted({w for _, w in cells}))
    grid = np.full((len(omegas), len(gammas)), math.nan)
    for (g, w), d in cells.items():
        grid[omegas.index(w), gammas.index(g)] = d
    return MarginMap(gammas, omegas, grid, _caption(folder))


def _read_cells(path: Path) -> dict[tuple[float, float], float]:
    """(round(log10 Γ, 9), ωc) -> critical delay [s] (NaN: none) of each row of results.csv."""
    with path.open(encoding="utf-8", newline="") as fh:
        reader = csv.DictReader(fh)
        columns = reader.fieldnames or []
        missing = [c for c in (GAMMA, OMEGA_C, DELAY) if c not in columns]
        if missing:
            raise _fail(path, f"the columns {GAMMA}, {OMEGA_C}, {DELAY}",
                        f"no {', '.join(missing)} among {quoted(','.join(columns))}")
        cells: dict[tuple[float, float], float] = {}
        for n, row in enumerate(reader, 1):
            g = math.log10(_number(path, n, GAMMA, row[GAMMA], positive=True))
            w = _number(path, n, OMEGA_C, row[OMEGA_C], positive=True)
            text = row[DELAY]
            cells[(round(g, 9), w)] = math.nan if text == "" else _number(path, n, DELAY, text, positive=False)
    return cells
