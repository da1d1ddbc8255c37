name: paper-gap
scenario: sinusoid
grid:
  robot.payload:
  - 0.25
  - 1.25
  - 2.5
  robot.link_radius:
  - 0.01
  - 0.04
  robot.armature:
  - 0.0
  - 0.01
metrics:
- status
- max_rms_error
- critical_delay
critical_delay:
  horizon: 30
  resolution: 0.001
  max: 0.5
set: {}
