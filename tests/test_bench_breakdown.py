"""`l1arm bench`'s breakdown of a sinusoid period (app/commands/bench_breakdown.py): what it names and times."""

from __future__ import annotations

import math

from app.commands.bench_breakdown import format_breakdown, sinusoid_breakdown

PARTS = ("state_read", "reference", "errors_and_divergence", "feedforward", "controller_step", "plant_period",
         "of_which_pin_aba", "eta_hat", "record_write", "whole_period", "glue")


def test_the_breakdown_times_every_part_of_the_period():
    """Every part of the period is timed: a finite, positive CPU time each (the glue, what the whole costs
    beyond its parts, finite), and the printed line names each part."""
    parts = sinusoid_breakdown(calls=20, repeats=1)
    assert tuple(parts) == PARTS
    assert all(math.isfinite(v) for v in parts.values())
    assert all(parts[k] > 0.0 for k in PARTS if k != "glue")
    line = format_breakdown(parts)
    assert all(k in line for k in PARTS if k != "whole_period")
