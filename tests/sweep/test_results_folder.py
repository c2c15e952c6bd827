"""Results folders: nothing is created or removed before the input is validated, and ``--overwrite`` removes
only what nlhinf wrote (issue 18: D1, D2, D3, C5, C8, K5, K8, the bad --controllers that created --out)."""

import fcntl
import json
import os

import pytest

from nlhinf.app.cli import main
from nlhinf.errors import ResultsFolderError, SchedulerError
from nlhinf.sweep.journal import MARKER, ResultsFolder

#: two_link cut to 0.3 s: a sweep of a few runs in well under a second of loop time (benches here skip its
#: inherited [robustness] table); a small sample of its bound box designs it in a fraction of a second.
SHORT = 'base = "two_link"\nname = "short"\nduration = 0.3\ndisturbances = []\n'
SHORT += "[uncertainty]\nbound_configurations = 3\nbound_vertices = 4\n"
FAST = ["--seeds", "1", "--no-speed", "--no-record", "--no-robustness", "--workers", "1"]


def _short(tmp_path, text=SHORT, name="short.toml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _one_line(capsys, *fragments):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nlhinf: error: "), err
    for f in fragments:
        assert f in err[0], err[0]


def _tree(folder):
    """Every path under ``folder`` with the bytes of each file: what a refused command must leave unchanged."""
    return {str(p.relative_to(folder)): p.read_bytes() if p.is_file() else None for p in sorted(folder.rglob("*"))}


@pytest.fixture
def old_sweep(tmp_path):
    """A finished one-seed sweep of the short scenario in tmp_path/old (summary, report, journal, recordings); of the
    linear PID only, as what is kept or removed does not depend on how many runs it holds (a dozen tests build it)."""
    out = tmp_path / "old"
    args = ["bench", _short(tmp_path), "--out", str(out), *FAST[:3], "--no-robustness", "--workers", "1"]
    assert main([*args, "--controllers", "pid"]) == 0
    assert (out / "summary.json").is_file() and list((out / "runs").rglob("*.mcap"))
    return out


@pytest.mark.parametrize(
    "extra, fragments",
    [
        (["--controllers", "nlpidd"], ("unknown controller 'nlpidd'",)),
        (["--controllers", "pid,pid"], ("names pid twice",)),
        (["--controllers", ","], ("empty name",)),
        (["--controllers", "/nowhere/plugin.py:Ctl"], ("plugin",)),
        (["--executor", "dask", "--scheduler", "not a url"], ("not a scheduler address",)),
        (["--scheduler", "tcp://127.0.0.1:1"], ("--scheduler needs --executor dask",)),
    ],
)
def test_overwrite_keeps_the_previous_sweep_when_the_rest_of_the_input_is_refused(
    old_sweep, tmp_path, capsys, extra, fragments
):
    before = _tree(old_sweep)
    capsys.readouterr()
    code = main(["bench", _short(tmp_path), "--out", str(old_sweep), "--overwrite", *FAST, *extra])
    assert code == 2
    _one_line(capsys, *fragments)
    assert _tree(old_sweep) == before


def test_overwrite_keeps_the_previous_sweep_when_the_design_check_refuses_the_scenario(old_sweep, tmp_path, capsys):
    before = _tree(old_sweep)
    unstable = _short(tmp_path, SHORT + "[weights]\nR = 1e-6\n", "unstable.toml")
    capsys.readouterr()
    assert main(["bench", unstable, "--out", str(old_sweep), "--overwrite", *FAST]) == 2
    _one_line(capsys, "predicted unstable")
    assert _tree(old_sweep) == before


def test_robustness_overwrite_keeps_the_previous_profile_when_the_input_is_refused(tmp_path, capsys):
    out = tmp_path / "profile"
    args = ["robustness", _short(tmp_path), "--axis", "delay=0,1", "--seeds", "1", "--workers", "1", "--out", str(out)]
    assert main([*args, "--controllers", "pid"]) == 0
    before = _tree(out)
    assert "robustness.json" in before and MARKER in before
    capsys.readouterr()
    assert main([*args, "--overwrite", "--controllers", "nlpidd"]) == 2
    _one_line(capsys, "unknown controller 'nlpidd'")
    assert _tree(out) == before


@pytest.mark.parametrize("controllers", ["nlpidd", "pid,pid", ","])
def test_a_refused_controller_list_creates_no_output_folder(tmp_path, capsys, controllers):
    out = tmp_path / "never"
    assert main(["bench", _short(tmp_path), "--out", str(out), *FAST, "--controllers", controllers]) == 2
    assert not out.exists()


def test_a_scheduler_that_does_not_answer_is_refused_before_any_run(tmp_path, capsys, monkeypatch):
    pytest.importorskip("distributed")
    import nlhinf.sweep.executor

    monkeypatch.setattr(nlhinf.sweep.executor, "CONNECT_TIMEOUT_S", 1.0)
    out = tmp_path / "never"
    args = ["bench", _short(tmp_path), "--out", str(out), *FAST, "--executor", "dask"]
    assert main([*args, "--scheduler", "tcp://127.0.0.1:1"]) == 2
    _one_line(capsys, "no Dask scheduler answers at tcp://127.0.0.1:1 within 1 s")
    assert not out.exists()


def test_an_empty_out_is_refused_not_the_current_directory(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scenario = _short(tmp_path)
    before = _tree(tmp_path)
    for command in (["bench", scenario, *FAST], ["robustness", scenario, "--axis", "delay=0,1"]):
        with pytest.raises(SystemExit) as exit_:
            main([*command, "--out", ""])
        assert exit_.value.code == 2
        _one_line(capsys, "--out", "empty output directory")
    with pytest.raises(ResultsFolderError, match="empty string"):
        ResultsFolder("")
    assert _tree(tmp_path) == before


def test_a_users_folder_without_the_marker_is_refused_and_left_as_it_was(tmp_path, capsys):
    """A fresh sweep, --resume and --overwrite all refuse a non-empty folder nlhinf did not make."""
    mine = tmp_path / "mine"
    (mine / "runs").mkdir(parents=True)
    (mine / "report.md").write_text("my report")
    (mine / "summary.csv").write_text("a,b\n1,2\n")
    (mine / "runs" / "notes.txt").write_text("notes")
    (mine / "fig-errors.png").write_bytes(b"png")
    before = _tree(mine)
    for flag in ([], ["--resume"], ["--overwrite"]):
        capsys.readouterr()
        assert main(["bench", _short(tmp_path), "--out", str(mine), *FAST, *flag]) == 2
        _one_line(capsys, f"output directory {mine} is not empty and was not made by nlhinf")
        assert _tree(mine) == before


def test_overwrite_removes_what_nlhinf_wrote_and_keeps_the_users_files_in_the_folder(old_sweep, tmp_path):
    """The user's files beside and inside runs/ and robustness/ survive; the old recordings and figures go."""
    (old_sweep / "runs" / "notes.txt").write_text("notes")
    (old_sweep / "runs" / "short" / "keep.txt").write_text("kept")
    (old_sweep / "robustness").mkdir()
    (old_sweep / "robustness" / "thesis.tex").write_text("thesis")
    (old_sweep / "fig-errors.png").write_bytes(b"mine")
    (old_sweep / "short-errors.png").write_bytes(b"old figure")  # the sweep's own, by its scenario's name
    # a recording's name has its seed in four digits or more (seed 12345 of a big sweep is one too); three
    # digits is no name a sweep writes: the user's
    (old_sweep / "runs" / "short" / "pid-seed12345.mcap").write_bytes(b"a recording of seed 12345")
    (old_sweep / "runs" / "short" / "pid-seed123.mcap").write_bytes(b"mine")
    old_mcaps = sorted(p for p in (old_sweep / "runs").rglob("*.mcap") if p.name != "pid-seed123.mcap")
    assert len(old_mcaps) >= 2 and any(p.name == "pid-seed12345.mcap" for p in old_mcaps)
    other = _short(tmp_path, SHORT.replace('name = "short"', 'name = "other"'), "other.toml")
    assert main(["bench", other, "--out", str(old_sweep), "--overwrite", *FAST]) == 0
    for name, text in (
        ("runs/notes.txt", "notes"),
        ("runs/short/keep.txt", "kept"),
        ("robustness/thesis.tex", "thesis"),
        ("fig-errors.png", "mine"),
        ("runs/short/pid-seed123.mcap", "mine"),
    ):
        assert (old_sweep / name).read_text() == text, name
    assert not [p for p in old_mcaps if p.exists()]  # --no-record: the new sweep recorded nothing
    assert not (old_sweep / "short-errors.png").exists() and (old_sweep / "other-errors.png").is_file()
    assert {r["scenario"] for r in json.loads((old_sweep / "summary.json").read_text())["runs"]} == {"other"}


def test_overwrite_refuses_a_runs_folder_that_is_a_symbolic_link(old_sweep, tmp_path, capsys):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "precious.mcap").write_bytes(b"data")
    for p in sorted((old_sweep / "runs").rglob("*"), reverse=True):
        p.unlink() if p.is_file() else p.rmdir()
    (old_sweep / "runs").rmdir()
    (old_sweep / "runs").symlink_to(elsewhere)
    before = _tree(old_sweep)
    capsys.readouterr()
    assert main(["bench", _short(tmp_path), "--out", str(old_sweep), "--overwrite", *FAST]) == 2
    _one_line(capsys, "is a symbolic link")
    assert (elsewhere / "precious.mcap").read_bytes() == b"data" and _tree(old_sweep) == before


def test_overwrite_refuses_while_a_nested_profile_is_being_written(old_sweep, tmp_path, capsys):
    """bench --overwrite --out R while a bench's profile R/robustness/NAME holds its lock: the profile's journal
    and lock stay."""
    live = old_sweep / "robustness" / "short"
    with ResultsFolder(live, "new", kind="bench-profile") as profile:
        (live / "runs.jsonl").write_text("")
        before = _tree(old_sweep)
        capsys.readouterr()
        assert main(["bench", _short(tmp_path), "--out", str(old_sweep), "--overwrite", *FAST]) == 2
        _one_line(capsys, f"results folder {live} is in use by another sweep (pid {os.getpid()})")
        assert _tree(old_sweep) == before
        # the refusing process let go of the lock it tried
        fd = os.open(live / ResultsFolder.LOCK, os.O_RDONLY)
        with pytest.raises(BlockingIOError):
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        os.close(fd)
        assert profile.path == live


def test_a_benchs_overwrite_leaves_a_profile_it_did_not_write_and_the_default_paths_combine(tmp_path, capsys):
    """N23 (issue 31): robustness --out R/robustness beside bench --out R (the default paths): both may be
    written; the bench's --overwrite removes its own profiles (R/robustness/NAME) and leaves the separate
    profile's files; neither command writes into the other's folder, --resume included."""
    out = tmp_path / "R"
    scenario = _short(tmp_path)
    rob = ["robustness", scenario, "--axis", "delay=0,1", "--seeds", "1", "--workers", "1", "--controllers", "pid"]
    assert main([*rob, "--out", str(out / "robustness")]) == 0
    profile = _tree(out / "robustness")
    assert main(["bench", scenario, "--out", str(out), *FAST[:4], "--workers", "1", "--controllers", "pid"]) == 0
    assert (out / "robustness" / "short" / "robustness.json").is_file()  # the bench's own profile of short
    (out / "robustness" / "thesis.tex").write_text("thesis")
    assert main(["bench", scenario, "--out", str(out), "--overwrite", *FAST]) == 0
    assert not (out / "robustness" / "short").exists()
    left = _tree(out / "robustness")
    assert left.pop("thesis.tex") == b"thesis" and left == profile
    bench = _tree(out)
    for command, folder, says in (
        ([*rob, "--resume"], out, "holds a bench's results, not a robustness profile"),
        ([*rob, "--overwrite"], out, "holds a bench's results, not a robustness profile"),
        (["bench", scenario, *FAST, "--resume"], out / "robustness", "holds a robustness profile, not a bench's"),
    ):
        capsys.readouterr()
        assert main([*command, "--out", str(folder)]) == 2
        _one_line(capsys, f"results folder {folder} {says}")
        assert _tree(out) == bench


def _sigterm_self(*args, **kwargs):
    """What a batch scheduler's SIGTERM does, delivered to this process where the patched function stands."""
    import signal

    os.kill(os.getpid(), signal.SIGTERM)
    raise AssertionError("SIGTERM did not interrupt")


def test_sigterm_in_the_design_phase_ends_as_ctrl_c_with_a_message_and_creates_nothing(tmp_path, capsys, monkeypatch):
    import signal

    import nlhinf.design.checked

    before = signal.getsignal(signal.SIGTERM)
    monkeypatch.setattr(nlhinf.design.checked, "prepare", _sigterm_self)
    out = tmp_path / "never"
    assert main(["bench", _short(tmp_path), "--out", str(out), *FAST]) == 130
    assert capsys.readouterr().err.strip().splitlines()[-1] == "nlhinf: interrupted"
    assert not out.exists()
    assert signal.getsignal(signal.SIGTERM) is before  # main restores the handler it found


@pytest.mark.parametrize("how", ["ctrl-c", "sigterm", "error"])
def test_an_interrupted_or_failed_report_still_writes_the_summary_and_a_report_without_plots(
    tmp_path, capsys, monkeypatch, how
):
    """The plots are cut (Ctrl-C, SIGTERM) or raise: summary.json, summary.csv and report.md are written from
    every run, and summary.json says whether the bench ran to its end."""
    import nlhinf.analysis.plots

    def cut(*args, **kwargs):
        if how == "ctrl-c":
            raise KeyboardInterrupt
        if how == "sigterm":
            _sigterm_self()
        raise RuntimeError("injected failure in the plots")

    monkeypatch.setattr(nlhinf.analysis.plots, "error_traces", cut)
    out = tmp_path / "r"
    code = main(["bench", _short(tmp_path), "--out", str(out), *FAST])
    assert code == (1 if how == "error" else 130)
    doc = json.loads((out / "summary.json").read_text())
    assert len(doc["runs"]) == 4 and {r["status"] for r in doc["runs"]} == {"ok"}
    assert doc["interrupted"] is (how != "error")
    assert len((out / "summary.csv").read_text().splitlines()) == 5
    report = (out / "report.md").read_text()
    assert "## Summary" in report and "-errors.png)" not in report
    if how == "error":  # the report keeps its tables and says which plots failed in their place
        assert "(The plots of short could not be drawn: RuntimeError: injected failure in the plots.)" in report
        assert "injected failure in the plots" in capsys.readouterr().err
    else:
        assert "Report without plots" in report


def test_summary_says_not_interrupted_when_the_bench_ran_to_its_end(tmp_path):
    out = tmp_path / "r"
    assert main(["bench", _short(tmp_path), "--out", str(out), *FAST]) == 0
    assert json.loads((out / "summary.json").read_text())["interrupted"] is False


def test_a_profile_folder_the_bench_could_not_write_is_refused_before_the_sweep(old_sweep, tmp_path, capsys):
    """The short scenario inherits two_link's [robustness]: its profile goes to robustness/short, here a user's."""
    users = old_sweep / "robustness" / "short"
    users.mkdir(parents=True)
    (users / "thesis.tex").write_text("thesis")
    before = _tree(old_sweep)
    capsys.readouterr()
    assert main(["bench", _short(tmp_path), "--out", str(old_sweep), "--overwrite", *FAST[:4]]) == 2
    _one_line(capsys, f"output directory {users} is not empty and was not made by nlhinf")
    assert _tree(old_sweep) == before


@pytest.mark.parametrize("name", [".nlhinf.lock", "runs.jsonl", MARKER, "summary.json", "report.md", "runs/short"])
@pytest.mark.parametrize("flag", [[], ["--resume"], ["--overwrite"]])
def test_a_link_where_nlhinf_writes_is_refused_in_one_line_and_followed_nowhere(
    old_sweep, tmp_path, capsys, name, flag
):
    """N3 (issue 31): the lock, journal, marker, an output or a scenario's recordings linked to a user's file (or
    to nothing) is refused in one line, exit 2; the user's file, the link and the folder stay as they were."""
    users = tmp_path / "users-file"
    users.write_bytes(b"precious\nlines\n")
    link = old_sweep / name
    if link.is_dir():
        for p in link.iterdir():
            p.unlink()
        link.rmdir()
    else:
        link.unlink(missing_ok=True)
    link.symlink_to(users)
    before = _tree(old_sweep)
    capsys.readouterr()
    assert main(["bench", _short(tmp_path), "--out", str(old_sweep), *FAST, *flag]) == 2
    _one_line(capsys, f"{link} is a symbolic link: nlhinf never opens a link in a results folder")
    assert users.read_bytes() == b"precious\nlines\n" and _tree(old_sweep) == before
    users.unlink()  # a dangling link: nothing is created where it points
    capsys.readouterr()
    assert main(["bench", _short(tmp_path), "--out", str(old_sweep), *FAST, *flag]) == 2
    _one_line(capsys, "is a symbolic link")
    assert not users.exists()


def test_the_folders_files_are_opened_without_following_a_link_made_after_the_check(tmp_path):
    """N3: the journal and the marker are opened with O_NOFOLLOW, so a link that appears after the folder's check
    (a race) is refused too, not written through."""
    users = tmp_path / "users-file"
    users.write_text("precious\n")
    with ResultsFolder(tmp_path / "r") as folder:
        (folder.path / "runs.jsonl").symlink_to(users)
        from nlhinf.sweep.journal import RunResult

        with pytest.raises(ResultsFolderError, match="is a symbolic link"):
            folder.journal.append(RunResult("s", "pid", 0, "ok"))
        with pytest.raises(ResultsFolderError, match="is a symbolic link"):
            folder.journal.read()
    assert users.read_text() == "precious\n"


def test_a_folder_that_lost_its_marker_but_holds_a_journal_is_still_nlhinfs(old_sweep, tmp_path, capsys):
    """N19 (issue 31): the journal's checksummed rows show nlhinf wrote it: a new sweep is told --resume or
    --overwrite, and --resume continues it (the marker written again)."""
    (old_sweep / MARKER).unlink()
    (old_sweep / ResultsFolder.LOCK).unlink()
    capsys.readouterr()
    assert main(["bench", _short(tmp_path), "--out", str(old_sweep), *FAST]) == 2
    _one_line(capsys, "already holds a sweep: --resume continues it, --overwrite replaces it")
    assert main(["bench", _short(tmp_path), "--out", str(old_sweep), *FAST, "--resume", "--controllers", "pid"]) == 0
    assert (old_sweep / MARKER).read_text() == "bench\n"


def test_a_folder_nlhinf_did_not_make_is_refused_with_what_to_do(tmp_path, capsys):
    """N19: the refusal names the way forward: another --out, or the marker restored and --overwrite."""
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "summary.json").write_text("{}")
    assert main(["bench", _short(tmp_path), "--out", str(mine), *FAST, "--overwrite"]) == 2
    _one_line(capsys, "was not made by nlhinf", "give another --out", f"create the empty file {mine / MARKER}")
    (mine / MARKER).write_text("")  # the user says so: an overwrite then removes only what nlhinf writes
    (mine / "notes.txt").write_text("mine")
    assert main(["bench", _short(tmp_path), "--out", str(mine), *FAST, "--overwrite", "--controllers", "pid"]) == 0
    assert (mine / "notes.txt").read_text() == "mine" and "short" in (mine / "summary.json").read_text()


def test_a_symlinked_out_is_resolved_once_and_a_dangling_one_refused(tmp_path, capsys):
    """N19: --out given as a link to a folder is that folder (the user named it); a link to nothing is refused
    in one line, creating nothing."""
    real = tmp_path / "real"
    real.mkdir()
    (tmp_path / "link").symlink_to(real)
    assert main(["bench", _short(tmp_path), "--out", str(tmp_path / "link"), *FAST, "--controllers", "pid"]) == 0
    assert (real / "summary.json").is_file() and (real / MARKER).read_text() == "bench\n"
    assert (tmp_path / "link").is_symlink()
    (tmp_path / "nowhere").symlink_to(tmp_path / "gone")
    capsys.readouterr()
    assert main(["bench", _short(tmp_path), "--out", str(tmp_path / "nowhere"), *FAST]) == 2
    _one_line(capsys, f"is a symbolic link to {tmp_path / 'gone'}, which does not exist")
    assert not (tmp_path / "gone").exists()


def test_an_interrupted_write_leaves_no_partial_file_once_the_command_ends(tmp_path, capsys, monkeypatch):
    """N17 (issue 31): a figure cut where its own cleanup cannot run (a second signal inside it, say) leaves its
    .partial file; the folder removes every such file before it lets go of its lock."""
    import contextlib

    import nlhinf.analysis.plots

    @contextlib.contextmanager
    def cut(path, mode="w"):
        partial = path.with_name(f".{path.name}.{os.getpid()}.partial")
        partial.write_bytes(b"half a png")
        raise KeyboardInterrupt
        yield

    monkeypatch.setattr(nlhinf.analysis.plots, "atomic_write", cut)
    out = tmp_path / "r"
    assert main(["bench", _short(tmp_path), "--out", str(out), *FAST]) == 130
    rob = ["robustness", _short(tmp_path), "--axis", "delay=0,1", "--seeds", "1", "--workers", "1"]
    assert main([*rob, "--controllers", "pid", "--out", str(tmp_path / "p")]) == 130
    for folder in (out, tmp_path / "p"):
        assert not [p for p in folder.rglob("*") if p.name.endswith(".partial")], folder
    assert (out / "summary.json").is_file() and (tmp_path / "p" / "runs.jsonl").is_file()


def test_a_scheduler_without_workers_is_refused_before_any_run(tmp_path, capsys, monkeypatch):
    """N15 (issue 31): a live Dask scheduler with no worker passed the check, then the sweep died with a
    traceback; now the check waits for a first worker (WORKERS_TIMEOUT_S, here 1 s) and refuses in one line."""
    distributed = pytest.importorskip("distributed")
    import nlhinf.sweep.executor

    monkeypatch.setattr(nlhinf.sweep.executor, "WORKERS_TIMEOUT_S", 1.0)
    out = tmp_path / "never"
    args = ["bench", _short(tmp_path), "--out", str(out), *FAST, "--executor", "dask"]
    with distributed.LocalCluster(
        n_workers=0, processes=False, protocol="tcp", host="127.0.0.1", dashboard_address=None
    ) as cluster:
        address = cluster.scheduler_address
        assert main([*args, "--scheduler", address]) == 2
        pool = nlhinf.sweep.executor.DaskPool(abs, 1, scheduler=address)  # its workers gone after the check
        with pytest.raises(SchedulerError, match="has no workers"):
            list(pool.run([1, 2]))
    _one_line(capsys, f"the Dask scheduler at {address} has no workers (none joined within 1 s)", "dask worker")
    assert not out.exists()


def test_a_cluster_lost_during_the_profiles_still_writes_the_sweeps_report(tmp_path, capsys, monkeypatch):
    """N15: workers gone after the sweep (the profiles' pool refuses the scheduler): the sweep's summary and
    report are written, then one line and exit 2."""
    import nlhinf.analysis.robustness

    def lost(*args, **kwargs):
        raise SchedulerError("the Dask scheduler at tcp://h:1 has no workers")

    monkeypatch.setattr(nlhinf.analysis.robustness, "profile", lost)
    out = tmp_path / "r"
    assert main(["bench", _short(tmp_path), "--out", str(out), *FAST[:4], "--workers", "1"]) == 2
    assert (
        capsys.readouterr().err.strip().splitlines()[-1]
        == "nlhinf: error: the Dask scheduler at tcp://h:1 has no workers"
    )
    assert json.loads((out / "summary.json").read_text())["interrupted"] is True and (out / "report.md").is_file()


def test_a_recordings_folder_linked_after_the_check_is_refused_before_any_run(tmp_path):
    """N3: runs/SCENARIO made a link between the folder's check and the sweep's first recording is refused
    (ResultsFolderError, one line) before any worker writes through it."""
    from nlhinf.sweep.journal import Job

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    with ResultsFolder(tmp_path / "r") as folder:
        (folder.path / "runs").mkdir()
        (folder.path / "runs" / "short").symlink_to(elsewhere)
        with pytest.raises(ResultsFolderError, match="runs/short is a symbolic link"):
            folder.recording_folder(Job("short", "pid", 0).scenario)
    assert not list(elsewhere.iterdir())


def test_a_folder_of_an_earlier_version_is_told_apart_by_what_it_holds(old_sweep, tmp_path, capsys):
    """N23: an empty marker (an earlier version's) on a bench's folder (its summary.json) still refuses a
    profile; the bench itself resumes into it."""
    (old_sweep / MARKER).write_text("")
    before = _tree(old_sweep)
    rob = ["robustness", _short(tmp_path), "--axis", "delay=0,1", "--seeds", "1", "--workers", "1"]
    capsys.readouterr()
    assert main([*rob, "--resume", "--out", str(old_sweep)]) == 2
    _one_line(capsys, f"results folder {old_sweep} holds a bench's results, not a robustness profile")
    assert _tree(old_sweep) == before
    assert main(["bench", _short(tmp_path), "--out", str(old_sweep), *FAST, "--resume", "--controllers", "pid"]) == 0
    assert (old_sweep / MARKER).read_text() == "bench\n"


def _lost_sigterm(real):
    """``real``, after a SIGTERM whose KeyboardInterrupt is lost on the way (as one raised inside a finaliser
    is: printed as ignored, dropped), so that only the stop's note (:mod:`nlhinf.interrupt`) is left of it."""
    import signal

    def patched(*args, **kwargs):
        try:
            os.kill(os.getpid(), signal.SIGTERM)
        except KeyboardInterrupt:
            pass  # the raise lost
        return real(*args, **kwargs)

    return patched


def test_a_sigterm_whose_raise_is_lost_in_the_design_still_stops_the_bench_before_its_first_run(
    tmp_path, capsys, monkeypatch
):
    """The issue 31 defect: a profile SIGTERMed in its first seconds swept on for an hour, the signal taken and
    its KeyboardInterrupt lost. The note the handler leaves stops the sweep before its first run: 130, the
    bench's interrupted summary with no run in it; and the note does not outlive the command."""
    import nlhinf.design.checked
    import nlhinf.sweep.bench
    from nlhinf import interrupt

    monkeypatch.setattr(nlhinf.sweep.bench, "prepare", _lost_sigterm(nlhinf.design.checked.prepare))
    out = tmp_path / "b"
    assert main(["bench", _short(tmp_path), "--out", str(out), *FAST]) == 130
    doc = json.loads((out / "summary.json").read_text())
    assert doc["interrupted"] is True and doc["runs"] == []
    assert not interrupt.requested()


def test_a_stop_noted_before_a_sweep_is_its_keyboard_interrupt_and_is_then_forgotten():
    """A library caller's sweep: a stop noted before it (its raise lost) is the KeyboardInterrupt it stood for,
    before any design or run; once it has been delivered so, the next sweep runs."""
    from nlhinf import interrupt
    from nlhinf.app.scenario_files import load_scenario
    from nlhinf.sweep.bench import run_sweep

    sc = load_scenario("two_link").replace(timing={"duration": 0.01})
    interrupt.request()
    with pytest.raises(KeyboardInterrupt):
        run_sweep([sc], lambda s: (0,), workers=1, controllers=("pid",))
    assert not interrupt.requested()
    again = run_sweep([sc], lambda s: (0,), workers=1, controllers=("pid",))
    assert not again.interrupted and len(again.rows) == 1


@pytest.mark.parametrize("command", [["compare", "two_link", "--seeds", "1"], ["baseline", "never.json"]])
def test_compare_and_baseline_cut_by_a_ctrl_c_print_no_report_and_write_no_baseline(
    tmp_path, capsys, monkeypatch, command
):
    """A Ctrl-C in their sweep: a report of the runs that finished would read as one of every seed, a baseline
    of half the subset as one of all of it; both are the interrupted line and 130, nothing written."""
    import nlhinf.analysis.compare
    import nlhinf.app.regression
    from nlhinf.sweep.bench import Sweep

    def cut(scenarios, *args, **kwargs):
        return Sweep({sc.name: sc for sc in scenarios}, {}, {}, {}, interrupted=True)

    monkeypatch.setattr(nlhinf.analysis.compare, "run_sweep", cut)
    monkeypatch.setattr(nlhinf.app.regression, "run_sweep", cut)
    monkeypatch.chdir(tmp_path)
    assert main(command) == 130
    captured = capsys.readouterr()
    assert captured.err.strip() == "nlhinf: interrupted" and captured.out == ""
    assert not (tmp_path / "never.json").exists()


def test_a_stop_noted_before_main_does_not_stop_its_command(tmp_path, capsys):
    """main() starts with the note cleared: a program's earlier interrupted main([...]) does not end the next."""
    from nlhinf import interrupt

    interrupt.request()
    assert main(["compare", _short(tmp_path), "--seeds", "1", "--controllers", "pid", "--workers", "1"]) == 0
    assert "## short: 1 seeds" in capsys.readouterr().out and not interrupt.requested()
