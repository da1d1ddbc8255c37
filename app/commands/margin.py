"""``l1arm margin SCENARIO``: the horizon-free delay margin (linearization at a static hold, Floquet
along a periodic reference), its continuous limit, and figures with ``--out``.

``margin_command`` is the library call (a typed ``MarginReport``); ``print_margin`` the printer;
``register`` and ``main`` the CLI's registration and handler.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

from app.analysis.linear_margin.margin import METHODS, MarginResult, compute_margin
from app.config import load_scenario
from app.errors import UsageError
from app.outputs.atomic import check_out_dir

from .options import add_overrides

NAME = "margin"


@dataclasses.dataclass(frozen=True)
class MarginReport:
    result: MarginResult
    files: tuple = ()


def register(sub) -> None:
    mg = sub.add_parser(NAME, help="delay margin without a horizon: linearized at a static hold, Floquet "
                                       "along a periodic reference (and the dt → 0 limit)")
    mg.add_argument("scenario")
    add_overrides(mg)
    mg.add_argument("--method", choices=METHODS, default="auto")
    rho = mg.add_mutually_exclusive_group()
    rho.add_argument("--rho", type=float, help="hold ρ (the running max of ‖r‖∞) at this value")
    rho.add_argument("--rho-range", nargs=3, metavar=("A", "B", "N"), help="margins at N values of ρ in [A, B]")
    mg.add_argument("--json", action="store_true", help="print one JSON object")
    mg.add_argument("--out", type=Path, help="write the figures here")
    mg.set_defaults(handler=main)


def _rho_range(text) -> tuple | None:
    if text is None:
        return None
    try:
        return float(text[0]), float(text[1]), int(text[2])
    except ValueError:
        raise UsageError(f"--rho-range: expected A B N (two numbers and a count), got {' '.join(text)!r}") from None


def margin_command(scenario_name: str, overrides=(), method: str = "auto", rho: float | None = None,
                   rho_range=None, out: Path | None = None) -> MarginReport:
    scenario = load_scenario(scenario_name, list(overrides))
    if out is not None:
        check_out_dir(out)
    result = compute_margin(scenario, method, rho, rho_range)
    files = ()
    if out is not None:
        files = tuple(str(p) for p in write_figures(scenario, result, out))
    return MarginReport(result, files)


def write_figures(scenario, result: MarginResult, out: Path) -> list[Path]:
    from app.outputs import margin_figures as mf  # matplotlib only when files are asked for

    paths = [mf.rho_figure(result, out)]
    if result.method == "linear" and result.loop is not None:
        paths.append(mf.eigenloop_figure(result, out))
        if result.growth and math.isfinite(result.margin):
            from app.analysis.linear_margin.growth_check import simulated_envelope
            from app.analysis.linear_margin.linear import equilibrium
            from app.analysis.linear_margin.settle import settle

            hold = settle(scenario, tol=1e-5)
            z, w, pm, _, _ = equilibrium(hold.sim)
            delay = result.growth[0][0]
            env = simulated_envelope(hold, z, w, pm, delay, periods=8)
            paths.append(mf.growth_figure(result, env, delay, out))
    return paths


def print_margin(report: MarginReport, as_json: bool) -> None:
    r = report.result
    if as_json:
        print(json.dumps(r.as_json(), allow_nan=False))
        return
    ms = lambda x: "∞" if x is None or not math.isfinite(x) else f"{x * 1e3:.1f} ms"  # noqa: E731
    at = f"at ρ = {r.rho:.4g}" if math.isfinite(r.rho) else "(no ρ: the controller has no adaptation)"
    print(f"delay margin of {r.scenario} ({r.method}, dt = {r.dt * 1e3:g} ms): {ms(r.margin)} {at}")
    if r.continuous_margin is not None:
        print(f"  continuous limit (dt → 0): {ms(r.continuous_margin)}")
    if r.crossover_frequency is not None:
        print(f"  crossover {r.crossover_frequency:.3g} rad/s; {r.mode}")
    else:
        print(f"  {r.mode}")
    for d, rate, w in r.growth:
        print(f"  at {d * 1e3:.1f} ms: grows at {rate:.4g} 1/s, oscillating at {w:.3g} rad/s")
    if len(r.margin_by_rho) > 1:
        print("  by ρ: " + ", ".join(f"{a:.3g} → {ms(b)}" for a, b in r.margin_by_rho))
    for note in r.notes:
        print(f"  {note}")
    print(f"  ({r.wall_time:.1f} s)")
    for f in report.files:
        print(f"  wrote {f}")


def main(args) -> int:
    report = margin_command(args.scenario, args.overrides, args.method, args.rho, _rho_range(args.rho_range), args.out)
    print_margin(report, args.json)
    return 0


def beside_search(scenario, floquet: bool = False) -> tuple[str, float, float] | None:
    """(method, margin [s], ρ) to print beside `l1arm critical-delay`'s simulated answer: the linear
    margin for a static hold (seconds), the Floquet one for a periodic reference when asked (a minute);
    None where the scenario allows neither (noise, base motion, a moving command, another controller)."""
    from app.analysis.linear_margin.engine_state import SUPPORTED
    from app.analysis.linear_margin.margin import pick_method
    from app.analysis.linear_margin.settle import NotSettled

    if scenario.controller.type not in SUPPORTED or scenario.controller.type == "pd":
        return None
    method = pick_method(scenario, "auto")
    if method == "floquet" and not floquet:
        return None
    try:
        r = compute_margin(scenario, method)
    except NotSettled:
        return None
    return r.method, r.margin, r.rho
