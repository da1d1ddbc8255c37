"""What decides the torque, from measurements alone (numpy only: no robot model here)."""

from .errors import ControllerError, InvalidParameter
from .filters import FilteredDerivative, FirstOrderLowPass, SecondOrderLowPass, zoh_discretize
from .l1 import (CONTROLLER_TYPES, REGRESSORS, JointController, L1Config, L1Controller, PDController,
                 ReferenceSystemController, make_controller)
from .projection import projection
from .references import ConstantReference, SinusoidReference

__all__ = [
    "CONTROLLER_TYPES", "REGRESSORS", "ConstantReference", "ControllerError", "FilteredDerivative",
    "FirstOrderLowPass", "InvalidParameter", "JointController", "L1Config", "L1Controller", "PDController",
    "ReferenceSystemController", "SecondOrderLowPass", "SinusoidReference", "make_controller", "projection",
    "zoh_discretize",
]
