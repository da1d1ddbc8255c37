"""What decides the torque, from measurements alone (numpy only: no robot model here)."""

from .errors import ControllerError, InvalidParameter
from .filters import FilteredDerivative, FirstOrderLowPass, SecondOrderLowPass, zoh_discretize
from .controller_config import CONTROLLER_TYPES, MODEL_BASED, REGRESSORS, ControllerConfig
from .model_gains import ComputedTorqueGains, SlotineLiGains
from .dynamics_model import DynamicsModel, JointState
from .computed_torque import ComputedTorqueBatch
from .slotine_li import SlotineLiBatch
from .interface import ControlInput, JointController
from .l1_sampled import L1Controller, L1State
from .baselines import PDController, ReferenceSystemController
from .factory import make_batch_controller, make_controller
from .l1_batch import L1Batch
from .mrac import MRACBatch, MRACController
from .projection import projection
from .references import BatchSinusoidReference, ConstantReference
from .command import ReferenceGenerator, WristEstimator, damped_pseudoinverse
from .switching import FOLLOW, STATIC, Supervisor, Switch

__all__ = [
    "FOLLOW", "STATIC", "ReferenceGenerator", "damped_pseudoinverse", "Supervisor", "Switch", "WristEstimator",
    "CONTROLLER_TYPES", "REGRESSORS", "ConstantReference", "ControlInput", "ControllerError", "FilteredDerivative",
    "FirstOrderLowPass", "InvalidParameter", "JointController", "ControllerConfig", "L1Controller", "L1State", "PDController",
    "ReferenceSystemController", "SecondOrderLowPass", "make_controller", "projection",
    "L1Batch", "MRACBatch", "MRACController", "make_batch_controller", "BatchSinusoidReference",
    "zoh_discretize", "MODEL_BASED", "ComputedTorqueGains", "SlotineLiGains", "DynamicsModel", "JointState",
    "ComputedTorqueBatch", "SlotineLiBatch",
]
