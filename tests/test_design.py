"""nlhinf.design: one design per scenario content and code, cached without changing a bit."""

import dataclasses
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
    other = dataclasses.replace(two_link, control_rate=2000.0)
    assert design_key(other) != design_key(two_link)
    a, b = prepare(two_link)[0], prepare(other)[0]
    assert a.period == 1e-3 and b.period == 5e-4
    # a corrupt entry is recomputed, not trusted
    for entry in (tmp_path / "design").glob("*.pkl"):
        entry.write_bytes(b"not a pickle")
    assert prepare(other)[0].period == 5e-4
