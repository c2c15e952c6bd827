"""A plugin's boundary layer is checked with its own law: nlhinf.design.boundary_layer calls the class's functions.

The check marches a reduced model with the checked class's ``frozen_gain``, ``lyapunov``, ``gain_norm``, ``xi``
and ``relay_growth`` (the contract in the ``Controller`` docstring). The RNL PID's predictions stay those of the
inline eq. (23) they replace; a subclass with twice the RNL PID's xi is predicted with twice the xi, and runs with
it; a class that claims a boundary layer without the functions is refused in one line.
"""

import dataclasses
import textwrap

import numpy as np
import pytest

from nlhinf.control.controllers import CONTROLLERS, RNLPID, frozen_terms, register, resolve_controller
from nlhinf.control.stacked import stack
from nlhinf.design.boundary_layer import LayerVerdict, predicted_layer, visited_layer
from nlhinf.design.checked import make_design
from nlhinf.errors import PluginError

from ..app.test_cli import assert_one_line_error, in_process

FIELDS = ("excess", "growth", "worst_time", "xi_max", "layer_max", "relay_growth")

#: visited_layer(two_link_paper, make_design(two_link_paper), seeds' plants, band=0) at main f5c26db, where
#: boundary_layer.py wrote eq. (23) out inline as ``base + M_bar (gamma_v v^2 + gamma_d v) / (1 - alpha) +
#: alpha ||K||_2 ||x|| / (1 - alpha)``: seed -> (verdict, *FIELDS, peak |e| per joint), as float.hex.
MAIN = {
    0: ("diverges", "0x1.05189fa6be0bcp+0", "0x1.a80bc5c8a4d66p+5", "0x1.8000000000000p-1", "0x1.6bed4acf43ffcp+7",
        "0x1.5e65a6c56589fp-6", "0x1.bbabb0c381df3p+4", ("0x1.e7cef22ac7fc1p-16", "0x1.95e611bdfa4c4p-15")),
    1: ("stable", "0x1.ffff62a05660bp-1", "0x1.0000000000000p+0", "0x1.8000000000000p-1", "0x1.565bf1a836ed5p+7",
        "0x1.25d3ba7dddc15p-6", "0x1.592ce97c6e2c4p+4", ("0x1.8b2595c843dd3p-16", "0x1.2ad3939e15402p-15")),
    4: ("diverges", "0x1.202175db4835fp+0", "0x1.a9fe01958effcp+199", "0x0.0p+0", "0x1.d39e86f308bafp+7",
        "0x1.86d3f8d739ba3p-7", "0x1.f3513d606987fp+4", ("0x1.1a3c01e29a2bep-15", "0x1.2cbc52a584557p-14")),
}  # fmt: skip


def test_the_rnl_pids_predictions_are_mains_inline_eq23_to_rounding(paper):
    """The class's xi (``xi_den (alpha Q_max + alpha ||K|| ||x|| + M_bar phi)``, ||K|| from the eigenvalues of
    K K') and the inline one (``alpha / (1 - alpha)`` terms summed, ||K|| by an SVD) are eq. (23) in two orders
    of rounding: a few ulps in xi, carried through a bisected fixed point and a march of ~450 points (seen: 3e-15
    relative on xi, |w| / eps, the excess and the peaks). The run's growth is the exponential of up to
    duration / Ts = 2e5 per-sample logs of the excess, so its relative error is that many times the excess's:
    held to 1e-13 * duration / Ts (seen: 8e-13)."""
    design = make_design(paper)
    seeds = tuple(MAIN)
    got = visited_layer(paper, design, [paper.factors(s) for s in seeds], band=0)
    samples = paper.timing.duration / paper.timing.period
    for seed, v in zip(seeds, got):
        verdict, *fields, peak = MAIN[seed]
        assert v.verdict == verdict, (seed, v)
        for name, value in zip(FIELDS, fields):
            rtol = 1e-13 * samples if name == "growth" else 1e-13
            np.testing.assert_allclose(getattr(v, name), float.fromhex(value), rtol=rtol, atol=0, err_msg=name)
        np.testing.assert_allclose(v.peak_error, [float.fromhex(p) for p in peak], rtol=1e-13, atol=0)


def _doubled() -> str:
    """Register an RNL PID with twice eq. (23)'s xi (and so twice its relay growth); its registry name."""

    class DoubledXi(RNLPID):
        name = "doubled_xi"

        @classmethod
        def xi(cls, design, s, K_norm, x_norm):
            return 2.0 * RNLPID.xi(design, s, K_norm, x_norm)

        @classmethod
        def relay_growth(cls, design, terms):
            return 2.0 * RNLPID.relay_growth(design, terms)

    return register(DoubledXi).name


def test_a_plugin_with_twice_the_xi_is_predicted_with_its_own_law(paper):
    """Inside the layer the robust term is ``-(xi / epsilon) c B'P x``: twice the xi at epsilon is the RNL PID's
    xi at epsilon / 2, gain for gain. So the doubled law's reduced model is the RNL PID's at half the layer,
    with xi twice and ||w|| / epsilon half of it; every factor is a power of two, so the two agree to the bit."""
    name = _doubled()
    design = make_design(paper)
    plants = [paper.factors(s) for s in (0, 1)]
    mine = visited_layer(paper, design, plants, band=0, controller=name)
    half = visited_layer(paper, dataclasses.replace(design, epsilon=design.epsilon / 2), plants, band=0)
    for m, h in zip(mine, half):
        assert m.xi_max == 2.0 * h.xi_max and m.layer_max == 0.5 * h.layer_max, (m, h)
        assert m.relay_growth == 2.0 * h.relay_growth
        assert (m.excess, m.growth, m.worst_time) == (h.excess, h.growth, h.worst_time)
        np.testing.assert_array_equal(m.peak_error, h.peak_error)
    # and not with the RNL PID's law at epsilon, which the check used for any boundary_layer class before
    for seed, m in zip((0, 1), mine):
        builtin = float.fromhex(MAIN[seed][1 + FIELDS.index("xi_max")])
        assert abs(m.xi_max / builtin - 1.0) > 0.1, (m, builtin)


def test_a_plugins_layer_verdicts_are_cached_apart_from_the_built_ins(paper, tmp_path, monkeypatch):
    """The cache keys a plugin's entry by its name and source: the built-in's entry is never served for it, and
    each entry is computed with its own controller's law (the march itself stubbed: only the keys are tested)."""
    from nlhinf.design import boundary_layer

    def march(scenario, design, plants, controller):  # xi_max says whose law computed the entry
        verdict = LayerVerdict("stable", 0.5, 1.0, 0.0, float(len(controller)), 0.1, 0.5, np.zeros(2))
        return [verdict] * len(plants)

    monkeypatch.setenv("NLHINF_CACHE", str(tmp_path))
    monkeypatch.setattr(boundary_layer, "visited_layer", march)
    name = _doubled()
    design = make_design(paper)
    for _ in range(2):  # computed, then read
        assert predicted_layer(paper, design, (1,))[1].xi_max == len("rnlpid")
        assert predicted_layer(paper, design, (1,), controller=name)[1].xi_max == len(name)
    assert len(list((tmp_path / "layer").glob("*.json"))) == 2


def test_a_plugin_with_twice_the_xi_runs_with_it(paper, monkeypatch):
    """Outside the layer ||Delta v|| = xi: the doubled plugin's stacked law applies twice the RNL PID's, and that
    is eq. (23) at the state (K and ||x|| as the controller sees them: rounding only, 1e-12). A replaced xi runs
    the numpy path (the kernels would bypass it), so the RNL PID is taken on that path too: twice to the bit."""
    monkeypatch.setattr(RNLPID, "kernels", "numpy")
    name = _doubled()
    design = make_design(paper)
    n = paper.robot.n
    q_r, qd_r, qdd_r = np.array([0.3, -0.2]), np.array([0.5, 0.1]), np.zeros(n)
    q, qd = q_r[None] + 0.05, qd_r[None] - 0.2  # |w| >> epsilon: the relay branch
    norms = {}
    for c in ("rnlpid", name):
        law = stack(c, paper.nominal_model, design, 1)
        law.compute(q, qd, q_r, qd_r, qdd_r)
        norms[c] = law.robust_norm[0]
    assert norms[name] == 2.0 * norms["rnlpid"]
    K = RNLPID.frozen_gain(design, frozen_terms(paper.nominal_model(), design, q, qd))
    x = np.concatenate([qd - qd_r, q - q_r, np.zeros((1, n))], axis=1)
    s = np.linalg.norm(qd) if design.phi == "qd" else np.linalg.norm(x[0, :n])
    xi = RNLPID.xi(design, s, RNLPID.gain_norm(K)[0], np.linalg.norm(x))
    np.testing.assert_allclose(norms[name], 2.0 * xi, rtol=1e-12)


def test_only_a_boundary_layer_controller_is_checked(paper):
    with pytest.raises(PluginError, match="'nlpid' has no boundary layer"):
        visited_layer(paper, make_design(paper), [paper.factors(0)], controller="nlpid")


PLUGINS = """
from nlhinf import Controller
from nlhinf.control.controllers import ComputedTorque

class Bare(Controller):
    name = "bare_layer"
    boundary_layer = True

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        return qdd_r

class Half(ComputedTorque):
    name = "half_layer"
    boundary_layer = True
"""


@pytest.mark.parametrize(
    "cls, missing",
    [
        ("Bare", "frozen_gain, lyapunov, gain_norm, xi, layer_gain, relay_growth"),
        ("Half", "lyapunov, gain_norm, xi, layer_gain, relay_growth"),  # ComputedTorque gives its frozen_gain
    ],
)
def test_a_boundary_layer_without_its_functions_is_refused_in_one_line(tmp_path, capsys, cls, missing):
    path = tmp_path / "layers.py"
    path.write_text(textwrap.dedent(PLUGINS))
    spec = f"{path}:{cls}"
    fragment = f"{cls} sets boundary_layer = True but lacks the classmethods {missing} "
    with pytest.raises(PluginError) as info:
        resolve_controller(spec)
    assert fragment in str(info.value) and "\n" not in str(info.value)
    assert not any(c.__name__ == cls for c in CONTROLLERS.values())
    assert_one_line_error(in_process(capsys, "run", "two_link", "--controller", spec), fragment)
