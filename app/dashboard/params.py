"""What a browser may set, and how each value is validated and clamped on the server.

viser does not clamp slider values arriving from a browser, so every callback passes its value
through ``clamp`` or ``choose`` before handing it to the simulation thread.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from app.config import DELAY_TARGETS
from app.errors import AppError, quoted
from controllers import CONTROLLER_TYPES, REGRESSORS
from robots import load_catalog, robot_names

MODES = ("drag", "step", "sinusoid", "switching")
MODE_LABELS = {
    "drag": "drag-to-command (Section 5, switching)",
    "step": "trajectory tracking: step",
    "sinusoid": "trajectory tracking: sinusoid",
    "switching": "the paper's scripted switching run",
}


@dataclass(frozen=True)
class Range:
    low: float
    high: float
    step: float


RANGES: dict[str, Range] = {
    "log10_gamma": Range(2.0, 7.0, 0.1),  # Γ from 1e2 to 1e7
    "omega_c": Range(1.0, 40.0, 0.5),  # [rad/s]
    "delay_ms": Range(0.0, 400.0, 1.0),  # [ms]
    "noise": Range(0.0, 0.5, 0.01),  # [rad/s]
    "f_cr": Range(0.0, 1.0, 0.005),  # [N]
    "v_cr": Range(0.0, 1.0, 0.005),  # [m/s]
    "alpha": Range(-2.0, 2.0, 0.1),  # [rad]
    "gamma_a": Range(0.0, 50.0, 0.5),  # Slotine–Li's Γ_a (0: no adaptation); 500 diverges at 1 ms
    "k_d": Range(0.5, 20.0, 0.5),  # [N m s/rad] Slotine–Li's K_D
    "payload_scale": Range(0.5, 1.5, 0.05),  # computed torque's model payload / the true one
}
#: speed = simulated seconds per wall second, chosen by its label
SPEEDS: dict[str, float] = {"×1/8": 0.125, "×1/4": 0.25, "×1/2": 0.5, "×1": 1.0, "×2": 2.0, "×4": 4.0, "×8": 8.0}
SPEED_LABELS = {v: k for k, v in SPEEDS.items()}
CHOICES: dict[str, tuple[str, ...]] = {
    "mode": MODES, "controller_type": CONTROLLER_TYPES, "regressor": REGRESSORS, "applies_to": DELAY_TARGETS,
    "speed": tuple(SPEEDS),
}
#: the dashboard's switching rule: follow above F_cr or V_cr, leave following only below
#: (1 − HYSTERESIS) × F_cr and V_cr, and stay in a mode at least DWELL_S. Measured on the paper arm
#: (a wrist dragged at 0.5–2 cm/s for 15 s): the paper's rule (h = 0, no dwell) switches 20–33
#: times, h = 0.5 still 11–18, h = 0.9 with a 0.5 s dwell once. The "paper's rule" checkbox
#: restores h = 0 and no dwell.
HYSTERESIS = 0.9
DWELL_S = 0.5  # [s]


#: what the panel says under the controller choice (the gains it shows depend on the type)
CONTROLLER_NOTES = {
    "l1": "",
    "l1-pc": "*l1-pc*: σ̂ is recomputed every control period from r̃ (piecewise-constant law): "
             "its adaptation rate is set by the period, not by Γ.",
    "mrac": "*mrac*: L1's predictor and adaptation with u = η̂ (no C(s)); started at Γ ≥ 1e5 (Reset) it "
            "diverges within 0.1 s at the 1 ms period.",
    "slotine-li": "*slotine-li*: τ = Y â − K_D s with Pinocchio's regressor Y; â learns from 0 (Γ_a).",
    "computed-torque": "*computed-torque*: τ = rnea(q, q̇, q̈d − Λ ė + A_m r) with the model; "
                       "payload scale ≠ 1 gives the model a wrong payload (paper arm only).",
    "pd": "*pd*: u = 0, the torque is A_m r alone.",
    "reference-system": "*reference-system*: η = the true f (the Γ → ∞ limit of L1).",
}

#: the controller gains a panel can set, and which of them each type uses (the folder shows only those)
CONTROLLER_GAINS = ("log10_gamma", "omega_c", "regressor", "gamma_a", "k_d", "payload_scale")
GAINS_BY_TYPE: dict[str, tuple[str, ...]] = {
    "l1": ("log10_gamma", "omega_c", "regressor"),
    "l1-pc": ("omega_c",),  # its rate is set by the control period
    "mrac": ("log10_gamma", "regressor"),  # u = η̂: no C(s)
    "slotine-li": ("gamma_a", "k_d"),
    "computed-torque": ("payload_scale",),
    "pd": (),
    "reference-system": ("omega_c",),
}


#: the gain sliders' labels (the ghost's folder prefixes "Ghost ")
GAIN_LABELS = {"log10_gamma": "log10 Γ", "omega_c": "ωc [rad/s]", "gamma_a": "Γ_a (adaptation gain)",
               "k_d": "K_D [N m s/rad]", "payload_scale": "Model payload × (1: exact)"}


def uses(controller_type: str, gain: str) -> bool:
    """Whether a controller folder shows ``gain`` for this type (``GAINS_BY_TYPE``)."""
    return gain in GAINS_BY_TYPE.get(controller_type, ())


def has_payload(robot: str) -> bool:
    """Whether the catalog robot has a payload a model can get wrong (the paper arm's tip mass)."""
    return load_catalog().get(robot, {}).get("source") == "builtin:paper-arm"  # unknown: refused elsewhere


class RefusedValue(AppError):
    """A browser value the server does not take (named, expected, and at most 80 characters of it)."""

    def __init__(self, name: str, value, expected: str):
        self.name, self.value, self.expected = name, value, expected
        super().__init__(f"{name}: expected {expected}, got {quoted(value)}")


def clamp(name: str, value) -> float:
    """The value inside its range; a non-number or non-finite value is refused."""
    r = RANGES[name]
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise RefusedValue(name, value, f"a number in [{r.low:g}, {r.high:g}]") from None
    if not math.isfinite(x):
        raise RefusedValue(name, value, f"a finite number in [{r.low:g}, {r.high:g}]")
    return min(max(x, r.low), r.high)


def flag(name: str, value) -> bool:
    """A checkbox value: a real bool (the string "false" is refused, not counted as True)."""
    if not isinstance(value, bool):
        raise RefusedValue(name, value, "true or false")
    return value


def choose(name: str, value) -> str:
    allowed = robot_names() if name == "robot" else CHOICES[name]
    if value not in allowed:
        raise RefusedValue(name, value, "one of " + " | ".join(allowed))
    return value


@dataclass(frozen=True)
class Settings:
    """Everything the panel sets; the simulation thread owns the current copy."""

    mode: str = "drag"
    robot: str = "paper-arm"
    controller_type: str = "l1"
    log10_gamma: float = 5.0
    omega_c: float = 12.0
    regressor: str = "running-max"
    delay_ms: float = 0.0
    applies_to: str = "adaptive"
    noise: float = 0.0
    base_motion: bool = False
    f_cr: float = 0.05
    v_cr: float = 0.05
    alpha: float = 1.0
    paper_rule: bool = False  # True: the paper's switching rule (no hysteresis, no dwell)
    speed: float = 1.0
    gamma_a: float = 10.0  # Slotine–Li's Γ_a (controllers.SlotineLiGains' default)
    k_d: float = 5.0  # [N m s/rad] Slotine–Li's K_D
    payload_scale: float = 1.0  # computed torque's model payload / the true one

    def with_(self, **changes) -> "Settings":
        return replace(self, **changes)

    @property
    def hysteresis(self) -> float:
        return 0.0 if self.paper_rule else HYSTERESIS

    @property
    def min_dwell(self) -> float:
        """[s]"""
        return 0.0 if self.paper_rule else DWELL_S

    @property
    def gamma(self) -> float:
        return 10.0 ** self.log10_gamma

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


#: settings whose change rebuilds the simulation (the others act live)
REBUILD = {"mode", "robot"}
