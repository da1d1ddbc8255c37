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

import math
import re
from dataclasses import dataclass, field
from itertools import product
from pathlib import Path

import numpy as np

from app.config import SCENARIO_DIR, Scenario
from app.config.safe_yaml import read_yaml_file
from app.config.scenario import read_raw, scenario_source
from app.config.scenario_family import ScenarioFamily
from app.config.strict_yaml import parse_override
from app.errors import ScenarioError, UsageError, quoted
from app.sim.build import load_scenario_robot

from .delay_search_args import DelaySearchArgs, DelaySearchArgumentError

#: what a cell can report: summary metrics of its run, and its critical delay (a bracket search)
METRICS = ("status", "diverged_at", "sim_time", "rms_error", "max_rms_error", "max_abs_u", "max_abs_u_total",
           "max_abs_prediction_error", "critical_delay", "linear_margin", "floquet_margin", "continuous_margin")
DEFAULT_METRICS = ("status", "rms_error", "max_rms_error", "max_abs_u")
_TOP = ("name", "scenario", "set", "grid", "metrics", "critical_delay")
_CRITICAL = ("horizon", "horizons", "resolution", "max")
MAX_CELLS = 100_000
STUDY_DIR = SCENARIO_DIR.with_name("studies")  # the built-in studies, app/config/studies/*.yaml


#: a number YAML 1.1 reads as a string (1e7, 1.0e7: an exponent without a dot or a sign): a person means a number
_YAML11_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+$")
MAX_EXPONENT = 300  # logspace exponents beyond this are not a finite float


@dataclass(frozen=True)
class CriticalDelaySpec:
    """One search per horizon (None: the cell's duration), each validated by ``DelaySearchArgs``."""

    searches: tuple[DelaySearchArgs, ...] = (DelaySearchArgs(),)

    @property
    def horizons(self) -> tuple[float | None, ...]:
        return tuple(a.horizon for a in self.searches)

    @property
    def resolution(self) -> float:  # [s] the same for every horizon
        return self.searches[0].resolution

    @property
    def max(self) -> float:  # [s] the bracket's upper end, the same for every horizon
        return self.searches[0].high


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
        """Every cell, its scenario built once and validated (errors name the spec and the key). The base
        scenario is read and parsed once, the fixed overrides applied once; axis values are passed as values."""
        try:
            family = ScenarioFamily(read_raw(scenario_source(self.scenario)), self.scenario, list(self.fixed.items()))
        except ScenarioError as exc:
            raise ScenarioError(self.source, ("set." if exc.key in self.fixed else "") + exc.key, exc.message) from None
        out = []
        for i, combo in enumerate(product(*self.axes.values())):
            values = dict(zip(self.axes, combo))
            try:
                sc = family.member(list(values.items()))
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
        return [float(v) if isinstance(v, str) and _YAML11_NUMBER.match(v) else v for v in spec], False
    if isinstance(spec, dict) and len(spec) == 1 and next(iter(spec)) in ("logspace", "linspace"):
        kind, args = next(iter(spec.items()))
        if not (isinstance(args, list) and len(args) == 3):
            _fail(source, where, f"expected {kind}: [start, stop, count], got {quoted(args)}")
        a, b = (_number(source, f"{where}.{kind}", x) for x in args[:2])
        n = args[2]
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_CELLS:
            _fail(source, f"{where}.{kind}", f"expected a count in 1..{MAX_CELLS}, got {quoted(n)}")
        if kind == "logspace" and max(abs(a), abs(b)) > MAX_EXPONENT:
            _fail(source, f"{where}.{kind}", f"expected exponents in [-{MAX_EXPONENT}, {MAX_EXPONENT}] (10**x must "
                                             f"be a finite number), got {quoted(args[:2])}")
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
    try:
        return CriticalDelaySpec(tuple(DelaySearchArgs(h, raw.get("resolution", 0.001), raw.get("max", 0.5))
                                       for h in horizons))
    except DelaySearchArgumentError as exc:
        _fail(source, _critical_key(exc.field), exc.message)


def _critical_key(field_name: str) -> str:
    return "critical_delay." + ("horizons" if field_name == "horizon" else field_name)


def _check_critical(spec: SweepSpec, scenario: Scenario) -> None:
    for search in spec.critical.searches if spec.critical is not None else ():
        try:
            search.horizon_for(scenario)
        except DelaySearchArgumentError as exc:
            _fail(spec.source, _critical_key(exc.field), exc.message)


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
