"""The numbers the paper publishes (Nguyen & Dankowicz 2014, Sections 4–5), stated once.

The report prints them beside ours; the bench and the tests read them from here.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PaperNumbers:
    step_settling_time_s: float = 4.45  # Section 4.1: the longest 2 % settling time of the steps
    step_settling_objective_s: float = 5.0  # the design objective the paper states
    sinusoid_rms_rad: float = 0.0589  # Section 4.1, Fig. 4
    delay_180ms_rms_rad: float = 0.0675  # Section 4.2, Fig. 5
    critical_delay_omega12_ms: float = 233.0  # Section 4.2: unbounded at this delay with ωc = 12
    critical_delay_omega8_ms: float = 275.0  # Section 4.2: with ωc = 8
    base_motion_rms_rad: float = 0.0605  # Section 4.3, Fig. 6
    velocity_noise_rms_rad: float = 0.0599  # Section 4.4, Fig. 7
    wrist_starts_s: float = 6.5  # Section 5: the wrist starts moving (eq. 37)
    wrist_stops_s: float = 22.0  # Section 5: the wrist stops
    f_cr_n: float = 0.05  # Section 5: the force threshold F_cr


PAPER = PaperNumbers()
