# The sampling's share of the delay margin: the linear margin of the sampled loop at a static hold (the
# step's target, α = 1) at dt = 1, 0.5, 0.25 and 0.1 ms beside its continuous limit (dt → 0), over Γ,
# for L1 and MRAC. A margin that changes with dt is a property of the sampling, not of the law
# (issue 19; README "Margins"). Each cell: one settling run and a linearization (seconds).
name: margin-vs-dt
scenario: step
set: {duration: 4}
grid:
  controller.gamma: {logspace: [3, 7, 5]}
  sim.dt: [0.001, 0.0005, 0.00025, 0.0001]
  controller.type: [l1, mrac]
metrics: [status, linear_margin, continuous_margin]
