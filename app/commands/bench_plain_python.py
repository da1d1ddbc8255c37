"""A plain-Python reference of the paper's sinusoid run: the same model, written independently (bench only).

No Pinocchio, no project controller code: the paper arm's dynamics in closed form (Lagrange, from the
geometry and masses of ``robots.PaperArmParameters``: solid cylinders, the payload a point mass at
the tip) and the L1 law of docs/model.md (eqs. 12–15) as rate equations, both integrated with
classic RK4 at h = 2e-4 s (5 steps per 1 ms control period), in Python floats, joint by joint.

It keeps the project's sampling, which is part of the model (docs/model.md#sampling): per period
the controller samples r = ė + Λ e, updates ρ, advances the predictor and the adaptation for r, u
and ρ held, then C(s) for the new η̂ held; the plant receives u + s u̇ (C(s)'s output and rate at
the sample) plus A_m r closed continuously, the reference part of r ramped over the period.

``l1arm bench`` runs it beside the project's run of the same scenario (the ratio of their costs),
and tests/test_plain_python.py uses it as an oracle (forward dynamics, the run's metrics).
"""

from __future__ import annotations

import math
import time

from robots import PaperArmParameters

H = 2e-4  # [s] the RK4 step of the plant and of the controller's rate equations


class PaperArmDynamics:
    """q̈ = M(q)⁻¹ (τ − c(q, q̇) − g(q)) of the paper arm; q = (q1 shoulder, q2 elbow, q3 yaw)."""

    def __init__(self, p: PaperArmParameters | None = None):
        p = p or PaperArmParameters()
        r2 = p.link_radius ** 2
        self.L1, self.a1, self.L2, self.a2 = p.L1, 0.5 * p.L1, p.L2, 0.5 * p.L2
        self.m1, self.m2, self.me, self.g = p.m1, p.m2, p.me, p.g
        self.I1x, self.I1z = p.m1 * (3 * r2 + p.L1 ** 2) / 12.0, 0.5 * p.m1 * r2  # about the CoM, link axes
        self.I2x, self.I2z = p.m2 * (3 * r2 + p.L2 ** 2) / 12.0, 0.5 * p.m2 * r2
        self.I3z = 0.5 * p.m3 * r2  # the column about the yaw axis
        self.J1 = p.m1 * self.a1 ** 2 + self.I1x + (p.m2 + p.me) * p.L1 ** 2
        self.J2 = p.m2 * self.a2 ** 2 + self.I2x + p.me * p.L2 ** 2
        self.P = p.m2 * p.L1 * self.a2 + p.me * p.L1 * p.L2  # the elbow's coupling
        self.G1 = p.g * (p.m1 * self.a1 + (p.m2 + p.me) * p.L1)
        self.G2 = p.g * (p.m2 * self.a2 + p.me * p.L2)

    def acceleration(self, q1, q2, q3, v1, v2, v3, t1, t2, t3):
        """(q̈1, q̈2, q̈3) [rad/s²] for torques (t1, t2, t3) [N m]."""
        s1, c1, s2, c2 = math.sin(q1), math.cos(q1), math.sin(q2), math.cos(q2)
        s12, c12 = math.sin(q1 + q2), math.cos(q1 + q2)
        L1, a1, L2, a2, P = self.L1, self.a1, self.L2, self.a2, self.P
        rho1, rho2, rhoe = a1 * s1, L1 * s1 + a2 * s12, L1 * s1 + L2 * s12  # distances from the yaw axis
        m33 = (self.I3z + self.I1x * s1 * s1 + self.I1z * c1 * c1 + self.I2x * s12 * s12 + self.I2z * c12 * c12
               + self.m1 * rho1 * rho1 + self.m2 * rho2 * rho2 + self.me * rhoe * rhoe)
        d12 = 2.0 * (self.I2x - self.I2z) * s12 * c12
        dm33_2 = d12 + 2.0 * self.m2 * rho2 * a2 * c12 + 2.0 * self.me * rhoe * L2 * c12  # ∂M33/∂q2
        dm33_1 = (2.0 * (self.I1x - self.I1z) * s1 * c1 + d12 + 2.0 * self.m1 * rho1 * a1 * c1
                  + 2.0 * self.m2 * rho2 * (L1 * c1 + a2 * c12) + 2.0 * self.me * rhoe * (L1 * c1 + L2 * c12))
        m11, m12, m22 = self.J1 + self.J2 + 2.0 * P * c2, self.J2 + P * c2, self.J2
        # c = Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q, g = ∂V/∂q (q1 from the vertical)
        w3 = v3 * v3
        b1 = -P * s2 * (2.0 * v1 * v2 + v2 * v2) - 0.5 * dm33_1 * w3 - self.G1 * s1 - self.G2 * s12
        b2 = P * s2 * v1 * v1 - 0.5 * dm33_2 * w3 - self.G2 * s12
        b3 = (dm33_1 * v1 + dm33_2 * v2) * v3
        f1, f2 = t1 - b1, t2 - b2
        det = m11 * m22 - m12 * m12
        return (m22 * f1 - m12 * f2) / det, (m11 * f2 - m12 * f1) / det, (t3 - b3) / m33


def _projection(theta, y, bound, eps):
    f = ((1.0 + eps) * theta * theta - bound * bound) / (eps * bound * bound)
    return y * (1.0 - min(f, 1.0)) if f > 0.0 and y * theta > 0.0 else y


class PlainL1:
    """The L1 law of one joint (predictor, adaptation with projection, C(s)), RK4 at h over a sample."""

    def __init__(self, cfg, r0: float, dt: float):
        self.cfg, self.dt = cfg, dt
        self.k_sp, self.p = cfg.predictor_gain, -1.0 / (2.0 * cfg.a_m)
        self.r_hat, self.theta, self.sigma, self.u, self.u_dot = r0, 0.0, 0.0, 0.0, 0.0

    def step(self, r: float, rho: float) -> tuple[float, float]:
        """One sample; (u, u̇) at the sample (C(s)'s output and rate before the update)."""
        c = self.cfg
        out = (self.u, self.u_dot)
        u, a_m, k_sp, gp = self.u, c.a_m, self.k_sp, c.gamma * self.p

        def rates(rh, th, sg):
            rt = rh - r
            return (a_m * rh + u - (th * rho + sg) - k_sp * rt,
                    c.gamma * _projection(th, self.p * rt * rho, c.theta_bound, c.projection_epsilon),
                    c.gamma * _projection(sg, self.p * rt, c.sigma_bound, c.projection_epsilon))

        x = (self.r_hat, self.theta, self.sigma)
        for _ in range(round(self.dt / H)):
            k1 = rates(*x)
            k2 = rates(*(xi + 0.5 * H * ki for xi, ki in zip(x, k1)))
            k3 = rates(*(xi + 0.5 * H * ki for xi, ki in zip(x, k2)))
            k4 = rates(*(xi + H * ki for xi, ki in zip(x, k3)))
            x = tuple(xi + H / 6.0 * (a + 2.0 * b + 2.0 * cc + d) for xi, a, b, cc, d in zip(x, k1, k2, k3, k4))
        self.r_hat, self.theta, self.sigma = x
        eta, w, z = self.theta * rho + self.sigma, c.omega_c, c.zeta
        y = (self.u, self.u_dot)
        for _ in range(round(self.dt / H)):
            def f(y0, y1):
                return y1, w * w * (eta - y0) - 2.0 * z * w * y1
            k1 = f(*y)
            k2 = f(y[0] + 0.5 * H * k1[0], y[1] + 0.5 * H * k1[1])
            k3 = f(y[0] + 0.5 * H * k2[0], y[1] + 0.5 * H * k2[1])
            k4 = f(y[0] + H * k3[0], y[1] + H * k3[1])
            y = tuple(y[i] + H / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(2))
        self.u, self.u_dot = y
        return out


def _reference(t: float, omega: float):
    """The paper's sinusoid: q1d = q2d = sin ωt, q3d = cos ωt, and its first two derivatives."""
    s, c = math.sin(omega * t), math.cos(omega * t)
    return (s, s, c), (omega * c, omega * c, -omega * s), (-omega * omega * s, -omega * omega * s, -omega * omega * c)


def plain_python_sinusoid(scenario, duration: float | None = None) -> dict:
    """Run the paper's sinusoid (``scenario``'s controller, period and ω; q(0) = qd(0), at rest) for
    ``duration`` [s]; its metrics (per-joint RMS of q − qd at the samples, max |u|) and µs per period."""
    cfg, dt = scenario.controller.controller_config(), scenario.sim.dt
    omega = float(scenario.reference.omega)
    duration = scenario.duration if duration is None else duration
    arm, a_m, lam = PaperArmDynamics(), cfg.a_m, cfg.lam
    qd, qd_dot, _ = _reference(0.0, omega)
    q, v = list(qd), [0.0, 0.0, 0.0]
    laws = [PlainL1(cfg, (v[j] - qd_dot[j]) + lam * (q[j] - qd[j]), dt) for j in range(3)]
    rho, sq, peak_u = 0.0, [0.0] * 3, [0.0] * 3
    steps = int(round(duration / dt))
    t0 = time.perf_counter()
    for k in range(steps):
        qd, qd_dot, qd_ddot = _reference(k * dt, omega)
        e = [q[j] - qd[j] for j in range(3)]
        r = [(v[j] - qd_dot[j]) + lam * e[j] for j in range(3)]
        rho = max(rho, max(abs(x) for x in r))  # the running maximum (regressor "running-max")
        held = [laws[j].step(r[j], rho) for j in range(3)]
        for j in range(3):
            sq[j] += e[j] * e[j]
            peak_u[j] = max(peak_u[j], abs(held[j][0]))

        def rates(s, qq, vv):  # the plant's state rates at s ∈ [0, dt) into the period
            tau = [held[j][0] + s * held[j][1] + a_m * ((vv[j] - qd_dot[j] - s * qd_ddot[j])
                                                         + lam * (qq[j] - qd[j] - s * qd_dot[j])) for j in range(3)]
            return vv, arm.acceleration(*qq, *vv, *tau)

        s = 0.0
        for _ in range(round(dt / H)):
            (dq1, dv1) = rates(s, q, v)
            (dq2, dv2) = rates(s + 0.5 * H, [q[j] + 0.5 * H * dq1[j] for j in range(3)],
                               [v[j] + 0.5 * H * dv1[j] for j in range(3)])
            (dq3, dv3) = rates(s + 0.5 * H, [q[j] + 0.5 * H * dq2[j] for j in range(3)],
                               [v[j] + 0.5 * H * dv2[j] for j in range(3)])
            (dq4, dv4) = rates(s + H, [q[j] + H * dq3[j] for j in range(3)], [v[j] + H * dv3[j] for j in range(3)])
            q = [q[j] + H / 6.0 * (dq1[j] + 2.0 * dq2[j] + 2.0 * dq3[j] + dq4[j]) for j in range(3)]
            v = [v[j] + H / 6.0 * (dv1[j] + 2.0 * dv2[j] + 2.0 * dv3[j] + dv4[j]) for j in range(3)]
            s += H
    wall = time.perf_counter() - t0
    rms = [math.sqrt(x / steps) for x in sq]
    return {"duration": duration, "us_per_period": 1e6 * wall / steps,
            "metrics": {"rms_error": rms, "max_rms_error": max(rms), "max_abs_u": peak_u}}
