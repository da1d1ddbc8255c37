"""Joint references: each returns (qd [rad], q̇d [rad/s], q̈d [rad/s²]) at time t [s]."""

from __future__ import annotations

import numpy as np

from ._reference_kernel import sinusoid
from .errors import InvalidParameter


class ConstantReference:
    """qd ≡ target (a step from t = 0, or static positioning)."""

    def __init__(self, target):
        self.target = np.array(target, dtype=float)
        if not np.all(np.isfinite(self.target)):
            raise InvalidParameter("reference.target", target, "finite joint angles")
        self.target.setflags(write=False)
        self._zero = np.zeros_like(self.target)

    def __call__(self, t: float):
        return self.target.copy(), self._zero.copy(), self._zero.copy()


class BatchSinusoidReference:
    """B runs' references in one: qd = offset + amplitude sin(ω t + phase), each (B, n); a step is
    the case amplitude = 0 (qd ≡ offset, q̇d = q̈d = 0 exactly)."""

    def __init__(self, offset, amplitude, omega, phase):
        self.offset = np.array(offset, dtype=float)
        if self.offset.ndim != 2:
            raise InvalidParameter("reference.offset", self.offset.shape, "a (runs, joints) array")
        B, n = self.offset.shape
        self.amplitude = np.broadcast_to(np.asarray(amplitude, dtype=float), (B, n)).copy()
        self.phase = np.broadcast_to(np.asarray(phase, dtype=float), (B, n)).copy()
        self.omega = np.broadcast_to(np.asarray(omega, dtype=float).reshape(-1, 1), (B, 1)).copy()
        for name, arr in (("offset", self.offset), ("amplitude", self.amplitude), ("phase", self.phase),
                          ("omega", self.omega)):
            if not np.all(np.isfinite(arr)):
                raise InvalidParameter(f"reference.{name}", arr.tolist(), "finite numbers")
        if np.any(self.omega < 0):
            raise InvalidParameter("reference.omega", self.omega.ravel().tolist(), "numbers >= 0")
        self._a_w = self.amplitude * self.omega
        self._a_w2 = -self.amplitude * self.omega * self.omega
        self._omega_n = np.broadcast_to(self.omega, (B, n)).copy()  # ω per joint: no broadcast in the call (same bits)

    def set_offset(self, k: int, offset) -> None:
        """Move run k's reference (a step's target) live."""
        self.offset[k] = offset

    def __call__(self, t: float):
        """(qd, q̇d, q̈d) at t [s], each a new (B, n) array (csrc/reference_kernel.c)."""
        return sinusoid(self._omega_n, self.phase, self.offset, self.amplitude, self._a_w, self._a_w2, float(t))
