"""Reference trajectories q_r(t), qd_r(t), qdd_r(t) for every joint.

Each kind is a small class registered in :data:`TRAJECTORIES` under the name a
scenario file uses (``[reference] kind = "..."``); its constructor takes the
remaining fields of that table as keyword arguments.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

__all__ = ["TRAJECTORIES", "Quintic", "Reference", "register"]

TRAJECTORIES: dict[str, type[Reference]] = {}


def register(cls: type[Reference]) -> type[Reference]:
    """Class decorator adding a reference kind to :data:`TRAJECTORIES`."""
    TRAJECTORIES[cls.kind] = cls
    return cls


class Reference:
    """A joint-space reference for n joints."""

    kind: ClassVar[str]
    n: int

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration at times ``t``.

        Parameters
        ----------
        t : ndarray, shape (N,)
            Times, s.

        Returns
        -------
        q_r, qd_r, qdd_r : ndarray, shape (N, n)
            rad, rad/s, rad/s^2.
        """
        raise NotImplementedError


@register
@dataclass(frozen=True)
class Quintic(Reference):
    """Fifth-degree polynomial from ``start`` to ``goal`` in ``duration`` s, at rest at both ends.

    Holds ``goal`` after ``duration`` (Section 6: [0, 0] to [pi/4, pi/4] rad in 2 s).
    """

    kind: ClassVar[str] = "quintic"
    start: tuple[float, ...]
    goal: tuple[float, ...]
    duration: float

    def __post_init__(self) -> None:
        if len(self.start) != len(self.goal):
            raise ValueError("reference start and goal differ in length")
        if not self.duration > 0:
            raise ValueError("reference duration must be positive")

    @property
    def n(self) -> int:  # type: ignore[override]
        return len(self.start)

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        T = self.duration
        s = np.clip(np.asarray(t, dtype=float) / T, 0.0, 1.0)[:, None]
        moving = ((np.asarray(t) > 0) & (np.asarray(t) < T))[:, None]
        d = np.asarray(self.goal) - np.asarray(self.start)
        p = 10 * s**3 - 15 * s**4 + 6 * s**5
        dp = (30 * s**2 - 60 * s**3 + 30 * s**4) / T
        ddp = (60 * s - 180 * s**2 + 120 * s**3) / T**2
        return np.asarray(self.start) + d * p, d * dp * moving, d * ddp * moving


def _blended_move(tau: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit move s(tau), tau in [0, 1]: trapezoidal velocity with sin^2 acceleration blends.

    The acceleration is ``a0 sin^2(pi tau / f)`` over the first fraction f of the
    move, zero while cruising, and the mirror image over the last fraction f,
    so it is continuous; ``a0 = 2 / (f (1 - f))`` makes the move end at s = 1.
    Returns s, ds/dtau, d2s/dtau2 with the shape of ``tau``.
    """
    a0 = 2.0 / (f * (1.0 - f))
    w = 2.0 * np.pi / f

    def accel_phase(u):
        # u in [0, f]
        a = 0.5 * a0 * (1.0 - np.cos(w * u))
        v = 0.5 * a0 * (u - np.sin(w * u) / w)
        p = 0.5 * a0 * (0.5 * u**2 + (np.cos(w * u) - 1.0) / w**2)
        return p, v, a

    u1 = np.clip(tau, 0.0, f)
    p1, v1, a1 = accel_phase(u1)
    vc = 0.5 * a0 * f
    pc = 0.25 * a0 * f**2
    u3 = np.clip(1.0 - tau, 0.0, f)
    p3, v3, a3 = accel_phase(u3)
    first = tau <= f
    last = tau >= 1.0 - f
    s = np.where(first, p1, np.where(last, 1.0 - p3, pc + vc * (tau - f)))
    ds = np.where(first, v1, np.where(last, v3, vc))
    dds = np.where(first, a1, np.where(last, -a3, 0.0))
    return s, ds, dds


@register
@dataclass(frozen=True)
class SmoothedTrapezoid(Reference):
    """Periodic smoothed trapezoidal wave per joint (Section 7's reference kind).

    Each joint rests at ``start``, rises by ``amplitude`` in ``move_time``, holds
    for ``hold_time``, returns in ``move_time``, holds again, and repeats
    (period ``2 (move_time + hold_time)``), after an initial ``delay`` at rest.
    Every move has a trapezoidal velocity profile whose corners are blended by
    sin^2 acceleration ramps over the fraction ``blend`` of the move at each
    end, so the acceleration is continuous. ``amplitude``, ``move_time`` and
    ``hold_time`` may be one number or one per joint.
    """

    kind: ClassVar[str] = "smoothed_trapezoid"
    start: tuple[float, ...]
    amplitude: tuple[float, ...] | float
    move_time: tuple[float, ...] | float
    hold_time: tuple[float, ...] | float
    blend: float = 0.25
    delay: float = 0.0

    def _per_joint(self, value) -> np.ndarray:
        arr = np.broadcast_to(np.asarray(value, dtype=float), (self.n,))
        return arr

    def __post_init__(self) -> None:
        n = len(self.start)
        for name in ("amplitude", "move_time", "hold_time"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.ndim > 1 or (v.ndim == 1 and v.shape != (n,)):
                raise ValueError(f"reference {name} must be one number or {n} numbers")
        if not np.all(self._per_joint(self.move_time) > 0):
            raise ValueError("reference move_time must be positive")
        if not np.all(self._per_joint(self.hold_time) >= 0):
            raise ValueError("reference hold_time must not be negative")
        if not 0 < self.blend <= 0.5:
            raise ValueError("reference blend must be in (0, 0.5]")
        if self.delay < 0:
            raise ValueError("reference delay must not be negative")

    @property
    def n(self) -> int:  # type: ignore[override]
        return len(self.start)

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        A = self._per_joint(self.amplitude)
        Tm = self._per_joint(self.move_time)
        Th = self._per_joint(self.hold_time)
        f = np.full(self.n, float(self.blend))
        t = np.asarray(t, dtype=float)[:, None] - self.delay
        P = 2.0 * (Tm + Th)
        tp = np.where(t < 0, -1.0, np.mod(t, P))
        rising = (tp >= 0) & (tp < Tm)
        falling = (tp >= Tm + Th) & (tp < 2 * Tm + Th)
        tau = np.where(rising, tp / Tm, np.where(falling, (tp - Tm - Th) / Tm, 0.0))
        s, ds, dds = _blended_move(tau, f)
        up = (tp >= Tm) & (tp < Tm + Th)
        level = np.where(rising, s, np.where(falling, 1.0 - s, np.where(up, 1.0, 0.0)))
        sign = np.where(rising, 1.0, np.where(falling, -1.0, 0.0))
        q = np.asarray(self.start) + A * level
        return q, A * sign * ds / Tm, A * sign * dds / Tm**2
