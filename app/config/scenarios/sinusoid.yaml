name: sinusoid
description: "Section 4, Fig. 4: q1d = q2d = sin(2t/3), q3d = cos(2t/3), q(0) = (0, 0, 1), at rest"
robot: paper-arm
duration: 20.0
initial: {q: reference, v: zero}
reference: {type: sinusoid, offset: zero, amplitude: 1.0, omega: 0.6666666666666666, phase: paper}
