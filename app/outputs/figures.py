"""Every matplotlib figure of l1arm: a run's tracking panels (Figs. 3–7), the steps, Figs. 8–9.

matplotlib is imported once, here, with the Agg backend (files only; live plots are viser's).
Each figure is written whole (``write_atomic``).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - after choosing the backend

import numpy as np  # noqa: E402

from app.sim import RunResult  # noqa: E402

from .atomic import write_atomic  # noqa: E402


def save_figure(fig, path: Path, dpi: int = 110) -> None:
    try:
        with write_atomic(path) as fh:
            fig.savefig(fh, format="png", dpi=dpi)
    finally:
        plt.close(fig)


def plot_tracking(result: RunResult, path: Path, title: str | None = None) -> Path:
    """Like the paper's Figs. 3–7: q (solid) against qd (dashed) per joint, u per joint, r̃."""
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
    save_figure(fig, path)
    return path


def plot_steps(results: dict[float, RunResult], path: Path) -> Path:
    n = 3
    fig, axes = plt.subplots(2, n, figsize=(11, 5.2), squeeze=False)
    for alpha, res in results.items():
        for j in range(n):
            line, = axes[0][j].plot(res.t, res.q[:, j], lw=1.2, label=f"α = {alpha:g}")
            axes[0][j].plot(res.t, res.qd[:, j], "--", lw=0.8, color=line.get_color())
            axes[1][j].plot(res.t, res.u[:, j], lw=1.0, color=line.get_color())
    for j in range(n):
        axes[0][j].set_ylabel(f"q{j + 1} [rad]")
        axes[1][j].set_ylabel(f"u{j + 1} [N m]")
        axes[1][j].set_xlabel("t [s]")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Fig. 3 — step references qd ≡ α (dashed), L1, paper arm", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)
    return path


def plot_switching(result: RunResult, path_fig8: Path, path_fig9: Path) -> list[Path]:
    """Fig. 8 (q, qd, |F| against F_cr, |v_ee| and the mode) and a 3D path like Fig. 9."""
    ex = result.command.arrays
    t = result.t
    switches = result.command.switches
    n = result.q.shape[1]
    fig, axes = plt.subplots(2, max(n, 2), figsize=(3.6 * max(n, 2), 5.6), squeeze=False)
    for j in range(n):
        ax = axes[0][j]
        ax.plot(t, result.q[:, j], lw=1.2, label=f"q{j + 1}")
        ax.plot(t, result.qd[:, j], "--", lw=1.0, label=f"q{j + 1},d")
        for s in switches:
            ax.axvline(s.t, color="k" if s.to_mode == "follow" else "r", lw=0.6, alpha=0.6)
        ax.set_ylabel(f"q{j + 1} [rad]")
        ax.legend(fontsize=7)
    ax = axes[1][0]
    F = ex["force"]
    for k, c in enumerate("xyz"):
        ax.plot(t, F[:, k], lw=0.9, label=f"F{c}")
    ax.plot(t, np.linalg.norm(F, axis=1), "k", lw=1.2, label="|F|")
    ax.axhline(result.scenario.switching.f_cr, color="grey", ls=":", label="F_cr")
    ax.set_ylabel("interaction force [N]")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=7)
    ax = axes[1][1]
    ax.plot(t, ex["ee_speed"][:, 0], lw=1.0, label="|v_ee|")
    ax.axhline(result.scenario.switching.v_cr, color="grey", ls=":", label="V_cr")
    ax2 = ax.twinx()
    ax2.plot(t, ex["mode"][:, 0], "g", lw=0.8, label="mode (1 follow, 0 static)")
    ax2.set_ylim(-1.2, 1.2)
    ax.set_ylabel("end-effector speed [m/s]")
    ax.set_xlabel("t [s]")
    ax.legend(fontsize=7, loc="upper left")
    for j in range(2, axes.shape[1]):
        axes[1][j].axis("off")
    fig.suptitle("Fig. 8 — switching between static positioning and command following "
                 "(vertical lines: black → follow, red → static)", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path_fig8)

    fig = plt.figure(figsize=(6, 5.5))
    ax = fig.add_subplot(projection="3d")
    pe, pw = ex["p_ee"], ex["p_wrist"]
    late = t >= min(5.0, t[-1])
    ax.plot(*pw[late].T, "--", lw=1.2, label="wrist (desired)")
    ax.plot(*pe[late].T, lw=1.2, label="end effector")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(fontsize=8)
    ax.set_title("Fig. 9 — end-effector path and the wrist's path", fontsize=10)
    save_figure(fig, path_fig9)
    return [path_fig8, path_fig9]


def plot_compare(results: list[RunResult], path: Path) -> Path:
    """``l1arm compare``: q − qd (top row) and u_T (bottom row) per joint, one colour per controller."""
    n = results[0].q.shape[1]
    fig, axes = plt.subplots(2, n, figsize=(3.6 * n, 5.4), squeeze=False, sharex=True)
    for res in results:
        label = res.scenario.controller.type + ("" if res.status == "ok" else f" ({res.status})")
        for j in range(n):
            line, = axes[0][j].plot(res.t, res.q[:, j] - res.qd[:, j], lw=1.0, label=label)
            axes[1][j].plot(res.t, res.u_total[:, j], lw=0.9, color=line.get_color())
    ok = [r for r in results if r.status == "ok" and len(r.t)]
    if ok and len(ok) < len(results):  # a diverged run's last periods would flatten every other curve
        for row, field in ((0, None), (1, "u_total")):
            for j in range(n):
                x = np.concatenate([(r.q - r.qd)[:, j] if field is None else r.u_total[:, j] for r in ok])
                pad = 0.1 * (x.max() - x.min()) or 1e-3
                axes[row][j].set_ylim(x.min() - pad, x.max() + pad)
    for j in range(n):
        axes[0][j].set_ylabel(f"q{j + 1} − q{j + 1},d [rad]")
        axes[1][j].set_ylabel(f"u_T{j + 1} [N m]")
        axes[1][j].set_xlabel("t [s]")
    axes[0][0].legend(fontsize=7, loc="best")
    sc = results[0].scenario
    fig.suptitle(f"{sc.name} — {results[0].robot}: tracking error and total torque u_T per controller"
                 + (" (axes fit the runs that stayed bounded)" if ok and len(ok) < len(results) else ""), fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)
    return path
