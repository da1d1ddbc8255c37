"""``l1arm run SCENARIO``: one scenario to its end; its metrics, and with ``--out`` its trajectory and figures.

``run_command`` is the library call (a ``RunReport``: the run, its JSON summary, the files
written); ``main`` prints it, as one JSON object with ``--json``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from app.analysis.summary import summarize
from app.config import load_scenario
from app.outputs.atomic import check_out_dir
from app.sim import RunResult, run_scenario

from .options import add_overrides

NAME = "run"


@dataclass(frozen=True)
class RunReport:
    result: RunResult
    summary: dict  # analysis.summary of the run (JSON-ready), with "files" when some were written
    files: tuple[Path, ...] = ()


def run_command(scenario: str, overrides=(), out: Path | None = None) -> RunReport:
    """Run a built-in scenario (or YAML path) with ``--set``-style overrides; files into ``out`` if given."""
    sc = load_scenario(scenario, list(overrides))
    if out is not None:
        check_out_dir(out)  # before the run, not after it
    result = run_scenario(sc)
    summary = summarize(result)
    files: tuple[Path, ...] = ()
    if out is not None:
        from app.outputs.files import write_outputs  # matplotlib only when files are asked for

        files = tuple(write_outputs(result, out))
        summary["files"] = [str(p) for p in files]
    return RunReport(result, summary, files)


def register(sub) -> None:
    run = sub.add_parser(NAME, help="run a scenario (built-in name or YAML path)")
    run.add_argument("scenario")
    add_overrides(run)
    run.add_argument("--json", action="store_true", help="print one JSON object of metrics")
    run.add_argument("--out", type=Path, help="write the trajectory (CSV) and figures here")
    run.set_defaults(handler=main)


def main(args) -> int:
    summary = run_command(args.scenario, args.overrides, args.out).summary
    print(json.dumps(summary) if args.json else "\n".join(human_lines(summary)))
    return 0


def _num(x, spec: str, missing: str = "—") -> str:
    """A metric for people: ``missing`` for None (JSON's null for a non-finite value)."""
    return missing if x is None else format(x, spec)


def human_lines(s: dict) -> list[str]:
    """A run's summary for people."""
    lines = [f"{s['scenario']} on {s['robot']} ({s['controller']}): {s['status']}"
             + (f" at t = {_num(s['diverged_at'], '.3f')} s: {s['reason']}" if s["status"] == "diverged" else ""),
             f"  simulated {s['sim_time']:.2f} s in {s['wall_time']:.2f} s ({_num(s['real_time_factor'], '.1f')}x "
             "real time)",
             "  RMS error per joint [rad]: " + ", ".join(_num(x, ".4f") for x in s["rms_error"]),
             "  max |u| per joint [N m]:   " + ", ".join(_num(x, ".3f") for x in s["max_abs_u"])]
    if "settling_time" in s:
        lines.append("  2 % settling time [s]:     " + ", ".join(_num(x, ".3f", "never") for x in s["settling_time"]))
        lines.append("  overshoot [fraction]:      " + ", ".join(_num(x, ".4f") for x in s["overshoot"]))
    for key in ("ee_error_rms", "ee_error_max", "max_force"):
        if key in s:
            lines.append(f"  {key}: {_num(s[key], '.4f')}")
    if "switches" in s:
        lines.append("  switches: " + ", ".join(f"{w['t']:.3f} s {w['from']}->{w['to']}" for w in s["switches"]))
    lines += [f"  wrote {f}" for f in s.get("files", [])]
    return lines
