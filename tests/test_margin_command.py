"""`l1arm margin`: its JSON fields, the sweep metrics that call it, and the dashboard label that shows it."""

from __future__ import annotations

import json
import math

from app.analysis.linear_margin.margin import compute_margin
from app.analysis.sweep_margins import margin_metrics
from app.cli import main
from app.config import load_scenario
from app.dashboard.margin.job import MarginJob
from app.dashboard.margin.service import MarginState
from app.dashboard.margin.view import margin_marks, margin_text
from app.dashboard.settings import Settings

FIELDS = {"scenario", "method", "margin", "continuous_margin", "crossover_frequency", "rho", "mode", "margin_by_rho",
          "wall_time"}
STEP = ["--set", "sim.dt=0.001", "--set", "duration=4"]


def test_margin_json_has_exactly_the_issues_fields(capsys):
    """`l1arm margin step --json` prints one object with the listed fields; margin_by_rho holds the ρ asked for."""
    assert main(["margin", "step", *STEP, "--rho-range", "1.0", "1.5", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == FIELDS
    assert out["method"] == "linear" and 0 < out["margin"] < 0.5 and out["crossover_frequency"] > 0
    assert [r for r, _ in out["margin_by_rho"]] == [1.0, 1.5]
    assert out["margin_by_rho"][1][1] < out["margin_by_rho"][0][1]  # a larger ρ: a faster adaptation, less margin


def test_bad_margin_arguments_exit_2(capsys):
    """A method that does not exist, or ρ and a ρ range together, are one-line errors with exit status 2."""
    assert main(["margin", "step", "--method", "bode"]) == 2
    assert main(["margin", "step", "--rho", "1", "--rho-range", "1", "2", "3"]) == 2
    assert "not allowed with argument" in capsys.readouterr().err


def test_sweep_metrics_are_the_commands_numbers():
    """linear_margin of a static cell is `l1arm margin`'s number; on a moving reference it is None with the reason."""
    sc = load_scenario("step", ["sim.dt=0.001", "duration=4"])
    row = margin_metrics(sc, ("status", "linear_margin", "continuous_margin"))
    want = compute_margin(sc, "linear")
    assert math.isclose(row["linear_margin"], want.margin, abs_tol=1e-6)
    assert math.isclose(row["continuous_margin"], want.continuous_margin, abs_tol=1e-6)
    moving = margin_metrics(load_scenario("sinusoid"), ("linear_margin",))
    assert moving["linear_margin"] is None and "floquet_margin" in moving["margin_note"]
    assert margin_metrics(sc, ("status", "rms_error")) == {}


def test_the_label_leads_with_the_horizon_free_number_and_says_its_method():
    """Linear for a hold, Floquet "at ρ = …; valid while ρ does not grow" for tracking, then the simulated search; the
    slider's mark sits at the horizon-free value."""
    job = MarginJob.for_settings(Settings(mode="drag"))
    state = MarginState("done", job, 0.154, 0.155, 20, finished_at=1.0, linear_method="linear", linear_s=0.1936,
                        linear_rho=0.887)
    text = margin_text(state, 2.0)
    assert text.startswith("delay margin 194 ms (linearized at the hold, ρ = 0.887) · simulated ≈ 154 ms over 20 s")
    assert dict((lab, v) for v, lab in margin_marks(state))["margin"] == 194
    tracking = MarginState("computing", MarginJob.for_settings(Settings(mode="sinusoid")), started_at=1.0,
                           linear_method="floquet", linear_s=0.2209, linear_rho=0.763)
    text = margin_text(tracking, 13.0)
    assert text.startswith("delay margin 221 ms (Floquet at ρ = 0.763; valid while ρ does not grow)")
    assert "simulated search computing… 12 s" in text
    waiting = MarginState("computing", job, started_at=1.0)
    assert "linearizing, 3 s" in margin_text(waiting, 4.0)
    no_rho = MarginState("done", job, 0.085, 0.086, 20, finished_at=1.0, linear_method="linear", linear_s=0.077,
                         linear_rho=math.nan)  # the reference system has no ρ
    assert margin_text(no_rho, 2.0).startswith("delay margin 77 ms (linearized at the hold, no ρ)")
