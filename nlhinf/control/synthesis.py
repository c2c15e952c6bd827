"""Nonlinear H-infinity PID gain synthesis: Sections 3 and 4 of the paper.

Two routes to the gains of the computed-torque law (19),
``tau = M(q) qdd_r + N(q, qd) - M(q) (K_D ed + K_P e + K_I int e)``:

1. :func:`diagonal_gains`, the closed form of the diagonal case (20) (a scalar
   or a per-joint diagonal R), independent of gamma;
2. :func:`synthesize`, the general algorithm of Section 3 (T1, T3 from their
   Riccati equations, then X, then T2) for any admissible weights, non-diagonal
   and cross weights included; :meth:`Synthesis.gains` then evaluates K(q, qd).

The Riccati equations are solved by completing the square (the unique symmetric
positive definite solution); an invertible T1 other than Eq. (12)'s ``rho I``
enters as ``T1^-1`` on the left of K; without integral weight the storage
function need only be semidefinite in the integral coordinate. The derivations
are in ``docs/design.md`` (Notes on the synthesis).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import SynthesisError
from ..model.weights import Weights

__all__ = ["Synthesis", "diagonal_gains", "synthesize"]

_SYM_TOL = 1e-9


def _is_sym(a: np.ndarray) -> bool:
    return bool(np.allclose(a, a.T, rtol=_SYM_TOL, atol=_SYM_TOL * max(1.0, np.abs(a).max())))


def _min_eig(a: np.ndarray) -> float:
    return float(np.linalg.eigvalsh(0.5 * (a + a.T)).min())


def _spd_sqrt(a: np.ndarray) -> np.ndarray:
    w, v = np.linalg.eigh(0.5 * (a + a.T))
    return (v * np.sqrt(np.clip(w, 0.0, None))) @ v.T


def _riccati(D: np.ndarray, Dinv: np.ndarray, Rinv: np.ndarray, S: np.ndarray, Q: np.ndarray, label: str) -> np.ndarray:
    """Symmetric solution T of ``-T'DT - S R^-1 T - T' R^-1 S' - S R^-1 S' + Q = 0`` (module notes)."""
    P = Dinv @ Rinv @ S.T
    Qt = Q - S @ Rinv @ S.T + S @ Rinv @ Dinv @ Rinv @ S.T
    if not _is_sym(Qt):
        raise SynthesisError(f"the Riccati equation for {label} has a non-symmetric constant term")
    scale = max(1.0, np.abs(Qt).max())
    if _min_eig(Qt) < -1e-12 * scale:
        raise SynthesisError(f"the Riccati equation for {label} has no real solution (its constant term is indefinite)")
    Dh = _spd_sqrt(D)
    Dh_inv = np.linalg.inv(Dh)
    W = Dh_inv @ _spd_sqrt(Dh @ Qt @ Dh) @ Dh_inv
    return W - P


@dataclass(frozen=True)
class Synthesis:
    """Result of the Section 3 algorithm and the constant parts of K(q, qd).

    Attributes
    ----------
    weights : Weights
    T1, T2, T3 : ndarray, shape (n, n)
        Blocks of ``T = [T1 T2 T3]`` in the error equation (13).
    X, Y, Z : ndarray, shape (n, n)
        Matrices of the storage function (17).
    """

    weights: Weights
    T1: np.ndarray
    T2: np.ndarray
    T3: np.ndarray
    X: np.ndarray
    Y: np.ndarray
    Z: np.ndarray

    @cached_property
    def T(self) -> np.ndarray:
        """``[T1 T2 T3]``, shape (n, 3n)."""
        return np.hstack([self.T1, self.T2, self.T3])

    def residual(self) -> np.ndarray:
        """Left-hand side of eq. (18), shape (3n, 3n); zero for a solution."""
        w, T, X, Y, Z = self.weights, self.T, self.X, self.Y, self.Z
        n = w.n
        O = np.zeros((n, n))
        core = np.block([[O, Y, X], [Y, 2 * X, Z + 2 * X], [X, Z + 2 * X, O]])
        ST = w.S.T + T
        g2 = 0.0 if np.isinf(w.gamma) else 1.0 / w.gamma**2
        return core + w.Q + g2 * T.T @ T - ST.T @ np.linalg.solve(w.R, ST)

    # ----------------------------------------------------------- gain parts
    @cached_property
    def T1_inv(self) -> np.ndarray:
        """``T1^-1``, shape (n, n)."""
        return np.linalg.inv(self.T1)

    @cached_property
    def K0(self) -> np.ndarray:
        """Configuration-independent part ``T1^-1 [T2 T3 0]`` of K, shape (n, 3n)."""
        n = self.weights.n
        return self.T1_inv @ np.hstack([self.T2, self.T3, np.zeros((n, n))])

    @cached_property
    def H(self) -> np.ndarray:
        """``R^-1 (S' + T)``, shape (n, 3n): the H-infinity control effort u* = -H x."""
        return np.linalg.solve(self.weights.R, self.weights.S.T + self.T)

    def gains(self, M: np.ndarray, C: np.ndarray, T_c: np.ndarray | None = None) -> np.ndarray:
        """``K = [K_D K_P K_I]`` of eq. (19) at one state, shape (n, 3n).

        ``T``, ``T1_inv``, ``K0`` and ``H`` are constant and computed once per
        synthesis, so this is cheap enough for every control step.

        Parameters
        ----------
        M : ndarray, shape (n, n)
            Nominal inertia matrix at q, kg m^2.
        C : ndarray, shape (n, n)
            Nominal Christoffel matrix at (q, qd), N m s.
        T_c : ndarray, shape (n, 3n), optional
            The T that C multiplies (default ``T``; an ablation may drop a block of it).
        """
        return self.K0 + self.T1_inv @ np.linalg.solve(M, C @ (self.T if T_c is None else T_c) + self.H)


def synthesize(weights: Weights) -> Synthesis:
    """Run the algorithm of Section 3 and check the theorem's conditions.

    Raises
    ------
    SynthesisError
        If the weights are not admissible: ``W'W`` not positive semidefinite,
        R or Q1 not positive definite, ``gamma <= sqrt(sigma_max(R))``, a
        Riccati equation without a real solution, X, Y or Z not symmetric, or
        the storage function (17) not positive definite. The message says which.
    """
    w = weights
    n = w.n
    for name in ("Q1", "Q2", "Q3", "R", "Q12", "Q13", "Q23"):
        if name in ("Q1", "Q2", "Q3", "R") and not _is_sym(getattr(w, name)):
            raise SynthesisError(f"weight {name} is not symmetric")
    if _min_eig(w.R) <= 0:
        raise SynthesisError("weight R is not positive definite")
    if _min_eig(w.Q1) <= 0:
        raise SynthesisError("weight Q1 is not positive definite (T1 would be singular)")
    WW = np.block([[w.Q, w.S], [w.S.T, w.R]])
    if _min_eig(WW) < -1e-12 * max(1.0, np.abs(WW).max()):
        raise SynthesisError("the weight W'W = [[Q, S], [S', R]] is not positive semidefinite")
    sigma_max = float(np.linalg.eigvalsh(w.R).max())
    if not (w.gamma > 0 and w.gamma**2 > sigma_max):
        raise SynthesisError(
            f"gamma = {w.gamma:g} is too small: it must exceed sqrt(sigma_max(R)) = {np.sqrt(sigma_max):g}"
        )

    Rinv = np.linalg.inv(w.R)
    g2 = 0.0 if np.isinf(w.gamma) else 1.0 / w.gamma**2
    D = Rinv - g2 * np.eye(n)
    Dinv = np.linalg.inv(D)

    T1 = _riccati(D, Dinv, Rinv, w.S1, w.Q1, "T1")
    T3 = _riccati(D, Dinv, Rinv, w.S3, w.Q3, "T3")
    # Step 2; (I/g^2 - R^-1) = -D
    X = T1.T @ D @ T3 + w.S1 @ Rinv @ T3 + T1.T @ Rinv @ w.S3.T + w.S1 @ Rinv @ w.S3.T - w.Q13
    if not _is_sym(X):
        raise SynthesisError("X is not symmetric: these cross weights admit no storage function of the form (17)")
    X = 0.5 * (X + X.T)
    T2 = _riccati(D, Dinv, Rinv, w.S2, w.Q2 + 2 * X, "T2")
    # Y and Z from the (1,2) and (2,3) blocks of eq. (18)
    Y = T1.T @ D @ T2 + w.S1 @ Rinv @ T2 + T1.T @ Rinv @ w.S2.T + w.S1 @ Rinv @ w.S2.T - w.Q12
    Z = T2.T @ D @ T3 + w.S2 @ Rinv @ T3 + T2.T @ Rinv @ w.S3.T + w.S2 @ Rinv @ w.S3.T - w.Q23 - 2 * X
    for name, mat in (("Y", Y), ("Z", Z)):
        if not _is_sym(mat):
            raise SynthesisError(f"{name} is not symmetric: these weights admit no storage function of the form (17)")
    Y, Z = 0.5 * (Y + Y.T), 0.5 * (Z + Z.T)
    if _min_eig(Y) <= 0:
        raise SynthesisError("Y is not positive definite: the storage function (17) is not positive")
    schur = Z - X @ np.linalg.solve(Y, X) + 2 * X
    has_integral = bool(np.any(w.Q3) or np.any(w.Q13) or np.any(w.Q23) or np.any(w.S3))
    smin = _min_eig(schur)
    scale = max(1.0, np.abs(schur).max())
    if (has_integral and smin <= 1e-12 * scale) or smin < -1e-9 * scale:
        raise SynthesisError("Z - X Y^-1 X + 2X is not positive definite: the storage function (17) is not positive")
    return Synthesis(w, T1, T2, T3, X, Y, Z)


def diagonal_gains(
    M: np.ndarray, C: np.ndarray, w1: float, w2: float, w3: float, wu: float | np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closed-form gains of the diagonal case (20), independent of gamma.

    Parameters
    ----------
    M, C : ndarray, shape (n, n)
        Inertia and Christoffel matrices at the current state.
    w1, w2, w3 : float
        Weights on ed, e, int e (``w3 = 0`` gives the NL PD).
    wu : float or ndarray, shape (n,)
        Weight on u: ``R = wu^2 I``, or ``R = diag(wu^2)`` per joint. Then ``T_i`` are diagonal,
        ``T1^-1 T2 = a I`` still, and ``G = R^-1/2 M^-1 (C + R^-1) R^1/2``.

    Returns
    -------
    K_D, K_P, K_I : ndarray, shape (n, n)
    """
    n = M.shape[0]
    eye = np.eye(n)
    a = np.sqrt(w2**2 + 2 * w1 * w3) / w1
    b = w3 / w1
    if np.ndim(wu) == 0:
        G = np.linalg.solve(M, C + eye / wu**2)
    else:
        wu = np.asarray(wu, dtype=float)
        G = (np.linalg.solve(M, C + np.diag(1.0 / wu**2)) * wu[None, :]) / wu[:, None]
    return a * eye + G, b * eye + a * G, b * G
