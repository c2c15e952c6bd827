"""import-robot --bench: the bench scenario's moves stay inside the joints' limits (its rule tested at each
boundary), and the file it writes loads with the rule's R, the step torques and the payload it states."""

import numpy as np
import pytest

from nlhinf.errors import ModelError
from nlhinf.io.bench_scenario import MARGIN, MAX_AMPLITUDE, bench_amplitudes, write_bench_scenario
from nlhinf.io.robot_import import import_robot
from nlhinf.io.scenario_files import load_scenario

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


@pytest.mark.parametrize("payload", [0.0, -0.0, -1e-300, float("nan"), float("inf")])
def test_a_payload_of_zero_or_not_a_positive_number_is_refused_before_anything(tmp_path, payload):
    """--payload takes a mass above 0: zero itself is refused (a 0 kg payload would be a pickup of nothing),
    before the starter is read or a file written."""
    with pytest.raises(ModelError, match="give a mass in kg above 0"):
        write_bench_scenario(tmp_path / "absent.toml", tmp_path / "out.toml", "x", payload=payload)
    assert list(tmp_path.iterdir()) == []
