"""nlhinf import-robot: a URDF becomes a robot whose numbers are the source's, which every controller drives,
whose card perturbs what it says, and whose dynamics equal Pinocchio's; what it cannot handle is one line."""

import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from nlhinf.app.cli import main
from nlhinf.app.robot_import import import_robot
from nlhinf.app.robot_sources import ERD_MODELS, erd_urdf
from nlhinf.app.scenario_files import load_scenario
from nlhinf.control.controllers import BUILTIN
from nlhinf.design.checked import make_design
from nlhinf.errors import ModelError
from nlhinf.loop.sim import simulate
from nlhinf.model.data import MJCF_DIR
from nlhinf.model.dynamics import RigidBodyDynamics
from nlhinf.model.plant import compile_perturbed
from nlhinf.model.robots import load_robot

# Three moving links and a welded tool: l1's inertia is diagonal, l2's has products of inertia (fullinertia),
# j2's origin is rotated, j3 is locked by the tests (--lock j3=0.4), the tool hangs on a fixed joint.
URDF = """<?xml version="1.0"?>
<robot name="test_arm">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="40" velocity="2"/>
    <dynamics damping="0.5" friction="0.3"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.0 0.01 0.12"/><mass value="2.345678901234567"/>
      <inertia ixx="0.0123456789012345" iyy="0.011" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0.05 0.25" rpy="1.5707963267948966 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="25" velocity="2"/>
    <dynamics damping="0.2" friction="0.1"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.15 0.0 0.02" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.002" iyy="0.0151" izz="0.0148" ixy="0.0007" ixz="-0.0003" iyz="0.0001"/></inertial>
  </link>
  <joint name="j3" type="revolute">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <link name="l3">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.7"/>
      <inertia ixx="0.0005" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="l3"/><child link="tool"/>
    <origin xyz="0.2 0 0" rpy="0 0.2 0"/>
  </joint>
  <link name="tool">
    <inertial><origin xyz="0.03 0 0"/><mass value="0.25"/>
      <inertia ixx="0.0001" iyy="0.0002" izz="0.0002" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
</robot>
"""
LOCK = {"j3": 0.4}


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    """The test arm imported once (without the design rule, which takes seconds): (URDF path, ImportResult)."""
    folder = tmp_path_factory.mktemp("import")
    urdf = folder / "arm.urdf"
    urdf.write_text(URDF)
    return urdf, import_robot(str(urdf), "tarm", folder / "out", locks=LOCK, rule=False)


def test_the_import_writes_a_robot_whose_moving_joints_are_the_free_hinges(imported):
    """j3 is locked and tool_joint fixed: two motors, the chain's end (the welded tool) is the flange."""
    _, result = imported
    robot = load_robot(str(result.card))
    assert robot.joints == ("j1", "j2") == result.joints
    assert robot.flange == "tool" and robot.payload_carriers == ("payload",)
    model = robot.spec().compile()
    assert model.nq == model.nv == model.nu == 2
    np.testing.assert_array_equal(model.actuator_ctrlrange, [[-40.0, 40.0], [-25.0, 25.0]])  # effort, not frcrange
    assert model.actuator_ctrllimited.tolist() == [1, 1]
    np.testing.assert_array_equal(model.dof_damping, [0.5, 0.2])
    np.testing.assert_array_equal(model.dof_frictionloss, [0.3, 0.1])
    assert model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert robot.runaway_torque == 20000.0  # 500 x the largest effort (40 N m)
    total = 2.345678901234567 + 1.5 + 0.7 + 0.25
    assert math.isclose(float(model.body_subtreemass[1]), total, rel_tol=1e-15)  # the welded links keep their mass


def test_every_inertial_number_is_the_sources_text(imported):
    """Bit for bit: each link's mass, centre of mass and inertia in the written MJCF are the URDF's strings
    (diaginertia where the products are zero, fullinertia in URDF's order otherwise), and the compiled
    masses equal the parsed source numbers exactly."""
    urdf, result = imported
    src = {el.get("name"): el.find("inertial") for el in ET.parse(urdf).getroot().findall("link")}
    out = {el.get("name"): el.find("inertial") for el in ET.parse(result.mjcf).getroot().iter("body")}
    model = mujoco.MjModel.from_xml_path(str(result.mjcf))
    for link in ("l1", "l2", "l3", "tool"):
        s, o = src[link], out[link]
        t = s.find("inertia")
        assert o.get("mass") == s.find("mass").get("value")
        assert o.get("pos").split() == s.find("origin").get("xyz").split()
        products = [t.get(k) for k in ("ixy", "ixz", "iyz")]
        if all(float(v) == 0 for v in products):
            assert o.get("diaginertia").split() == [t.get(k) for k in ("ixx", "iyy", "izz")]
        else:
            assert o.get("fullinertia").split() == [t.get(k) for k in ("ixx", "iyy", "izz")] + products
        b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, link)
        assert model.body_mass[b] == float(s.find("mass").get("value"))
    assert out["l2"].get("fullinertia") is not None


def _compiled(model, spec, target):
    """The compiled value of a card target's field, in the layout of the spec field it scales."""
    kind = {"body": mujoco.mjtObj.mjOBJ_BODY, "joint": mujoco.mjtObj.mjOBJ_JOINT}[target.kind]
    i = mujoco.mj_name2id(model, kind, target.name)
    if target.kind == "joint":
        dof = model.jnt_dofadr[i]
        field = {"damping": model.dof_damping, "frictionloss": model.dof_frictionloss}[target.attribute]
        return np.atleast_1d(field[dof])
    if target.attribute in ("mass", "ipos"):
        return np.atleast_1d({"mass": model.body_mass, "ipos": model.body_ipos}[target.attribute][i])
    r = np.zeros(9)
    mujoco.mju_quat2Mat(r, model.body_iquat[i])
    r = r.reshape(3, 3)
    tensor = r @ np.diag(model.body_inertia[i]) @ r.T
    if target.attribute == "fullinertia":
        return tensor[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]
    return np.diag(tensor)  # diaginertia written without a frame rotation: the body-frame diagonal


def test_each_parameter_of_the_imported_card_moves_the_compiled_plant_by_its_factor(imported):
    """F8 on the written card: a factor of 1.1 on one parameter scales its field of the compiled model by 1.1
    (rel 1e-12), and the card perturbs mass, centre of mass and inertia of every link, damping and friction."""
    _, result = imported
    robot = load_robot(str(result.card))
    assert set(robot.parameters) == {
        *(f"{k}_{b}" for k in ("m", "c", "I") for b in ("l1", "l2", "l3", "tool")),
        "b_j1", "b_j2", "fc_j1", "fc_j2",
    }  # fmt: skip
    assert [t.attribute for t in robot.parameters["I_l2"].targets] == ["fullinertia"]
    spec = robot.spec()
    for name, p in robot.parameters.items():
        (target,) = p.targets
        nominal = _compiled(compile_perturbed(robot, {name: 1.0}), spec, target)
        scaled = _compiled(compile_perturbed(robot, {name: 1.1}), spec, target)
        np.testing.assert_allclose(scaled, 1.1 * nominal, rtol=1e-12, atol=1e-15, err_msg=name)
        assert np.any(scaled != nominal), name


def test_every_controller_tracks_the_starter_scenario_of_the_imported_arm(imported):
    """Round trip import-robot -> load_scenario -> run: each built-in controller, 0.5 s of the starter scenario
    on seed 0, ends without divergence with finite torques and a tracking error below 0.05 rad."""
    _, result = imported
    scenario = load_scenario(result.scenario)
    assert scenario.robot.joints == ("j1", "j2")
    scenario = scenario.replace(
        timing=dict(duration=0.5), uncertainty=dict(bound_vertices=8, bound_configurations=5, bound_directions=8)
    )
    design = make_design(scenario)
    for controller in BUILTIN:
        tape = simulate(scenario=scenario, controller=controller, seed=0, design=design)
        assert not tape.diverged, (controller, tape.reason)
        assert np.all(np.isfinite(tape.tau)), controller
        assert np.abs(tape.q - tape.q_r).max() < 0.05, controller


def test_the_command_line_writes_the_three_files_and_names_the_next_step(tmp_path, capsys):
    (tmp_path / "arm.urdf").write_text(URDF)
    rc = main(["import-robot", str(tmp_path / "arm.urdf"), "--name", "cli_arm", "--out", str(tmp_path / "o"),
               "--lock", "j3=0.4", "--no-rule"])  # fmt: skip
    out = capsys.readouterr().out
    assert rc == 0
    for path in ("cli_arm.xml", "cli_arm.toml", "scenarios/cli_arm.toml"):
        assert (tmp_path / "o" / path).is_file()
    assert f"compare {tmp_path / 'o' / 'scenarios' / 'cli_arm.toml'}" in out


def _refused(tmp_path, capsys, urdf, *extra):
    (tmp_path / "bad.urdf").write_text(urdf)
    rc = main(["import-robot", str(tmp_path / "bad.urdf"), "--name", "bad", "--out", str(tmp_path), *extra])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.startswith("nlhinf: error: ") and err.count("\n") == 1, err
    return err


def _link(name):
    return (
        f'<link name="{name}"><inertial><mass value="1"/>'
        '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
    )


def _joint(name, kind, parent, child, extra=""):
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>{extra}</joint>'
    )


def _robot(*parts):
    return '<robot name="r"><link name="base"/>' + "".join(parts) + "</robot>"


@pytest.mark.parametrize(
    "urdf, extra, fragment",
    [
        (_robot(_link("a"), _joint("float", "floating", "base", "a")), (), "joint 'float' is floating"),
        (_robot(_link("a"), _joint("slide", "prismatic", "base", "a")), (), "joint 'slide' is prismatic"),
        (
            _robot(_link("a"), _link("b"), _joint("j1", "revolute", "base", "a"), _joint("j2", "revolute", "base", "b"),
                   _joint("j3", "revolute", "a", "b")),
            (), "link 'b' is the child of joints 'j2' and 'j3': a closed chain",
        ),
        (
            _robot(_link("a"), _link("b"), _joint("j1", "continuous", "base", "a"),
                   _joint("j2", "continuous", "base", "b")),
            (), "the chain branches at link 'base'",
        ),
        (
            _robot(_link("a"), _link("b"), _joint("j1", "continuous", "base", "a"),
                   _joint("j2", "continuous", "a", "b", '<mimic joint="j1"/>')),
            (), "joint 'j2' mimics another joint",
        ),
        (_robot(_link("a"), _joint("j1", "fixed", "base", "a")), (), "no revolute or continuous joint"),
        (_robot(_link("a"), _joint("j1", "continuous", "base", "a")), ("--lock", "jx=1"), "--lock jx"),
        (_robot(_link("a"), _joint("j1", "continuous", "base", "a")), ("--tip", "nowhere"), "--tip 'nowhere'"),
        ("<robot name='r'><link", (), "is not a readable URDF"),
    ],
)  # fmt: skip
def test_what_the_controllers_cannot_handle_is_refused_in_one_line_naming_it(tmp_path, capsys, urdf, extra, fragment):
    assert fragment in _refused(tmp_path, capsys, urdf, *extra, "--no-rule")


def _pinocchio(urdf, locks):
    """Pinocchio's model of ``urdf`` (a test dependency: skipped where ``pip install pin`` was not done),
    reduced at the welded joints ``locks``."""
    pin = pytest.importorskip("pinocchio", reason="Pinocchio (pip install pin) is the independent dynamics")
    model = pin.buildModelFromUrdf(str(urdf))
    if locks:
        q0 = pin.neutral(model)
        for joint, value in locks.items():
            q0[model.joints[model.getJointId(joint)].idx_q] = value
        model = pin.buildReducedModel(model, [model.getJointId(j) for j in locks], q0)
    return pin, model, model.createData()


def _dynamics_agree(urdf, card, locks, points=5, tol=1e-12):
    """M, C(q, qd) qd, the Christoffel matrix times qd, and G of nlhinf.model.dynamics against Pinocchio at
    random states; returns the largest relative difference."""
    robot = load_robot(str(card))
    dyn = RigidBodyDynamics(robot, robot.spec().compile(), viscous_friction=False)
    pin, pmodel, pdata = _pinocchio(urdf, locks)
    order = [pmodel.joints[pmodel.getJointId(j)].idx_v for j in robot.joints]
    assert sorted(order) == list(range(robot.n))
    at_q = [pmodel.joints[pmodel.getJointId(j)].idx_q for j in robot.joints]
    circle = [pmodel.joints[pmodel.getJointId(j)].nq == 2 for j in robot.joints]  # continuous: (cos, sin)
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(points):
        q, qd = rng.uniform(-1.5, 1.5, robot.n), rng.uniform(-2, 2, robot.n)
        qp, vp = pin.neutral(pmodel), np.zeros(robot.n)
        for i, (k, two) in enumerate(zip(at_q, circle)):
            qp[k : k + 1 + two] = (math.cos(q[i]), math.sin(q[i])) if two else (q[i],)
        vp[order] = qd
        dyn.update(q, qd)
        M = pin.crba(pmodel, pdata, qp)
        M = np.triu(M) + np.triu(M, 1).T
        G = pin.computeGeneralizedGravity(pmodel, pdata, qp)
        Cqd = pin.rnea(pmodel, pdata, qp, vp, np.zeros(robot.n)) - G
        ours_G = dyn.N - dyn.coriolis_product(qd, np.zeros(robot.n))
        pairs = [
            (dyn.M, M[np.ix_(order, order)]),
            (dyn.coriolis_product(qd, np.zeros(robot.n)), Cqd[order]),
            (dyn.coriolis_matrix() @ qd, Cqd[order]),
            (ours_G, G[order]),
        ]
        for ours, theirs in pairs:
            scale = max(1.0, np.abs(theirs).max())
            worst = max(worst, float(np.abs(ours - theirs).max() / scale))
    assert worst <= tol, worst
    return worst


def test_the_imported_arms_dynamics_equal_pinocchios(imported):
    """M, C qd and G of the imported test arm (locked j3, welded tool) equal Pinocchio's reduced model built
    from the same URDF to 1e-12 (relative to max(1, |value|))."""
    urdf, result = imported
    _dynamics_agree(urdf, result.card, LOCK)


#: The test arm with l2's inertial frame turned (roll, pitch, yaw) while its tensor keeps its products of
#: inertia: the one inertial the import computes (MuJoCo takes fullinertia in the body frame only).
TURNED_L2 = ('<origin xyz="0.15 0.0 0.02" rpy="0 0 0"/>', '<origin xyz="0.15 0.0 0.02" rpy="0.4 -0.3 1.1"/>')


def _rz_ry_rx(roll, pitch, yaw):
    """URDF's fixed-axis rotation Rz(yaw) Ry(pitch) Rx(roll), written out here apart from the import's."""
    cr, sr, cp, sp, cy, sy = (f(a) for a in (roll, pitch, yaw) for f in (math.cos, math.sin))
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def test_a_turned_inertial_frame_with_products_of_inertia_is_r_i_r_transpose_in_the_body_frame(tmp_path):
    """The body-frame tensor of a link whose <inertial> is turned by R is R I R^T (not R^T I R): the compiled
    principal inertia and its frame give back R I R^T to 1e-13 (relative: MuJoCo diagonalises it), and the
    arm's M, C qd and G equal Pinocchio's from the same URDF to 1e-12."""
    assert URDF.count(TURNED_L2[0]) == 1
    (tmp_path / "arm.urdf").write_text(URDF.replace(*TURNED_L2))
    result = import_robot(str(tmp_path / "arm.urdf"), "turned", tmp_path / "out", locks=LOCK, rule=False)
    model = mujoco.MjModel.from_xml_path(str(result.mjcf))
    b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "l2")
    frame = np.empty(9)
    mujoco.mju_quat2Mat(frame, model.body_iquat[b])
    frame = frame.reshape(3, 3)
    compiled = frame @ np.diag(model.body_inertia[b]) @ frame.T
    source = np.array([[0.002, 0.0007, -0.0003], [0.0007, 0.0151, 0.0001], [-0.0003, 0.0001, 0.0148]])
    R = _rz_ry_rx(0.4, -0.3, 1.1)
    want = R @ source @ R.T
    np.testing.assert_allclose(compiled, want, rtol=0, atol=1e-13 * np.abs(want).max())
    assert np.abs(R.T @ source @ R - want).max() > 1e-3 * np.abs(want).max()  # the turn matters here
    _dynamics_agree(tmp_path / "arm.urdf", result.card, LOCK)


FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


@pytest.mark.parametrize(
    "arm, options, welded",
    [
        ("ur5", {}, {}),
        ("panda", {"tip": "panda_hand"}, FINGERS),  # the fingers below the hand are welded at 0
        ("z1", {"locks": {"jointGripper": 0.0}}, {"jointGripper": 0.0}),
        ("ur10", {}, {}),
        ("so101", {"locks": {"gripper": 0.0}}, {"gripper": 0.0}),  # the jaw welded shut
    ],
)
def test_an_example_robot_data_arms_dynamics_equal_pinocchios(tmp_path, arm, options, welded):
    """The same equality on example-robot-data's UR5, Panda (fingers welded below the hand), Z1 (gripper
    locked), UR10 and SO-101 (jaw locked), as import-robot erd:NAME converts them; Pinocchio's model reduced
    at the same welds."""
    pytest.importorskip("cmeel", reason="example-robot-data (the [robots] extra) is not installed")
    assert arm in ERD_MODELS
    try:
        urdf = erd_urdf(arm)
    except ModelError as exc:
        pytest.skip(str(exc))
    result = import_robot(f"erd:{arm}", f"{arm}_t", tmp_path, rule=False, **options)
    _dynamics_agree(urdf, result.card, welded)


@pytest.mark.parametrize("shipped", ["two_link", "rm10"])
def test_an_mjcf_source_keeps_its_dynamics_exactly(tmp_path, shipped):
    """An MJCF source is rewritten from its compiled doubles: the shipped two_link and RM-10 imported give the
    same M (armature included), C(q, qd) qd and G as the originals (to 1e-13 relative), the source's home
    keyframe, and the RM-10's drivetrain (armature, damping, friction, torque limits) on the card and motors."""
    result = import_robot(str(MJCF_DIR / f"{shipped}.xml"), f"{shipped}_i", tmp_path, rule=False)
    original, imported_ = load_robot(shipped), load_robot(str(result.card))
    assert imported_.joints == original.joints
    m0, m1 = original.spec().compile(), imported_.spec().compile()
    np.testing.assert_array_equal(m1.actuator_ctrlrange, m0.actuator_ctrlrange)
    np.testing.assert_array_equal(m1.dof_frictionloss, m0.dof_frictionloss)
    home = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "home") for m in (m0, m1)]
    np.testing.assert_array_equal(m1.key_qpos[home[1]], m0.key_qpos[home[0]])  # the source's rest pose kept
    d0, d1 = (RigidBodyDynamics(r, m) for r, m in ((original, m0), (imported_, m1)))
    rng = np.random.default_rng(1)
    for _ in range(5):
        q, qd = rng.uniform(-1.5, 1.5, original.n), rng.uniform(-2, 2, original.n)
        d0.update(q, qd)
        d1.update(q, qd)
        np.testing.assert_allclose(d1.M, d0.M, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(d1.N, d0.N, rtol=1e-13, atol=1e-12)
    if shipped == "rm10":
        assert {f"Jr_{j}" for j in original.joints} <= set(imported_.parameters)


def _mjcf(body: str, extra: str = "") -> str:
    return (
        '<mujoco><worldbody><body name="a"><inertial pos="0 0 0.1" mass="1" diaginertia="0.01 0.01 0.01"/>'
        f"{body}</body></worldbody>{extra}</mujoco>"
    )


@pytest.mark.parametrize(
    "xml, fragment",
    [
        (_mjcf('<joint name="b" type="ball"/>'), "joint 'b' is a ball joint"),
        (_mjcf('<freejoint name="f"/>'), "joint 'f' is a free joint"),
        (_mjcf('<joint name="s" type="slide"/>'), "joint 's' is prismatic: the controllers drive hinges only"),
        (_mjcf('<joint name="h1"/><joint name="h2" axis="1 0 0"/>'), "body 'a' has 2 joints"),
        (
            _mjcf('<joint name="h"/><site name="s2" pos="0 0 1"/>',
                  '<tendon><spatial name="t"><site site="s1"/><site site="s2"/></spatial></tendon>')
            .replace("<worldbody>", '<worldbody><site name="s1"/>'),
            "tendon 't' ties moving links together",
        ),
        (
            _mjcf('<joint name="h"/>', '<equality><connect name="loop" body1="a" anchor="0 0 0"/></equality>'),
            "equality 'loop' ties moving links together (a closed chain",
        ),
    ],
)  # fmt: skip
def test_an_mjcf_source_the_controllers_cannot_handle_is_refused_in_one_line(tmp_path, capsys, xml, fragment):
    (tmp_path / "bad.xml").write_text(xml)
    rc = main(["import-robot", str(tmp_path / "bad.xml"), "--name", "bad", "--out", str(tmp_path), "--no-rule"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and err.startswith("nlhinf: error: "), err
    assert fragment in err


def test_the_scalar_rules_r_is_the_square_of_its_weight(imported, monkeypatch):
    """The test arm's inertias spread less than PER_JOINT_SPREAD, so the rule's R is w_u^2 I (scalar), not w_u I:
    with the rule's search replaced by a known w_u = 7.3 (and epsilon = 0.02) the rule gives R = 53.29 and that
    epsilon for the imported starter (the slow test below runs the search itself, and writes the file)."""
    import nlhinf.design.checked as checked
    from nlhinf.app.robot_import import rule_design

    monkeypatch.setattr(checked, "min_control_weight", lambda *args, **kwargs: 7.3)
    monkeypatch.setattr(checked, "min_boundary_layer", lambda *args, **kwargs: 0.02)
    scenario = load_scenario(imported[1].scenario)
    assert checked.joint_weight_scales(scenario, 1.0).min() * checked.PER_JOINT_SPREAD >= 1.0  # the scalar branch
    assert rule_design(imported[1].scenario) == (53.29, 0.02)


@pytest.mark.parametrize("lightest, R", [(0.1, 53.29), (0.099, [53.29, 17.0528])])
def test_the_per_joint_rule_starts_where_the_inertias_spread_more_than_ten_times(imported, monkeypatch, lightest, R):
    """The per-joint R is written where the smallest of the inertia scales at p = 1 (two digits: m_min / m_i)
    times PER_JOINT_SPREAD falls below one: 0.1 (a spread of 10) keeps the scalar w_u^2 I, 0.099 the next
    value written, gives w_u^2 s_i with the scales at the rule's p (here a stand-in 1 and 0.32)."""
    import nlhinf.design.checked as checked
    from nlhinf.app.robot_import import rule_design

    monkeypatch.setattr(
        checked, "joint_weight_scales", lambda sc, p=0.5: np.array([1.0, lightest if p == 1.0 else 0.32])
    )
    monkeypatch.setattr(checked, "min_control_weight", lambda *args, **kwargs: 7.3)
    monkeypatch.setattr(checked, "min_boundary_layer", lambda *args, **kwargs: 0.02)
    assert rule_design(imported[1].scenario) == (R, 0.02)


@pytest.mark.slow
def test_the_starter_scenario_takes_r_and_epsilon_from_the_1khz_rule(tmp_path):
    """With the rule (the default), the starter's R is w_u^2 I for a two-digit w_u and its sampled loop is
    predicted stable for every controller designed at it (nlhinf.design.checked.prepare)."""
    from nlhinf.design.checked import prepare

    (tmp_path / "arm.urdf").write_text(URDF)
    result = import_robot(str(tmp_path / "arm.urdf"), "rule_arm", tmp_path / "o", locks=LOCK)
    scenario = load_scenario(result.scenario)
    R = scenario.weights.R
    wu = math.sqrt(R[0, 0])
    np.testing.assert_array_equal(R, R[0, 0] * np.eye(2))
    assert float(f"{wu:.2g}") == pytest.approx(wu, rel=1e-12) and R[0, 0] != 0.16
    _, prediction = prepare(scenario)
    assert not prediction.unstable()


TWO_LINK_CARD = (MJCF_DIR / "two_link.toml").read_text()
TWO_LINK_XML = (MJCF_DIR / "two_link.xml").read_text()


@pytest.mark.parametrize(
    "card_edit, xml_edit, fragment",
    [
        (('joints = ["shoulder", "elbow"]', 'joints = ["elbow", "shoulder"]'), None,
         "joint 'elbow' is hinge number 1, card position 0"),
        (('position_sensors = ["shoulder_pos", "elbow_pos"]', 'position_sensors = ["elbow_pos", "shoulder_pos"]'),
         None, "sensor 'elbow_pos' is not the jointpos of joint 'shoulder'"),
        (('position_sensors = ["shoulder_pos", "elbow_pos"]', 'position_sensors = ["shoulder_vel", "elbow_pos"]'),
         None, "sensor 'shoulder_vel' is not the jointpos of joint 'shoulder'"),
        (None, ('<motor name="elbow" joint="elbow" class="two_link"/>',
                '<position name="elbow" joint="elbow" kp="10"/>'),
         "actuator 'elbow' is not a <motor> on joint 'elbow'"),
        (None, ('<motor name="elbow" joint="elbow" class="two_link"/>',
                '<motor name="elbow" joint="shoulder" class="two_link"/>'),
         "actuator 'elbow' is not a <motor> on joint 'elbow'"),
        (None, ('<joint name="elbow"/>', '<joint name="elbow"/><joint name="extra" axis="1 0 0"/>'),
         "has 3 degrees of freedom, the card 2 joints"),
        (None, ('<flag contact="disable"/>', ""), None),  # visual geoms only (contype 0): no contact to fear
    ],
)  # fmt: skip
def test_a_model_outside_the_contract_is_refused_at_load_in_one_line(tmp_path, card_edit, xml_edit, fragment):
    """mjcf/README.md's contract, checked when the card loads: hinges in card order and every dof on the card,
    one torque motor per joint, jointpos / jointvel sensors of the joint at the same position."""
    card, xml = TWO_LINK_CARD, TWO_LINK_XML
    if card_edit:
        assert card_edit[0] in card
        card = card.replace(*card_edit)
    if xml_edit:
        assert xml_edit[0] in xml
        xml = xml.replace(*xml_edit)
    (tmp_path / "two_link.xml").write_text(xml)
    (tmp_path / "c.toml").write_text(card)
    if fragment is None:
        assert load_robot(str(tmp_path / "c.toml")).n == 2
        return
    with pytest.raises(ModelError) as exc:
        load_robot(str(tmp_path / "c.toml"))
    assert fragment in str(exc.value) and "\n" not in str(exc.value)


def test_a_model_whose_geoms_can_collide_is_refused_unless_contacts_are_off(tmp_path):
    xml = TWO_LINK_XML.replace('<flag contact="disable"/>', "").replace(
        '<geom name="link2" class="visual"', '<geom name="link2" class="visual" contype="1" conaffinity="1"'
    )
    (tmp_path / "two_link.xml").write_text(xml)
    (tmp_path / "c.toml").write_text(TWO_LINK_CARD)
    with pytest.raises(ModelError, match="geom link2 can collide: disable contacts"):
        load_robot(str(tmp_path / "c.toml"))


#: The arms shipped in mjcf/, each imported from its carried URDF (mjcf/urdf/, meshes stripped) with these options.
SHIPPED = {
    "ur5": ({}, {}),
    "panda": ({"tip": "panda_hand"}, FINGERS),
    "z1": ({"locks": {"jointGripper": 0.0}}, {"jointGripper": 0.0}),
    "ur10": ({}, {}),
    "so101": ({"locks": {"gripper": 0.0}}, {"gripper": 0.0}),
}


@pytest.mark.parametrize("arm", sorted(SHIPPED))
def test_a_shipped_arm_is_what_import_robot_writes_from_its_carried_urdf(tmp_path, arm):
    """mjcf/ARM.xml and mjcf/ARM.toml are byte for byte what import-robot writes from mjcf/urdf/ARM.urdf (so
    a change to the converter shows up here), and the shipped starter scenario loads."""
    options, _ = SHIPPED[arm]
    result = import_robot(str(MJCF_DIR / "urdf" / f"{arm}.urdf"), arm, tmp_path, rule=False, **options)
    assert result.mjcf.read_text() == (MJCF_DIR / f"{arm}.xml").read_text()
    assert result.card.read_text() == (MJCF_DIR / f"{arm}.toml").read_text()
    scenario = load_scenario(MJCF_DIR / "scenarios" / f"{arm}.toml")
    assert scenario.robot.name == arm and scenario.robot.joints == result.joints


@pytest.mark.parametrize("arm", sorted(SHIPPED))
def test_a_shipped_arms_dynamics_equal_pinocchios_from_its_carried_urdf(arm):
    """M, C(q, qd) qd and G of each shipped arm equal Pinocchio's model of its carried URDF (reduced at the same
    welds) to 1e-12, relative to max(1, |value|)."""
    _, welded = SHIPPED[arm]
    _dynamics_agree(MJCF_DIR / "urdf" / f"{arm}.urdf", load_robot(arm).card_path, welded)


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["erd:nothing"], "erd:nothing is not in example-robot-data"),
        (["missing.urdf"], "missing.urdf: no such file"),
        (["x.urdf", "--lock", "j1"], "--lock 'j1': give JOINT=VALUE"),
        (["x.urdf", "--name", "bad/name"], "--name 'bad/name' must be 1-100 letters"),
    ],
)
def test_a_bad_source_or_option_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch, argv, fragment):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "x.urdf").write_text(_robot(_link("a"), _joint("j1", "continuous", "base", "a")))
    name = [] if "--name" in argv else ["--name", "ok"]
    rc = main(["import-robot", *argv, *name, "--no-rule"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and err.startswith("nlhinf: error: "), err
    assert fragment in err


# --- the writer's rules at their edges (boundary_flips, app/robot_import.py) ---------------------------------

_UP = float(np.nextafter(0.5, 1.0))


def _urdf_joint(**numbers):
    """A revolute URDF joint about z with the given numbers (strings, as the source writes them)."""
    from nlhinf.app.robot_import import _Joint

    return _Joint("j", "revolute", "a", "b", ["0", "0", "0"], ["0", "0", "0"], ["0", "0", "1"], **numbers)


@pytest.mark.parametrize(("upper", "ranged"), [("0.4", False), ("0.5", False), (repr(_UP), True)])
def test_a_joint_range_is_written_and_its_rest_pose_kept_inside_only_when_lower_is_below_upper(upper, ranged):
    """_joint_xml's and _home's lower < upper: a revolute joint whose limits are equal (0.5, 0.5), or reversed,
    is written without a range and rests at 0; one float of width gives a range, and the rest pose its
    lower end (a tenth of the width inside rounds to 0.5)."""
    from nlhinf.app.robot_import import _home, _joint_xml

    j = _urdf_joint(lower="0.5", upper=upper)
    assert ("range=" in _joint_xml(j, "j")) is ranged
    assert _home([j]) == [0.5 if ranged else 0.0]


@pytest.mark.parametrize(("upper", "rest"), [("0.4", 0.0), ("0.5", 0.5), ("0.6", 0.5)])
def test_a_joint_whose_range_excludes_zero_rests_at_its_nearest_limit_even_of_zero_width(upper, rest):
    """_rest's lo <= hi: a range of zero width (0.5, 0.5) excludes 0, so the rest is its limit 0.5, as for
    (0.5, 0.6); a reversed range (0.5, 0.4) is no range, and the rest is 0."""
    from nlhinf.app.robot_import import _rest

    assert _rest(_urdf_joint(lower="0.5", upper=upper)) == rest


_BELOW_2, _ABOVE_2 = float(np.nextafter(-2.0, -3.0)), float(np.nextafter(-2.0, 0.0))


@pytest.mark.parametrize(("home", "goal"), [(_BELOW_2, "up"), (-2.0, 0.75), (_ABOVE_2, "home")])
def test_a_goal_may_end_exactly_a_tenth_of_the_range_below_the_upper_limit(home, goal):
    """_goal's home + amplitude <= hi - margin: range (-3.75, 1.25), margin 0.5, a move of 2.75 from -2 ends at
    0.75, the margin's edge itself, and is taken upwards; one float further down it is taken too; one float
    higher it is not, and down does not fit either (-4.75 < -3.25): the goal is home."""
    from nlhinf.app.robot_import import _goal

    got = _goal(_urdf_joint(lower="-3.75", upper="1.25"), home, 2.75)
    assert got == {"up": home + 2.75, "home": home}.get(goal, goal)


_BELOW2, _ABOVE2 = float(np.nextafter(2.0, 0.0)), float(np.nextafter(2.0, 3.0))


@pytest.mark.parametrize(("home", "goal"), [(_BELOW2, "home"), (2.0, -0.75), (_ABOVE2, "down")])
def test_a_goal_may_end_exactly_a_tenth_of_the_range_above_the_lower_limit(home, goal):
    """_goal's home - amplitude >= lo + margin: range (-1.25, 3.75), margin 0.5, a move of 2.75 that cannot go
    up (4.75 > 3.25); from 2 it ends at -0.75, the margin's edge itself, and is taken; one float lower,
    neither way fits and the goal is home; one float higher, down."""
    from nlhinf.app.robot_import import _goal

    got = _goal(_urdf_joint(lower="-1.25", upper="3.75"), home, 2.75)
    assert got == {"home": home, "down": home - 2.75}.get(goal, goal)


def test_an_effort_limit_of_zero_is_no_effort_limit_for_the_runaway_bound():
    """_runaway's effort > 0: joints whose efforts are 0 (or none) give the 1e6 N m fallback, not 500 x 0; a
    positive effort beside a 0 counts (500 x 2 N m)."""
    from nlhinf.app.robot_import import _Emitted, _runaway

    assert _runaway(_Emitted(joints=[_urdf_joint(effort="0"), _urdf_joint()]))[0] == 1e6
    limit, why = _runaway(_Emitted(joints=[_urdf_joint(effort="0"), _urdf_joint(effort="2")]))
    assert limit == 1000.0 and why == "500 times the largest effort limit (2 N m)"


@pytest.mark.parametrize(("count", "cut"), [(6, False), (7, True)])
def test_the_welded_joints_note_shows_six_names_whole(count, cut):
    """_above_note's len(welded) > 6: six welded joints are all named; seven, the first six and ', ...'."""
    from nlhinf.app.robot_import import _above_note

    names = [f"w{i}" for i in range(count)]
    (note,) = _above_note(names)
    assert note.endswith(f"({', '.join(names[:6])}{', ...' if cut else ''})")
    assert note.startswith(f"--base: {count} joints above the base")


@pytest.mark.parametrize(("count", "cut"), [(4, False), (5, True)])
def test_a_cycle_of_links_is_named_with_four_links_whole(count, cut):
    """_check_connected's len(lost) > 4: four links the root does not reach are all named in the refusal;
    five, the first four and ', ...'."""
    from nlhinf.app.robot_import import _check_connected, _Tree

    lost = [f"l{i}" for i in range(count)]
    tree = _Tree("arm", "base", dict.fromkeys(["base", *lost]), {})
    with pytest.raises(ModelError, match="is not connected") as refused:
        _check_connected(tree)
    assert f"({', '.join(lost[:4])}{', ...' if cut else ''}), which" in str(refused.value)


@pytest.mark.parametrize(
    ("offset", "drawn"),
    [(float(np.nextafter(1e-6, 0.0)), False), (1e-6, False), (float(np.nextafter(1e-6, 1.0)), True)],
)
def test_a_link_is_drawn_only_to_a_joint_more_than_a_micrometre_away(offset, drawn):
    """_drawn's hypot(xyz) > 1e-6: a child joint 1 um from its link's origin (or less) draws no capsule; one
    float further, one."""
    from nlhinf.app.robot_import import _drawn, _Joint, _Tree

    j = _Joint("j", "revolute", "a", "b", [repr(offset), "0", "0"], ["0", "0", "0"], ["0", "0", "1"])
    tree = _Tree("arm", "a", {}, {"b": j}, children={"a": [j]})
    assert len(_drawn(tree, "a", 0.02, "")) == int(drawn)


@pytest.mark.parametrize(("text", "ok"), [("0", False), ("5e-324", True), ("1,0", False), ("2,3.5", True)])
def test_a_torque_limit_must_be_above_zero(text, ok):
    """parse_torque_limits' v > 0: a limit of 0 N m is refused (one of several too), the least positive float
    taken."""
    from nlhinf.app.robot_import import parse_torque_limits

    if ok:
        assert parse_torque_limits(text) == [float(v) for v in text.split(",")]
    else:
        with pytest.raises(ModelError, match="each a finite number above 0"):
            parse_torque_limits(text)


@pytest.mark.parametrize(("length", "ok"), [(0, False), (1, True), (1000, True), (1001, False)])
def test_a_tip_name_is_one_to_a_thousand_characters(length, ok):
    """_check_options' 0 < len(text) <= 1000: --tip names of 1 and 1000 characters are taken, 0 and 1001
    refused in one line."""
    from nlhinf.app.robot_import import _check_options

    if ok:
        assert _check_options("arm", "t" * length, {}) is None
    else:
        with pytest.raises(ModelError, match="a link or joint name is 1-1000 printable characters"):
            _check_options("arm", "t" * length, {})


@pytest.mark.parametrize(("welded", "refused"), [(("f1", "f2"), False), (("f1",), True)])
def test_a_coupling_within_one_rigid_group_is_dropped_and_one_across_two_refused(welded, refused):
    """_drop_couplings' len(groups) > 1: a tendon between two fingers both welded (fixed joints) below the link
    'hand' ties one rigid group, and is dropped with its name; with one finger on a moving hinge it ties two
    groups and is refused."""
    from nlhinf.app.robot_import import _drop_couplings, _Joint, _Tree

    def joint(child, kind):
        return _Joint(f"to_{child}", kind, "hand", child, ["0"] * 3, ["0"] * 3, ["0", "0", "1"])

    into = {c: joint(c, "fixed" if c in welded else "revolute") for c in ("f1", "f2")}
    tree = _Tree("arm", "hand", dict.fromkeys(["hand", "f1", "f2"]), into, couplings=[("tendon 't'", {"f1", "f2"})])
    if refused:
        with pytest.raises(ModelError, match="tendon 't' ties moving links together"):
            _drop_couplings(tree)
    else:
        assert _drop_couplings(tree) == ["tendon 't'"]


_COUPLED = """<mujoco><worldbody>
  <body name="a"><joint name="j0"/><geom size=".1" mass="1"/>
    <body name="b" pos="0 0 .5"><joint name="j1"/><geom size=".1" mass="1"/></body>
  </body></worldbody>
  <tendon><fixed name="t0"><joint joint="j0" coef="1"/></fixed>
    <fixed name="t1"><joint joint="j1" coef="1"/></fixed></tendon>
  <equality><joint name="ej" joint1="j0" joint2="j1"/><tendon name="et" tendon1="t0" tendon2="t1"/>
    <connect name="ec" body1="a" anchor="0 0 0"/></equality>
</mujoco>"""


def test_the_couplings_of_an_mjcf_count_its_first_joint_tendon_and_the_world_body():
    """_equality_bodies' i >= 0 and _couplings' b >= 0 (MuJoCo's -1 is 'none', 0 a valid id): an equality on
    joints 0 and 1, or on tendons 0 and 1, ties bodies a and b (joint 0's and tendon 0's body counted); a
    connect of a to the world ties a and the world body (id 0), named, not read as a flex."""
    from nlhinf.app.robot_import import _couplings, _equality_bodies

    model = mujoco.MjModel.from_xml_string(_COUPLED)
    assert [_equality_bodies(model, e) for e in range(model.neq)] == [{1, 2}, {1, 2}, {0, 1}]
    couplings = dict(_couplings(model, ["world", "a", "b"]))
    assert couplings["equality 'ec'"] == {"world", "a"} and couplings["equality 'ej'"] == {"a", "b"}


def test_a_massless_welded_body_of_an_mjcf_has_no_inertial(tmp_path):
    """read_mjcf's body_mass > 0: a body of mass 0 exactly (welded, no geom, parent of a moving link) is read
    with no inertial (None), the moving link below it with its mass."""
    from nlhinf.app.robot_import import read_mjcf

    path = tmp_path / "arm.xml"
    path.write_text(
        '<mujoco model="arm"><worldbody><body name="base"><geom size=".1" mass="2"/><body name="mid" pos="0 0 .1">'
        '<body name="link" pos="0 0 .2"><joint name="j"/><geom size=".05" mass="0.5"/></body></body></body>'
        "</worldbody></mujoco>"
    )
    tree = read_mjcf(path)
    assert tree.inertials["mid"] is None
    assert float(tree.inertials["link"].mass) == 0.5


@pytest.mark.parametrize(("ctrlrange", "limit"), [("0 1", None), ("-5e-324 1", "5e-324"), ("-2 1", "1.0")])
def test_a_drive_bound_of_zero_is_no_torque_limit(ctrlrange, limit):
    """_drive's b > 0: a motor whose ctrlrange reaches 0 on one side ([0, 1]: its smaller side 0) bounds
    nothing, and the joint has no torque limit from the source; the least positive float is a limit, and
    [-2, 1] gives its smaller side, 1 N m."""
    from nlhinf.app.robot_import import _drive

    model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><joint name="j"/><geom size=".1"/></body></worldbody><actuator>'
        f'<motor joint="j" ctrllimited="true" ctrlrange="{ctrlrange}"/></actuator></mujoco>'
    )
    assert _drive(model, 0)[:2] == ((limit, "the motor's ctrlrange") if limit else (None, "none in the source"))


def test_a_velocity_limit_of_zero_is_no_velocity_limit(tmp_path):
    """_import's velocity > 0: a URDF joint whose velocity is 0 has
    no velocity limit (None, so --bench asks nothing of it); 2 rad/s and the least positive float are limits."""
    text = URDF.replace('effort="40" velocity="2"', 'effort="40" velocity="0"', 1)
    text = text.replace('effort="25" velocity="2"', 'effort="25" velocity="5e-324"', 1)
    (tmp_path / "arm.urdf").write_text(text)
    result = import_robot(str(tmp_path / "arm.urdf"), "varm", tmp_path / "out", rule=False)
    assert result.velocity_limits == (None, 5e-324, 2.0)


@pytest.mark.parametrize("axis", ["", "<axis/>"])
def test_a_urdf_joint_without_its_axis_turns_about_x(tmp_path, axis):
    """The URDF's default axis is (1, 0, 0) (fresh set 5, p2: MJCF's default (0, 0, 1) read instead passed every
    test, since every joint of the shipped and test URDFs names its axis). A joint with no ``<axis>``, or one
    without ``xyz``, imports as turning about x in its frame; its gravity torque shows it: the link's centre of
    mass 0.2 m off the joint along y under gravity -z weighs m g y = 2 * 9.81 * 0.2 N m about x, nothing about z."""
    link = (
        '<link name="a"><inertial><origin xyz="0 0.2 0"/><mass value="2"/>'
        '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
    )
    joint = f'<joint name="j" type="continuous"><parent link="base"/><child link="a"/>{axis}</joint>'
    (tmp_path / "arm.urdf").write_text(_robot(link, joint))
    result = import_robot(str(tmp_path / "arm.urdf"), "axis_arm", tmp_path / "out", rule=False)
    model = mujoco.MjModel.from_xml_path(str(result.mjcf))
    assert model.jnt_axis[0].tolist() == [1.0, 0.0, 0.0]
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert data.qfrc_bias[0] == pytest.approx(2 * 9.81 * 0.2, rel=1e-9)
