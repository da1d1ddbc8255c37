"""Linear filters for a fixed sample time dt, each discretised exactly (zero-order-hold input).

- ``SecondOrderLowPass``: C(s) = ωc² / (s² + 2ζ ωc s + ωc²) per channel, unit DC gain.
- ``FirstOrderLowPass``: ω / (s + ω), for measured joint angles and forces.
- ``FilteredDerivative``: ω s / (s + ω), the derivative of a measured signal.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from . import _filter_kernel
from .errors import check_positive
from .kernel_operands import operand


def zoh_discretize(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(Ad, Bd) with x⁺ = Ad x + Bd u for ẋ = A x + B u, u held over dt (exact)."""
    n, m = B.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = A
    aug[:n, n:] = B
    E = expm(aug * dt)
    return E[:n, :n], E[:n, n:]


class SecondOrderLowPass:
    """C(s) = ωc² / (s² + 2ζ ωc s + ωc²) on ``channels`` channels, zero initial state.

    ``output`` is y(t_k); ``update(u_k)`` then holds u_k over [t_k, t_k + dt).
    """

    def __init__(self, omega_c: float, zeta: float, dt: float, channels: int):
        self.omega_c = check_positive("omega_c", omega_c)
        self.zeta = check_positive("zeta", zeta)
        self.dt = check_positive("dt", dt)
        self.channels = int(channels)
        w, z = self.omega_c, self.zeta
        A = np.array([[0.0, 1.0], [-w * w, -2.0 * z * w]])
        B = np.array([[0.0], [w * w]])
        self._Ad, Bd = zoh_discretize(A, B, self.dt)
        self._Bd = Bd[:, :1]  # (2, 1): broadcasts over channels
        self.reset()

    def reset(self, y0=None) -> None:
        """Zero state, or the steady state with output y0 (zero derivative)."""
        self._x = np.zeros((2, self.channels))
        if y0 is not None:
            self._x[0] = np.asarray(y0, dtype=float)

    @property
    def output(self) -> np.ndarray:
        return self._x[0].copy()

    @property
    def state(self) -> np.ndarray:
        return self._x.copy()

    @property
    def transition(self) -> tuple[np.ndarray, np.ndarray]:
        """(Ad (2, 2), Bd (2,)) of x⁺ = Ad x + Bd u, the same for every channel."""
        return self._Ad.copy(), self._Bd[:, 0].copy()

    def retuned(self, omega_c: float, zeta: float) -> "SecondOrderLowPass":
        """A filter with new ωc, ζ that continues from this one's state (u stays continuous)."""
        new = SecondOrderLowPass(omega_c, zeta, self.dt, self.channels)
        new._x = self._x.copy()
        return new

    def update(self, u: np.ndarray) -> np.ndarray:
        """Advance one sample with input u held; return the new output y(t_k + dt)."""
        self._x = self._Ad @ self._x + self._Bd * np.asarray(u, dtype=float)
        return self._x[0].copy()


class FirstOrderLowPass:
    """y' = ω (u − y), exact for u held over dt; ``update`` returns the new output."""

    def __init__(self, bandwidth: float, dt: float, y0):
        self.bandwidth = check_positive("bandwidth", bandwidth)
        self.dt = check_positive("dt", dt)
        self._alpha = float(1.0 - np.exp(-self.bandwidth * self.dt))
        self.reset(y0)

    def reset(self, y0) -> None:
        self._y = np.array(y0, dtype=float)

    @property
    def output(self) -> np.ndarray:
        return self._y.copy()

    def update(self, u) -> np.ndarray:
        """y ← y + α (u − y); returns the new output (a copy)."""
        _, self._y, out = _first_order(self._y, self._alpha, self.bandwidth, u)
        return out


class FilteredDerivative:
    """ω s / (s + ω) applied to a signal x: returns ω (x − z), z = low-pass of x."""

    def __init__(self, bandwidth: float, dt: float, x0):
        self._lp = FirstOrderLowPass(bandwidth, dt, x0)

    def reset(self, x0) -> None:
        self._lp.reset(x0)

    def update(self, x) -> np.ndarray:
        """ω (x − z), then z ← z + α (x − z)."""
        lp = self._lp
        derivative, lp._y, _ = _first_order(lp._y, lp._alpha, lp.bandwidth, x)
        return derivative


def _first_order(y: np.ndarray, alpha: float, omega: float, x):
    """(ω (x − y), y + α (x − y), a copy of it): one sample of ω / (s + ω) (csrc/filter_kernel.c)."""
    try:
        return _filter_kernel.step(y, alpha, omega, x)
    except (TypeError, ValueError):  # x not a float64 array of y's size: as numpy would broadcast it
        return _filter_kernel.step(y, alpha, omega, operand(x, y.shape))
