"""benchmarks/peer_drake.py: Drake's MultibodyPlant under the same sampled linear PID gives the suite's peaks."""

import sys
from pathlib import Path

import numpy as np
import pytest


def test_drake_and_mujoco_give_the_same_peak_errors_to_the_integrators_accuracy(two_link, two_link_design):
    pytest.importorskip("pydrake")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    from peer_drake import drake_run

    from nlhinf.loop.sim import simulate

    tape = simulate(scenario=two_link, controller="pid", seed=0, design=two_link_design)
    q, _ = drake_run(two_link, two_link_design, 0, accuracy=1e-9)
    assert q.shape == tape.q.shape
    # MuJoCo's RK4 at 1 ms against Drake's RK3 at 1e-9: the measured states agree to about 1e-8 rad
    np.testing.assert_allclose(q, tape.q, rtol=0, atol=1e-7)
    peaks = np.abs(q - tape.q_r).max(axis=0)
    np.testing.assert_allclose(peaks, np.abs(tape.e).max(axis=0), rtol=1e-6)
