"""nlhinf.atomic: a file is complete or as it was, whatever stops its writing part-way."""

import os

import pytest

from nlhinf.atomic import PARTIAL, atomic_write, atomic_write_text


@pytest.mark.parametrize("stop", [KeyboardInterrupt, SystemExit, ValueError])
def test_a_write_stopped_part_way_leaves_the_file_as_it_was_and_no_temporary(tmp_path, stop):
    """Ctrl-C (KeyboardInterrupt), a SIGTERM turned into SystemExit and an ordinary error alike (fresh set 5, b1:
    the cleanup catching only Exception left a Ctrl-C's temporary ``.NAME.PID.partial`` beside the file, which
    no test stopped with anything but an Exception)."""
    target = tmp_path / "summary.json"
    target.write_text("old")
    with pytest.raises(stop), atomic_write(target) as f:
        f.write("half of the new")
        raise stop
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]


def test_a_complete_write_replaces_the_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "summary.json"
    target.write_text("old")
    atomic_write_text(target, "new")
    assert target.read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]
    assert not any(p.name.endswith(PARTIAL) for p in tmp_path.iterdir())


def test_the_temporary_is_never_written_through_a_link(tmp_path):
    """A link planted at the temporary name (``.NAME.PID.partial``) is refused, and what it points to is left."""
    target, victim = tmp_path / "out.json", tmp_path / "victim"
    victim.write_text("mine")
    os.symlink(victim, tmp_path / f".out.json.{os.getpid()}{PARTIAL}")
    with pytest.raises(OSError), atomic_write(target) as f:
        f.write("x")
    assert victim.read_text() == "mine" and not target.exists()
