"""The RM-10 (Section 7): 6-DOF dynamics identities, drivetrain, randomisation, payload, closed loop."""

import dataclasses

import mujoco
import numpy as np
import pytest

from nlhinf.app.scenario_files import load_scenario
from nlhinf.design.checked import make_design
from nlhinf.loop.metrics import compute_metrics
from nlhinf.loop.sim import simulate
from nlhinf.model.dynamics import NominalModel, RigidBodyDynamics
from nlhinf.model.robots import load_robot


@pytest.fixture(scope="module")
def rm10():
    return load_robot("rm10")


def frictionless(robot):
    """The robot's nominal model without Coulomb friction or joint limits (constraint-free, for identities)."""
    spec = robot.spec()
    for j in spec.joints:
        j.frictionloss = 0.0
        j.limited = mujoco.mjtLimited.mjLIMITED_FALSE
    return RigidBodyDynamics(robot, spec.compile())


def random_states(count, seed):
    rng = np.random.default_rng(seed)
    return [tuple(rng.uniform(-1.5, 1.5, (3, 6))) for _ in range(count)]


@pytest.mark.parametrize("q, qd, qdd", random_states(8, 0))
def test_6dof_inverse_dynamics_equals_mj_inverse(rm10, q, qd, qdd):
    dyn = frictionless(rm10)
    data = mujoco.MjData(dyn.model)
    data.qpos[:], data.qvel[:], data.qacc[:] = q, qd, qdd
    mujoco.mj_inverse(dyn.model, data)
    dyn.update(q, qd)
    # M qdd + C qd + D qd + G: MuJoCo's inverse dynamics, damping included
    np.testing.assert_allclose(
        dyn.M @ qdd + dyn.N, data.qfrc_inverse, rtol=0, atol=1e-9 * np.abs(data.qfrc_inverse).max()
    )
    np.testing.assert_allclose(dyn.coriolis_matrix() @ qd + dyn.gravity(), data.qfrc_bias, rtol=0, atol=1e-9 * 1e3)


@pytest.mark.parametrize("q, qd, _", random_states(5, 1))
def test_6dof_Mdot_minus_2C_is_skew_symmetric(rm10, q, qd, _):
    dyn = NominalModel.from_robot(rm10)
    h = 1e-5
    dyn.update(q + h * qd, qd)
    Mp = dyn.M.copy()
    dyn.update(q - h * qd, qd)
    Mm = dyn.M.copy()
    dyn.update(q, qd)
    S = (Mp - Mm) / (2 * h) - 2 * dyn.coriolis_matrix()
    # central differences: truncation ~h^2 |d3M| |qd|^3 ~ 1e-8, rounding ~2e-16 |M| / h ~ 3e-9 (|M| ~ 140 kg m^2)
    np.testing.assert_allclose(S, -S.T, rtol=0, atol=5e-8)


def test_inertia_includes_the_armature_exactly(rm10):
    geared = NominalModel.from_robot(rm10)
    bare = NominalModel.from_robot(load_robot("rm10_gearless"))
    q = np.array([0.3, -0.5, -1.0, 0.4, 0.9, -0.2])
    geared.update(q, np.zeros(6))
    bare.update(q, np.zeros(6))
    np.testing.assert_allclose(geared.M - bare.M, np.diag([8.64, 8.64, 4.0, 0.64, 0.64, 0.18]), rtol=0, atol=1e-12)


def test_gearless_card_removes_the_drivetrain():
    m = load_robot("rm10_gearless").spec().compile()
    assert not m.dof_armature.any() and not m.dof_damping.any() and not m.dof_frictionloss.any()
    assert not m.actuator_ctrllimited.any()
    g = load_robot("rm10").spec().compile()
    np.testing.assert_array_equal(m.body_mass, g.body_mass)
    np.testing.assert_array_equal(g.actuator_ctrlrange[:, 1], [1000, 2000, 700, 200, 180, 80])


@pytest.mark.parametrize("seed", range(4))
def test_randomisation_changes_exactly_the_claimed_parameters(seed):
    sc = load_scenario("rm10")
    plant = sc.plant(seed)
    again = sc.plant(seed)
    assert plant.parameters == again.parameters
    n0 = NominalModel.from_robot(sc.robot).model
    m, f = plant.model, plant.factors
    assert set(f) == set(sc.robot.parameters) and len(f) == 36
    assert all(0.8 <= v <= 1.2 for v in f.values())
    links = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"link{i}") for i in range(1, 7)]
    for i, b in enumerate(links, start=1):
        assert m.body_mass[b] == pytest.approx(n0.body_mass[b] * f[f"m{i}"], rel=1e-12)
        np.testing.assert_allclose(m.body_ipos[b], n0.body_ipos[b] * f[f"c{i}"], rtol=1e-12)
        np.testing.assert_allclose(m.body_inertia[b], n0.body_inertia[b] * f[f"I{i}"], rtol=1e-12)
    for i in range(6):
        assert m.dof_armature[i] == pytest.approx(n0.dof_armature[i] * f[f"Jr{i + 1}"], rel=1e-12)
        assert m.dof_damping[i] == pytest.approx(n0.dof_damping[i] * f[f"b{i + 1}"], rel=1e-12)
        assert m.dof_frictionloss[i] == pytest.approx(n0.dof_frictionloss[i] * f[f"fc{i + 1}"], rel=1e-12)
    for field in ("body_pos", "body_quat", "jnt_range", "actuator_ctrlrange", "jnt_axis"):
        np.testing.assert_array_equal(getattr(m, field), getattr(n0, field), err_msg=field)
    payload = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "payload")
    assert m.body_mass[payload] == 0.0 and n0.body_mass[payload] == 0.0


def test_payload_changes_gravity_load_by_its_weight_through_the_jacobian():
    sc = load_scenario("rm10")
    plant = sc.plant(0)
    m, d = plant.model, plant.data
    d.qpos[:] = [0.2, -0.6, -0.9, 0.5, 0.7, 0.1]
    d.qvel[:] = 0
    mujoco.mj_forward(m, d)
    before = d.qfrc_bias.copy()
    plant.attach_payload(sc.payload)
    mujoco.mj_forward(m, d)
    after = d.qfrc_bias.copy()
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "payload")
    jacp = np.zeros((3, m.nv))
    mujoco.mj_jac(m, d, jacp, None, d.xipos[b], b)
    expected = jacp.T @ np.array([0.0, 0.0, sc.payload.mass * 9.81])
    np.testing.assert_allclose(after - before, expected, rtol=0, atol=1e-9)
    assert np.abs(expected).max() > 50  # a real load: ~10 kg at ~1.3 m
    plant.detach_payload()
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.qfrc_bias, before, rtol=0, atol=1e-12)
    # and the controller's model never carries it
    nominal = NominalModel.from_robot(sc.robot)
    assert nominal.model.body_mass[b] == 0.0


def test_payload_is_picked_up_at_the_scenario_time_in_closed_loop(rm10_design):
    """Holding home, the NL PID's integral settles on the payload's gravity load, from the pickup on.

    The geared arm without Coulomb friction (stiction would hide part of the
    load) and with the rule's w_u: its slowest disturbance mode, min eig of
    M^-1 / w_u^2 ~ 1.1 1/s, has decayed to e^-5.4 five seconds after the pickup.
    """
    from nlhinf.model.robots import Target
    from nlhinf.model.trajectories import Quintic

    sc = load_scenario("rm10_rule")
    robot = dataclasses.replace(sc.robot, overrides=((Target.parse("joint:*.frictionloss"), 0.0),))
    home = sc.reference.start
    sc = sc.replace(
        robot=robot,
        reference=Quintic(start=home, goal=home, duration=1.0),
        payload=dataclasses.replace(sc.payload, time=3.0),
        uncertainty=dict(parameters=()),
        timing=dict(duration=8.0),
    )
    # The NL PID's law reads no Section 5 bound (they are the RNL PID's robust term's): the session's rm10_rule
    # bounds stand in for this variant's, whose box would cost a second, and the synthesis is this scenario's
    tape = simulate(scenario=sc, controller="nlpid", seed=0, design=make_design(sc, bounds=rm10_design.bounds))
    assert not tape.diverged
    k = int(round(3.0 * sc.timing.control_rate))
    plant = sc.plant(0)
    m, d = plant.model, plant.data
    d.qpos[:] = home
    plant.attach_payload(sc.payload)
    mujoco.mj_forward(m, d)
    b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "payload")
    jacp = np.zeros((3, m.nv))
    mujoco.mj_jac(m, d, jacp, None, d.xipos[b], b)
    load = jacp.T @ np.array([0.0, 0.0, sc.payload.mass * 9.81])
    np.testing.assert_allclose(tape.tau[-1] - tape.tau[k], load, rtol=0, atol=1e-2 * np.abs(load).max())
    # nothing happens before the pickup: the arm rests and the torque is constant
    np.testing.assert_allclose(tape.tau[k] - tape.tau[k - 1000], 0, atol=1e-6)
    assert np.abs(tape.e[k - 1000 : k + 1]).max() < 1e-9
    assert np.abs(tape.e[k + 50]).max() > 1e-6


def test_nl_pid_and_rnl_pid_stay_bounded_and_nl_pd_settles_worse(tmp_path, rm10_rule, rm10_design):
    sc, design = rm10_rule, rm10_design
    runs = {c: simulate(scenario=sc, controller=c, seed=3, design=design) for c in ("nlpd", "nlpid", "rnlpid")}
    period = int(4.0 * sc.timing.control_rate)
    for c in ("nlpid", "rnlpid"):
        tape = runs[c]
        assert not tape.diverged, c
        # bounded: the error of the last period is no larger than that of the
        # second (which already carries the payload from 5 s): it does not grow
        e = np.abs(tape.e)
        assert e[2 * period :].max() <= 1.05 * e[period : 2 * period].max(), c
    ss = {c: compute_metrics(t).array("steady_state_error", t.joint_names) for c, t in runs.items()}
    # without integral action the persistent loads (gravity error, Coulomb friction, payload) leave an offset
    assert np.all(ss["nlpd"][:3] > ss["nlpid"][:3])
    assert np.all(ss["nlpd"][:3] > ss["rnlpid"][:3])


@pytest.mark.parametrize("name", ["rm10", "rm10_gearless"])
def test_model_steps_random_torques_without_warnings(name):
    robot = load_robot(name)
    m = robot.spec().compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    rng = np.random.default_rng(0)
    limit = np.where(m.actuator_ctrllimited, m.actuator_ctrlrange[:, 1], 50.0)
    for _ in range(int(round(1.0 / m.opt.timestep))):
        d.ctrl[:] = rng.uniform(-1, 1, m.nu) * 0.2 * limit
        mujoco.mj_step(m, d)
    assert all(d.warning[i].number == 0 for i in range(len(d.warning)))
    assert np.isfinite(d.qpos).all()


def test_gearless_rnl_pid_is_reported_not_designable():
    from nlhinf.control.controllers import CONTROLLERS
    from nlhinf.design.stability import predict
    from nlhinf.errors import DesignError

    sc = load_scenario("rm10_gearless")
    design = make_design(sc)
    assert design.bounds.alpha > 1
    pred = predict(sc, design, controllers=("rnlpid",))
    assert "alpha" in pred.undesignable["rnlpid"] and "rnlpid" not in pred.radius
    with pytest.raises(DesignError, match="hypothesis 2"):
        CONTROLLERS["rnlpid"](NominalModel.from_robot(sc.robot), design)
