"""The status lines: time to the millisecond, target and measured real-time factor, mode, warnings."""

from __future__ import annotations

import re

from .allowed_values import SPEED_LABELS
from .rtf import RTF_WARN

MODE_TEXT = {"static": "static positioning", "follow": "command following",
             "init": "initialising (holding the start pose)"}


#: the engine's divergence reason, "|q − qd|∞ = 3 rad exceeds the bound 3 rad" (3.0004 shown as 3)
_BOUND = re.compile(r"\|q − qd\|∞ = \S+ rad exceeds the bound (\S+) rad")


def short_reason(reason: str) -> str:
    """A halt's reason in a status row: "|q − qd|∞ > 3 rad", not a rounded "3 rad exceeds the bound 3 rad"."""
    return _BOUND.sub(lambda m: f"|q − qd|∞ > {m.group(1)} rad", reason)


def status_lines(loop) -> list[str]:
    """Line 1: time and real time; line 2: mode and last switch; line 3: halted, paused, behind or the
    ghost frozen."""
    sim, s = loop.sim, loop.settings
    speed = SPEED_LABELS.get(s.speed, f"×{s.speed:g}")
    if loop.paused:
        rt = f"real time {speed} · paused"
    else:
        rt = f"real time {speed}, measured ×{loop.real_time_factor * s.speed:.2f}"
        if loop.real_time_factor > 2.0 - RTF_WARN:  # above the target: making up for a stall
            rt += " (catching up)"
    first = f"t = {sim.t:.3f} s · {rt}"
    mode = MODE_TEXT.get(sim.mode, "trajectory tracking")
    sup = sim.supervisor
    if sup is not None and sup.last_switch is not None:
        w = sup.last_switch
        mode += f" · switched {w.from_mode} → {w.to_mode} at {w.t:.2f} s"
        if w.to_mode == "follow":
            mode += f" (|F| > {sup.f_cr:.4g} N or |v_ee| > {sup.v_cr:.4g} m/s)"
        else:
            k = 1.0 - sup.hysteresis
            mode += f" (|F| < {k * sup.f_cr:.4g} N and |v_ee| < {k * sup.v_cr:.4g} m/s)"
    third = ""
    if loop.halted_reason:
        third = f"⚠ HALTED: {short_reason(loop.halted_reason)}"
    elif loop.behind and not loop.paused:
        third = f"⚠ cannot keep up: measured ×{loop.real_time_factor * s.speed:.2f} < target {speed}"
    elif loop.paused:
        third = "paused — ▶ Play (space) resumes, → steps one period"
    elif loop.ghost.frozen_reason:
        third = f"ghost frozen ({loop.ghost.settings.controller.controller_type}): {loop.ghost.frozen_reason}"
    return [first, mode, third]
