# Robots by name. Public joint vectors follow `joint_order` (Pinocchio joint names); when it is
# omitted, Pinocchio's own order is used. Fields:
#   source:        builtin:paper-arm | urdf:<path under example-robot-data's robots/ folder>
#   ee_frame:      the end-effector frame (force sensor, command following)
#   home:          home pose [rad], public order
#   locked_joints: {joint name: value} removed with pin.buildReducedModel (e.g. fingers)
#   link_radius:   [m] (builtin:paper-arm only)
#   armature:      rotor inertia [kg m^2] per joint or one number for all
#   friction:      viscous friction [N m s/rad] per joint or one number for all
paper-arm:
  description: "The paper's 3-DOF pick-and-place arm (Section 3.8), cylinders of radius 0.02 m"
  source: builtin:paper-arm
  joint_order: [shoulder, elbow, base_yaw]
  ee_frame: ee
  home: [0.4, 2.0, 0.8]
  link_radius: 0.02
  armature: 0.0
  friction: 0.0

ur5:
  description: "Universal Robots UR5 (example-robot-data)"
  source: urdf:ur_description/urdf/ur5_robot.urdf
  ee_frame: tool0
  home: [0.0, -1.2, 1.5, -1.87, -1.57, 0.0]
  armature: 0.0
  friction: 0.0

panda:
  description: "Franka Emika Panda, arm joints only, fingers locked (example-robot-data)"
  source: urdf:panda_description/urdf/panda.urdf
  ee_frame: panda_hand_tcp
  home: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
  locked_joints: {panda_finger_joint1: 0.0, panda_finger_joint2: 0.0}
  armature: 0.0
  friction: 0.0
