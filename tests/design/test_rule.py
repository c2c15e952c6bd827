"""The per-joint design rule, a diagonal R through the synthesis and the check, and alpha's attribution."""

import dataclasses
import re

import mujoco
import numpy as np
import pytest

from nlhinf.app.cli import main
from nlhinf.app.robot_import import write_rule_weights
from nlhinf.app.scenario_files import load_scenario
from nlhinf.control.bounds import alpha_drivers, compute_bounds
from nlhinf.control.synthesis import diagonal_gains, synthesize
from nlhinf.design import checked
from nlhinf.design.checked import (
    PER_JOINT_EXPONENT,
    joint_weight_scales,
    make_design,
    min_control_weight,
    per_joint_weights,
    rule_context,
)
from nlhinf.design.stability import predict
from nlhinf.model.data import MJCF_DIR, SCENARIO_DIR
from nlhinf.model.dynamics import NominalModel
from nlhinf.model.plant import compile_perturbed
from nlhinf.model.weights import Weights


def test_a_diagonal_r_solves_the_riccati_equations_and_gives_the_closed_form_gains():
    """The general algorithm with R = diag(wu^2) satisfies eq. (18) to rounding, and its K(q, qd) equals the
    closed form of the diagonal case with a per-joint wu (the T_i are diagonal; G = R^-1/2 M^-1 (C + R^-1) R^1/2)."""
    n, (w1, w2, w3) = 3, (0.5, 1.0, 2.0)
    wu = np.array([0.05, 0.2, 0.9])
    syn = synthesize(Weights(Q1=w1**2 * np.eye(n), Q2=w2**2 * np.eye(n), Q3=w3**2 * np.eye(n), R=np.diag(wu**2)))
    # eq. (18)'s terms are of the size of R^-1 T ~ w / wu: 1e-9 of the largest is rounding, not a solution error
    scale = np.abs(np.linalg.solve(syn.weights.R, syn.T)).max()
    assert np.abs(syn.residual()).max() < 1e-9 * scale
    rng = np.random.default_rng(3)
    A = rng.normal(size=(n, n))
    M, C = A @ A.T + n * np.eye(n), rng.normal(size=(n, n))
    K = syn.gains(M, C)
    for got, want in zip(np.split(K, 3, axis=1), diagonal_gains(M, C, w1, w2, w3, wu)):
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())


def _parallel_arm(tmp_path, m2: float):
    """The 2-link arm with its second link hung from the world instead of link 1: two uncoupled joints,
    M = diag(I1 + m1 lc1^2, I2 + m2 lc2^2) at every q (equal for m2 = m1)."""
    xml = (MJCF_DIR / "two_link.xml").read_text()
    outer = re.search(r'\n( *)<body name="link2".*?</body>\n', xml, flags=re.S).group(0)
    xml = xml.replace(outer, "\n").replace(
        "  </worldbody>", outer.replace(' mass="3"', f' mass="{m2}"') + "  </worldbody>"
    )
    xml = xml.replace('<body name="link2" pos="1 0 0">', '<body name="link2" pos="1 0 0" childclass="two_link">')
    (tmp_path / "two_link.xml").write_text(xml)
    (tmp_path / "arm.toml").write_text((MJCF_DIR / "two_link.toml").read_text())
    text = load_scenario_text().replace('robot = "two_link"', f'robot = "{tmp_path / "arm.toml"}"')
    (tmp_path / "sc.toml").write_text(text)
    return load_scenario(tmp_path / "sc.toml")


def load_scenario_text():
    return (SCENARIO_DIR / "two_link.toml").read_text()


@pytest.mark.slow
def test_the_per_joint_rule_is_the_scalar_rule_where_the_inertia_is_uniform(tmp_path):
    sc = _parallel_arm(tmp_path, 3.0)
    nominal = sc.nominal_model()
    nominal.update(np.array([0.3, -0.2]), np.zeros(2))
    assert nominal.M[0, 1] == 0 and nominal.M[0, 0] == pytest.approx(nominal.M[1, 1], rel=1e-12)  # rounding
    scales = joint_weight_scales(sc)
    np.testing.assert_array_equal(scales, [1.0, 1.0])
    bounds = make_design(sc).bounds
    context = rule_context(sc, bounds)
    assert min_control_weight(sc, bounds, scales, context=context) == min_control_weight(sc, bounds, context=context)


@pytest.mark.slow
def test_on_uncoupled_joints_the_per_joint_rule_stiffens_the_heavy_joint_at_the_light_joints_w(tmp_path):
    """Joint 2 four times heavier: the scalar R is set by joint 1; the per-joint rule keeps joint 1's weight
    (its fast mode -1/(R_11 M_11) binds alike: joint 2's, -1/(w^2 ratio^p M_22), is slower for p <= 1) and
    multiplies joint 2's R by its inertia ratio to the power PER_JOINT_EXPONENT."""
    sc = _parallel_arm(tmp_path, 13.0)  # M_22 = 0.2536 + 13/4 against M_11 = 0.2536 + 3/4
    nominal = sc.nominal_model()
    nominal.update(np.zeros(2), np.zeros(2))
    ratio = nominal.M[0, 0] / nominal.M[1, 1]
    scales = joint_weight_scales(sc)
    assert scales[0] == 1.0 and scales[1] == pytest.approx(ratio**PER_JOINT_EXPONENT, rel=0.05)  # two digits
    np.testing.assert_array_equal(joint_weight_scales(sc, 1.0), [1.0, float(f"{ratio:.2g}")])  # Jacobi: p = 1
    bounds = make_design(sc).bounds
    context = rule_context(sc, bounds)
    w_scalar = min_control_weight(sc, bounds, context=context)
    w_joint = min_control_weight(sc, bounds, scales, context=context)
    # the same binding joint: equal up to the two-digit roundings of s_2 (<= 5 %, so w by <= 2.5 %) and of w
    assert w_joint == pytest.approx(w_scalar, rel=0.05)
    R = np.diag(per_joint_weights(w_joint, scales))
    per_joint = dataclasses.replace(sc, weights=dataclasses.replace(sc.weights, R=R))
    pred = predict(per_joint, make_design(per_joint, bounds=bounds), controllers=("pid", "nlpd", "nlpid"))
    assert min(pred.min_real.values()) >= 0
    assert R[1, 1] < 0.6 * w_scalar**2  # the heavy joint: R (and its gain's inverse) cut by ratio^p = 0.54


def test_alpha_attribution_equals_a_brute_force_one_at_a_time_evaluation():
    """On the UR5 starter scenario bounded over every link's mass and inertia (alpha > 1 over that box; the
    starter itself bounds the masses only, where alpha < 1) each parameter's alpha alone, computed here from
    MuJoCo's M directly, and the largest three in order; the refusal names them."""
    sc = load_scenario(MJCF_DIR / "scenarios" / "ur5.toml")
    whole = tuple(p for p in sc.robot.parameters if p.startswith(("m_", "I_")))
    sc = sc.replace(uncertainty=dict(bound_parameters=whole))
    nominal = NominalModel.from_robot(sc.robot)
    u = sc.uncertainty
    qs = np.unique(
        np.round(sc.reference.sample(np.linspace(0, sc.timing.duration, u.bound_configurations))[0], 12), axis=0
    )

    def full_M(model, q):
        data = mujoco.MjData(model)
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        M = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, M)
        return M

    base = compile_perturbed(sc.robot, {})
    nominal_M = [full_M(base, q) for q in qs]  # the nominal M at each configuration, once for every parameter
    brute = {}
    for name in u.bound_parameters:
        models = [compile_perturbed(sc.robot, {name: 1 + s * u.fraction}) for s in (-1, 1)]
        brute[name] = max(
            np.linalg.norm(np.linalg.inv(full_M(m, q)) @ Mh - np.eye(6), 2)
            for m in models
            for q, Mh in zip(qs, nominal_M)
        )
    want = sorted(brute.items(), key=lambda kv: -kv[1])[:3]
    got = alpha_drivers(sc, nominal)
    assert [n for n, _ in got] == [n for n, _ in want]
    for (_, a), (_, b) in zip(got, want):
        assert a == pytest.approx(b, rel=1e-9)  # two evaluations of the same M: rounding apart
    bounds = compute_bounds(sc, nominal)
    assert bounds.alpha > 1 and bounds.alpha_drivers == got
    reason = predict(sc, make_design(sc, bounds=bounds), controllers=("rnlpid",)).undesignable["rnlpid"]
    assert all(name in reason for name, _ in got)


@pytest.mark.slow
def test_check_rule_below_the_rule_and_with_a_diagonal_r_prints_one_line_per_rule(tmp_path, capsys):
    """A scenario whose (diagonal) R is below the rule's: check --rule prints the scalar and per-joint R and a
    one-line epsilon verdict, no traceback."""
    text = load_scenario_text().replace("R = 0.008281", "R = [0.0001, 0.0004]")
    (tmp_path / "low.toml").write_text(text)
    rc = main(["check", str(tmp_path / "low.toml"), "--rule"])
    out = capsys.readouterr().out
    assert rc == 1  # the scenario itself is predicted unstable
    assert "rule at 1000 Hz: smallest w_u = 0.091 (R = 0.008281 I)" in out
    s = ", ".join(f"{x:g}" for x in joint_weight_scales(load_scenario(tmp_path / "low.toml")))
    assert re.search(rf"per joint: s = \[{re.escape(s)}\], smallest w = [0-9.]+ \(R = \[[0-9.]+, [0-9.]+\]\)", out)
    assert "no epsilon in [1e-08, 1e+08] meets the target" in out and "Traceback" not in out


ARMS = ("gen3", "iiwa14", "panda", "so101", "ur10", "ur5", "z1")  # the arms with a per-joint R


@pytest.mark.slow
@pytest.mark.parametrize("arm", ARMS)
def test_check_rule_prints_the_r_each_arm_ships(arm, capsys):
    """``check arm_NAME --rule`` prints, as its per-joint R, exactly the R the file ships (the files are
    written from the rule by nlhinf.app.robot_import.write_rule_weights; the rule does not read the file's R),
    each entry equal as the six-digit number printed."""
    assert main(["check", f"arm_{arm}", "--rule", "--seeds", "0"]) == 0  # and predicted stable as shipped
    out = capsys.readouterr().out
    found = re.search(r"per joint: s = \[[^]]*\], smallest w = [0-9.e+-]+ \(R = \[([^]]*)\]\)", out)
    assert found, out
    printed = [float(x) for x in found.group(1).split(",")]
    assert printed == list(np.diag(load_scenario(f"arm_{arm}").weights.R))


def test_write_rule_weights_rewrites_only_the_r_line_and_is_a_fixed_point(tmp_path, monkeypatch):
    """On the 2-link scenario: the file's ``R = ...`` line becomes the per-joint rule's list and every other
    byte stays; writing again changes nothing (the rule does not read R), and the list is w^2 s."""
    # The rule is a function of its arguments: evaluated once per distinct (scenario content, bounds, scales).
    # The second write and the check of w^2 s below ask it for the same rewritten file, bounds and scales, so
    # the check reads the value the second write's rule computed (each bisection costs about a second).
    rule, memo = checked.min_control_weight, {}

    def once(scenario, bounds, scales=None):
        key = (scenario.content_hash, bounds, None if scales is None else np.asarray(scales).tobytes())
        if key not in memo:
            memo[key] = rule(scenario, bounds, scales)
        return memo[key]

    monkeypatch.setattr(checked, "min_control_weight", once)  # write_rule_weights imports it when called
    path = tmp_path / "two_link.toml"
    before = load_scenario_text()
    path.write_text(before)
    R = write_rule_weights(path)
    after = path.read_text()
    assert before.count("\nR = 0.008281 ") == 1  # the line's own comment follows, and stays
    assert after == before.replace("\nR = 0.008281 ", "\nR = [" + ", ".join(repr(r) for r in R) + "] ", 1)
    assert write_rule_weights(path) == R and path.read_text() == after
    sc = load_scenario(path)
    scales = joint_weight_scales(sc)
    assert R == per_joint_weights(checked.min_control_weight(sc, make_design(sc).bounds, scales), scales)
    assert len(memo) == 2  # the file as shipped and as rewritten (their R differ, so do their contents)
    np.testing.assert_array_equal(sc.weights.R, np.diag(R))
