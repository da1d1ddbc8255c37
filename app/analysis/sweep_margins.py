"""The horizon-free margins as sweep metrics: ``linear_margin`` and ``floquet_margin`` of a cell.

- ``linear_margin`` [s]: the sampled loop's delay margin linearized at the cell's static hold
  (``linear_margin.margin``, method linear); None where the reference moves (a periodic reference has
  no hold: use floquet_margin) or the controller has no linearization.
- ``floquet_margin`` [s]: the Floquet margin along a periodic reference at the undelayed orbit's ρ;
  on a static hold the orbit is the equilibrium and the Floquet margin is the linear one (the
  multipliers are the linear roots to the period: tests/test_linear_margin.py), so it is given.
- ``continuous_margin`` [s]: the dt → 0 limit of the linear margin (static holds).

A cell whose margin cannot be computed gets None and, in ``margin_note``, the reason.
"""

from __future__ import annotations

from app.config import Scenario
from app.errors import AppError

from .linear_margin.margin import compute_margin, pick_method

MARGIN_METRICS = ("linear_margin", "floquet_margin", "continuous_margin")


def margin_metrics(scenario: Scenario, metrics) -> dict:
    """The asked-for margin metrics of one cell (an empty dict when none is asked for)."""
    wanted = [m for m in metrics if m in MARGIN_METRICS]
    if not wanted:
        return {}
    row = {m: None for m in wanted}
    static = pick_method(scenario, "auto") == "linear"
    if static and ("linear_margin" in wanted or "floquet_margin" in wanted or "continuous_margin" in wanted):
        method = "linear"
    elif not static and "floquet_margin" in wanted:
        method = "floquet"
    else:
        row["margin_note"] = "a moving reference has no static hold: floquet_margin instead"
        return row
    try:
        res = compute_margin(scenario, method)
    except AppError as exc:
        row["margin_note"] = str(exc).splitlines()[0][:200]
        return row
    value = None if res.margin != res.margin else round(res.margin, 6)
    if static:
        for m in ("linear_margin", "floquet_margin"):
            if m in row:
                row[m] = value
        if "continuous_margin" in row and res.continuous_margin is not None:
            row["continuous_margin"] = round(res.continuous_margin, 6)
    else:
        row["floquet_margin"] = value
    row["margin_rho"] = round(res.rho, 6)
    return row
