"""The simulation thread: it alone owns the Simulation and time.

Each tick it applies the values the callbacks handed over (only the latest of each control), steps
the simulation so that simulated time follows wall time × speed, and publishes: the scene at
~30 Hz, the plots at ~5 Hz, the status at ~4 Hz. The real-time factor shown is the one measured
over the last second. A divergence or an exception halts the run, keeps the last good state on
screen and says why until Reset or a new task; the server keeps serving.
"""

from __future__ import annotations

import logging
import threading
import time
import traceback

import numpy as np

from robots import load_robot

from .ghost import Ghost
from .inbox import Inbox
from .live_changes import apply_controller, apply_disturbances
from .live_scenario import build_simulation
from .settings import REBUILD, Settings
from .plot_buffer import PlotBuffer, Snapshot
from .rtf import RTF_WARN, RealTimeMeter
from .status import status_lines

log = logging.getLogger("l1arm.dashboard")

SCENE_HZ = 30.0
PLOT_HZ = 5.0
STATUS_HZ = 4.0
TICK_S = 1.0 / 120.0  # [s] the loop's period
MAX_LAG_S = 2.0  # behind the wall clock by more than this (× speed): drop the lost time and say so
DELAY_RATE = 0.5  # [s of delay per simulated s] a delay slider's change is ramped in at this rate


class NullView:
    """The views the loop publishes to (the dashboard's scene and panel implement these)."""

    def robot_changed(self, sim, settings) -> None: ...
    def draw(self, snap: Snapshot) -> None: ...
    def plot(self, buf: PlotBuffer, settings: Settings, window_s: float) -> None: ...
    def status(self, lines: list[str], paused: bool) -> None: ...
    def notify(self, title: str, body: str, error: bool = False, client_id=None) -> None: ...
    def clear_halt_notices(self) -> None: ...
    def settings_applied(self, settings: Settings) -> None: ...
    def attached_applied(self, attached: bool) -> None: ...
    def send_csv(self, client_id, text: str) -> None: ...
    def ghost_applied(self, ghost: Ghost) -> None: ...
    def ghost_status(self, note: str) -> None: ...


class SimulationLoop:
    """Owns the Simulation; run() in its own thread."""

    def __init__(self, settings: Settings, inbox: Inbox, view=None, clock=time.perf_counter):
        self._clock = clock  # [s] the wall clock the run follows (a test may pass a controllable one)
        self.settings = settings
        self.inbox = inbox
        self.view = view or NullView()
        self.paused = False
        self.halted_reason = ""  # non-empty: diverged or raised; waits for Reset or a new task
        self.real_time_factor = 1.0  # measured over the last second, relative to the speed
        self._meter = RealTimeMeter()
        self.behind = False
        self.window_s = 10.0  # [s] the plot window
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.ticks = 0
        self.errors = 0
        self._robots: dict[str, object] = {}  # loaded once per catalog name
        self.ghost = Ghost()  # the optional second controller, stepped in lockstep (ghost.py)
        self._rebuild()

    # -- life cycle -------------------------------------------------------------------------
    def start(self) -> None:
        self._thread = threading.Thread(target=self.run, name="l1arm-sim", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        self.inbox.wake.set()
        if self._thread is not None:
            self._thread.join(timeout=5)

    def _rebuild(self) -> None:
        """A fresh run of the current settings (Reset, a new task or robot): it runs, unpaused."""
        robot = self._robots.get(self.settings.robot)
        if robot is None:
            robot = self._robots[self.settings.robot] = load_robot(self.settings.robot)
        self.sim = build_simulation(self.settings, robot)
        self.ghost.rebuild(self.settings, robot)
        self._delay_goal = self.sim.delay_seconds  # [s] where the delay ramps to
        self.plots = PlotBuffer(self.sim.robot.nv)
        self.good = self._snapshot()
        self.halted_reason = ""
        self.paused = False
        self.behind = False
        self.view.clear_halt_notices()
        self.view.robot_changed(self.sim, self.settings)  # may load meshes for seconds: anchor after it
        self.view.attached_applied(True)
        self._anchor()

    def _anchor(self, sim_t: float | None = None) -> None:
        """Simulated time follows the wall clock from now on, starting at ``sim_t`` (default: now)."""
        self._wall0 = self._clock()
        self._sim0 = self.sim.t if sim_t is None else sim_t
        self._meter.restart()
        self.real_time_factor = 1.0

    def target_time(self, now: float) -> float:
        """[s] the simulated time the wall clock asks for now."""
        return self._sim0 + (now - self._wall0) * self.settings.speed

    # -- the hand-over ----------------------------------------------------------------------
    def apply_pending(self) -> None:
        values, commands = self.inbox.take()
        wrist = values.pop("wrist", None)
        attached = values.pop("attached", None)
        self.window_s = float(values.pop("window_s", self.window_s))
        if self.ghost.take(values, self.sim, self.settings):  # never touches the main run
            self.view.ghost_applied(self.ghost)  # may load the ghost's meshes for a second: anchor after it
            self._anchor()
        if values:
            old = self.settings
            if "speed" in values:  # keep the present lag: a new speed counts from the time wanted now
                self._anchor(self.target_time(self._clock()) if not self.paused else None)
            self.settings = old.with_(**values)
            changed = {k for k in values if getattr(old, k) != values[k]}
            if changed & REBUILD:
                self._rebuild()
            else:
                self._apply_live(changed, old)
            self.view.settings_applied(self.settings)
        tasks = self.ghost.tasks(self.sim)  # the main run's and the ghost's: the same wrist, the same attachment
        if wrist is not None and self.settings.mode == "drag":
            for task in tasks:
                task.set_wrist(np.asarray(wrist, dtype=float))
        if attached is not None and [task.set_attached(bool(attached)) for task in tasks][0]:
            self.view.attached_applied(bool(attached))
        for cmd in commands:
            self._command(cmd)

    def _command(self, cmd: str) -> None:
        if cmd == "reset":
            keep_paused = self.paused and not self.halted_reason  # paused by the user: stays paused
            self._rebuild()
            if keep_paused:
                self._pause()
            self.view.notify("Reset", "The simulation restarted from its initial state"
                             + (" (paused: ▶ Play or space runs it)." if keep_paused else "."))
        elif cmd == "toggle":
            self._resume() if self.paused else self._pause()
        elif cmd == "pause":
            self._pause()
        elif cmd == "resume":
            self._resume()
        elif cmd == "step":
            if self.halted_reason:
                self._cannot_resume()
            else:
                self.paused = True
                self._guarded_steps(1)
                self.sample_plots()
                self._publish(force=True)
        elif cmd.startswith("download:"):
            self.view.send_csv(cmd.split(":", 1)[1], self.plots.csv_text(self.window_s))

    def _pause(self) -> None:
        self.paused = True
        self._publish(force=True)

    def _resume(self) -> None:
        if self.halted_reason:
            self._cannot_resume()
            return
        self.paused = False
        self._anchor()
        self._publish(force=True)

    def _cannot_resume(self) -> None:
        self.view.notify("Cannot resume", f"The run halted ({self.halted_reason}). Press Reset or choose a task "
                                          "to start a new run.")

    def _apply_live(self, changed: set[str], old: Settings) -> None:
        s = self.settings
        apply_controller(self.sim, s.controller, old.controller, s.robot)  # the main run's only: the ghost has its own
        if "delay_ms" in changed:
            # ramped, not jumped: a jump of 200 ms replays the last 200 ms of commands at once, a kick
            # that near the critical delay can start a divergence the same delay from Reset never has
            self._delay_goal = s.delay_ms / 1000.0
        apply_disturbances(self.sim, s, changed, old)
        self.ghost.follow(s, changed, old)

    # -- stepping ---------------------------------------------------------------------------
    def _ramp_delay(self, seconds: float) -> None:
        """Move the delay toward the slider's value by at most DELAY_RATE × ``seconds`` [s]."""
        now, goal = self.sim.delay_seconds, self._delay_goal
        if now != goal:
            change = max(-DELAY_RATE * seconds, min(DELAY_RATE * seconds, goal - now))
            self.sim.set_delay(goal if abs(goal - now) <= abs(change) else now + change)

    def _guarded_steps(self, count: int) -> int:
        self._ramp_delay(count * self.sim.dt)
        done = 0
        try:
            for _ in range(count):
                self.sim.step()
                done += 1
                if self.sim.status == "diverged":
                    self._halt(f"diverged at t = {self.sim.diverged_at:.3f} s: {self.sim.reason}")
                    break
        except Exception as exc:  # noqa: BLE001 - shown to the user, the server keeps serving
            self.errors += 1
            log.error("simulation raised:\n%s", traceback.format_exc())
            self._halt(f"the simulation raised {type(exc).__name__}: {exc}")
        frozen = self.ghost.catch_up(self.sim)  # to the same control period, right after the main run
        if frozen:
            self.view.notify("Ghost frozen", f"The ghost {frozen}; the main run goes on.")
        return done

    def sample_plots(self) -> None:
        """The plot ring's sample of this period: the main run's and the ghost's (in lockstep)."""
        self.plots.maybe_add(self.sim, self.ghost.sim)

    def _halt(self, reason: str) -> None:
        self.paused = True
        self.halted_reason = reason
        self.view.notify("Simulation halted", reason + " — the last good state is shown; press Reset.", error=True)

    def _snapshot(self) -> Snapshot:
        sim = self.sim
        return Snapshot(sim.t, sim.plant.q_pin, sim.ee_position, sim.wrist_position(), sim.force,
                        bool(sim.attached), sim.mode, self.ghost.q_pin)

    def tick(self) -> None:
        """One pass: apply hand-overs, step to the wall clock, publish what is due."""
        self.apply_pending()
        if not self.paused:
            now = self._clock()
            lag = self.target_time(now) - self.sim.t
            if lag > MAX_LAG_S * max(1.0, self.settings.speed):
                self.behind = True
                self._sim0, self._wall0 = self.sim.t, now  # re-anchor: drop the lost time, say so
                lag = 0.0
            steps = int(lag / self.sim.dt)
            budget = self._clock() + 0.5 / SCENE_HZ
            while steps > 0 and not self.paused:
                chunk = min(steps, 10)
                done = self._guarded_steps(chunk)
                steps -= done
                self.sample_plots()
                if done < chunk or self._clock() > budget:
                    break
            self._measure_rtf()
        self.ticks += 1
        self._publish()

    def _measure_rtf(self) -> None:
        factor = self._meter.add(self._clock(), self.sim.t, self.settings.speed)
        if factor is not None:
            self.real_time_factor, self.behind = factor, factor < RTF_WARN

    _next_scene = _next_plot = _next_status = 0.0

    def _publish(self, force: bool = False) -> None:
        now = self._clock()
        if force or now >= self._next_scene:
            self._next_scene = now + 1.0 / SCENE_HZ
            if not self.halted_reason:  # once halted, the last good state stays on screen
                self.good = self._snapshot()
            self.view.draw(self.good)
        if force or now >= self._next_plot:
            self._next_plot = now + 1.0 / PLOT_HZ
            self.view.plot(self.plots, self.settings, self.window_s)
        if force or now >= self._next_status:
            self._next_status = now + 1.0 / STATUS_HZ
            self.view.status(self.status_lines(), self.paused)
            self.view.ghost_status(self.ghost.note(self.sim))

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
                self._halt(f"the dashboard loop raised {type(exc).__name__}: {exc}")
            wait = TICK_S - (self._clock() - t0)
            if wait > 0:
                self.inbox.wake.wait(wait)
                self.inbox.wake.clear()
