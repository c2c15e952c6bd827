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

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..codec import from_plain
from .parts import Tape

__all__ = ["METRICS", "STEADY_WINDOW", "RunMetrics", "compute_metrics"]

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


#: How a run ended, in a metrics record's JSON after the per-joint metrics (its keys, in their order).
ENDING = ("diverged", "diverged_time", "diverged_reason", "diverged_joint")


@dataclass(frozen=True)
class RunMetrics:
    """The metrics of one run (:func:`compute_metrics`): each per-joint metric, and how the run ended.

    Attributes
    ----------
    values : dict of str to dict of str to float or None
        Metric name (:data:`METRICS`, in its order) -> joint name (the robot's order) -> value in the metric's
        unit; None where the value is not finite (JSON has no NaN: a metric with no sample, no disturbance).
    diverged : bool
        Whether the run ran away (:attr:`nlhinf.loop.parts.Tape.diverged`); its metrics then cover the
        samples before.
    diverged_time : float or None
        s, when a diverged run ended.
    diverged_reason : str or None
        Why it ended (:attr:`nlhinf.loop.parts.Tape.reason`).
    diverged_joint : str or None
        At which joint, or None (a run that did not diverge, a MuJoCo warning that named no joint, or a journal
        written before the joint was recorded).
    """

    values: dict[str, dict[str, float | None]]
    diverged: bool = False
    diverged_time: float | None = None
    diverged_reason: str | None = None
    diverged_joint: str | None = None

    def of(self, metric: str) -> dict[str, float | None]:
        """``metric`` per joint (joint -> value), empty where the record has no such metric."""
        return self.values.get(metric, {})

    def array(self, metric: str, joints: Sequence[str]) -> np.ndarray:
        """``metric`` at ``joints`` (shape (len(joints),)), NaN where missing or not finite."""
        per = self.of(metric)
        return np.array([np.nan if per.get(j) is None else float(per[j]) for j in joints])

    def to_json(self) -> dict[str, Any]:
        """The journal's and summary's layout: each metric's ``{joint: value}``, then :data:`ENDING`."""
        ending = (self.diverged, self.diverged_time, self.diverged_reason, self.diverged_joint)
        return {**{k: dict(v) for k, v in self.values.items()}, **dict(zip(ENDING, ending))}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> RunMetrics:
        """:meth:`to_json`'s layout read back; every entry that is not of :data:`ENDING` is a metric (a journal
        of other code may hold other metrics).

        Raises
        ------
        TypeError
            If a metric is not an object of joint names to numbers or null, or a field of the ending is not
            of its type (the message names which).
        """
        values = {k: v for k, v in data.items() if k not in ENDING}
        floats = from_plain(values, dict[str, dict[str, float | None]], "metrics")
        ending = [from_plain(data.get(k), hint, k) for k, hint in zip(ENDING, _ENDING_HINTS)]
        return cls(floats, bool(ending[0]), *ending[1:])


#: The type of each field of :data:`ENDING` in the JSON (null where a run did not diverge).
_ENDING_HINTS = (bool | None, float | None, str | None, str | None)


def _json_float(x: float) -> float | None:
    return x if math.isfinite(x) else None


def compute_metrics(tape: Tape) -> RunMetrics:
    """All metrics of a tape (:data:`METRICS`, each per joint) and how it ended.

    A diverged run's metrics cover the samples before divergence; its
    ``diverged_time`` says when it ended, ``diverged_reason`` why, and ``diverged_joint`` at which joint
    (its name, or None: a run that did not diverge, or a MuJoCo warning that named no joint). Non-finite
    values are None.
    """
    values = {name: dict(zip(tape.joint_names, map(_json_float, map(float, fn(tape))))) for name, fn in METRICS.items()}
    joint = None if tape.diverged_joint is None else tape.joint_names[tape.diverged_joint]
    time = None if tape.diverged_time is None else _json_float(float(tape.diverged_time))
    return RunMetrics(values, bool(tape.diverged), time, tape.reason, joint)
