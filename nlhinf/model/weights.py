"""The design weights of Section 2, ``W'W = [[Q, S], [S', R]]``: what a scenario asks the synthesis for.

A plain data type at the bottom of the package (scenarios hold it, the
synthesis of :mod:`nlhinf.control.synthesis` reads it).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import SynthesisError

__all__ = ["Weights"]


def _zeros(n: int) -> np.ndarray:
    return np.zeros((n, n))


@dataclass(frozen=True)
class Weights:
    """Blocks of ``W'W = [[Q, S], [S', R]]`` of Section 2, each of shape (n, n).

    ``Q = [[Q1, Q12, Q13], [Q12, Q2, Q23], [Q13, Q23, Q3]]`` weighs the error
    state ``x = [ed, e, int e]`` and ``S = [S1; S2; S3]`` its cross term with the
    control effort u; ``gamma`` is the attenuation level (``inf`` is allowed:
    the limit of large gamma).
    """

    Q1: np.ndarray
    Q2: np.ndarray
    Q3: np.ndarray
    R: np.ndarray
    Q12: np.ndarray | None = None
    Q13: np.ndarray | None = None
    Q23: np.ndarray | None = None
    S1: np.ndarray | None = None
    S2: np.ndarray | None = None
    S3: np.ndarray | None = None
    gamma: float = float("inf")
    n: int = field(init=False)

    def __post_init__(self) -> None:
        n = np.asarray(self.Q1).shape[0]
        object.__setattr__(self, "n", n)
        for name in ("Q1", "Q2", "Q3", "R", "Q12", "Q13", "Q23", "S1", "S2", "S3"):
            value = getattr(self, name)
            arr = _zeros(n) if value is None else np.array(value, dtype=float)
            if arr.shape != (n, n):
                raise SynthesisError(f"weight {name} has shape {arr.shape}, expected ({n}, {n})")
            if not np.all(np.isfinite(arr)):
                raise SynthesisError(f"weight {name} is not finite")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @classmethod
    def diagonal(cls, n: int, w1: float, w2: float, w3: float, wu: float, gamma: float = float("inf")) -> Weights:
        """The diagonal case (20): ``Q_i = w_i^2 I``, ``R = w_u^2 I``, no cross terms."""
        eye = np.eye(n)
        return cls(Q1=w1**2 * eye, Q2=w2**2 * eye, Q3=w3**2 * eye, R=wu**2 * eye, gamma=gamma)

    def without_integral(self) -> Weights:
        """The same weights with the integral channel removed (NL PD: eq. (19) with w3 = 0)."""
        z = _zeros(self.n)
        return replace(self, Q3=z, Q13=z, Q23=z, S3=z)

    @property
    def Q(self) -> np.ndarray:
        """The state weight, shape (3n, 3n)."""
        return np.block(
            [[self.Q1, self.Q12, self.Q13], [self.Q12.T, self.Q2, self.Q23], [self.Q13.T, self.Q23.T, self.Q3]]
        )

    @property
    def S(self) -> np.ndarray:
        """The state/effort cross weight, shape (3n, n)."""
        return np.vstack([self.S1, self.S2, self.S3])

    def as_diagonal(self) -> tuple[float, float, float, float] | None:
        """``(w1, w2, w3, wu)`` if these weights are of the form (20), else None."""
        n = self.n
        scal = []
        for block in (self.Q1, self.Q2, self.Q3, self.R):
            s = block[0, 0]
            if not np.array_equal(block, s * np.eye(n)) or s < 0:
                return None
            scal.append(float(np.sqrt(s)))
        if any(np.any(b) for b in (self.Q12, self.Q13, self.Q23, self.S1, self.S2, self.S3)):
            return None
        return tuple(scal)  # type: ignore[return-value]
