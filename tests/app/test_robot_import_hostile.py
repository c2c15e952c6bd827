"""nlhinf import-robot against hostile input: a refused import leaves every file as it was, an existing robot is
replaced only when asked (a shipped one never), and a source that would hang, recurse or inject is one line."""

import os
import subprocess
import sys
import tempfile
import textwrap

import pytest

from nlhinf.app.cli import main
from nlhinf.errors import ModelError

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
        from nlhinf.app.cli import main
        raise SystemExit(main(["import-robot", {str(tmp_path / "cyc.urdf")!r}, "--name", "cyc",
                               "--out", {str(tmp_path / "o")!r}, "--no-rule"]))
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)  # a hang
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
        from nlhinf.app.cli import main
        raise SystemExit(main(["import-robot", {str(tmp_path / "pipe.urdf")!r}, "--name", "p",
                               "--out", {str(tmp_path / "o")!r}, "--no-rule"]))
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)  # a hang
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


# N1, N2, N8, N13: the three files are one set, installed only when all of it is checked ------------------------


def _snapshot(folder) -> dict[str, bytes]:
    """Every file below ``folder`` (hidden ones too: a lock or a temporary file left behind shows), as bytes."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture
def installed(tmp_path, capsys):
    """A good import of robot ``arm`` into ``tmp_path/o``, and a snapshot of that folder."""
    (tmp_path / "good.urdf").write_text(_urdf())
    rc, err = _cli(capsys, str(tmp_path / "good.urdf"), "--name", "arm", "--out", str(tmp_path / "o"), "--no-rule")
    assert rc == 0, err
    before = _snapshot(tmp_path / "o")
    assert sorted(before) == ["arm.toml", "arm.xml", "scenarios/arm.toml"]
    return tmp_path / "o", before


#: A URDF that every check up to the card passes and MuJoCo refuses to compile (a negative mass).
NEGATIVE_MASS = _urdf(mass="-1")


def test_a_refused_import_leaves_the_robot_it_would_replace_byte_for_byte(tmp_path, capsys, installed):
    """N1: the source fails when the card is compiled, after the MJCF and card texts exist: with --overwrite,
    the earlier robot's three files are still what they were, and no temporary file is left."""
    out, before = installed
    (tmp_path / "bad.urdf").write_text(NEGATIVE_MASS)
    rc, err = _cli(capsys, str(tmp_path / "bad.urdf"), "--name", "arm", "--out", str(out), "--no-rule", "--overwrite")
    assert rc == 2 and "mass and inertia of moving bodies must be larger than mjMINVAL" in err
    assert _snapshot(out) == before


@pytest.mark.parametrize("extra", [(), ("--overwrite",)])
@pytest.mark.parametrize("source", [NEGATIVE_MASS, _urdf()])
def test_a_shipped_robot_is_never_replaced_in_the_packages_folder(tmp_path, capsys, extra, source):
    """N1, N2: ``--out mjcf --name ur5`` is refused before a byte is written, a bad source or a good one,
    with --overwrite or without; the folder (its hidden files included) is unchanged."""
    from nlhinf.model.data import MJCF_DIR

    before = _snapshot(MJCF_DIR)
    (tmp_path / "src.urdf").write_text(source)
    rc, err = _cli(capsys, str(tmp_path / "src.urdf"), "--name", "ur5", "--out", str(MJCF_DIR), "--no-rule", *extra)
    assert rc == 2
    assert (
        f"ur5 is a robot shipped in {MJCF_DIR}, which import-robot never replaces: pick another --name or --out" in err
    )
    assert _snapshot(MJCF_DIR) == before


def test_an_existing_robot_is_replaced_only_with_overwrite(tmp_path, capsys, installed):
    """N2: without --overwrite the import is refused naming the file; with it the three files are the new robot's."""
    from nlhinf.model.robots import load_robot

    out, before = installed
    (tmp_path / "heavy.urdf").write_text(_urdf(mass="2"))
    argv = [str(tmp_path / "heavy.urdf"), "--name", "arm", "--out", str(out), "--no-rule"]
    rc, err = _cli(capsys, *argv)
    assert rc == 2 and f"{out / 'arm.xml'} exists: give --overwrite to replace robot arm's files" in err
    assert _snapshot(out) == before
    assert _cli(capsys, *argv, "--overwrite")[0] == 0
    after = _snapshot(out)
    assert sorted(after) == sorted(before) and after["arm.xml"] != before["arm.xml"]
    model = load_robot(str(out / "arm.toml")).spec().compile()
    assert model.body("a").mass[0] == 2.0


def test_a_lone_starter_scenario_of_the_name_also_stops_the_import(tmp_path, capsys):
    """N2: any one of the three files is enough (a user's edited scenarios/NAME.toml would be lost)."""
    (tmp_path / "o" / "scenarios").mkdir(parents=True)
    (tmp_path / "o" / "scenarios" / "arm.toml").write_text("# mine\n")
    (tmp_path / "good.urdf").write_text(_urdf())
    rc, err = _cli(capsys, str(tmp_path / "good.urdf"), "--name", "arm", "--out", str(tmp_path / "o"), "--no-rule")
    assert rc == 2 and "scenarios/arm.toml exists: give --overwrite" in err
    assert _snapshot(tmp_path / "o") == {"scenarios/arm.toml": b"# mine\n"}


@pytest.mark.parametrize("link", ["arm.xml", "arm.toml", "scenarios/arm.toml", "scenarios"])
def test_no_file_is_written_through_a_symbolic_link(tmp_path, capsys, link):
    """N2: a link at a target (or at the scenarios folder) is refused, --overwrite or not; its target unchanged."""
    out = tmp_path / "o"
    (out / "scenarios").mkdir(parents=True)
    victim = tmp_path / "victim"
    victim.mkdir() if link == "scenarios" else victim.write_text("precious\n")
    if link == "scenarios":
        (out / "scenarios").rmdir()
    (out / link).symlink_to(victim)
    (tmp_path / "good.urdf").write_text(_urdf())
    rc, err = _cli(capsys, str(tmp_path / "good.urdf"), "--name", "arm", "--out", str(out), "--no-rule", "--overwrite")
    assert rc == 2 and f"{out / link} is a symbolic link: import-robot never writes through one" in err
    assert (victim.read_text() == "precious\n") if link != "scenarios" else not any(victim.iterdir())
    assert not [p for p in out.rglob("*") if p.name.startswith(".")]


def _no_rule_texts(monkeypatch, failure: BaseException):
    """Make the design rule quick and then fail with ``failure`` (a bound set chosen at once)."""
    import nlhinf.app.robot_import as ri

    monkeypatch.setattr(ri, "_bound_choice", lambda path, sets: (sets[0], "chosen by the test"))

    def rule(path):
        assert path.read_text().count("R = 1.0") == 1  # the scenario the rule reads: R = 1, a temporary file
        raise failure

    monkeypatch.setattr(ri, "rule_design", rule)


@pytest.mark.parametrize("failure, status", [(ModelError("the rule failed"), 2), (KeyboardInterrupt(), 130)])
def test_an_import_interrupted_in_the_rule_leaves_nothing(tmp_path, capsys, monkeypatch, failure, status):
    """N8: the rule part-way (the scenario with R = 1 written for it), refused or Ctrl-C: nothing in --out, not
    even the folder, and nothing in the temporary folder."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    _no_rule_texts(monkeypatch, failure)
    (tmp_path / "good.urdf").write_text(_urdf())
    rc = main(["import-robot", str(tmp_path / "good.urdf"), "--name", "arm", "--out", str(tmp_path / "o")])
    assert rc == status
    assert not (tmp_path / "o").exists()
    assert not list((tmp_path / "tmp").iterdir())


def test_an_import_interrupted_in_the_rule_leaves_the_robot_it_would_replace(tmp_path, capsys, monkeypatch, installed):
    """N8 with --overwrite: the earlier robot's starter scenario keeps its own R, never the rule's R = 1."""
    out, before = installed
    _no_rule_texts(monkeypatch, ModelError("the rule failed"))
    (tmp_path / "good.urdf").write_text(_urdf())
    rc, err = _cli(capsys, str(tmp_path / "good.urdf"), "--name", "arm", "--out", str(out), "--overwrite")
    assert rc == 2 and "the rule failed" in err
    assert _snapshot(out) == before


def test_a_rename_failing_part_way_puts_back_the_files_already_replaced(tmp_path, capsys, monkeypatch, installed):
    """The set is installed by three renames: the second failing, the first is undone (the old card back)."""
    out, before = installed
    real, calls = os.replace, []

    def flaky(src, dst):
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(5, "Input/output error")
        return real(src, dst)

    monkeypatch.setattr(os, "replace", flaky)
    (tmp_path / "heavy.urdf").write_text(_urdf(mass="2"))
    rc, err = _cli(capsys, str(tmp_path / "heavy.urdf"), "--name", "arm", "--out", str(out), "--no-rule", "--overwrite")
    assert rc == 2 and f"cannot write into {out}: Input/output error" in err
    assert _snapshot(out) == before


def test_an_out_that_is_a_file_is_one_line_and_left_alone(tmp_path, capsys):
    """N13: a file as --out (or as a folder above it) is refused; the file keeps its bytes."""
    (tmp_path / "good.urdf").write_text(_urdf())
    (tmp_path / "f").write_text("mine\n")
    for out in (tmp_path / "f", tmp_path / "f" / "below"):
        rc, err = _cli(capsys, str(tmp_path / "good.urdf"), "--name", "arm", "--out", str(out), "--no-rule")
        assert rc == 2 and f"--out {out}: {tmp_path / 'f'} is a file, not a folder" in err
    assert (tmp_path / "f").read_text() == "mine\n"


@pytest.mark.parametrize("where", ["out", "temporary"])
def test_a_full_disk_is_one_line_and_leaves_nothing_behind(tmp_path, capsys, monkeypatch, where):
    """N13: ENOSPC while writing the files into --out (or into the temporary folder that checks them): one
    line, and neither the new folder nor a temporary file is left."""
    import errno

    import nlhinf.app.robot_import as ri

    real = ri._write_new

    def full(path, text):
        if (where == "out") == (tmp_path / "o" in path.parents):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(path, text)

    monkeypatch.setattr(ri, "_write_new", full)
    (tmp_path / "good.urdf").write_text(_urdf())
    rc, err = _cli(capsys, str(tmp_path / "good.urdf"), "--name", "arm", "--out", str(tmp_path / "o"), "--no-rule")
    assert rc == 2
    assert ("cannot write into " if where == "out" else "cannot check the import in ") in err
    assert err.rstrip().endswith("No space left on device")
    assert not (tmp_path / "o").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a folder of mode 500")
def test_an_unwritable_out_is_one_line(tmp_path, capsys):
    (tmp_path / "ro").mkdir(mode=0o500)
    (tmp_path / "good.urdf").write_text(_urdf())
    rc, err = _cli(capsys, str(tmp_path / "good.urdf"), "--name", "arm", "--out", str(tmp_path / "ro"), "--no-rule")
    assert rc == 2 and "Permission denied" in err
    assert not list((tmp_path / "ro").iterdir())


# N16: one import of a name into a folder at a time ---------------------------------------------------------------


def test_a_second_import_of_the_name_while_one_runs_is_refused(tmp_path, capsys, monkeypatch):
    """Two threads: the first holds its lock inside the checks (held there by the test); the second is refused
    at once in one line; the first then completes, and the lock file is gone."""
    import threading

    import nlhinf.app.robot_import as ri

    inside, release, results = threading.Event(), threading.Event(), []
    real = ri._checked

    def slow(*args):
        inside.set()
        assert release.wait(20)
        return real(*args)

    monkeypatch.setattr(ri, "_checked", slow)
    (tmp_path / "good.urdf").write_text(_urdf())
    argv = [str(tmp_path / "good.urdf"), "--name", "arm", "--out", str(tmp_path / "o"), "--no-rule"]
    first = threading.Thread(target=lambda: results.append(ri.import_robot(argv[0], "arm", tmp_path / "o", rule=False)))
    first.start()
    try:
        assert inside.wait(20)
        monkeypatch.setattr(ri, "_checked", real)
        rc, err = _cli(capsys, *argv)
    finally:
        release.set()
        first.join(20)
    assert rc == 2 and f"another import of arm into {tmp_path / 'o'} is running (pid {os.getpid()})" in err
    assert results and results[0].card.is_file()
    assert sorted(_snapshot(tmp_path / "o")) == ["arm.toml", "arm.xml", "scenarios/arm.toml"]


def test_the_lock_of_a_killed_import_does_not_stop_the_next(tmp_path, capsys):
    """A lock file nobody holds (its import was killed: flock went with the process) is taken over."""
    (tmp_path / "o").mkdir()
    (tmp_path / "o" / ".arm.import.lock").write_text("99999999\n")
    (tmp_path / "good.urdf").write_text(_urdf())
    rc, err = _cli(capsys, str(tmp_path / "good.urdf"), "--name", "arm", "--out", str(tmp_path / "o"), "--no-rule")
    assert rc == 0, err
    assert not (tmp_path / "o" / ".arm.import.lock").exists()


# N10: names that would inject into the card, and other text that reaches the files ------------------------------


@pytest.mark.parametrize(
    "filename",
    [
        "arm\n[set]\nmass = 1000.urdf",
        'arm\n[set]\n"body:a.mass" = 1000\n#.urdf',
        'arm\r[set]\r"body:a.mass" = 1000\u2028x.urdf',
        'a--b"]>.urdf',
    ],
)
def test_a_file_name_cannot_inject_into_the_card_or_the_mjcf(tmp_path, capsys, filename):
    """The name's newlines (and other unprintables) are escaped in the comments, ``--`` is broken up (it would
    end the MJCF's comment): the card loads with the URDF's mass, and no line of it starts a table."""
    from nlhinf.model.robots import load_robot

    (tmp_path / filename).write_text(_urdf())
    rc, err = _cli(capsys, str(tmp_path / filename), "--name", "arm", "--out", str(tmp_path / "o"), "--no-rule")
    assert rc == 0, err
    robot = load_robot(str(tmp_path / "o" / "arm.toml"))
    assert robot.overrides == ()
    assert robot.spec().compile().body("a").mass[0] == 1.0
    for path in ("arm.toml", "arm.xml", "scenarios/arm.toml"):
        text = (tmp_path / "o" / path).read_text()
        assert not any(line.startswith("[set]") for line in text.splitlines()), path
        assert "\r" not in text and "\u2028" not in text, path
    shown = "".join(c if c.isprintable() else ascii(c)[1:-1] for c in filename).replace("--", "-\\x2d")
    assert f"imported by `nlhinf import-robot` from {shown}.\n" in (tmp_path / "o" / "arm.toml").read_text()


def test_a_robot_name_attribute_cannot_break_the_mjcf_comment(tmp_path, capsys):
    """The URDF's <robot name> reaches the MJCF's opening comment: a newline and ``--`` in it are neutralised."""
    (tmp_path / "r.urdf").write_text(_urdf().replace('name="r"', 'name="x&#10;--&gt;&lt;mujoco/&gt;--"', 1))
    rc, err = _cli(capsys, str(tmp_path / "r.urdf"), "--name", "arm", "--out", str(tmp_path / "o"), "--no-rule")
    assert rc == 0, err
    head = (tmp_path / "o" / "arm.xml").read_text().split("-->")[0]
    assert "x\\n-\\x2d><mujoco/>-\\x2d: imported by" in head


def test_an_error_naming_a_file_with_a_newline_stays_one_line(tmp_path, capsys):
    (tmp_path / "bad\nname.urdf").write_text("<robot")
    rc, err = _cli(capsys, str(tmp_path / "bad\nname.urdf"), "--name", "arm", "--out", str(tmp_path / "o"))
    assert rc == 2 and "bad\\nname.urdf" in err


@pytest.mark.parametrize(
    "extra, fragment",
    [
        (("--tip", "a\nb"), "--tip 'a\\nb': a link or joint name is 1-1000 printable characters"),
        (("--tip", ""), "--tip '': a link or joint name is 1-1000 printable characters"),
        (("--lock", "j\t1=0"), "--lock 'j\\t1': a link or joint name is 1-1000 printable characters"),
        (("--name", "../ur5"), "--name '../ur5' must be 1-100 letters, digits, '_' or '-'"),
        (("--name", "arm\n"), "--name 'arm\\n' must be 1-100 letters"),
    ],
)
def test_a_tip_lock_or_name_that_no_source_could_hold_is_refused_first(tmp_path, capsys, extra, fragment):
    (tmp_path / "good.urdf").write_text(_urdf())
    name = () if "--name" in extra else ("--name", "arm")
    rc, err = _cli(capsys, str(tmp_path / "good.urdf"), *name, "--out", str(tmp_path / "o"), "--no-rule", *extra)
    assert rc == 2 and fragment in err, err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("token", ["1_0", "\u0661", "0x10"])
def test_a_number_python_reads_but_mujoco_would_not_is_refused(tmp_path, capsys, token):
    """Inertial numbers are copied as text: ``1_0`` is 10 to Python, and MuJoCo reads another number (or none)."""
    assert f"holds {token!r}, not a finite number" in _refused(tmp_path, capsys, _urdf(mass=token))


# N9: view draws the card a recording names, not a shipped robot of the same name ---------------------------------


def _user_ur5(tmp_path, capsys):
    """A user's card named ``ur5`` (the shipped arm's name) whose MJCF is the two-joint test arm."""
    (tmp_path / "mine.urdf").write_text(_urdf())
    rc, err = _cli(capsys, str(tmp_path / "mine.urdf"), "--name", "ur5", "--out", str(tmp_path / "o"), "--no-rule")
    assert rc == 0, err
    return tmp_path / "o" / "ur5.toml"


def test_view_draws_the_recorded_card_not_the_shipped_robot_of_its_name(tmp_path, capsys):
    """A recording of the user's ur5 (its metadata as a sweep writes it: the robot's name and its card's path)
    gives the viewer the user's two-joint model, not the shipped six-joint UR5."""
    from nlhinf.app.viewer import _plant_model

    card = _user_ur5(tmp_path, capsys)
    meta = {"robot": "ur5", "robot_card": str(card), "joint_names": ["j1", "j2"], "plant_factors": {}}
    model = _plant_model(meta)
    assert model.nq == 2 and model.body("a").mass[0] == 1.0


def test_view_refuses_a_shipped_robot_of_the_name_when_the_recorded_card_is_gone(tmp_path, capsys):
    """The card moved away: the shipped ur5 has other joints than the recording, so it is not drawn in its place."""
    from nlhinf.app.viewer import _plant_model
    from nlhinf.errors import RecordingError

    card = _user_ur5(tmp_path, capsys)
    card.unlink()
    meta = {"robot": "ur5", "robot_card": str(card), "joint_names": ["j1", "j2"], "plant_factors": {}}
    with pytest.raises(RecordingError, match=r"robot card .*ur5.toml is gone, and robot ur5 has other joints"):
        _plant_model(meta)
    meta["joint_names"] = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
                           "wrist_2_joint", "wrist_3_joint"]  # fmt: skip
    assert _plant_model(meta).nq == 6  # a recording of the shipped arm itself, made elsewhere
