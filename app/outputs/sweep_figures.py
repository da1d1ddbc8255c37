"""A sweep's figures: a heatmap over the first two numeric axes (a panel per value of the other
axes), or lines over the one numeric axis (a line per value of the others), per scalar metric;
log axes where the spec used logspace. Written whole, inside the sweep's folder."""

from __future__ import annotations

from itertools import product
from pathlib import Path

import numpy as np

from app.analysis.sweep_spec import SweepSpec

from .atomic import output_path
from .figures import save_figure, plt
from .sweep_files import flatten

MAX_PANELS = 12


def _numeric(values: list) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _edges(v: np.ndarray, log: bool) -> np.ndarray:
    x = np.log10(v) if log else v
    if len(x) == 1:
        e = np.array([x[0] - 0.5, x[0] + 0.5])
    else:
        mid = 0.5 * (x[1:] + x[:-1])
        e = np.concatenate(([2 * x[0] - mid[0]], mid, [2 * x[-1] - mid[-1]]))
    return 10.0 ** e if log else e


def _scalar_metrics(flat_rows: list[dict], spec: SweepSpec) -> list[str]:
    names = [k for k in flat_rows[0] if k != "cell" and k not in spec.axes]
    return [k for k in names if all(r.get(k) is None or (isinstance(r.get(k), (int, float)) and not isinstance(
        r.get(k), bool)) for r in flat_rows) and not k.split(".")[-1].startswith("q")]


def _value(rows, metric, fixed: dict) -> float:
    for r in rows:
        if all(r[k] == v for k, v in fixed.items()):
            return np.nan if r.get(metric) is None else float(r[metric])
    return np.nan


def write_figures(out_dir: Path, spec: SweepSpec, rows: list[dict]) -> list[Path]:
    """One PNG per scalar metric (``<metric>.png``); none when no axis is numeric or no row ran."""
    if not rows:
        return []
    flat = [{**flatten(r), **{a: r[a] for a in spec.axes}} for r in rows]  # axis values as given
    numeric = [a for a, v in spec.axes.items() if _numeric(v) and len(v) > 1]
    if not numeric:
        return []
    others = [a for a in spec.axes if a not in numeric[:2]]
    combos = list(product(*(spec.axes[a] for a in others)))[:MAX_PANELS]
    paths = []
    for metric in _scalar_metrics(flat, spec):
        path = output_path(out_dir, metric, ".png")
        if len(numeric) >= 2:
            _heatmaps(flat, spec, metric, numeric[:2], others, combos, path)
        else:
            _lines(flat, spec, metric, numeric[0], others, combos, path)
        paths.append(path)
    return paths


def _label(others, combo) -> str:
    return ", ".join(f"{a} = {v}" for a, v in zip(others, combo)) or "all cells"


def _heatmaps(rows, spec, metric, xy, others, combos, path) -> None:
    ax_x, ax_y = xy
    xs, ys = np.array(spec.axes[ax_x], float), np.array(spec.axes[ax_y], float)
    cols = min(3, len(combos))
    nrows = -(-len(combos) // cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(4.6 * cols, 3.8 * nrows), squeeze=False)
    for ax, combo in zip(axes.flat, combos):
        fixed = dict(zip(others, combo))
        z = np.array([[_value(rows, metric, {**fixed, ax_x: x, ax_y: y}) for x in spec.axes[ax_x]]
                      for y in spec.axes[ax_y]])
        mesh = ax.pcolormesh(_edges(xs, ax_x in spec.log_axes), _edges(ys, ax_y in spec.log_axes), z, shading="flat")
        fig.colorbar(mesh, ax=ax, label=metric)
        for a, name, setter in ((ax_x, ax_x, ax.set_xscale), (ax_y, ax_y, ax.set_yscale)):
            if a in spec.log_axes:
                setter("log")
        ax.set_xlabel(ax_x)
        ax.set_ylabel(ax_y)
        ax.set_title(_label(others, combo), fontsize=9)
    for ax in list(axes.flat)[len(combos):]:
        ax.set_visible(False)
    fig.suptitle(f"{spec.name}: {metric}")
    fig.tight_layout()
    save_figure(fig, path)


def _lines(rows, spec, metric, ax_x, others, combos, path) -> None:
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for combo in combos:
        fixed = dict(zip(others, combo))
        y = [_value(rows, metric, {**fixed, ax_x: x}) for x in spec.axes[ax_x]]
        ax.plot(spec.axes[ax_x], y, "o-", label=_label(others, combo))
    if ax_x in spec.log_axes:
        ax.set_xscale("log")
    ax.set_xlabel(ax_x)
    ax.set_ylabel(metric)
    ax.set_title(f"{spec.name}: {metric}")
    ax.grid(alpha=0.3)
    if others:
        ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)
