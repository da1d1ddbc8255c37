"""The gains of the two model-based controllers, each in its own config section (validated once).

``controller.slotine_li``: Γ_a, K_D and the fraction of the true parameters the estimate starts
from; ``controller.computed_torque``: the payload scale of its model (1: the exact model). Both
share Λ (``controller.lam``) with L1; computed torque also A_m (``controller.a_m``).
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import check_positive


@dataclass(frozen=True)
class SlotineLiGains:
    """τ = Y(q, q̇, q̇_r, q̈_r) â − K_D s, dâ/dt = −Γ_a Yᵀ s (``controllers.slotine_li``)."""

    gamma_a: float = 10.0  # Γ_a = gamma_a I, the adaptation gain (the measured choice: docs/model.md#baselines)
    k_d: float = 5.0  # [N m s/rad] K_D = k_d I; 5 = −a_m, the damping of L1's A_m r servo
    initial_fraction: float = 0.0  # â(0) = fraction × the true parameters (0: nothing known)

    def __post_init__(self):
        check_positive("controller.slotine_li.gamma_a", self.gamma_a, allow_zero=True)
        check_positive("controller.slotine_li.k_d", self.k_d)
        check_positive("controller.slotine_li.initial_fraction", self.initial_fraction, allow_zero=True)


@dataclass(frozen=True)
class ComputedTorqueGains:
    """τ = M̂ (q̈d − Λ ė + A_m r) + Ĉ q̇ + ĝ + D̂ q̇ with the model's payload scaled (``controllers.computed_torque``)."""

    payload_scale: float = 1.0  # the model's payload = payload_scale × the true one (1.2: a 20 % model error)

    def __post_init__(self):
        check_positive("controller.computed_torque.payload_scale", self.payload_scale, allow_zero=True)
