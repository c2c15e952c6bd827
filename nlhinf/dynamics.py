"""Rigid-body dynamics of a hinge chain from a MuJoCo model: eqs. (6)-(9).

The manipulator equation of the paper is

    M(q) qdd + C(q, qd) qd + F(qd) + G(q) = tau + tau_d          (6)

with C in the Christoffel form ``C = 1/2 Mdot + calN`` of eqs. (7)-(9), for
which ``Mdot - 2 C`` is skew-symmetric. MuJoCo gives M (``mj_fullM``; it
includes the joint ``armature``, i.e. reflected rotor inertia) and the bias
force ``c(q, v) + G(q)`` (``mj_rne`` with ``flg_acc = 0``), but not the matrix C.

C comes from polarising the bias force. The velocity-product term
``c(q, v) = sum_jk Gamma_ijk v_j v_k`` is a quadratic form in v whose symmetric
coefficients Gamma_ijk (Christoffel symbols of the first kind, symmetric in
j, k) are unique, and the Christoffel C is ``C_ij = sum_k Gamma_ijk qd_k``.
Hence, exactly up to rounding,

    C(q, qd) w = b(qd, w) = 1/4 [c(q, qd + w) - c(q, qd - w)],

and gravity cancels in the difference. Column j of C is ``b(qd, e_j)``. This
works for any chain of hinges, needs no derivative of M and no finite
differences, and costs two RNE passes per product.

:class:`NominalModel` is the controller's model. It is compiled from the
nominal MJCF and owns its own ``MjData``; the simulated plant is a different
object (:class:`nlhinf.plant.Plant`).
"""

from __future__ import annotations

import mujoco
import numpy as np

from .robots import ModelError, Robot

__all__ = ["NominalModel", "RigidBodyDynamics"]


class RigidBodyDynamics:
    """M, C, G and N of a compiled MuJoCo hinge chain, evaluated with MuJoCo.

    Parameters
    ----------
    robot : Robot
        The robot card (joint order and names).
    model : mujoco.MjModel
        Compiled model. Every degree of freedom must be a hinge and
        the card's joints must be in MuJoCo's dof order.
    viscous_friction : bool
        Whether the model's joint damping is part of N(q, qd) (``F(qd) = D qd``).
        Coulomb friction (``frictionloss``) is never modelled: a controller
        does not know it.

    Notes
    -----
    Call :meth:`update` with the measured state once per control period; the
    accessors then return views into preallocated buffers (do not keep them
    across updates). ``n`` is the number of joints; units are rad, rad/s and
    N m throughout.
    """

    def __init__(self, robot: Robot, model: mujoco.MjModel, *, viscous_friction: bool = True) -> None:
        n = robot.n
        if model.nv != n or model.nq != n:
            raise ModelError(f"robot {robot.name}: the model has {model.nv} dofs, the card {n} joints")
        for i, name in enumerate(robot.joints):
            jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            if jid != i or model.jnt_type[jid] != mujoco.mjtJoint.mjJNT_HINGE:
                raise ModelError(f"robot {robot.name}: joint {name!r} is not hinge number {i}")
        self.robot = robot
        self.model = model
        self.data = mujoco.MjData(model)
        self.n = n
        self.damping = model.dof_damping.copy() if viscous_friction else np.zeros(n)
        self._M = np.zeros((n, n))
        self._bias = np.zeros(n)
        self._N = np.zeros(n)
        self._rne = np.zeros(n)
        self._rne2 = np.zeros(n)
        self._qd = np.zeros(n)
        self._v = np.zeros(n)

    # ------------------------------------------------------------------ state
    def update(self, q: np.ndarray, qd: np.ndarray) -> None:
        """Evaluate M(q) and N(q, qd) at the state ``q, qd`` of shape (n,)."""
        m, d = self.model, self.data
        d.qpos[:] = q
        d.qvel[:] = qd
        self._qd[:] = qd
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_crb(m, d)
        mujoco.mj_fullM(m, d, self._M)
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 0, self._bias)
        np.multiply(self.damping, qd, out=self._N)
        self._N += self._bias

    @property
    def M(self) -> np.ndarray:
        """Inertia matrix M(q), shape (n, n), kg m^2, at the last update."""
        return self._M

    @property
    def qd(self) -> np.ndarray:
        """Joint velocity of the last update, shape (n,), rad/s."""
        return self._qd

    @property
    def N(self) -> np.ndarray:
        """``N(q, qd) = C qd + F(qd) + G(q)``, shape (n,), N m, at the last update."""
        return self._N

    # ------------------------------------------------------ velocity products
    def _c(self, v: np.ndarray, out: np.ndarray) -> None:
        # bias at velocity v for the configuration of the last update (gravity included)
        self.data.qvel[:] = v
        mujoco.mj_comVel(self.model, self.data)
        mujoco.mj_rne(self.model, self.data, 0, out)

    def coriolis_product(self, w: np.ndarray, out: np.ndarray) -> np.ndarray:
        """``C(q, qd) w`` for the last updated state, by polarisation (module docstring).

        Parameters
        ----------
        w : ndarray, shape (n,)
        out : ndarray, shape (n,)
            Written in place and returned.
        """
        np.add(self._qd, w, out=self._v)
        self._c(self._v, self._rne)
        np.subtract(self._qd, w, out=self._v)
        self._c(self._v, self._rne2)
        np.subtract(self._rne, self._rne2, out=out)
        out *= 0.25
        self.data.qvel[:] = self._qd
        return out

    def coriolis_matrix(self, out: np.ndarray | None = None) -> np.ndarray:
        """The Christoffel matrix C(q, qd) of eq. (7), shape (n, n), N m s, at the last update."""
        n = self.n
        if out is None:
            out = np.empty((n, n))
        e = np.zeros(n)
        # Polarise with a unit direction scaled to the velocity so both
        # evaluations stay at the magnitude of qd (keeps rounding relative).
        s = max(1.0, float(np.abs(self._qd).max()))
        for j in range(n):  # n RNE pairs; used where the full matrix is needed
            e[j] = s
            self._c(self._qd + e, self._rne)
            self._c(self._qd - e, self._rne2)
            out[:, j] = (self._rne - self._rne2) / (4.0 * s)
            e[j] = 0.0
        self.data.qvel[:] = self._qd
        return out

    # ------------------------------------------------------------ stacked states
    def evaluate_stack(
        self,
        q: np.ndarray,
        qd: np.ndarray,
        M: np.ndarray,
        N: np.ndarray,
        *,
        w: np.ndarray | None = None,
        Cw: np.ndarray | None = None,
        C: np.ndarray | None = None,
    ) -> None:
        """M, N (and C w, or C) at ``b`` states at once, for the batched loop (:mod:`nlhinf.batch`).

        Row i gives what :meth:`update` at ``(q[i], qd[i])`` followed by
        :meth:`coriolis_product` of ``w[i]`` (or :meth:`coriolis_matrix`)
        gives, with the same floating-point operations, so to the bit. MuJoCo
        evaluates one state at a time, so the rows are a loop of MuJoCo calls;
        everything around them is one numpy operation for all rows. The
        state of the last :meth:`update` is not kept.

        Parameters
        ----------
        q, qd : ndarray, shape (b, n)
            rad, rad/s.
        M : ndarray, shape (b, n, n)
            Written: M(q_i), kg m^2.
        N : ndarray, shape (b, n)
            Written: N(q_i, qd_i), N m.
        w, Cw : ndarray, shape (b, n), optional
            Cw is written with ``C(q_i, qd_i) w_i``, N m.
        C : ndarray, shape (b, n, n), optional
            Written with the Christoffel matrices C(q_i, qd_i), N m s.
        """
        m, d, n = self.model, self.data, self.n
        b = len(q)
        kin, compos, crb, fullm, comvel, rne = (
            mujoco.mj_kinematics,
            mujoco.mj_comPos,
            mujoco.mj_crb,
            mujoco.mj_fullM,
            mujoco.mj_comVel,
            mujoco.mj_rne,
        )
        qpos, qvel = d.qpos, d.qvel
        bias = np.empty((b, n))
        if w is not None:
            vp, vm = qd + w, qd - w
            rp, rm = np.empty((b, n)), np.empty((b, n))
        if C is not None:
            # qd + s e_j in row j of each state's (n, n) block, as coriolis_matrix polarises
            s = np.maximum(1.0, np.abs(qd).max(axis=1))
            step = s[:, None, None] * np.eye(n)
            cp, cm = qd[:, None, :] + step, qd[:, None, :] - step
            rcp, rcm = np.empty((b, n, n)), np.empty((b, n, n))
        for i in range(b):
            qpos[:] = q[i]
            qvel[:] = qd[i]
            kin(m, d)
            compos(m, d)
            crb(m, d)
            fullm(m, d, M[i])
            comvel(m, d)
            rne(m, d, 0, bias[i])
            if w is not None:
                qvel[:] = vp[i]
                comvel(m, d)
                rne(m, d, 0, rp[i])
                qvel[:] = vm[i]
                comvel(m, d)
                rne(m, d, 0, rm[i])
            if C is not None:
                for j in range(n):  # the n RNE pairs of the polarisation, as in coriolis_matrix
                    qvel[:] = cp[i, j]
                    comvel(m, d)
                    rne(m, d, 0, rcp[i, j])
                    qvel[:] = cm[i, j]
                    comvel(m, d)
                    rne(m, d, 0, rcm[i, j])
        np.multiply(self.damping, qd, out=N)
        N += bias
        if w is not None:
            np.subtract(rp, rm, out=Cw)
            Cw *= 0.25
        if C is not None:
            np.divide(rcp - rcm, (4.0 * s)[:, None, None], out=rcp)
            C[:] = rcp.transpose(0, 2, 1)

    def christoffel(self) -> np.ndarray:
        """Christoffel symbols ``Gamma[i, j, k]`` at the last configuration, shape (n, n, n).

        ``c(q, v)_i = sum_jk Gamma[i, j, k] v_j v_k``; used by the uncertainty
        bounds, where the quadratic form is evaluated in many directions.
        """
        n = self.n
        gamma = np.empty((n, n, n))
        e = np.eye(n)
        for j in range(n):
            for k in range(j, n):
                self._c(e[j] + e[k], self._rne)
                self._c(e[j] - e[k], self._rne2)
                gamma[:, j, k] = gamma[:, k, j] = 0.25 * (self._rne - self._rne2)
        self.data.qvel[:] = self._qd
        return gamma

    def gravity(self, out: np.ndarray | None = None) -> np.ndarray:
        """G(q) at the last configuration, shape (n,), N m."""
        if out is None:
            out = np.empty(self.n)
        self._c(np.zeros(self.n), out)
        self.data.qvel[:] = self._qd
        return out


class NominalModel(RigidBodyDynamics):
    """The controller's model: the dynamics of the *nominal* MJCF, never of the plant.

    Build it with :meth:`from_robot`, which compiles the robot's untouched
    spec; the plant is compiled separately from a perturbed copy
    (:mod:`nlhinf.plant`).
    """

    @classmethod
    def from_robot(cls, robot: Robot, *, viscous_friction: bool = True) -> NominalModel:
        """Compile the nominal MJCF of ``robot`` into a new model."""
        return cls(robot, robot.spec().compile(), viscous_friction=viscous_friction)
