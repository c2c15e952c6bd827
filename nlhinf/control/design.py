"""What the controllers are designed from: :class:`Design` (weights' syntheses, bounds, rate; no plant data),
the Section 5 :class:`Bounds`, and the T that the nominal C multiplies in eq. (19) (:func:`coriolis_T`).

:func:`nlhinf.design.checked.make_design` builds a :class:`Design` for a scenario; :mod:`nlhinf.control.bounds`
computes its :class:`Bounds` over the uncertainty box.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .synthesis import Synthesis

__all__ = ["Bounds", "Design", "alpha_holds", "coriolis_T"]


def alpha_holds(alpha: float) -> bool:
    """Hypothesis 2 of Section 5.1: ``alpha = sup ||M^-1 Mhat - I|| < 1`` over the uncertainty box (xi of
    eq. (23) is bounded and the RNL PID can be designed). The one rule every reader of alpha applies."""
    return alpha < 1


@dataclass(frozen=True)
class Bounds:
    """Numerical bounds of Section 5 (units: rad/s^2, -, 1/(kg m^2), kg m^2, N m s, N m)."""

    Q_max: float
    alpha: float
    M_bar: float
    gamma_v: float
    gamma_d: float
    gamma_g: float
    #: Where alpha >= 1: the parameters that drive it, (name, alpha with it alone off nominal), largest first
    #: (:func:`nlhinf.control.bounds.alpha_drivers`).
    alpha_drivers: tuple[tuple[str, float], ...] = ()

    def as_dict(self) -> dict[str, float]:
        return {k: v for k, v in asdict(self).items() if k != "alpha_drivers"}


@dataclass(frozen=True)
class Design:
    """What the controllers are designed from: weights, bounds, rate. No plant data.

    Attributes
    ----------
    period : float
        Control period Ts, s.
    nlpid, nlpd : Synthesis
        Section 3 synthesis with and without the integral channel.
    home : ndarray, shape (n,)
        Home configuration, rad (where the linear PID's gains are frozen).
    bounds : Bounds
        Section 5 bounds for the RNL PID (computed over the box, or as given).
    epsilon : float
        Boundary layer of eqs. (25)/(30), in units of ``||w||``, ``w = layer_scale B'Px``.
    Phi : ndarray, shape (3n, 3n)
        Right-hand side of the Lyapunov equation for P(t).
    phi : str
        ``"qd"`` or ``"ed"``: the velocity in ``phi = gamma_v ||s||^2 + gamma_d ||s|| + gamma_g``.
    layer_scale : float
        1 (``w = B'Px``, eq. 25) or 2 (``w = B' dPsi/dx``, eq. 30 read literally).
    coriolis_in_integral : bool
        Whether K_I keeps its ``Mhat^-1 Chat T3`` part (eq. 19 does); False is
        an ablation that removes the Coriolis coupling of the integral channel only.
    robot : str
        The robot the design is for (its card's name; empty for a design made by hand), which with
        ``period`` ties the design to its scenario: the loop refuses another's (:meth:`belongs_to`).
    """

    period: float
    nlpid: Synthesis
    nlpd: Synthesis
    home: np.ndarray
    bounds: Bounds
    epsilon: float
    Phi: np.ndarray
    phi: str = "qd"
    layer_scale: float = 2.0
    coriolis_in_integral: bool = True
    robot: str = ""

    def belongs_to(self, scenario) -> str | None:
        """Why this design is not ``scenario``'s (another robot, joint count or control rate: one line), or None.

        The control rate has one owner once the design is made: a design of another rate would integrate
        its error at one period while the loop samples at another."""
        robot, timing = scenario.robot, scenario.timing
        if (self.robot and self.robot != robot.name) or len(self.home) != robot.n:
            return f"the design is for robot {self.robot or f'of {len(self.home)} joints'}, not {robot.name}"
        if self.period != timing.period:
            return f"the design is for {1.0 / self.period:g} Hz, not the scenario's {timing.control_rate:g} Hz"
        return None


def coriolis_T(synthesis: Synthesis, design: Design) -> np.ndarray:
    """The T that the nominal C multiplies in eq. (19), shape (n, 3n): ``T``, or ``[T1 T2 0]`` for the
    ablation without ``C T3 int e`` (``design.coriolis_in_integral`` False)."""
    T = synthesis.T.copy()
    if not design.coriolis_in_integral:
        T[:, 2 * T.shape[0] :] = 0.0
    return T
