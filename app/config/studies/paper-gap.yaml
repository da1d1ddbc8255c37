# Which of the model choices the paper left unstated moves its Section 4 numbers toward the
# paper's (max RMS error 0.0589 rad on the sinusoid, unbounded at 233 ms with ωc = 12): the tip
# payload [kg], the links' radius [m] (their inertia) and a rotor armature [kg m²] on every joint.
# The critical delay over 30 s (over 60 s it is ~2 ms lower: reproduce/report.md).
name: paper-gap
scenario: sinusoid
grid:
  robot.payload: [0.25, 1.25, 2.5]
  robot.link_radius: [0.01, 0.04]
  robot.armature: [0.0, 0.01]
metrics: [status, max_rms_error, critical_delay]
critical_delay: {horizon: 30, resolution: 0.001, max: 0.5}
