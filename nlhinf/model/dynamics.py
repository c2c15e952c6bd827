"""Rigid-body dynamics of a hinge chain from a MuJoCo model: eqs. (6)-(9).

The manipulator equation of the paper is

    M(q) qdd + C(q, qd) qd + F(qd) + G(q) = tau + tau_d          (6)

with C in the Christoffel form of eqs. (7)-(9), for which ``Mdot - 2 C`` is
skew-symmetric. MuJoCo gives M (``mj_fullM``, with the joints' armature) and
the bias force ``c(q, v) + G(q)`` (``mj_rne``), but not the matrix C, which is
obtained exactly by polarising the bias force,
``C(q, qd) w = 1/4 [c(q, qd + w) - c(q, qd - w)]`` (the derivation:
``docs/deviations.md``).

:class:`NominalModel` is the controller's model, compiled from the nominal
MJCF with its own ``MjData``; the simulated plant is a different object
(:class:`nlhinf.model.plant.Plant`).
"""

from __future__ import annotations

import mujoco
import numpy as np

from ..errors import ModelError
from .robots import Robot

__all__ = ["NominalModel", "RigidBodyDynamics", "StackedDynamics"]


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

    def inertias(self, qs: np.ndarray) -> np.ndarray:
        """M(q) at each configuration of ``qs`` (k, n), shape (k, n, n), kg m^2 (each an :meth:`update` at
        zero velocity, which M does not depend on; the last one stays the current state)."""
        zero = np.zeros(self.n)
        out = np.empty((len(qs), self.n, self.n))
        for i, q in enumerate(qs):
            self.update(q, zero)
            out[i] = self._M
        return out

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
    (:mod:`nlhinf.model.plant`).
    """

    @classmethod
    def from_robot(cls, robot: Robot, *, viscous_friction: bool = True) -> NominalModel:
        """Compile the nominal MJCF of ``robot`` into a new model."""
        return cls(robot, robot.spec().compile(), viscous_friction=viscous_friction)

    def stacked(self, size: int) -> StackedDynamics:
        """This model for ``size`` states at once (the batched loop's; :class:`StackedDynamics`).

        It compiles the robot's nominal spec, as :meth:`from_robot` does, keeps
        this model's viscous friction, and checks every copy against this model.
        """
        return StackedDynamics(self.robot, size, damping=self.damping, model=self.model)


class StackedDynamics:
    """M, N, C w and C of up to ``size`` states at once, bit for bit what :class:`RigidBodyDynamics` gives.

    MuJoCo evaluates one state of a model per call, and a call costs about as
    much as a 2-link arm's dynamics. So this holds one model of ``size``
    copies of the robot's nominal chain side by side (one ``MjSpec.attach``
    per copy), and copy i carries state i: one call of each MuJoCo function
    serves every state. The chains share nothing but the world body, which
    has no degree of freedom, so each copy's floating-point operations are
    those of the single model and its rows equal :meth:`RigidBodyDynamics.update`,
    :meth:`~RigidBodyDynamics.coriolis_product` and
    :meth:`~RigidBodyDynamics.coriolis_matrix` to the bit (tested).

    Parameters
    ----------
    robot : Robot
        The card whose nominal MJCF (``robot.spec()``) is copied.
    size : int
        The most states one call takes.
    damping : ndarray, shape (n,)
        N m s, the viscous friction in N (:attr:`RigidBodyDynamics.damping`).
    model : mujoco.MjModel, optional
        The single model every copy must equal, parameter for parameter (default: the spec compiled once).
    """

    def __init__(self, robot: Robot, size: int, *, damping: np.ndarray, model: mujoco.MjModel | None = None) -> None:
        n = robot.n
        spec = _without_keys(robot.spec())
        for k in range(1, size):  # copy 0 keeps the card's names
            spec.attach(_without_keys(robot.spec()), prefix=f"copy{k}/", frame=spec.worldbody.add_frame())
        m = spec.compile()
        _check_copies(robot, model if model is not None else robot.spec().compile(), m, size)
        self.model, self.data, self.n, self.size = m, mujoco.MjData(m), n, size
        self.damping = np.asarray(damping, dtype=float).copy()
        self._qpos = self.data.qpos.reshape(size, n)  # views: row i is copy i's joints
        self._qvel = self.data.qvel.reshape(size, n)
        # mj_fwdVelocity's qfrc_bias, row i copy i's: the bias of mj_rne(flg_acc = 0) after mj_comVel, to the bit
        # (one call for the two; it also fills the passive and actuator velocities, which nothing reads)
        self._bias_rows = self.data.qfrc_bias.reshape(size, n)
        self._plus = np.zeros((size, n))
        self._sparse_M = self.data.M
        self._blocks = self._block_index()
        # a branched tree's blocks have structural zeros: those entries read a zero kept after d.M
        self._padded = np.zeros(len(self.data.M) + 1) if np.any(self._blocks < 0) else None
        if self._padded is not None:
            self._blocks[self._blocks < 0] = len(self.data.M)
            self._sparse_M = self._padded
        # the views of a batch of b < size states, made once per b: a view made per call costs about as much
        # as a 2-link arm's kinematics
        self._views: dict[int, tuple] = {}
        self._eye = np.eye(n)[:, None, :]  # (n, 1, n): row j is e_j, for the columns of C

    def _block_index(self) -> np.ndarray:
        """Where each copy's (n, n) block of M sits in MuJoCo's sparse ``MjData.M``, shape (size, n, n).

        Found by letting ``mj_fullM`` (which only copies) place numbered entries.
        A copied entry is then read with one gather for all states; -1 marks a
        structural zero (two joints on different branches of a tree).
        """
        m, d, n, size = self.model, self.data, self.n, self.size
        d.M[:] = np.arange(1, len(d.M) + 1)
        dense = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, dense)
        d.M[:] = 0.0
        k = np.arange(size)
        return dense.reshape(size, n, size, n)[k, :, k, :].astype(np.intp) - 1

    def _rows(self, b: int) -> tuple:
        """(qpos, qvel, bias, plus, M blocks, damping) of the first b copies: the buffers themselves when b is
        size (the damping as b rows: a product of same-shape operands takes numpy's fast path)."""
        views = self._views.get(b)
        if views is None:
            rows = np.tile(self.damping, (self.size, 1))
            full = (self._qpos, self._qvel, self._bias_rows, self._plus, self._blocks, rows)
            views = self._views[b] = full if b == self.size else tuple(a[:b] for a in full)
        return views

    def evaluate(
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
        """M, N (and C w, or C) at ``b <= size`` states.

        Row i gives what :meth:`RigidBodyDynamics.update` at ``(q[i], qd[i])``
        followed by :meth:`~RigidBodyDynamics.coriolis_product` of ``w[i]``
        (or :meth:`~RigidBodyDynamics.coriolis_matrix`) gives. Copies beyond b
        keep whatever state they last had; their results are not read.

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
        m, d = self.model, self.data
        pos, v, bias, plus, blocks, damping = self._rows(len(q))
        pos[...] = q
        _kinematics(m, d)
        _com_pos(m, d)
        _crb(m, d)
        if self._padded is not None:
            self._padded[:-1] = d.M
        self._sparse_M.take(blocks, out=M)
        v[...] = qd
        _fwd_velocity(m, d)
        np.multiply(damping, qd, out=N)
        np.add(N, bias, out=N)
        if w is not None:
            np.add(qd, w, out=v)
            _fwd_velocity(m, d)
            plus[...] = bias
            np.subtract(qd, w, out=v)
            _fwd_velocity(m, d)
            np.subtract(plus, bias, out=Cw)
            Cw *= 0.25
        if C is not None:
            # column j: the polarisation with qd +- s e_j, s scaled to the velocity as coriolis_matrix does
            s = np.maximum(1.0, np.maximum.reduce(np.abs(qd), axis=1))  # qd's largest |entry| per state
            step = s[:, None] * self._eye  # (n, b, n): row j is s e_j for every state
            for j in range(self.n):
                np.add(qd, step[j], out=v)
                _fwd_velocity(m, d)
                plus[...] = bias
                np.subtract(qd, step[j], out=v)
                _fwd_velocity(m, d)
                np.subtract(plus, bias, out=C[:, :, j])
            C /= (4.0 * s)[:, None, None]


#: MuJoCo's stages as module constants: a lookup of ``mujoco.NAME`` per call costs as much as a small stage
_kinematics, _com_pos, _crb = mujoco.mj_kinematics, mujoco.mj_comPos, mujoco.mj_crb
_fwd_velocity = mujoco.mj_fwdVelocity


#: What makes a copy's dynamics the single model's: every inertial, kinematic and joint parameter.
_COPIED = {
    "body": ("body_mass", "body_inertia", "body_pos", "body_quat", "body_ipos", "body_iquat"),
    "jnt": ("jnt_axis", "jnt_pos", "jnt_type"),
    "dof": ("dof_armature", "dof_damping"),
}


def _check_copies(robot: Robot, single: mujoco.MjModel, stacked: mujoco.MjModel, size: int) -> None:
    """Refuse a stacked model whose copy k is not the single model, parameter for parameter, or whose joints
    are not at dofs k n .. k n + n - 1 (compiler options that act on the whole model, such as a total mass to
    scale to, would make the copies differ)."""
    n = robot.n
    if stacked.nv != size * n or stacked.nq != size * n:
        raise ModelError(f"robot {robot.name}: {size} copies have {stacked.nv} dofs, not {size * n}")
    bodies = [single.body(i).name for i in range(1, single.nbody)]
    for k in range(size):
        prefix = f"copy{k}/" if k else ""
        ids = {
            "body": [stacked.body(prefix + b).id for b in bodies],
            "jnt": [stacked.joint(prefix + j).id for j in robot.joints],
        }
        ids["dof"] = [stacked.jnt_dofadr[j] for j in ids["jnt"]]
        own = {"body": list(range(1, single.nbody)), "jnt": list(range(n)), "dof": list(range(n))}
        if ids["dof"] != list(range(k * n, (k + 1) * n)) or any(
            not np.array_equal(getattr(stacked, f)[ids[kind]], getattr(single, f)[own[kind]])
            for kind, fields in _COPIED.items()
            for f in fields
        ):
            raise ModelError(f"robot {robot.name}: copy {k} of the stacked nominal model differs from the model")


def _without_keys(spec: mujoco.MjSpec) -> mujoco.MjSpec:
    """``spec`` without its keyframes (a copy's would not fit the stacked model's state)."""
    for key in list(spec.keys):
        spec.delete(key)
    return spec
