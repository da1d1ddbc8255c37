"""Controllers side by side: one scenario run once per controller type, and the rows of the table.

Each controller's scenario is the one ``l1arm run SCENARIO --set ... --set controller.type=X``
would run (the type is appended as the last override, so it replaces any the user gave).
Trajectory tracking goes through ``run_batch`` (controller types never share a batch: one batch
per type); command following through ``run_scenario`` (single-run, docs/architecture.md).
A row is ``summarize``'s dict plus ``u_total_rate_rms``: the RMS of du_T/dt per joint [N m/s],
from the recorded u_total by finite differences over one control period.
"""

from __future__ import annotations

import numpy as np

from app.config import Scenario, load_scenario
from app.errors import UsageError, quoted
from app.sim import RunResult, run_batch, run_scenario
from controllers import CONTROLLER_TYPES

from .metrics import rms
from .summary import finite_or_none, summarize


class UnknownController(UsageError):
    """A ``--controllers`` entry that is not one of ``CONTROLLER_TYPES``; ``name`` is the entry."""

    def __init__(self, name: str, allowed: tuple[str, ...] = CONTROLLER_TYPES):
        self.name = name
        self.allowed = allowed
        super().__init__(f"--controllers: unknown controller {quoted(name)}: expected a comma-separated list of "
                         f"{', '.join(allowed)}")


def parse_controllers(text: str | None) -> tuple[str, ...]:
    """``--controllers l1,pd`` as a tuple of types (every type when ``text`` is None); a name given
    twice or not in ``CONTROLLER_TYPES`` is an error."""
    if text is None:
        return CONTROLLER_TYPES
    names = tuple(part.strip() for part in text.split(","))
    for name in names:
        if name not in CONTROLLER_TYPES:
            raise UnknownController(name)
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise UsageError(f"--controllers: expected each controller once, got {', '.join(map(quoted, twice))} twice")
    return names


def compared_scenarios(name_or_path: str, overrides: list[str], controllers: tuple[str, ...]) -> list[Scenario]:
    """The scenario once per controller: the same overrides, then ``controller.type`` replaced."""
    return [load_scenario(name_or_path, [*overrides, f"controller.type={kind}"]) for kind in controllers]


def run_compared(scenarios: list[Scenario]) -> list[RunResult]:
    """Every scenario run to its end, in order (batched by the engine where it can)."""
    tracking = [i for i, sc in enumerate(scenarios) if sc.reference.type != "switching-task"]
    results: list[RunResult | None] = [None] * len(scenarios)
    for i, res in zip(tracking, run_batch([scenarios[i] for i in tracking])):
        results[i] = res
    for i, sc in enumerate(scenarios):
        if results[i] is None:
            results[i] = run_scenario(sc)
    return results


def u_total_rate_rms(result: RunResult) -> np.ndarray:
    """RMS over the run of du_T/dt per joint [N m/s] (``np.diff`` of u_total / dt); NaN under two periods."""
    u_total = result.u_total
    if len(u_total) < 2:
        return np.full(u_total.shape[1], np.nan)
    return rms(np.diff(u_total, axis=0) / result.scenario.sim.dt)


def compare_row(result: RunResult) -> dict:
    """One controller's row: the fields of ``l1arm run --json`` plus ``u_total_rate_rms``."""
    return {**summarize(result), "u_total_rate_rms": finite_or_none(u_total_rate_rms(result))}


def compare(name_or_path: str, overrides: list[str], controllers: tuple[str, ...]) -> tuple[list[dict], list[RunResult]]:
    """The rows of ``l1arm compare`` and the runs they came from, one per controller, in order."""
    results = run_compared(compared_scenarios(name_or_path, overrides, controllers))
    return [compare_row(r) for r in results], results
