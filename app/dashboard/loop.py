"""The simulation thread: it alone owns the Simulation and time.

Each tick it applies the values the callbacks handed over, steps the simulation so that
simulated time follows wall time × speed, and publishes: the scene at ~30 Hz, the plots at
~10 Hz, the status line at ~4 Hz. A divergence or an exception pauses the run, keeps the last
good state on screen, tells every client why, and waits for Reset; the server keeps serving.
"""

from __future__ import annotations

import logging
import threading
import time
import traceback
from collections import deque

import numpy as np

from robots import load_robot

from .inbox import Inbox
from .live_scenario import build_simulation
from .params import REBUILD, Settings
from .plot_buffer import PlotBuffer, Snapshot

log = logging.getLogger("l1arm.dashboard")

SCENE_HZ = 30.0
PLOT_HZ = 10.0
STATUS_HZ = 4.0
MAX_LAG_S = 0.25  # behind the wall clock by more than this: re-anchor and say so


class NullView:
    """The views the loop publishes to (the dashboard's scene and panel implement these)."""

    def robot_changed(self, sim, settings) -> None: ...
    def draw(self, snap: Snapshot) -> None: ...
    def plot(self, buf: PlotBuffer, settings: Settings) -> None: ...
    def status(self, text: str) -> None: ...
    def notify(self, title: str, body: str, error: bool = False) -> None: ...
    def settings_applied(self, settings: Settings) -> None: ...


class SimulationLoop:
    """Owns the Simulation; run() in its own thread."""

    def __init__(self, settings: Settings, inbox: Inbox, view=None):
        self.settings = settings
        self.inbox = inbox
        self.view = view or NullView()
        self.paused = False
        self.halted_reason = ""  # non-empty: diverged or raised; waits for Reset
        self.warning = ""
        self.real_time_factor = 1.0
        self.behind = False
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.ticks = 0
        self.errors = 0
        self._robots: dict[str, object] = {}  # loaded once per catalog name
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
        robot = self._robots.get(self.settings.robot)
        if robot is None:
            robot = self._robots[self.settings.robot] = load_robot(self.settings.robot)
        self.sim = build_simulation(self.settings, robot)
        self.plots = PlotBuffer(self.sim.robot.nv)
        self.good = self._snapshot()
        self.halted_reason = ""
        self._anchor()
        self.view.robot_changed(self.sim, self.settings)

    def _anchor(self) -> None:
        self._wall0 = time.perf_counter()
        self._sim0 = self.sim.t
        self._rtf_window: deque[tuple[float, float]] = deque(maxlen=64)

    # -- the hand-over ----------------------------------------------------------------------
    def apply_pending(self) -> None:
        values, commands = self.inbox.take()
        wrist = values.pop("wrist", None)
        attached = values.pop("attached", None)
        if values:
            old = self.settings
            self.settings = old.with_(**values)
            changed = {k for k in values if getattr(old, k) != values[k]}
            if changed & REBUILD:
                self._rebuild()
            else:
                self._apply_live(changed)
            self.view.settings_applied(self.settings)
        task = self.sim.task
        if wrist is not None and self.settings.mode == "drag":
            task.set_wrist(np.asarray(wrist, dtype=float))
        if attached is not None:
            task.set_attached(bool(attached))
        for cmd in commands:
            if cmd == "reset":
                self._rebuild()
                self.paused = False
                self.view.notify("Reset", "The simulation restarted from its initial state.")
            elif cmd == "pause":
                self.paused = True
            elif cmd == "resume":
                if not self.halted_reason:
                    self.paused = False
                    self._anchor()
            elif cmd == "step":
                if not self.halted_reason:
                    self.paused = True
                    self._guarded_steps(1)
                    self._publish(force=True)

    def _apply_live(self, changed: set[str]) -> None:
        s, sim = self.settings, self.sim
        if changed & {"log10_gamma", "omega_c", "regressor"}:
            sim.set_controller_config(sim.config.replace(gamma=s.gamma, omega_c=s.omega_c, regressor=s.regressor))
        if "controller_type" in changed:
            sim.set_controller_type(s.controller_type)
        if changed & {"delay_ms", "applies_to"}:
            sim.set_delay(s.delay_ms / 1000.0, s.applies_to)
        if "noise" in changed:
            sim.set_noise(s.noise)
        if "base_motion" in changed:
            sim.set_base_motion(s.base_motion)
        if changed & {"f_cr", "v_cr"}:
            sim.task.set_thresholds(s.f_cr, s.v_cr)
        if "alpha" in changed:
            sim.task.set_step_alpha(s.alpha)
        if "speed" in changed:
            self._anchor()

    # -- stepping ---------------------------------------------------------------------------
    def _guarded_steps(self, count: int) -> int:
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
        return done

    def _halt(self, reason: str) -> None:
        self.paused = True
        self.halted_reason = reason
        self.view.notify("Simulation paused", reason + " — the last good state is shown; press Reset.", error=True)

    def _snapshot(self) -> Snapshot:
        sim = self.sim
        return Snapshot(sim.t, sim.plant.q_pin, sim.ee_position, sim.wrist_position(), sim.force,
                        bool(sim.attached), sim.mode)

    def tick(self) -> None:
        """One pass: apply hand-overs, step to the wall clock, publish what is due."""
        self.apply_pending()
        if not self.paused:
            now = time.perf_counter()
            target = self._sim0 + (now - self._wall0) * self.settings.speed
            lag = target - self.sim.t
            if lag > MAX_LAG_S * max(1.0, self.settings.speed):
                self.behind = True
                self._sim0, self._wall0 = self.sim.t, now  # re-anchor: drop the lost time, say so
                lag = 0.0
            steps = int(lag / self.sim.dt)
            budget = time.perf_counter() + 0.5 / SCENE_HZ
            dt = self.sim.dt
            while steps > 0 and not self.paused:
                chunk = min(steps, 10)
                done = self._guarded_steps(chunk)
                steps -= done
                self.plots.maybe_add(self.sim)
                if done < chunk or time.perf_counter() > budget:
                    break
            self._rtf_window.append((time.perf_counter(), self.sim.t))
            if len(self._rtf_window) > 8:
                (w0, s0), (w1, s1) = self._rtf_window[0], self._rtf_window[-1]
                if w1 > w0:
                    self.real_time_factor = (s1 - s0) / (w1 - w0) / self.settings.speed
            if steps * dt < 0.05:
                self.behind = self.behind and self.real_time_factor < 0.98
        self.ticks += 1
        self._publish()

    _next_scene = _next_plot = _next_status = 0.0

    def _publish(self, force: bool = False) -> None:
        now = time.perf_counter()
        if force or now >= self._next_scene:
            self._next_scene = now + 1.0 / SCENE_HZ
            if not self.halted_reason:  # once halted, the last good state stays on screen
                self.good = self._snapshot()
            self.view.draw(self.good)
        if force or now >= self._next_plot:
            self._next_plot = now + 1.0 / PLOT_HZ
            self.view.plot(self.plots, self.settings)
        if force or now >= self._next_status:
            self._next_status = now + 1.0 / STATUS_HZ
            self.view.status(self.status_text())

    def status_text(self) -> str:
        sim = self.sim
        mode = sim.mode
        mode_text = {"static": "static positioning", "follow": "command following",
                     "init": "initialising (holding the start pose)"}.get(mode, "trajectory tracking")
        parts = [f"**t = {sim.t:7.2f} s** · real-time factor {self.real_time_factor:4.2f}"
                 f" at ×{self.settings.speed:g} · {mode_text}"]
        sup = sim.supervisor
        if sup is not None and sup.last_switch is not None:
            w = sup.last_switch
            parts.append(f"last switch {w.from_mode} → {w.to_mode} at {w.t:.2f} s ({w.reason})")
        if self.halted_reason:
            parts.append(f"⚠ PAUSED: {self.halted_reason}")
        elif self.paused:
            parts.append("paused")
        if self.behind:
            parts.append("⚠ cannot keep real time at this speed: simulated time is falling behind the clock")
        return "  \n".join(parts)

    def run(self) -> None:
        period = 1.0 / 120.0
        while not self._stop.is_set():
            t0 = time.perf_counter()
            try:
                self.tick()
            except Exception as exc:  # noqa: BLE001 - never let the thread die
                self.errors += 1
                log.error("dashboard loop raised:\n%s", traceback.format_exc())
                self._halt(f"the dashboard loop raised {type(exc).__name__}: {exc}")
            wait = period - (time.perf_counter() - t0)
            if wait > 0:
                self.inbox.wake.wait(wait)
                self.inbox.wake.clear()
