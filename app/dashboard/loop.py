"""The simulation thread: it alone owns the Simulation and time.

Each tick it applies the values the callbacks handed over, steps the simulation so that
simulated time follows wall time × speed, and publishes: the scene at ~30 Hz, the plots at
~10 Hz, the status line at ~4 Hz. A divergence or an exception pauses the run, keeps the last
good state on screen, tells every client why, and waits for Reset; the server keeps serving.
"""

from __future__ import annotations

import logging
import math
import threading
import time
import traceback
from collections import deque
from dataclasses import dataclass

import numpy as np

from app.scenario import load_scenario
from app.command_sim import CommandSimulation
from app.sim import make_simulation
from robots import load_robot

from .inbox import Inbox
from .params import REBUILD, Settings

log = logging.getLogger("l1arm.dashboard")

SCENE_HZ = 30.0
PLOT_HZ = 10.0
STATUS_HZ = 4.0
PLOT_WINDOW_S = 10.0
PLOT_SAMPLE_S = 0.02  # one plot point per 20 ms of simulated time
MAX_LAG_S = 0.25  # behind the wall clock by more than this: re-anchor and say so


@dataclass
class Snapshot:
    """What the views draw (all copies; public joint order unless named _pin)."""

    t: float
    q_pin: np.ndarray
    p_ee: np.ndarray
    p_wrist: np.ndarray | None
    force: np.ndarray
    attached: bool
    mode: str


def build_simulation(settings: Settings, robot=None):
    """The Simulation for a panel mode, with the settings' parameters applied (``robot``: a loaded one to reuse)."""
    s = settings
    paper = s.robot == "paper-arm"
    # every mode runs the 1 kHz controller here: interactive real time comes first (the CLI's
    # step and switching scenarios use finer periods for their reported numbers)
    ov = [f"robot={s.robot}", "duration=1e9", "sim.dt=0.001", f"controller.type={s.controller_type}",
          f"controller.gamma={s.gamma}", f"controller.omega_c={s.omega_c}", f"controller.regressor={s.regressor}",
          f"delay.seconds={s.delay_ms / 1000.0}", f"delay.applies_to={s.applies_to}", f"noise.velocity={s.noise}",
          f"base_motion.enabled={'true' if s.base_motion else 'false'}"]
    if s.mode in ("drag", "switching"):
        ov += [f"switching.f_cr={s.f_cr}", f"switching.v_cr={s.v_cr}"]
    if s.mode == "step":
        ov += [f"reference.alpha={s.alpha}"] + ([] if paper else ["initial.q=home"])
    if s.mode == "sinusoid" and not paper:
        ov += ["reference.offset=home", "reference.amplitude=0.3", "initial.q=reference"]
    if s.mode == "switching" and not paper:
        ov += ["initial.q=home"]
    return make_simulation(load_scenario(s.mode, ov), robot)


class PlotBuffer:
    """A sliding window of decimated samples for the live plots."""

    def __init__(self, n: int):
        self.n = n
        size = int(PLOT_WINDOW_S / PLOT_SAMPLE_S)
        self.t = deque(maxlen=size)
        self.q = deque(maxlen=size)
        self.qd = deque(maxlen=size)
        self.u = deque(maxlen=size)
        self.r_tilde = deque(maxlen=size)
        self.force = deque(maxlen=size)
        self.speed = deque(maxlen=size)
        self._next = -math.inf

    def maybe_add(self, sim) -> None:
        rec = sim.last
        if rec is None or rec.t < self._next:
            return
        self._next = rec.t + PLOT_SAMPLE_S
        self.t.append(rec.t)
        self.q.append(rec.q)
        self.qd.append(rec.qd)
        self.u.append(rec.u)
        self.r_tilde.append(rec.r_tilde)
        self.force.append(float(np.linalg.norm(sim.force)))
        self.speed.append(sim.ee_speed)

    def arrays(self) -> dict[str, np.ndarray]:
        k = len(self.t)
        z = np.zeros((0, self.n))
        return {"t": np.array(self.t), "q": np.array(self.q).reshape(k, self.n) if k else z,
                "qd": np.array(self.qd).reshape(k, self.n) if k else z,
                "u": np.array(self.u).reshape(k, self.n) if k else z,
                "r_tilde": np.array(self.r_tilde).reshape(k, self.n) if k else z,
                "force": np.array(self.force), "speed": np.array(self.speed)}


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
        commanded = isinstance(self.sim, CommandSimulation)
        if wrist is not None and commanded and self.settings.mode == "drag":
            self.sim.set_wrist(np.asarray(wrist, dtype=float))
        if attached is not None and commanded:
            self.sim.set_attached(bool(attached))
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
        if changed & {"f_cr", "v_cr"} and isinstance(sim, CommandSimulation):
            sim.set_thresholds(s.f_cr, s.v_cr)
        if "alpha" in changed and s.mode == "step":
            sim.set_step_alpha(s.alpha)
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
