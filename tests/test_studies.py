"""Every built-in study (app/config/studies) loads, builds every cell's scenario and plans."""

from __future__ import annotations

import json

import pytest

from app.analysis.sweep_spec import load_spec, study_names
from app.cli import main

EXPECTED = {"margin-vs-gamma": 22, "margin-map": 36, "margin-vs-dt": 40, "noise-monte-carlo": 48, "paper-gap": 12}


def test_the_registry_holds_the_built_in_studies():
    """The studies are exactly those the docs name."""
    assert study_names() == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_every_study_validates_and_plans(name, capsys):
    """Each study's cells build (so every key and value is valid) and --plan reports them without running."""
    spec = load_spec(name)
    assert len(spec.cells()) == EXPECTED[name] == spec.n_cells
    assert main(["sweep", name, "--plan", "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert plan["cells"] == EXPECTED[name] and plan["estimated_wall_time"] > 0


def test_margin_map_is_at_least_six_by_six():
    """margin-map spans Γ × ωc with at least 6 values each, Γ on a log axis."""
    spec = load_spec("margin-map")
    assert len(spec.axes["controller.gamma"]) >= 6 and len(spec.axes["controller.omega_c"]) >= 6
    assert spec.log_axes == ("controller.gamma",)
