"""The ten real arms: their bench scenarios are what docs/arms.md says (the five Menagerie arms' exactly what
``import-robot --bench`` writes), and an arm goes from example-robot-data to four-controller results in two
commands, no file edited."""

import re
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from nlhinf.app.bench_scenario import MARGIN, STEP_DEFLECTION, STEP_SHARE, loop_compliance, payload_cap
from nlhinf.app.robot_import import import_robot, parse_torque_limits
from nlhinf.app.scenario_files import load_scenario
from nlhinf.design.checked import PER_JOINT_SPREAD, joint_weight_scales
from nlhinf.design.stability import frozen_states
from nlhinf.model.data import SCENARIO_DIR
from nlhinf.model.plant import torque_limits

from .test_cli import in_process

MJCF_DIR = SCENARIO_DIR.parent.parent / "mjcf"
#: Each arm's rated payload, kg (the makers' data sheets; the SO-101 has none: a light tool-held object).
RATED = {"ur5": 5.0, "panda": 3.0, "z1": 2.0, "ur10": 10.0, "so101": 0.2}
#: The Menagerie arms: rated payload (kg, the makers' data sheets) and import-robot's options beyond
#: ``--menagerie mjcf/menagerie --bench --payload KG`` (the iiwa's MJCF has no torque limits: the maker's).
MENAGERIE_ARMS = {
    "gen3": (4.0, ["menagerie:kinova_gen3"]),
    "iiwa14": (14.0, ["menagerie:kuka_iiwa_14", "--torque-limits", "320,320,176,176,110,40,40"]),
    "lite6": (0.6, ["menagerie:ufactory_lite6"]),
    "wx250s": (0.25, ["menagerie:trossen_wx250s", "--tip", "wx250s/gripper_link"]),
    "xarm7": (3.5, ["menagerie:ufactory_xarm7/xarm7_nohand"]),
}
ARMS = sorted(RATED)
ALL_ARMS = sorted({**RATED, **MENAGERIE_ARMS})


def _urdf_limits(arm: str) -> dict[str, tuple[float, float, float, float]]:
    """Per joint of the carried URDF: (lower, upper, velocity, effort), rad, rad/s, N m."""
    limits = {}
    for joint in ET.parse(MJCF_DIR / "urdf" / f"{arm}.urdf").getroot().iter("joint"):
        limit = joint.find("limit")
        if limit is not None:
            limits[joint.get("name")] = tuple(float(limit.get(k)) for k in ("lower", "upper", "velocity", "effort"))
    return limits


@pytest.mark.parametrize("arm", ARMS)
def test_an_arms_bench_scenario_moves_every_joint_within_its_limits(arm):
    """arm_NAME: 1 kHz; the reference moves every joint by at least 0.3 rad, stays inside the URDF's position
    limits and below its velocity limits over the whole run; the payload is within the rated one and lands on
    the flange's carrier; two step torques, each below a fifth of its joint's effort limit; the plant varies
    every card parameter by +-20 %."""
    sc = load_scenario(f"arm_{arm}")
    assert sc.robot.name == arm and sc.timing.control_rate == 1000.0
    t = np.arange(0.0, sc.timing.duration, 1e-3)
    q, qd, _ = sc.reference.sample(t)
    limits = _urdf_limits(arm)
    for j, joint in enumerate(sc.robot.joints):
        lower, upper, velocity, _ = limits[joint]
        assert np.ptp(q[:, j]) >= 0.3, joint
        assert lower < q[:, j].min() and q[:, j].max() < upper, joint
        assert np.abs(qd[:, j]).max() < velocity, joint
    assert 0 < sc.payload.mass <= RATED[arm] and sc.payload.body in sc.robot.payload_carriers
    assert 0 < sc.payload.time < sc.timing.duration
    assert len(sc.disturbances) == 2
    for d in sc.disturbances:
        joint = sc.robot.joints[d.joint]
        assert 0 < abs(d.torque) <= 0.2 * limits[joint][3], joint
    assert sc.uncertainty.fraction == 0.2 and set(sc.uncertainty.parameters) == set(sc.robot.parameters)


def _cli_options(options: list[str]) -> dict:
    """import_robot's keywords from the CLI options of MENAGERIE_ARMS."""
    kw = {"menagerie": str(MJCF_DIR / "menagerie")}
    for flag, value in zip(options[1::2], options[2::2], strict=True):
        if flag == "--tip":
            kw["tip"] = value
        elif flag == "--torque-limits":
            kw["torque_limits"] = parse_torque_limits(value)  # as the command line reads it
    return kw


@pytest.mark.parametrize("arm", sorted(MENAGERIE_ARMS))
def test_a_menagerie_arm_is_what_import_robot_writes_from_its_carried_mjcf(tmp_path, arm):
    """mjcf/ARM.xml and mjcf/ARM.toml are byte for byte what import-robot writes from the Menagerie model carried
    in mjcf/menagerie/ (meshes stripped, dynamics equal: mjcf/tools/strip_menagerie.py), with the options the
    bench's files state; the torque limits are the source's forcerange (the iiwa's, the maker's)."""
    _, options = MENAGERIE_ARMS[arm]
    result = import_robot(options[0], arm, tmp_path, rule=False, **_cli_options(options))
    assert result.mjcf.read_text() == (MJCF_DIR / f"{arm}.xml").read_text()
    assert result.card.read_text() == (MJCF_DIR / f"{arm}.toml").read_text()
    assert load_scenario(MJCF_DIR / "scenarios" / f"{arm}.toml").robot.joints == result.joints


@pytest.mark.slow
@pytest.mark.parametrize("arm", sorted(MENAGERIE_ARMS))
def test_a_menagerie_arms_bench_scenario_is_what_import_robot_bench_writes(tmp_path, capsys, arm):
    """benchmarks/scenarios/arm_ARM.toml is what ``import-robot ... --bench --payload KG`` writes, but for its
    robot line (the shipped name instead of the card's path) and its physics_substeps (the cheapest setting
    ``converge`` found, as its comment says): R, epsilon, the step torques and the payload are the rules'
    (about 20 s an arm: the 1 kHz rule's bisection)."""
    rated, options = MENAGERIE_ARMS[arm]
    argv = ["import-robot", *options, "--name", arm, "--menagerie", str(MJCF_DIR / "menagerie")]
    ran = in_process(capsys, *argv, "--out", str(tmp_path), "--bench", "--payload", str(rated))
    assert ran.returncode == 0, ran.stderr
    written = (tmp_path / "scenarios" / f"arm_{arm}.toml").read_text()
    written = written.replace(f'robot = "../{arm}.toml"', f'robot = "{arm}"', 1)
    shipped = (SCENARIO_DIR / f"arm_{arm}.toml").read_text()
    physics = re.compile(r"^physics_substeps = .*$", re.M)  # converge's choice (tests/sweep/test_converge.py)
    assert physics.sub("", written) == physics.sub("", shipped)


@pytest.mark.parametrize("arm", sorted(MENAGERIE_ARMS))
def test_a_menagerie_arms_bench_scenario_keeps_its_rules(arm):
    """arm_ARM of a Menagerie arm: 1 kHz, 16 seeds; every joint moves by at least 0.3 rad, ending a tenth of its
    range inside the MJCF's limits; each step torque at most a tenth of its joint's limit and at most a
    0.05 rad static deflection of the nominal loop (the larger of the two bounds is not reached by more than
    the rounding down to two digits: 10 %); the payload at most the rated one and at most the mass whose weight
    deflects the loop by 0.05 rad at home; +-20 % on every card parameter."""
    rated, _ = MENAGERIE_ARMS[arm]
    sc = load_scenario(f"arm_{arm}")
    assert sc.robot.name == arm and sc.timing.control_rate == 1000.0 and sc.bench.seeds == 16
    model = sc.robot.spec().compile()
    t = np.arange(0.0, sc.timing.duration, 1e-3)
    q = sc.reference.sample(t)[0]
    lo, hi, limited = model.jnt_range[:, 0], model.jnt_range[:, 1], model.jnt_limited.astype(bool)
    inside = MARGIN * (hi - lo) - 1e-9
    end = np.array(sc.reference.start) + np.array(sc.reference.amplitude)
    assert np.all(np.ptp(q, axis=0) >= 0.3)
    assert np.all((q.min(axis=0) >= lo) & (q.max(axis=0) <= hi) | ~limited)
    assert np.all((end >= lo + inside) & (end <= hi - inside) | ~limited)
    actuators = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in sc.robot.actuators]
    limits = torque_limits(model, actuators)[1]
    compliance = loop_compliance(sc)
    assert len(sc.disturbances) == 2
    for d in sc.disturbances:
        bound = min(STEP_SHARE * limits[d.joint], STEP_DEFLECTION / compliance[d.joint])
        assert 0.9 * bound < d.torque <= bound, (d.joint, d.torque, bound)
    cap = payload_cap(sc, compliance)
    assert 0 < sc.payload.mass <= min(rated, cap) and sc.payload.mass > 0.9 * min(rated, cap)
    assert sc.uncertainty.fraction == 0.2 and set(sc.uncertainty.parameters) == set(sc.robot.parameters)


@pytest.mark.parametrize("arm", ALL_ARMS)
def test_an_arms_r_has_the_per_joint_rules_shape(arm):
    """Each arm's R is diagonal, R = w^2 diag(s) with s the per-joint rule's shape (m_min / m_i)^p
    (nlhinf.design.checked.joint_weight_scales): R_ii / s_i is the same w^2 for every joint to the six
    significant digits written (5e-6 relative each way on each entry, so 1e-5 between two). No joint gets a
    softer weight than a lighter one, and the heavy joints are far stiffer than under one scalar R (that w is
    the rule's, to the digit, is test_rule's test_check_rule_prints_the_r_each_arm_ships). An arm whose
    inertia diagonal spreads less than PER_JOINT_SPREAD (the armature dominates the wrists of the Lite 6, the
    xArm7 and the wx250s) keeps the scalar rule's R = w^2 I, as import-robot writes it."""
    sc = load_scenario(f"arm_{arm}")
    r = np.diag(sc.weights.R)
    np.testing.assert_array_equal(sc.weights.R, np.diag(r))
    if joint_weight_scales(sc, 1.0).min() * PER_JOINT_SPREAD >= 1.0:  # rule_design's test, the same comparison
        np.testing.assert_array_equal(r, r[0])
        return
    s = joint_weight_scales(sc)
    np.testing.assert_allclose(r / s, r[-1] / s[-1], rtol=1e-5)
    M = sc.nominal_model().inertias(frozen_states(sc)[1])
    m = np.diagonal(M, axis1=1, axis2=2).min(axis=0)
    heavier = m[:, None] > m[None, :]
    assert np.all(r[:, None] <= r[None, :], where=heavier)  # s rounded to two digits keeps the order
    assert r.max() / r.min() > 10  # the inertias span more than 100:1 on every arm, and p >= 1/2


@pytest.mark.slow
def test_import_robot_then_compare_runs_the_four_controllers_on_a_ur5(tmp_path, capsys):
    """The README's two commands: import-robot erd:ur5 writes a model, card and starter scenario, and compare
    runs it as written: the RNL PID is designed (the starter bounds it over the widest set with alpha < 1) and
    every controller's row has a finite peak error at every joint below the scenario's 1 rad divergence limit
    (the NL PD, without integral action, may lag by more than the 0.3 rad move under the +-20 % gravity)."""
    pytest.importorskip("cmeel", reason="example-robot-data (the [robots] extra) is not installed")
    out = tmp_path / "arm"
    ran = in_process(capsys, "import-robot", "erd:ur5", "--name", "ur5_test", "--out", str(out))
    assert ran.returncode == 0, ran.stderr
    ran = in_process(capsys, "compare", str(out / "scenarios" / "ur5_test.toml"), "--seeds", "1", "--workers", "1")
    assert ran.returncode == 0, ran.stderr
    assert "not designable" not in ran.stdout
    table = ran.stdout.split("| peak_error (rad)", 1)[1].split("\n\n", 1)[0]
    for label in ("linear PID", "NL PD", "NL PID", "RNL PID"):
        row = re.search(rf"^\| {re.escape(label)} \|(.*)\|$", table, re.M)
        assert row, label
        peaks = [float(c.split()[0]) for c in row.group(1).split("|")[:6]]
        assert all(np.isfinite(p) and 0 < p < 1.0 for p in peaks), (label, peaks)


def test_the_cross_robot_table_gives_each_arms_ratios_and_designability():
    """The docs' ``arms`` block from a hand-made extract: the UR5's row holds its diagonal R and the paired
    median ratios of the four controllers' peak errors (exact: every seed's errors are in the ratios
    2 : 1 : 1 : 0.5 for NL PD,
    NL PID, linear PID, RNL PID), no divergence, and alpha over its bound box below 1; a scenario not named
    arm_* is left out."""
    from nlhinf.app.docs import block

    sc = load_scenario("arm_ur5")
    scale = {"nlpd": 2.0, "nlpid": 1.0, "pid": 1.0, "rnlpid": 0.5}
    runs = [
        [name, c, s, "ok", {"peak_error": [k * (1 + s) * 0.01] * n, "steady_state_error": [0.001] * n}]
        for name, n in (("arm_ur5", 6), ("two_link", 2))
        for c, k in scale.items()
        for s in range(4)
    ]
    joints = {"arm_ur5": list(sc.robot.joints), "two_link": ["shoulder", "elbow"]}
    data = {"schema": 1, "seeds": {"arm_ur5": [0, 1, 2, 3], "two_link": [0, 1, 2, 3]}, "joints": joints}
    text = block("arms", {**data, "runs": runs, "robustness": {}})
    rows = [line for line in text.splitlines() if line.startswith("| `")]
    assert len(rows) == 1 and rows[0].startswith("| `ur5` (6) | `arm_ur5` | 4 | "), rows
    cells = rows[0].split(" | ")
    assert [c.split(" ")[0] for c in cells[3:7]] == ["0.5", "0.5", "1", "0.5"], cells
    assert cells[7].startswith("yes, α = 0.951 over the box of 7 parameters") and cells[10] == "none |", cells
    # NL PID / NL PD and RNL PID / NL PID are 0.5 on every seed (intervals 0.5-0.5, below 1); NL PID / linear
    # PID is exactly 1, an interval that holds 1
    assert cells[9] == "holds, holds, not shown", cells
    assert cells[8] == "diag(" + ", ".join(f"{r:.3g}" for r in np.diag(sc.weights.R)) + ")", cells


def test_the_ordering_is_decided_on_the_intervals_numbers_at_any_seed_count():
    """At 4 seeds the summary cell carries a coverage note, at 16 none: the ordering column reads the
    intervals' numbers, not their text, either way. NL PID / NL PD spread over 0.9-1.1 across the seeds holds
    one ("not shown"), RNL PID / NL PID is 2 ("reversed"), and NL PID / linear PID is 0.9996 on every seed: it
    prints as 1 yet lies below one ("holds"; read from the rounded text it was "not shown")."""
    from nlhinf.app.docs import block

    sc = load_scenario("arm_ur5")
    for seeds in (4, 16):
        nlpd = {s: 1 / (0.9 + 0.2 * s / (seeds - 1)) for s in range(seeds)}
        runs = [
            ["arm_ur5", c, s, "ok", {"peak_error": [k(s) * (1 + s) * 0.01] * 6, "steady_state_error": [0.001] * 6}]
            for c, k in {
                "nlpd": nlpd.get,
                "nlpid": lambda s: 1.0,
                "pid": lambda s: 1 / 0.9996,
                "rnlpid": lambda s: 2.0,
            }.items()
            for s in range(seeds)
        ]
        data = {"schema": 1, "seeds": {"arm_ur5": list(range(seeds))}, "joints": {"arm_ur5": list(sc.robot.joints)}}
        (row,) = [
            line for line in block("arms", {**data, "runs": runs, "robustness": {}}).splitlines() if "`ur5`" in line
        ]
        cells = row.split(" | ")
        assert ("%)" in cells[3]) == (seeds == 4), cells[3]
        assert cells[5].startswith("1 (1–1") and cells[9] == "not shown, reversed, holds", (seeds, row)


def test_the_cross_robot_table_says_where_the_papers_ordering_is_reversed_or_not_measured():
    """The ordering column from exact ratios: an NL PID twice the linear PID's error on every seed (interval
    2-2, above 1) is "reversed", and with no RNL PID runs its ratio is "–"."""
    from nlhinf.app.docs import block

    sc = load_scenario("arm_ur5")
    scale = {"nlpd": 4.0, "nlpid": 2.0, "pid": 1.0}
    runs = [
        ["arm_ur5", c, s, "ok", {"peak_error": [k * (1 + s) * 0.01] * 6, "steady_state_error": [0.001] * 6}]
        for c, k in scale.items()
        for s in range(4)
    ]
    data = {"schema": 1, "seeds": {"arm_ur5": [0, 1, 2, 3]}, "joints": {"arm_ur5": list(sc.robot.joints)}}
    text = block("arms", {**data, "runs": runs, "robustness": {}})
    (row,) = [line for line in text.splitlines() if line.startswith("| `")]
    assert row.split(" | ")[9] == "holds, –, reversed", row


def ur5_bench_data() -> dict:
    """Hand-made bench data of one arm (arm_ur5, four seeds): the RNL PID halves the others' peaks, the NL PD
    doubles them, each seed's peaks grow with the seed."""
    sc = load_scenario("arm_ur5")
    runs = [
        ["arm_ur5", c, s, "ok", {"peak_error": [k * (1 + s) * 0.01] * 6, "steady_state_error": [0.001] * 6}]
        for c, k in {"nlpd": 2.0, "nlpid": 1.0, "pid": 1.0, "rnlpid": 0.5}.items()
        for s in range(4)
    ]
    data = {"schema": 1, "seeds": {"arm_ur5": [0, 1, 2, 3]}, "joints": {"arm_ur5": list(sc.robot.joints)}}
    return data | {"runs": runs, "robustness": {}}


def test_a_bench_report_with_arms_holds_the_cross_robot_table(tmp_path):
    """results/report.md carries the same table as docs/arms.md: a section after the summary whose table is the
    docs' block, row for row (one arm, hand-made runs); a sweep of no arm has no such section."""
    from nlhinf.analysis.report import bench_report
    from nlhinf.app.docs import Bench, block

    data = ur5_bench_data()
    report = bench_report(Bench(data).sweep, header="test", out=tmp_path, plots=False)
    section = report.split("## The paper's ranking on each arm\n", 1)[1].split("\n## ", 1)[0]
    table = [line for line in section.splitlines() if line.startswith("|")]
    assert table == [line for line in block("arms", data).splitlines() if line.startswith("|")], section
    assert len(table) == 3 and table[2].startswith("| `ur5` (6) | `arm_ur5` | 4 | 0.5 "), table
    two = {**data, "seeds": {"two_link": [0]}, "joints": {"two_link": ["shoulder", "elbow"]}}
    two["runs"] = [["two_link", c, 0, "ok", {"peak_error": [0.01, 0.01], "steady_state_error": [0.0, 0.0]}]
                   for c in ("pid", "nlpd")]  # fmt: skip
    assert "## The paper's ranking on each arm" not in bench_report(Bench(two).sweep, header="t", out=tmp_path,
                                                                    plots=False)  # fmt: skip
