"""--resume reuses a journalled run only where every input is the same and the row and its recording are intact.

Each test makes a short sweep (0.3 s runs of the linear PID, one worker), changes one input or damages
one file, resumes, and checks by value which runs were reused and which were redone.
"""

import json
import textwrap
from pathlib import Path

import numpy as np
import pytest

from nlhinf.app.scenario_files import load_scenario
from nlhinf.control.controllers import CONTROLLERS, resolve_controller
from nlhinf.design.checked import design_key
from nlhinf.errors import PluginError
from nlhinf.loop.metrics import RunMetrics
from nlhinf.sweep.bench import run_sweep
from nlhinf.sweep.journal import ResultsFolder

ROOT = Path(__file__).resolve().parent.parent.parent


@pytest.fixture(autouse=True)
def _own_cache(tmp_path, monkeypatch):
    """Each test has its own design cache (the registry is restored by conftest's fixture)."""
    monkeypatch.setenv("NLHINF_CACHE", str(tmp_path / "cache"))


#: A small sample of the bound box (3 configurations x 4 vertices): each test's own cache designs in a fraction of a
#: second (the full box: seconds), and what a resume reuses does not depend on the box's size.
SMALL_BOX = "[uncertainty]\nbound_configurations = 3\nbound_vertices = 4\n"


@pytest.fixture
def short(two_link):
    return two_link.replace(
        name="short", timing=dict(duration=0.3), uncertainty=dict(bound_configurations=3, bound_vertices=4)
    )


def _sweep(scenario, folder, seeds=(0,), controllers=("pid",), resume=True, record=True):
    with ResultsFolder(folder, "resume") as owned:
        return run_sweep(
            [scenario], lambda s: seeds, workers=1, out=owned, controllers=controllers, resume=resume, record=record
        )


def _peaks(sweep):
    return {(r.controller, r.seed): r.metrics.values["peak_error"] for r in sweep.rows}


# --- every input in the hash ------------------------------------------------------------------------------


def _split_robot(folder: Path) -> Path:
    """The 2-link arm as a card in ``folder`` whose MJCF takes its <option> (gravity) from an included file."""
    xml = (ROOT / "mjcf" / "two_link.xml").read_text()
    start, end = xml.index("  <option"), xml.index("</option>") + len("</option>")
    (folder / "physics.xml").write_text(f"<mujoco>\n{xml[start:end]}\n</mujoco>\n")
    (folder / "arm.xml").write_text(xml[:start] + '  <include file="physics.xml"/>' + xml[end:])
    card = (ROOT / "mjcf" / "two_link.toml").read_text().replace('mjcf = "two_link.xml"', 'mjcf = "arm.xml"')
    (folder / "arm.toml").write_text(card)
    scenario = folder / "short.toml"
    text = 'base = "two_link"\nname = "short"\nrobot = "arm.toml"\nduration = 0.3\ndisturbances = []\n'
    scenario.write_text(text + SMALL_BOX)
    return scenario


def test_editing_a_file_the_mjcf_includes_changes_the_hash_the_design_and_reruns_on_resume(tmp_path):
    path = _split_robot(tmp_path)
    before = load_scenario(path)
    key = design_key(before)
    first = _sweep(before, tmp_path / "out", controllers=("pid", "rnlpid"))
    assert first.reused == 0 and len(first.rows) == 2
    physics = tmp_path / "physics.xml"
    physics.write_text(physics.read_text().replace('gravity="0 0 -9.81"', 'gravity="0 0 -12"'))
    after = load_scenario(path)
    assert after.content_hash != before.content_hash
    assert design_key(after) != key
    # the design cache serves the new bounds, not the stale ones (gamma_g bounds the gravity torque)
    assert first.designs["short"].bounds.gamma_g < _sweep(after, tmp_path / "o2").designs["short"].bounds.gamma_g
    again = _sweep(after, tmp_path / "out", controllers=("pid", "rnlpid"))
    assert again.reused == 0
    assert all(r.scenario_hash == after.content_hash for r in again.rows)
    assert _peaks(again) != _peaks(first)


def test_editing_the_robot_card_or_a_base_file_changes_the_hash(tmp_path):
    path = _split_robot(tmp_path)
    plain = load_scenario(path).content_hash
    card = tmp_path / "arm.toml"
    card.write_text(card.read_text().replace("runaway_torque = 1e4", "runaway_torque = 2e4"))
    from nlhinf.model.robots import load_robot

    load_robot.cache_clear()  # a new process reads the card again
    assert load_scenario(path).content_hash != plain
    (tmp_path / "base.toml").write_text((ROOT / "benchmarks" / "scenarios" / "two_link.toml").read_text())
    derived = tmp_path / "derived.toml"
    derived.write_text('base = "base.toml"\nname = "derived"\nduration = 0.3\ndisturbances = []\n')
    one = load_scenario(derived).content_hash
    base = tmp_path / "base.toml"
    base.write_text(base.read_text().replace("goal = [0.7853981633974483,", "goal = [0.7,"))
    assert load_scenario(derived).content_hash != one


def test_the_code_version_follows_numpy_scipy_and_mujoco(monkeypatch):
    import mujoco
    import numpy
    import scipy

    from nlhinf.model.data import code_version

    plain = code_version()
    try:
        for module in (numpy, scipy, mujoco):
            monkeypatch.setattr(module, "__version__", module.__version__ + ".post1")
            code_version.cache_clear()
            assert code_version() != plain, module.__name__
            monkeypatch.undo()
    finally:
        code_version.cache_clear()
    assert code_version() == plain


PLUGIN = '''
import numpy as np
from nlhinf import Controller

class JointPD(Controller):
    """Computed torque with a fixed joint PD."""
    name = "jointpd"

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        self.model.update(q, qd)
        return self.model.M @ (qdd_r - KP * (q - q_r) - 40.0 * (qd - qd_r)) + self.model.N

KP = 400.0
'''


def test_an_edit_of_a_plugin_within_the_second_that_keeps_its_size_loads_the_edited_code(tmp_path, monkeypatch):
    """Python's bytecode cache keys a source by its size and its mtime in whole seconds: a plugin edited within
    the same second to a text of the same size (KP 400.0 -> 100.0) must still load as edited, not from a stale
    .pyc, since its runs are filed under the edited source's digest."""
    import os
    import py_compile
    import sys

    monkeypatch.setattr(sys, "dont_write_bytecode", False)  # as in a shell without PYTHONDONTWRITEBYTECODE
    plugin = tmp_path / "same.py"
    plugin.write_text(PLUGIN.replace('name = "jointpd"', 'name = "samesize"'))
    stamp = plugin.stat().st_mtime_ns
    py_compile.compile(str(plugin))  # the bytecode a plain import of the first text leaves beside it
    name = resolve_controller(f"{plugin}:JointPD")
    key = CONTROLLERS[name].__module__
    assert sys.modules[key].KP == 400.0
    del CONTROLLERS[name], sys.modules[key]  # a new process: the edited file loads afresh
    plugin.write_text(PLUGIN.replace('name = "jointpd"', 'name = "samesize"').replace("KP = 400.0", "KP = 100.0"))
    os.utime(plugin, ns=(stamp, stamp))  # the same second and the same size: the .pyc still matches
    assert resolve_controller(f"{plugin}:JointPD") == name
    assert sys.modules[CONTROLLERS[name].__module__].KP == 100.0


def test_editing_a_plugin_reruns_its_runs_and_reuses_the_built_ins(short, tmp_path):
    import sys

    plugin = tmp_path / "mine.py"
    plugin.write_text(PLUGIN)
    name = resolve_controller(f"{plugin}:JointPD")
    first = _sweep(short, tmp_path / "out", controllers=("pid", name))
    assert {r.controller: r.code != first.rows[0].code for r in first.rows} == {"pid": False, "jointpd": True}
    # a new process: the edited file loads afresh
    del CONTROLLERS[name]
    del sys.modules[next(k for k, m in sys.modules.items() if getattr(m, "__file__", None) == str(plugin))]
    plugin.write_text(PLUGIN.replace("KP = 400.0", "KP = 100.0"))
    assert resolve_controller(f"{plugin}:JointPD") == name
    again = _sweep(short, tmp_path / "out", controllers=("pid", name))
    assert again.reused == 1  # the linear PID's run; the plugin's is redone with the new gain
    # the design check predicts every registered controller: the edited plugin's prediction is a new entry
    assert len(list((tmp_path / "cache" / "design").glob("*.json"))) == 2
    assert _peaks(again)[("pid", 0)] == _peaks(first)[("pid", 0)]
    assert _peaks(again)[(name, 0)]["shoulder"] > _peaks(first)[(name, 0)]["shoulder"]


def test_a_plugin_named_like_a_built_in_is_refused_naming_both(tmp_path, capsys):
    from nlhinf.app.cli import main

    plugin = tmp_path / "fake.py"
    plugin.write_text(PLUGIN.replace("class JointPD", "class LinearPID").replace('"jointpd"', '"pid"'))
    builtin = CONTROLLERS["pid"]
    with pytest.raises(PluginError) as info:
        resolve_controller(f"{plugin}:LinearPID")
    message = str(info.value)
    assert "'pid'" in message and "controllers.py" in message and str(plugin) in message and "\n" not in message
    assert CONTROLLERS["pid"] is builtin
    code = main(["run", "two_link", "--controller", f"{plugin}:LinearPID", "--json"])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("nlhinf: error: two controllers are named 'pid'") and err.count("\n") == 1


# --- the journal's rows and recordings -----------------------------------------------------------------


def test_a_row_whose_metric_was_edited_is_redone_not_reused(short, tmp_path):
    first = _sweep(short, tmp_path, seeds=(0, 1))
    journal = tmp_path / "runs.jsonl"
    lines = journal.read_text().splitlines()
    row = json.loads(lines[0])
    true_peak = row["metrics"]["peak_error"]["shoulder"]
    row["metrics"]["peak_error"]["shoulder"] = 1e-9  # a falsified result, the checksum left as it was
    journal.write_text("\n".join([json.dumps(row), *lines[1:]]) + "\n")
    again = _sweep(short, tmp_path, seeds=(0, 1))
    assert again.reused == 1
    assert _peaks(again) == _peaks(first)
    assert next(r for r in again.rows if r.seed == row["seed"]).metrics.values["peak_error"]["shoulder"] == true_peak


def test_a_truncated_or_altered_recording_is_redone(short, tmp_path):
    first = _sweep(short, tmp_path, seeds=(0, 1, 2))
    runs = tmp_path / "runs" / "short"
    cut, flipped = runs / "pid-seed0000.mcap", runs / "pid-seed0001.mcap"
    cut.write_bytes(cut.read_bytes()[:-100])  # still a file, no longer complete
    data = bytearray(flipped.read_bytes())
    data[len(data) // 2] ^= 1
    flipped.write_bytes(bytes(data))
    again = _sweep(short, tmp_path, seeds=(0, 1, 2))
    assert again.reused == 1
    assert _peaks(again) == _peaks(first)
    assert [r.messages for r in again.rows] == [r.messages for r in first.rows]
    assert all(r.messages > 0 for r in again.rows)
    from mcap.reader import make_reader

    with cut.open("rb") as f:  # rewritten whole
        assert make_reader(f).get_summary().statistics.message_count == again.rows[0].messages


def test_resume_with_recordings_after_a_sweep_without_redoes_the_runs_to_record_them(short, tmp_path):
    first = _sweep(short, tmp_path, seeds=(0, 1), record=False)
    assert [r.mcap for r in first.rows] == [None, None]
    again = _sweep(short, tmp_path, seeds=(0, 1), record=True)
    assert again.reused == 0 and _peaks(again) == _peaks(first)
    assert sorted(p.name for p in (tmp_path / "runs" / "short").iterdir()) == ["pid-seed0000.mcap", "pid-seed0001.mcap"]
    third = _sweep(short, tmp_path, seeds=(0, 1), record=True)
    assert third.reused == 2
    assert _sweep(short, tmp_path, seeds=(0, 1), record=False).reused == 2  # recordings not needed: reused


def test_resuming_a_same_named_scenario_of_other_content_reuses_nothing(short, tmp_path):
    first = _sweep(short, tmp_path, seeds=(0, 1))
    other = short.replace(uncertainty=dict(fraction=0.1))  # same name, other plants
    assert other.name == short.name and other.content_hash != short.content_hash
    again = _sweep(other, tmp_path, seeds=(0, 1))
    assert again.reused == 0
    assert all(r.scenario_hash == other.content_hash for r in again.rows)
    assert all(_peaks(again)[k] != _peaks(first)[k] for k in _peaks(first))
    assert _sweep(other, tmp_path, seeds=(0, 1)).reused == 2


def test_the_plotted_traces_are_those_of_the_seed_the_plot_names(short, tmp_path):
    """--first-seed 1 --seeds 1, then --seeds 2 --resume: the plot is titled seed 0 and shows seed 0."""
    _sweep(short, tmp_path / "out", seeds=(1,))
    resumed = _sweep(short, tmp_path / "out", seeds=(0, 1))
    assert resumed.reused == 1 and resumed.seeds["short"][0] == 0
    fresh = _sweep(short, tmp_path / "fresh", seeds=(0, 1))
    assert resumed.traces == fresh.traces and set(resumed.traces) == {("short", "pid")}
    seed0 = next(r for r in fresh.rows if r.seed == 0)
    assert resumed.traces[("short", "pid")] == seed0.trace
    # and a resumed sweep whose first seed was not plotted before reruns it to get its trace
    _sweep(short, tmp_path / "late", seeds=(1, 2))
    late = _sweep(short, tmp_path / "late", seeds=(2,))
    assert late.reused == 0 and late.traces[("short", "pid")] is not None


# --- the journal file ---------------------------------------------------------------------------------


def _row(seed: int):
    from nlhinf.sweep.journal import RunResult

    return RunResult("short", "pid", seed, "ok", metrics=RunMetrics({"peak_error": {"shoulder": 0.1 * (seed + 1)}}))


def test_a_torn_last_line_is_dropped_before_the_next_row_is_appended(tmp_path):
    from nlhinf.sweep.journal import Journal

    path = tmp_path / "runs.jsonl"
    journal = Journal(path)
    journal.append(_row(0))
    journal.close()
    whole = path.read_bytes()
    path.write_bytes(whole + whole[: len(whole) // 2])  # a crash cut the second row mid-line
    journal = Journal(path)
    assert set(journal.read()) == {_row(0).job}
    journal.append(_row(1))
    journal.close()
    lines = path.read_bytes().splitlines()
    assert len(lines) == 2 and lines[0] == whole.rstrip(b"\n")
    assert {j.seed: r.metrics for j, r in Journal(path).read().items()} == {
        0: RunMetrics({"peak_error": {"shoulder": 0.1}}),
        1: RunMetrics({"peak_error": {"shoulder": 0.2}}),
    }


def test_a_whole_last_row_without_its_newline_is_kept(tmp_path):
    from nlhinf.sweep.journal import Journal

    path = tmp_path / "runs.jsonl"
    journal = Journal(path)
    journal.append(_row(0))
    journal.close()
    path.write_bytes(path.read_bytes().rstrip(b"\n"))
    journal = Journal(path)
    journal.append(_row(1))
    journal.close()
    assert sorted(j.seed for j in Journal(path).read()) == [0, 1]
    assert path.read_bytes().count(b"\n") == 2


def test_a_failed_append_leaves_no_torn_line_and_is_a_one_line_error(tmp_path, monkeypatch):
    import errno
    import os

    import nlhinf.sweep.journal as jmod

    path = tmp_path / "runs.jsonl"
    journal = jmod.Journal(path)
    journal.append(_row(0))
    before = path.read_bytes()

    def half_then_full(self, data):
        os.write(self._fd, bytes(data[: len(data) // 2]))
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(jmod.Journal, "_write", half_then_full)
    with pytest.raises(jmod.JournalError) as info:
        journal.append(_row(1))
    assert str(info.value) == f"cannot write the journal {path}: No space left on device"
    assert isinstance(info.value, jmod.ResultsFolderError)  # the CLI prints it as one line, exit 2
    monkeypatch.undo()
    assert path.read_bytes() == before
    journal.append(_row(2))
    journal.close()
    assert sorted(j.seed for j in jmod.Journal(path).read()) == [0, 2]


def test_a_file_size_limit_while_journaling_is_one_line_and_exit_2(tmp_path):
    """``ulimit -f``: the sweep stops with one line and exit 2, and the journal ends at a whole line."""
    import subprocess
    import sys

    path = tmp_path / "runs.jsonl"
    script = textwrap.dedent(f"""
        import resource, sys
        from nlhinf.sweep.journal import Journal, JournalError, RunResult
        journal = Journal({str(path)!r})
        journal.append(RunResult("short", "pid", 0, "ok"))
        resource.setrlimit(resource.RLIMIT_FSIZE, (2048, 2048))
        try:
            journal.append(RunResult("short", "pid", 1, "ok", trace={{"t": list(range(1000))}}))
        except JournalError as exc:
            print(f"nlhinf: error: {{exc}}", file=sys.stderr)
            sys.exit(2)
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr == f"nlhinf: error: cannot write the journal {path}: File too large\n"
    from nlhinf.sweep.journal import Journal

    assert path.read_bytes().count(b"\n") == 1 and path.read_bytes().endswith(b"\n")
    assert [j.seed for j in Journal(path).read()] == [0]


def test_a_full_disk_during_a_bench_is_one_line_exit_2_and_the_resume_completes(tmp_path, monkeypatch, capsys):
    import errno
    import os

    import nlhinf.sweep.journal as jmod
    from nlhinf.app.cli import main

    scenario = tmp_path / "short.toml"
    scenario.write_text('base = "two_link"\nname = "short"\nduration = 0.3\ndisturbances = []\n' + SMALL_BOX)
    out = tmp_path / "out"
    args = ["bench", str(scenario), "--seeds", "2", "--controllers", "pid", "--workers", "1"]
    args += ["--no-speed", "--no-robustness", "--out", str(out)]

    def full(self, data):
        os.write(self._fd, bytes(data[:10]))
        raise OSError(errno.EFBIG, os.strerror(errno.EFBIG))

    monkeypatch.setattr(jmod.Journal, "_write", full)
    assert main(args) == 2
    err = capsys.readouterr().err  # after the progress bar's lines
    assert err.splitlines()[-1] == f"nlhinf: error: cannot write the journal {out / 'runs.jsonl'}: File too large"
    assert "Traceback" not in err and err.count("nlhinf:") == 1
    monkeypatch.undo()
    assert main([*args, "--resume"]) == 0
    rows = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    assert sorted(r["seed"] for r in rows) == [0, 1]
    assert np.all([r["status"] == "ok" for r in rows])


def test_journal_lines_that_are_not_rows_of_the_right_types_are_skipped(tmp_path):
    from nlhinf.sweep.journal import Journal, row_checksum

    path = tmp_path / "runs.jsonl"
    journal = Journal(path)
    journal.append(_row(0))
    journal.close()
    odd = {"scenario": ["short"], "controller": "pid", "seed": 1, "status": "ok"}  # a list: no job
    lines = [json.dumps({**odd, "checksum": row_checksum(odd)}), "[" * 100_000, json.dumps([1, 2]), "{}"]
    with path.open("a") as f:
        f.write("\n".join(lines) + "\n")
    assert [(j.seed, r.metrics) for j, r in Journal(path).read().items()] == [
        (0, RunMetrics({"peak_error": {"shoulder": 0.1}}))
    ]


def test_editing_a_mesh_file_the_mjcf_loads_changes_the_hash(tmp_path):
    """Asset files count like included ones: the compiled model holds the mesh's vertices."""
    import os

    path = _split_robot(tmp_path)
    cube = "\n".join(f"v {x} {y} {z}" for x in (0, 0.1) for y in (0, 0.1) for z in (0, 0.1))
    faces = "f 1 2 4 3\nf 5 7 8 6\nf 1 5 6 2\nf 3 4 8 7\nf 1 3 7 5\nf 2 6 8 4\n"
    (tmp_path / "cap.obj").write_text(cube + "\n" + faces)
    arm = tmp_path / "arm.xml"
    xml = arm.read_text().replace("<asset>", '<asset>\n    <mesh name="cap" file="cap.obj"/>')
    geom = '<geom name="cap" class="visual" type="mesh" mesh="cap"/>\n        '
    xml = xml.replace('<site name="tip"', geom + '<site name="tip"')
    arm.write_text(xml)
    before = load_scenario(path).content_hash
    assert load_scenario(path).content_hash == before
    mesh = tmp_path / "cap.obj"
    mesh.write_text(cube.replace("v 0.1 0.1 0.1", "v 0.1 0.1 0.2") + "\n" + faces)
    later = mesh.stat().st_mtime + 5  # MuJoCo caches an asset within a process by its path and time of change
    os.utime(mesh, (later, later))
    assert load_scenario(path).content_hash != before


def test_the_code_version_hashes_the_run_layers_by_a_rule_of_folders():
    """code_version reads every module of the layers a run imports (model, control, design, loop, sweep, and
    the leaves errors, atomic and codec), a new one without an edit, and none above them (analysis/, app/: issue
    32 found statistics, robustness and robot_import hashed by mistake), nor the sweep's three tools; every base
    module a run folder imports but the version label is one of the leaves hashed."""
    import re

    import nlhinf
    from nlhinf.model.data import RUN_FOLDER_TOOLS, RUN_FOLDERS, run_sources

    pkg = Path(nlhinf.__file__).parent
    hashed = {p.relative_to(pkg).as_posix() for p in run_sources()}
    every = {
        p.relative_to(pkg).as_posix() for f in RUN_FOLDERS for p in (pkg / f).glob("*.py") if p.name != "__init__.py"
    }
    assert hashed == (every - RUN_FOLDER_TOOLS) | {"errors.py", "atomic.py", "codec.py"}
    imported = {
        f"{name}.py"
        for f in every - RUN_FOLDER_TOOLS
        for name in re.findall(r"^\s*from \.\.(\w+) import", (pkg / f).read_text(), re.MULTILINE)
        if (pkg / f"{name}.py").is_file()
    }
    # the version is a label a recording carries, not code: a run reused across a release keeps its own
    assert imported and imported - {"_version.py"} <= hashed, imported - hashed
    assert {"loop/batch.py", "control/controllers.py", "model/plant.py", "sweep/journal.py"} <= hashed
    assert not [f for f in hashed if f.startswith(("analysis/", "app/"))]
    assert RUN_FOLDER_TOOLS == {"sweep/converge.py", "sweep/executor.py", "sweep/speed.py"}


@pytest.mark.parametrize("torn", [65534, 65535, 65536])
def test_a_newline_at_the_start_of_the_last_block_read_ends_the_kept_rows(tmp_path, torn):
    """Journal._mend's cut >= 0: the last newline sought back a 64 KiB block at a time is found at offset 0 of
    the block (a row, then 65535 torn bytes: the block starts at the row's newline), so the row is kept and
    only the torn bytes go; one torn byte fewer (offset 1) and one more (the newline in the block before) alike."""
    from nlhinf.sweep.journal import Journal

    path = tmp_path / "runs.jsonl"
    journal = Journal(path)
    journal.append(_row(0))
    journal.close()
    whole = path.read_bytes()
    path.write_bytes(whole + b"x" * torn)
    journal = Journal(path)
    journal.append(_row(1))
    journal.close()
    assert path.read_bytes().startswith(whole) and path.read_bytes().count(b"\n") == 2
    assert sorted(j.seed for j in Journal(path).read()) == [0, 1]


def test_a_journal_of_one_torn_line_is_cut_to_nothing_before_the_next_row(tmp_path):
    """Journal._mend's start > 0: a journal holding only a torn line (no newline anywhere) is read back to its
    first byte and cut there, so the next row is its first line."""
    from nlhinf.sweep.journal import Journal

    path = tmp_path / "runs.jsonl"
    path.write_bytes(b'{"scenario": "sho')
    journal = Journal(path)
    journal.append(_row(1))
    journal.close()
    assert path.read_bytes().count(b"\n") == 1 and path.read_bytes().startswith(b"{")
    assert [j.seed for j in Journal(path).read()] == [1]
