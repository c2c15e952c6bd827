"""nlhinf.design.sanity: the gravity torque against the analytic 2-link form, and each rule at its boundary."""

import dataclasses

import mujoco
import numpy as np
import pytest

from nlhinf.app.scenario_files import load_scenario
from nlhinf.design.sanity import ARMATURE_SHARE, GRAVITY_SAMPLES, Finding, gravity_on_reference, sanity_findings
from nlhinf.model.robots import Target

G0 = 9.81
#: Table I's nominal m1, m2, l1, lc1, lc2 (kg, m).
M1, M2, L1, LC1, LC2 = 3.0, 3.0, 1.0, 0.5, 0.5


@pytest.fixture(scope="module")
def two_link():
    return load_scenario("two_link")


def _with(scenario, *overrides):
    """``scenario`` whose robot card also sets ``(kind, name, attribute, value)`` on its MJCF."""
    extra = tuple((Target(kind, name, attr, None), value) for kind, name, attr, value in overrides)
    return scenario.replace(robot=dataclasses.replace(scenario.robot, overrides=scenario.robot.overrides + extra))


def _limited(scenario, actuator, limit):
    return _with(
        scenario, ("actuator", actuator, "ctrllimited", True), ("actuator", actuator, "ctrlrange", [-limit, limit])
    )


def test_the_gravity_torque_of_the_two_link_reference_is_m_g_l(two_link):
    t, G = gravity_on_reference(two_link)
    q = two_link.reference.sample(np.linspace(0.0, two_link.timing.duration, GRAVITY_SAMPLES))[0]
    elbow = M2 * LC2 * G0 * np.cos(q[:, 0] + q[:, 1])
    shoulder = (M1 * LC1 + M2 * L1) * G0 * np.cos(q[:, 0]) + elbow
    assert t.shape == (GRAVITY_SAMPLES,) and G.shape == (GRAVITY_SAMPLES, 2)
    np.testing.assert_allclose(G, np.column_stack([shoulder, elbow]), rtol=0, atol=1e-9)  # N m
    assert G[0, 0] == pytest.approx(6 * G0, abs=1e-12)  # at home, both links horizontal: (1.5 + 3 + 1.5) g


def test_an_unlimited_arm_has_no_torque_finding(two_link):
    assert sanity_findings(two_link) == []  # the 2-link motors are unlimited, its joints have no armature


@pytest.mark.parametrize(("step", "found"), [(-1, True), (0, False), (1, False)])
def test_a_torque_limit_is_a_finding_strictly_below_the_gravity_torque(two_link, step, found):
    g = gravity_on_reference(two_link)[1][:, 0].max()  # 58.86 N m at home
    limit = {-1: np.nextafter(g, -np.inf), 0: g, 1: np.nextafter(g, np.inf)}[step]  # one ulp each side
    findings = sanity_findings(_limited(two_link, "shoulder", limit))
    assert [f.kind for f in findings] == (["torque_limit"] if found else [])
    if found:
        f = findings[0]
        assert (f.joint, f.value, f.bound, f.time) == ("shoulder", g, limit, 0.0)
        assert f.message.startswith("joint 'shoulder' needs 58.9 N m against gravity") and "cannot hold" in f.message


def test_the_torque_limit_read_is_the_scaled_ctrlrange(two_link):
    g = gravity_on_reference(two_link)[1][:, 0].max()
    held = _limited(two_link, "shoulder", 2 * g)
    assert sanity_findings(held) == []
    halved = held.replace(realism={"torque_limit_scale": 0.25})  # as the loop applies it (Actuation.of)
    assert [(f.joint, f.bound) for f in sanity_findings(halved)] == [("shoulder", 0.5 * g)]


def test_a_negative_gravity_torque_meets_the_lower_limit(two_link):
    g = gravity_on_reference(two_link)[1][:, 0].max()
    # an upper limit far above and a lower one above -G is still fine: G > 0 along this reference
    sc = _with(
        two_link, ("actuator", "shoulder", "ctrllimited", True), ("actuator", "shoulder", "ctrlrange", [-1.0, 2 * g])
    )
    assert sanity_findings(sc) == []
    flipped = _with(sc, ("actuator", "shoulder", "ctrlrange", [-2 * g, 1.0]))
    assert [(f.joint, f.value, f.bound) for f in sanity_findings(flipped)] == [("shoulder", g, 1.0)]


def test_a_payload_adds_the_samples_after_its_pickup():
    sc = load_scenario("arm_ur5")
    t, G = gravity_on_reference(sc)
    after = np.linspace(0.0, sc.timing.duration, GRAVITY_SAMPLES) >= sc.payload.time
    assert len(t) == GRAVITY_SAMPLES + after.sum() and after.any()
    shoulder = sc.robot.joints.index("shoulder_lift_joint")
    # the same configurations, with the payload's weight on the flange: more torque on the shoulder
    assert np.all(np.abs(G[GRAVITY_SAMPLES:, shoulder]) > np.abs(G[:GRAVITY_SAMPLES][after, shoulder]))


def _home_inertia(scenario) -> float:
    """M_11 of the scenario's nominal model at home, kg m^2 (mj_fullM, the armature included)."""
    m = scenario.robot.spec().compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(scenario.robot.home).id)
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    return float(M[0, 0])


def test_the_armature_rule_at_its_boundary(two_link):
    links = _home_inertia(two_link)  # no armature on the 2-link: the links' own inertia at home
    assert links == pytest.approx(M1 * LC1**2 + M2 * (L1**2 + LC2**2 + 2 * L1 * LC2) + 2 * 0.2536, rel=1e-12)
    for a in (np.nextafter(links, -np.inf), links, np.nextafter(links, np.inf), links * (1 + 1e-12)):
        sc = _with(two_link, ("joint", "shoulder", "armature", a))
        inertia = _home_inertia(sc)
        found = [f for f in sanity_findings(sc) if f.kind == "armature"]
        # the rule as stated: armature strictly above ARMATURE_SHARE of M_ii (the armature included)
        assert bool(found) == (a > ARMATURE_SHARE * inertia), a
        if found:
            assert (found[0].joint, found[0].value, found[0].bound) == ("shoulder", a, ARMATURE_SHARE * inertia)
    assert not [
        f for f in sanity_findings(_with(two_link, ("joint", "shoulder", "armature", links))) if f.kind == "armature"
    ]
    assert [
        f.joint for f in sanity_findings(_with(two_link, ("joint", "shoulder", "armature", links * (1 + 1e-12))))
    ] == ["shoulder"]


def test_the_rm10_wrists_are_armature_dominated():
    findings = sanity_findings(load_scenario("rm10"))
    assert [(f.kind, f.joint) for f in findings] == [
        ("armature", "wrist_roll"),
        ("armature", "wrist_pitch"),
        ("armature", "wrist_yaw"),
    ]
    assert all(isinstance(f, Finding) and f.value == pytest.approx(a) for f, a in zip(findings, (0.64, 0.64, 0.18)))
    assert "94%" in findings[1].message  # 0.64 of 0.682 kg m^2


@pytest.mark.parametrize(("shift", "extra"), [(-1, 2), (0, 2), (1, 1)])
def test_the_samples_at_and_after_the_pickup_are_taken_again_with_the_payload(shift, extra):
    """gravity_on_reference's t >= payload.time: with three samples (0, 3, 6 s) and the pickup exactly at 3 s,
    the samples at 3 s and 6 s are taken again with the payload on; one float later only the one at 6 s, one
    float earlier both."""
    sc = load_scenario("arm_ur5")
    pickup = sc.timing.duration / 2
    pickup = float(np.nextafter(pickup, shift * np.inf)) if shift else pickup
    t, G = gravity_on_reference(sc.replace(payload=dataclasses.replace(sc.payload, time=pickup)), samples=3)
    assert t.tolist() == {2: [0.0, 3.0, 6.0, 3.0, 6.0], 1: [0.0, 3.0, 6.0, 6.0]}[extra]
    assert G.shape == (3 + extra, sc.robot.n)


@pytest.mark.parametrize(("ctrlrange", "bound"), [([-2.0, -1.0], 1.0), ([1.0, 2.0], 1.0)])
def test_a_zero_gravity_torque_outside_the_range_names_the_limit_it_leaves(two_link, monkeypatch, ctrlrange, bound):
    """_torque_findings at G = 0, the edge of the sign that picked the limit (g > 0: the upper one): a range
    [-2, -1] N m is left through its upper limit, so the finding's bound is |-1| = 1 N m (the sign rule named
    |-2|); a range [1, 2] through its lower one, 1 N m. The limit named is the one G lies beyond."""
    from nlhinf.design import sanity

    t, G = gravity_on_reference(two_link)
    G = G.copy()
    G[:, 0] = 0.0  # a shoulder that gravity does not load
    monkeypatch.setattr(sanity, "gravity_on_reference", lambda scenario: (t, G))
    sc = _with(
        two_link, ("actuator", "shoulder", "ctrllimited", True), ("actuator", "shoulder", "ctrlrange", ctrlrange)
    )
    findings = sanity_findings(sc)
    assert [(f.joint, f.value, f.bound) for f in findings] == [("shoulder", 0.0, bound)]
    assert "its torque limit is 1 N m" in findings[0].message
