name: step
description: "Section 4, Fig. 3: qd ≡ alpha on all joints from q(0) = 0 at rest. The controller runs at 0.25 ms here: the jump of the reference at the upright pose excites the yaw joint's A_m r loop (pole near −1e4 rad/s), which 1 ms sampling resolves only to ~1.2 % in max |u|"
robot: paper-arm
duration: 10.0
initial: {q: zero, v: zero}
reference: {type: step, alpha: 1.0}
sim: {dt: 0.00025, substeps: 2}
