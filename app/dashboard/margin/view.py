"""The delay margin under the delay slider: its text and the slider's marks (pure), and the view
that writes them to the widgets.

The text always names the settings its number was computed for, and the horizon and task of
the search, so a number is never read as another setting's.
"""

from __future__ import annotations

import math
import threading
import time

from .service import MarginState
from .job import MarginJob
from ..allowed_values import RANGES
from ..controller_settings import ControllerSettings, gamma_text, has_payload
from ..settings import Settings
from ..viser_internals import set_slider_marks

MODE_PHRASES = {"sinusoid": "sinusoid", "drag": "drag task (wrist held)",
                "switching": "the scripted switching run"}


def settings_text(job: MarginJob) -> str:
    """The settings and search a margin is for: "Γ = 1e5, ωc = 12, l1, sinusoid, 30 s horizon"."""
    s: Settings = job.settings
    c = s.controller
    gains = {"log10_gamma": f"Γ = {gamma_text(c.gamma)}", "omega_c": f"ωc = {c.omega_c:g}",
             "gamma_a": f"Γ_a = {c.gamma_a:g}", "k_d": f"K_D = {c.k_d:g}",
             "payload_scale": f"model payload ×{c.payload_scale:g}" if has_payload(s.robot) else "",
             "regressor": f"regressor {c.regressor}" if c.regressor != ControllerSettings.regressor else ""}
    parts = [gains[g] for g in c.gains if g != "regressor"]
    parts += [c.controller_type, f"step α = {s.alpha:g} rad" if s.mode == "step" else MODE_PHRASES[s.mode]]
    if s.robot != "paper-arm":
        parts.append(s.robot)
    if "regressor" in c.gains:
        parts.append(gains["regressor"])
    if s.noise:
        parts.append(f"noise {s.noise:g} rad/s")
    if s.base_motion:
        parts.append("base motion")
    parts.append(f"delay on the {s.applies_to} part" if s.applies_to != "adaptive" else "")
    if s.mode in ("drag", "switching"):  # the switching rule is part of these tasks' scenarios
        if (s.f_cr, s.v_cr) != (Settings.f_cr, Settings.v_cr):
            parts.append(f"F_cr = {s.f_cr:g} N, V_cr = {s.v_cr:g} m/s")
        parts.append("the paper's switching rule" if s.paper_rule else "")
    parts.append(f"{job.horizon_s:g} s horizon")
    return ", ".join(p for p in parts if p)


def age_text(seconds: float) -> str:
    if seconds < 1.0:
        return "just now"
    if seconds < 120.0:
        return f"{int(seconds)} s ago"
    return f"{int(seconds // 60)} min ago"


def linear_text(state: MarginState) -> str:
    """The horizon-free margin, number first, with its method: "" until it arrives."""
    if not state.linear_method:
        return ""
    ms = "none (unstable without delay)" if state.linear_s == 0 else (
        "> 5 s" if math.isinf(state.linear_s) else f"{state.linear_s * 1e3:.0f} ms")
    if state.linear_method == "floquet":
        return f"delay margin {ms} (Floquet at ρ = {state.linear_rho:.3g}; valid while ρ does not grow)"
    rho = f"ρ = {state.linear_rho:.3g}" if math.isfinite(state.linear_rho) else "no ρ"  # (the reference system)
    return f"delay margin {ms} (linearized at the hold, {rho})"


def margin_text(state: MarginState, now: float) -> str:
    """The label (markdown) for ``state`` at ``now`` (time.monotonic()): the horizon-free margin first
    (linearized or Floquet), then the simulated search over its horizon, which runs from rest with the
    delay on (its transient can raise ρ, so it may land below), then the settings it is for."""
    if state.status == "idle":
        return "delay margin: not computed yet"
    about = settings_text(state.job)
    head = linear_text(state)
    if state.status == "computing":
        elapsed = f"{max(0.0, now - state.started_at):.0f} s" if state.started_at else "starting"
        if head:
            return f"{head} · simulated search computing… {elapsed} ({about})"
        stage = ("simulated search" if not state.job.linear or state.linear_reason else
                 "Floquet multipliers" if state.job.settings.mode == "sinusoid" else "linearizing")
        return f"delay margin: computing… ({about}; {stage}, {elapsed})"
    if state.status == "failed":
        return (f"{head} · " if head else "") + f"margin: failed ({state.reason}) — for {about}"
    age = age_text(now - state.finished_at)
    top_ms = state.job.high_s * 1e3
    if math.isnan(state.bounded_max_s):
        search = "simulated: unbounded even without delay"
    elif math.isinf(state.unbounded_min_s):
        search = f"simulated > {top_ms:.0f} ms (bounded at every delay tried)"
    else:
        search = ("simulated < 1 ms" if state.bounded_max_s < 0.5e-3  # not "≈ 0 ms"
                  else f"simulated ≈ {state.bounded_max_s * 1e3:.0f} ms")
    if head:
        return f"{head} · {search} over {state.job.horizon_s:g} s from rest ({about}; computed {age})"
    why = f"; no horizon-free margin: {state.linear_reason[:90]}" if state.linear_reason else ""
    return f"delay margin {search.removeprefix('simulated ')} ({about}; computed {age}{why})"


def margin_marks(state: MarginState) -> tuple[tuple[float, str], ...]:
    """The delay slider's marks [ms]: its ends, and the margin labelled "margin" once known."""
    r = RANGES["delay_ms"]
    marks = [(r.low, f"{r.low:g}"), (r.high, f"{r.high:g}")]
    if state.linear_method and 0.0 < state.linear_s * 1e3 < r.high:  # the horizon-free margin, once known
        marks.insert(1, (round(state.linear_s * 1e3), "margin"))
    elif state.status == "done" and math.isfinite(state.bounded_max_s) and math.isfinite(state.unbounded_min_s):
        marks.insert(1, (round(state.bounded_max_s * 1e3), "margin"))
    return tuple(marks)


class MarginView:
    """Writes a state to the margin label and the delay slider's marks (only what changed)."""

    def __init__(self, label_handle, slider_handle, clock=time.monotonic):
        self.label = label_handle
        self.slider = slider_handle
        self._clock = clock
        self.shown: MarginState = MarginState()
        self._lock = threading.Lock()  # the margin service's thread shows, the simulation thread holds
        self._held = ""  # while non-empty, the label says this (a task or robot loading) instead

    def show(self, state: MarginState) -> None:
        with self._lock:
            self.shown = state
            text = self._held or margin_text(state, self._clock())
            if self.label.content != text:
                self.label.content = text
            if not self._held:
                set_slider_marks(self.slider, margin_marks(state))  # viser 1.1.1 has no public setter

    def hold(self, text: str) -> None:
        """Say ``text`` until ``release``: the margin shown is for settings on their way out."""
        with self._lock:
            self._held = text
            if self.label.content != text:
                self.label.content = text

    def release(self) -> None:
        with self._lock:
            self._held = ""
        self.show(self.shown)

