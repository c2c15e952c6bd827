"""What a bench does beside its runs, folded into them (issue 22, target 5): the nominal-plant runs as rows of
the sweep's own batches, and the report's figures drawn by a forked process per spare core.

Each case compares the folded form with the separate one it replaced, bit for bit: the nominal plant's
metrics with those of a sweep of the nominal-plant scenario alone (each run a batch of one, the plain loop),
the figures' PNG bytes with those drawn in this process, and a figure that fails or is cut in a forked share
with the report's note or Ctrl-C as before.
"""

import os

import numpy as np
import pytest

from nlhinf.analysis import plots, report
from nlhinf.analysis.report import bench_report, nominal_plant_scenarios
from nlhinf.app.scenario_files import load_scenario
from nlhinf.sweep.bench import run_sweep

#: two_link cut to 0.3 s (its step torques at 0.1 s and 0.2 s kept, so that the nominal plant is pushed as
#: the perturbed ones are), its bound box sampled: a sweep of a few runs in about a second.
SHORT = 'base = "two_link"\nname = "two_link_paper"\nduration = 0.3\n'
SHORT += "[[disturbances]]\nkind = 'step_torque'\njoint = 'elbow'\ntorque = 5.0\nstart = 0.1\n"
SHORT += "[[disturbances]]\nkind = 'step_torque'\njoint = 'shoulder'\ntorque = 5.0\nstart = 0.2\n"
SHORT += "[uncertainty]\nbound_configurations = 3\nbound_vertices = 4\n"


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    # named as a claimed scenario so that nominal_plant_scenarios picks it, as the bench does
    path = tmp_path_factory.mktemp("overlap") / "two_link_paper.toml"
    path.write_text(SHORT)
    return load_scenario(str(path))


def _peaks(rows) -> dict:
    return {
        (r.controller, r.seed): (r.status, r.metrics.values["peak_error"], r.metrics.values["rms_error"]) for r in rows
    }


def test_the_nominal_plant_runs_in_the_sweeps_batches_as_it_runs_alone(scenario, tmp_path):
    """Rows of the sweep's batches on another plant give that plant's numbers exactly (the batched loop
    advances each row on its own plant); the journal and the recordings hold only the sweep's own runs."""
    (variant,) = nominal_plant_scenarios({scenario.name: scenario})
    folded = run_sweep([scenario], lambda sc: range(3), workers=1, out=tmp_path / "r", nominal=[variant])
    alone = run_sweep([variant], lambda sc: (0,), workers=1, batch=1)
    controllers = {r.controller for r in folded.rows}
    assert len(controllers) == 4 and folded.nominal is not None
    assert _peaks(folded.nominal.rows) == _peaks(alone.rows)
    assert set(_peaks(folded.nominal.rows)) == {(c, 0) for c in controllers}
    # the nominal plant is not seed 0's perturbed one: its peaks differ from that row's
    seed0 = {c: v for (c, s), v in _peaks(folded.rows).items() if s == 0}
    assert all(seed0[c][1] != v[1] for (c, _), v in _peaks(folded.nominal.rows).items())
    journal = (tmp_path / "r" / "runs.jsonl").read_text().splitlines()
    assert len(journal) == len(folded.rows) == 3 * 4
    assert len(list((tmp_path / "r").rglob("*.mcap"))) == 3 * 4


def test_the_nominal_rows_are_the_same_with_two_workers(scenario):
    (variant,) = nominal_plant_scenarios({scenario.name: scenario})
    one = run_sweep([scenario], lambda sc: range(2), workers=1, nominal=[variant])
    two = run_sweep([scenario], lambda sc: range(2), workers=2, nominal=[variant], meanwhile=lambda: None)
    assert _peaks(one.nominal.rows) == _peaks(two.nominal.rows)
    assert _peaks(one.rows) == _peaks(two.rows)


@pytest.fixture(scope="module")
def sweep(scenario):
    # four finished seeds: the sensitivity ranking (a third figure) needs as many
    return run_sweep([scenario], lambda sc: range(4), workers=1)


def _report(sweep, out, failures=None):
    out.mkdir(exist_ok=True)
    return bench_report(sweep, header="h", out=out, plot_failures=failures)


def test_the_figures_drawn_beside_this_process_are_the_bytes_it_draws_itself(sweep, tmp_path, monkeypatch):
    forked = _report(sweep, tmp_path / "forked")
    monkeypatch.setattr(os, "cpu_count", lambda: 1)  # no core to spare: every figure drawn here
    here = _report(sweep, tmp_path / "here")
    assert forked == here
    names = sorted(p.name for p in (tmp_path / "here").glob("*.png"))
    assert len(names) == 3
    for name in names:
        assert (tmp_path / "forked" / name).read_bytes() == (tmp_path / "here" / name).read_bytes()


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="one core: no figure is drawn in a forked process")
def test_a_figure_that_fails_or_is_cut_in_a_forked_share_is_reported_as_before(sweep, tmp_path, monkeypatch):
    """With two or more cores the second figure (the ratios) is a forked process's."""

    def fails(*args, **kwargs):
        raise RuntimeError("injected")

    monkeypatch.setattr(plots, "ratio_boxplots", fails)
    failures: list[str] = []
    text = _report(sweep, tmp_path / "a", failures)
    assert "(The plots of two_link_paper could not be drawn: RuntimeError: injected.)" in text
    assert "-errors.png)" not in text and failures == [
        "the plots of two_link_paper could not be drawn (RuntimeError: injected)"
    ]

    def cut(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(plots, "ratio_boxplots", cut)
    with pytest.raises(KeyboardInterrupt):
        _report(sweep, tmp_path / "b")


def test_draw_keeps_the_figures_order_over_the_shares(tmp_path):
    """Five figures over the shares: each outcome where its figure stands (file name, or why it failed)."""

    def figure(i):
        def draw(path):
            if i == 3:
                raise ValueError(f"figure {i}")
            path.write_bytes(np.int64(i).tobytes())
            return path

        return (f"f{i}", draw, (tmp_path / f"f{i}.png",))

    outcomes = report._draw([figure(i) for i in range(5)])
    assert outcomes == [(f"f{i}.png", "") if i != 3 else (None, "ValueError: figure 3") for i in range(5)]
    assert [np.frombuffer((tmp_path / f"f{i}.png").read_bytes(), np.int64)[0] for i in (0, 1, 2, 4)] == [0, 1, 2, 4]


def _square(x: int) -> int:
    return x * x


def test_a_pools_meanwhile_runs_once_in_this_process_and_its_errors_are_its_own():
    from nlhinf.sweep.executor import LocalPool

    calls: list[int] = []
    got = dict(LocalPool(_square, 2, meanwhile=lambda: calls.append(os.getpid())).run(range(6)))
    assert got == {i: i * i for i in range(6)} and calls == [os.getpid()]

    def fails():
        raise RuntimeError("not the pool's")

    assert dict(LocalPool(_square, 2, meanwhile=fails).run(range(3))) == {0: 0, 1: 1, 2: 4}
