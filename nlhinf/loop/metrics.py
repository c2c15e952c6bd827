"""Per-run metrics, computed from a :class:`~nlhinf.loop.parts.Tape`.

Each metric is a small pure function of the tape returning one value per
joint (shape (n,)); :data:`METRICS` gathers them under the names used in
tables, JSON and CSV. Adding a metric means adding one function to the table.

Units: errors in rad, torques in N m, the total variation of the commanded
torque ``sum_k |tau_{k+1} - tau_k|`` in N m (a chatter measure), saturation as
the fraction of control periods in which the torque limit clipped the command,
the peak of the error's integral in rad s.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .parts import Tape

__all__ = ["METRICS", "STEADY_WINDOW", "compute_metrics"]

#: Length of the final window over which the steady-state error is averaged, s.
STEADY_WINDOW = 0.5


def _nan(tape: Tape) -> np.ndarray:
    return np.full(len(tape.joint_names), np.nan)


def peak_error(tape: Tape) -> np.ndarray:
    """max_k |e_k| over the run."""
    return np.abs(tape.e).max(axis=0) if len(tape.t) else _nan(tape)


def peak_error_after_disturbance(tape: Tape) -> np.ndarray:
    """max |e| from the first disturbance's start on (NaN without disturbances)."""
    if tape.disturbance_start is None:
        return _nan(tape)
    mask = tape.t >= tape.disturbance_start
    return np.abs(tape.e[mask]).max(axis=0) if mask.any() else _nan(tape)


def rms_error(tape: Tape) -> np.ndarray:
    """Root mean square of e over the run."""
    return np.sqrt(np.mean(tape.e**2, axis=0)) if len(tape.t) else _nan(tape)


def steady_state_error(tape: Tape) -> np.ndarray:
    """Mean |e| over the last :data:`STEADY_WINDOW` seconds of the run."""
    if not len(tape.t):
        return _nan(tape)
    mask = tape.t >= tape.t[-1] - STEADY_WINDOW + 0.5 / tape.control_rate
    return np.abs(tape.e[mask]).mean(axis=0)


def peak_torque(tape: Tape) -> np.ndarray:
    """max_k |tau_k| of the commanded torque."""
    return np.abs(tape.tau).max(axis=0) if len(tape.t) else _nan(tape)


def torque_variation(tape: Tape) -> np.ndarray:
    """Total variation sum_k |tau_{k+1} - tau_k| of the commanded torque."""
    return np.abs(np.diff(tape.tau, axis=0)).sum(axis=0) if len(tape.t) > 1 else _nan(tape)


def saturation(tape: Tape) -> np.ndarray:
    """Fraction of control periods in which the actuator's torque limit clipped the command."""
    return np.mean(tape.tau_motor != tape.tau_applied, axis=0) if len(tape.t) else _nan(tape)


def peak_integral_error(tape: Tape) -> np.ndarray:
    """max_k |Ts sum_{j<=k} e_j|, rad s: how far the error's integral winds up (the integral
    controllers carry it as a state, one period behind; under saturation it is what winds up)."""
    if not len(tape.t):
        return _nan(tape)
    return np.abs(np.cumsum(tape.e, axis=0)).max(axis=0) / tape.control_rate


METRICS: dict[str, Callable[[Tape], np.ndarray]] = {
    "peak_error": peak_error,
    "peak_error_after_disturbance": peak_error_after_disturbance,
    "rms_error": rms_error,
    "steady_state_error": steady_state_error,
    "peak_torque": peak_torque,
    "torque_variation": torque_variation,
    "saturation": saturation,
    "peak_integral_error": peak_integral_error,
}


def compute_metrics(tape: Tape) -> dict[str, object]:
    """All metrics of a tape: each per joint as a dict joint -> value, plus ``diverged``.

    A diverged run's metrics cover the samples before divergence; its
    ``diverged_time`` says when it ended, ``diverged_reason`` why, and ``diverged_joint`` at which joint
    (its name, or None: a run that did not diverge, or a MuJoCo warning that named no joint).
    """
    out: dict[str, object] = {name: dict(zip(tape.joint_names, map(float, fn(tape)))) for name, fn in METRICS.items()}
    out["diverged"] = tape.diverged
    out["diverged_time"] = tape.diverged_time
    out["diverged_reason"] = tape.reason
    out["diverged_joint"] = None if tape.diverged_joint is None else tape.joint_names[tape.diverged_joint]
    return out
