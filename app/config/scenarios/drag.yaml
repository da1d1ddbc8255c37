name: drag
description: "The dashboard demo: the arm holds its home pose for 4 s (the adaptation learns gravity), then the wrist attaches at the end effector; drag it and the arm follows (Section 5 switching)"
robot: paper-arm
duration: 3600.0
initial: {q: home, v: zero}
reference: {type: switching-task}
interaction: {stiffness: 5.0, attach_at: 4.0}
switching: {start: 4.0, f_cr: 0.05, v_cr: 0.05}
wrist: {path: fixed, position: ee}
