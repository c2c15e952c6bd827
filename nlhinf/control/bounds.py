"""Uncertainty bounds of Section 5 for a parameter box and a reference.

The robust term of the RNL PID needs (Section 5.1, hypotheses 1-3, eq. (23))

* ``Q_max = max_k ||qdd_r(k Ts)||``, the supremum sampled at the control instants (a hair below it:
  8.8e-7 rad/s^2 on two_link's quintic at 1 kHz, ``tests/loop/test_conventions.py``);
* ``alpha  >= sup ||M(q)^-1 Mhat(q) - I||`` (must be < 1);
* ``M_bar  >= sup ||M(q)^-1||``;
* ``phi(x, t) >= ||Delta N(q, qd)||`` with ``phi = gamma_v ||qd||^2 + gamma_d ||qd|| + gamma_g``.

M is the plant's inertia anywhere in the box ``uncertainty.bound_parameters``
(each within ``1 +- fraction``), Mhat the nominal one; norms are Euclidean /
spectral. The suprema are estimated numerically over configurations along the
reference, vertices of the box and unit directions of qd: exact where the
errors are affine in the parameters, a lower estimate elsewhere. Why phi is
on ``||qd||`` and how the suprema are sampled: ``docs/design.md``.
"""

from __future__ import annotations

import itertools

import mujoco
import numpy as np

from ..model.dynamics import NominalModel, RigidBodyDynamics
from ..model.perturbed import perturbed_dynamics, robot_digest
from ..model.scenario import Scenario
from .design import Bounds, alpha_holds

__all__ = ["alpha_drivers", "box_alpha", "box_vertices", "compute_bounds"]


def box_vertices(names: tuple[str, ...], fraction: float, limit: int) -> list[dict[str, float]]:
    """Factor dicts of the vertices of the box ``1 +- fraction`` over ``names``.

    All ``2^p`` vertices when that is at most ``limit``, else ``limit`` random
    ones drawn with a fixed seed (the same set every time).
    """
    p = len(names)
    if 2**p <= limit:
        signs = itertools.product((-1.0, 1.0), repeat=p)
    else:
        rng = np.random.default_rng(0)
        signs = rng.choice((-1.0, 1.0), size=(limit, p))
    return [{n: 1.0 + s * fraction for n, s in zip(names, row)} for row in signs]


def _directions(n: int, count: int) -> np.ndarray:
    """Unit vectors, shape (count, n): a half circle for n = 2, else seeded random plus the axes."""
    if n == 1:
        return np.ones((1, 1))
    if n == 2:
        a = np.linspace(0.0, np.pi, count, endpoint=False)
        return np.stack([np.cos(a), np.sin(a)], axis=1)
    rng = np.random.default_rng(1)
    u = rng.normal(size=(count, n))
    u = np.vstack([np.eye(n), u])
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def compute_bounds(scenario: Scenario, nominal: NominalModel) -> Bounds:
    """Estimate the Section 5 bounds for ``scenario`` (see module docstring).

    Cost: one compile per parameter vertex plus, per vertex and configuration,
    one evaluation of M, G and the Christoffel symbols.
    """
    robot = scenario.robot
    n = robot.n
    t = np.arange(scenario.timing.steps + 1) * scenario.timing.period
    _, _, qdd_r = scenario.reference.sample(t)
    Q_max = float(np.linalg.norm(qdd_r, axis=1).max())

    qs, digest = _configurations(scenario), robot_digest(scenario.robot)
    zero = np.zeros(n)
    nominal_terms = []
    for q in qs:
        nominal.update(q, zero)
        nominal_terms.append((nominal.M.copy(), nominal.gravity(), nominal.christoffel()))
    U = _directions(n, scenario.uncertainty.bound_directions)
    Mh = np.array([m for m, _, _ in nominal_terms])  # nominal.inertias(qs), taken with G and the symbols
    pairs = np.triu_indices(n)

    alpha = M_bar = gamma_v = gamma_g = gamma_d = 0.0
    coulomb = 0.0
    for factors in box_vertices(
        scenario.uncertainty.bound_parameters, scenario.uncertainty.fraction, scenario.uncertainty.bound_vertices
    ):
        plant = perturbed_dynamics(robot, factors, viscous_friction=True, digest=digest)
        model = plant.model
        gamma_d = max(gamma_d, float(np.abs(model.dof_damping - nominal.damping).max()))
        coulomb = max(coulomb, float(np.linalg.norm(model.dof_frictionloss)))
        Ms = np.empty((len(qs), n, n))
        for i, (q, (_, Gh, Gam_h)) in enumerate(zip(qs, nominal_terms)):
            plant.update(q, zero)
            Ms[i] = plant.M  # with G and the symbols at the same update, not a second pass of inertias()
            gamma_g = max(gamma_g, float(np.linalg.norm(plant.gravity() - Gh)))
            dGam = _christoffel(plant, pairs) - Gam_h
            dc = np.einsum("ijk,dj,dk->di", dGam, U, U)
            gamma_v = max(gamma_v, float(np.linalg.norm(dc, axis=1).max()))
        # the matrix functions over the configurations at once: each matrix's result is its own, bit for bit
        alpha = max(alpha, float(np.linalg.norm(np.linalg.inv(Ms) @ Mh - np.eye(n), 2, axis=(-2, -1)).max()))
        M_bar = max(M_bar, float((1.0 / np.linalg.eigvalsh(Ms).min(axis=-1)).max()))
    drivers = alpha_drivers(scenario, nominal) if not alpha_holds(alpha) else ()
    return Bounds(
        Q_max=Q_max,
        alpha=alpha,
        M_bar=M_bar,
        gamma_v=gamma_v,
        gamma_d=gamma_d,
        gamma_g=gamma_g + coulomb,
        alpha_drivers=drivers,
    )


def box_alpha(scenario: Scenario, nominal: NominalModel) -> float:
    """:func:`compute_bounds`'s ``alpha`` alone, bit for bit, without the other bounds' Christoffel symbols.

    For a reader that only asks whether the RNL PID can be designed (hypothesis 2: ``alpha < 1``), such as
    the docs' cross-robot table.
    """
    robot, u, n = scenario.robot, scenario.uncertainty, scenario.robot.n
    qs, digest = _configurations(scenario), robot_digest(scenario.robot)
    Mh = nominal.inertias(qs)
    alpha = 0.0
    for factors in box_vertices(u.bound_parameters, u.fraction, u.bound_vertices):
        Ms = perturbed_dynamics(robot, factors, digest=digest).inertias(qs)
        alpha = max(alpha, float(np.linalg.norm(np.linalg.inv(Ms) @ Mh - np.eye(n), 2, axis=(-2, -1)).max()))
    return alpha


def _configurations(scenario: Scenario) -> np.ndarray:
    """The distinct configurations (k, n) the bounds take their suprema over: ``bound_configurations``
    samples of the reference, rounded to 1e-12 rad so that its holds count once."""
    u = scenario.uncertainty
    qs, _, _ = scenario.reference.sample(np.linspace(0.0, scenario.timing.duration, u.bound_configurations))
    return np.unique(np.round(qs, 12), axis=0)


def _christoffel(plant: RigidBodyDynamics, pairs: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """:meth:`~nlhinf.model.dynamics.RigidBodyDynamics.christoffel` of ``plant`` (n, n, n), bit for bit, with
    the velocities of its polarisation built once: the bounds evaluate it at every vertex and configuration.

    ``pairs`` are the indices (j, k), j <= k (``np.triu_indices(n)``).
    """
    m, d, n = plant.model, plant.data, plant.n
    eye = np.eye(n)
    j, k = pairs
    plus, minus = np.empty((len(j), n)), np.empty((len(j), n))
    for i, (vp, vm) in enumerate(zip(eye[j] + eye[k], eye[j] - eye[k])):
        d.qvel[:] = vp
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 0, plus[i])
        d.qvel[:] = vm
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 0, minus[i])
    d.qvel[:] = plant.qd
    half = (0.25 * (plus - minus)).T
    gamma = np.empty((n, n, n))
    gamma[:, j, k] = half
    gamma[:, k, j] = half
    return gamma


def alpha_drivers(scenario: Scenario, nominal: NominalModel, top: int = 3) -> tuple[tuple[str, float], ...]:
    """Which bound parameters drive ``alpha = sup ||M^-1 Mhat - I||``, one at a time.

    Each parameter of ``uncertainty.bound_parameters`` is set to ``1 - fraction`` and to ``1 + fraction``
    with the others nominal, and alpha is taken over the configurations :func:`compute_bounds` samples.

    Returns
    -------
    tuple of (str, float)
        The ``top`` largest, ``(name, alpha)``, largest first (ties in the box's order).
    """
    u = scenario.uncertainty
    n = scenario.robot.n
    qs, digest = _configurations(scenario), robot_digest(scenario.robot)
    Mh = nominal.inertias(qs)
    found = []
    for name in u.bound_parameters:
        a = 0.0
        for factor in (1.0 - u.fraction, 1.0 + u.fraction):
            Ms = perturbed_dynamics(scenario.robot, {name: factor}, digest=digest).inertias(qs)
            a = max(a, float(np.linalg.norm(np.linalg.solve(Ms, Mh) - np.eye(n), 2, axis=(-2, -1)).max()))
        found.append((name, a))
    return tuple(sorted(found, key=lambda na: -na[1])[:top])
