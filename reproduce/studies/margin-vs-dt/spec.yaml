name: margin-vs-dt
scenario: step
set:
  duration: 4
grid:
  controller.gamma:
    logspace:
    - 3
    - 7
    - 5
  sim.dt:
  - 0.001
  - 0.0005
  - 0.00025
  - 0.0001
  controller.type:
  - l1
  - mrac
metrics:
- status
- linear_margin
- continuous_margin
