"""A controller that is not from the paper, benchmarked through the plugin path: Slotine and Li's
passivity-based tracking controller (J.-J. E. Slotine, W. Li, Applied Nonlinear Control, 1991, sec. 9.3).

With the sliding variable ``s = ed + Lambda e``, the reference velocity
``v = qd_r - Lambda e`` and acceleration ``a = qdd_r - Lambda ed``,

    tau = Mhat(q) a + Chat(q, qd) v + Dhat v + Ghat(q) - K_D s,

on the controller's nominal model (Christoffel C, so that Mdot - 2C is skew
and the closed loop is passive). It has no integral action: a persistent
torque d leaves ``s = K_D^-1 d`` and ``e = s / lambda`` on the nominal plant.

Gains: ``Lambda = LAMBDA I`` and ``K_D = KD_RATE diag(Mhat(home))``, so that
every joint's velocity loop has the rate KD_RATE whatever the robot (the
RM-10's reflected inertias differ by orders of magnitude from the 2-link's);
100 per second is a tenth of a 1 kHz control rate.

Run it: ``python -m nlhinf run two_link --controller benchmarks/controllers/slotine_li.py:SlotineLi``
or ``python -m nlhinf compare two_link --controllers pid,nlpid,benchmarks/controllers/slotine_li.py:SlotineLi``.
"""

from __future__ import annotations

import numpy as np

from nlhinf import Controller, Design, NominalModel


class SlotineLi(Controller):
    """Passivity-based computed torque of Slotine and Li (module docstring)."""

    name = "slotine_li"
    label = "Slotine–Li"
    LAMBDA = 10.0  # 1/s
    KD_RATE = 100.0  # 1/s

    def __init__(self, model: NominalModel, design: Design) -> None:
        n = model.n
        self.model, self.design, self.n = model, design, n
        model.update(design.home, np.zeros(n))
        self.K_D = self.KD_RATE * np.diag(np.diag(model.M))
        self.tau = np.zeros(n)
        self.robust_norm = 0.0
        self._s, self._v, self._a, self._cv, self._g = (np.zeros(n) for _ in range(5))

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        m, lam = self.model, self.LAMBDA
        m.update(q, qd)
        e, ed = q - q_r, qd - qd_r
        np.add(ed, lam * e, out=self._s)
        np.subtract(qd_r, lam * e, out=self._v)
        np.subtract(qdd_r, lam * ed, out=self._a)
        m.coriolis_product(self._v, self._cv)
        m.gravity(self._g)
        np.dot(m.M, self._a, out=self.tau)
        self.tau += self._cv + m.damping * self._v + self._g - self.K_D @ self._s
        return self.tau
