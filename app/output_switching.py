"""Figures of the switching run: the panels of the paper's Fig. 8 and a 3D path like Fig. 9."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .output import _pyplot


def plot_switching(result, out_dir: Path) -> list[Path]:
    plt = _pyplot()
    ex = result.extra["arrays"]
    t = result.t
    switches = result.extra["summary"]["switches"]
    n = result.q.shape[1]
    fig, axes = plt.subplots(2, max(n, 2), figsize=(3.6 * max(n, 2), 5.6), squeeze=False)
    for j in range(n):
        ax = axes[0][j]
        ax.plot(t, result.q[:, j], lw=1.2, label=f"q{j + 1}")
        ax.plot(t, result.qd[:, j], "--", lw=1.0, label=f"q{j + 1},d")
        for s in switches:
            ax.axvline(s["t"], color="k" if s["to"] == "follow" else "r", lw=0.6, alpha=0.6)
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
    p8 = out_dir / f"{result.scenario.name}_fig8.png"
    fig.savefig(p8, dpi=110)
    plt.close(fig)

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
    p9 = out_dir / f"{result.scenario.name}_fig9.png"
    fig.savefig(p9, dpi=110)
    plt.close(fig)
    return [p8, p9]
