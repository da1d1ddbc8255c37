name: velocity-noise
description: "Section 4.4, Fig. 7: the sinusoid with uniform noise in ±0.1 rad/s on measured q̇, held 0.01 s"
robot: paper-arm
duration: 20.0
seed: 0
initial: {q: reference, v: zero}
reference: {type: sinusoid, offset: zero, amplitude: 1.0, omega: 0.6666666666666666, phase: paper}
noise: {velocity: 0.1, hold: 0.01}
