"""Smooth projection operator (Pomet & Praly), per component.

With bound b and boundary width ε, f(θ) = ((1 + ε) θ² − b²) / (ε b²) is ≤ 0 inside
|θ| ≤ b / √(1 + ε), reaches 1 at |θ| = b. Proj(θ, y) = y (1 − f) where f > 0 and y θ > 0,
else y. Integrating θ̇ = Γ Proj(θ, y) from |θ| ≤ b keeps |θ| ≤ b.
"""

from __future__ import annotations

import numpy as np

from .errors import InvalidParameter


def projection(theta: np.ndarray, y: np.ndarray, bound: float, epsilon: float) -> np.ndarray:
    """Proj(θ, y) componentwise; θ, y arrays of one shape, bound b > 0, 0 < ε (numbers or arrays that broadcast)."""
    if not np.all(np.asarray(bound) > 0.0):
        raise InvalidParameter("bound", bound, "a number > 0 (or an array of them)")
    if not np.all(np.asarray(epsilon) > 0.0):
        raise InvalidParameter("epsilon", epsilon, "a number > 0 (or an array of them)")
    theta = np.asarray(theta, dtype=float)
    y = np.asarray(y, dtype=float)
    f = ((1.0 + epsilon) * theta * theta - bound * bound) / (epsilon * bound * bound)
    scale = np.where((f > 0.0) & (y * theta > 0.0), 1.0 - np.minimum(f, 1.0), 1.0)
    return y * scale
