"""What decides the torque, from measurements alone (numpy only: no robot model here)."""

from .errors import ControllerError, InvalidParameter
from .filters import FilteredDerivative, FirstOrderLowPass, SecondOrderLowPass, zoh_discretize
from .l1 import (CONTROLLER_TYPES, REGRESSORS, JointController, L1Config, L1Controller, PDController,
                 ReferenceSystemController, make_controller)
from .projection import projection
from .references import ConstantReference, SinusoidReference
from .command import ReferenceGenerator, WristEstimator, damped_pseudoinverse
from .switching import FOLLOW, STATIC, Supervisor, Switch

__all__ = [
    "FOLLOW", "STATIC", "ReferenceGenerator", "damped_pseudoinverse", "Supervisor", "Switch", "WristEstimator",
    "CONTROLLER_TYPES", "REGRESSORS", "ConstantReference", "ControllerError", "FilteredDerivative",
    "FirstOrderLowPass", "InvalidParameter", "JointController", "L1Config", "L1Controller", "PDController",
    "ReferenceSystemController", "SecondOrderLowPass", "SinusoidReference", "make_controller", "projection",
    "zoh_discretize",
]
