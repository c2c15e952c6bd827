"""The four controllers: computed torque with an external (N)L PID, eqs. (19)-(30).

All four share the computed-torque structure

    tau = Mhat(q) v + Nhat(q, qd),      v = qdd_r - K x (+ Delta v),

with the error state ``x = [ed, e, int e]`` (eq. 10), ``e = q - q_r``, the
nominal model's Mhat and Nhat (:class:`~nlhinf.dynamics.NominalModel`, never
the plant), and K = [K_D K_P K_I]:

``pid``     linear PID: K constant, the NL PID gains frozen on the nominal
            model at the home configuration with zero velocity (C = 0), i.e.
            the same design weights;
``nlpd``    NL PD of ref. 11: eq. (19) with w3 = 0 (the weights' integral
            channel removed), K(q, qd);
``nlpid``   NL PID: eq. (19), K(q, qd);
``rnlpid``  RNL PID: NL PID plus the saturation-function term Delta v of
            Section 5.2, eqs. (23), (26)-(30).

The integral of e is kept by the controller at its own rate (forward Euler
over the control period: the sample used at step k is the sum up to k - 1).

Adding a controller means subclassing :class:`Controller` with a ``name`` and
decorating it with :func:`register`; the command line reads its choices from
:data:`CONTROLLERS`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import mujoco
import numpy as np
import scipy.linalg as sla
from scipy.linalg import lapack

from .bounds import Bounds, compute_bounds
from .dynamics import NominalModel
from .scenarios import Scenario
from .synthesis import Synthesis, synthesize

__all__ = ["CONTROLLERS", "Controller", "Design", "DesignError", "make_design", "register"]

CONTROLLERS: dict[str, type[Controller]] = {}


def register(cls: type[Controller]) -> type[Controller]:
    """Class decorator adding a controller to :data:`CONTROLLERS` under ``cls.name``."""
    CONTROLLERS[cls.name] = cls
    return cls


class DesignError(ValueError):
    """A controller that cannot be designed for a scenario; the message says why."""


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


def _no_sort(wr: float, wi: float) -> None:
    return None


def solve_lyapunov(Abar: np.ndarray, Phi: np.ndarray) -> np.ndarray:
    """P with ``Abar' P + P Abar + Phi = 0`` (Bartels-Stewart with LAPACK's dgees and dtrsyl).

    Equivalent to ``scipy.linalg.solve_continuous_lyapunov(Abar.T, -Phi)``
    without its input validation, which costs more than the solve itself at
    the RNL PID's sizes (3n = 6 or 18) and runs every control step.
    """
    t, _, _, _, z, _, info = lapack.dgees(_no_sort, Abar, compute_v=1, sort_t=0)
    if info != 0:
        return sla.solve_continuous_lyapunov(Abar.T, -Phi)
    y, scale, info = lapack.dtrsyl(t, t, z.T @ Phi @ z, trana="T", tranb="N", isgn=1)
    if info < 0:
        return sla.solve_continuous_lyapunov(Abar.T, -Phi)
    return (z @ y @ z.T) * (-1.0 / scale)


def make_design(scenario: Scenario, *, bounds: Bounds | None = None) -> Design:
    """Synthesise the gains and compute the bounds of ``scenario`` from its nominal model.

    Raises
    ------
    nlhinf.synthesis.SynthesisError
        If the weights are not admissible.
    """
    robot = scenario.robot
    nominal = NominalModel.from_robot(robot, viscous_friction=scenario.viscous_friction_known)
    rob = scenario.robust
    if bounds is None:
        bounds = Bounds(**rob.bounds) if rob.bounds is not None else compute_bounds(scenario, nominal)
    model = nominal.model
    home = model.key_qpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, robot.home)].copy()
    return Design(
        period=scenario.period,
        nlpid=synthesize(scenario.weights),
        nlpd=synthesize(scenario.weights.without_integral()),
        home=home,
        bounds=bounds,
        epsilon=rob.epsilon,
        Phi=rob.Phi,
        phi=rob.phi,
        layer_scale=rob.layer_scale,
        coriolis_in_integral=scenario.coriolis_in_integral,
    )


class Controller:
    """Computed torque with an external PID; subclasses choose K and Delta v.

    Parameters
    ----------
    model : NominalModel
        The controller's own model (updated in place every step).
    design : Design

    Notes
    -----
    :meth:`compute` is called once per control period with the measured state
    and the reference; it returns the torque, shape (n,), N m, in a buffer that
    the next call overwrites. Per-step work uses preallocated buffers.
    """

    name: ClassVar[str]
    label: ClassVar[str]
    synthesis_attr: ClassVar[str] = "nlpid"
    #: The scenario tables of :data:`nlhinf.scenarios.CONTROLLER_TABLES` this controller reads.
    reads: ClassVar[frozenset[str]] = frozenset()

    @classmethod
    def undesignable(cls, design: Design) -> str | None:
        """Why this controller cannot be built from ``design``, or None if it can."""
        return None

    def __init__(self, model: NominalModel, design: Design) -> None:
        reason = self.undesignable(design)
        if reason is not None:
            raise DesignError(f"{self.name}: {reason}")
        n = model.n
        self.model = model
        self.design = design
        self.n = n
        syn: Synthesis = getattr(design, self.synthesis_attr)
        self.synthesis = syn
        # The T that the nominal C multiplies in eq. (19): T, or [T1 T2 0] for the ablation without C T3 int e.
        self.T = syn.T.copy()
        if not design.coriolis_in_integral:
            self.T[:, 2 * n :] = 0.0
        self.H = syn.H.copy()
        self.K0 = syn.K0.copy()
        T1 = syn.T1
        rho = T1[0, 0]
        # T1 = rho I in the diagonal case: M T1^-1 M^-1 = I / rho, no solve needed.
        self._rho = float(rho) if np.array_equal(T1, rho * np.eye(n)) else None
        self.T1_inv = syn.T1_inv.copy()
        self.x = np.zeros(3 * n)
        self.tau = np.zeros(n)
        self._v = np.zeros(n)
        self._w = np.zeros(n)
        self._y = np.zeros(n)
        self.robust_norm = 0.0
        self.reset()

    def reset(self) -> None:
        """Zero the integral state."""
        self.x[:] = 0.0
        self.robust_norm = 0.0

    def _error(self, q: np.ndarray, qd: np.ndarray, q_r: np.ndarray, qd_r: np.ndarray) -> None:
        n = self.n
        np.subtract(qd, qd_r, out=self.x[:n])
        np.subtract(q, q_r, out=self.x[n : 2 * n])

    def _integrate(self) -> None:
        n = self.n
        self.x[2 * n :] += self.design.period * self.x[n : 2 * n]

    def compute(
        self, q: np.ndarray, qd: np.ndarray, q_r: np.ndarray, qd_r: np.ndarray, qdd_r: np.ndarray
    ) -> np.ndarray:
        """Torque for the measured ``q, qd`` and the reference at this sample, each shape (n,)."""
        self._error(q, qd, q_r, qd_r)
        self.model.update(q, qd)
        self._torque(qdd_r)
        self._integrate()
        return self.tau

    def linear_gain(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Feedback gain of ``v = qdd_r - K_eff x`` near ``x = 0`` at the state ``(q, qd)``, shape (n, 3n).

        Used by the sampled-data stability check (:mod:`nlhinf.stability`),
        with the gains frozen at that state.
        """
        self.model.update(q, qd)
        return self.synthesis.gains(self.model.M, self.model.coriolis_matrix(), self.T)

    def _torque(self, qdd_r: np.ndarray) -> None:
        """State-dependent gains: tau = M (qdd_r - K0 x) - M T1^-1 M^-1 (C T x + H x) + N."""
        m, x = self.model, self.x
        np.dot(self.K0, x, out=self._v)
        np.subtract(qdd_r, self._v, out=self._v)
        np.dot(m.M, self._v, out=self.tau)
        np.dot(self.T, x, out=self._w)
        m.coriolis_product(self._w, self._y)
        self._y += np.dot(self.H, x, out=self._w)
        if self._rho is not None:
            self._y /= self._rho
        else:
            self._y[:] = m.M @ (self.T1_inv @ np.linalg.solve(m.M, self._y))
        self.tau -= self._y
        self.tau += m.N


@register
class LinearPID(Controller):
    """Computed torque with a linear PID of constant gains.

    K is the NL PID's K(q, qd) evaluated once on the nominal model at the home
    configuration with zero velocity, so C = 0: the same design weights with
    the state dependence removed.
    """

    name = "pid"
    label = "linear PID"

    def __init__(self, model: NominalModel, design: Design) -> None:
        super().__init__(model, design)
        model.update(design.home, np.zeros(self.n))
        self.K = self.synthesis.gains(model.M.copy(), np.zeros((self.n, self.n)))

    def linear_gain(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return self.K

    def _torque(self, qdd_r: np.ndarray) -> None:
        np.dot(self.K, self.x, out=self._v)
        np.subtract(qdd_r, self._v, out=self._v)
        np.dot(self.model.M, self._v, out=self.tau)
        self.tau += self.model.N


@register
class NLPD(Controller):
    """NL PD of Feng and Postlethwaite (ref. 11): eq. (19) with w3 = 0."""

    name = "nlpd"
    label = "NL PD"
    synthesis_attr = "nlpd"


@register
class NLPID(Controller):
    """NL PID: eq. (19) with the state-dependent gains of Section 4."""

    name = "nlpid"
    label = "NL PID"
    reads = frozenset({"controller"})


@register
class RNLPID(Controller):
    """RNL PID: NL PID plus the robust term Delta v of Section 5.2.

    ``v = qdd_r - K(q, qd) x + Delta v`` (26) with, at every control step,
    ``Abar = A - B K(q, qd)`` (28), P solving ``Abar' P + P Abar + Phi = 0``,
    ``Psi = x' P x``, ``xi`` from eq. (23) with
    ``phi = gamma_v ||s||^2 + gamma_d ||s|| + gamma_g`` (s = qd or ed, the
    design's ``phi``; see :mod:`nlhinf.bounds` for why qd is the bound), and,
    with ``w = c B'Px`` (c = ``layer_scale``: 1 for eq. (25), 2 for
    ``B' dPsi/dx`` of eq. (30)),

        Delta v = -xi w / ||w||   if ||w|| >= epsilon,
        Delta v = -xi w / epsilon otherwise.

    Eq. (30) as printed normalises the first branch by ``||dPsi/dx||`` and
    drops ``B'`` in the second; both are typos against eq. (25) and the proof
    that follows it (Delta v must be opposite to ``B' dPsi/dx`` with modulus
    xi), so both branches use w here. The direction of Delta v is the same
    for either c; c only sets where the linear branch begins and its gain.
    """

    name = "rnlpid"
    label = "RNL PID"
    reads = frozenset({"controller", "robust"})

    @classmethod
    def undesignable(cls, design: Design) -> str | None:
        a = design.bounds.alpha
        if not a < 1:
            return (
                f"alpha = sup ||M^-1 Mhat - I|| = {a:.4g} >= 1 over the uncertainty box: hypothesis 2 of "
                "Section 5.1 fails and xi of eq. (23) is unbounded (narrow uncertainty.bound_parameters)"
            )
        return None

    def __init__(self, model: NominalModel, design: Design) -> None:
        super().__init__(model, design)
        n = self.n
        b = design.bounds
        self._C = np.zeros((n, n))
        self._K = np.zeros((n, 3 * n))
        self._Abar = np.zeros((3 * n, 3 * n))
        self._Abar[n : 2 * n, 0:n] = np.eye(n)
        self._Abar[2 * n :, n : 2 * n] = np.eye(n)
        self._Phi = np.asarray(design.Phi, dtype=float)
        self._xi_den = 1.0 / (1.0 - b.alpha)

    def _lyapunov(self) -> np.ndarray:
        """K(q, qd) into ``self._K`` and P of ``Abar' P + P Abar + Phi = 0``, at the last update."""
        n, m = self.n, self.model
        m.coriolis_matrix(self._C)
        K = self._K
        K[:] = self.synthesis.gains(m.M, self._C, self.T)
        self._Abar[:n, :] = -K
        return solve_lyapunov(self._Abar, self._Phi)

    def _xi(self, x: np.ndarray) -> float:
        """xi(x, t) of eq. (23) at the last update."""
        b = self.design.bounds
        s = float(np.linalg.norm(self.model.qd if self.design.phi == "qd" else x[: self.n]))
        phi = b.gamma_v * s**2 + b.gamma_d * s + b.gamma_g
        return self._xi_den * (b.alpha * b.Q_max + b.alpha * self._K_norm() * np.linalg.norm(x) + b.M_bar * phi)

    def _K_norm(self) -> float:
        # ||K||_2 from the n x n Gram matrix: cheaper than an SVD of the n x 3n K
        return float(np.sqrt(np.linalg.eigvalsh(self._K @ self._K.T)[-1]))

    def boundary_layer_gain(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """K plus the gain ``(xi / epsilon) c B'P`` of the linear branch at x = 0, shape (n, 3n)."""
        n = self.n
        self.model.update(q, qd)
        P = self._lyapunov()
        return self._K + (self._xi(np.zeros(3 * n)) / self.design.epsilon) * self.design.layer_scale * P[:n, :]

    def relay_growth(self, q: np.ndarray, qd: np.ndarray) -> float:
        """Per-sample growth of the robust term when it chatters as a relay, at ``(q, qd)``.

        Outside the boundary layer ``||Delta v|| = xi``, and a held Delta v moves
        ed by about ``Ts xi`` in one period; eq. (23) feeds ``||x||`` back into
        xi with the gain ``alpha ||K|| / (1 - alpha)``. The relay's amplitude
        therefore grows from sample to sample by about ``Ts alpha ||K|| /
        (1 - alpha)`` (times ``||M^-1 Mhat||`` on the plant): at or above one it
        runs away, whatever epsilon.
        """
        self.model.update(q, qd)
        self._lyapunov()
        b = self.design.bounds
        return self.design.period * b.alpha * self._K_norm() * self._xi_den

    def _torque(self, qdd_r: np.ndarray) -> None:
        n, m, x = self.n, self.model, self.x
        P = self._lyapunov()
        K = self._K
        w = self.design.layer_scale * (P[:n, :] @ x)
        xi = self._xi(x)
        wn = float(np.linalg.norm(w))
        scale = -xi / (wn if wn >= self.design.epsilon else self.design.epsilon)
        np.multiply(w, scale, out=self._w)  # Delta v
        self.robust_norm = float(np.linalg.norm(self._w))
        np.dot(K, x, out=self._v)
        np.subtract(qdd_r, self._v, out=self._v)
        self._v += self._w
        np.dot(m.M, self._v, out=self.tau)
        self.tau += m.N
