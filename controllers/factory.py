"""Controllers by type name (the scenario's ``controller.type``)."""

from __future__ import annotations

from typing import Sequence

from .baselines import PDController, ReferenceSystemController
from .batch_baselines import PDBatch, ReferenceBatch
from .errors import InvalidParameter
from .interface import JointController
from .l1_config import CONTROLLER_TYPES, L1Config
from .l1_batch import L1Batch
from .l1_pc_batch import L1PCBatch, L1PCController
from .l1_sampled import L1Controller
from .mrac import MRACBatch, MRACController

_CLASSES = {"l1": L1Controller, "l1-pc": L1PCController, "mrac": MRACController, "pd": PDController,
            "reference-system": ReferenceSystemController}


def make_controller(kind: str, config: L1Config, n: int, dt: float) -> JointController:
    """Controller by type name: l1 | pd | reference-system | mrac."""
    if kind not in _CLASSES:
        raise InvalidParameter("controller.type", kind, " | ".join(CONTROLLER_TYPES))
    return _CLASSES[kind](config, n, dt)


_BATCH_CLASSES = {"l1": L1Batch, "l1-pc": L1PCBatch, "mrac": MRACBatch, "pd": PDBatch,
                  "reference-system": ReferenceBatch}


def make_batch_controller(kind: str, configs: Sequence[L1Config], n: int, dt: float):
    """B runs of one controller type in lockstep, each with its own parameters."""
    if kind not in _BATCH_CLASSES:
        raise InvalidParameter("controller.type", kind, " | ".join(CONTROLLER_TYPES))
    return _BATCH_CLASSES[kind](configs, n, dt)
