"""MRAC: the L1 predictor and adaptation with u = η̂ (C(s) bypassed), the classic comparison.

The closed-form sample of ``l1_batch.L1Batch`` is reused as it is: its last two rows advance
C(s)'s state (u, u̇) by (u, u̇)⁺ = Ad (u, u̇) + Bd η̂⁺. With Ad = 0 and Bd = (1, 0) they become
u⁺ = η̂⁺, u̇⁺ = 0, so u is the estimate itself, held over each sample (one sample behind η̂, as
C(s)'s output is). No equation of the predictor or the adaptation is written again here.

Without the filter, the adaptation loop's bandwidth (√κ, κ = Γ p (ρ² + 1)) reaches the plant
unattenuated: at large Γ the input carries the fast estimate, and the time-delay margin shrinks
(docs/architecture.md, tests/test_mrac.py).
"""

from __future__ import annotations

import numpy as np

from .l1_batch import L1Batch
from .controller_config import ControllerConfig


class MRACBatch(L1Batch):
    """B runs of MRAC: ``L1Batch`` with C(s)'s rows of the closed-form map replaced by u⁺ = η̂⁺."""

    kind = "mrac"

    def _derive(self, k: int, c: ControllerConfig) -> None:
        super()._derive(k, c)
        self._Ad[k] = 0.0  # C(s)'s own dynamics: none
        self._Bd[k] = np.array([1.0, 0.0])  # u⁺ = η̂⁺, u̇⁺ = 0 (u held over the sample)

