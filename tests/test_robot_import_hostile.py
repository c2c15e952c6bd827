"""nlhinf import-robot against hostile input: a refused import leaves every file as it was, an existing robot is
replaced only when asked (a shipped one never), and a source that would hang, recurse or inject is one line."""

import os
import subprocess
import sys
import textwrap

import pytest

from nlhinf.io.cli import main

LINK = (
    '<link name="{}"><inertial><mass value="{}"/>'
    '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
)
JOINT = (
    '<joint name="{}" type="revolute"><parent link="{}"/><child link="{}"/>'
    '<origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="5"/></joint>'
)


def _urdf(*parts: str, mass: str = "1") -> str:
    """A two-joint arm base -> a -> b (``mass`` the mass of both links) and ``parts``."""
    body = [
        LINK.format("a", mass),
        LINK.format("b", mass),
        JOINT.format("j1", "base", "a"),
        JOINT.format("j2", "a", "b"),
    ]
    return '<robot name="r"><link name="base"/>' + "".join(body + list(parts)) + "</robot>"


def _chain(n: int) -> str:
    """A URDF of ``n`` revolute joints in one chain."""
    parts = ['<robot name="c"><link name="base"/>']
    for i in range(n):
        parts += [LINK.format(f"l{i}", "0.1"), JOINT.format(f"j{i}", "base" if i == 0 else f"l{i - 1}", f"l{i}")]
    return "".join(parts) + "</robot>"


def _cli(capsys, *argv: str) -> tuple[int, str]:
    """``main(["import-robot", *argv])``: its exit status and its stderr, which must be one line if it failed."""
    rc = main(["import-robot", *argv])
    err = capsys.readouterr().err
    if rc != 0:
        assert err.startswith("nlhinf: error: ") and err.count("\n") == 1, err
    return rc, err


def _refused(tmp_path, capsys, urdf: str, *extra: str) -> str:
    (tmp_path / "src.urdf").write_text(urdf)
    rc, err = _cli(
        capsys, str(tmp_path / "src.urdf"), "--name", "arm", "--out", str(tmp_path / "o"), "--no-rule", *extra
    )
    assert rc == 2
    return err


# N7: duplicate names --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "extra, fragment",
    [
        (LINK.format("a", "5"), "the URDF has two links named 'a'"),
        (LINK.format("c", "1") + JOINT.format("j1", "b", "c"), "the URDF has two joints named 'j1'"),
    ],
)
def test_two_links_or_joints_of_one_name_are_refused_naming_the_duplicate(tmp_path, capsys, extra, fragment):
    assert fragment in _refused(tmp_path, capsys, _urdf(extra))
    assert not (tmp_path / "o").exists()


# N11: a cycle beside the chain ----------------------------------------------------------------------------------


def test_a_cycle_of_joints_beside_the_chain_is_refused_quickly(tmp_path):
    """Links c -> d -> c besides a valid chain: no root of their own, so each has a parent; a walk up from one
    used to loop at 100 % CPU. Run in a subprocess with a timeout, so a hang fails the test instead of the suite."""
    cycle = LINK.format("c", "1") + LINK.format("d", "1") + JOINT.format("jc", "c", "d") + JOINT.format("jd", "d", "c")
    (tmp_path / "cyc.urdf").write_text(_urdf(cycle))
    code = textwrap.dedent(f"""
        from nlhinf.io.cli import main
        raise SystemExit(main(["import-robot", {str(tmp_path / "cyc.urdf")!r}, "--name", "cyc",
                               "--out", {str(tmp_path / "o")!r}, "--no-rule"]))
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=20)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1, done.stderr
    assert "link 'c' is not connected to the root link 'base': its joints form a cycle (c, d)" in done.stderr
    assert not (tmp_path / "o").exists()


# N12: a chain deeper than Python's recursion limit --------------------------------------------------------------


def test_a_1500_joint_chain_is_refused_in_one_line_not_a_recursion_error(tmp_path, capsys):
    """1500 nested bodies: past Python's recursion limit (1000), and past MuJoCo's XML nesting (500 elements),
    so no MJCF file can hold it; the refusal says so."""
    assert sys.getrecursionlimit() < 1500
    err = _refused(tmp_path, capsys, _chain(1500))
    assert "nests 1500 bodies in one another: MuJoCo's XML reader stops at 500 nested elements" in err
    assert "at most 495 bodies" in err


def test_a_495_joint_chain_the_deepest_mujoco_reads_imports(tmp_path, capsys):
    """495 bodies, the most MuJoCo's reader nests, import (under a recursion limit below the depth, so no code
    path recurses per body); 496 are refused."""
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(450)
    try:
        (tmp_path / "c.urdf").write_text(_chain(495))
        rc, err = _cli(capsys, str(tmp_path / "c.urdf"), "--name", "deep", "--out", str(tmp_path / "o"), "--no-rule")
    finally:
        sys.setrecursionlimit(limit)
    assert rc == 0, err
    from nlhinf.model.robots import load_robot

    assert load_robot(str(tmp_path / "o" / "deep.toml")).n == 495
    assert "at most 495 bodies" in _refused(tmp_path, capsys, _chain(496))


# N20: the source's kind and the files that are not one ---------------------------------------------------------


def test_an_mjcf_whose_mujoco_tag_starts_after_64_kib_is_read_as_mjcf(tmp_path, capsys):
    """The kind is the XML root element's, however long the comment before it."""
    from nlhinf.model.data import MJCF_DIR
    from nlhinf.model.robots import load_robot

    xml = "<!--" + "x" * 70000 + "-->\n" + (MJCF_DIR / "two_link.xml").read_text()
    (tmp_path / "late.xml").write_text(xml)
    rc, err = _cli(capsys, str(tmp_path / "late.xml"), "--name", "late", "--out", str(tmp_path / "o"), "--no-rule")
    assert rc == 0, err
    assert load_robot(str(tmp_path / "o" / "late.toml")).joints == ("shoulder", "elbow")


def test_a_folder_is_refused_as_a_folder(tmp_path, capsys):
    (tmp_path / "d.urdf").mkdir()
    rc, err = _cli(capsys, str(tmp_path / "d.urdf"), "--name", "d", "--out", str(tmp_path / "o"), "--no-rule")
    assert rc == 2 and "d.urdf is a folder: give a URDF or MJCF file" in err


def test_a_fifo_is_refused_without_being_opened(tmp_path):
    """Opening a FIFO for reading blocks until a writer comes: the check must not open it (a subprocess with a
    timeout, so a block fails the test)."""
    os.mkfifo(tmp_path / "pipe.urdf")
    code = textwrap.dedent(f"""
        from nlhinf.io.cli import main
        raise SystemExit(main(["import-robot", {str(tmp_path / "pipe.urdf")!r}, "--name", "p",
                               "--out", {str(tmp_path / "o")!r}, "--no-rule"]))
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=20)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "pipe.urdf is not a regular file" in done.stderr, done.stderr


@pytest.mark.parametrize(
    "source, fragment",
    [
        ("missing.urdf", "missing.urdf: no such file"),
        ("x.urdf/inside.urdf", "x.urdf/inside.urdf cannot be read: Not a directory"),
        ("empty.urdf", "empty.urdf is not readable XML (give a URDF or MJCF file): no element found"),
    ],
)
def test_a_missing_or_unreadable_source_has_its_own_line(tmp_path, capsys, monkeypatch, source, fragment):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "x.urdf").write_text(_urdf())
    (tmp_path / "empty.urdf").write_text("")
    rc, err = _cli(capsys, source, "--name", "m", "--out", "o", "--no-rule")
    assert rc == 2 and fragment in err, err
    assert not (tmp_path / "o").exists()


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root reads a file of mode 000")
def test_a_source_without_read_permission_says_so(tmp_path, capsys):
    (tmp_path / "locked.urdf").write_text(_urdf())
    (tmp_path / "locked.urdf").chmod(0)
    rc, err = _cli(capsys, str(tmp_path / "locked.urdf"), "--name", "m", "--out", str(tmp_path / "o"), "--no-rule")
    assert rc == 2 and "locked.urdf cannot be read: Permission denied" in err
