"""Controllers by type name (the scenario's ``controller.type``): a ``BatchController`` for B runs."""

from __future__ import annotations

from typing import Sequence

from .batch_baselines import PDBatch, ReferenceBatch
from .batch_controller import BatchController
from .computed_torque import ComputedTorqueBatch
from .dynamics_model import DynamicsSource
from .errors import InvalidParameter
from .controller_config import CONTROLLER_TYPES, ControllerConfig
from .l1_batch import L1Batch
from .l1_pc_batch import L1PCBatch
from .mrac import MRACBatch
from .slotine_li import SlotineLiBatch

_BATCH_CLASSES = {"l1": L1Batch, "l1-pc": L1PCBatch, "mrac": MRACBatch, "slotine-li": SlotineLiBatch,
                  "computed-torque": ComputedTorqueBatch, "pd": PDBatch, "reference-system": ReferenceBatch}


def make_batch_controller(kind: str, configs: Sequence[ControllerConfig], n: int, dt: float,
                          dynamics: DynamicsSource | None = None) -> BatchController:
    """B runs of one controller type in lockstep, each with its own parameters. ``dynamics``: the
    model source the model-based types need (``controllers.dynamics_model``); the others ignore it."""
    if kind not in _BATCH_CLASSES:
        raise InvalidParameter("controller.type", kind, " | ".join(CONTROLLER_TYPES))
    cls = _BATCH_CLASSES[kind]
    if not cls.needs_model:
        return cls(configs, n, dt)
    if dynamics is None:
        raise InvalidParameter("dynamics", None, f"a model source: {kind} is model-based (the engine passes one)")
    return cls(configs, n, dt, dynamics)
