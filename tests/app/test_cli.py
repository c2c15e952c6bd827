"""python -m nlhinf: JSON output and one-line errors for bad input.

The error matrix runs in this process through :func:`nlhinf.app.cli.main` (:func:`in_process`): a subprocess
costs an interpreter start and the package's imports (about half a second) per case. A few cases run in a
real process (:func:`nlhinf`) for what only it shows: ``python -m nlhinf``'s exit status and stderr, and
output that does not depend on the process (hash seeds, caches warmed by earlier tests).
"""

import dataclasses
import json
import subprocess
import sys

import pytest

from nlhinf.app.cli import main
from nlhinf.model.data import MJCF_DIR, SCENARIO_DIR


def nlhinf(*args, cwd=None):
    """``python -m nlhinf ARGS`` in a new process: its CompletedProcess."""
    return subprocess.run([sys.executable, "-m", "nlhinf", *args], capture_output=True, text=True, cwd=cwd, timeout=300)


@dataclasses.dataclass
class Ran:
    """What a command printed and its exit status, as a CompletedProcess names them."""

    returncode: int
    stdout: str
    stderr: str


def in_process(capsys, *args) -> Ran:
    """``python -m nlhinf ARGS`` in this process: main()'s return value, or the status of the SystemExit that
    argparse raises for a bad command line (``__main__`` passes either to sys.exit), and what it printed."""
    capsys.readouterr()  # only this command's output
    try:
        code = main(list(args))
    except SystemExit as exc:
        code = 0 if exc.code is None else exc.code
    out = capsys.readouterr()
    return Ran(code, out.out, out.err)


def assert_one_line_error(proc, *fragments):
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    for f in fragments:
        assert f in lines[0], lines[0]


#: Positive definite but not symmetric (a 6 x 6 identity with one off-diagonal entry).
_ASYMMETRIC = str([[1.0, 0.5, 0, 0, 0, 0]] + [[0.0] * i + [1.0] + [0.0] * (5 - i) for i in range(1, 6)])

GOOD = """
robot = "two_link"
duration = 0.2
control_rate = 1000.0
physics_substeps = 2
[reference]
kind = "quintic"
start = [0.0, 0.0]
goal = [0.5, 0.5]
duration = 2.0
[[disturbances]]
kind = "step_torque"
joint = "elbow"
torque = 1.0
start = 0.1
[weights]
Q1 = 0.25
Q2 = 1.0
Q3 = 4.0
R = 0.008281
[robust]
epsilon = 0.074
[uncertainty]
fraction = 0.2
bound_parameters = ["m1", "m2", "I1", "I2"]
"""


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_run_json_holds_the_run_description_and_is_reproducible(capsys):
    """A new process and this one (hash seed, caches warmed by other tests) print the same bytes."""
    a = nlhinf("run", "two_link", "--controller", "nlpid", "--seed", "4", "--json")
    assert a.returncode == 0, a.stderr
    out = json.loads(a.stdout)
    assert out["scenario"] == "two_link" and out["controller"] == "nlpid" and out["seed"] == 4
    assert out["control_rate_hz"] == 1000.0
    assert set(out["plant_parameters"]) == {"m1", "m2", "l1", "l2", "lc1", "lc2", "I1", "I2"}
    for k, v in out["plant_parameters"].items():
        assert (
            abs(v / {"m1": 3, "m2": 3, "l1": 1, "l2": 1, "lc1": 0.5, "lc2": 0.5, "I1": 0.2536, "I2": 0.2536}[k] - 1)
            <= 0.2 + 1e-12
        )
    assert out["weights"]["R"] == [[0.008281, 0.0], [0.0, 0.008281]]
    assert out["epsilon"] == 0.074
    assert set(out["bounds"]) == {"Q_max", "alpha", "M_bar", "gamma_v", "gamma_d", "gamma_g"}
    m = out["metrics"]
    assert m["diverged"] is False
    assert set(m["peak_error"]) == {"shoulder", "elbow"} and 0 < m["peak_error"]["shoulder"] < 0.1
    b = in_process(capsys, "run", "two_link", "--controller", "nlpid", "--seed", "4", "--json")
    assert b.returncode == 0 and a.stdout == b.stdout


#: A small sample of the bound box (3 configurations x 4 vertices; [uncertainty] fields): a design of a fraction
#: of a second instead of seconds, where a test is not about the bounds' values.
SMALL_BOX = "bound_configurations = 3\nbound_vertices = 4\n"


def test_run_from_a_toml_path(tmp_path, capsys):
    """The RNL PID: its run also checks the seed's boundary layer."""
    proc = in_process(capsys, "run", write(tmp_path, GOOD + SMALL_BOX), "--controller", "rnlpid", "--seed", "1")
    assert proc.returncode == 0, proc.stderr
    assert "peak_error" in proc.stdout


@pytest.mark.parametrize(
    "args, fragments",
    [
        (("run", "two_link", "--controller", "lqr"), ("unknown controller 'lqr'", "available: pid")),
        (("run", "no_such", "--controller", "pid"), ("unknown scenario", "no_such")),
        (("run", "two_link", "--controller", "pid", "--seed", "x"), ("--seed", "not an integer")),
        (("run", "/nonexistent/s.toml", "--controller", "pid"), ("not found",)),
        (("compare", "two_link", "--seeds", "0"), ("--seeds",)),
        (("run", "two_link", "--controller", "pid", "--seed", "-1"), ("--seed", "not within")),
        (("check", "two_link", "--rate", "inf"), ("--rate", "not a control rate")),
        (("check", "two_link", "--rate", "-5"), ("--rate", "not a control rate")),
        (("compare", "two_link", "--workers", "-2"), ("--workers", "not within")),
        (("baseline", "--workers", "-1"), ("--workers", "not within")),
        (("bench", "two_link", "--seeds", "1000000000"), ("--seeds", "not within")),
        (("baseline", "/nonexistent-dir/baseline.json"), ("cannot write the baseline",)),
        (("baseline", "/tmp"), ("is a directory",)),
    ],
)
def test_bad_command_lines(args, fragments, capsys):
    assert_one_line_error(in_process(capsys, *args), *fragments)


@pytest.mark.parametrize(
    "args, fragments",
    [
        (("run", "two_link", "--controller", "pid", "--seed", "x"), ("--seed", "not an integer")),  # argparse exits
        (("run", "no_such", "--controller", "pid"), ("unknown scenario", "no_such")),  # main() returns 2
    ],
)
def test_python_m_nlhinf_exits_2_with_one_line_on_bad_input(args, fragments):
    """The real process: __main__ hands both ways of refusing (argparse's exit, main's 2) to the shell."""
    assert_one_line_error(nlhinf(*args), *fragments)


@pytest.mark.parametrize(
    "edit, fragments",
    [
        (lambda s: s.replace("[weights]", "[weights"), ("not valid TOML",)),
        (lambda s: s.replace("R = 0.008281\n", ""), ("weights lacks the field 'R'",)),
        (lambda s: s.replace("R = 0.008281", "R = -0.1"), ("weights.R must be positive",)),
        (lambda s: s.replace("Q2 = 1.0", "Q2 = 0"), ("weights.Q2 must be positive",)),
        # Phi is the right-hand side of a Lyapunov equation whose P the RNL PID takes as symmetric
        (
            lambda s: s.replace("epsilon = 0.074", "epsilon = 0.074\nPhi = " + _ASYMMETRIC),
            ("robust.Phi must be a symmetric matrix",),
        ),
        (lambda s: s.replace("R = 0.008281", 'R = "big"'), ("weights.R must be a number",)),
        (lambda s: s.replace('joint = "elbow"', 'joint = "wrist"'), ("no joint 'wrist'",)),
        (lambda s: s.replace("control_rate = 1000.0", "control_rate = 0"), ("control_rate must be positive",)),
        (lambda s: s.replace("Q1 = 0.25", "Q1 = 0.25\nQ9 = 1.0"), ("unknown field 'Q9'",)),
        (lambda s: s.replace('robot = "two_link"', 'robot = "puma"'), ("unknown robot 'puma'",)),
        (lambda s: s.replace("R = 0.008281", "R = 0.008281\ngamma = 0.01"), ("gamma = 0.01 is too small",)),
        (lambda s: s.replace("R = 0.008281", "R = 1e-4"), ("predicted unstable",)),
        (
            lambda s: s.replace('bound_parameters = ["m1", "m2", "I1", "I2"]', 'bound_parameters = ["m3"]'),
            ("no parameter 'm3'",),
        ),
        (lambda s: s.replace("goal = [0.5, 0.5]", "goal = [0.5]"), ("differ in length",)),
    ],
)
def test_bad_scenario_files(tmp_path, edit, fragments, capsys):
    proc = in_process(capsys, "run", write(tmp_path, edit(GOOD)), "--controller", "pid")
    assert_one_line_error(proc, *fragments)


RM10 = SCENARIO_DIR / "rm10.toml"


@pytest.mark.parametrize(
    "edit, fragments",
    [
        (lambda s: s.replace('body = "payload"', 'body = "gripper"'), ("massless payload carrier", "'gripper'")),
        (lambda s: s.replace("mass = 10.0", "mass = -10.0"), ("payload.mass must not be negative",)),
        (
            lambda s: s + '\n[[disturbances]]\nkind = "step_torque"\njoint = "wrist_4"\ntorque = 5.0\nstart = 1.0\n',
            ("no joint 'wrist_4'",),
        ),
        (lambda s: s.replace("amplitude = [1.2, 0.6, 0.6, 1.0, 0.8, 1.5]", "amplitude = [1.2, 0.6]"), ("amplitude",)),
    ],
)
def test_bad_rm10_scenarios(tmp_path, edit, fragments, capsys):
    proc = in_process(capsys, "run", write(tmp_path, edit(RM10.read_text())), "--controller", "pid")
    assert_one_line_error(proc, *fragments)


def test_undesignable_controller_is_a_one_line_error(tmp_path, capsys):
    """The gearless RM-10 on a sample of its box: alpha >= 1 on a sample (6.7 here) bounds the supremum from below,
    so the full box fails too (test_rm10.py checks the shipped scenario's verdict; 40x the cost through run)."""
    gearless = write(tmp_path, 'base = "rm10_gearless"\nname = "gearless"\n[uncertainty]\n' + SMALL_BOX)
    proc = in_process(capsys, "run", gearless, "--controller", "rnlpid")
    assert_one_line_error(proc, "cannot be designed", "alpha")


def test_json_of_a_diverged_run_is_strict_json_without_nan(tmp_path, capsys):
    """Every run of max_torque = 1 mN m diverges at its first sample: its metrics are NaN, printed as null."""
    limited = 'base = "two_link"\nduration = 0.3\ndisturbances = []\n[limits]\nmax_torque = 0.001\n'
    limited += "[uncertainty]\n" + SMALL_BOX
    proc = in_process(capsys, "run", write(tmp_path, limited), "--controller", "pid", "--json")
    assert proc.returncode == 0, proc.stderr
    assert "NaN" not in proc.stdout and "Infinity" not in proc.stdout
    out = json.loads(proc.stdout)
    assert out["metrics"]["diverged"] is True and out["metrics"]["peak_error_after_disturbance"]["shoulder"] is None


@pytest.mark.slow
def test_json_output_is_strict_json_without_nan(capsys):
    """The paper's case: the RNL PID of the computed bounds diverges at 50 kHz (its per-seed layer check: ~15 s)."""
    proc = in_process(capsys, "run", "two_link_paper_bounds", "--controller", "rnlpid", "--json")
    assert proc.returncode == 0, proc.stderr
    assert "NaN" not in proc.stdout and "Infinity" not in proc.stdout
    out = json.loads(proc.stdout)
    assert out["metrics"]["diverged"] is True and out["metrics"]["peak_error_after_disturbance"]["shoulder"] is None


@pytest.mark.parametrize(
    "make, fragments",
    [
        (lambda d: (d / "eight.mcap").write_bytes(b"12345678") and d / "eight.mcap", ("not a readable MCAP file",)),
        (lambda d: d / "missing.mcap", ("not found",)),
    ],
)
def test_view_of_bad_files_is_a_one_line_error(tmp_path, make, fragments, capsys):
    proc = in_process(capsys, "view", str(make(tmp_path)), "--save", str(tmp_path / "x.rrd"))
    assert_one_line_error(proc, *fragments)


def test_view_refuses_a_directory_to_save_to_and_a_recording_with_bad_metadata(tmp_path, capsys):
    import mcap.writer

    bad = tmp_path / "bad.mcap"
    with bad.open("wb") as f:
        w = mcap.writer.Writer(f)
        w.start()
        w.add_metadata("nlhinf", {"controller": "{not json"})
        w.finish()
    proc = in_process(capsys, "view", str(bad), "--save", str(tmp_path / "x.rrd"))
    assert_one_line_error(proc, "metadata is not JSON")
    good = tmp_path / "good.mcap"
    short = write(tmp_path, 'base = "two_link"\nname = "short"\nduration = 0.1\ndisturbances = []\n')  # any recording
    bench = ("bench", short, "--seeds", "1", "--controllers", "pid", "--no-speed", "--no-robustness")
    proc = in_process(capsys, *bench, "--out", str(tmp_path / "r"))
    assert proc.returncode == 0, proc.stderr
    rec = next((tmp_path / "r" / "runs").rglob("*.mcap"))
    good.write_bytes(rec.read_bytes())
    assert_one_line_error(in_process(capsys, "view", str(good), "--save", str(tmp_path)), "is a directory")


def _weak_ur5(tmp_path):
    """The UR5 starter scenario (mjcf/scenarios/ur5.toml) and card in ``tmp_path``, its shoulder-lift motor
    limited to 5 N m (150 in the model): far below the arm's weight on that joint (59 N m at home)."""
    mjcf = MJCF_DIR
    xml = (mjcf / "ur5.xml").read_text()
    lift = 'name="shoulder_lift_joint" joint="shoulder_lift_joint" gear="1" ctrllimited="true" ctrlrange="-150.0 150.0"'
    assert lift in xml
    (tmp_path / "ur5.xml").write_text(xml.replace(lift, lift.replace("-150.0 150.0", "-5 5")))
    (tmp_path / "ur5.toml").write_text((mjcf / "ur5.toml").read_text())
    (tmp_path / "scenarios").mkdir()
    scenario = (mjcf / "scenarios" / "ur5.toml").read_text().replace("fraction = 0.2\n", "fraction = 0.2\n" + SMALL_BOX)
    path = tmp_path / "scenarios" / "ur5.toml"
    path.write_text(scenario)
    return path


def test_check_prints_a_finding_where_the_motors_cannot_hold_the_arm(tmp_path, capsys):
    proc = in_process(capsys, "check", str(_weak_ur5(tmp_path)), "--seeds", "0")
    lines = proc.stdout.splitlines()
    assert proc.returncode == 0, proc.stderr  # a finding warns; every controller is still predicted stable
    assert lines[0] == (
        "finding: joint 'shoulder_lift_joint' needs 59.2 N m against gravity on its reference (at t = 0 s), "
        "its torque limit is 5 N m: it cannot hold the arm"
    )
    assert sum(line.startswith("finding:") for line in lines) == 1
    verdicts = lines.index(next(line for line in lines if line.startswith("controller")))
    assert verdicts > 0 and "assume unlimited torque" in proc.stdout  # the stable verdicts are qualified


def test_check_of_a_sane_scenario_prints_no_finding(capsys):
    proc = in_process(capsys, "check", "two_link", "--seeds", "0")
    assert proc.returncode == 0 and "finding:" not in proc.stdout and "unlimited torque" not in proc.stdout


def _sigterm_caught(pid: int) -> bool:
    """Whether process ``pid`` has a handler for SIGTERM (bit 15 of /proc/PID/status's SigCgt)."""
    try:
        with open(f"/proc/{pid}/status") as f:
            mask = next(line.split()[1] for line in f if line.startswith("SigCgt:"))
    except (OSError, StopIteration):
        return False
    return bool(int(mask, 16) >> 14 & 1)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("how", ["python -m nlhinf", "the nlhinf script"])
def test_sigterm_at_the_first_moment_of_start_up_is_one_line_and_130(how):
    """N22 (issue 31): the handler goes in before the package's heavy imports; SIGTERM the moment it is in
    (polled), long before the command runs, is ``nlhinf: interrupted`` and status 130, not a silent -15."""
    import os
    import signal
    import time
    from pathlib import Path

    script = Path(sys.executable).parent / "nlhinf"
    if how == "the nlhinf script" and not script.is_file():
        pytest.skip("the package is not installed with its script here")
    command = [sys.executable, "-m", "nlhinf"] if how == "python -m nlhinf" else [sys.executable, str(script)]
    proc = subprocess.Popen(
        [*command, "run", "two_link", "--controller", "pid"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while not _sigterm_caught(proc.pid) and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.0005)
    os.kill(proc.pid, signal.SIGSTOP)  # held where it stands: which libraries has it loaded?
    with open(f"/proc/{proc.pid}/maps") as f:
        loaded = f.read()
    os.kill(proc.pid, signal.SIGTERM)
    os.kill(proc.pid, signal.SIGCONT)
    assert "mujoco" not in loaded  # the handler came before the physics engine (a second of imports) loaded
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, (proc.returncode, err)
    assert err.strip() == "nlhinf: interrupted" and out == ""


def test_importing_the_package_installs_no_signal_handler():
    """The early SIGTERM handler is the command line's alone: a program that imports nlhinf keeps its own."""
    code = "import signal, nlhinf; print(signal.getsignal(signal.SIGTERM) == signal.SIG_DFL)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip() == "True"


SLOW_PLUGIN = """
import time
import numpy as np
from nlhinf import Controller


class Slow(Controller):
    name = "slow"

    def __init__(self, model, design):
        time.sleep(2.5)  # a slow start, as a 40-joint arm's design is
        self.n = model.n
        self.robust_norm = 0.0

    def compute(self, q, qd, q_r, qd_r, qdd_r):
        return -50.0 * (q - q_r) - 5.0 * (qd - qd_r)
"""


def test_a_command_that_works_in_silence_says_so_within_two_seconds(tmp_path):
    """N21 (issue 31): ``run`` of a plugin that takes 2.5 s to start printed nothing meanwhile; a heartbeat on
    stderr names the command, what it does and for how long (stdout, the metrics, is untouched)."""
    import re

    (tmp_path / "slow.py").write_text(SLOW_PLUGIN)
    (tmp_path / "s.toml").write_text('base = "two_link"\nname = "s"\nduration = 0.2\ndisturbances = []\n')
    proc = nlhinf("run", str(tmp_path / "s.toml"), "--controller", f"{tmp_path / 'slow.py'}:Slow")
    assert proc.returncode == 0, proc.stderr
    beats = [line for line in proc.stderr.splitlines() if line.startswith("nlhinf: run: ")]
    doing = r"(designing and checking s \(2 joints\)|running slow on s, seed 0 \(200 control periods\))"
    assert beats and re.fullmatch(rf"nlhinf: run: {doing} \(\d+ s\)", beats[0]), beats
    assert "nlhinf" not in proc.stdout and "metric" in proc.stdout


def test_the_heartbeat_speaks_after_its_first_quiet_and_not_before():
    """The rule, on given times (no clock, so a loaded machine cannot move it): the first line exactly at
    FIRST_S (1.5 s) of quiet on stderr and not one tick before, then only after EVERY_S (60 s) of quiet; a
    write restarts the quiet."""
    import io
    import math

    from nlhinf.app.progress import EVERY_S, FIRST_S, tick

    class Watched(io.StringIO):
        command, phase, started, last, lines = "x", "thinking", 100.0, 100.0, 0

    w = Watched()
    assert tick(w, math.nextafter(100.0 + FIRST_S, 0.0), FIRST_S) == FIRST_S and w.getvalue() == ""
    assert tick(w, 100.0 + FIRST_S, FIRST_S) == EVERY_S
    assert w.getvalue() == "nlhinf: x: thinking (2 s)\n" and w.lines == 1
    w.last = 130.0  # a write: the quiet starts again
    assert tick(w, math.nextafter(130.0 + EVERY_S, 0.0), EVERY_S) == EVERY_S and w.lines == 1
    assert tick(w, 130.0 + EVERY_S, EVERY_S) == EVERY_S and w.getvalue().endswith("nlhinf: x: thinking (90 s)\n")


def test_the_heartbeat_is_quiet_for_a_command_that_ends_first(capsys):
    """A block that ends within FIRST_S prints nothing (the thread stops with it)."""
    from nlhinf.app.progress import heartbeat, phase

    with heartbeat("x"):
        phase("thinking")
    assert capsys.readouterr().err == ""


def test_a_profile_of_many_seeds_says_what_it_does_and_a_sigterm_then_ends_it(tmp_path):
    """N21 (issue 31): ``robustness`` with 100000 seeds printed nothing for minutes; its heartbeat names the
    profile within seconds, and a SIGTERM then is the interrupted line and 130 (nothing written but its folder)."""
    import os
    import signal
    import time

    out = tmp_path / "p"
    proc = subprocess.Popen(
        [sys.executable, "-m", "nlhinf", "robustness", "two_link", "--axis", "noise=0,1e-4", "--seeds", "100000",
         "--controllers", "pid", "--workers", "1", "--out", str(out)],
        stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True,
    )  # fmt: skip
    started = time.monotonic()
    first = proc.stderr.readline()
    waited = time.monotonic() - started
    os.kill(proc.pid, signal.SIGTERM)
    rest = proc.communicate(timeout=600)[1]  # generous: what is tested is the status and the line, not the speed
    assert first.startswith("nlhinf: robustness: "), first + rest
    assert "two_link" in first and waited < 60
    assert proc.returncode == 130 and "Traceback" not in rest, rest


def test_the_option_ranges_hold_their_ends_and_refuse_one_step_beyond():
    """--seeds within [1, 100000], --seed within [0, 2^63 - 1], --rate within (0, 1e7] Hz, --workers within
    [0, 256] (0: one per core), --first-seed with --seeds ending at the largest seed at most: each end accepted,
    one step past it refused."""
    import argparse
    import math

    from nlhinf.app.cli import RATE, SEED, SEEDS, WORKERS
    from nlhinf.app.pipeline import MAX_SEED, seed_range
    from nlhinf.errors import ScenarioError

    assert (SEEDS("1"), SEEDS("100000"), SEED("0"), SEED(str(MAX_SEED)), RATE("1e7")) == (1, 100000, 0, MAX_SEED, 1e7)
    assert RATE("5e-324") == 5e-324 and (WORKERS("0"), WORKERS("256")) == (0, 256)
    bad = ((SEEDS, "0"), (SEEDS, "100001"), (SEED, "-1"), (SEED, str(MAX_SEED + 1)), (RATE, "0"), (WORKERS, "-1"))
    for parse, text in (*bad, (WORKERS, "257")):
        with pytest.raises(argparse.ArgumentTypeError, match="not within|not a control rate"):
            parse(text)
    with pytest.raises(argparse.ArgumentTypeError, match="not a control rate in"):
        RATE(repr(math.nextafter(1e7, math.inf)))
    assert seed_range(MAX_SEED, 1) == range(MAX_SEED, MAX_SEED + 1)
    assert seed_range(MAX_SEED - 1, 2)[-1] == MAX_SEED
    with pytest.raises(ScenarioError, match="goes past the largest seed"):
        seed_range(MAX_SEED, 2)


def test_a_live_progress_bar_in_a_log_silences_the_heartbeat():
    """In a log the sweep's bar writes every LOG_EVERY_S; the heartbeat speaks after EVERY_S of quiet, at least
    twice that, so a bench's log does not carry both lines every half minute (they alternated at 30 s each)."""
    from nlhinf.app.progress import EVERY_S, FIRST_S
    from nlhinf.sweep.bench import LOG_EVERY_S

    assert LOG_EVERY_S == 30.0 and EVERY_S == 60.0 and EVERY_S >= 2 * LOG_EVERY_S and FIRST_S < 2.0


def test_after_main_the_start_up_handler_gives_way_to_the_default():
    """main() takes SIGTERM over from the package's early handler and, when the command is done, leaves the
    default, not the early handler: a SIGTERM in the shutdown after a finished command is not 'interrupted'."""
    code = (
        "import signal, nlhinf\n"
        "def _early_sigterm(*a): pass\n"
        "_early_sigterm.__module__ = 'nlhinf'\n"
        "signal.signal(signal.SIGTERM, _early_sigterm)\n"
        "from nlhinf.app.cli import main\n"
        "main(['run', 'two_link', '--controller', 'pid'])\n"
        "print(signal.getsignal(signal.SIGTERM) == signal.SIG_DFL)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip().splitlines()[-1] == "True", (out.stdout, out.stderr)


def test_an_integer_option_takes_both_ends_of_its_range():
    """_int_in(lo, hi)'s rule lo <= value <= hi: lo and hi themselves are taken, one integer beyond each end
    is refused in words naming the range."""
    import argparse

    from nlhinf.app.cli import _int_in

    parse = _int_in(1, 8)
    assert [parse(t) for t in ("1", "2", "7", "8")] == [1, 2, 7, 8]
    for text in ("0", "9"):
        with pytest.raises(argparse.ArgumentTypeError, match=rf"^{text} is not within \[1, 8\]$"):
            parse(text)


def test_a_control_rate_option_is_taken_in_0_to_1e7_hz():
    """_rate's rule 0 < value <= 1e7: 0 and one float below are refused, the least positive float taken;
    1e7 Hz itself is taken, one float above it refused."""
    import argparse
    import math

    from nlhinf.app.cli import _rate

    for value in (5e-324, 1e7, math.nextafter(1e7, 0.0)):
        assert _rate(repr(value)) == value
    for value in (-5e-324, 0.0, math.nextafter(1e7, math.inf)):
        with pytest.raises(argparse.ArgumentTypeError, match=r"is not a control rate in \(0, 1e7\] Hz"):
            _rate(repr(value))
