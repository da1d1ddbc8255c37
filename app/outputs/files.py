"""Trajectory files of a run (CSV and NPZ, the same arrays) and its figures, inside ``--out``.

Both writers take their columns from ``TRAJECTORY_FIELDS`` (and ``COMMAND_FIELDS`` for command
following): the CSV names a per-joint column ``q1, q2, …``, a vector ``force1, force2, force3``
and a scalar by its name; the NPZ holds each array under its name (``np.load(p)["q"]`` is (steps, n)).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from app.sim import COMMAND_FIELDS, TRAJECTORY_FIELDS, RunResult

from .atomic import output_path, write_atomic
from .figures import plot_switching, plot_tracking


def trajectory_arrays(result: RunResult) -> dict[str, np.ndarray]:
    """Every recorded array by name, each (steps, width): ``t``, the trajectory, the command log."""
    arrays = {"t": result.t.reshape(-1, 1)}
    arrays.update((name, getattr(result, name)) for name in TRAJECTORY_FIELDS)
    if result.command is not None:
        arrays.update((name, result.command.arrays[name]) for name in COMMAND_FIELDS)
    return arrays


def csv_header(arrays: dict[str, np.ndarray]) -> list[str]:
    header = []
    for name, arr in arrays.items():
        header += [name] if arr.shape[1] == 1 else [f"{name}{j + 1}" for j in range(arr.shape[1])]
    return header


def write_trajectory_csv(result: RunResult, path: Path) -> Path:
    arrays = trajectory_arrays(result)
    with write_atomic(path) as fh:
        np.savetxt(fh, np.hstack(list(arrays.values())), delimiter=",", header=",".join(csv_header(arrays)),
                   comments="", fmt="%.9g")
    return path


def write_trajectory_npz(result: RunResult, path: Path) -> Path:
    """The same arrays as the CSV, by name (``t`` is (steps,); the others (steps, width))."""
    arrays = trajectory_arrays(result)
    arrays["t"] = result.t
    with write_atomic(path) as fh:
        np.savez_compressed(fh, **arrays)
    return path


def write_outputs(result: RunResult, out_dir: Path) -> list[Path]:
    """CSV, NPZ and the figure of a run (plus Figs. 8–9 for command following), all inside ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = result.scenario.name
    paths = [write_trajectory_csv(result, output_path(out_dir, stem, ".csv")),
             write_trajectory_npz(result, output_path(out_dir, stem, ".npz")),
             plot_tracking(result, output_path(out_dir, stem, ".png"))]
    if result.command is not None:  # Section 5: Fig. 8 panels and the 3D path
        paths += plot_switching(result, output_path(out_dir, stem, "_fig8.png"), output_path(out_dir, stem, "_fig9.png"))
    return paths
