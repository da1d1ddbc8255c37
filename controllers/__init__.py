"""What decides the torque, from measurements alone (numpy only: no robot model here)."""

from .errors import ControllerError, InvalidParameter
from .filters import FilteredDerivative, FirstOrderLowPass, SecondOrderLowPass, zoh_discretize
from .kernel_operands import operand
from .controller_config import CONTROLLER_TYPES, MODEL_BASED, REGRESSORS, ControllerConfig
from .model_gains import ComputedTorqueGains, SlotineLiGains
from .dynamics_model import DynamicsModel, JointState
from .computed_torque import ComputedTorqueBatch
from .slotine_li import SlotineLiBatch
from .batch_controller import BatchController
from .batch_baselines import PDBatch, ReferenceBatch
from .factory import make_batch_controller
from .l1_batch import L1Batch
from .l1_pc_batch import L1PCBatch
from .mrac import MRACBatch
from .projection import projection
from .references import BatchSinusoidReference, ConstantReference
from .command import ReferenceGenerator, WristEstimator, damped_pseudoinverse
from .switching import FOLLOW, STATIC, Supervisor, Switch

__all__ = [
    "operand",
    "FOLLOW", "STATIC", "ReferenceGenerator", "damped_pseudoinverse", "Supervisor", "Switch", "WristEstimator",
    "CONTROLLER_TYPES", "REGRESSORS", "ConstantReference", "ControllerError", "FilteredDerivative",
    "FirstOrderLowPass", "InvalidParameter", "ControllerConfig", "SecondOrderLowPass", "projection",
    "BatchController", "L1Batch", "L1PCBatch", "MRACBatch", "PDBatch", "ReferenceBatch", "make_batch_controller",
    "BatchSinusoidReference",
    "zoh_discretize", "MODEL_BASED", "ComputedTorqueGains", "SlotineLiGains", "DynamicsModel", "JointState",
    "ComputedTorqueBatch", "SlotineLiBatch",
]
