"""Read-only results folders, cache folders and scenario files (issue 31, item 4): one line, nothing half-written.

The suite runs as root, whom ``chmod`` does not stop; the immutable attribute (``chattr +i``, ext4 and others)
does stop root from creating, removing or writing files, so a folder made immutable is what a read-only folder
is to a user. Where ``chattr`` is missing or the filesystem has no such attribute, those tests are skipped. An
unreadable scenario file cannot be made for root at all: ``open`` is made to raise PermissionError there.
"""

import contextlib
import json
import shutil
import subprocess
from pathlib import Path

import pytest

from nlhinf.app.cli import main
from nlhinf.sweep.journal import MARKER

SHORT = 'base = "two_link"\nname = "short"\nduration = 0.3\ndisturbances = []\n'
SHORT += "[uncertainty]\nbound_configurations = 3\nbound_vertices = 4\n"
FAST = ["--seeds", "1", "--no-speed", "--no-record", "--no-robustness", "--workers", "1", "--controllers", "pid"]


@contextlib.contextmanager
def read_only(path: Path):
    """``path`` (and, for a folder, all in it) immutable for the block: root cannot write, create or remove there."""
    chattr = shutil.which("chattr")
    if chattr is None:
        pytest.skip("no chattr: a read-only folder cannot be made for root")
    made = subprocess.run([chattr, "-R", "+i", str(path)], capture_output=True)
    if made.returncode != 0:
        subprocess.run([chattr, "-R", "-i", str(path)], capture_output=True)
        pytest.skip(f"chattr +i is not supported here: {made.stderr.decode().strip()}")
    try:
        yield path
    finally:
        subprocess.run([chattr, "-R", "-i", str(path)], check=True)


def _tree(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() if p.is_file() else None for p in sorted(folder.rglob("*"))}


def _one_line(capsys, *fragments) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("nlhinf: error: "), err
    for f in fragments:
        assert f in err[0], err[0]
    return err[0]


@pytest.fixture
def short(tmp_path) -> str:
    path = tmp_path / "short.toml"
    path.write_text(SHORT)
    return str(path)


def test_a_read_only_results_folder_is_one_line_and_exit_2_with_nothing_written(tmp_path, short, capsys):
    """An empty read-only --out, a new --out under a read-only folder, and a read-only folder holding a sweep
    (--resume, --overwrite): each refused in one line before any run, the folders as they were."""
    empty = tmp_path / "empty"
    empty.mkdir()
    parent = tmp_path / "parent"
    parent.mkdir()
    old = tmp_path / "old"
    assert main(["bench", short, "--out", str(old), *FAST]) == 0
    before = _tree(old)
    capsys.readouterr()
    with read_only(empty), read_only(parent), read_only(old):
        assert main(["bench", short, "--out", str(empty), *FAST]) == 2
        _one_line(capsys, f"cannot write to output directory {empty}: Operation not permitted")
        assert main(["bench", short, "--out", str(parent / "new"), *FAST]) == 2
        _one_line(capsys, f"cannot write to output directory {parent / 'new'}")
        for flag in ("--resume", "--overwrite"):
            assert main(["bench", short, "--out", str(old), *FAST, flag]) == 2
            _one_line(capsys, f"cannot write to output directory {old}: Operation not permitted")
    assert not list(empty.iterdir()) and not list(parent.iterdir()) and _tree(old) == before


def test_a_folder_that_turns_read_only_after_the_runs_keeps_them_for_resume(tmp_path, short, capsys, monkeypatch):
    """The folder made read-only while the report is drawn: one line, exit 2; the journal holds every run and
    no temporary file is left; once writable again, --resume writes the outputs from the journal alone."""
    import nlhinf.analysis.report

    out = tmp_path / "r"
    drawn = nlhinf.analysis.report.bench_report
    frozen = contextlib.ExitStack()

    def freeze_then_draw(*args, **kwargs):
        if not frozen._exit_callbacks:
            frozen.enter_context(read_only(out))
        return drawn(*args, **kwargs)

    monkeypatch.setattr(nlhinf.analysis.report, "bench_report", freeze_then_draw)
    with frozen:
        assert main(["bench", short, "--out", str(out), *FAST]) == 2
        line = capsys.readouterr().err.strip().splitlines()[-1]
        assert line.startswith(f"nlhinf: error: cannot write the outputs to {out}: Operation not permitted")
        assert "--resume writes them" in line
    assert not (out / "summary.json").exists() and not [p for p in out.rglob("*") if p.name.endswith(".partial")]
    assert len((out / "runs.jsonl").read_text().splitlines()) == 1  # the one run (pid, seed 0)
    monkeypatch.setattr(nlhinf.analysis.report, "bench_report", drawn)
    assert main(["bench", short, "--out", str(out), *FAST, "--resume"]) == 0
    assert json.loads((out / "summary.json").read_text())["runs"][0]["status"] == "ok"
    assert "1 reused from the journal" in capsys.readouterr().out


def test_a_read_only_cache_warns_once_and_gives_the_same_numbers(tmp_path, short, capsys, monkeypatch):
    """A cache folder that cannot be written is not an error (the cache only saves time): one warning line,
    exit 0, the numbers of a run without a cache, nothing written in the folder. Deliberately not exit 2."""
    import nlhinf.design.checked

    monkeypatch.setenv("NLHINF_CACHE", "off")
    assert main(["run", short, "--controller", "pid", "--json"]) == 0
    plain = json.loads(capsys.readouterr().out)
    cache = tmp_path / "cache"
    cache.mkdir()
    monkeypatch.setenv("NLHINF_CACHE", str(cache))
    monkeypatch.setattr(nlhinf.design.checked, "_unwritable", set())
    with read_only(cache):
        assert main(["run", short, "--controller", "pid", "--json"]) == 0
        ran = capsys.readouterr()
    assert json.loads(ran.out)["metrics"] == plain["metrics"] and not list(cache.iterdir())
    warned = ran.err.strip().splitlines()
    assert len(warned) == 1 and warned[0].startswith(f"nlhinf: warning: cannot write the design cache {cache}")


def test_a_read_only_scenario_file_runs_and_an_unreadable_one_is_one_line(tmp_path, short, capsys, monkeypatch):
    """Immutable (read-only for root too), the scenario file is read as any other; one that cannot be opened
    (PermissionError raised where it is opened: root reads every file) is one line and exit 2."""
    with read_only(Path(short)):
        assert main(["bench", short, "--out", str(tmp_path / "r"), *FAST]) == 0
    capsys.readouterr()
    opened = Path.open

    def refuse(self, *args, **kwargs):
        if self.name == "short.toml":
            raise PermissionError(13, "Permission denied", str(self))
        return opened(self, *args, **kwargs)

    monkeypatch.setattr(Path, "open", refuse)
    assert main(["bench", short, "--out", str(tmp_path / "never"), *FAST]) == 2
    _one_line(capsys, f"cannot read scenario {short}: Permission denied")
    assert not (tmp_path / "never").exists()


def test_the_marker_of_a_read_only_folder_is_left_as_it_is(tmp_path, short, capsys):
    """A marked folder made read-only keeps its marker: the refusal writes nothing, not even the kind."""
    out = tmp_path / "r"
    assert main(["bench", short, "--out", str(out), *FAST]) == 0
    (out / MARKER).write_text("")  # an earlier version's empty marker, which a writable folder would update
    capsys.readouterr()
    with read_only(out):
        assert main(["bench", short, "--out", str(out), *FAST, "--resume"]) == 2
        _one_line(capsys, "cannot write to output directory")
    assert (out / MARKER).read_text() == ""
