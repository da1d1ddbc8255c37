name: base-motion
description: "Section 4.3, Fig. 6: the sinusoid on a base accelerating as eq. 30 (0.8 sin 20t, 0.8 cos 20t, 0.8 cos 20t)"
robot: paper-arm
duration: 20.0
initial: {q: reference, v: zero}
reference: {type: sinusoid, offset: zero, amplitude: 1.0, omega: 0.6666666666666666, phase: paper}
base_motion: {enabled: true, amplitude: 0.8, omega: 20.0}
