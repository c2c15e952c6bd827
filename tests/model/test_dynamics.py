"""nlhinf.model.dynamics against the paper's closed forms for the 2-link arm (Section 6) and MuJoCo identities."""

import mujoco
import numpy as np
import pytest

from nlhinf.errors import ModelError
from nlhinf.model.dynamics import NominalModel, RigidBodyDynamics, StackedDynamics
from nlhinf.model.plant import compile_perturbed
from nlhinf.model.robots import load_robot

G0 = 9.81


def paper_terms(p, q, qd):
    """M, C, G of Section 6 for parameters p = (m1, m2, l1, lc1, lc2, I1, I2)."""
    m1, m2, l1, lc1, lc2, I1, I2 = p
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    M11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
    M12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
    M22 = m2 * lc2**2 + I2
    h = m2 * l1 * lc2 * s2
    C = h * np.array([[-qd[1], -qd[1] - qd[0]], [qd[0], 0.0]])
    G = G0 * np.array(
        [(m1 * lc1 + m2 * l1) * np.cos(q[0]) + m2 * lc2 * np.cos(q[0] + q[1]), m2 * lc2 * np.cos(q[0] + q[1])]
    )
    return np.array([[M11, M12], [M12, M22]]), C, G


NOMINAL = (3.0, 3.0, 1.0, 0.5, 0.5, 0.2536, 0.2536)


def random_states(count, seed=0):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2)) for _ in range(count)]


@pytest.fixture(scope="module")
def robot():
    return load_robot("two_link")


@pytest.fixture(scope="module")
def nominal(robot):
    return NominalModel.from_robot(robot)


def test_nominal_parameters_are_table_I(robot):
    p = robot.nominal_parameters()
    assert p == {"m1": 3.0, "m2": 3.0, "l1": 1.0, "l2": 1.0, "lc1": 0.5, "lc2": 0.5, "I1": 0.2536, "I2": 0.2536}


@pytest.mark.parametrize("q, qd", random_states(20))
def test_M_C_G_equal_paper_closed_forms(nominal, q, qd):
    M, C, G = paper_terms(NOMINAL, q, qd)
    nominal.update(q, qd)
    np.testing.assert_allclose(nominal.M, M, rtol=0, atol=1e-9)
    np.testing.assert_allclose(nominal.coriolis_matrix(), C, rtol=0, atol=1e-9)
    np.testing.assert_allclose(nominal.gravity(), G, rtol=0, atol=1e-9)
    np.testing.assert_allclose(nominal.N, C @ qd + G, rtol=0, atol=1e-9)


def test_perturbed_plant_matches_closed_forms_with_its_parameters(robot):
    factors = {"m1": 1.1, "m2": 0.85, "l1": 1.17, "lc1": 0.9, "lc2": 1.2, "I1": 0.81, "I2": 1.05, "l2": 0.95}
    dyn = RigidBodyDynamics(robot, compile_perturbed(robot, factors))
    p = tuple(v * factors[k] for k, v in zip(("m1", "m2", "l1", "lc1", "lc2", "I1", "I2"), NOMINAL))
    for q, qd in random_states(10, seed=1):
        M, C, G = paper_terms(p, q, qd)
        dyn.update(q, qd)
        np.testing.assert_allclose(dyn.M, M, rtol=0, atol=1e-9)
        np.testing.assert_allclose(dyn.coriolis_matrix(), C, rtol=0, atol=1e-9)
        np.testing.assert_allclose(dyn.gravity(), G, rtol=0, atol=1e-9)


@pytest.mark.parametrize("q, qd", random_states(10, seed=2))
def test_Mdot_minus_2C_is_skew_symmetric(nominal, q, qd):
    # Mdot by central differences of M along qd, independent of the polarisation
    h = 1e-6
    nominal.update(q + h * qd, qd)
    Mp = nominal.M.copy()
    nominal.update(q - h * qd, qd)
    Mm = nominal.M.copy()
    Mdot = (Mp - Mm) / (2 * h)
    nominal.update(q, qd)
    S = Mdot - 2 * nominal.coriolis_matrix()
    # FD truncation ~h^2 |M'''| |qd|^3 and rounding ~eps |M| / h: both below 1e-8 here
    np.testing.assert_allclose(S, -S.T, rtol=0, atol=1e-8)


@pytest.mark.parametrize("q, qd", random_states(10, seed=3))
def test_C_qd_is_bias_minus_gravity_and_products_agree(nominal, q, qd):
    model, data = nominal.model, mujoco.MjData(nominal.model)
    data.qpos[:], data.qvel[:] = q, qd
    mujoco.mj_forward(model, data)
    nominal.update(q, qd)
    C = nominal.coriolis_matrix()
    np.testing.assert_allclose(C @ qd, data.qfrc_bias - nominal.gravity(), rtol=0, atol=1e-9)
    w = np.array([0.3, -1.7])
    np.testing.assert_allclose(nominal.coriolis_product(w, np.zeros(2)), C @ w, rtol=0, atol=1e-9)
    gamma = nominal.christoffel()
    np.testing.assert_allclose(np.einsum("ijk,k->ij", gamma, qd), C, rtol=0, atol=1e-9)


def test_inertia_includes_armature_as_mujoco_does(robot):
    spec = robot.spec()
    spec.joint("shoulder").armature = 0.7
    spec.joint("elbow").armature = 0.2
    with_armature = RigidBodyDynamics(robot, spec.compile())
    plain = NominalModel.from_robot(robot)
    q, qd = np.array([0.4, -0.9]), np.zeros(2)
    with_armature.update(q, qd)
    plain.update(q, qd)
    np.testing.assert_allclose(with_armature.M - plain.M, np.diag([0.7, 0.2]), rtol=0, atol=1e-12)


def test_inverse_dynamics_agrees_with_mj_inverse(nominal):
    """M qdd + N from the module equals MuJoCo's own inverse dynamics."""
    model = nominal.model
    data = mujoco.MjData(model)
    rng = np.random.default_rng(4)
    for _ in range(10):
        q, qd, qdd = rng.uniform(-2, 2, (3, 2))
        data.qpos[:], data.qvel[:], data.qacc[:] = q, qd, qdd
        mujoco.mj_inverse(model, data)
        nominal.update(q, qd)
        np.testing.assert_allclose(nominal.M @ qdd + nominal.N, data.qfrc_inverse, rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", ["two_link", "rm10"])
@pytest.mark.parametrize("viscous", [True, False])
def test_the_stacked_model_equals_update_and_products_state_by_state_to_the_bit(name, viscous):
    """StackedDynamics (the batched loop's nominal model: copies of the chain side by side) does update,
    coriolis_product and coriolis_matrix's floating-point operations copy by copy, for any b <= size;
    what a copy beyond b holds, even a non-finite state, changes no other row."""
    model = NominalModel.from_robot(load_robot(name), viscous_friction=viscous)
    n, size = model.n, 9
    stacked = model.stacked(size)
    assert stacked.model.nv == size * n
    rng = np.random.default_rng(3)
    for b in (size, 7):
        q, qd, w = rng.uniform(-2, 2, (b, n)), rng.uniform(-3, 3, (b, n)), rng.normal(size=(b, n))
        qd[0, 0] = 0.0  # an exact zero, as at rest
        M, N, Cw = np.zeros((b, n, n)), np.zeros((b, n)), np.zeros((b, n))
        stacked.evaluate(q, qd, M, N, w=w, Cw=Cw)
        M2, N2, C2 = np.zeros((b, n, n)), np.zeros((b, n)), np.zeros((b, n, n))
        stacked.data.qpos[-n:] = np.nan  # the last copy: unread when b < size
        stacked.evaluate(q, qd, M2, N2, C=C2)
        for i in range(b):
            model.update(q[i], qd[i])
            assert np.array_equal(model.M, M[i]) and np.array_equal(model.N, N[i])
            assert np.array_equal(model.M, M2[i]) and np.array_equal(model.N, N2[i])
            assert np.array_equal(model.coriolis_product(w[i], np.zeros(n)), Cw[i])
            assert np.array_equal(model.coriolis_matrix(), C2[i])


_TREE = """
<mujoco>
  {compiler}
  <worldbody>
    <body name="base">
      <joint name="j0" type="hinge" axis="0 0 1" damping="0.3"/>
      <inertial pos="0.1 0 0" mass="2" diaginertia="0.02 0.03 0.04"/>
      <body name="left" pos="0.2 0.1 0">
        <joint name="j1" type="hinge" axis="0 1 0" armature="0.05"/>
        <inertial pos="0.1 0 0" mass="1" diaginertia="0.01 0.02 0.02"/>
      </body>
      <body name="right" pos="0.2 -0.1 0">
        <joint name="j2" type="hinge" axis="1 0 0"/>
        <inertial pos="0 0 -0.1" mass="0.5" diaginertia="0.01 0.01 0.005"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def _toy(compiler=""):
    """A robot-like object with just what the dynamics reads (name, joints, n, spec)."""
    from types import SimpleNamespace

    xml = _TREE.format(compiler=compiler)
    return SimpleNamespace(name="toy", joints=("j0", "j1", "j2"), n=3, spec=lambda: mujoco.MjSpec.from_string(xml))


def test_a_branched_tree_stacks_to_the_bit_with_its_structural_zeros():
    """Joints on different branches have a zero in M that MuJoCo does not store; the stacked model reads it as 0."""
    robot = _toy()
    single = RigidBodyDynamics(robot, robot.spec().compile())
    stacked = StackedDynamics(robot, 4, damping=single.damping)
    rng = np.random.default_rng(5)
    q, qd = rng.uniform(-2, 2, (3, 3)), rng.uniform(-3, 3, (3, 3))
    M, N, C = np.zeros((3, 3, 3)), np.zeros((3, 3)), np.zeros((3, 3, 3))
    stacked.evaluate(q, qd, M, N, C=C)
    for i in range(3):
        single.update(q[i], qd[i])
        assert single.M[1, 2] == 0.0 and np.array_equal(single.M, M[i]) and np.array_equal(single.N, N[i])
        assert np.array_equal(single.coriolis_matrix(), C[i])


@pytest.mark.filterwarnings("ignore:compiler attribute 'settotalmass' is deprecated")
def test_a_stacked_model_whose_copies_differ_from_the_model_is_refused():
    """A compiler option that acts on the whole model (a total mass to scale to) would give each of b copies
    1/b of the mass: refused, not silently wrong."""
    robot = _toy('<compiler settotalmass="10"/>')
    with pytest.raises(ModelError, match="copy 0 of the stacked nominal model differs"):
        StackedDynamics(robot, 4, damping=np.zeros(3))
