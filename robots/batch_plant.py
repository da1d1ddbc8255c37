"""BatchPlant: B independent runs of one robot model advanced in lockstep (the equations of ``Plant``).

Each run b obeys exactly the plant of ``robots/plant.py`` (its module doc derives it):

    τ_b(s) = τ_ff,b + s τ_ff_rate,b + τ_ext,b − K_b q_b − D_b q̇_b      (s ∈ [0, dt) into the call)
    (M(q_b) + diag(armature + h (D_b + friction))) Δv_b = h (τ_b − nle(q_b, v_b; g − a_base,b))
    v_b ← v_b + Δv_b,   q_b ← q_b + h v_b

with per-run servo gains K, D (B, nv), base acceleration (B, 3) (g − a_base is the apparent
gravity; runs without base motion keep g) and external torque (B, nv). ``Plant`` is this class
with B = 1.

A period's sub-steps are one call of the compiled ``robots._plant_kernel.period`` (csrc/plant_kernel.c),
the state kept in public joint order; the dynamics it calls back are ``BatchABA`` (robots/batch_aba.py):
the runs are partitioned into classes of identical (armature, gravity), each solved by a ``pin.aba``
loop or one ``pin.abaInParallel`` call. ``method="auto"`` uses abaInParallel for classes of at least
``PARALLEL_MIN_RUNS`` = 2 runs, chosen by ``plant_bench.measure`` (abaInParallel wins from B = 2 on;
at B = 1 the plain ``pin.aba``). With ``method="parallel"`` (and ``"auto"`` for B ≥ 2) results match
single runs to rounding only (WORLD convention); ``method="loop"`` is bit-for-bit ``Plant`` for every run.

Runs can be frozen (``freeze``) or left out of one step (``step(..., active=mask)``): they are
neither advanced nor passed to ABA, so a diverged run's NaNs never enter another run's arithmetic
(ABA per column is independent anyway; tests/test_batch_plant.py checks both).
"""

from __future__ import annotations

import numpy as np

from . import _plant_kernel
from .batch_aba import METHODS, BatchABA
from .batch_plant_error import BatchPlantError, shape_of  # noqa: F401 - BatchPlantError is part of this module's API
from .errors import RobotError
from .model import Robot


class BatchPlant:
    """States (q, v) of B runs of one robot, (B, nv) arrays in public order (Pinocchio's only for ABA)."""

    def __init__(self, robot: Robot, q0, v0=None, num_threads: int = 1, *, gravity_world=None,
                 method: str = "auto"):
        if not isinstance(robot, Robot):
            raise BatchPlantError("robot", "a robots.Robot", type(robot).__name__)
        if isinstance(num_threads, bool) or not isinstance(num_threads, (int, np.integer)) or num_threads < 1:
            raise BatchPlantError("num_threads", "an integer >= 1", num_threads)
        if method not in METHODS:
            raise BatchPlantError("method", f"one of {', '.join(METHODS)}", method)
        self.robot = robot
        q = self._rows(q0, "q0")
        self.batch_size = q.shape[0]
        nv = robot.nv
        g = robot.model.gravity.linear if gravity_world is None else gravity_world
        g = np.array(g, dtype=float).reshape(-1) if np.size(g) == 3 else None
        if g is None or not np.all(np.isfinite(g)):
            raise BatchPlantError("gravity_world", "3 finite numbers [m/s²]", gravity_world)
        g.setflags(write=False)
        self._gravity0 = g
        self._aba = BatchABA(robot.model, int(num_threads), method)
        self._armature0 = np.array(robot.model.armature, dtype=float)
        self._friction = np.array(robot.friction, dtype=float)  # public order
        self._gravity = np.tile(g, (self.batch_size, 1))  # [m/s²] apparent gravity g − a_base per run
        self._tau_ext_public = np.zeros((self.batch_size, nv))  # [N m]
        self._has_ext = False
        self._plan_key = None
        self._shape = (self.batch_size, nv)
        self._frozen = np.zeros(self.batch_size, dtype=bool)
        # the public index of each Pinocchio joint, for the dynamics' call (None: the orders agree)
        self._inverse = None if np.array_equal(robot.pin_index, np.arange(nv)) else robot.inverse_index
        self.set_servo(0.0, 0.0)
        self.reset(q, v0)

    def __getstate__(self) -> dict:
        """A copy (a fork, a snapshot) leaves out the ABA plan (``pin.aba`` cannot be copied): it builds its own."""
        state = self.__dict__.copy()
        state["_plan"] = state["_classes"] = state["_plan_key"] = None
        return state

    @property
    def num_threads(self) -> int:
        return self._aba.num_threads

    @property
    def method(self) -> str:
        return self._aba.method

    def _rows(self, x, what: str, batch: int | None = None) -> np.ndarray:
        """x as a (B, nv) float array in public order: (B, nv) as given, or one (nv,) row for all runs."""
        nv = self.robot.nv
        try:
            arr = np.array(x, dtype=float)
        except (TypeError, ValueError):
            raise BatchPlantError(what, f"a ({'B' if batch is None else batch}, {nv}) array of numbers", x) from None
        if batch is None:
            if arr.ndim != 2 or arr.shape[1] != nv or arr.shape[0] < 1:
                raise BatchPlantError(what, f"a (B, {nv}) array with B >= 1", shape_of(arr))
            return arr
        if arr.shape == (batch, nv):
            return arr
        if arr.shape == (nv,):
            if batch == 1:
                return arr.reshape(1, nv)  # np.array above made the copy
            out = np.empty((batch, nv))
            out[:] = arr
            return out
        if arr.shape == ():
            return np.full((batch, nv), float(arr))
        if arr.shape != (batch, nv):
            raise BatchPlantError(what, f"shape ({batch}, {nv}) or ({nv},)", shape_of(arr))
        return arr

    def _new_rows(self, x, what: str) -> np.ndarray:
        """x as a new (B, nv) float array in public order (checked unless it is one already)."""
        if type(x) is np.ndarray and x.shape == self._shape and x.dtype == np.float64:
            return x.copy()  # a copy: the caller may write to it
        return np.array(self._rows(x, what, self.batch_size))

    def _public_rows(self, x, what: str) -> np.ndarray:
        """x as a (B, nv) float array in public order: itself if it is one already (not written to), else checked."""
        if type(x) is np.ndarray and x.shape == self._shape and x.dtype == np.float64:
            return x
        return self._rows(x, what, self.batch_size)

    def _mask(self, runs, what: str) -> np.ndarray:
        """A (B,) bool mask from a mask, one run index or an index array."""
        B = self.batch_size
        arr = np.asarray(runs)
        if arr.dtype == bool:
            if arr.shape != (B,):
                raise BatchPlantError(what, f"a ({B},) bool mask or run indices", shape_of(arr))
            return arr.copy()
        if arr.dtype.kind not in "iu" or arr.ndim > 1 or np.any(arr < -B) or np.any(arr >= B):
            raise BatchPlantError(what, f"a ({B},) bool mask or run indices in [0, {B})", runs)
        mask = np.zeros(B, dtype=bool)
        mask[arr] = True
        return mask

    def reset(self, q0, v0=None, t: float = 0.0) -> None:
        """New states for every run (public order, (B, nv) or one (nv,) row); unfreezes every run."""
        B = self.batch_size
        q = self._new_rows(q0, "q0")
        self._set(q, np.zeros_like(q) if v0 is None else self._new_rows(v0, "v0"), np.zeros_like(q))
        self._t = np.full(B, float(t))  # [s] per run: frozen runs keep their time
        self._elapsed = 0.0  # [s] advanced by every run since _t was last brought up to date
        self._frozen[:] = False
        self._any_frozen = False

    def set_states(self, q, v, a=None) -> None:
        """Every run's (q [rad], v [rad/s]) and, if given, the last q̈ [rad/s²] (``a``), (B, nv) public
        order, without touching time or frozen runs (the linearization's perturbed states)."""
        q = self._new_rows(q, "q")
        self._set(q, self._new_rows(v, "v"), self._a if a is None else self._new_rows(a, "a"))

    def _set(self, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
        """New state arrays (public order), made read-only: ``state`` hands them out as they are."""
        q.flags.writeable = v.flags.writeable = False
        self._q, self._v, self._a = q, v, a

    @property
    def q(self) -> np.ndarray:
        """Joint positions [rad], (B, nv) public order (a copy)."""
        return self._q.copy()

    @property
    def v(self) -> np.ndarray:
        """Joint velocities [rad/s], (B, nv) public order (a copy)."""
        return self._v.copy()

    @property
    def a(self) -> np.ndarray:
        """Joint accelerations [rad/s²] of each run's last sub-step, (B, nv) public order (a copy)."""
        return self._a.copy()

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """(q [rad], v [rad/s]), (B, nv) public order, read-only and not copied: ``step`` replaces the
        plant's arrays (read-only from the kernel) and never writes to them."""
        return self._q, self._v

    @property
    def q_pin(self) -> np.ndarray:
        """Joint positions [rad], (B, nv) Pinocchio order (a copy)."""
        return self.robot.to_pin(self._q)

    @property
    def t(self) -> np.ndarray:
        """Time [s] of each run, (B,) (a copy)."""
        return self._t + self._elapsed

    @property
    def frozen(self) -> np.ndarray:
        """(B,) bool: runs that ``step`` no longer advances (a copy)."""
        return self._frozen.copy()

    def freeze(self, runs) -> None:
        """Stop advancing the given runs (a (B,) bool mask, a run index or indices) until ``reset``."""
        self._frozen |= self._mask(runs, "freeze runs")
        self._any_frozen = bool(self._frozen.any())

    def is_finite(self) -> np.ndarray:
        """(B,) bool: the run's q and v are all finite."""
        return np.isfinite(self._q).all(axis=1) & np.isfinite(self._v).all(axis=1)

    def set_servo(self, stiffness=0.0, damping=0.0) -> None:
        """Continuous joint servo τ = … − K q − D q̇: one number, (nv,) or (B, nv), public order."""
        K = self._new_rows(stiffness, "servo stiffness")
        D = self._new_rows(damping, "servo damping")
        if not (np.isfinite(K).all() and np.isfinite(D).all()) or (D < 0).any():
            raise BatchPlantError("servo", "finite stiffness and damping >= 0", (stiffness, damping))
        self._K = K
        self._D = D + self._friction
        self._D_pin = self.robot.to_pin(self._D)  # the implicit damping's share of ABA's armature
        self._has_K = bool(np.any(K))
        self._has_D = bool(np.any(self._D))
        self._armature_h = self._armature = None  # the cached per-run armature and its h
        self._classes = None  # partition of all runs for (armature, gravity)

    def set_base_acceleration(self, a_world_base) -> None:
        """Acceleration of each (translating) base [m/s²], (3,) or (B, 3): the dynamics see g − a_base."""
        B = self.batch_size
        a = np.array(a_world_base, dtype=float)
        if a.shape not in ((3,), (B, 3)) or not np.isfinite(a).all():
            raise BatchPlantError("base acceleration", f"finite numbers [m/s²] of shape (3,) or ({B}, 3)",
                                  shape_of(a) if a.shape not in ((3,), (B, 3)) else a_world_base)
        g = np.empty((B, 3))
        g[:] = self._gravity0 - a
        self._gravity = g
        self._classes = None

    def set_external_torque(self, tau_public) -> None:
        """External joint torque [N m] per run ((nv,) or (B, nv), e.g. Jᵀ F), held until changed."""
        tau = self._public_rows(tau_public, "external torque")
        self._tau_ext_public = tau.copy()  # public order: added to the feed-forward before it is reordered
        self._has_ext = True  # adding zeros changes no bit; testing for them costs more than the addition

    def _schedule(self, dt: float, substeps: int, rows) -> tuple:
        """What a step of (dt, substeps) over ``rows`` needs that changes only with them, the servo
        or the base motion: h and the ABA solver ``(solve, prefix, single)`` (kept across steps)."""
        h = dt / substeps
        if self._armature_h != h:
            self._armature, self._armature_h, self._classes = self._armature0 + h * self._D_pin, h, None  # (B, nv)
        if rows is not None:
            classes = self._aba.partition(self._armature[rows], self._gravity[rows])
            return (h, *self._aba.solver(classes, len(rows)))
        if self._classes is None or self._plan_key != (dt, substeps):  # kept until the servo, h or a base acceleration changes
            self._classes = self._aba.partition(self._armature, self._gravity)
            self._plan = (h, *self._aba.solver(self._classes, self.batch_size))
            self._plan_key = (dt, substeps)
        return self._plan

    def step(self, dt: float, tau_ff, tau_ff_rate=None, substeps: int = 1, active=None) -> None:
        """Advance the runs that are ``active`` (default: all) and not frozen by dt [s] in ``substeps``
        equal sub-steps; torques public order, (nv,) or (B, nv) (see the module doc)."""
        if substeps.__class__ is not int and not (isinstance(substeps, np.integer) and not isinstance(substeps, bool)):
            substeps = None
        if substeps is None or substeps < 1 or not dt > 0.0:
            raise RobotError(f"plant step: expected dt > 0 and substeps >= 1, got dt={dt!r}, substeps={substeps!r}")
        substeps = int(substeps)
        if active is None and not self._any_frozen:
            rows = None
            if self._classes is not None and self._plan_key == (dt, substeps):
                h, solve, prefix, single = self._plan  # the common case: nothing changed since the last step
            else:
                h, solve, prefix, single = self._schedule(dt, substeps, None)
        else:
            run = ~self._frozen if active is None else self._mask(active, "active runs") & ~self._frozen
            if not run.any():
                return
            rows = None if run.all() else np.flatnonzero(run)
            h, solve, prefix, single = self._schedule(dt, substeps, rows)
        ff, rate = tau_ff, tau_ff_rate
        if not (ff.__class__ is np.ndarray and ff.shape == self._shape and ff.dtype == np.float64):
            ff = self._rows(tau_ff, "tau_ff", self.batch_size)
        if rate is not None and not (rate.__class__ is np.ndarray and rate.shape == self._shape and rate.dtype == np.float64):
            rate = self._rows(tau_ff_rate, "tau_ff_rate", self.batch_size)
        ext = self._tau_ext_public if self._has_ext else None
        K = self._K if self._has_K else None
        D = self._D if self._has_D else None
        if rows is None:
            # new arrays: the plant never writes to a state it has handed out (``state``)
            try:
                out = _plant_kernel.period(solve, prefix, self._q, self._v, ff, rate, ext, K, D, h, substeps, self._inverse,
                                           single)
            except ValueError:  # a torque that is not C-contiguous (a view): made so, then read
                out = _plant_kernel.period(solve, prefix, self._q, self._v, _c(ff), _c(rate), ext, K, D, h, substeps,
                                           self._inverse, single)
            self._q, self._v, self._a = out
            self._elapsed += dt
            return
        q, v, a = _plant_kernel.period(solve, prefix, *(None if x is None else _c(x[rows]) for x in
                                                        (self._q, self._v, ff, rate, ext, K, D)),
                                       h, substeps, self._inverse, single)
        q_all, v_all, a_all = self._q.copy(), self._v.copy(), self._a.copy()
        q_all[rows], v_all[rows], a_all[rows] = q, v, a
        self._set(q_all, v_all, a_all)
        self._t += self._elapsed  # bring every run's time up to date, then advance these
        self._elapsed, self._t[rows] = 0.0, self._t[rows] + dt


def _c(x):
    """x as a C-contiguous array (itself when it is one), or None (what the kernel reads)."""
    return None if x is None else np.ascontiguousarray(x)
