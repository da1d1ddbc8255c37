name: noise-monte-carlo
scenario: velocity-noise
grid:
  noise.velocity:
  - 0.05
  - 0.1
  - 0.2
  seed:
  - 0
  - 1
  - 2
  - 3
  - 4
  - 5
  - 6
  - 7
  - 8
  - 9
  - 10
  - 11
  - 12
  - 13
  - 14
  - 15
metrics:
- status
- rms_error
- max_rms_error
- max_abs_u
- max_abs_prediction_error
set: {}
