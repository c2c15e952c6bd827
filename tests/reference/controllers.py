"""The four control laws of the paper for one run, as the paper writes them (the oracle's; no speed tricks).

    tau = Mhat(q) v + Nhat(q, qd),   v = qdd_r - K x (+ Delta v),   x = [ed, e, int e]     (19), (26)

with ``K = K(q, qd)`` of Section 4 evaluated in full at every step
(:meth:`nlhinf.control.synthesis.Synthesis.gains`, the synthesis being the
design, not the law), the linear PID's K frozen at home with C = 0, the NL PD
with the weights' integral channel removed, and the RNL PID's Delta v of eqs.
(23), (25)-(30) with P from SciPy's Lyapunov solver. The integral is forward
Euler at the control rate: the sample used at step k sums e up to k - 1.

The core computes the same laws in another arrangement (the gains never
formed as a matrix, the Lyapunov equation solved as a reduced linear system,
products stacked over runs): the two agree up to rounding, which
``tests/loop/test_batch.py`` bounds.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from nlhinf.control.controllers import Design
from nlhinf.model.dynamics import NominalModel

BUILTIN = ("pid", "nlpd", "nlpid", "rnlpid")


class ReferenceLaw:
    """One run of the built-in law ``name`` on its own nominal model: ``compute`` as the controller protocol."""

    def __init__(self, name: str, model: NominalModel, design: Design) -> None:
        if name not in BUILTIN:
            raise KeyError(name)
        n = model.n
        self.name, self.model, self.design, self.n = name, model, design, n
        self.synthesis = design.nlpd if name == "nlpd" else design.nlpid
        # the T that C multiplies in eq. (19); the ablation without C T3 int e drops its last block
        self.T = self.synthesis.T.copy()
        if not design.coriolis_in_integral:
            self.T[:, 2 * n :] = 0.0
        self.z = np.zeros(n)  # int e
        self.robust_norm = 0.0
        if name == "pid":
            model.update(design.home, np.zeros(n))
            self.K_home = self.synthesis.gains(model.M.copy(), np.zeros((n, n)))

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        e, ed = q - q_r, qd - qd_r
        x = np.concatenate([ed, e, self.z])
        m = self.model
        m.update(q, qd)
        K = self.K_home if self.name == "pid" else self.synthesis.gains(m.M, m.coriolis_matrix(), self.T)
        v = qdd_r - K @ x
        if self.name == "rnlpid":
            v = v + self.delta_v(x, K, qd)
        tau = m.M @ v + m.N
        self.z = self.z + self.design.period * e
        return tau

    def delta_v(self, x, K, qd):
        """Delta v of eqs. (23), (25)-(30) (see nlhinf.control.controllers.RNLPID for the reading of eq. 30)."""
        n, d, b = self.n, self.design, self.design.bounds
        Abar = np.zeros((3 * n, 3 * n))  # (28): Abar = A - B K on x = (ed, e, int e)
        Abar[:n] = -K
        Abar[n : 2 * n, :n] = Abar[2 * n :, n : 2 * n] = np.eye(n)
        P = sla.solve_continuous_lyapunov(Abar.T, -np.asarray(d.Phi, dtype=float))  # Abar' P + P Abar = -Phi
        w = d.layer_scale * (P[:n] @ x)  # c B'P x
        s = np.linalg.norm(qd if d.phi == "qd" else x[:n])
        phi = b.gamma_v * s**2 + b.gamma_d * s + b.gamma_g
        xi = (b.alpha * b.Q_max + b.alpha * np.linalg.norm(K, 2) * np.linalg.norm(x) + b.M_bar * phi) / (1 - b.alpha)
        wn = np.linalg.norm(w)
        dv = -xi * w / (wn if wn >= d.epsilon else d.epsilon)
        self.robust_norm = float(np.linalg.norm(dv))
        return dv
