"""nlhinf.app.rerun_view: opening recordings in Rerun as a library call, without argv (issue 32).

``python -m nlhinf view`` is the command line's face of :func:`view_recordings`; test_viewer.py and
test_cli_run_view.py pin its messages and the .rrd it writes. These call it from Python on a short run.
"""

import pytest

from nlhinf.app.rerun_view import ViewOptions, ViewOutputs, view_recordings
from nlhinf.errors import RecordingError

from ..sweep.test_recording import rrd_rows
from .test_viewer import recorded_results


@pytest.fixture(scope="module")
def results(two_link, two_link_design, tmp_path_factory):
    """A results folder with two controllers' recordings of 0.2 s of the 2-link arm, seed 1."""
    sc = two_link.replace(timing=dict(duration=0.2))
    return recorded_results(tmp_path_factory.mktemp("results"), sc, two_link_design, ("pid", "nlpd"), 1)


def test_view_recordings_saves_the_runs_it_returns(results, tmp_path, capsys):
    rrd = tmp_path / "v.rrd"
    outputs = view_recordings(results, ViewOptions(scenario="two_link", seed=1, save=rrd))
    assert isinstance(outputs, ViewOutputs) and outputs.saved == rrd and rrd.is_file()
    assert sorted(r.meta["controller"] for r in outputs.recordings) == ["nlpd", "pid"]
    assert {len(r.t) for r in outputs.recordings} == {200}
    rows = rrd_rows(rrd)
    assert rows["/error/elbow/pid"] == rows["/torque/shoulder/nlpd"] == 200
    assert not list(tmp_path.glob(".*partial")) and capsys.readouterr() == ("", "")
    # one recording file, without a scenario or seed
    one = view_recordings(results / "runs" / "two_link" / "pid-seed0001.mcap", ViewOptions(save=tmp_path / "one.rrd"))
    assert [r.meta["controller"] for r in one.recordings] == ["pid"]


def test_view_recordings_refuses_before_a_file_is_begun(results, tmp_path):
    with pytest.raises(RecordingError, match="is a results folder: give --scenario and --seed"):
        view_recordings(results, ViewOptions(save=tmp_path / "x.rrd"))
    with pytest.raises(RecordingError, match="is a directory"):
        view_recordings(results, ViewOptions(scenario="two_link", seed=1, save=tmp_path))
    assert not list(tmp_path.iterdir())
