name: margin-vs-gamma
scenario: sinusoid
set:
  duration: 30
grid:
  controller.gamma:
    logspace:
    - 2
    - 7
    - 11
  controller.type:
  - l1
  - mrac
metrics:
- status
- max_rms_error
- max_abs_u
- critical_delay
critical_delay:
  horizon: 30
  resolution: 0.001
  max: 0.5
