"""A sweep spec: a scenario, fixed overrides and a grid of axes, read strictly from YAML.

    name: margin-vs-gamma
    scenario: sinusoid              # built-in name or path
    set: {duration: 30}             # fixed overrides, the same keys as --set
    grid:                           # cartesian product of the axes
      controller.gamma: {logspace: [2, 7, 11]}   # or {linspace: [a, b, n]} or a list
      controller.type: [l1, mrac]
    metrics: [status, rms_error, max_rms_error, max_abs_u, critical_delay]
    critical_delay: {horizon: 30, resolution: 0.001, max: 0.5}

Every cell's scenario is built (and so validated) by ``SweepSpec.cells`` before any run starts; an
error is a ``ScenarioError`` naming the spec file and the key (``grid.controller.gamma``, ...).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path

import numpy as np

from app.config import SCENARIO_DIR, Scenario, load_scenario
from app.config.safe_yaml import read_yaml_file
from app.config.strict_yaml import parse_override
from app.errors import ScenarioError, UsageError, quoted
from app.sim.build import load_scenario_robot

#: what a cell can report: summary metrics of its run, and its critical delay (a bracket search)
METRICS = ("status", "diverged_at", "sim_time", "rms_error", "max_rms_error", "max_abs_u", "max_abs_u_total",
           "max_abs_prediction_error", "critical_delay", "linear_margin", "floquet_margin", "continuous_margin")
DEFAULT_METRICS = ("status", "rms_error", "max_rms_error", "max_abs_u")
_TOP = ("name", "scenario", "set", "grid", "metrics", "critical_delay")
_CRITICAL = ("horizon", "horizons", "resolution", "max")
MAX_CELLS = 100_000
STUDY_DIR = SCENARIO_DIR.with_name("studies")  # the built-in studies, app/config/studies/*.yaml


@dataclass(frozen=True)
class CriticalDelaySpec:
    horizons: tuple[float | None, ...] = (None,)  # [s] None: the cell's duration
    resolution: float = 0.001  # [s]
    max: float = 0.5  # [s] the bracket's upper end


@dataclass(frozen=True)
class Cell:
    index: int
    values: dict  # axis -> value
    scenario: Scenario


@dataclass(frozen=True)
class SweepSpec:
    name: str
    scenario: str
    fixed: dict  # key -> value (spec's set, then --set)
    axes: dict  # key -> list of values, in the spec's order
    log_axes: tuple[str, ...]  # axes given as logspace
    metrics: tuple[str, ...]
    critical: CriticalDelaySpec | None
    source: str = "<spec>"
    raw: dict = field(default_factory=dict)  # the spec as run (for the output folder)

    @property
    def n_cells(self) -> int:
        return math.prod(len(v) for v in self.axes.values())

    def cells(self) -> list[Cell]:
        """Every cell, its scenario built and validated (errors name the spec and the key)."""
        base = [_override(k, v) for k, v in self.fixed.items()]
        out = []
        for i, combo in enumerate(product(*self.axes.values())):
            values = dict(zip(self.axes, combo))
            try:
                sc = load_scenario(self.scenario, base + [_override(k, v) for k, v in values.items()])
            except ScenarioError as exc:
                where = "grid." if exc.key in self.axes else "set." if exc.key in self.fixed else ""
                raise ScenarioError(self.source, where + exc.key, exc.message) from None
            out.append(Cell(i, values, sc))
        robots: dict = {}
        for cell in out:  # each robot variant built once: a per-joint list of the wrong length fails here
            try:
                load_scenario_robot(cell.scenario, robots)
            except ScenarioError as exc:
                where = "grid." if exc.key in self.axes else "set." if exc.key in self.fixed else ""
                raise ScenarioError(self.source, where + exc.key, exc.message) from None
        for cell in out[:1]:
            _check_critical(self, cell.scenario)
        return out


def _override(key: str, value) -> str:
    return f"{key}={json.dumps(value)}"  # JSON is YAML: lists, strings and numbers survive as they are


def _fail(source: str, key: str, message: str):
    raise ScenarioError(source, key, message)


def _number(source, key, x, positive=False) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) or (positive and x <= 0):
        _fail(source, key, f"expected a finite number{' > 0' if positive else ''}, got {quoted(x)}")
    return float(x)


def _axis(source: str, key: str, spec) -> tuple[list, bool]:
    """An axis's values and whether it was a logspace."""
    where = f"grid.{key}"
    if isinstance(spec, list):
        if not spec:
            _fail(source, where, "expected at least one value, got an empty list")
        return list(spec), False
    if isinstance(spec, dict) and len(spec) == 1 and next(iter(spec)) in ("logspace", "linspace"):
        kind, args = next(iter(spec.items()))
        if not (isinstance(args, list) and len(args) == 3):
            _fail(source, where, f"expected {kind}: [start, stop, count], got {quoted(args)}")
        a, b = (_number(source, f"{where}.{kind}", x) for x in args[:2])
        n = args[2]
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_CELLS:
            _fail(source, f"{where}.{kind}", f"expected a count in 1..{MAX_CELLS}, got {quoted(n)}")
        values = np.logspace(a, b, n) if kind == "logspace" else np.linspace(a, b, n)
        return [float(v) for v in values], kind == "logspace"
    _fail(source, where, f"expected a list of values, {{logspace: [a, b, n]}} or {{linspace: [a, b, n]}}, "
                         f"got {quoted(spec)}")


def _critical(source: str, raw) -> CriticalDelaySpec:
    if raw is None:
        return CriticalDelaySpec()
    if not isinstance(raw, dict):
        _fail(source, "critical_delay", f"expected a mapping of {', '.join(_CRITICAL)}, got {quoted(raw)}")
    for key in raw:
        if key not in _CRITICAL:
            _fail(source, f"critical_delay.{key}", f"unknown key; allowed here: {', '.join(_CRITICAL)}")
    if "horizon" in raw and "horizons" in raw:
        _fail(source, "critical_delay.horizons", "give horizon or horizons, not both")
    horizons = raw.get("horizons", [raw["horizon"]] if "horizon" in raw else [None])
    if not isinstance(horizons, list) or not horizons:
        _fail(source, "critical_delay.horizons", f"expected a list of horizons [s], got {quoted(horizons)}")
    horizons = tuple(None if h is None else _number(source, "critical_delay.horizons", h, True) for h in horizons)
    resolution = _number(source, "critical_delay.resolution", raw.get("resolution", 0.001), True)
    high = _number(source, "critical_delay.max", raw.get("max", 0.5), True)
    if not resolution < high:
        _fail(source, "critical_delay.resolution", f"expected a value below max ({high:g} s), got {resolution!r}")
    return CriticalDelaySpec(horizons, resolution, high)


def _check_critical(spec: SweepSpec, scenario: Scenario) -> None:
    if spec.critical is None:
        return
    for h in spec.critical.horizons:
        horizon = scenario.duration if h is None else h
        if int(round(horizon / scenario.sim.dt)) < 1:
            _fail(spec.source, "critical_delay.horizons", f"expected at least one control period, got {horizon!r} s")
        if spec.critical.max > horizon:
            _fail(spec.source, "critical_delay.max", f"expected a delay no longer than the horizon ({horizon:g} s), "
                                                     f"got {spec.critical.max!r} s")


def spec_from_dict(raw, source: str, overrides: list[str] | None = None) -> SweepSpec:
    """A validated spec; ``overrides`` ('KEY=VALUE', as ``--set``) join the spec's ``set``."""
    if not isinstance(raw, dict):
        _fail(source, "<top>", "expected a mapping of keys")
    for key in raw:
        if key not in _TOP:
            _fail(source, str(key), f"unknown key; allowed here: {', '.join(_TOP)}")
    for key in ("name", "scenario", "grid"):
        if key not in raw:
            _fail(source, key, "missing key (required)")
    for key in ("name", "scenario"):
        if not isinstance(raw[key], str) or not raw[key]:
            _fail(source, key, f"expected a non-empty string, got {quoted(raw[key])}")
    fixed = raw.get("set") or {}
    if not isinstance(fixed, dict):
        _fail(source, "set", f"expected a mapping of override keys, got {quoted(fixed)}")
    fixed = {str(k): v for k, v in fixed.items()}
    grid = raw["grid"]
    if not isinstance(grid, dict) or not grid:
        _fail(source, "grid", f"expected a mapping of at least one axis, got {quoted(grid)}")
    axes, logs = {}, []
    for key, axis in grid.items():
        axes[str(key)], is_log = _axis(source, str(key), axis)
        if is_log:
            logs.append(str(key))
    for text in overrides or []:
        key, value = parse_override(text)
        if key in axes:
            raise ScenarioError("--set", key, "is an axis of the sweep's grid; it cannot be fixed too")
        fixed[key] = value
    metrics = raw.get("metrics", list(DEFAULT_METRICS))
    if not isinstance(metrics, list) or not metrics:
        _fail(source, "metrics", f"expected a list of {', '.join(METRICS)}, got {quoted(metrics)}")
    for m in metrics:
        if m not in METRICS:
            _fail(source, "metrics", f"expected names among {', '.join(METRICS)}, got {quoted(m)}")
    critical = _critical(source, raw.get("critical_delay")) if "critical_delay" in metrics else None
    if critical is None and "critical_delay" in raw:
        _fail(source, "critical_delay", "given, but critical_delay is not among the metrics")
    spec = SweepSpec(raw["name"], raw["scenario"], fixed, axes, tuple(logs), tuple(metrics), critical, source,
                     {**raw, "set": fixed})
    if spec.n_cells > MAX_CELLS:
        _fail(source, "grid", f"expected at most {MAX_CELLS} cells, got {spec.n_cells}")
    return spec


def study_names() -> list[str]:
    return sorted(p.stem for p in STUDY_DIR.glob("*.yaml"))


def load_spec(name_or_path: str, overrides: list[str] | None = None) -> SweepSpec:
    """A built-in study (``app/config/studies``) by name, or a spec file; read with the safe YAML loader."""
    path = Path(name_or_path)
    if path.suffix not in (".yaml", ".yml") and not path.exists():
        path = STUDY_DIR / f"{name_or_path}.yaml"
        if not path.is_file():
            raise UsageError(f"unknown study {quoted(name_or_path)}: give a spec path or one of: "
                             f"{', '.join(study_names())}")
    return spec_from_dict(read_yaml_file(path), str(path), overrides)
