"""Supervisor: static positioning ⇄ command following (Section 5).

Enter command following when |F| > F_cr or the end-effector speed > V_cr; return to static
positioning when both are below. Optional hysteresis (leave following only below (1 − h) × each
threshold) and minimum dwell time (no switch sooner than ``min_dwell`` after the last); both off
by default, which is the paper's rule.
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import InvalidParameter, check_positive

STATIC = "static"
FOLLOW = "follow"


@dataclass(frozen=True)
class Switch:
    t: float  # [s]
    from_mode: str
    to_mode: str
    reason: str

    def as_dict(self) -> dict:
        return {"t": self.t, "from": self.from_mode, "to": self.to_mode, "reason": self.reason}


class Supervisor:
    def __init__(self, f_cr: float = 0.05, v_cr: float = 0.05, hysteresis: float = 0.0, min_dwell: float = 0.0,
                 mode: str = STATIC, t0: float = 0.0):
        self.f_cr = check_positive("switching.f_cr", f_cr, allow_zero=True)
        self.v_cr = check_positive("switching.v_cr", v_cr, allow_zero=True)
        self.hysteresis = check_positive("switching.hysteresis", hysteresis, allow_zero=True)
        if self.hysteresis >= 1.0:
            raise InvalidParameter("switching.hysteresis", hysteresis, "a fraction in [0, 1)")
        self.min_dwell = check_positive("switching.min_dwell", min_dwell, allow_zero=True)
        if mode not in (STATIC, FOLLOW):
            raise InvalidParameter("mode", mode, f"{STATIC} | {FOLLOW}")
        self.mode = mode
        self.log: list[Switch] = []
        self.reason = "start"
        self._since = float(t0)

    def set_thresholds(self, f_cr: float | None = None, v_cr: float | None = None) -> None:
        if f_cr is not None:
            self.f_cr = check_positive("switching.f_cr", f_cr, allow_zero=True)
        if v_cr is not None:
            self.v_cr = check_positive("switching.v_cr", v_cr, allow_zero=True)

    @property
    def last_switch(self) -> Switch | None:
        return self.log[-1] if self.log else None

    def update(self, t: float, force_norm: float, ee_speed: float) -> bool:
        """Decide the mode at time t [s] from |F| [N] and |v_ee| [m/s]; True if it switched now."""
        if t - self._since < self.min_dwell:
            return False
        if self.mode == STATIC:
            if force_norm > self.f_cr or ee_speed > self.v_cr:
                why = (f"|F| = {force_norm:.4f} N > F_cr = {self.f_cr:g} N" if force_norm > self.f_cr
                       else f"|v_ee| = {ee_speed:.4f} m/s > V_cr = {self.v_cr:g} m/s")
                return self._switch(t, FOLLOW, why)
        else:
            k = 1.0 - self.hysteresis
            if force_norm < k * self.f_cr and ee_speed < k * self.v_cr:
                return self._switch(t, STATIC, f"|F| = {force_norm:.4f} N and |v_ee| = {ee_speed:.4f} m/s "
                                               f"below {k * self.f_cr:g} N, {k * self.v_cr:g} m/s")
        return False

    def _switch(self, t: float, to: str, reason: str) -> bool:
        self.log.append(Switch(float(t), self.mode, to, reason))
        self.mode = to
        self.reason = reason
        self._since = float(t)
        return True
