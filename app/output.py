"""Files of a run: the trajectory (CSV) and a paper-style figure (PNG, matplotlib)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .sim import RunResult


def write_trajectory_csv(result: RunResult, path: Path) -> Path:
    cols = [("t", result.t[:, None])]
    for name in ("q", "qd", "v", "u", "u_total", "r_tilde", "eta_hat"):
        cols.append((name, getattr(result, name)))
    for name, arr in result.extra.get("arrays", {}).items():
        cols.append((name, np.asarray(arr).reshape(len(result.t), -1)))
    header, data = [], []
    for name, arr in cols:
        if arr.shape[1] == 1:
            header.append(name)
        else:
            header += [f"{name}{j + 1}" for j in range(arr.shape[1])]
        data.append(arr)
    np.savetxt(path, np.hstack(data), delimiter=",", header=",".join(header), comments="", fmt="%.9g")
    return path


def write_trajectory_npz(result: RunResult, path: Path) -> Path:
    """The same arrays as the CSV, by name (np.load(path)["q"] is (steps, n))."""
    arrays = {name: getattr(result, name) for name in ("t", "q", "qd", "v", "qd_dot", "u", "u_applied", "u_total",
                                                         "r", "r_tilde", "eta_hat")}
    for name, arr in result.extra.get("arrays", {}).items():
        arrays[f"extra_{name}"] = np.asarray(arr)
    np.savez_compressed(path, **arrays)
    return path


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_tracking(result: RunResult, path: Path, title: str | None = None) -> Path:
    """Like the paper's Figs. 3–7: q (solid) against qd (dashed) per joint, u per joint, r̃."""
    plt = _pyplot()
    n = result.q.shape[1]
    cols = min(n, 4)
    rows_q = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows_q + 2, cols, figsize=(3.4 * cols, 2.3 * (rows_q + 2)), squeeze=False)
    t = result.t
    for j in range(n):
        ax = axes[j // cols][j % cols]
        ax.plot(t, result.q[:, j], "-", lw=1.3, label=f"q{j + 1}")
        ax.plot(t, result.qd[:, j], "--", lw=1.0, label=f"q{j + 1},d")
        ax.set_ylabel(f"q{j + 1} [rad]")
        ax.legend(fontsize=7, loc="best")
    for j in range(rows_q * cols - n):
        axes[rows_q - 1][cols - 1 - j].axis("off")
    ax_u = axes[rows_q]
    for j in range(cols):
        ax = ax_u[j]
        for jj in range(j, n, cols):
            ax.plot(t, result.u[:, jj], lw=1.0, label=f"u{jj + 1}")
        ax.set_ylabel("u [N m]")
        ax.legend(fontsize=7, loc="best")
    ax_r = axes[rows_q + 1]
    for j in range(cols):
        ax = ax_r[j]
        for jj in range(j, n, cols):
            ax.plot(t, result.r_tilde[:, jj], lw=0.8, label=f"r̃{jj + 1}")
        ax.set_ylabel("prediction error r̃")
        ax.set_xlabel("t [s]")
        ax.legend(fontsize=7, loc="best")
    sc = result.scenario
    fig.suptitle(title or f"{sc.name} — {result.robot}, {sc.controller.type}, delay {sc.delay.seconds * 1e3:g} ms "
                 f"({sc.delay.applies_to}), status {result.status}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_outputs(result: RunResult, out_dir: Path) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = result.scenario.name
    paths = [write_trajectory_csv(result, out_dir / f"{stem}.csv"), write_trajectory_npz(result, out_dir / f"{stem}.npz"),
             plot_tracking(result, out_dir / f"{stem}.png")]
    if result.scenario.reference.type == "switching-task":  # Section 5: Fig. 8 panels and the 3D path
        from .output_switching import plot_switching

        paths += plot_switching(result, out_dir)
    return paths
