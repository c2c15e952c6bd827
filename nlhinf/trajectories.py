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
