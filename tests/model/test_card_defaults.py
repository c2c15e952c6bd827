"""nlhinf.model.robots: every key a robot card may leave out reads as its documented default, each rule at its edge.

One row per field of :class:`Robot` and :class:`Parameter`: the default of a card that leaves the key out
(mjcf/README.md, "The card": ``payload_carriers`` none, ``gear_ratios`` all 1, ``[set]`` and
``[parameters]`` optional) or the exact one-line refusal of a required key, on copies of the 2-link card.
A field without a row fails the coverage test. The card's two numeric rules sit at their edges: a
runaway torque above 0 and gear ratios of at least 1.
"""

import dataclasses
import math

import pytest

from nlhinf.errors import ModelError
from nlhinf.model.data import MJCF_DIR
from nlhinf.model.robots import Parameter, Robot, load_robot

CARD = (MJCF_DIR / "two_link.toml").read_text().replace('"two_link.xml"', f'"{MJCF_DIR / "two_link.xml"}"')
PARAMETERS = CARD[CARD.index("[parameters]") :]
REQUIRED = ("mjcf", "joints", "actuators", "position_sensors", "velocity_sensors", "home", "runaway_torque", "flange")


def _line(key):
    """The card's one line that sets ``key``."""
    (line,) = [x for x in CARD.splitlines(keepends=True) if x.startswith(f"{key} = ")]
    return line


# (field, text removed from the card, the robot's attribute, the default or the refusal; None: required)
ROWS = [
    *[
        (f"Robot.{k}" + "_path" * (k == "mjcf"), _line(k), None, f"robot card c.toml lacks the field '{k}'")
        for k in REQUIRED
    ],  # fmt: skip
    ("Robot.name", "", "name", "c"),  # the card's stem
    ("Robot.card_path", "", "card_path.name", "c.toml"),
    ("Robot.parameters", PARAMETERS, "parameters", {}),  # nothing randomised
    ("Robot.payload_carriers", "", "payload_carriers", ()),
    ("Robot.gear_ratios", "", "gear_ratios", (1.0, 1.0)),  # a direct drive
    ("Robot.overrides", "", "overrides", ()),  # no [set]
    ("Parameter.name", "", "parameters.m1.name", "m1"),  # its key
    (
        "Parameter.targets",
        ' targets = ["body:link1.mass"],',
        None,
        "robot card c.toml: parameters.m1 needs a non-empty list of targets and a unit",
    ),  # fmt: skip
    ("Parameter.unit", '["body:link1.mass"], unit = "kg"', "parameters.m1.unit", ""),
]


def _load(tmp_path, text):
    path = tmp_path / "c.toml"  # a fresh folder per test: load_robot caches by path
    path.write_text(text)
    return load_robot(str(path))


def _get(robot, where):
    value = robot
    for part in where.split("."):
        value = value[part] if isinstance(value, dict) else getattr(value, part)
    return value


def test_every_field_of_a_robot_and_a_parameter_has_its_row():
    fields = {f"{g.__name__}.{f.name}" for g in (Robot, Parameter) for f in dataclasses.fields(g)}
    assert sorted(row[0] for row in ROWS) == sorted(fields)


@pytest.mark.parametrize(("field", "removed", "where", "expected"), ROWS, ids=[r[0] for r in ROWS])
def test_a_card_that_leaves_a_key_out_reads_its_documented_default(tmp_path, field, removed, where, expected):
    text = CARD
    if removed:
        assert text.count(removed) == 1, removed
        # the unit: its key and value cut from m1's table, the targets left
        text = text.replace(removed, removed.split(",")[0] if field == "Parameter.unit" else "")
    if where is None:
        with pytest.raises(ModelError) as info:
            _load(tmp_path, text)
        assert str(info.value) == expected
        return
    got = _get(_load(tmp_path, text), where)
    assert type(got) is type(expected) and got == expected, (field, got)


TINY = math.nextafter(0.0, 1.0)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            "runaway_torque = 1e4",
            "runaway_torque = 0.0",
            "robot card c.toml: runaway_torque must be a positive number (N m), not 0.0",
        ),  # fmt: skip
        ("runaway_torque = 1e4", f"runaway_torque = {TINY!r}", None),
        ("flange", "gear_ratios = [1.0, 1.0]\nflange", None),  # 1 itself: a direct drive
        (
            "flange",
            f"gear_ratios = [1.0, {math.nextafter(1.0, 0.0)!r}]\nflange",
            "robot card c.toml: gear_ratios must be 2 finite numbers >= 1",
        ),  # fmt: skip
        ("flange", f"gear_ratios = [1.0, {math.nextafter(1.0, 2.0)!r}]\nflange", None),
    ],
)
def test_a_cards_runaway_torque_and_gear_ratios_at_their_edges(tmp_path, old, new, message):
    text = CARD.replace(old, new, 1)
    if message is None:
        robot = _load(tmp_path, text)
        written = new.split("= ")[1].split("\n")[0]  # the number or the list the card now writes
        got = robot.runaway_torque if "runaway" in new else list(robot.gear_ratios)
        assert got == eval(written)  # read as written, to the last bit
        return
    with pytest.raises(ModelError) as info:
        _load(tmp_path, text)
    assert str(info.value) == message
