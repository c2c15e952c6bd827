"""nlhinf.model.robots: a card loads and every perturbation moves the compiled plant, or it is one clear error."""

import shutil

import mujoco
import numpy as np
import pytest

from nlhinf.errors import ModelError
from nlhinf.model.data import MJCF_DIR
from nlhinf.model.plant import compile_perturbed
from nlhinf.model.robots import available_robots, load_robot

TWO_LINK_CARD = (MJCF_DIR / "two_link.toml").read_text()
TWO_LINK_XML = (MJCF_DIR / "two_link.xml").read_text()
_OBJ = {
    "body": mujoco.mjtObj.mjOBJ_BODY,
    "geom": mujoco.mjtObj.mjOBJ_GEOM,
    "site": mujoco.mjtObj.mjOBJ_SITE,
    "joint": mujoco.mjtObj.mjOBJ_JOINT,
}


def _rotation(quat):
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    return mat.reshape(3, 3)


def _compiled(model, spec, target):
    """The compiled model's value of ``target``'s field, in the layout of the spec field it scales.

    MuJoCo may re-diagonalise an inertia (body_inertia + body_iquat), so an inertia is rebuilt as the
    tensor in the body frame and read back in the spec's layout: the diagonal in the spec's principal frame
    (``inertia``), or (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) (``fullinertia``). A fromto is rebuilt from the
    compiled geom's centre, axis and half-length.
    """
    i = mujoco.mj_name2id(model, _OBJ[target.kind], target.name)
    assert i >= 0, target
    kind, attr = target.kind, target.attribute
    if kind == "body" and attr in ("mass", "ipos", "pos"):
        return np.atleast_1d({"mass": model.body_mass, "ipos": model.body_ipos, "pos": model.body_pos}[attr][i])
    if kind == "body" and attr in ("inertia", "fullinertia"):
        r = _rotation(model.body_iquat[i])
        tensor = r @ np.diag(model.body_inertia[i]) @ r.T
        if attr == "fullinertia":
            return tensor[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]
        frame = _rotation(spec.body(target.name).iquat)
        return np.diag(frame.T @ tensor @ frame)
    if kind == "site" and attr == "pos":
        return model.site_pos[i]
    if kind == "geom" and attr == "fromto":
        axis = _rotation(model.geom_quat[i])[:, 2] * model.geom_size[i, 1]
        ends = [model.geom_pos[i] - axis, model.geom_pos[i] + axis]
        start = np.asarray(spec.geom(target.name).fromto[:3])  # the compiled axis may point either way
        if np.linalg.norm(ends[0] - start) > np.linalg.norm(ends[1] - start):
            ends.reverse()
        return np.concatenate(ends)
    if kind == "joint":
        dof = model.jnt_dofadr[i]
        fields = {"armature": model.dof_armature, "damping": model.dof_damping, "frictionloss": model.dof_frictionloss}
        return np.atleast_1d(fields[attr][dof])
    raise AssertionError(f"no compiled field known for {target}: extend _compiled")


def _perturbation_cases():
    for name in available_robots():
        robot = load_robot(name)
        for p in robot.parameters.values():
            for t in p.targets:
                yield pytest.param(name, p.name, t, id=f"{name}-{p.name}-{t.kind}:{t.name}.{t.attribute}")


@pytest.mark.parametrize("robot_name, parameter, target", list(_perturbation_cases()))
def test_each_card_parameter_moves_the_compiled_plant_by_its_factor(robot_name, parameter, target):
    """F8: a factor of 1.1 on one parameter scales exactly its targets' components of the compiled model by
    1.1 (rel 1e-12) and leaves that field's other components as they are."""
    robot = load_robot(robot_name)
    spec = robot.spec()
    nominal = _compiled(compile_perturbed(robot, {parameter: 1.0}), spec, target)
    scaled = _compiled(compile_perturbed(robot, {parameter: 1.1}), spec, target)
    hit = np.zeros(nominal.size, bool)
    for t in robot.parameters[parameter].targets:  # every component of this field the parameter scales
        if (t.kind, t.name, t.attribute) == (target.kind, target.name, target.attribute):
            hit[slice(None) if t.index is None else t.index] = True  # a joint's damping[0] is its dof's
    np.testing.assert_allclose(scaled[hit], 1.1 * nominal[hit], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(scaled[~hit], nominal[~hit], rtol=1e-12, atol=1e-15)
    assert np.any(scaled[hit] != nominal[hit])  # the factor was applied, not only printed


def _card(tmp_path, card=TWO_LINK_CARD, xml=TWO_LINK_XML, name="c.toml"):
    (tmp_path / "two_link.xml").write_text(xml)
    (tmp_path / name).write_text(card)
    return tmp_path / name


FULL_XML = TWO_LINK_XML.replace(
    '<inertial pos="0.5 0 0" mass="3" diaginertia="0.001 0.2536 0.2536"/>\n      <geom name="link1"',
    '<inertial pos="0.5 0 0" mass="3" fullinertia="0.01 0.2536 0.2536 0.001 0.002 0.003"/>\n      <geom name="link1"',
)


def test_a_fullinertia_body_is_perturbed_through_fullinertia(tmp_path):
    """F8: a body written with fullinertia takes its factor through ``fullinertia`` (the whole tensor
    scales, whatever MuJoCo's diagonalisation does with it)."""
    assert FULL_XML != TWO_LINK_XML
    card = TWO_LINK_CARD.replace('"body:link1.inertia[1]", "body:link1.inertia[2]"', '"body:link1.fullinertia"')
    robot = load_robot(str(_card(tmp_path, card, FULL_XML)))
    (target,) = robot.parameters["I1"].targets
    spec = robot.spec()
    nominal = _compiled(compile_perturbed(robot, {"I1": 1.0}), spec, target)
    np.testing.assert_allclose(nominal, [0.01, 0.2536, 0.2536, 0.001, 0.002, 0.003], rtol=1e-12)
    np.testing.assert_allclose(_compiled(compile_perturbed(robot, {"I1": 1.2}), spec, target), 1.2 * nominal, 1e-12)


@pytest.mark.parametrize(
    "card, xml, fragment",
    [
        # F8: the inertia form the body is not written in: the factor would be drawn and never applied
        (
            TWO_LINK_CARD.replace('"body:link1.inertia[1]", "body:link1.inertia[2]"', '"body:link1.fullinertia"'),
            TWO_LINK_XML,
            "body 'link1' field fullinertia is not used by the model: the body's inertia is written as diaginertia",
        ),
        (
            TWO_LINK_CARD,
            FULL_XML,
            "body 'link1' field inertia[1] is not used by the model: the body's inertia is written as fullinertia",
        ),
        # item 5: a centre of mass at the joint origin (zero) does not scale
        (
            TWO_LINK_CARD,
            TWO_LINK_XML.replace('<inertial pos="0.5 0 0" mass="3"', '<inertial pos="0 0 0" mass="3"', 1),
            "parameter lc1: body 'link1' field ipos[0] is zero: scaling it changes nothing",
        ),
        (
            TWO_LINK_CARD.replace("body:link1.ipos[0]", "body:link1.ipos"),
            TWO_LINK_XML.replace('<inertial pos="0.5 0 0" mass="3"', '<inertial pos="0 0 0" mass="3"', 1),
            "body 'link1' field ipos is zero",
        ),
        (TWO_LINK_CARD.replace("body:link1.ipos[0]", "body:link1.ipos[1]"), TWO_LINK_XML, "ipos[1] is zero"),
        # a body whose inertia comes from its geoms ignores its mass and inertia fields
        (
            TWO_LINK_CARD,
            TWO_LINK_XML.replace('<inertial pos="0.5 0 0" mass="3" diaginertia="0.001 0.2536 0.2536"/>', "", 1).replace(
                '<geom name="link1" class="visual"', '<geom name="link1" class="visual" density="1000"'
            ),
            "body 'link1' field mass is not used by the model: the body has no <inertial>",
        ),
        # a capsule placed by fromto reads only its radius
        (TWO_LINK_CARD.replace("geom:link1.fromto[3]", "geom:link1.size[1]"), TWO_LINK_XML, "reads size[0]"),
        # target index out of range, or on a number
        (TWO_LINK_CARD.replace("body:link1.ipos[0]", "body:link1.ipos[3]"), TWO_LINK_XML, "index out of range"),
        (TWO_LINK_CARD.replace("body:link1.mass", "body:link1.mass[0]"), TWO_LINK_XML, "mass is a number"),
        (TWO_LINK_CARD.replace("body:link1.mass", "body:link1.name"), TWO_LINK_XML, "field name is not a number"),
    ],
)
def test_a_perturbation_that_cannot_change_the_plant_is_refused_at_load(tmp_path, card, xml, fragment):
    with pytest.raises(ModelError) as info:
        load_robot(str(_card(tmp_path, card, xml)))
    assert fragment in str(info.value) and "\n" not in str(info.value), str(info.value)


BIG = "9" * 400


@pytest.mark.parametrize(
    "edit, fragment",
    [
        (lambda s: s.replace('flange = "link2"', 'flang = "link2"'), "unknown field 'flang'"),
        (lambda s: s.replace('mjcf = "two_link.xml"\n', ""), "lacks the field 'mjcf'"),
        (lambda s: s.replace('mjcf = "two_link.xml"', 'mjcf = "gone.xml"'), "gone.xml not found"),
        (lambda s: s.replace('mjcf = "two_link.xml"', 'mjcf = "c.toml"'), "is not a readable MJCF model"),
        (lambda s: s.replace('mjcf = "two_link.xml"', "mjcf = 5"), "mjcf must be a name"),
        (lambda s: s.replace("runaway_torque = 1e4", 'runaway_torque = "big"'), "runaway_torque must be a positive"),
        (lambda s: s.replace("runaway_torque = 1e4", f"runaway_torque = {BIG}"), "runaway_torque must be a positive"),
        (lambda s: s.replace("runaway_torque = 1e4", "runaway_torque = -1.0"), "runaway_torque must be a positive"),
        (lambda s: s.replace('m1  = { targets = ["body:link1.mass"], unit = "kg" }', "m1 = 5"), "m1 must be a table"),
        (lambda s: s.replace('unit = "kg" }', 'unit = "kg", flang = 1 }', 1), "m1 has unknown field 'flang'"),
        (lambda s: s.replace('targets = ["body:link1.mass"]', "targets = []"), "non-empty list of targets"),
        (lambda s: s.replace('"body:link1.mass"', '"body:link1.mass\\n"'), "malformed parameter target"),
        (lambda s: s.replace('joints = ["shoulder", "elbow"]', 'joints = ["shoulder", 5]'), "joints must be a list"),
        (lambda s: s.replace('home = "home"', "home = []"), "home must be a name"),
        (lambda s: s.replace("flange", "gear_ratios = [1, 0.5]\nflange", 1), "gear_ratios must be 2"),
        (lambda s: s.replace("flange", f"gear_ratios = [1, {BIG}]\nflange", 1), "gear_ratios must be 2"),
        (lambda s: s + '\n[set]\n"joint:*.damping" = "x"\n', "set.joint:*.damping must be a finite number"),
        (lambda s: s + f'\n[set]\n"joint:*.damping" = {BIG}\n', "set.joint:*.damping must be a finite number"),
        (lambda s: s + '\n[set]\n"joint:shoulder.nothing" = 1.0\n', "has no attribute 'nothing'"),
        (lambda s: s + "\nx = " + "[" * 5000 + "]" * 5000 + "\n", "nested too deeply"),
    ],
)
def test_bad_card_fields_are_one_line_model_errors(tmp_path, edit, fragment):
    """C6: every card key is checked and a bad one is one line naming it, never a traceback or ignored."""
    with pytest.raises(ModelError) as info:
        load_robot(str(_card(tmp_path, edit(TWO_LINK_CARD))))
    msg = str(info.value)
    assert fragment in msg and "\n" not in msg and len(msg) < 300, msg


def test_a_bad_card_is_one_line_and_exit_2_from_the_command_line(tmp_path, capsys):
    from nlhinf.app.cli import main

    shutil.copy(MJCF_DIR / "two_link.xml", tmp_path)
    (tmp_path / "card.toml").write_text(TWO_LINK_CARD.replace('flange = "link2"', 'flang = "link2"'))
    (tmp_path / "s.toml").write_text('base = "two_link"\nrobot = "card.toml"\nduration = 0.3\n')
    assert main(["check", str(tmp_path / "s.toml")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("nlhinf: error: ") and err.count("\n") == 1 and "unknown field 'flang'" in err


@pytest.mark.parametrize(
    "edit, fragment",
    [
        (lambda s: s.replace('["body:link1.mass"]', '["body:link1.mass", "body:link1.mass"]'), "scaled twice"),
        (lambda s: s.replace('["body:link1.ipos[0]"]', '["body:link1.ipos[0]", "body:link1.ipos"]'), "scaled twice"),
        (lambda s: s.replace('["body:link2.mass"]', '["body:link1.mass"]'), "(parameters m1 and m2)"),
        (lambda s: s.replace('["body:link1.mass"]', '["body:*.mass"]'), "names one element, not '*'"),
    ],
)
def test_a_field_scaled_twice_or_by_a_wildcard_is_refused(tmp_path, edit, fragment):
    """A component scaled by two targets would take the factor twice (or the product of two draws) while
    the card reports one; a wildcard target would load and then fail at the first plant."""
    with pytest.raises(ModelError) as info:
        load_robot(str(_card(tmp_path, edit(TWO_LINK_CARD))))
    assert fragment in str(info.value), str(info.value)


def test_a_value_in_a_message_is_cut_only_past_40_characters():
    """short_repr's rule len(repr) <= 40: a repr of exactly 40 characters is shown whole, one of 41 is cut to
    37 and "..." (40 again), one of 39 whole."""
    from nlhinf.model.robots import short_repr

    for n in (37, 38):  # repr adds the two quotes
        assert short_repr("x" * n) == repr("x" * n) and len(short_repr("x" * n)) == n + 2
    assert short_repr("x" * 39) == "'" + "x" * 36 + "..."


def test_a_number_in_a_message_is_never_rounded_onto_the_bound_it_breaks():
    """number_text: ``:g`` where it reads back as the same float (0.2, 1e+07, the least negative float), the
    shortest exact form where ``:g`` would round the number onto another (one float past 10000 read
    "10000", so a refusal said "at most 10000, not 10000"), and an integer whole (10^9 + 1, not 1e+09)."""
    import math

    from nlhinf.model.robots import number_text

    assert [number_text(x) for x in (0.2, 1e7, 0.0, -math.nextafter(0.0, 1.0))] == [
        "0.2",
        "1e+07",
        "0",
        "-4.94066e-324",
    ]
    assert number_text(math.nextafter(1e4, 2e4)) == "10000.000000000002"
    assert number_text(math.nextafter(1.0, 0.0)) == "0.9999999999999999"
    assert number_text(10**9 + 1) == "1000000001" and number_text(1001) == "1001"
