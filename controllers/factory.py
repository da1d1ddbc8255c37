"""Controllers by type name (the scenario's ``controller.type``)."""

from __future__ import annotations

from typing import Sequence

from .baselines import PDController, ReferenceSystemController
from .batch_baselines import PDBatch, ReferenceBatch
from .computed_torque import ComputedTorqueBatch
from .dynamics_model import DynamicsSource
from .errors import InvalidParameter
from .interface import JointController
from .controller_config import CONTROLLER_TYPES, ControllerConfig
from .l1_batch import L1Batch
from .l1_pc_batch import L1PCBatch, L1PCController
from .l1_sampled import L1Controller
from .mrac import MRACBatch, MRACController
from .slotine_li import SlotineLiBatch

_CLASSES = {"l1": L1Controller, "l1-pc": L1PCController, "mrac": MRACController, "pd": PDController,
            "reference-system": ReferenceSystemController}


def make_controller(kind: str, config: ControllerConfig, n: int, dt: float) -> JointController:
    """A single-run controller of a model-free type (the model-based ones run batched: ``make_batch_controller``)."""
    if kind not in _CLASSES:
        raise InvalidParameter("controller.type", kind, " | ".join(_CLASSES) + " (a single-run, model-free type)")
    return _CLASSES[kind](config, n, dt)


_BATCH_CLASSES = {"l1": L1Batch, "l1-pc": L1PCBatch, "mrac": MRACBatch, "slotine-li": SlotineLiBatch,
                  "computed-torque": ComputedTorqueBatch, "pd": PDBatch, "reference-system": ReferenceBatch}


def make_batch_controller(kind: str, configs: Sequence[ControllerConfig], n: int, dt: float,
                          dynamics: DynamicsSource | None = None):
    """B runs of one controller type in lockstep, each with its own parameters. ``dynamics``: the
    model source the model-based types need (``controllers.dynamics_model``); the others ignore it."""
    if kind not in _BATCH_CLASSES:
        raise InvalidParameter("controller.type", kind, " | ".join(CONTROLLER_TYPES))
    cls = _BATCH_CLASSES[kind]
    if not getattr(cls, "needs_model", False):
        return cls(configs, n, dt)
    if dynamics is None:
        raise InvalidParameter("dynamics", None, f"a model source: {kind} is model-based (the engine passes one)")
    return cls(configs, n, dt, dynamics)
