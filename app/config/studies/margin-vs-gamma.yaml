# The time-delay margin against the adaptation gain, L1 against MRAC (u = η̂, C(s) bypassed).
# Measured over 10 s (resolution 2 ms): both margins shrink as Γ grows; MRAC's is the larger one up to
# Γ = 1e4 (348 against 294 ms there) and none from Γ = 1e5 on, where at 1 ms it diverges undelayed
# while L1 keeps 224 ms (1e5) and 146 ms (1e6).
name: margin-vs-gamma
scenario: sinusoid
set: {duration: 30}
grid:
  controller.gamma: {logspace: [2, 7, 11]}
  controller.type: [l1, mrac]
metrics: [status, max_rms_error, max_abs_u, critical_delay, floquet_margin]
critical_delay: {horizon: 30, resolution: 0.001, max: 0.5}
