# The critical delay over Γ × ωc (6 × 6) on the paper's sinusoid: C(s)'s bandwidth sets the margin.
name: margin-map
scenario: sinusoid
set: {duration: 20}
grid:
  controller.gamma: {logspace: [3, 6, 6]}
  controller.omega_c: [6, 8, 10, 12, 16, 20]
metrics: [status, max_rms_error, max_abs_u, critical_delay, floquet_margin]
critical_delay: {horizon: 20, resolution: 0.002, max: 0.5}
