"""nlhinf.model.plant and nlhinf.model.robots: spec-level randomisation and the nominal/plant split."""

import mujoco
import numpy as np
import pytest

from nlhinf.model.dynamics import NominalModel
from nlhinf.model.plant import draw_factors
from nlhinf.model.robots import load_robot


def test_same_seed_same_plant_different_seed_different_plant(two_link):
    a, b, c = two_link.plant(5), two_link.plant(5), two_link.plant(6)
    assert a.parameters == b.parameters and a.factors == b.factors
    assert a.parameters != c.parameters
    for field in ("body_mass", "body_ipos", "body_inertia", "body_pos", "geom_size", "site_pos"):
        np.testing.assert_array_equal(getattr(a.model, field), getattr(b.model, field))


@pytest.mark.parametrize("seed", range(10))
def test_randomisation_changes_exactly_the_claimed_parameters_within_the_box(two_link, seed):
    robot = two_link.robot
    plant = two_link.plant(seed)
    nom_model = NominalModel.from_robot(robot).model
    nominal = robot.nominal_parameters()
    for name, value in plant.parameters.items():
        f = plant.factors[name]
        assert 0.8 <= f <= 1.2
        assert value == pytest.approx(nominal[name] * f, rel=1e-12)
    m, n0 = plant.model, nom_model
    f = plant.factors
    b1, b2 = (mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in ("link1", "link2"))
    np.testing.assert_allclose(m.body_mass[[b1, b2]], n0.body_mass[[b1, b2]] * [f["m1"], f["m2"]], rtol=1e-12)
    np.testing.assert_allclose(m.body_ipos[[b1, b2], 0], n0.body_ipos[[b1, b2], 0] * [f["lc1"], f["lc2"]], rtol=1e-12)
    np.testing.assert_allclose(m.body_inertia[b1, 1:], n0.body_inertia[b1, 1:] * f["I1"], rtol=1e-12)
    np.testing.assert_allclose(m.body_inertia[b2, 1:], n0.body_inertia[b2, 1:] * f["I2"], rtol=1e-12)
    # the axial component is not a Table I parameter and is left alone
    np.testing.assert_array_equal(m.body_inertia[[b1, b2], 0], n0.body_inertia[[b1, b2], 0])
    assert m.body_pos[b2, 0] == pytest.approx(f["l1"], rel=1e-12)
    tip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tip")
    assert m.site_pos[tip, 0] == pytest.approx(f["l2"], rel=1e-12)
    # everything else is untouched
    np.testing.assert_array_equal(m.body_pos[b1], n0.body_pos[b1])
    np.testing.assert_array_equal(m.dof_armature, n0.dof_armature)
    np.testing.assert_array_equal(m.dof_damping, n0.dof_damping)


def test_factors_are_uniform_over_the_box():
    f = np.array([list(draw_factors(("a", "b"), 0.2, s).values()) for s in range(2000)])
    assert f.min() >= 0.8 and f.max() <= 1.2
    # mean 1 and variance 0.2^2 / 3 of U(0.8, 1.2), within 5 standard errors
    assert abs(f.mean() - 1) < 5 * 0.2 / np.sqrt(3) / np.sqrt(f.size)
    assert f.var() == pytest.approx(0.04 / 3, rel=0.1)


def test_nominal_model_never_sees_the_plant(two_link):
    robot = two_link.robot
    plant = two_link.plant(1)
    nominal = NominalModel.from_robot(robot)
    assert nominal.model is not plant.model
    np.testing.assert_array_equal(nominal.model.body_mass[1:], [3.0, 3.0])
    assert not np.array_equal(plant.model.body_mass[1:], [3.0, 3.0])


def test_every_card_name_is_found_and_the_model_is_clean():
    robot = load_robot("two_link")
    model = mujoco.MjModel.from_xml_path(str(robot.mjcf_path))
    robot.check(model)  # raises ModelError on any missing name
    for i in range(model.nbody):
        assert model.body(i).name or i == 0
    for kind, count in (
        (mujoco.mjtObj.mjOBJ_JOINT, model.njnt),
        (mujoco.mjtObj.mjOBJ_ACTUATOR, model.nu),
        (mujoco.mjtObj.mjOBJ_SENSOR, model.nsensor),
        (mujoco.mjtObj.mjOBJ_GEOM, model.ngeom),
    ):
        assert all(mujoco.mj_id2name(model, kind, i) for i in range(count))


def test_model_steps_random_torques_without_warnings(two_link):
    plant = two_link.plant(0)
    m, d = plant.model, plant.data
    rng = np.random.default_rng(0)
    steps = int(round(1.0 / m.opt.timestep))
    for _ in range(steps):
        d.ctrl[:] = rng.uniform(-40, 40, m.nu)
        mujoco.mj_step(m, d)
    assert all(d.warning[i].number == 0 for i in range(len(d.warning)))
    assert np.isfinite(d.qpos).all() and d.time == pytest.approx(1.0)
    # the joint sensors measure what the loop reads
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.sensordata[:2], d.qpos, rtol=0, atol=1e-12)
    np.testing.assert_allclose(d.sensordata[2:4], d.qvel, rtol=0, atol=1e-12)


def test_a_payload_is_a_uniform_cube_on_its_carrier_and_detaching_restores_it():
    """attach_payload gives the carrier the payload's mass, its centre of mass at ``offset`` and a uniform
    cube's inertia m s^2 / 6 about each axis (m (s^2 + s^2) / 12: exact to 1e-15); the compiled frame places
    the centre of mass ``offset`` from the carrier's origin; detach_payload restores the massless carrier."""
    import mujoco

    from nlhinf.app.scenario_files import load_scenario

    sc = load_scenario("arm_ur5")
    plant = sc.plant(0)
    m, d = plant.model, plant.data
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, sc.payload.body)
    before = (m.body_mass[b].copy(), m.body_ipos[b].copy(), m.body_inertia[b].copy())
    plant.attach_payload(sc.payload)
    mass, size = sc.payload.mass, sc.payload.size
    assert m.body_mass[b] == mass
    np.testing.assert_allclose(m.body_inertia[b], [mass * (size**2 + size**2) / 12.0] * 3, rtol=1e-15)
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(
        d.xipos[b] - d.xpos[b], d.xmat[b].reshape(3, 3) @ np.array(sc.payload.offset), atol=1e-12
    )
    plant.detach_payload()
    for now, was in zip((m.body_mass[b], m.body_ipos[b], m.body_inertia[b]), before, strict=True):
        np.testing.assert_array_equal(now, was)
