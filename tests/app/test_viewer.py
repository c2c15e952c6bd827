"""nlhinf.app.viewer: --save writes an .rrd that Rerun verifies, with the expected entities and counts."""

import subprocess

import mujoco
import numpy as np
import pytest

from nlhinf.app.viewer import (
    FIELD_OF_VIEW,
    LIMIT_NAME,
    ROW_SHARES,
    camera_framing,
    find_runs,
    log_recordings,
    read_recording,
)
from nlhinf.loop.sim import simulate
from nlhinf.model.plant import compile_perturbed
from nlhinf.model.robots import load_robot
from nlhinf.sweep.recording import body_poses, write_mcap

from ..sweep.test_recording import RERUN, rrd_rows
from .test_cli import assert_one_line_error, in_process


def recorded_results(out, scenario, design, controllers, seed):
    """``out`` as a results folder holding one recording per controller of ``scenario``'s run of ``seed``
    (``runs/NAME/CONTROLLER-seedNNNN.mcap``, the metadata a sweep writes); ``out``."""
    folder = out / "runs" / scenario.name
    folder.mkdir(parents=True)
    for c in controllers:
        tape = simulate(scenario=scenario, controller=c, seed=seed, design=design)
        meta = {
            "scenario": scenario.name,
            "robot": scenario.robot.name,
            "controller": c,
            "seed": seed,
            "joint_names": list(tape.joint_names),
            "plant_parameters": tape.plant_parameters,
            "plant_factors": tape.plant_factors,
        }
        write_mcap(folder / f"{c}-seed{seed:04d}.mcap", tape, scenario.robot, meta)
    return out


@pytest.fixture(scope="module")
def results(two_link, two_link_design, tmp_path_factory):
    """A results folder with the four controllers' recordings of one short 2-link run."""
    sc = two_link.replace(timing=dict(duration=0.4))
    return recorded_results(
        tmp_path_factory.mktemp("results"), sc, two_link_design, ("pid", "nlpd", "nlpid", "rnlpid"), 5
    )


def test_save_writes_a_verified_rrd_with_the_four_controllers(results, tmp_path, capsys):
    rrd = tmp_path / "view.rrd"
    proc = in_process(capsys, "view", str(results), "--scenario", "two_link", "--seed", "5", "--save", str(rrd))
    assert proc.returncode == 0, proc.stderr
    subprocess.run([RERUN, "rrd", "verify", str(rrd)], check=True, capture_output=True)
    rows = rrd_rows(rrd)
    n = len(read_recording(results / "runs" / "two_link" / "nlpid-seed0005.mcap").t)
    assert n == 400
    for c in ("pid", "nlpd", "nlpid", "rnlpid"):
        for joint in ("shoulder", "elbow"):
            for group in ("error", "position", "torque"):
                assert rows[f"/{group}/{joint}/{c}"] == n, (group, joint, c)
        # poses at the display rate (100 Hz of the 1 kHz samples)
        assert rows[f"/world/{c}/link1"] == n // 10
    assert rows["/position/shoulder/reference"] == n
    assert rows["/world/reference/link2"] == n // 10


def test_logged_poses_are_mujoco_forward_kinematics(results):
    rec = read_recording(results / "runs" / "two_link" / "rnlpid-seed0005.mcap")
    model = compile_perturbed(load_robot("two_link"), rec.meta["plant_factors"])
    pos, quat = body_poses(model, rec.q[[123]])
    data = mujoco.MjData(model)
    data.qpos[:] = rec.q[123]
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(pos[0], data.xpos[1:], rtol=0, atol=1e-12)
    np.testing.assert_allclose(quat[0], data.xquat[1:], rtol=0, atol=1e-12)
    # and against the closed form: link 2 sits at l1 (cos q1, 0, sin q1)
    l1 = rec.meta["plant_parameters"]["l1"]
    q1 = rec.q[123, 0]
    np.testing.assert_allclose(pos[0, 1], [l1 * np.cos(q1), 0.0, l1 * np.sin(q1)], atol=1e-12)


def test_bad_view_inputs_are_one_line_errors(results, tmp_path, capsys):
    """Through main(argv) in this process: the message and the status main returns (test_cli.py's subprocess
    tests check that a status reaches the shell)."""
    other = tmp_path / "other.mcap"
    from mcap.writer import Writer

    with other.open("wb") as f:
        w = Writer(f)
        w.start()
        w.finish()
    text = tmp_path / "notes.txt"
    text.write_text("not mcap")
    out = str(tmp_path / "x.rrd")
    assert_one_line_error(in_process(capsys, "view", str(text), "--save", out), "not a readable MCAP file")
    assert_one_line_error(in_process(capsys, "view", str(other), "--save", out), "not an nlhinf recording")
    assert_one_line_error(
        in_process(capsys, "view", str(results), "--scenario", "rm10", "--seed", "5", "--save", out), "rm10"
    )
    assert_one_line_error(
        in_process(capsys, "view", str(results), "--scenario", "two_link", "--seed", "9", "--save", out), "seed 9"
    )


def test_a_results_folder_with_a_diverged_run_is_viewed_up_to_its_divergence(tmp_path, capsys):
    """make bench writes diverged runs (two_link_paper_computed's RNL PID stops within 0.1 ms): view draws each
    run as far as it went and says where it stopped."""
    from nlhinf.app.scenario_files import load_scenario
    from nlhinf.sweep.bench import run_sweep

    # the base only for the NL PID the derived file borrows from it (its RNL PID's layer check costs seconds)
    base = load_scenario("two_link_paper").replace(timing=dict(duration=0.004), bench=dict(controllers=("nlpid",)))
    computed = load_scenario("two_link_paper_computed").replace(
        timing=dict(duration=0.004), bench=dict(controllers=("rnlpid", "nlpid"))
    )
    run_sweep([base, computed], lambda sc: (0,), workers=1, out=tmp_path)
    rrd = tmp_path / "view.rrd"
    proc = in_process(
        capsys, "view", str(tmp_path), "--scenario", "two_link_paper_computed", "--seed", "0", "--save", str(rrd)
    )
    assert proc.returncode == 0, proc.stderr
    rows = rrd_rows(rrd)
    runs = tmp_path / "runs" / "two_link_paper_computed"
    diverged = read_recording(runs / "rnlpid-seed0000.mcap")
    held = read_recording(runs / "nlpid-seed0000.mcap")
    assert diverged.diverged and not held.diverged and len(diverged.t) < len(held.t)
    assert rows["/error/shoulder/rnlpid"] == len(diverged.t) and rows["/error/shoulder/nlpid"] == len(held.t)
    assert rows["/events"] == 1  # the divergence is an event on the timeline (no disturbance starts by 4 ms)
    printed = subprocess.run([RERUN, "rrd", "print", "-vvv", str(rrd)], capture_output=True, text=True).stdout
    assert "rnlpid diverged" in printed and "rnlpid (diverged at" in printed


@pytest.mark.parametrize(
    "arm", ["two_link", "rm10", "ur5", "panda", "z1", "ur10", "so101", "gen3", "iiwa14", "lite6", "wx250s", "xarm7"]
)
def test_the_camera_frames_every_pose_of_every_arm(arm):
    """The 3-D camera's ball holds every body origin and every point of every drawn geom in 2000 random
    configurations over the joints' ranges (a continuous joint over a full turn), and the eye is far enough
    back that the ball fits the field of view. The ball is a triangle-inequality bound, so it may exceed the
    reach seen, but not by more than a factor 2.5 (the 2-link's bound is its reach exactly: both joints sit
    at their bodies' origins, and the capsules end where the next link starts)."""
    model = load_robot(arm).spec().compile()
    framing = camera_framing(model)
    rng = np.random.default_rng(0)
    data = mujoco.MjData(model)
    lo = np.where(model.jnt_limited, model.jnt_range[:, 0], -np.pi)
    hi = np.where(model.jnt_limited, model.jnt_range[:, 1], np.pi)
    # each drawn geom's extreme points in its own frame: a capsule's two caps, a sphere's two poles, else its centre
    drawn = np.flatnonzero(model.geom_bodyid != 0)
    ends = np.zeros((len(drawn), 2, 3))
    for k, g in enumerate(drawn):
        size = model.geom_size[g]
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE:
            ends[k, :, 2] = (size[1] + size[0], -size[1] - size[0])
        elif model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE:
            ends[k, :, 0] = (size[0], -size[0])
    seen = 0.0
    for _ in range(2000):
        data.qpos[:] = rng.uniform(lo, hi)
        mujoco.mj_kinematics(model, data)
        axes = data.geom_xmat[drawn].reshape(-1, 3, 3)
        points = data.geom_xpos[drawn][:, None, :] + np.einsum("gij,gkj->gki", axes, ends)
        points = np.vstack([data.xpos[1:], points.reshape(-1, 3)])
        seen = max(seen, float(np.linalg.norm(points - framing.target, axis=1).max()))
    assert seen <= framing.radius * (1 + 1e-12), (seen, framing.radius)
    assert framing.radius <= 2.5 * seen, (seen, framing.radius)
    distance = np.linalg.norm(framing.position - framing.target)
    assert np.arcsin(framing.radius / distance) <= FIELD_OF_VIEW / 2 * (1 + 1e-12)


def test_the_two_link_camera_is_centred_on_the_shoulder_at_its_reach():
    """The 2-link's shoulder is at the origin and its reach is l1 + l2 = 2 m plus the radius of link 2's
    capsule, which ends at the tip: the ball is exactly that, seen from the front (-y)."""
    model = load_robot("two_link").spec().compile()
    framing = camera_framing(model)
    np.testing.assert_allclose(framing.target, 0.0, atol=1e-15)
    assert framing.radius == pytest.approx(2.0 + model.geom("link2").size[0], rel=1e-12)
    assert framing.position[1] < 0 and abs(framing.position[1]) > abs(framing.position[0])


def test_every_panel_legend_lists_the_four_controllers(results, monkeypatch):
    """Each error, q and tau panel names all four controllers in its legend, and a q or tau panel, whose legend
    holds one entry more (the reference, or the torque limit under one name), gets a row at least as tall as
    the error panel's (a legend longer than its panel is cut at the bottom, where the RNL PID sits by name)."""
    import rerun as rr

    names: dict[str, set[str]] = {}
    log = rr.log

    def spy(path, entity, *args, **kwargs):
        if isinstance(entity, rr.SeriesLines):
            panel = path.rsplit("/", 1)[0]
            names.setdefault(panel, set()).update(entity.names.as_arrow_array().to_pylist())
        return log(path, entity, *args, **kwargs)

    monkeypatch.setattr(rr, "log", spy)
    recordings = [read_recording(p) for p in find_runs(results, "two_link", 5)]
    log_recordings(recordings, rr_stream=rr.RecordingStream("nlhinf-test"))
    controllers = {"pid", "nlpd", "nlpid", "rnlpid"}
    for group, extra in (("error", set()), ("position", {"reference"}), ("torque", {LIMIT_NAME})):
        for joint in ("shoulder", "elbow"):
            panel = names[f"/{group}/{joint}"]  # the 2-link's motors are unlimited: no limit lines
            assert controllers <= panel and panel - controllers <= extra, (group, joint, panel)
    _, error, q, tau = ROW_SHARES
    assert q >= error and tau >= error
