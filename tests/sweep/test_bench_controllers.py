"""Issue 33 item 3: the bench runs what its tables use. A controller left out of a scenario's ``[bench]
controllers`` must render in every block that reads the scenario as not run (a missing row, a "-"), not crash."""

import json

import pytest


def test_the_blocks_that_read_two_link_paper_render_with_its_linear_pid_not_run():
    """Issue 33 item 3: a controller left out of a scenario's ``[bench] controllers`` is a missing row or a
    "-", never a crash. The committed runs of the 50 kHz family, its first 8 seeds, without the linear PID."""
    from nlhinf.app.docs import RESULTS, block

    data = json.loads(RESULTS.read_text())
    family = [n for n in data["seeds"] if n.startswith("two_link_paper")]
    runs = [r for r in data["runs"] if r[0] in family and r[2] < 8 and (r[0], r[1]) != ("two_link_paper", "pid")]
    data = dict(data, seeds={n: data["seeds"][n][:8] for n in family}, robustness={}, runs=runs)
    scenario = block("scenario two_link_paper", data)
    assert "| NL PID |" in scenario and "linear PID" not in scenario  # no row, no ratio against it
    summary = block("summary", data).splitlines()
    base = next(line for line in summary if line.startswith("| `two_link_paper` |"))
    assert base.split(" | ")[4:6] == ["-", "-"]  # NL PID / linear PID, RNL PID / linear PID: not run
    ablation = block("ablation two_link_paper", data)
    assert "| `two_link_paper` | the base | 8 |" in ablation


@pytest.mark.parametrize("given, ran", [(None, {"nlpd"}), (("pid",), {"pid"}), (("pid", "nlpid"), {"pid", "nlpid"})])
def test_the_command_lines_controllers_win_over_the_files_bench_list(two_link, given, ran):
    """A scenario's ``[bench] controllers`` is its default; ``--controllers`` (``controllers=``) replaces it:
    ``compare two_link_paper_bounds --controllers pid`` runs the linear PID, not the file's RNL PID."""
    from nlhinf.sweep.bench import run_sweep

    sc = two_link.replace(bench=dict(controllers=("nlpd",)), timing=dict(duration=0.02))
    sweep = run_sweep([sc], lambda s: (0,), workers=1, controllers=given)
    assert {r.controller for r in sweep.rows} == ran
