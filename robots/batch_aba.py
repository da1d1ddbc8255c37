"""BatchABA: forward dynamics of many states of one robot whose models differ in armature and gravity.

ABA needs the armature and the gravity in the *model*, so states whose armature (in the plant:
robot armature + h (D + friction)) or apparent gravity (g − a_base) differ cannot share one.
``partition`` groups the states into classes of identical (armature, gravity) -- usually one --
and ``aba`` solves each class with one model:

* ``loop``: one ``pin.aba`` per state (Pinocchio's default LOCAL convention; for one state this is
  the plain call ``Plant`` always made, so single runs stay bit-for-bit what they were);
* ``parallel``: one ``pin.abaInParallel(num_threads, pool, q, v, τ, a)`` over the class's columns.
  abaInParallel computes in the WORLD convention, so it agrees with ``pin.aba`` only to rounding
  (≈ 1e-14 relative per call on the Panda), not bit for bit.

``method="auto"`` uses ``parallel`` for classes of at least ``PARALLEL_MIN_RUNS`` states (see
robots/batch_plant.py for the measurements behind it). A class's models live in a
``pin.ModelPool`` of num_threads models (the loop uses model 0), cached by armature: a new servo
or a new h builds a pool, a new base acceleration only sets ``gravity.linear`` on its models.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .errors import RobotError

METHODS = ("auto", "loop", "parallel")
PARALLEL_MIN_RUNS = 2  # classes at least this large use abaInParallel under "auto" (measured: batch_plant.py)
_POOL_CACHE_LIMIT = 32  # distinct armatures kept; a servo that changes every period must not grow it


class _Solver:
    """One (armature, gravity) class: a ModelPool of num_threads models and the loop's model/data."""

    def __init__(self, model: pin.Model, armature: np.ndarray, num_threads: int):
        m = pin.Model(model)
        m.armature = armature
        self.pool = pin.ModelPool(m, num_threads)
        self.models = [self.pool.getModel(i) for i in range(num_threads)]  # references into the pool
        self.model = self.models[0]
        self.data = self.pool.getData(0)
        self.gravity = None  # bytes of the gravity [m/s²] the models hold

    def __getstate__(self) -> dict:
        return {"pool": self.pool, "gravity": self.gravity}

    def __setstate__(self, state: dict) -> None:
        """A copy's models are references into its own copied pool (a copied list would be other models:
        a later ``set_gravity`` would then miss the pool ``abaInParallel`` reads)."""
        self.pool, self.gravity = state["pool"], state["gravity"]
        self.models = [self.pool.getModel(i) for i in range(self.pool.size())]
        self.model = self.models[0]
        self.data = self.pool.getData(0)

    def set_gravity(self, g: np.ndarray) -> None:
        key = g.tobytes()
        if key != self.gravity:
            for m in self.models:
                m.gravity.linear = g
            self.gravity = key


class BatchABA:
    """Batched ``q̈ = ABA(q, v, τ)`` for (n, nv) Pinocchio-order rows, per (armature, gravity) class."""

    def __init__(self, model: pin.Model, num_threads: int = 1, method: str = "auto"):
        if isinstance(num_threads, bool) or not isinstance(num_threads, (int, np.integer)) or num_threads < 1:
            raise RobotError(f"batch ABA num_threads: expected an integer >= 1, got {num_threads!r}")
        if method not in METHODS:
            raise RobotError(f"batch ABA method: expected one of {', '.join(METHODS)}, got {method!r}")
        self.model = pin.Model(model)
        self.num_threads = int(num_threads)
        self.method = method
        self._solvers: dict[bytes, list[_Solver]] = {}

    def _solver(self, armature: np.ndarray, slot: int) -> _Solver:
        key = armature.tobytes()
        solvers = self._solvers.get(key)
        if solvers is None:
            if len(self._solvers) >= _POOL_CACHE_LIMIT:
                self._solvers.clear()
            solvers = self._solvers[key] = []
        while len(solvers) <= slot:
            solvers.append(_Solver(self.model, armature, self.num_threads))
        return solvers[slot]

    def partition(self, armature: np.ndarray, gravity: np.ndarray) -> list[tuple[np.ndarray | None, _Solver]]:
        """[(row indices, or None for all rows; solver)] for (n, nv) armatures and (n, 3) gravities."""
        if armature.shape[0] == 1 or ((armature == armature[0]).all() and (gravity == gravity[0]).all()):
            solver = self._solver(np.ascontiguousarray(armature[0]), 0)
            solver.set_gravity(np.ascontiguousarray(gravity[0]))
            return [(None, solver)]
        nv = armature.shape[1]
        keys, inverse = np.unique(np.hstack([armature, gravity]), axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
        slots: dict[bytes, int] = {}
        classes = []
        for c, key in enumerate(keys):
            arm = np.ascontiguousarray(key[:nv])
            slot = slots[arm.tobytes()] = slots.get(arm.tobytes(), -1) + 1  # same armature, other gravity
            solver = self._solver(arm, slot)
            solver.set_gravity(np.ascontiguousarray(key[nv:]))
            classes.append((np.flatnonzero(inverse == c), solver))
        return classes

    def uses_parallel(self, n: int) -> bool:
        return self.method == "parallel" or (self.method == "auto" and n >= PARALLEL_MIN_RUNS)

    def solver(self, classes, n: int):
        """(solve, prefix, single) for n rows in ``classes``: ``solve(*prefix, q, v, τ) -> q̈``. When
        ``single``, one run in one class goes to the plain ``pin.aba(model, data, q, v, τ)`` with (nv,)
        vectors; else ``aba(classes, q, v, τ)`` with (n, nv) rows."""
        if n == 1 and len(classes) == 1 and not self.uses_parallel(1):
            s = classes[0][1]
            return pin.aba, (s.model, s.data), True
        return self.aba, (classes,), False

    def aba(self, classes, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """(n, nv) accelerations [rad/s²] for (n, nv) C-ordered rows q, v, τ and ``partition``'s classes."""
        a = np.empty_like(q)
        for idx, s in classes:
            qc, vc, tc = (q, v, tau) if idx is None else (q[idx], v[idx], tau[idx])
            ac = np.empty_like(qc)
            if self.uses_parallel(qc.shape[0]):
                # (n, nv) C-ordered rows are (nv, n) Fortran-ordered columns: passed without copies
                pin.abaInParallel(self.num_threads, s.pool, qc.T, vc.T, tc.T, ac.T)
            else:
                model, data = s.model, s.data
                for j in range(qc.shape[0]):
                    ac[j] = pin.aba(model, data, qc[j], vc[j], tc[j])
            if idx is None:
                a = ac
            else:
                a[idx] = ac
        return a
