"""The parameters of the L1 controller and of the baselines it is compared with, validated once.

See ``docs/model.md`` for the paper's values: Γ = 1e5, A_m = −5 I, Λ = I, C(s) with ωc = 12 rad/s,
ζ = 0.7, K_sp = 6 √Γ I + A_m.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from .errors import InvalidParameter, check_positive
from .model_gains import ComputedTorqueGains, SlotineLiGains

REGRESSORS = ("running-max", "instantaneous")
CONTROLLER_TYPES = ("l1", "l1-pc", "mrac", "slotine-li", "computed-torque", "pd", "reference-system")
MODEL_BASED = ("slotine-li", "computed-torque")  # the types given a robot model (controllers.dynamics_model)


def _negative(name: str, value, expected: str) -> float:
    """``value`` as a finite float < 0, or InvalidParameter naming ``name``."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InvalidParameter(name, value, expected) from None
    if not (math.isfinite(x) and x < 0.0):
        raise InvalidParameter(name, value, expected)
    return x


@dataclass(frozen=True)
class ControllerConfig:
    """Parameters of the L1 controller (and of the pd / reference-system / mrac baselines)."""

    gamma: float = 1.0e5  # adaptation gain Γ
    omega_c: float = 12.0  # [rad/s] C(s) bandwidth
    zeta: float = 0.7  # C(s) damping
    a_m: float = -5.0  # A_m = a_m I [1/s]
    lam: float = 1.0  # Λ = lam I [1/s]
    theta_bound: float = 1000.0
    sigma_bound: float = 1000.0
    projection_epsilon: float = 0.1  # boundary width of the smooth projection
    regressor: str = "running-max"
    k_sp: float | None = None  # predictor gain; None: 6 √Γ + a_m (the paper's)
    pc_pole: float = -10.0  # [1/s] A_s = pc_pole I of the piecewise-constant law (l1-pc; see l1_pc_batch)
    slotine_li: SlotineLiGains = field(default_factory=SlotineLiGains)  # the slotine-li type's own section
    computed_torque: ComputedTorqueGains = field(default_factory=ComputedTorqueGains)  # computed-torque's

    def __post_init__(self):
        check_positive("controller.gamma", self.gamma, allow_zero=True)
        check_positive("controller.omega_c", self.omega_c)
        check_positive("controller.zeta", self.zeta)
        check_positive("controller.lam", self.lam)
        check_positive("controller.theta_bound", self.theta_bound)
        check_positive("controller.sigma_bound", self.sigma_bound)
        check_positive("controller.projection_epsilon", self.projection_epsilon)
        a_m = _negative("controller.a_m", self.a_m, "a negative number (A_m = a_m I Hurwitz)")
        if self.regressor not in REGRESSORS:
            raise InvalidParameter("controller.regressor", self.regressor, " | ".join(REGRESSORS))
        _negative("controller.pc_pole", self.pc_pole, "a negative number (A_s Hurwitz)")
        for name, cls in (("slotine_li", SlotineLiGains), ("computed_torque", ComputedTorqueGains)):
            if not isinstance(getattr(self, name), cls):
                raise InvalidParameter(f"controller.{name}", getattr(self, name), f"a {cls.__name__}")
        if self.k_sp is not None:
            k = check_positive("controller.k_sp", self.k_sp, allow_zero=True)
            if not a_m - k < 0.0:
                raise InvalidParameter("controller.k_sp", self.k_sp, "a value making a_m - k_sp < 0")

    @property
    def predictor_gain(self) -> float:
        """K_sp (scalar, K_sp = k I): the paper's 6 √Γ I + A_m unless set."""
        return float(self.k_sp) if self.k_sp is not None else 6.0 * math.sqrt(self.gamma) + self.a_m

    @property
    def p(self) -> float:
        """P = p I solving A_mᵀ P + P A_m = −I."""
        return -1.0 / (2.0 * self.a_m)

    def replace(self, **changes) -> "ControllerConfig":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)
