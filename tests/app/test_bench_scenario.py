"""import-robot --bench: the bench scenario's moves stay inside the joints' limits (its rule tested at each
boundary), and the file it writes loads with the rule's R, the step torques and the payload it states."""

import re

import numpy as np
import pytest

from nlhinf.app.bench_scenario import (
    MARGIN,
    MAX_AMPLITUDE,
    PAYLOAD_OFFSET,
    STEP_DEFLECTION,
    STEP_SHARE,
    bench_amplitudes,
    loop_compliance,
    payload_cap,
    step_torques,
    write_bench_scenario,
)
from nlhinf.app.robot_import import import_robot
from nlhinf.app.scenario_files import load_scenario
from nlhinf.errors import ModelError

from .test_robot_import import URDF


def _one(home, lo, hi, limited=True):
    return float(bench_amplitudes(np.array([home]), np.array([[lo, hi]]), np.array([limited]))[0])


def test_a_move_is_capped_at_its_largest_and_kept_a_tenth_of_the_range_inside_the_limits():
    # range [-1, 1]: the margin is 0.2, so from home h the room up is 0.8 - h and down h + 0.8
    assert MAX_AMPLITUDE == 0.8 and MARGIN == 0.1
    assert _one(0.0, -1, 1) == 0.8  # room 0.8 each way: exactly the cap, upwards on a tie
    assert _one(-0.1, -1, 1) == 0.8  # room 0.9 up: capped
    assert _one(0.1, -1, 1) == -0.8  # room 0.9 down beats 0.7 up: downwards, capped
    assert _one(0.5, -0.5, 1.0) == -0.8  # up 0.35, down 0.85: down, capped at 0.8
    assert _one(0.3, 0.0, 0.6) == pytest.approx(0.24)  # up 0.24, down 0.24: upwards on the tie, not capped
    assert _one(0.7, 0.0, 0.6) == -0.64  # home above its range: down, to a tenth of the range above the lower limit
    assert _one(0.3, 0.3, 0.3) == 0.0  # a range of zero width: no room either way, no move
    assert _one(5.0, 0.0, 0.0, limited=False) == 0.8  # an unlimited joint moves by the cap
    assert _one(0.0, 0.0, 0.685111) == 0.616  # room 0.6166: rounded down, never past the margin (0.617 was)
    end = 0.3 + _one(0.3, 0.0, 0.6)
    assert end == pytest.approx(0.6 - 0.1 * 0.6)  # the move ends exactly a tenth of the range short


def test_the_bench_scenario_loads_with_the_rules_r_its_steps_and_payload(tmp_path):
    (tmp_path / "arm.urdf").write_text(URDF)
    result = import_robot(str(tmp_path / "arm.urdf"), "tarm", tmp_path / "out", locks={"j3": 0.4}, rule=False)
    out = result.scenario.with_name("arm_tarm.toml")
    write_bench_scenario(result.scenario, out, "arm_tarm", payload=1.5)
    scenario = load_scenario(out)
    assert scenario.name == "arm_tarm" and scenario.timing.duration == 6.0
    model = scenario.robot.spec().compile()
    amplitude = np.array(scenario.reference.amplitude)
    end = np.array(scenario.reference.start) + amplitude
    lo, hi = model.jnt_range[:, 0], model.jnt_range[:, 1]
    assert np.all(end >= lo + MARGIN * (hi - lo) - 1e-12) and np.all(end <= hi - MARGIN * (hi - lo) + 1e-12)
    steps = [(scenario.robot.joints[d.joint], d.torque, d.start) for d in scenario.disturbances]
    assert steps == [("j2", 2.5, 1.0)]  # a tenth of j2's 25 N m; the arm has no fourth joint
    assert scenario.payload.mass == 1.5 and scenario.payload.time == 3.0
    assert "seeds = 16" in out.read_text()
    with pytest.raises(ModelError, match="exists"):
        write_bench_scenario(result.scenario, out, "arm_tarm")
    with pytest.raises(ModelError, match="above 0"):
        write_bench_scenario(result.scenario, tmp_path / "x.toml", "x", payload=-1.0)
    assert not (tmp_path / "x.toml").exists() and not list(out.parent.glob(".*draft"))


def test_a_step_torque_is_the_smaller_bound_rounded_down_to_two_digits():
    """STEP_SHARE of the limit against STEP_DEFLECTION / compliance, each side of the tie and on it; rounding is
    downwards (2.56 -> 2.5, never 2.6), a value already of two digits is kept (2.5 stays 2.5), and a joint with
    no limit takes the deflection bound."""
    assert STEP_SHARE == 0.1 and STEP_DEFLECTION == 0.05
    limits = np.array([25.6, 25.0, 25.0, 25.0, np.inf])
    compliance = np.array([1e-6, 0.02, 0.05 / 2.5, 0.0199, 0.05 / 3.0])
    # bounds: 2.56 (limit) | 2.5 vs 2.5 (tie) | 2.5 vs 2.5 exactly | 2.5 vs 2.5126 (limit smaller) | inf vs 3.0
    np.testing.assert_array_equal(step_torques(limits, compliance), [2.5, 2.5, 2.5, 2.5, 3.0])
    assert step_torques(np.array([30.0]), np.array([0.05 / 2.99]))[0] == 2.9  # deflection 2.99 rounds down
    assert step_torques(np.array([1e4]), np.array([0.05 / 0.0123456]))[0] == 0.012  # small torques, two digits


def _tarm(tmp_path, payload=1.5):
    (tmp_path / "arm.urdf").write_text(URDF)
    result = import_robot(str(tmp_path / "arm.urdf"), "tarm", tmp_path / "out", locks={"j3": 0.4}, rule=False)
    return result.scenario


#: The rule's (R, epsilon) of a test that reads neither: the rule's bisection over the box takes seconds per
#: draft, and test_the_bench_scenario_loads_with_the_rules_r_its_steps_and_payload runs the real one.
_FIXED_RULE = (0.16, 0.05)


@pytest.fixture
def fixed_rule(monkeypatch):
    """write_bench_scenario with :data:`_FIXED_RULE` in place of the rule design it calls (read at call time)."""
    calls = []
    monkeypatch.setattr("nlhinf.app.robot_import.rule_design", lambda path: calls.append(path) or _FIXED_RULE)
    return calls


def test_the_loop_compliance_and_the_payload_cap_equal_their_definitions(tmp_path):
    """loop_compliance is the column maximum of |(M K_P)^-1| with K the linear PID's home gain of the design
    (1e-12 relative); payload_cap is STEP_DEFLECTION over the largest compliance-weighted gravity torque of
    one kilogram at PAYLOAD_OFFSET, that torque taken from the carrier's translational Jacobian (J^T m g),
    not from the bias difference the function uses (1e-9)."""
    import mujoco

    from nlhinf.control.controllers import LinearPID
    from nlhinf.design.checked import make_design

    sc = load_scenario(_tarm(tmp_path))
    nominal = sc.nominal_model()
    model = nominal.model
    home = model.key_qpos[0].copy()
    M = nominal.inertias(home[None])[0]
    n = len(M)
    K = LinearPID.home_gain(make_design(sc), M)
    expected = np.abs(np.linalg.inv(M @ K[:, n : 2 * n])).max(axis=0)
    compliance = loop_compliance(sc)
    np.testing.assert_allclose(compliance, expected, rtol=1e-12)
    plant = sc.robot.spec().compile()
    data = mujoco.MjData(plant)
    data.qpos[:] = home
    mujoco.mj_forward(plant, data)
    body = mujoco.mj_name2id(plant, mujoco.mjtObj.mjOBJ_BODY, "payload")
    point = data.xpos[body] + data.xmat[body].reshape(3, 3) @ np.array(PAYLOAD_OFFSET)
    jacp = np.zeros((3, plant.nv))
    mujoco.mj_jac(plant, data, jacp, None, point, body)
    per_kg = np.abs(jacp.T @ np.array([0.0, 0.0, -9.81]))
    np.testing.assert_allclose(payload_cap(sc, compliance), STEP_DEFLECTION / np.max(compliance * per_kg), rtol=1e-9)


def test_a_payload_above_its_cap_is_written_as_the_cap_and_one_below_as_rated(tmp_path, fixed_rule):
    """--payload above payload_cap is written as the cap rounded down to two digits, with the rated mass in the
    comment; one below it is written as given and called rated."""
    starter = _tarm(tmp_path)
    heavy = write_bench_scenario(starter, starter.with_name("heavy.toml"), "heavy", payload=1000.0)
    sc = load_scenario(heavy)  # the cap is the written scenario's: its R is the rule's, not the starter's
    mass, cap = sc.payload.mass, payload_cap(sc, loop_compliance(sc))
    assert mass <= cap < mass * 1.1 and "capped from 1000 kg" in heavy.read_text()
    light = write_bench_scenario(starter, starter.with_name("light.toml"), "light", payload=0.5 * cap)
    assert load_scenario(light).payload.mass == 0.5 * cap and "the rated mass" in light.read_text()


@pytest.mark.parametrize("payload", [0.0, -0.0, -1e-300, float("nan"), float("inf")])
def test_a_payload_of_zero_or_not_a_positive_number_is_refused_before_anything(tmp_path, payload):
    """--payload takes a mass above 0: zero itself is refused (a 0 kg payload would be a pickup of nothing),
    before the starter is read or a file written."""
    with pytest.raises(ModelError, match="give a mass in kg above 0"):
        write_bench_scenario(tmp_path / "absent.toml", tmp_path / "out.toml", "x", payload=payload)
    assert list(tmp_path.iterdir()) == []


def test_a_move_lasts_1_5_s_unless_a_velocity_limit_asks_for_longer():
    """move_time: a peak speed |a| / (T (1 - blend)) at most 90 % of the limit; 1.5 s where that holds (exactly
    at the limit's edge too), else the need rounded up to 0.1 s; a joint without a limit asks nothing."""
    from nlhinf.app.bench_scenario import BLEND, MOVE_TIME, VELOCITY_SHARE, move_time

    assert (MOVE_TIME, BLEND, VELOCITY_SHARE) == (1.5, 0.25, 0.9)
    edge = 0.8 / (0.9 * 1.5 * 0.75)  # the limit at which 0.8 rad in 1.5 s peaks at exactly 90 % of it
    assert move_time(np.array([0.8]), [edge]) == 1.5
    assert move_time(np.array([0.8]), [edge * (1 - 1e-9)]) == 1.6  # a hair slower: the next tenth
    assert move_time(np.array([0.8, -0.8]), [None, 0.5]) == pytest.approx(2.4)  # 0.8 / (0.9 0.5 0.75) = 2.37
    assert move_time(np.array([0.8]), [None]) == move_time(np.array([0.8]), ()) == 1.5


def test_a_slow_joints_bench_scenario_moves_below_its_velocity_limit_and_lasts_its_moves(tmp_path, fixed_rule):
    """With a 0.3 rad/s limit on j2 the moves stretch to 4 s (0.8 / (0.9 0.3 0.75) = 3.95) and the run to a whole
    cycle of the trapezoid, 2 (4 + 0.5) = 9 s: every joint's peak speed on the sampled reference is at most 90 %
    of its limit, and the last half second holds home; 0.5 rad/s stretches the moves to 2.4 s, whose cycle
    of 5.8 s fits the 6 s run."""
    starter = _tarm(tmp_path)
    slow = write_bench_scenario(starter, starter.with_name("slow.toml"), "slow", velocity_limits=[None, 0.3])
    sc = load_scenario(slow)
    assert sc.reference.move_time == 4.0 and sc.timing.duration == 9.0
    t = np.arange(0.0, sc.timing.duration, 1e-3)
    q, qd, _ = sc.reference.sample(t)
    assert np.abs(qd[:, 1]).max() <= 0.9 * 0.3 + 1e-12
    np.testing.assert_allclose(q[8500:], np.broadcast_to(sc.reference.start, q[8500:].shape), atol=1e-12)
    assert "stretched" in slow.read_text()
    less = load_scenario(write_bench_scenario(starter, starter.with_name("less.toml"), "less", None, [None, 0.5]))
    assert less.reference.move_time == pytest.approx(2.4) and less.timing.duration == 6.0
    assert len(fixed_rule) == 2 and load_scenario(slow).robust.epsilon == _FIXED_RULE[1]  # the rule's, as written


def test_the_draft_is_never_written_through_a_link(tmp_path, fixed_rule):
    """A link planted at the bench scenario's draft name is removed, not followed (its target keeps its bytes),
    and the scenario is written."""
    starter = _tarm(tmp_path)
    out = starter.with_name("arm_x.toml")
    victim = tmp_path / "victim.txt"
    victim.write_text("mine\n")
    out.with_name(f".{out.name}.draft").symlink_to(victim)
    write_bench_scenario(starter, out, "arm_x")
    assert victim.read_text() == "mine\n" and load_scenario(out).name == "arm_x"


@pytest.mark.parametrize(("n", "joints"), [(1, []), (2, ["j1"]), (3, ["j1"]), (4, ["j1", "j3"]), (5, ["j1", "j3"])])
def test_the_step_disturbances_go_on_the_second_and_fourth_joints_where_the_arm_has_them(n, joints):
    """_disturbances' index >= len(joints): a one-joint arm gets no step, two and three joints one on the
    second (index 1 itself is the last joint of two), four and five one on the second and one on the fourth."""
    from nlhinf.app.bench_scenario import _disturbances

    names = tuple(f"j{i}" for i in range(n))
    text = "\n".join(_disturbances(names, 10.0 * np.arange(1, n + 1)))
    assert re.findall(r'joint = "(\w+)"', text) == joints
    assert re.findall(r"torque = ([\d.]+)", text) == [f"{10.0 * (int(j[1:]) + 1)!r}" for j in joints]


def test_a_payload_that_loads_no_joint_has_no_cap():
    """payload_cap's worst > 0: a compliance of 0 on every joint makes the largest deflection per kilogram
    exactly 0, and the cap is infinite (no division by zero); a compliance of 1e-300 gives a finite cap."""
    sc = load_scenario("arm_ur5")
    assert payload_cap(sc, np.zeros(sc.robot.n)) == float("inf")
    assert 1e290 < payload_cap(sc, np.full(sc.robot.n, 1e-300)) < float("inf")
