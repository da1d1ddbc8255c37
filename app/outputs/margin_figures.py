"""Figures of ``l1arm margin --out DIR``: the broken loop's eigen-loops (a MIMO Nyquist plot), the
margin against ρ, and a simulated run just past the margin against the linear growth rate.

The eigen-loops λ_i(L(e^{jω dt})) are drawn with matplotlib: python-control's ``nyquist_plot``
draws a SISO loop (or one curve per channel of a MIMO one), not the eigenvalues of the loop
matrix, which is what the delay margin of a delay common to every channel reads. Each file is
written whole (``write_atomic``) inside the folder named.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from app.analysis.linear_margin.eigenloops import frequency_response, grid

from .atomic import output_path
from .figures import save_figure


def save(fig, out_dir: Path, stem: str, suffix: str) -> Path:
    path = output_path(out_dir, stem, suffix)
    save_figure(fig, path)
    return path


def eigenloop_figure(result, out_dir: Path) -> Path:
    import matplotlib.pyplot as plt  # (Agg: figures imports matplotlib first)

    pm = result.loop
    omegas = grid(pm.dt, 0.1, 1e4, 3000)
    L = frequency_response(pm.A, pm.B, pm.C, pm.D, np.exp(1j * omegas * pm.dt))
    lam = np.linalg.eigvals(L)
    fig, ax = plt.subplots(figsize=(6, 6))
    t = np.linspace(0, 2 * np.pi, 400)
    ax.plot(np.cos(t), np.sin(t), "k:", lw=0.8, label="|λ| = 1")
    big = np.abs(lam) > 1e-6
    ax.plot(lam.real[big], lam.imag[big], ".", ms=1.5, label="eigen-loops λ_i(L(e^{jω dt}))")
    if result.crossover_frequency:
        ax.set_title(f"{result.scenario}: gain crossing at {result.crossover_frequency:.3g} rad/s, "
                     f"delay margin {result.margin * 1e3:.1f} ms", fontsize=9)
    lim = 3.0
    ax.set_xlim(-lim, lim), ax.set_ylim(-lim, lim)
    ax.set_aspect("equal"), ax.grid(alpha=0.3), ax.legend(fontsize=8, loc="lower left")
    ax.set_xlabel("Re λ"), ax.set_ylabel("Im λ")
    return save(fig, out_dir, f"{result.scenario}_eigenloops", ".png")


def rho_figure(result, out_dir: Path) -> Path:
    import matplotlib.pyplot as plt  # (Agg: figures imports matplotlib first)

    rho, m = np.array(result.margin_by_rho, dtype=float).T
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(rho, m * 1e3, "o-")
    ax.axvline(result.rho, color="k", ls=":", label=f"ρ = {result.rho:.3g} (the run's own)")
    ax.set_xlabel("ρ (running max of ‖r‖∞, held) [rad/s]"), ax.set_ylabel(f"{result.method} margin [ms]")
    ax.set_title(f"{result.scenario}: the margin at a given ρ (valid while ρ does not grow)", fontsize=9)
    ax.grid(alpha=0.3), ax.legend(fontsize=8)
    return save(fig, out_dir, f"{result.scenario}_margin_vs_rho", ".png")


def growth_figure(result, envelope, delay_s: float, out_dir: Path) -> Path:
    import matplotlib.pyplot as plt  # (Agg: figures imports matplotlib first)

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.semilogy(envelope.t, envelope.peak, "o", label=f"simulated envelope, fitted {envelope.rate:.4f} 1/s")
    t = envelope.t
    ax.semilogy(t, envelope.peak[0] * np.exp(envelope.linear_rate * (t - t[0])), "-",
                label=f"linear rate {envelope.linear_rate:.4f} 1/s")
    ax.set_xlabel("t after the start [s]"), ax.set_ylabel("max ‖r‖∞ per period [rad/s]")
    ax.set_title(f"{result.scenario} at a delay of {delay_s * 1e3:.1f} ms (margin {result.margin * 1e3:.1f} ms)",
                 fontsize=9)
    ax.grid(alpha=0.3, which="both"), ax.legend(fontsize=8)
    return save(fig, out_dir, f"{result.scenario}_growth", ".png")


def ratchet_figure(t, rho, delay_s: float, end: str, path: Path) -> Path:
    """ρ(t) of a run from rest with the delay on from t = 0: the running max ratchets."""
    import matplotlib.pyplot as plt  # (Agg: figures imports matplotlib first)

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(t, rho)
    ax.set_xlabel("t [s]"), ax.set_ylabel("ρ = running max ‖r‖∞ [rad/s]")
    ax.set_title(f"sinusoid (dt = 1 ms), delay {delay_s * 1e3:.0f} ms from the start: ρ ratchets ({end})", fontsize=9)
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    save_figure(fig, path)
    return path


def margin_vs_gamma_figure(panels: dict, gammas, path: Path) -> Path:
    """One panel per reference ({title: {ωc: {series name: margins [s] over gammas, or a float for the
    reference system}}}): horizon-free margins as lines, the simulated searches as markers."""
    import matplotlib.pyplot as plt  # (Agg: figures imports matplotlib first)

    fig, axes = plt.subplots(1, len(panels), figsize=(6 * len(panels), 4.5), squeeze=False)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    markers = "os^vD"
    for ax, (title, by_omega) in zip(axes[0], panels.items()):
        for c, (w, series) in enumerate(by_omega.items()):
            color = colors[c % len(colors)]
            searches = 0
            for name, values in series.items():
                if name.startswith("reference"):
                    if values is not None and np.isfinite(values):
                        ax.axhline(values * 1e3, color=color, ls=":", lw=1)
                    continue
                y = np.array([np.nan if v is None else v for v in values], dtype=float) * 1e3
                if name.startswith("search"):
                    ax.semilogx(gammas, y, markers[searches % len(markers)], color=color, ms=4, mfc="none",
                                label=f"ωc = {w:g}: {name}")
                    searches += 1
                else:
                    style = "--" if "continuous" in name else "-." if "0.25" in name else "-"
                    ax.semilogx(gammas, y, style, color=color, label=f"ωc = {w:g}: {name}")
        ax.set_xlabel("Γ"), ax.set_ylabel("delay margin [ms]")
        ax.set_title(f"{title} (dotted: the reference system)", fontsize=9)
        ax.grid(alpha=0.3, which="both"), ax.legend(fontsize=6, ncol=2)
    save_figure(fig, path)
    return path
