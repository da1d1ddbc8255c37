"""What a browser may set: each number's range, each choice's options, and how a value arriving from
a browser is clamped, chosen or refused on the server.

viser does not clamp slider values arriving from a browser, so every callback passes its value
through ``clamp``, ``flag`` or ``choose`` before handing it to the simulation thread.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from app.config import DELAY_TARGETS
from app.errors import AppError, quoted
from controllers import CONTROLLER_TYPES, REGRESSORS
from robots import robot_names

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


class RefusedValue(AppError):
    """A browser value the server does not take (named, expected, and at most 80 characters of it)."""

    def __init__(self, name: str, value, expected: str):
        self.name, self.value, self.expected = name, value, expected
        super().__init__(f"{name}: expected {expected}, got {quoted(value)}")


def clamp_number(name: str, value, expected: str = "a finite number") -> float:
    """``value`` as a finite float; anything else is refused."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise RefusedValue(name, value, expected) from None
    if not math.isfinite(x):
        raise RefusedValue(name, value, expected)
    return x


def clamp(name: str, value) -> float:
    """The value inside its range; a non-number or non-finite value is refused."""
    r = RANGES[name]
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise RefusedValue(name, value, f"a number in [{r.low:g}, {r.high:g}]") from None
    x = clamp_number(name, x, f"a finite number in [{r.low:g}, {r.high:g}]")
    return min(max(x, r.low), r.high)


def in_range(name: str, value, label: str | None = None) -> float:
    """``value`` if it lies in its range (a constructor's check: nothing is clamped), else RefusedValue."""
    r = RANGES[name]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or clamp(name, value) != value:
        raise RefusedValue(label or name, value, f"a number in [{r.low:g}, {r.high:g}]")
    return float(value)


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
