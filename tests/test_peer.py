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


def _peer():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import peer_drake

    return peer_drake


def test_the_pid_controller_s_projections_give_the_suite_s_full_gain():
    """Drake's PidController, y = P_y (kp (q_d - q_c) + kd (v_d - v_c) + ki int(q_d - q_c)) with (q_c, v_c) =
    P_x x (its header's formula), with the gains of _pid_gains is the suite's -K (e_dot, e, int e) to rounding,
    though K is full and a PidController's gains are diagonal (numpy only: no Drake needed)."""
    n, rng = 2, np.random.default_rng(3)
    K = rng.normal(size=(n, 3 * n))
    P_x, P_y, kp, ki, kd = _peer()._pid_gains(K, n)
    q, v, q_r, qd_r, z = (rng.normal(size=n) for _ in range(5))  # z: the integral of q - q_r
    c = P_x @ np.concatenate([q, v])
    q_c, v_c = c[: 3 * n], c[3 * n :]
    q_d, v_d, integral = np.tile(q_r, 3), np.tile(qd_r, 3), np.tile(-z, 3)  # Drake integrates q_d - q
    y = P_y @ (kp * (q_d - q_c) + kd * (v_d - v_c) + ki * integral)
    np.testing.assert_allclose(y, -K @ np.concatenate([v - qd_r, q - q_r, z]), rtol=0, atol=1e-12)


def test_without_pydrake_the_script_refuses_in_one_line(capsys):
    try:
        import pydrake  # noqa: F401
    except ImportError:
        pass
    else:
        pytest.skip("pydrake is installed")
    assert _peer().main([]) == 2
    out = capsys.readouterr()
    assert out.out == "" and out.err == "peer_drake: needs Drake (pydrake cannot be imported): pip install drake\n"
