"""nlhinf.control.synthesis: the closed form (20) against the general algorithm of Section 3, and eq. (18)."""

import numpy as np
import pytest

from nlhinf.control.synthesis import _riccati, diagonal_gains, synthesize
from nlhinf.errors import SynthesisError
from nlhinf.model.weights import Weights


def random_spd(rng, n, scale=1.0):
    a = rng.normal(size=(n, n))
    return scale * (a @ a.T + n * np.eye(n))


def random_state(rng, n):
    return random_spd(rng, n), rng.normal(size=(n, n))


@pytest.mark.parametrize("n", [2, 6])
@pytest.mark.parametrize("w", [(0.5, 1.0, 2.0, 0.01), (0.5, 1.0, 3.0, 0.4), (0.5, 1.0, 0.0, 0.091)])
def test_general_route_equals_closed_form_in_diagonal_case(n, w):
    rng = np.random.default_rng(n)
    syn = synthesize(Weights.diagonal(n, *w))
    for _ in range(5):
        M, C = random_state(rng, n)
        K = syn.gains(M, C)
        KD, KP, KI = diagonal_gains(M, C, *w)
        scale = np.abs(np.hstack([KD, KP, KI])).max()
        np.testing.assert_allclose(K, np.hstack([KD, KP, KI]), rtol=0, atol=1e-11 * scale)


def test_diagonal_gains_do_not_depend_on_gamma():
    rng = np.random.default_rng(1)
    M, C = random_state(rng, 2)
    w = (0.5, 1.0, 2.0, 0.01)
    Ks = [synthesize(Weights.diagonal(2, *w, gamma=g)).gains(M, C) for g in (0.0101, 0.05, 1.0, 100.0, np.inf)]
    for K in Ks[1:]:
        np.testing.assert_allclose(K, Ks[0], rtol=1e-10, atol=0)
    # while T itself does depend on gamma (T1 = w1 / sqrt(1/wu^2 - 1/gamma^2))
    T1s = [synthesize(Weights.diagonal(2, *w, gamma=g)).T1[0, 0] for g in (0.0101, np.inf)]
    assert T1s[0] == pytest.approx(0.5 / np.sqrt(1e4 - 1 / 0.0101**2), rel=1e-12)
    assert T1s[1] == pytest.approx(0.5 * 0.01, rel=1e-12)


def commuting_weights(rng, n, gamma):
    """Full (non-diagonal) Q2, Q3 sharing eigenvectors, scalar Q1 and R.

    The theorem needs X, Y, Z symmetric; with R = wu^2 I and Q1 = w1^2 I that
    holds exactly when T2 and T3 commute, i.e. when Q2 and Q3 do.
    """
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return Weights(
        Q1=0.25 * np.eye(n),
        Q2=V @ np.diag(rng.uniform(0.5, 2.0, n)) @ V.T,
        Q3=V @ np.diag(rng.uniform(1.0, 9.0, n)) @ V.T,
        R=0.16 * np.eye(n),
        Q13=V @ np.diag(rng.uniform(-0.1, 0.1, n)) @ V.T,
        gamma=gamma,
    )


def nonscalar_weights(rng, n, gamma):
    """Diagonal but not scalar blocks: T1 is then a matrix, not rho I (the T1^-1 generalisation)."""
    return Weights(
        Q1=np.diag(rng.uniform(0.1, 0.5, n)),
        Q2=np.diag(rng.uniform(0.5, 2.0, n)),
        Q3=np.diag(rng.uniform(1.0, 9.0, n)),
        R=np.diag(rng.uniform(0.01, 0.2, n)),
        Q12=np.diag(rng.uniform(-0.05, 0.05, n)),
        Q23=np.diag(rng.uniform(-0.05, 0.05, n)),
        S2=np.diag(rng.uniform(-0.01, 0.01, n)),
        gamma=gamma,
    )


@pytest.mark.parametrize("make", [commuting_weights, nonscalar_weights])
@pytest.mark.parametrize("gamma", [1.0, 3.0, np.inf])
def test_residual_of_eq_18_vanishes_for_nondiagonal_weights(make, gamma):
    rng = np.random.default_rng(7)
    w = make(rng, 3, gamma)
    syn = synthesize(w)
    assert np.abs(syn.residual()).max() < 1e-10
    if make is commuting_weights:  # full gain blocks
        KP = syn.gains(np.eye(3), np.zeros((3, 3)))[:, 3:6]
        assert np.abs(KP - np.diag(np.diag(KP))).max() > 1e-3
    else:
        assert not np.allclose(syn.T1, syn.T1[0, 0] * np.eye(3))


def test_nondiagonal_gains_depend_on_gamma():
    rng = np.random.default_rng(2)
    M, C = random_state(rng, 3)
    K1 = synthesize(nonscalar_weights(np.random.default_rng(9), 3, 1.0)).gains(M, C)
    K2 = synthesize(nonscalar_weights(np.random.default_rng(9), 3, np.inf)).gains(M, C)
    assert np.abs(K1 - K2).max() > 1e-3


def test_incompatible_cross_weights_are_refused():
    rng = np.random.default_rng(4)
    w = Weights(Q1=np.diag([0.1, 0.4]), Q2=np.eye(2), Q3=random_spd(rng, 2, 0.5), R=np.diag([0.01, 0.1]))
    with pytest.raises(SynthesisError, match="X is not symmetric"):
        synthesize(w)


@pytest.mark.parametrize("n", [2, 6])
def test_residual_of_eq_18_vanishes_for_paper_weights(n):
    for w in [(0.5, 1.0, 2.0, 0.01), (0.5, 1.0, 3.0, 0.4)]:
        syn = synthesize(Weights.diagonal(n, *w, gamma=2.0))
        assert np.abs(syn.residual()).max() < 1e-9


def test_nondiagonal_gains_reduce_to_section_4_formula_with_T1_inverse():
    """K = T1^-1 ([T2 T3 0] + M^-1 C T + M^-1 R^-1 (S' + T)), checked block by block."""
    rng = np.random.default_rng(3)
    w = nonscalar_weights(rng, 3, 2.0)
    syn = synthesize(w)
    M, C = random_state(rng, 3)
    Minv, Rinv, Ti = np.linalg.inv(M), np.linalg.inv(w.R), np.linalg.inv(syn.T1)
    KD = Ti @ (syn.T2 + Minv @ C @ syn.T1 + Minv @ Rinv @ (w.S1.T + syn.T1))
    KP = Ti @ (syn.T3 + Minv @ C @ syn.T2 + Minv @ Rinv @ (w.S2.T + syn.T2))
    KI = Ti @ (Minv @ C @ syn.T3 + Minv @ Rinv @ (w.S3.T + syn.T3))
    np.testing.assert_allclose(syn.gains(M, C), np.hstack([KD, KP, KI]), rtol=1e-12, atol=1e-12)


def test_closed_loop_of_diagonal_design_is_hurwitz_with_known_poles():
    """With C = 0, s^3 + K_D s^2 + K_P s + K_I = (s^2 + a s + b)(s + M^-1/wu^2)."""
    rng = np.random.default_rng(5)
    w1, w2, w3, wu = 0.5, 1.0, 2.0, 0.1
    M = random_spd(rng, 2)
    K = synthesize(Weights.diagonal(2, w1, w2, w3, wu)).gains(M, np.zeros((2, 2)))
    A = np.zeros((6, 6))
    A[:2] = -K
    A[2:4, :2] = np.eye(2)
    A[4:, 2:4] = np.eye(2)
    poles = np.linalg.eigvals(A)
    a, b = np.sqrt(w2**2 + 2 * w1 * w3) / w1, w3 / w1
    expected = np.concatenate([np.roots([1, a, b])] * 2 + [-np.linalg.eigvals(np.linalg.inv(M) / wu**2)])
    # match each expected pole to a distinct computed one
    remaining = list(poles)
    for p in expected:
        i = int(np.argmin([abs(p - r) for r in remaining]))
        assert abs(remaining.pop(i) - p) < 1e-7 * max(1.0, abs(p))
    assert poles.real.max() < 0


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"R": -np.eye(2)}, "R is not positive definite"),
        ({"R": np.zeros((2, 2))}, "R is not positive definite"),  # its edge: a zero eigenvalue
        ({"R": np.diag([1e-4, 0.0])}, "R is not positive definite"),
        ({"Q1": np.zeros((2, 2))}, "Q1 is not positive definite"),
        ({"gamma": 0.005}, "gamma = 0.005 is too small"),
        ({"Q13": -2.0 * np.eye(2)}, r"W'W = \[\[Q, S\], \[S', R\]\] is not positive semidefinite"),
        ({"Q2": np.array([[1.0, 0.5], [0.0, 1.0]])}, "Q2 is not symmetric"),
    ],
)
def test_inadmissible_weights_are_refused_with_the_failed_condition(kwargs, message):
    base = dict(Q1=0.25 * np.eye(2), Q2=np.eye(2), Q3=4.0 * np.eye(2), R=1e-4 * np.eye(2))
    base.update(kwargs)
    with pytest.raises(SynthesisError, match=message):
        synthesize(Weights(**base))


@pytest.mark.parametrize("gamma", [0.5, float(np.nextafter(0.5, 0.0)), float(np.nextafter(0.5, 1.0)), 0.5000001])
def test_gamma_must_exceed_the_root_of_r_s_largest_eigenvalue_strictly(gamma):
    """R = 0.25 I: gamma = 0.5 = sqrt(sigma_max(R)) exactly is refused (D = R^-1 - I / gamma^2 would be
    singular), as is anything below; one ulp above it synthesises, with T1 = w1 / sqrt(1 / w_u^2 - 1 / gamma^2)
    of the diagonal case (20)."""
    w = Weights(Q1=0.25 * np.eye(2), Q2=np.eye(2), Q3=4.0 * np.eye(2), R=0.25 * np.eye(2), gamma=gamma)
    if gamma <= 0.5:
        with pytest.raises(SynthesisError, match=f"gamma = {gamma:g} is too small: it must exceed .* = 0.5$"):
            synthesize(w)
        return
    T1 = synthesize(w).T1
    np.testing.assert_allclose(T1, 0.5 / np.sqrt(4.0 - 1.0 / gamma**2) * np.eye(2), rtol=1e-6, atol=0)


def test_riccati_without_real_solution_is_refused():
    """An indefinite constant term (reachable only through X, e.g. by non-PSD weights) has no real T."""
    eye = np.eye(2)
    with pytest.raises(SynthesisError, match="Riccati equation for T2 has no real solution"):
        _riccati(1e4 * eye, 1e-4 * eye, 1e4 * eye, np.zeros((2, 2)), np.diag([1.0, -0.5]), "T2")


def test_weights_without_integral_give_nl_pd():
    w = Weights.diagonal(2, 0.5, 1.0, 2.0, 0.01)
    syn = synthesize(w.without_integral())
    assert np.all(syn.T3 == 0) and np.all(syn.X == 0)
    K = syn.gains(np.eye(2), np.zeros((2, 2)))
    np.testing.assert_array_equal(K[:, 4:], 0.0)
    KD, KP, KI = diagonal_gains(np.eye(2), np.zeros((2, 2)), 0.5, 1.0, 0.0, 0.01)
    np.testing.assert_allclose(K, np.hstack([KD, KP, KI]), rtol=1e-12)


def _one_joint(**blocks):
    """Weights of one joint: Q1 = Q2 = Q3 = R = 1 and no cross terms unless ``blocks`` sets them (scalars)."""
    base = {"Q1": 1.0, "Q2": 1.0, "Q3": 1.0, "R": 1.0, **blocks}
    return Weights(**{name: np.array([[float(v)]]) for name, v in base.items()})


_EDGE = 1e-12
_SIDES = [float(np.nextafter(_EDGE, 0.0)), _EDGE, float(np.nextafter(_EDGE, 1.0))]
_Z_MESSAGE = r"Z - X Y\^-1 X \+ 2X is not positive definite"


@pytest.mark.parametrize("q", _SIDES)
def test_a_riccati_constant_term_may_be_negative_down_to_its_tolerance(q):
    """_riccati's min eig(Qt) < -1e-12 max(1, |Qt|): Qt = -1e-12 exactly (D = R = 1, no cross term) is taken as
    rounding and solves to T = 0 (its root clipped), as does one float above it; one float below is refused as
    indefinite, in the label's words."""

    one, zero = np.eye(1), np.zeros((1, 1))
    if q > _EDGE:
        with pytest.raises(SynthesisError, match="the Riccati equation for T9 has no real solution"):
            _riccati(one, one, one, zero, -q * one, "T9")
    else:
        assert _riccati(one, one, one, zero, -q * one, "T9").tolist() == [[0.0]]


@pytest.mark.parametrize("q", _SIDES)
def test_the_weight_is_positive_semidefinite_down_to_its_tolerance(q):
    """synthesize's min eig(W'W) < -1e-12 max(1, |W'W|): Q3 = -1e-12 exactly (the rest 1, so the scale is 1)
    passes that check and the Riccati one, and is refused further on, by the storage function (T3 = 0, so
    Z - X Y^-1 X + 2X = 0), as is one float above; one float below is refused as a weight not PSD."""
    message = r"the weight W'W = \[\[Q, S\], \[S', R\]\] is not positive semidefinite" if q > _EDGE else _Z_MESSAGE
    with pytest.raises(SynthesisError, match=message):
        synthesize(_one_joint(Q3=-q))


@pytest.mark.parametrize(
    "q12, message", [(float(np.nextafter(1.0, 0.0)), _Z_MESSAGE), (1.0, "Y is"), (1.0 + 2**-52, "Y is")]
)
def test_y_must_be_positive_not_zero(q12, message):
    """synthesize's min eig(Y) <= 0: every weight 1 (Q = the rank-one ones(3, 3), R = 1, so T1 = T2 = T3 = 1 and
    X = 0) gives Y = T1 T2 - Q12 = 0 at Q12 = 1, refused as not positive definite, and -2^-52 one float above;
    one float below, Y = 2^-53 > 0 passes, and the storage function's Z = 0 is refused instead."""
    with pytest.raises(SynthesisError, match=message):
        synthesize(_one_joint(Q12=q12, Q13=1.0, Q23=1.0))


@pytest.mark.parametrize("z", _SIDES)
def test_the_storage_function_with_an_integral_must_exceed_its_tolerance(z):
    """synthesize's smin <= 1e-12 max(1, |schur|) with integral weights: Q3 = Q13 = 0 gives T3 = 0 and X = 0, so
    Z - X Y^-1 X + 2X = -Q23 exactly; at 1e-12 it is refused (not positive definite), as one float below;
    one float above, the synthesis succeeds with that Z."""
    w = _one_joint(Q3=0.0, Q23=-z)
    if z > _EDGE:
        assert synthesize(w).Z.tolist() == [[z]]
    else:
        with pytest.raises(SynthesisError, match=_Z_MESSAGE):
            synthesize(w)
