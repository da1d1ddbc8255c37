name: step
description: "Section 4, Fig. 3: qd ≡ alpha on all joints from q(0) = 0 at rest"
robot: paper-arm
duration: 10.0
initial: {q: zero, v: zero}
reference: {type: step, alpha: 1.0}
