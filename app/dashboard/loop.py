"""The simulation thread: it alone owns the Simulation and time.

Each tick it applies the values the callbacks handed over (only the latest of each control), steps
the simulation so that simulated time follows wall time × speed, and publishes: the scene at
~30 Hz, the plots at ~5 Hz, the status at ~4 Hz. The real-time factor shown is the one measured
over the last second. A divergence or an exception halts the run, keeps the last good state on
screen and says why until Reset or a new task; the server keeps serving.

Every input the loop applies to the main run goes through ``_act``, which logs it in the history
(``rewind.py``, ``history.py``): paused, one can step back through the last 30 s and branch from
any instant shown, bit for bit the state the run had there.
"""

from __future__ import annotations

import logging
import threading
import time
import traceback
from dataclasses import fields

import numpy as np

from robots import load_robot

from .ghost import Ghost
from .inbox import Inbox
from .live_changes import apply_controller, apply_disturbances
from .live_scenario import build_simulation
from .settings import REBUILD, Settings
from .plot_buffer import PlotBuffer, Snapshot
from .push import PushSource, push
from .running_rms import RunningRms
from .rewind import Rewind
from .run_commands import pull_input, run_command
from .views import NullView
from .rtf import Pace
from .status import short_reason, status_lines

log = logging.getLogger("l1arm.dashboard")

SCENE_HZ = 30.0
PLOT_HZ = 5.0
STATUS_HZ = 4.0
TICK_S = 1.0 / 120.0  # [s] the loop's period
DELAY_RATE = 0.5  # [s of delay per simulated s] a delay slider's change is ramped in at this rate


class SimulationLoop:
    """Owns the Simulation; run() in its own thread."""

    def __init__(self, settings: Settings, inbox: Inbox, view=None, clock=time.perf_counter):
        self._clock = clock  # [s] the wall clock the run follows (a test may pass a controllable one)
        self.settings = settings
        self.inbox = inbox
        self.view = view or NullView()
        self.paused = False
        self.halted_reason = ""  # non-empty: diverged or raised; waits for Reset or a new task
        self.pace = Pace(clock)  # simulated time against the wall clock, and the real-time factor
        self.window_s = 10.0  # [s] the plot window
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.ticks = 0
        self.errors = 0
        self._robots: dict[str, object] = {}  # loaded once per catalog name
        self.ghost = Ghost()  # the optional second controller, stepped in lockstep (ghost.py)
        self.rewind = Rewind()  # the last 30 s, to step back through and branch from (rewind.py)
        self.rebuild()

    # -- life cycle -------------------------------------------------------------------------
    def start(self) -> None:
        self._thread = threading.Thread(target=self.run, name="l1arm-sim", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self.inbox.wake.set()
        if self._thread is not None:
            self._thread.join(timeout=5)

    def rebuild(self) -> None:
        """A fresh run of the current settings (Reset, a new task or robot): it runs, unpaused."""
        robot = self._robots.get(self.settings.robot)
        if robot is None:
            robot = self._robots[self.settings.robot] = load_robot(self.settings.robot)
        self.sim = build_simulation(self.settings, robot)
        self.ghost.rebuild(self.settings, robot)
        self.rewind.restart(self.sim, self.settings)
        self.delay_goal = self.sim.delay_seconds  # [s] where the delay ramps to
        self.plots = PlotBuffer(self.sim.robot.nv)
        self.rms = RunningRms(self.sim.robot.nv)  # since this Reset (or branch)
        self.good = self.snapshot()
        self._drawn_k = self.sim.k
        self.halted_reason = ""
        self.paused = False
        self.pace.behind = False
        self.view.clear_halt_notices()
        self.view.robot_changed(self.sim, self.settings)  # may load meshes for seconds: anchor after it
        self.view.attached_applied(True)
        self.anchor()

    def anchor(self, sim_t: float | None = None) -> None:
        self.pace.anchor(self.sim.t if sim_t is None else sim_t)

    def target_time(self, now: float) -> float:
        """[s] the simulated time the wall clock asks for now."""
        return self.pace.target(now, self.settings.speed)

    @property
    def real_time_factor(self) -> float:
        return self.pace.real_time_factor

    @real_time_factor.setter
    def real_time_factor(self, factor: float) -> None:
        self.pace.real_time_factor = factor

    @property
    def behind(self) -> bool:
        return self.pace.behind

    # -- the hand-over ----------------------------------------------------------------------
    def apply_pending(self) -> None:
        values, commands = self.inbox.take()
        wrist = values.pop("wrist", None)
        attached = values.pop("attached", None)
        pulled = values.pop("pull", None)
        self.window_s = float(values.pop("window_s", self.window_s))
        if self.ghost.take(values, self.sim, self.settings):  # never touches the main run
            self.view.ghost_applied(self.ghost)  # may load the ghost's meshes for a second: anchor after it
            self.anchor()
        if values:
            old = self.settings
            if "speed" in values:  # keep the present lag: a new speed counts from the time wanted now
                self.anchor(self.target_time(self._clock()) if not self.paused else None)
            self.settings = old.with_(**values)  # a controller field alone ("k_d") changes the controller
            changed = {f.name for f in fields(Settings) if getattr(old, f.name) != getattr(self.settings, f.name)}
            if changed & REBUILD:
                self.view.loading(self.settings, changed)
                self.rebuild()
            else:
                self._apply_live(changed, old)
            self.view.settings_applied(self.settings)
        ghost_tasks = self.ghost.tasks(self.sim)[1:]  # the same wrist, the same attachment as the main run's
        if wrist is not None and self.settings.mode == "drag":
            p = np.asarray(wrist, dtype=float)
            self._act(lambda sim, p=p: sim.task.set_wrist(p))
            for task in ghost_tasks:
                task.set_wrist(p)
        if attached is not None:
            a = bool(attached)
            for task in ghost_tasks:
                task.set_attached(a)
            if self._act(lambda sim, a=a: sim.task.set_attached(a)):
                self.view.attached_applied(a)
        if pulled is not None:
            pull_input(self, *pulled)
        for cmd in commands:
            self._command(cmd)

    def _act(self, apply):
        """Apply an input to the main run now, and log it in the history (replayed when rewinding)."""
        result = apply(self.sim)
        self.rewind.history.applied(self.sim, apply, self.settings)
        return result

    def _command(self, cmd: str) -> None:
        run_command(self, cmd)

    def _apply_live(self, changed: set[str], old: Settings) -> None:
        s = self.settings
        # the main run's controller only (the ghost has its own); the delay is ramped, not jumped: a jump
        # of 200 ms replays the last 200 ms of commands at once, a kick that near the critical delay can
        # start a divergence the same delay from Reset never has
        self._act(lambda sim, s=s, old=old, changed=frozenset(changed): (
            apply_controller(sim, s.controller, old.controller, s.robot), apply_disturbances(sim, s, changed, old)))
        if "delay_ms" in changed:
            self.delay_goal = s.delay_ms / 1000.0
        self.ghost.follow(s, changed, old)

    # -- stepping ---------------------------------------------------------------------------
    def _ramp_delay(self, seconds: float) -> None:
        """Move the delay toward the slider's value by at most DELAY_RATE × ``seconds`` [s]."""
        now, goal = self.sim.delay_seconds, self.delay_goal
        if now != goal:
            change = max(-DELAY_RATE * seconds, min(DELAY_RATE * seconds, goal - now))
            delay = goal if abs(goal - now) <= abs(change) else now + change
            self._act(lambda sim, d=delay: sim.set_delay(d))

    def guarded_steps(self, count: int) -> int:
        self._ramp_delay(count * self.sim.dt)
        self.rewind.history.before_step(self.sim, self.settings)
        done = 0
        try:
            for _ in range(count):
                self.sim.step()
                self.rms.add(self.sim.last)
                done += 1
                if self.sim.status == "diverged":
                    self.halt(f"diverged at t = {self.sim.diverged_at:.3f} s: {short_reason(self.sim.reason)}")
                    break
        except Exception as exc:  # noqa: BLE001 - shown to the user, the server keeps serving
            self.errors += 1
            log.error("simulation raised:\n%s", traceback.format_exc())
            self.halt(f"the simulation raised {type(exc).__name__}: {exc}")
        frozen = self.ghost.catch_up(self.sim)  # to the same control period, right after the main run
        if frozen:
            self.view.notify("Ghost frozen", f"The ghost {frozen}; the main run goes on.")
        return done

    def sample_plots(self) -> None:
        """The plot ring's sample of this period: the main run's and the ghost's (in lockstep); with it the
        history's frame (its snapshot one period after the sample's record: history.Frame)."""
        if self.plots.maybe_add(self.sim, self.ghost.sim):
            self.rewind.history.add_frame(self.sim.k, self.snapshot(), self.settings)

    def halt(self, reason: str) -> None:
        self.paused = True
        self.halted_reason = reason
        self.view.notify("Simulation halted", reason + " — the last good state is shown; press Reset.", error=True)

    def snapshot(self, since_k: int | None = None) -> Snapshot:
        """The state to draw; ``since_k``: the period of the last frame drawn, so that a push that acted
        since then is shown even if it has ended (the view's frame; history frames show what is now)."""
        sim = self.sim
        source = sim.engine.source
        pushing = isinstance(source, PushSource) and (source.active if since_k is None else source.acted_since(since_k))
        pushed = source.force.copy() if pushing else None
        pulled = source.pulled() if isinstance(source, PushSource) else None
        return Snapshot(sim.t, sim.plant.q_pin, sim.ee_position, sim.wrist_position(), sim.force,
                        bool(sim.attached), sim.mode, self.ghost.q_pin, pushed, pulled)

    def push(self) -> None:
        """A force pulse at the end effector now (push.py), on the main run and alike on the ghost."""
        robot = self.settings.robot
        self._act(lambda sim, r=robot: push(sim, r))
        if self.ghost.running and self.ghost.original_from is None:
            push(self.ghost.sim, robot)

    _grab = None  # the Ctrl-drag under way (its id from the scene; run_commands.pull_input), None: none

    def tick(self) -> None:
        """One pass: apply hand-overs, step to the wall clock, publish what is due."""
        self.apply_pending()
        if not self.paused:
            steps = self.pace.due_steps(self.sim.t, self.sim.dt, self.settings.speed)
            budget = self._clock() + 0.5 / SCENE_HZ
            while steps > 0 and not self.paused:
                chunk = min(steps, 10)
                done = self.guarded_steps(chunk)
                steps -= done
                self.sample_plots()
                if done < chunk or self._clock() > budget:
                    break
            self.pace.measure(self.sim.t, self.settings.speed)
        self.ticks += 1
        self.publish()

    _next_scene = _next_plot = _next_status = 0.0
    _drawn_k = 0  # the main run's period at the last frame drawn

    def publish(self, force: bool = False) -> None:
        now = self._clock()
        if force or now >= self._next_scene:
            self._next_scene = now + 1.0 / SCENE_HZ
            if not self.halted_reason:  # once halted, the last good state stays on screen
                self.good = self.snapshot(self._drawn_k)
                self._drawn_k = self.sim.k
            frame = self.rewind.frame
            self.view.draw(self.good) if frame is None else self.view.draw(frame.snap, self.rewind.trail(8.0))
        if force or now >= self._next_plot:
            self._next_plot = now + 1.0 / PLOT_HZ
            end = None if self.rewind.frame is None else self.rewind.frame.snap.t
            self.view.plot(self.plots, self.settings, self.window_s, end)
        if force or now >= self._next_status:
            self._next_status = now + 1.0 / STATUS_HZ
            self.view.status(self.status_lines(), self.paused)
            self.view.ghost_status(self.ghost.note(self.sim))
            self.view.history(self.rewind, self.paused)
            self.view.running(self.rms, self.ghost.rms if self.ghost.running else None, self.pace)

    def status_lines(self) -> list[str]:
        return status_lines(self)

    def status_text(self) -> str:
        return "  \n".join(self.status_lines())

    def run(self) -> None:
        while not self._stop.is_set():
            t0 = self._clock()
            try:
                self.tick()
            except Exception as exc:  # noqa: BLE001 - never let the thread die
                self.errors += 1
                log.error("dashboard loop raised:\n%s", traceback.format_exc())
                self.halt(f"the dashboard loop raised {type(exc).__name__}: {exc}")
            wait = TICK_S - (self._clock() - t0)
            if wait > 0:
                self.inbox.wake.wait(wait)
                self.inbox.wake.clear()
