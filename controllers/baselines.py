"""The baselines the L1 controller is compared with (``docs/model.md``), as single-run controllers:
pd and the reference system, each a batch of one of ``batch_baselines`` (one copy of each law)."""

from __future__ import annotations

from .batch_baselines import PDBatch, ReferenceBatch
from .batch_of_one import BatchOfOne


class PDController(BatchOfOne):
    """u = 0: the torque is A_m r alone (the arm without the adaptive part)."""

    kind = "pd"
    batch_class = PDBatch


class ReferenceSystemController(BatchOfOne):
    """η = the true f, supplied by the simulation: u = C(s) f, the Γ → ∞ limit [17–19]."""

    kind = "reference-system"
    needs_true_f = True
    batch_class = ReferenceBatch
