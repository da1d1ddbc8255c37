"""What is controlled: robot models and their physics (Pinocchio)."""

from .errors import DimensionError, InvalidRobotEntry, RobotError, UnknownRobot
from .kinematics import Kinematics
from .model import Robot, load_catalog, load_robot, robot_names
from .paper_arm import PaperArmParameters, build_paper_arm, paper_arm_fk
from .batch_plant import BatchPlant, BatchPlantError
from .plant import Plant
from .dynamics import RigidBodyDynamics

__all__ = [
    "BatchPlant", "BatchPlantError", "DimensionError", "InvalidRobotEntry", "Kinematics", "PaperArmParameters", "Plant", "RigidBodyDynamics", "Robot", "RobotError",
    "UnknownRobot", "build_paper_arm", "load_catalog", "load_robot", "paper_arm_fk",
    "robot_names",
]
