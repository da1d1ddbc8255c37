name: delay
description: "Section 4.2, Fig. 5: the sinusoid with a 0.18 s actuator delay on the adaptive part u"
robot: paper-arm
duration: 20.0
initial: {q: reference, v: zero}
reference: {type: sinusoid, offset: zero, amplitude: 1.0, omega: 0.6666666666666666, phase: paper}
delay: {seconds: 0.18, applies_to: adaptive, in_predictor: false}
