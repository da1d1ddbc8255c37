# The gap to the paper's Section 4.2 (unbounded at 233 ms with ωc = 12, 275 ms with ωc = 8): the
# critical delay by horizon, as reproduce/report.md tabulates it (203 / 233 ms over 60 s).
name: paper-gap
scenario: sinusoid
grid:
  controller.omega_c: [8, 12]
metrics: [status, max_rms_error, critical_delay]
critical_delay: {horizons: [20, 30, 45, 60], resolution: 0.001, max: 0.5}
