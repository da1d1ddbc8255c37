"""A controller as a panel folder sets it: its type and gains (``ControllerSettings``), which gains
each type uses, what the folder says about each type, and Γ as the paper writes it.

The main run and the ghost each hold one ``ControllerSettings``; the live scenario, the live
changes, the margin's key and label read it. Every gain is kept when the type changes (a gain the
new type does not use waits, hidden, for a type that does).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

from robots import load_catalog

from .allowed_values import RefusedValue, choose, in_range

#: the controller gains a folder can set, and which of them each type uses (the folder shows only those)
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

#: what a folder says under the controller choice (the gains it shows depend on the type)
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

#: the gain sliders' labels (the ghost's folder prefixes "Ghost ")
GAIN_LABELS = {"log10_gamma": "log10 Γ", "omega_c": "ωc [rad/s]", "gamma_a": "Γ_a (adaptation gain)",
               "k_d": "K_D [N m s/rad]", "payload_scale": "Model payload × (1: exact)"}


def gamma_text(gamma: float) -> str:
    """1e5, 3.16e5: Γ as the paper writes it."""
    mantissa, exponent = f"{gamma:.2e}".split("e")
    mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa}e{int(exponent)}"


def has_payload(robot: str) -> bool:
    """Whether the catalog robot has a payload a model can get wrong (the paper arm's tip mass)."""
    return load_catalog().get(robot, {}).get("source") == "builtin:paper-arm"  # unknown: refused elsewhere


@dataclass(frozen=True)
class ControllerSettings:
    """A controller's type and every gain a folder can set (validated here, once: a type the folders
    know, a known regressor, each number inside its slider's range)."""

    controller_type: str = "l1"
    log10_gamma: float = 5.0
    omega_c: float = 12.0  # [rad/s]
    regressor: str = "running-max"
    gamma_a: float = 10.0  # Slotine–Li's Γ_a (controllers.SlotineLiGains' default)
    k_d: float = 5.0  # [N m s/rad] Slotine–Li's K_D
    payload_scale: float = 1.0  # computed torque's model payload / the true one

    def __post_init__(self):
        choose("controller_type", self.controller_type)
        if self.controller_type not in GAINS_BY_TYPE:
            raise RefusedValue("controller_type", self.controller_type, "one of " + " | ".join(GAINS_BY_TYPE))
        choose("regressor", self.regressor)
        for name in ("log10_gamma", "omega_c", "gamma_a", "k_d", "payload_scale"):
            object.__setattr__(self, name, in_range(name, getattr(self, name)))

    @property
    def gamma(self) -> float:
        return 10.0 ** self.log10_gamma

    @property
    def gains(self) -> tuple[str, ...]:
        """The gains this type uses (``GAINS_BY_TYPE``)."""
        return GAINS_BY_TYPE[self.controller_type]

    def uses(self, gain: str, robot: str = "paper-arm") -> bool:
        """Whether a folder shows ``gain`` for this type on ``robot`` (a payload scale needs a payload)."""
        return gain in self.gains and (gain != "payload_scale" or has_payload(robot))

    def with_(self, **changes) -> "ControllerSettings":
        return replace(self, **changes)

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


CONTROLLER_FIELDS = tuple(f.name for f in fields(ControllerSettings))


def fold_controller_fields(changes: dict, controller: ControllerSettings) -> dict:
    """``changes`` with each controller field's name (``k_d=8``, as a folder hands one gain over) folded
    into one "controller": ``changes["controller"]`` if given, else ``controller``, with those fields."""
    gains = {k: v for k, v in changes.items() if k in CONTROLLER_FIELDS}
    if not gains:
        return changes
    rest = {k: v for k, v in changes.items() if k not in gains}
    rest["controller"] = rest.get("controller", controller).with_(**gains)
    return rest
