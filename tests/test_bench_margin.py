"""The bench's linear margin map (app/commands/bench_margin.py): its batched settling gives each cell's own margin."""

from __future__ import annotations

import numpy as np

from app.analysis.linear_margin.margin import compute_margin
from app.commands.bench_margin import format_margin, linear_map
from app.config import load_scenario


def test_the_batched_map_gives_each_cells_own_margin():
    """Cells settled in one batch (settle_many) have the margin each cell's own settling run gives (to 1e-6 relative)."""
    gammas, omegas, sets = (1e4, 1e6), (8.0, 20.0), ("sim.dt=0.001", "duration=4")
    margins, wall = linear_map(gammas, omegas, sets, workers=1)
    alone = np.array([[compute_margin(load_scenario("step", [*sets, f"controller.gamma={g}", f"controller.omega_c={w}"]),
                                      "linear").margin for g in gammas] for w in omegas])
    assert margins.shape == (2, 2) and wall > 0
    assert np.allclose(margins, alone, rtol=1e-6)
    assert len({float(m) for m in margins.ravel()}) == 4  # four different loops


def test_the_bench_lines_name_each_timing():
    """format_margin prints one line per timing with its margin and, where there is one, the continuous limit."""
    text = format_margin({"linear step (1 ms)": {"margin": 0.1526, "continuous_margin": 0.1525, "wall_time": 1.5},
                          "linear map 6 × 6 (1 ms)": {"margin": 0.0235, "continuous_margin": None, "wall_time": 40.0}})
    lines = text.splitlines()
    assert len(lines) == 3 and "152.6 ms, continuous 152.5 ms" in lines[1] and "smallest margin 23.5 ms" in lines[2]
