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


def test_the_linear_system_s_matrices_are_the_suite_s_sampled_law_with_its_integral():
    """Drake's discrete LinearSystem, y_k = C z_k + D u_k and z_{k+1} = A z_k + B u_k, with the matrices of
    _linear_law is the suite's law: a = qdd_r - K (v - qd_r, q - q_r, z) with z the rectangle sum
    Ts sum_{j<k} (q_j - q_r,j), the sample at k summing e up to k - 1 (numpy only: no Drake needed)."""
    n, Ts, rng = 2, 1e-3, np.random.default_rng(5)
    K = rng.normal(size=(n, 3 * n))
    A, B, C, D = _peer()._linear_law(K, n, Ts)
    z_drake, z_suite = np.zeros(n), np.zeros(n)
    for _ in range(4):
        q, v, q_r, qd_r, qdd_r = (rng.normal(size=n) for _ in range(5))
        u = np.concatenate([q, v, q_r, qd_r, qdd_r])
        a = C @ z_drake + D @ u
        np.testing.assert_allclose(a, qdd_r - K @ np.concatenate([v - qd_r, q - q_r, z_suite]), rtol=0, atol=1e-12)
        z_drake = A @ z_drake + B @ u
        z_suite = z_suite + Ts * (q - q_r)
        np.testing.assert_allclose(z_drake, z_suite, rtol=0, atol=1e-15)


def test_drakes_fastest_is_its_fastest_row_of_the_suites_law_and_equal_accuracy_the_fastest_within_1e_3():
    def row(how, kind, rel, speed):
        return dict(how=how, kind=kind, peak=None, rel=rel, speed=speed)

    rows = [
        row("suite", "suite_single", 0.0, 500.0),
        row("Python", "drake", 5e-9, 5.0),
        row("discrete", "drake", 0.14, 70.0),
        row("euler", "drake", 0.035, 90.0),
        row("late by a period", "drake_other", 0.06, 95.0),  # another law: neither, however fast
        row("rk2", "drake", 7.6e-5, 60.0),
        row("rk3", "drake", 1.7e-5, 40.0),
        row("bare", "bare", None, 900.0),
    ]
    choose = _peer().choose
    assert choose(rows) == dict(fastest="euler", equal_accuracy="rk2")
    assert choose(rows, equal_peaks=1e-5) == dict(fastest="euler", equal_accuracy="Python")
    assert choose([r for r in rows if r["how"] not in ("Python", "rk2", "rk3")]) == dict(
        fastest="euler", equal_accuracy=None
    )
    # the fastest row may be the equal-accuracy one too
    assert choose([*rows, row("rk2, faster", "drake", 1e-4, 99.0)]) == dict(
        fastest="rk2, faster", equal_accuracy="rk2, faster"
    )


def test_drakes_cpp_law_behind_a_hold_gives_the_suites_peaks_and_its_discrete_plant_is_first_order(
    two_link, two_link_design
):
    """The C++ configurations are the suite's law: the LinearSystem behind a ZeroOrderHold on the continuous
    plant under a tight RK3 gives the suite's RK4 peaks to 1e-6 (relative); the discrete plant, semi-implicit
    Euler at the control period, only to first order (a few per cent, well above 1e-3)."""
    pytest.importorskip("pydrake")
    peer = _peer()
    from nlhinf.loop.sim import simulate

    suite = np.abs(simulate(scenario=two_link, controller="pid", seed=0, design=two_link_design).e).max(axis=0)
    tight = peer.Variant("tight", scheme="runge_kutta3", accuracy=1e-8)
    peak, _ = peer.drake_cpp_run(two_link, two_link_design, 0, tight)
    assert peer.relative(peak, suite) < 1e-6
    peak, _ = peer.drake_cpp_run(two_link, two_link_design, 0, peer.VARIANTS[0])
    assert 1e-2 < peer.relative(peak, suite) < 0.3
