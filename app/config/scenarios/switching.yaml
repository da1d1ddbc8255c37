name: switching
description: "Section 5, Figs. 8–9: rest at (0.4, 2, 0.8); step to the wrist over 0–5 s; static positioning from 5 s (wrist attached); the wrist moves along eq. 37 over 6.5–22 s. The controller runs at 0.2 ms here: at 1 ms the end effector's lag behind the wrist and the peak force differ from a fine run by 1.5 % and 2.5 %"
robot: paper-arm
duration: 26.0
initial: {q: [0.4, 2.0, 0.8], v: zero}
reference: {type: switching-task}
interaction: {stiffness: 5.0, attach_at: 5.0}
command: {sensor_bandwidth: 100.0, psi: 5.0}
switching: {start: 5.0, f_cr: 0.05, v_cr: 0.05, hysteresis: 0.0, min_dwell: 0.0}
wrist: {path: eq37, move_from: 6.5, move_until: 22.0}
sim: {dt: 0.0002, substeps: 2}
