"""Plug a controller of your own into the engine: a PD with gravity compensation on the paper's sinusoid.

The engine drives any ``controllers.BatchController`` (controllers/batch_controller.py): B runs of
n joints, a ``step`` returning the adaptive part u (and its rate) per run, and ``servo_gains`` g,
which the plant closes continuously as u_T = u + g r with r = ė + Λ e. Here u = ĝ(q), the model's
gravity torque, and g = −K_D, so u_T = ĝ(q) − K_D (ė + Λ e): a PD (K_P = K_D Λ) with gravity
compensation. It is run beside the built-in ``pd`` (u = 0, the same servo) and ``l1``, and the
max RMS tracking error of each is printed.

    python examples/custom_controller.py --duration 10
"""

from __future__ import annotations

import argparse

import numpy as np

from app.analysis.summary import summarize
from app.config import load_scenario
from app.sim import make_simulation
from controllers import BatchController


class GravityCompensatedPD:
    """u = ĝ(q) from the robot's model; the plant's servo closes −K_D r (``servo_gains``)."""

    kind = "pd-gravity"
    needs_true_f = False  # the true uncertainty is not read
    needs_model = True  # step reads the joint state (``joint``)

    def __init__(self, configs, n: int, dt: float, model, k_d: float = 5.0):
        self.B, self.n, self.dt = len(configs), n, dt
        self.configs = list(configs)
        self.model = model  # a controllers.DynamicsModel (the engine's robots.RigidBodyDynamics)
        self.k_d = k_d  # [N m s/rad]
        self.r_tilde = np.zeros((self.B, n))  # no predictor: r̃ = 0
        self._u = np.zeros((self.B, n))

    def reset(self, r0, runs=slice(None)) -> None:
        self._u[runs] = 0.0

    def reinit_predictor(self, k: int, r) -> None:
        """No predictor."""

    def set_config(self, k: int, config) -> None:
        self.configs[k] = config

    def step(self, r, *, u_pred=None, f_true=None, active=None, joint=None):
        rest = np.zeros_like(joint.q)
        gravity = self.model.inverse_dynamics(joint.q, rest, rest)  # ĝ(q) [N m]: ID at zero velocity and acceleration
        self._u = gravity if active is None else np.where(active[:, None], gravity, self._u)
        return self._u.copy(), np.zeros_like(self._u)  # held over the period (no ramp)

    def u_now(self) -> np.ndarray:
        return self._u.copy()

    def eta_hat(self) -> np.ndarray:
        return np.zeros((self.B, self.n))

    def servo_gains(self) -> np.ndarray:
        return np.full(self.B, -self.k_d)


def max_rms_error(kind: str, duration: float) -> tuple[str, float]:
    """(status, max RMS of q − qd over the joints [rad]) of the sinusoid run with controller ``kind``."""
    sim = make_simulation(load_scenario("sinusoid", [f"duration={duration}"]))
    if kind == "pd-gravity":
        engine = sim.engine
        custom = GravityCompensatedPD(engine.configs, engine.n, engine.dt, engine.dynamics())
        assert isinstance(custom, BatchController)  # the Protocol's members are all there
        engine.set_controller(custom, np.zeros((engine.B, engine.n)))  # r0 unused: no predictor
    else:
        sim.set_controller_type(kind)
    summary = summarize(sim.run())
    return summary["status"], summary["max_rms_error"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds [s]")
    args = parser.parse_args()
    print(f"paper arm, sinusoid, {args.duration:g} s")
    print(f"{'controller':12s} {'status':8s} max RMS error [rad]")
    for kind in ("pd-gravity", "pd", "l1"):
        status, error = max_rms_error(kind, args.duration)
        print(f"{kind:12s} {status:8s} {error:.6g}")


if __name__ == "__main__":
    main()
