"""The nominal model at the states where a design freezes the gains: :class:`FrozenTerms`, what every built-in's
gain reads (``frozen_gain(design, terms)``), and :func:`frozen_terms`, which evaluates them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.dynamics import NominalModel
from .design import Design

__all__ = ["FrozenTerms", "frozen_terms"]


@dataclass(frozen=True)
class FrozenTerms:
    """The nominal model at b states where the design freezes the gains: what every built-in's gain reads.

    Attributes
    ----------
    q, qd : ndarray, shape (b, n)
        rad, rad/s, the states.
    M : ndarray, shape (b, n, n)
        Nominal inertia M(q), kg m^2.
    C : ndarray, shape (b, n, n)
        Nominal Christoffel matrix C(q, qd), N m s.
    N : ndarray, shape (b, n)
        Nominal ``N(q, qd)``, N m.
    M_home : ndarray, shape (n, n)
        Nominal inertia at the design's home configuration (where the linear PID's gains are frozen), kg m^2.
    """

    q: np.ndarray
    qd: np.ndarray
    M: np.ndarray
    C: np.ndarray
    N: np.ndarray
    M_home: np.ndarray


def frozen_terms(nominal: NominalModel, design: Design, q: np.ndarray, qd: np.ndarray) -> FrozenTerms:
    """:class:`FrozenTerms` of ``nominal`` at the states ``q, qd`` (b, n), each evaluated as a controller's
    model does at a control step (:meth:`~nlhinf.model.dynamics.RigidBodyDynamics.update`, then
    :meth:`~nlhinf.model.dynamics.RigidBodyDynamics.coriolis_matrix`)."""
    q, qd = np.atleast_2d(q), np.atleast_2d(qd)
    b, n = q.shape
    M, C, N = np.empty((b, n, n)), np.empty((b, n, n)), np.empty((b, n))
    for i in range(b):  # design time, not the per-period path: the single model, state by state
        nominal.update(q[i], qd[i])
        M[i], N[i] = nominal.M, nominal.N
        nominal.coriolis_matrix(C[i])
    nominal.update(design.home, np.zeros(n))
    return FrozenTerms(q, qd, M, C, N, nominal.M.copy())
