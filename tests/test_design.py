"""nlhinf.design: one design per scenario content and code, cached without changing a bit."""

import pickle

import numpy as np

from nlhinf.design import design_key, prepare


def test_a_cached_design_is_the_computed_design_bit_for_bit(two_link, tmp_path, monkeypatch):
    monkeypatch.setenv("NLHINF_CACHE", "off")
    fresh_design, fresh_pred = prepare(two_link)
    monkeypatch.setenv("NLHINF_CACHE", str(tmp_path))
    first = prepare(two_link)  # computes and stores
    assert len(list((tmp_path / "design").glob("*.pkl"))) == 1
    second = prepare(two_link)  # reads back
    for design, pred in (first, second):
        assert pickle.dumps(design) == pickle.dumps(fresh_design)
        assert pred == fresh_pred
    np.testing.assert_array_equal(second[0].nlpid.K0, fresh_design.nlpid.K0)


def test_the_cache_key_follows_the_scenario_content(two_link, tmp_path, monkeypatch):
    monkeypatch.setenv("NLHINF_CACHE", str(tmp_path))
    other = two_link.replace(timing=dict(control_rate=2000.0))
    assert design_key(other) != design_key(two_link)
    a, b = prepare(two_link)[0], prepare(other)[0]
    assert a.period == 1e-3 and b.period == 5e-4
    # a corrupt entry is recomputed, not trusted
    for entry in (tmp_path / "design").glob("*.pkl"):
        entry.write_bytes(b"not a pickle")
    assert prepare(other)[0].period == 5e-4


def test_robustness_levels_that_leave_the_design_share_its_cache_entry(two_link):
    """Noise, filters, torque limits and the plants' draw change no design or check; the delay changes the
    check (its map carries the delay line), so it keys apart."""
    from nlhinf.robustness import variant

    plain = design_key(two_link)
    for axis, level in (("noise", 1e-3), ("velocity_cutoff", 50.0), ("lag", 0.01), ("deviation", 3.0)):
        assert design_key(variant(two_link, axis, level, 0)) == plain, axis
    assert design_key(variant(two_link, "delay", 1.0, 0)) != plain
    assert design_key(variant(two_link, "rate", 500.0, 0)) != plain


def test_the_layer_prediction_follows_the_plants_not_only_the_design(two_link, tmp_path, monkeypatch):
    from nlhinf.boundary_layer import predicted_layer
    from nlhinf.robustness import variant

    monkeypatch.setenv("NLHINF_CACHE", str(tmp_path))
    design = prepare(two_link)[0]
    short = two_link.replace(timing=dict(duration=0.5))
    plain = predicted_layer(short, design, (0,))[0]
    far = predicted_layer(variant(short, "deviation", 4.0, 0), design, (0,))[0]
    assert len(list((tmp_path / "layer").glob("*.pkl"))) == 2
    assert far.peak_error.max() > plain.peak_error.max()
