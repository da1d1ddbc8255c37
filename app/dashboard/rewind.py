"""Rewinding the live run: the instant shown while paused in its history, stepping through it, and
branching from it (the run resumes from that exact period; the original goes on as the ghost).

Owned by the simulation thread (``SimulationLoop.rewind``); the history itself is ``history.py``.
"""

from __future__ import annotations

from dataclasses import fields

from .ghost import GhostSettings
from .history import Frame, History
from .running_rms import RunningRms
from .settings import REBUILD


class Rewind:
    """Explicit state: the history and the frame shown (None: the present)."""

    def __init__(self, history: History | None = None):
        self.history = history if history is not None else History()
        self.frame: Frame | None = None

    @property
    def rewound(self) -> bool:
        return self.frame is not None

    def restart(self, sim, settings) -> None:
        self.history.restart(sim, settings)
        self.frame = None

    def scrub(self, offset_s: float) -> None:
        """Show the instant ``offset_s`` [s] before the newest frame (≥ 0: the present)."""
        frames = self.history.frames
        if offset_s >= 0.0 or not frames:
            self.frame = None
            return
        self.frame = self.history.frame_at(frames[-1].snap.t + offset_s)

    def step(self, frames: int) -> bool:
        """Move the shown instant by ``frames`` frames (−1: back one); stepping past the newest frame
        returns to the present. Whether the history moved (False: at the present and stepping on)."""
        history = self.history.frames
        if not history or (self.frame is None and frames > 0):
            return False
        index = len(history) - 1 if self.frame is None else history.index(self.frame)
        index = max(0, index + frames)
        self.frame = None if index >= len(history) - 1 and frames > 0 else history[index]
        return True

    @property
    def offset_s(self) -> float:
        """[s] the shown instant relative to the newest frame (0 at the present)."""
        if self.frame is None or not self.history.frames:
            return 0.0
        return self.frame.snap.t - self.history.frames[-1].snap.t

    def trail(self, seconds: float) -> list:
        """The snapshots of the last ``seconds`` [s] up to the shown frame (the scene's trails)."""
        if self.frame is None:
            return []
        t = self.frame.snap.t
        return [f.snap for f in self.history.frames if t - seconds <= f.snap.t <= t]


def rewind_command(loop, cmd: str) -> None:
    """Pause and step through the history ("back", "forward", "scrub:<s before now>"), or "branch"."""
    if cmd == "branch":
        branch(loop)
        return
    loop.paused = True
    if cmd.startswith("scrub:"):
        loop.rewind.scrub(float(cmd.split(":", 1)[1]))
    else:
        loop.rewind.step(-1 if cmd == "back" else 1)


def branch(loop) -> None:
    """Resume from the instant shown: the exact state of that period (re-simulated from the last
    snapshot) with the settings on the panel (those of that period, and any changed while rewound,
    applied there as a live change); the original goes on as the ghost, replaying its own inputs."""
    frame, history = loop.rewind.frame, loop.rewind.history
    if frame is None:
        loop.view.notify("Branch from here", "Rewind first: pause, then ← or the History slider.")
        return
    wanted = loop.settings  # the panel's settings now: a change made while rewound carries into the branch
    sim, settings = history.state_at(frame.k)
    original = GhostSettings(on=True, controller=loop.settings.controller)
    loop.ghost.start_original(sim.fork(), history.inputs_after(frame.k), original, sim.t)
    loop.sim, loop.settings, loop.halted_reason, loop.paused = sim, settings, "", True
    loop.delay_goal = settings.delay_ms / 1000.0
    loop.plots.truncate(sim.t)
    loop.rms = RunningRms(sim.robot.nv)  # since the branch
    history.truncate(frame.k)
    loop.rewind.frame = None
    changed = {f.name for f in fields(settings) if getattr(settings, f.name) != getattr(wanted, f.name)} - REBUILD
    if changed:  # applied at the branch point as a live change (logged: the branch's first input)
        loop.settings = wanted
        loop._apply_live(changed, settings)
    loop.good = loop.snapshot()
    loop.view.clear_halt_notices()
    loop.view.settings_applied(loop.settings)
    loop.view.ghost_applied(loop.ghost)
    loop.view.notify("Branched", f"The run goes on from t = {sim.t:.3f} s with the panel's settings (change one now or "
                                 "before, then ▶ Play); "
                                 "the original run is the ghost.")
