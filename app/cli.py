"""l1arm command line: run scenarios, compare controllers, find critical delays, reproduce the paper, benchmark, serve the dashboard.

    l1arm run SCENARIO [--set KEY=VALUE ...] [--json] [--out DIR]
    l1arm compare SCENARIO [--controllers l1,l1-pc,mrac,pd,reference-system] [--set KEY=VALUE ...] [--json]
                  [--out DIR]
    l1arm critical-delay SCENARIO [--set ...] [--horizon S] [--resolution S] [--max S] [--json]
    l1arm sweep SPEC [--set KEY=VALUE ...] [--workers N | --scheduler tcp://HOST:PORT] [--out DIR] [--json]
                [--plan] [--resume]
    l1arm margin SCENARIO [--set ...] [--method auto|linear|floquet] [--rho R | --rho-range A B N] [--json]
                 [--out DIR]
    l1arm reproduce [--out DIR]
    l1arm bench [--json] [--quick]
    l1arm dashboard [--robot NAME] [--scenario NAME] [--host HOST] [--port PORT] [--allow-origin ORIGIN ...]
                    [--margin-map DIR]

Bad input (unknown scenario, robot or key, a value that is not a number or out of range) is a
one-line error on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from controllers import CONTROLLER_TYPES

from .analysis.compare import compare, parse_controllers
from .analysis.experiments import find_critical_delay
from .analysis.summary import summarize
from .config import load_scenario
from .errors import AppError, UsageError
from .outputs.atomic import check_out_dir
from .outputs.compare_report import format_table, write_compare
from .sim import run_scenario

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as a shell reports it


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse's own prints the usage too)
        prog = self.prog.removeprefix("l1arm").strip()
        raise UsageError(f"{prog}: {message}" if prog else message)


def _positive_float(name):
    def parse(text):
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}: expected a number, got {text!r}") from None
        if not x > 0 or x != x or x == float("inf"):
            raise argparse.ArgumentTypeError(f"{name}: expected a finite number > 0, got {text!r}")
        return x

    return parse


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="l1arm", description="Robust adaptive (L1) control of manipulators (Nguyen & Dankowicz 2014)")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    run = sub.add_parser("run", help="run a scenario (built-in name or YAML path)")
    run.add_argument("scenario")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    run.add_argument("--json", action="store_true", help="print one JSON object of metrics")
    run.add_argument("--out", type=Path, help="write the trajectory (CSV) and figures here")

    cmp = sub.add_parser("compare", help="run a scenario once per controller type and tabulate the metrics")
    cmp.add_argument("scenario")
    cmp.add_argument("--controllers", metavar="NAMES",
                     help=f"comma-separated controller types (default: all of {','.join(CONTROLLER_TYPES)})")
    cmp.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    cmp.add_argument("--json", action="store_true", help="print one JSON object {scenario, controllers: [...]}")
    cmp.add_argument("--out", type=Path, help="write compare.csv and compare.png here")

    cd = sub.add_parser("critical-delay", help="largest actuator delay that stays bounded (batched bracket search; "
                                               "command following: bisection of single runs)")
    cd.add_argument("scenario")
    cd.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    cd.add_argument("--horizon", type=_positive_float("--horizon"), help="[s] run length (default: the scenario's)")
    cd.add_argument("--resolution", type=_positive_float("--resolution"), default=0.001, help="[s] (default 0.001)")
    cd.add_argument("--max", dest="max_delay", type=_positive_float("--max"), default=0.5, help="[s] upper bracket")
    cd.add_argument("--json", action="store_true")
    cd.add_argument("--floquet", action="store_true", help="also the Floquet margin of a periodic reference (a minute)")

    sw = sub.add_parser("sweep", help="run a grid of scenarios (a sweep spec YAML); batched, in processes")
    sw.add_argument("spec")
    sw.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    sw.add_argument("--workers", type=int, default=None, help="processes (default: the number of cores)")
    sw.add_argument("--out", type=Path, help="write results.csv, results.jsonl, spec.yaml and figures here")
    sw.add_argument("--json", action="store_true", help="print one JSON object with every cell's results")
    sw.add_argument("--plan", action="store_true", help="print cells, runs and a wall-time estimate; run nothing")
    sw.add_argument("--resume", action="store_true", help="skip the batches already finished in --out")
    sw.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run the batches on a Dask distributed cluster")

    from .commands import margin as margin_command

    margin_command.add_parser(sub)

    rep = sub.add_parser("reproduce", help="run every Section 4–5 experiment; write figures and report.md")
    rep.add_argument("--out", type=Path, default=Path("reproduce"))

    bench = sub.add_parser("bench", help="real-time factors, time per step, accuracy against a quarter step")
    bench.add_argument("--json", action="store_true")
    bench.add_argument("--quick", action="store_true", help="shorter runs (for smoke tests)")

    dash = sub.add_parser("dashboard", help="serve the interactive viser dashboard")
    dash.add_argument("--robot", default=None)
    dash.add_argument("--scenario", default="drag")
    dash.add_argument("--host", default="127.0.0.1")
    dash.add_argument("--port", type=int, default=8080)
    dash.add_argument("--test-mode", action="store_true", help="light rendering (no environment map, no shadows)")
    dash.add_argument("--allow-origin", action="append", default=[], metavar="ORIGIN",
                      help="also accept browsers from this origin (a proxy in front of the dashboard); repeatable")
    dash.add_argument("--margin-map", metavar="DIR",
                      help="show the critical delay over (Γ, ωc) from this `l1arm sweep margin-map --out DIR` folder")
    return p


def cmd_run(args) -> int:
    scenario = load_scenario(args.scenario, args.overrides)
    if args.out:
        check_out_dir(args.out)  # before the run, not after it
    result = run_scenario(scenario)
    summary = summarize(result)
    if args.out:
        from .outputs.files import write_outputs  # matplotlib only when files are asked for

        summary["files"] = [str(p) for p in write_outputs(result, args.out)]
    if args.json:
        print(json.dumps(summary))
    else:
        _print_human(summary)
    return 0


def cmd_compare(args) -> int:
    controllers = parse_controllers(args.controllers)
    if args.out:
        check_out_dir(args.out)  # before the runs, not after them
    rows, results = compare(args.scenario, args.overrides, controllers)
    files = write_compare(rows, results, args.out) if args.out else []
    if args.json:
        print(json.dumps({"scenario": rows[0]["scenario"], "controllers": rows}))
    else:
        print(format_table(rows))
        for f in files:
            print(f"wrote {f}")
    return 0


def _num(x, spec: str, missing: str = "—") -> str:
    """A metric for people: ``missing`` for None (JSON's null for a non-finite value)."""
    return missing if x is None else format(x, spec)


def _print_human(s: dict) -> None:
    print(f"{s['scenario']} on {s['robot']} ({s['controller']}): {s['status']}"
          + (f" at t = {_num(s['diverged_at'], '.3f')} s: {s['reason']}" if s["status"] == "diverged" else ""))
    print(f"  simulated {s['sim_time']:.2f} s in {s['wall_time']:.2f} s ({_num(s['real_time_factor'], '.1f')}x real time)")
    print("  RMS error per joint [rad]: " + ", ".join(_num(x, ".4f") for x in s["rms_error"]))
    print("  max |u| per joint [N m]:   " + ", ".join(_num(x, ".3f") for x in s["max_abs_u"]))
    if "settling_time" in s:
        print("  2 % settling time [s]:     " + ", ".join(_num(x, ".3f", "never") for x in s["settling_time"]))
        print("  overshoot [fraction]:      " + ", ".join(_num(x, ".4f") for x in s["overshoot"]))
    for key in ("ee_error_rms", "ee_error_max", "max_force"):
        if key in s:
            print(f"  {key}: {_num(s[key], '.4f')}")
    if "switches" in s:
        print("  switches: " + ", ".join(f"{w['t']:.3f} s {w['from']}->{w['to']}" for w in s["switches"]))
    for f in s.get("files", []):
        print(f"  wrote {f}")


def _finite_or_none(x: float) -> float | None:
    return x if math.isfinite(x) else None


def check_critical_delay_args(scenario, horizon: float | None, resolution: float, high: float) -> float:
    """The search's arguments against the scenario; the horizon it will use [s]."""
    dt = scenario.sim.dt
    horizon = scenario.duration if horizon is None else horizon
    if int(round(horizon / dt)) < 1:
        raise UsageError(f"--horizon: expected at least one control period (dt = {dt:g} s), got {horizon!r} s")
    if not resolution < high:
        raise UsageError(f"--resolution: expected a value below --max ({high:g} s), got {resolution!r} s")
    if high > horizon:
        raise UsageError(f"--max: expected a delay no longer than the horizon ({horizon:g} s), got {high!r} s")
    return horizon


def cmd_critical_delay(args) -> int:
    scenario = load_scenario(args.scenario, args.overrides)
    horizon = check_critical_delay_args(scenario, args.horizon, args.resolution, args.max_delay)
    found = find_critical_delay(scenario, horizon=horizon, resolution=args.resolution, high=args.max_delay)
    out = {"scenario": scenario.name, "robot": scenario.robot, "applies_to": scenario.delay.applies_to,
           "omega_c": scenario.controller.omega_c, "horizon": horizon,
           "critical_delay": _finite_or_none(found.critical_delay), "bounded_max": _finite_or_none(found.bounded_max),
           "unbounded_min": _finite_or_none(found.unbounded_min), "runs": found.runs}
    from .commands.margin import beside_search

    beside = beside_search(scenario, args.floquet)  # the horizon-free value, where the scenario allows it
    if beside is not None:
        out[f"{beside[0]}_margin"], out["margin_rho"] = _finite_or_none(beside[1]), beside[2]
    if args.json:
        print(json.dumps(out, allow_nan=False))
        return 0
    head = f"critical delay of {scenario.name} ({scenario.delay.applies_to} part, ωc = {scenario.controller.omega_c:g})"
    if out["bounded_max"] is None:
        print(f"{head}: unbounded at every delay tried (already at 0 ms) ({found.runs} runs)")
    elif out["unbounded_min"] is None:
        print(f"{head}: bounded at every delay tried, up to {found.bounded_max * 1e3:.1f} ms ({found.runs} runs)")
    else:
        print(f"{head}: bounded up to {found.bounded_max * 1e3:.1f} ms, unbounded from "
              f"{found.unbounded_min * 1e3:.1f} ms ({found.runs} runs)")
    if beside is not None:
        print(f"  {beside[0]} margin (no horizon, at ρ = {beside[2]:.4g}): {beside[1] * 1e3:.1f} ms — the limit the "
              f"search approaches as the horizon ({horizon:g} s) grows")
    return 0


def cmd_sweep(args) -> int:
    from .outputs.sweep_command import run_sweep

    return run_sweep(args.spec, args.overrides, args.workers, args.out, args.json, args.plan, args.resume,
                     args.scheduler)


def cmd_reproduce(args) -> int:
    from .outputs.report import reproduce  # matplotlib only for the commands that draw

    check_out_dir(args.out)
    path = reproduce(args.out, progress=lambda msg: print(msg, file=sys.stderr, flush=True))
    print(f"wrote {path}")
    return 0


def cmd_bench(args) -> int:
    from .outputs.bench import format_bench, run_bench

    result = run_bench(quick=args.quick)
    print(json.dumps(result) if args.json else format_bench(result))
    return 0


def cmd_dashboard(args) -> int:
    from .dashboard.server import serve

    return serve(robot=args.robot, scenario=args.scenario, host=args.host, port=args.port, test_mode=args.test_mode,
                 allowed_origins=tuple(args.allow_origin), margin_map=args.margin_map)


def _margin_run(args) -> int:
    from .commands import margin

    return margin.run(args)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        handler = {"run": cmd_run, "compare": cmd_compare, "critical-delay": cmd_critical_delay, "sweep": cmd_sweep,
                   "margin": _margin_run,
                   "reproduce": cmd_reproduce,
                   "bench": cmd_bench, "dashboard": cmd_dashboard}[args.command]
        return handler(args)
    except AppError as exc:
        print(f"l1arm: error: {exc}".splitlines()[0], file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("l1arm: interrupted; every file written so far is whole (each is written to a temporary name "
              "and renamed), the one being written was not", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
