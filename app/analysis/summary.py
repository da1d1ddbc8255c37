"""The JSON summary of a run: the metrics the CLI prints and the report tabulates."""

from __future__ import annotations

import math

import numpy as np

from .metrics import overshoot, rms, settling_time
from app.sim import CommandLog, RunResult


def finite_or_none(x):
    """JSON has no inf/NaN: those become null."""
    if isinstance(x, (list, tuple, np.ndarray)):
        return [finite_or_none(v) for v in x]
    x = float(x)
    return x if math.isfinite(x) else None


def _peak(x: np.ndarray) -> np.ndarray:
    """max |x| per joint; NaN for a run with no period recorded."""
    return np.max(np.abs(x), axis=0) if len(x) else np.full(x.shape[1], np.nan)


def _error_and_peaks(result: RunResult) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(RMS error, max |u|, max |u_T|, max |r̃|) per joint, from the trajectory or the running metrics."""
    m = result.running
    if m is not None:
        rms_error = np.sqrt(m.sum_sq_error / m.periods) if m.periods else np.full(len(m.sum_sq_error), np.nan)
        return rms_error, m.max_abs_u, m.max_abs_u_total, m.max_abs_r_tilde
    e = result.q - result.qd
    rms_error = rms(e) if len(e) else np.full(result.q.shape[1], np.nan)
    return rms_error, _peak(result.u), _peak(result.u_total), _peak(result.r_tilde)


def summarize(result: RunResult) -> dict:
    """The metrics of a run (a run without a trajectory gives those its running metrics hold)."""
    sc = result.scenario
    rms_error, max_u, max_u_total, max_r_tilde = _error_and_peaks(result)
    out = {
        "scenario": sc.name,
        "robot": result.robot,
        "controller": sc.controller.type,
        "status": result.status,
        "diverged_at": finite_or_none(result.diverged_at) if result.diverged_at is not None else None,
        "reason": result.reason,
        "sim_time": result.sim_time,
        "wall_time": result.wall_time,
        "real_time_factor": finite_or_none(result.real_time_factor),
        "rms_error": finite_or_none(rms_error),
        "max_rms_error": finite_or_none(np.max(rms_error)),
        "max_abs_u": finite_or_none(max_u),
        "max_abs_u_total": finite_or_none(max_u_total),
        "max_abs_prediction_error": finite_or_none(max_r_tilde),
        "delay": {"seconds": sc.delay.seconds, "applies_to": sc.delay.applies_to,
                  "in_predictor": sc.delay.in_predictor},
        "dt": sc.sim.dt,
        "substeps": sc.sim.substeps,
    }
    if sc.reference.type == "step" and len(result.t):
        start = result.q[0]
        target = result.qd[0]
        ts = settling_time(result.t, result.q, target, start)
        out["settling_time"] = finite_or_none(ts)
        out["max_settling_time"] = finite_or_none(np.max(ts))
        out["overshoot"] = finite_or_none(overshoot(result.q, target, start))
        out["alpha"] = sc.reference.alpha
    if result.command is not None:
        out.update(command_summary(result.t, result.command, sc.wrist.move_from, sc.wrist.move_until))
    return out


def command_summary(t: np.ndarray, log: CommandLog, move_from: float, move_until: float) -> dict:
    """Command following: the switches, |p_ee − p_wrist| while the wrist moves, the largest |F|."""
    force_norm = np.linalg.norm(log.arrays["force"], axis=1)
    ee_err = np.linalg.norm(log.arrays["p_ee"] - log.arrays["p_wrist"], axis=1)
    window = (t >= move_from) & (t <= move_until)
    return {
        "switches": [s.as_dict() for s in log.switches],
        "ee_error_rms": float(rms(ee_err[window])) if window.any() else None,
        "ee_error_max": float(ee_err[window].max()) if window.any() else None,
        "max_force": float(force_norm.max()) if len(force_norm) else 0.0,
        "final_mode": log.final_mode,
    }
