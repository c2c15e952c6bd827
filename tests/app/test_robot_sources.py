"""Where import-robot finds an arm: MJCF with MuJoCo's own meaning of its actuators (a servo's ctrlrange is an
angle, not a torque), MuJoCo Menagerie (a checkout, the package, a failed download), any URDF of
example-robot-data (an arm on a torso by --base), and the refusals that name their fix."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from nlhinf.app import robot_sources
from nlhinf.app.cli import main
from nlhinf.app.robot_import import import_robot
from nlhinf.errors import ModelError
from nlhinf.model.dynamics import RigidBodyDynamics
from nlhinf.model.robots import load_robot

from .test_robot_import import _dynamics_agree

MENAGERIE = Path(__file__).parent.parent.parent / "mjcf" / "menagerie"


def _one_line(capsys, argv):
    rc = main(argv)
    err = capsys.readouterr().err
    assert rc == 2, err
    assert err.startswith("nlhinf: error: ") and err.count("\n") == 1, err
    return err


def _motor_limits(card) -> np.ndarray:
    model = load_robot(str(card)).spec().compile()
    assert np.all(model.actuator_gaintype == 0) and np.all(model.actuator_biastype == 0)  # torque motors
    assert np.all(model.actuator_gear[:, 0] == 1)
    return model.actuator_ctrlrange[:, 1]


def _source_agrees(source, card, tol=1e-12, points=6):
    """M (armature included) and the bias at rest and in motion of the imported card equal MuJoCo's own on the
    source file (mj_fullM, mj_rne), at random joint positions inside the limits, the joints the import welded at
    the source's qpos0; returns the largest relative difference."""
    robot = load_robot(str(card))
    src = mujoco.MjModel.from_xml_path(str(source))
    sdata = mujoco.MjData(src)
    dofs = [src.jnt_dofadr[mujoco.mj_name2id(src, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in robot.joints]
    qadr = [src.jnt_qposadr[mujoco.mj_name2id(src, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in robot.joints]
    dyn = RigidBodyDynamics(robot, robot.spec().compile(), viscous_friction=False)
    imported = dyn.model
    rng, worst = np.random.default_rng(3), 0.0
    rest = np.zeros(src.nq)  # where the import welds a joint off the chain: 0, or its nearest limit
    for j in np.flatnonzero(src.jnt_limited):
        rest[src.jnt_qposadr[j]] = np.clip(0.0, *src.jnt_range[j])
    lo, hi = imported.jnt_range[:, 0], imported.jnt_range[:, 1]
    limited = imported.jnt_limited.astype(bool)
    for _ in range(points):
        q = np.where(limited, rng.uniform(lo, hi), rng.uniform(-np.pi, np.pi, robot.n))
        qd = rng.uniform(-1.5, 1.5, robot.n)
        sdata.qpos[:], sdata.qvel[:] = rest, 0.0
        sdata.qpos[qadr], sdata.qvel[dofs] = q, qd
        mujoco.mj_forward(src, sdata)
        M = np.zeros((src.nv, src.nv))
        mujoco.mj_fullM(src, sdata, M)
        bias = np.zeros(src.nv)
        mujoco.mj_rne(src, sdata, 0, bias)
        dyn.update(q, qd)
        for ours, theirs in ((dyn.M, M[np.ix_(dofs, dofs)]), (dyn.N, bias[dofs])):
            worst = max(worst, float(np.abs(ours - theirs).max() / max(1.0, np.abs(theirs).max())))
    assert worst <= tol, worst
    return worst


@pytest.mark.parametrize(
    "spec, options, limits",
    [
        ("kinova_gen3", {}, [105] * 4 + [52] * 3),  # <position ... forcerange="-105 105"> by default class
        ("ufactory_lite6", {}, [50, 50, 32, 32, 32, 20]),
        ("ufactory_xarm7/xarm7_nohand", {}, [50, 50, 30, 30, 30, 20, 20]),
        ("trossen_wx250s", {"tip": "wx250s/gripper_link"}, None),  # slide fingers welded below the tip
        ("ufactory_xarm7", {"tip": "xarm_gripper_base_link"}, [50, 50, 30, 30, 30, 20, 20]),  # tendon dropped
    ],
)
def test_a_menagerie_arm_imports_with_its_forcerange_as_torque_limit_and_mujocos_dynamics(
    tmp_path, spec, options, limits
):
    """Position servos become torque motors whose limit is the servo's forcerange (not its ctrlrange, an
    angle); M and the bias equal MuJoCo's on the source file to 1e-12."""
    result = import_robot(f"menagerie:{spec}", "arm", tmp_path, rule=False, menagerie=str(MENAGERIE), **options)
    source = robot_sources.menagerie_mjcf(spec, str(MENAGERIE))
    src = mujoco.MjModel.from_xml_path(str(source))
    expected = limits or [float(np.abs(src.actuator_forcerange[a]).min()) for a in range(len(result.joints))]
    np.testing.assert_array_equal(_motor_limits(result.card), expected)
    assert any("position servos are replaced by torque motors" in n for n in result.notes)
    _source_agrees(source, result.card)


def test_a_source_without_torque_limits_says_so_and_takes_them_from_the_option(tmp_path, capsys):
    """The iiwa 14's MJCF has no forcerange: the import says so in one line and runs unlimited, and
    --torque-limits gives the maker's (320/320/176/176/110/40/40 N m)."""
    argv = ["import-robot", "menagerie:kuka_iiwa_14", "--menagerie", str(MENAGERIE), "--no-rule"]
    assert main([*argv, "--name", "iiwa", "--out", str(tmp_path / "a")]) == 0
    out = capsys.readouterr().out
    assert "note: no torque limit in the source for joint1, joint2, joint3, joint4, joint5, joint6, joint7" in out
    assert "--torque-limits" in out
    assert np.all(load_robot(str(tmp_path / "a" / "iiwa.toml")).spec().compile().actuator_ctrllimited == 0)
    maker = "320,320,176,176,110,40,40"
    assert main([*argv, "--name", "iiwa", "--out", str(tmp_path / "b"), "--torque-limits", maker]) == 0
    assert "no torque limit" not in capsys.readouterr().out
    np.testing.assert_array_equal(_motor_limits(tmp_path / "b" / "iiwa.toml"), [320, 320, 176, 176, 110, 40, 40])
    assert "# From --torque-limits." in (tmp_path / "b" / "iiwa.toml").read_text()
    err = _one_line(capsys, [*argv, "--name", "iiwa", "--out", str(tmp_path / "c"), "--torque-limits", "320,320"])
    assert "gives 2 values for 7 moving joints" in err
    for bad in ("320,-1", "a,b", "320,nan", "0"):
        assert "each a finite number above 0" in _one_line(capsys, [*argv, "--name", "i", "--torque-limits", bad])


MOTOR_MJCF = """<mujoco><worldbody><body name="l1"><joint name="j1" axis="0 1 0" {joint}/>
<inertial pos="0.2 0 0" mass="1" diaginertia="0.01 0.01 0.01"/></body></worldbody>
<actuator>{actuator}</actuator></mujoco>"""


@pytest.mark.parametrize(
    "joint, actuator, limit, servo",
    [
        ("", '<motor joint="j1" gear="2" ctrlrange="-3 3"/>', 6.0, None),  # ctrlrange x gear
        ("", '<general joint="j1" gear="2" gainprm="1.5" ctrlrange="-3 3"/>', 9.0, None),  # x gain
        ("", '<motor joint="j1" gear="2" ctrlrange="-3 3" forcerange="-2 2"/>', 4.0, None),  # the tighter
        ("", '<motor joint="j1" ctrlrange="-3 4"/>', 3.0, None),  # asymmetric: the smaller side
        ("", '<motor joint="j1" ctrlrange="-30 30" forcerange="-5 8"/>', 5.0, None),  # of a forcerange too
        ('actuatorfrcrange="-6 4"', '<motor joint="j1" ctrlrange="-30 30"/>', 4.0, None),  # and of the joint's
        ('actuatorfrcrange="-5 5"', '<motor joint="j1" ctrlrange="-30 30"/>', 5.0, None),  # the joint's clamp
        ("", '<position joint="j1" kp="100" ctrlrange="-1.5 1.5"/>', None, "position"),  # an angle: no limit
        ("", '<position joint="j1" kp="100" kv="5" ctrlrange="-1 1" forcerange="-7 7"/>', 7.0, "position"),
        ("", '<velocity joint="j1" kv="10" ctrlrange="-2 2"/>', None, "velocity"),
        ("", '<intvelocity joint="j1" kp="10" actrange="-1 1"/>', None, "intvelocity"),
        ("", '<general joint="j1" biastype="affine" biasprm="0 -3 -1" ctrlrange="-1 1"/>', None, "general"),
        ('actuatorfrcrange="-5 5"', '<position joint="j1" kp="100" ctrlrange="-1.5 1.5"/>', 5.0, "position"),
    ],
)
def test_every_mujoco_actuator_kind_maps_to_the_torque_limit_the_physics_means(tmp_path, joint, actuator, limit, servo):
    (tmp_path / "a.xml").write_text(MOTOR_MJCF.format(joint=joint, actuator=actuator))
    result = import_robot(str(tmp_path / "a.xml"), "a", tmp_path / "out", rule=False)
    model = load_robot(str(result.card)).spec().compile()
    if limit is None:
        assert not model.actuator_ctrllimited[0]
        assert any("no torque limit in the source for j1" in n for n in result.notes)
    else:
        assert model.actuator_ctrlrange[0].tolist() == [-limit, limit]
    assert any(f"{servo} servos are replaced" in n for n in result.notes) == (servo is not None)


def test_a_lock_welds_a_slide_finger_and_a_hinge_anchored_off_its_body_origin(tmp_path):
    """--lock on both slide fingers of the wx250s imports (no --tip needed), and a hinge with pos= locked at an
    angle rotates its body about that point: the import equals MuJoCo's source at the same joint values."""
    opts = {"menagerie": str(MENAGERIE), "rule": False}
    result = import_robot(
        "menagerie:trossen_wx250s", "wx", tmp_path, locks={"left_finger": 0.02, "right_finger": -0.02}, **opts
    )
    assert result.joints == ("waist", "shoulder", "elbow", "forearm_roll", "wrist_angle", "wrist_rotate")
    xml = """<mujoco><worldbody><body name="a"><joint name="j1" axis="0 0 1"/>
    <inertial pos="0.3 0 0" mass="2" diaginertia="0.02 0.03 0.04"/>
    <body name="b" pos="0.5 0 0"><joint name="j2" axis="0 1 0" pos="0.1 0.05 0"/>
    <inertial pos="0.2 0 0.1" mass="1" diaginertia="0.01 0.02 0.01"/>
    <body name="c" pos="0.4 0 0"><joint name="j3" axis="0 0 1" pos="0.05 0 0.02"/>
    <inertial pos="0.1 0 0" mass="0.5" diaginertia="0.002 0.001 0.002"/></body></body></body></worldbody></mujoco>"""
    (tmp_path / "anch.xml").write_text(xml)
    locked = import_robot(str(tmp_path / "anch.xml"), "an", tmp_path / "o", locks={"j2": 0.7}, rule=False)
    src = mujoco.MjModel.from_xml_path(str(tmp_path / "anch.xml"))
    robot = load_robot(str(locked.card))
    dyn = RigidBodyDynamics(robot, robot.spec().compile(), viscous_friction=False)
    d = mujoco.MjData(src)
    for q in ([0.3, -0.8], [1.2, 2.0]):
        d.qpos[:], d.qvel[:] = [q[0], 0.7, q[1]], [0.4, 0.0, -0.9]
        mujoco.mj_forward(src, d)
        M = np.zeros((3, 3))
        mujoco.mj_fullM(src, d, M)
        bias = np.zeros(3)
        mujoco.mj_rne(src, d, 0, bias)
        dyn.update(np.array(q), np.array([0.4, -0.9]))
        np.testing.assert_allclose(dyn.M, M[np.ix_([0, 2], [0, 2])], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(dyn.N, bias[[0, 2]], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["menagerie:trossen_wx250s"], "give --tip wx250s/gripper_link to end the arm there"),
        (["menagerie:ufactory_xarm7"], "give --tip xarm_gripper_base_link to end the arm there"),
        (["menagerie:nosuch"], "is not a folder (the checkout is"),
        (["menagerie:ufactory_xarm7/xarm8"], "its models: xarm7, xarm7_nohand"),
        (["menagerie:../kinova_gen3"], "give menagerie:NAME or menagerie:NAME/MODEL"),
        (["menagerie:ufactory_xarm7", "--tip", "xarm_gripper_base_link", "--lock", "joint99=0.1"],
         "--lock joint99: the source has no moving joint"),
    ],
)  # fmt: skip
def test_a_menagerie_refusal_names_its_fix_in_one_line(tmp_path, capsys, argv, fragment):
    base = ["import-robot", "--menagerie", str(MENAGERIE), "--name", "m", "--out", str(tmp_path), "--no-rule"]
    assert fragment in _one_line(capsys, base + argv)


def test_a_coupling_between_moving_joints_is_refused_and_one_inside_the_tool_is_dropped(tmp_path, capsys):
    xml = """<mujoco><worldbody><body name="a"><joint name="j1" axis="0 0 1"/>
    <inertial pos="0.3 0 0" mass="2" diaginertia="0.02 0.03 0.04"/>
    <body name="b" pos="0.5 0 0"><joint name="j2" axis="0 1 0"/>
    <inertial pos="0.2 0 0" mass="1" diaginertia="0.01 0.02 0.01"/>
    <body name="f" pos="0.3 0 0"><joint name="f1" type="slide" axis="0 1 0" range="0 0.02"/>
    <inertial pos="0 0 0" mass="0.1" diaginertia="0.001 0.001 0.001"/></body>
    <body name="g" pos="0.3 0 0"><joint name="f2" type="slide" axis="0 -1 0" range="0 0.02"/>
    <inertial pos="0 0 0" mass="0.1" diaginertia="0.001 0.001 0.001"/></body>
    </body></body></worldbody><equality>{eq}</equality></mujoco>"""
    (tmp_path / "c.xml").write_text(xml.format(eq='<joint joint1="f1" joint2="f2"/>'))
    done = import_robot(str(tmp_path / "c.xml"), "c", tmp_path / "o", tip="b", rule=False)
    assert done.joints == ("j1", "j2") and any("dropped" in n for n in done.notes)
    (tmp_path / "d.xml").write_text(xml.format(eq='<joint joint1="j1" joint2="j2"/>'))
    err = _one_line(capsys, ["import-robot", str(tmp_path / "d.xml"), "--name", "d", "--out", str(tmp_path / "p"),
                             "--tip", "b", "--no-rule"])  # fmt: skip
    assert "equality 'equality0' ties moving links together" in err


def test_menagerie_without_a_checkout_or_package_or_network_says_what_to_set(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    monkeypatch.setattr(robot_sources, "_menagerie_package", lambda: None)
    base = ["import-robot", "menagerie:kinova_gen3", "--name", "g", "--out", str(tmp_path), "--no-rule"]
    err = _one_line(capsys, base)
    assert "set MENAGERIE_ROOT or give --menagerie PATH" in err and "pip install 'nlhinf[robots]'" in err

    class Robot:  # the package's robot whose download fails, as it does with no network
        default_model = "gen3"

        def entry(self, name):
            return type("Entry", (), {"file": f"{name}.xml"})

        def path(self, progress=None):
            raise OSError("urlopen error [Errno -3] Temporary failure in name resolution")

    package = type("Package", (), {"get": staticmethod(lambda name: Robot())})
    monkeypatch.setattr(robot_sources, "_menagerie_package", lambda: package)
    err = _one_line(capsys, base)
    assert "could not be downloaded" in err and "set MENAGERIE_ROOT" in err and "--menagerie PATH" in err
    monkeypatch.setenv("MENAGERIE_ROOT", str(MENAGERIE))
    assert main(base) == 0  # the checkout wins over the package


def _erd():
    pytest.importorskip("cmeel", reason="example-robot-data (the [robots] extra) is not installed")
    try:
        return robot_sources.erd_models()
    except ModelError as exc:
        pytest.skip(str(exc))


def test_any_example_robot_data_urdf_is_a_source_and_an_unknown_name_lists_them(tmp_path, capsys):
    names = _erd()
    assert {"kinova", "baxter", "tiago", "talos_left_arm", "pr2", "xarm7", "ur5", "panda"} <= set(names)
    assert names["ur5"] == "ur_description/urdf/ur5_robot.urdf"  # the historic short names keep their files
    result = import_robot("erd:kinova", "kin", tmp_path, rule=False)
    assert len(result.joints) == 6
    _dynamics_agree(robot_sources.erd_urdf("kinova"), result.card, {})
    err = _one_line(capsys, ["import-robot", "erd:kinovax", "--name", "k", "--out", str(tmp_path), "--no-rule"])
    assert "kinova" in err and "--list" in err and "give the URDF's path" in err


def test_base_and_tip_cut_one_arm_out_of_a_humanoid_with_pinocchios_dynamics(tmp_path):
    """Baxter's left arm from the torso: the other arm and the head dropped, the torso's place kept; M, C qd
    and G equal Pinocchio's whole Baxter reduced at every other joint at rest (0) to 1e-12."""
    _erd()
    result = import_robot("erd:baxter", "bx", tmp_path, base="torso", tip="left_wrist", rule=False)
    assert result.joints == ("left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2")
    pin = pytest.importorskip("pinocchio")
    urdf = robot_sources.erd_urdf("baxter")
    full = pin.buildModelFromUrdf(str(urdf))
    others = [n for n in full.names[1:] if n not in result.joints and full.joints[full.getJointId(n)].nq == 1]
    _dynamics_agree(urdf, result.card, dict.fromkeys(others, 0.0))


def test_list_prints_every_source_and_its_names(capsys, monkeypatch):
    monkeypatch.setenv("MENAGERIE_ROOT", str(MENAGERIE))
    assert main(["import-robot", "--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("a file: PATH")
    assert "kinova_gen3" in lines[-1] and "ufactory_lite6" in lines[-1] and lines[-1].startswith("menagerie:")
    assert "missing" not in lines[-1]
    assert "needs a SOURCE and --name" in _one_line(capsys, ["import-robot"])


def test_the_import_warns_when_its_torque_limits_cannot_hold_the_arm(tmp_path, capsys):
    """Limits of 5 N m on the Gen3: its shoulder needs more against gravity on the starter's reference, which
    check's finding says at import (a warning: the files are written)."""
    argv = ["import-robot", "menagerie:kinova_gen3", "--menagerie", str(MENAGERIE), "--no-rule", "--name", "g"]
    assert main([*argv, "--out", str(tmp_path), "--torque-limits", ",".join(["5"] * 7)]) == 0
    out = capsys.readouterr().out
    assert "warning: joint 'joint_2' needs" in out and "its torque limit is 5 N m: it cannot hold the arm" in out
    assert (tmp_path / "g.toml").is_file()
    assert main([*argv, "--out", str(tmp_path / "b")]) == 0
    assert "warning:" not in capsys.readouterr().out  # its forcerange of 105 N m holds it
