"""nlhinf.control.controllers: the pieces of the control laws that the closed-loop tests do not pin down alone."""

import numpy as np
import pytest
import scipy.linalg as sla

from nlhinf.control.controllers import solve_error_lyapunov_stack, solve_lyapunov


@pytest.mark.parametrize("n", [2, 6])
def test_the_hand_written_lyapunov_solve_equals_scipys(n):
    """The RNL PID solves Abar' P + P Abar + Phi = 0 every step with LAPACK directly; SciPy is the reference."""
    rng = np.random.default_rng(n)
    A = rng.normal(size=(3 * n, 3 * n)) - 3 * n * np.eye(3 * n)  # Hurwitz
    Phi = np.eye(3 * n) + 0.1 * (lambda m: m @ m.T)(rng.normal(size=(3 * n, 3 * n)))
    P = solve_lyapunov(A, Phi)
    ref = sla.solve_continuous_lyapunov(A.T, -Phi)
    np.testing.assert_allclose(P, ref, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(A.T @ P + P @ A + Phi, 0.0, atol=1e-12)


@pytest.mark.parametrize("n", [1, 2, 3, 6])
def test_the_stacked_error_lyapunov_solve_equals_the_single_one(n):
    """For the batched loop: per state, P within 1e-12 of solve_lyapunov on the error loop's Abar (up to three
    joints as the reduced linear system; the RM-10's 18 x 18 by the same Schur method: to the bit), its
    residual at rounding, and the same P whatever the stack."""
    rng = np.random.default_rng(10 + n)
    m, b = 3 * n, 5
    gains = np.concatenate([30 * np.eye(n), 300 * np.eye(n), 1000 * np.eye(n)], axis=1)
    K = gains * (1 + 0.2 * rng.normal(size=(b, n, m)))  # stable error loops, full (coupled) gains
    Phi = np.eye(m) + 0.1 * (lambda r: r @ r.T)(rng.normal(size=(m, m)))
    P = solve_error_lyapunov_stack(K, Phi)
    for i in range(b):
        A = np.zeros((m, m))
        A[:n], A[n : 2 * n, :n], A[2 * n :, n : 2 * n] = -K[i], np.eye(n), np.eye(n)
        assert np.linalg.eigvals(A).real.max() < 0  # a stable loop: the equation has one solution
        ref = solve_lyapunov(A, Phi)
        np.testing.assert_allclose(P[i], ref, rtol=0, atol=1e-12 * np.abs(ref).max())
        np.testing.assert_allclose(A.T @ P[i] + P[i] @ A + Phi, 0.0, atol=1e-12 * np.abs(P[i]).max() * m)
        np.testing.assert_allclose(P[i], P[i].T, rtol=0, atol=1e-13 * np.abs(ref).max())
        if n == 6:
            assert np.array_equal(P[i], ref)
    assert np.array_equal(solve_error_lyapunov_stack(K[3:4], Phi)[0], P[3])
    assert np.array_equal(solve_error_lyapunov_stack(K[::-1], Phi)[::-1], P)


def test_the_integral_enters_the_torque_one_period_late(two_link, two_link_design):
    """tau_k uses int e up to k - 1 (forward Euler kept by the controller): tau_0 has no integral action."""
    from nlhinf.control.controllers import LinearPID
    from nlhinf.model.dynamics import NominalModel

    ctrl = LinearPID(NominalModel.from_robot(two_link.robot), two_link_design)
    model = NominalModel.from_robot(two_link.robot)
    q, qd = np.array([0.1, -0.2]), np.array([0.3, 0.05])
    q_r, qd_r, qdd_r = np.array([0.12, -0.15]), np.array([0.2, 0.0]), np.array([0.5, -0.1])
    e, ed = q - q_r, qd - qd_r
    K = ctrl.K
    n, Ts = 2, two_link_design.period
    model.update(q, qd)
    for z in (np.zeros(n), Ts * e, 2 * Ts * e):
        x = np.concatenate([ed, e, z])
        want = model.M @ (qdd_r - K @ x) + model.N
        np.testing.assert_allclose(ctrl.compute(q, qd, q_r, qd_r, qdd_r), want, rtol=1e-13, atol=1e-12)


def test_a_built_in_is_one_class_whose_per_run_call_is_its_batch_of_ones_row(paper):
    """One class per law (issue 32): the registered RNL PID is the loop's stacked law; built with the per-run
    protocol's (model, design), its compute of one state (n,) is row 0 of a two-row batch fed the same state
    in row 0, to the bit (the rows are independent: docs/runner.md), robust norm included."""
    from nlhinf.control.controllers import RNLPID
    from nlhinf.control.stacked import StackedController, stack
    from nlhinf.design.checked import make_design

    design = make_design(paper)
    q_r, qd_r, qdd_r = np.array([0.3, -0.2]), np.array([0.5, 0.1]), np.array([1.0, -2.0])
    q, qd = q_r + np.array([0.04, -0.03]), qd_r + np.array([-0.2, 0.1])
    one = RNLPID(paper.nominal_model(), design)
    two = stack("rnlpid", paper.nominal_model, design, 2)
    assert type(two) is RNLPID and isinstance(one, StackedController) and (one.size, two.size) == (1, 2)
    rows_q, rows_qd = np.stack([q, q + 0.1]), np.stack([qd, qd - 0.3])
    for _ in range(3):  # the integral state advances alike
        tau = one.compute(q, qd, q_r, qd_r, qdd_r)
        taus = two.compute(rows_q, rows_qd, q_r[None], qd_r[None], qdd_r[None])
        assert tau.shape == (2,) and np.array_equal(tau, taus[0])
        assert one.robust_norm[0] == two.robust_norm[0] > 0.0


def test_a_subclass_overriding_compute_runs_per_run_with_the_built_ins_numbers(paper):
    """A plugin subclass of a built-in that overrides compute (and calls super) runs through the per-run
    adapter, one state at a time; its torques and recorded robust norm are the stacked law's, to the bit."""
    from nlhinf.control.controllers import RNLPID
    from nlhinf.control.stacked import PerRun, stack
    from nlhinf.design.checked import make_design

    class Spy(RNLPID):
        def compute(self, q, qd, q_r, qd_r, qdd_r):
            return super().compute(q, qd, q_r, qd_r, qdd_r)

    design = make_design(paper)
    q_r, qd_r, qdd_r = np.array([[0.3, -0.2]]), np.array([[0.5, 0.1]]), np.array([[1.0, -2.0]])
    rows_q, rows_qd = q_r + np.array([[0.04, -0.03], [0.1, 0.2]]), qd_r + np.array([[-0.2, 0.1], [0.0, 0.3]])
    per_run = PerRun(Spy, paper.nominal_model, design, 2)
    fast = stack("rnlpid", paper.nominal_model, design, 2)
    for _ in range(3):
        a = per_run.compute(rows_q, rows_qd, q_r[0], qd_r[0], qdd_r[0]).copy()
        b = fast.compute(rows_q, rows_qd, q_r, qd_r, qdd_r)
        assert np.array_equal(a, b) and np.array_equal(per_run.robust_norm, fast.robust_norm)


def test_the_two_class_names_remain_as_deprecated_factories(paper):
    """``StackedLinearPID(law, model, design, size)`` of the two-class layout warns and builds the law."""
    from nlhinf.control import stacked
    from nlhinf.control.controllers import LinearPID
    from nlhinf.design.checked import make_design

    design = make_design(paper)
    with pytest.warns(DeprecationWarning, match="use LinearPID\\(model, design, size\\)"):
        law = stacked.StackedLinearPID(LinearPID, paper.nominal_model(), design, 3)
    assert type(law) is LinearPID and law.size == 3
    with pytest.raises(AttributeError, match="StackedNothing"):
        stacked.StackedNothing  # noqa: B018


@pytest.mark.parametrize("n", [1, 2, 3, 6, 7])
def test_the_compiled_error_lyapunov_solve_equals_the_numpy_one(n):
    """nlhinf.control.kernels.lyapunov_rows (the reduced system by a compiled LU up to three joints, LAPACK's
    Schur method from compiled code above) against solve_error_lyapunov_stack: within 1e-12 of max |P| (seen:
    ~4e-14), the same P whatever the stack."""
    from nlhinf.control import kernels
    from nlhinf.control.lyapunov import REDUCED_MAX, reduced_system

    rng = np.random.default_rng(20 + n)
    m, b = 3 * n, 4
    gains = np.concatenate([30 * np.eye(n), 300 * np.eye(n), 1000 * np.eye(n)], axis=1)
    K = gains * (1 + 0.2 * rng.normal(size=(b, n, m)))
    Phi = np.eye(m) + 0.1 * (lambda r: r @ r.T)(rng.normal(size=(m, m)))
    if n <= REDUCED_MAX:
        gidx, gval, rhs = reduced_system(n, Phi)
    else:
        gidx, gval, rhs = np.zeros((2, 0), dtype=np.int64), np.zeros(0), np.zeros(0)
    r = len(rhs)

    def solve(K):
        P, failed = np.zeros((len(K), m, m)), np.zeros(len(K), dtype=np.int32)
        scratch, iwork = np.zeros(kernels.scratch_size(n, r)), np.zeros(6 + 3 * n + r, dtype=np.int32)
        chars = np.frombuffer(b"VNT", dtype=np.uint8).copy()
        assert kernels.lyapunov_rows(K, Phi, gidx, gval, rhs, scratch, iwork, chars, P, failed) == 0
        return P

    P, ref = solve(K), solve_error_lyapunov_stack(K, Phi)
    np.testing.assert_allclose(P, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    # the stack reversed as the loop holds it (C order: a reversed view would be another signature to compile)
    assert np.array_equal(solve(K[2:3])[0], P[2]) and np.array_equal(solve(np.ascontiguousarray(K[::-1]))[::-1], P)


@pytest.fixture(scope="module")
def xarm7():
    """A 7-joint arm whose RNL PID is designable (alpha < 1 over its box)."""
    from nlhinf.app.scenario_files import load_scenario

    return load_scenario("arm_xarm7")


@pytest.fixture(scope="module")
def xarm7_design(xarm7):
    from nlhinf.design.checked import make_design

    return make_design(xarm7)


def _laws_on_both_paths(cls, sc, design, size, monkeypatch):
    """The law ``cls`` for ``size`` runs on the numpy path and on the compiled one."""
    laws = {}
    for path in ("numpy", "numba"):
        monkeypatch.setattr(cls, "kernels", path)
        laws[path] = cls(sc.nominal_model(), design, size)
    assert laws["numpy"].compiled is None and laws["numba"].compiled is not None
    return laws["numpy"], laws["numba"]


@pytest.mark.parametrize("size", [1, 3])
@pytest.mark.parametrize("case", ["two_link", "two_link_t1", "paper", "rm10_rule", "arm_xarm7"])
def test_the_compiled_kernels_equal_the_numpy_path_period_by_period(case, size, request, monkeypatch):
    """Every built-in law on n = 2 (two_link; with a T1 other than rho I; two_link_paper, phi of ed), 6
    (rm10_rule) and 7 (arm_xarm7), batches of one and three, fed the same states: the torque, the robust norm
    and the error state (its integral included) of the compiled kernels within 1e-12 of the numpy path's,
    relative to their largest entry, over 12 periods (seen: at most 4e-13, the RNL PID's; the others ~1e-15)."""
    import dataclasses

    from nlhinf.control.controllers import BUILTIN, CONTROLLERS
    from nlhinf.design.checked import make_design
    from nlhinf.errors import DesignError

    designs = {"rm10_rule": "rm10_design", "arm_xarm7": "xarm7_design"}
    sc = request.getfixturevalue({"arm_xarm7": "xarm7", "two_link_t1": "two_link"}.get(case, case))
    if case == "two_link_t1":  # T1 = diag(0.0455, 0.091): the NL PD's and NL PID's M T1^-1 M^-1 correction
        sc = sc.replace(weights=dataclasses.replace(sc.weights, Q1=np.diag([0.25, 1.0])))
    design = request.getfixturevalue(designs[case]) if case in designs else make_design(sc)
    rng = np.random.default_rng(size)
    for name in BUILTIN:
        try:
            ref, fast = _laws_on_both_paths(CONTROLLERS[name], sc, design, size, monkeypatch)
        except DesignError:  # an arm whose uncertainty box leaves alpha >= 1 has no RNL PID
            continue
        n = ref.n
        for _ in range(12):
            q_r, (qd_r, qdd_r) = design.home[None] + 0.2 * rng.normal(size=(1, n)), rng.normal(size=(2, 1, n))
            q, qd = q_r + 0.05 * rng.normal(size=(size, n)), qd_r + 0.5 * rng.normal(size=(size, n))
            a = ref.compute(q, qd, q_r, qd_r, qdd_r).copy()
            b = fast.compute(q, qd, q_r, qd_r, qdd_r)
            for x, y in ((a, b), (ref.robust_norm, fast.robust_norm), (ref.x, fast.x)):
                np.testing.assert_allclose(y, x, rtol=0, atol=1e-12 * max(np.abs(x).max(), 1e-300), err_msg=name)


def test_a_law_whose_kernel_hook_is_replaced_runs_the_numpy_path(paper, monkeypatch):
    """The kernels do the arithmetic of _torque, xi, gain_norm, lyapunov...: a subclass replacing one (or a patch
    of the built-in's) runs the numpy path, so that the replacement acts; a subclass that replaces none (or only
    compute) keeps the kernels; NLHINF_KERNELS's switch is the class's ``kernels``."""
    from nlhinf.control.controllers import NLPID, RNLPID, ComputedTorque
    from nlhinf.design.checked import make_design

    design = make_design(paper)

    class Plain(RNLPID):
        def compute(self, q, qd, q_r, qd_r, qdd_r):
            return super().compute(q, qd, q_r, qd_r, qdd_r)

    class Wider(RNLPID):
        @staticmethod
        def gain_norm(K):
            return 2.0 * RNLPID.gain_norm(K)

    assert Plain(paper.nominal_model(), design).compiled is not None
    assert Wider(paper.nominal_model(), design).compiled is None
    monkeypatch.setattr(NLPID, "_torque", lambda self, q, qd, qdd_r: ComputedTorque._torque(self, q, qd, qdd_r))
    assert NLPID(paper.nominal_model(), design).compiled is None
    monkeypatch.setattr(RNLPID, "kernels", "numpy")
    assert RNLPID(paper.nominal_model(), design).compiled is None
    monkeypatch.setattr(RNLPID, "kernels", "fortran")
    with pytest.raises(ValueError, match="NLHINF_KERNELS must be 'numba' or 'numpy'"):
        RNLPID(paper.nominal_model(), design)


def test_the_compiled_lu_pivots_on_the_first_of_tied_candidates():
    """kernels._lu's abs(a[r, c]) > big: of two rows whose entries tie in magnitude (|1| and |-1| in column 0),
    the first is the pivot, as LAPACK's dgetf2 takes idamax's first largest: no swap, then row 1 (2.0 against
    one float less in column 1 after elimination) is pivot 1."""
    from nlhinf.control import kernels

    a, piv = np.array([[1.0, 2.0], [-1.0, 3.0]]), np.zeros(2, dtype=np.int64)
    assert kernels._lu(a, piv)
    assert piv.tolist() == [0, 1]
    np.testing.assert_array_equal(a, [[1.0, 2.0], [-1.0, 5.0]])  # L's -1 below the unit diagonal, U = [1 2; 0 5]


def test_the_compiled_jacobi_rotation_at_theta_zero_takes_t_one():
    """kernels._rotate's theta < 0.0 (t = -t): at theta = 0 (equal diagonal entries) the rotation takes the
    root t = +1, so [[1, 0.5], [0.5, 1]] becomes diag(0.5, 1.5) (t = -1 would give diag(1.5, 0.5)); one float
    of theta either side keeps that order below zero and above it."""
    from nlhinf.control import kernels

    for qq, want in ((1.0, [0.5, 1.5]), (float(np.nextafter(1.0, 2.0)), [0.5, 1.5])):
        g = np.array([[1.0, 0.5], [0.5, qq]])
        kernels._rotate(g, 0, 1)
        np.testing.assert_allclose(np.diag(g), want, rtol=1e-15, atol=0)
        assert abs(g[0, 1]) < 1e-15
    g = np.array([[float(np.nextafter(1.0, 2.0)), 0.5], [0.5, 1.0]])  # theta one float below zero: t = -1
    kernels._rotate(g, 0, 1)
    np.testing.assert_allclose(np.diag(g), [1.5, 0.5], rtol=1e-15, atol=0)


@pytest.mark.parametrize("n, unknowns", [(2, 11), (3, 24), (4, 0)])
def test_the_reduced_lyapunov_system_serves_up_to_reduced_max_joints(n, unknowns):
    """reduced_unknowns' n <= REDUCED_MAX (3): 2 and 3 joints solve the reduced system of (5n^2 + n)/2 unknowns
    (11, 24, as many as reduced_system gives), 4 joints none (the Schur method, state by state)."""
    from nlhinf.control.lyapunov import REDUCED_MAX, reduced_system, reduced_unknowns

    assert REDUCED_MAX == 3 and reduced_unknowns(n) == unknowns
    if unknowns:
        assert reduced_system(n, np.eye(3 * n))[2].shape == (unknowns,)


def test_a_schur_lyapunov_solve_without_a_lapack_failure_is_taken_as_it_is(monkeypatch):
    """solve_lyapunov's info < 0 (dtrsyl refused an argument): at info = 0, the solve of every well-posed
    system, dtrsyl's answer is the result and scipy's checked solver is not called; it solves
    Abar' P + P Abar + Phi = 0 to rounding."""
    from types import SimpleNamespace

    from nlhinf.control import lyapunov

    def refuse(*args):
        raise AssertionError("the fallback solver was called")

    monkeypatch.setattr(lyapunov, "sla", SimpleNamespace(solve_continuous_lyapunov=refuse))
    Abar = lyapunov.error_chain(1)
    Abar[:1] = -np.array([[30.0, 300.0, 1000.0]])
    P = lyapunov.solve_lyapunov(Abar, np.eye(3))
    np.testing.assert_allclose(Abar.T @ P + P @ Abar, -np.eye(3), rtol=0, atol=1e-9)


@pytest.mark.parametrize("step", [-1, 0, 1])
def test_the_compiled_largest_eigenvalue_stops_at_its_off_diagonal_threshold_itself(step):
    """kernels._largest_eigenvalue's off <= 1e-36 diag: for [[1, b], [b, 1]] with b^2 exactly 1e-36 x 2 (the
    squared diagonal) no rotation is made and the answer is 1.0, the eigenvalue 1 + b rounded; so one float of
    b below. One float above, the rotations run (a 45-degree one: equal diagonal entries) and their rounding
    gives 1 - 2^-52, two floats below 1: the threshold is where the answer changes."""
    from nlhinf.control import kernels

    b = 1.414213562373095e-18
    assert b * b == 1e-36 * 2.0
    b = float(np.nextafter(b, step * np.inf)) if step else b
    g = np.array([[1.0, b], [b, 1.0]])
    assert kernels._largest_eigenvalue(g) == (1.0 - 2.0**-52 if step > 0 else 1.0)
