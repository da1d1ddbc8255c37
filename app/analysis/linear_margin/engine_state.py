"""The engine's full state of one run as a vector, and the delayed signal broken out of the loop.

The linearization perturbs and reads the state the engine (``app.sim.engine.BatchSimulation``)
carries from one control period to the next, for run k:

- the plant: q, q̇ (public order) and, for the reference system, q̈ of the last sub-step (its f is
  computed from the plant's current acceleration) and the previous period's u;
- the controller: the stacked state [r̂; θ̂; σ̂; u; u̇] of the L1 family (``l1``, ``mrac``,
  ``l1-pc``) or C(s)'s state (u, u̇) of the reference system;
- ρ, the running max of ‖r‖∞, is *not* a state here: it is held as a parameter (``set_rho``);
  the linearization is valid while ‖r‖∞ stays below it.

The delayed signal w (what the plant receives: u and u̇, or u_T for ``delay.applies_to: total``)
is broken out: the engine runs with a one-period delay line whose slot is written before each
period (``set_applied``) and read after it (``read_sent``: the signal the controller sent).
This module reads and writes the engine's private arrays; it is the one place that does.
"""

from __future__ import annotations

import numpy as np

from app.errors import AppError

L1_FAMILY = ("l1", "mrac", "l1-pc")
SUPPORTED = L1_FAMILY + ("reference-system", "pd")
WHY_NOT = {
    "computed-torque": "its command ramp keeps the last two samples inside the controller, not exposed to the "
                       "linearization (its feedback is model-based: a delay margin of a computed-torque loop is "
                       "not the question this tool asks)",
    "slotine-li": "its parameter estimate (10 per link + 2 per joint) is not exposed to the linearization yet",
}


class UnsupportedController(AppError):
    """The controller type has no linearization here; says why."""


def check_supported(kind: str) -> None:
    if kind not in SUPPORTED:
        raise UnsupportedController(f"margin by linearization: expected a controller type of {', '.join(SUPPORTED)}, "
                                    f"got {kind!r} ({WHY_NOT.get(kind, 'not linearized')})")


def state_size(engine) -> int:
    n = engine.n
    if engine.kind in L1_FAMILY:
        return 2 * n + 5 * n
    if engine.kind == "reference-system":
        return 2 * n + 2 * n + 2 * n
    return 2 * n


def state_labels(engine) -> list[str]:
    """A name per state entry, public joint order (q1.. for the plant, r̂1.., θ̂1.. for the controller)."""
    n = engine.n
    joints = lambda s: [f"{s}{i + 1}" for i in range(n)]  # noqa: E731
    names = joints("q") + joints("v")
    if engine.kind in L1_FAMILY:
        names += joints("r_hat") + joints("theta") + joints("sigma") + joints("u") + joints("u_dot")
    elif engine.kind == "reference-system":
        names += joints("u") + joints("u_dot") + joints("a") + joints("u_prev")
    return names


def get_states(engine) -> np.ndarray:
    """Every run's state, (B, N)."""
    plant, ctrl, B = engine.plant, engine.controller, engine.B
    parts = [plant.q, plant.v]
    if engine.kind in L1_FAMILY:
        parts.append(ctrl.x.reshape(B, -1))
    elif engine.kind == "reference-system":
        parts += [ctrl._x.reshape(B, -1), plant.a, engine._u_prev]
    return np.concatenate(parts, axis=1)


def set_states(engine, Z: np.ndarray) -> None:
    """Every run's state from the rows of Z (B, N)."""
    n, B, plant, ctrl = engine.n, engine.B, engine.plant, engine.controller
    Z = np.asarray(Z, dtype=float).reshape(B, -1)
    rest = Z[:, 2 * n:]
    reference_system = engine.kind == "reference-system"
    plant.set_states(Z[:, :n], Z[:, n:2 * n], rest[:, 2 * n:3 * n] if reference_system else None)
    if engine.kind in L1_FAMILY:
        ctrl.x = rest.reshape(B, 5, n).copy()
    elif reference_system:
        ctrl._x = rest[:, :2 * n].reshape(B, 2, n).copy()
        engine._u_prev = rest[:, 3 * n:].copy()


def get_state(engine, k: int) -> np.ndarray:
    return get_states(engine)[k]


def get_rho(engine, k: int) -> float:
    """Run k's running max of ‖r‖∞; NaN for the reference system and pd, which have no ρ."""
    return float(engine.controller.rho[k]) if engine.kind in L1_FAMILY else float("nan")


def set_rho(engine, rho) -> None:
    """Hold ρ at ``rho`` (one number or one per run) for the next period (its closed form is rebuilt
    when ρ changed); the reference system and pd have no ρ."""
    if engine.kind in L1_FAMILY:
        engine.controller.rho[:] = rho


def projection_active(engine, k: int) -> bool:
    """The projection acts on run k's next sample (some |θ̂|, |σ̂| outside its free region)."""
    ctrl = engine.controller
    if engine.kind not in ("l1", "mrac"):
        return False
    return bool(np.abs(ctrl.x[k, 1:3]).max() >= ctrl._inner[k])


def signal_size(engine) -> int:
    return 2 * engine.n


def break_loop(engine) -> None:
    """Every run's delay set to one period: the plant then receives the slot ``set_applied`` wrote."""
    if engine.delay.capacity < 1:
        raise AppError("margin: the engine keeps no command history (expected delay_capacity_s >= dt)")
    for k in range(engine.B):
        engine.set_delay(k, engine.dt)


def set_applied(engine, W: np.ndarray) -> None:
    """The signal each run's plant receives in the next period, rows of W (B, m): u and u̇ (u_T and 0
    for a total delay). The loop must be broken (``break_loop``: every run one period)."""
    line = engine.delay
    line._buf[(line._i - 1) % line.capacity] = W


def read_sent(engine) -> np.ndarray:
    """The signal each run's controller sent in the period just stepped, (B, m)."""
    line = engine.delay
    return line._buf[(line._i - 1) % line.capacity].copy()
